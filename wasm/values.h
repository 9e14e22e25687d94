// Results of the module's exports as tagged bytes that index.mjs reads back into plain
// JavaScript values (readValue): plain C exports and one small reader instead of embind,
// whose glue and invokers were an eighth of the module's download. The names of the
// fields are written by bindings.cpp, so JavaScript knows nothing of the records' layout.
//
//   null false true | number: f64 | string: u32 length, UTF-8 | array: items, end |
//   object: (string key, value)..., end | view: kind, u32 pointer, u32 count (a typed
//   array on module memory) | copy: kind, u32 count, the elements (a typed array of its own)
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace patchwave_wasm {

enum class Tag : uint8_t { kNull, kFalse, kTrue, kNumber, kString, kArray, kObject, kEnd, kView, kCopy };

// Element types of views and copies, as index.mjs numbers its typed arrays.
template <class T>
constexpr uint8_t kElement = 255;
template <>
constexpr uint8_t kElement<uint8_t> = 0;
template <>
constexpr uint8_t kElement<uint16_t> = 1;
template <>
constexpr uint8_t kElement<int32_t> = 2;
template <>
constexpr uint8_t kElement<uint32_t> = 3;
template <>
constexpr uint8_t kElement<float> = 4;
template <>
constexpr uint8_t kElement<double> = 5;

class Values {
 public:
  explicit Values(std::vector<uint8_t>* out) : out_(out) { out_->clear(); }

  void null() { tag(Tag::kNull); }
  void boolean(bool b) { tag(b ? Tag::kTrue : Tag::kFalse); }
  void number(double x) {
    tag(Tag::kNumber);
    bytes(&x, sizeof x);
  }
  void string(const std::string& s) {
    tag(Tag::kString);
    text(s.data(), s.size());
  }
  void array() { tag(Tag::kArray); }
  void object() { tag(Tag::kObject); }
  void end() { tag(Tag::kEnd); }
  // The next value of an object (tagged as a string, so that no key reads as the end).
  Values& key(const char* name) {
    tag(Tag::kString);
    text(name, std::strlen(name));
    return *this;
  }
  // A typed array on module memory: valid until memory grows.
  template <class T>
  void view(const T* data, size_t count) {
    static_assert(kElement<T> != 255, "no typed array of this element type");
    tag(Tag::kView);
    tag(Tag(kElement<T>));
    word(uint32_t(reinterpret_cast<uintptr_t>(data)));
    word(uint32_t(count));
  }
  // A typed array that JavaScript keeps.
  template <class T>
  void copy(const T* data, size_t count) {
    static_assert(kElement<T> != 255, "no typed array of this element type");
    tag(Tag::kCopy);
    tag(Tag(kElement<T>));
    word(uint32_t(count));
    bytes(data, count * sizeof(T));
  }
  template <class T>
  void copy(const std::vector<T>& v) {
    copy(v.data(), v.size());
  }
  // An array of numbers.
  template <class Items>
  void numbers(const Items& items) {
    array();
    for (const auto& x : items) number(double(x));
    end();
  }

 private:
  void tag(Tag t) { out_->push_back(uint8_t(t)); }
  void word(uint32_t w) { bytes(&w, sizeof w); }
  void text(const char* s, size_t n) {
    word(uint32_t(n));
    bytes(s, n);
  }
  void bytes(const void* p, size_t n) {
    // resize and copy (not a range insert: that template alone was 700 bytes of the module)
    const size_t at = out_->size();
    out_->resize(at + n);
    if (n) std::memcpy(out_->data() + at, p, n);
  }

  std::vector<uint8_t>* out_;
};

}  // namespace patchwave_wasm
