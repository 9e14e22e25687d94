#include <cerrno>
#include <cstring>
#include <fstream>

#include "io/formats.h"
#include "patchwave/io.h"

namespace patchwave {

StatusOr<std::vector<uint8_t>> readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return IoError(path + ": cannot open (" + std::strerror(errno) + ")");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return IoError(path + ": read failed");
  return bytes;
}

Status writeFile(const std::string& path, const std::vector<uint8_t>& bytes) {
  return io::writeFileAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace patchwave
