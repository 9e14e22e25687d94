// readMesh: loads the file, inflates gzip, picks the format and hands over to its reader.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <new>
#include <string>

#include "io/formats.h"
#include "io/text_reader.h"
#include "patchwave/io.h"

namespace patchwave {
namespace {

std::string lowerExtension(std::string_view path) {
  const size_t slash = path.find_last_of("/\\");
  const std::string_view file = slash == std::string_view::npos ? path : path.substr(slash + 1);
  const size_t dot = file.rfind('.');
  if (dot == std::string_view::npos || dot == 0) return "";
  std::string ext(file.substr(dot + 1));
  for (char& c : ext)
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  return ext;
}

// Closes the descriptor on every way out.
struct FileDescriptor {
  int fd;
  ~FileDescriptor() {
    if (fd >= 0) ::close(fd);
  }
};

// read(2), retried when a signal interrupts it.
ssize_t readSome(int fd, char* p, size_t n) {
  for (;;) {
    const ssize_t r = ::read(fd, p, n);
    if (r >= 0 || errno != EINTR) return r;
  }
}

Status readWholeFile(const std::string& path, std::string& out) {
  const FileDescriptor file{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
  if (file.fd < 0) return IoError(path + ": cannot open: " + std::strerror(errno));
  auto failure = [&path](int err) { return IoError(path + ": cannot read: " + std::strerror(err)); };
  struct stat st {};
  if (::fstat(file.fd, &st) != 0) return failure(errno);
  if (S_ISDIR(st.st_mode)) return failure(EISDIR);
  // Straight into the string. The size is only a hint: the loop reads to the end,
  // whatever that turns out to be.
  out.resize(S_ISREG(st.st_mode) && st.st_size > 0 ? size_t(st.st_size) : size_t(1) << 16);
  size_t got = 0;
  for (;;) {
    if (got == out.size()) {  // at the expected end: look for more before growing
      char probe;
      const ssize_t n = readSome(file.fd, &probe, 1);
      if (n == 0) break;
      if (n < 0) return failure(errno);
      out.resize(out.size() * 2);
      out[got++] = probe;
    }
    const ssize_t n = readSome(file.fd, out.data() + got, out.size() - got);
    if (n == 0) break;
    if (n < 0) return failure(errno);
    got += size_t(n);
  }
  out.resize(got);
  return Status::Ok();
}

}  // namespace

MeshFormat formatFromPath(std::string_view path) {
  std::string ext = lowerExtension(path);
  if (ext == "gz") ext = lowerExtension(path.substr(0, path.size() - 3));
  if (ext == "obj") return MeshFormat::kObj;
  if (ext == "ply") return MeshFormat::kPly;
  if (ext == "off") return MeshFormat::kOff;
  if (ext == "stl") return MeshFormat::kStl;
  if (ext == "gltf") return MeshFormat::kGltf;
  if (ext == "glb") return MeshFormat::kGlb;
  return MeshFormat::kUnknown;
}

const char* formatName(MeshFormat format) {
  switch (format) {
    case MeshFormat::kObj:
      return "OBJ";
    case MeshFormat::kPly:
      return "PLY";
    case MeshFormat::kOff:
      return "OFF";
    case MeshFormat::kStl:
      return "STL";
    case MeshFormat::kGltf:
      return "glTF";
    case MeshFormat::kGlb:
      return "GLB";
    case MeshFormat::kUnknown:
      break;
  }
  return "unknown";
}

StatusOr<TriMesh> readMesh(const std::string& path) {
  std::string bytes;
  try {
    PW_RETURN_IF_ERROR(readWholeFile(path, bytes));
  } catch (const std::bad_alloc&) {
    return IoError(path + ": out of memory while reading the file");
  }
  std::string baseDir = std::filesystem::path(path).parent_path().string();
  if (baseDir.empty()) baseDir = ".";
  return readMeshFromMemory(bytes, formatFromPath(path), path, baseDir);
}

StatusOr<TriMesh> readMeshFromMemory(std::string_view bytes, MeshFormat format, const std::string& name,
                                     const std::string& baseDir) {
  // Readers report bad input as Status; only allocation can still throw, and a
  // library that promises not to crash turns that into a Status as well.
  try {
    if (bytes.empty()) return io::fileError(name, "the file is empty");
    std::string inflated;
    if (io::isGzip(bytes)) {
      StatusOr<std::string> r = io::gunzip(bytes, name);
      if (!r.ok()) return r.status();
      inflated = std::move(*r);
      bytes = inflated;
      if (bytes.empty()) return io::fileError(name, "the gzip stream holds no data");
    }
    // A UTF-8 byte order mark before a text format; a binary STL header may hold anything.
    if (bytes.substr(0, 3) == "\xEF\xBB\xBF" && !io::isBinaryStl(bytes)) bytes.remove_prefix(3);
    if (format == MeshFormat::kUnknown) format = io::sniffFormat(bytes);
    switch (format) {
      case MeshFormat::kPly:
        return io::readPly(bytes, name);
      case MeshFormat::kObj:
        return io::readObj(bytes, name);
      case MeshFormat::kOff:
        return io::readOff(bytes, name);
      case MeshFormat::kStl:
        return io::readStl(bytes, name);
      case MeshFormat::kGltf:
      case MeshFormat::kGlb:
        return io::readGltf(bytes, name, baseDir);
      case MeshFormat::kUnknown:
        break;
    }
    return io::fileError(name, "unknown format: the content is not OBJ, PLY, OFF, STL, glTF or GLB");
  } catch (const std::bad_alloc&) {
    return IoError(name + ": out of memory");
  } catch (const std::exception& e) {
    return FormatError(name + ": " + e.what());
  }
}

namespace io {

bool isOffKeyword(std::string_view tok) {
  // [ST][C][N][4][n]OFF: the prefixes announce extra vertex columns or dimensions.
  if (tok.size() < 3 || tok.substr(tok.size() - 3) != "OFF") return false;
  return tok.substr(0, tok.size() - 3).find_first_not_of("STCN4n") == std::string_view::npos;
}

MeshFormat sniffFormat(std::string_view b) {
  if (b.substr(0, 4) == "glTF") return MeshFormat::kGlb;
  if (b.substr(0, 4) == "ply\n" || b.substr(0, 5) == "ply\r\n") return MeshFormat::kPly;
  if (isBinaryStl(b)) return MeshFormat::kStl;
  TextReader t(b, "", /*comments=*/true);
  std::string_view tok;
  if (!t.token(tok)) return MeshFormat::kUnknown;
  if (tok.front() == '{') return MeshFormat::kGltf;
  if (equalsIgnoreCase(tok, "solid")) return MeshFormat::kStl;
  if (isOffKeyword(tok)) return MeshFormat::kOff;
  for (const char* kw : {"v", "vt", "vn", "vp", "f", "l", "p", "o", "g", "s", "mtllib", "usemtl"})
    if (tok == kw) return MeshFormat::kObj;
  return MeshFormat::kUnknown;
}

}  // namespace io
}  // namespace patchwave
