// A bounds-checked cursor over the bytes of a binary file, shared by the binary readers.
// Every read reports whether the bytes were there, so a length taken from the file can
// never move the cursor outside the buffer.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

#include "io/mesh_builder.h"

namespace patchwave::io {

enum class Endian { kLittle, kBig };

inline constexpr Endian kHostEndian =
    __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ ? Endian::kLittle : Endian::kBig;

// Loads a T stored at `p` in byte order `e`; `p` need not be aligned.
template <class T>
T loadScalar(const char* p, Endian e) {
  static_assert(std::is_trivially_copyable_v<T>);
  char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (e != kHostEndian) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

class ByteReader {
 public:
  ByteReader(std::string_view bytes, std::string_view name, size_t offset = 0)
      : bytes_(bytes), name_(name), pos_(std::min(offset, bytes.size())) {}

  size_t offset() const { return pos_; }
  size_t size() const { return bytes_.size(); }
  size_t remaining() const { return bytes_.size() - pos_; }

  // The next n bytes (n > 0), moving past them; nullptr, not moving, when fewer remain.
  const char* take(size_t n) {
    if (n == 0 || n > remaining()) return nullptr;
    const char* p = bytes_.data() + pos_;
    pos_ += n;
    return p;
  }
  bool skip(uint64_t n) {
    if (n > remaining()) return false;
    pos_ += size_t(n);
    return true;
  }
  template <class T>
  bool read(T& out, Endian e = Endian::kLittle) {
    const char* p = take(sizeof(T));
    if (!p) return false;
    out = loadScalar<T>(p, e);
    return true;
  }

  // "name: byte <at>: message"
  Status error(size_t at, std::string_view message) const {
    return locatedError(name_, "byte", at, message);
  }

 private:
  std::string_view bytes_;
  std::string_view name_;
  size_t pos_;
};

}  // namespace patchwave::io
