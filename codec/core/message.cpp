#include "core/message.h"

namespace patchwave {

std::string joinMessage(std::initializer_list<MessagePiece> pieces) {
  std::string out;
  for (const MessagePiece& p : pieces) {
    if (p.text_) {
      out.append(p.text_, p.size_);
      continue;
    }
    char digits[21];
    char* end = digits + sizeof digits;
    char* d = end;
    uint64_t v = p.value_;
    do {
      *--d = char('0' + v % 10);
      v /= 10;
    } while (v != 0);
    if (p.size_) *--d = '-';
    out.append(d, size_t(end - d));
  }
  return out;
}

}  // namespace patchwave
