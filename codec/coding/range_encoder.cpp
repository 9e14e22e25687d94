#include <cassert>

#include "coding/range_coder.h"

namespace patchwave {
namespace {
constexpr uint32_t kTop = 1u << 24;
}  // namespace

// The byte above low_'s 24 low bits leaves the register. It may still grow by a carry,
// so it waits in cache_ (with any 0xff bytes after it, which a carry would turn to 0x00)
// until a byte arrives that no carry can reach.
void RangeEncoder::shiftLow() {
  if (uint32_t(low_) < 0xff000000u || (low_ >> 32) != 0) {
    const uint8_t carry = uint8_t(low_ >> 32);
    uint8_t byte = cache_;
    do {
      if (skipFirst_) {
        assert(uint8_t(byte + carry) == 0);  // the code value is below the initial range
        skipFirst_ = false;
      } else {
        out_.push_back(uint8_t(byte + carry));
      }
      byte = 0xff;
    } while (--cacheSize_ != 0);
    cache_ = uint8_t(low_ >> 24);
  }
  ++cacheSize_;
  low_ = (low_ & 0x00ffffffu) << 8;
  ++shifts_;
}

void RangeEncoder::normalize() {
  while (range_ < kTop) {
    range_ <<= 8;
    shiftLow();
  }
}

void RangeEncoder::encode(BitModel& model, int bit) {
  assert(!finished_);
  // The decoder of this decision has shifted exactly as many bytes as the encoder before it.
  shiftsBeforeLast_ = shifts_;
  ++decisions_;
  const uint32_t bound = (range_ >> BitModel::kBits) * model.probabilityOfZero();
  if (bit) {
    low_ += bound;
    range_ -= bound;
  } else {
    range_ = bound;
  }
  model.update(bit);
  normalize();
}

void RangeEncoder::encodeBypass(int bit) {
  assert(!finished_);
  shiftsBeforeLast_ = shifts_;
  ++decisions_;
  range_ >>= 1;
  if (bit) low_ += range_;
  normalize();
}

void RangeEncoder::finish() {
  if (finished_) return;
  finished_ = true;
  // Any value in [low, low + range) decodes the same decisions: take the one with the most
  // trailing zero bits, whose zero bytes the decoder pads by itself after finish().
  const uint64_t last = low_ + range_ - 1;
  for (int bits = 32; bits > 0; --bits) {
    const uint64_t mask = (uint64_t(1) << bits) - 1;
    const uint64_t value = (low_ + mask) & ~mask;
    if (value <= last) {
      low_ = value;
      break;
    }
  }
  const size_t before = out_.size();
  for (int i = 0; i < 5; ++i) shiftLow();
  // Drop trailing zeros of the flush only (at most its 4 register bytes), so that a
  // decoder that needs more than 4 padding bytes knows the stream was cut short.
  size_t drop = 0;
  while (drop < 4 && out_.size() - drop > before && out_[out_.size() - 1 - drop] == 0) ++drop;
  out_.resize(out_.size() - drop);
}

}  // namespace patchwave
