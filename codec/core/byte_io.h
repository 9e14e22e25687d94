// Little-endian byte writing and bounds-checked reading of binary formats. A reader never
// moves outside its buffer, whatever a length read from the data says.
#pragma once

#include <cstdint>
#include <cstring>
#include <type_traits>
#include <string>
#include <vector>

namespace patchwave {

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
  ByteReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  size_t offset() const { return pos_; }
  size_t remaining() const { return size_ - pos_; }
  bool failed() const { return failed_; }

  // Reads a value; on a short buffer returns 0, sets failed() and stays put.
  template <class T>
  T get() {
    static_assert(std::is_arithmetic_v<T>);
    T value{};
    if (sizeof(T) > remaining()) {
      failed_ = true;
      return value;
    }
    std::memcpy(&value, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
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
  size_t pos_ = 0;
  bool failed_ = false;
};

}  // namespace patchwave
