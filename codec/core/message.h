// Messages of text and integers, as Status carries them: str("base chunk: ", n, " bytes")
// gives what "base chunk: " + std::to_string(n) + " bytes" gives. The pieces are put in
// a small array and joined by one function, so that a message costs its caller a few
// stores and a call instead of a temporary string (and its destruction) per piece: the
// decoder's messages are most of its cold code in WebAssembly.
#pragma once

#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <string>
#include <type_traits>

namespace patchwave {

// Text (not copied: it must outlive the call) or an integer, written in decimal.
class MessagePiece {
 public:
  MessagePiece(const char* text) : text_(text), size_(std::strlen(text)) {}          // NOLINT
  MessagePiece(const std::string& text) : text_(text.data()), size_(text.size()) {}  // NOLINT
  template <class T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>, int> = 0>
  MessagePiece(T value)  // NOLINT
      : text_(nullptr), size_(value < 0), value_(value < 0 ? 0 - uint64_t(value) : uint64_t(value)) {}

 private:
  friend std::string joinMessage(std::initializer_list<MessagePiece> pieces);
  const char* text_;
  size_t size_;  // an integer's: 1 when it is negative
  uint64_t value_ = 0;
};

std::string joinMessage(std::initializer_list<MessagePiece> pieces);

template <class... Pieces>
std::string str(const Pieces&... pieces) {
  return joinMessage({MessagePiece(pieces)...});
}

}  // namespace patchwave
