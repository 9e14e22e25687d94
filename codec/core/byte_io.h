// Little-endian byte writing and bounds-checked reading of binary formats (the bundle,
// and the mesh readers' binary files). A reader never moves outside its buffer, whatever
// a length read from the data says.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace patchwave {

enum class Endian { kLittle, kBig };

inline constexpr Endian kHostEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ ? Endian::kLittle : Endian::kBig;

// Loads a T stored at `p` in byte order `e`; `p` need not be aligned.
template <class T>
T loadScalar(const void* p, Endian e) {
  static_assert(std::is_trivially_copyable_v<T>);
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (e != kHostEndian) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

class ByteWriter {
 public:
  std::vector<uint8_t>& bytes() { return bytes_; }
  size_t size() const { return bytes_.size(); }
  template <class T>
  void put(T value) {
    static_assert(std::is_arithmetic_v<T>);
    uint8_t b[sizeof(T)];
    std::memcpy(b, &value, sizeof(T));  // hosts and WebAssembly are little-endian
    bytes_.insert(bytes_.end(), b, b + sizeof(T));
  }
  void putBytes(const uint8_t* data, size_t size) { bytes_.insert(bytes_.end(), data, data + size); }
  void putZeros(size_t n) { bytes_.insert(bytes_.end(), n, 0); }
  // Overwrites a value written earlier (e.g. a length known only later).
  template <class T>
  void patch(size_t at, T value) {
    std::memcpy(bytes_.data() + at, &value, sizeof(T));
  }

 private:
  std::vector<uint8_t> bytes_;
};

class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size, size_t offset = 0)
      : data_(data), size_(size), pos_(std::min(offset, size)) {}
  explicit ByteReader(std::string_view bytes, size_t offset = 0)
      : ByteReader(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), offset) {}
  size_t offset() const { return pos_; }
  size_t size() const { return size_; }
  size_t remaining() const { return size_ - pos_; }
  bool failed() const { return failed_; }

  // Reads a value; on a short buffer returns 0, sets failed() and stays put.
  template <class T>
  T get(Endian e = Endian::kLittle) {
    static_assert(std::is_arithmetic_v<T>);
    T value{};
    read(value, e);
    return value;
  }
  // The same, telling whether the bytes were there.
  template <class T>
  bool read(T& out, Endian e = Endian::kLittle) {
    if (sizeof(T) > remaining()) {
      failed_ = true;
      return false;
    }
    out = loadScalar<T>(data_ + pos_, e);
    pos_ += sizeof(T);
    return true;
  }
  // A pointer to the next n bytes, or nullptr (and failed()) if fewer remain.
  const uint8_t* take(uint64_t n) {
    if (n > remaining()) {
      failed_ = true;
      return nullptr;
    }
    const uint8_t* p = data_ + pos_;
    pos_ += size_t(n);
    return p;
  }
  bool skip(uint64_t n) { return take(n) != nullptr || n == 0; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_;
  bool failed_ = false;
};

}  // namespace patchwave
