#include "coding/range_coder.h"

namespace patchwave {

bool RangeDecoder::readyWithPlaceholders(const BitModel* model) {
  // Out of bytes: zeros stand in for the missing ones.
  while (initLeft_ > 0 || range_ < kTop) {
    if (placeholders_ == kMaxPlaceholders) return false;
    if (initLeft_ > 0)
      --initLeft_;
    else
      range_ <<= 8;
    code_ <<= 8;
    ++placeholders_;
  }
  // The true code lies in [code_, code_ + 256^placeholders - 1]. The decision is known
  // if both ends fall on one side of its bound, and only if no end is corrupt (code >=
  // range): a decoder given all the bytes would stop there, so this one must too
  // (found by fuzz_stream_decoder: pieces and whole then decoded different lengths).
  const uint64_t low = code_;
  const uint64_t high = low + ((uint64_t(1) << (8 * placeholders_)) - 1);
  const uint64_t bound = model ? uint64_t(range_ >> BitModel::kBits) * model->probabilityOfZero() : range_ >> 1;
  return high < range_ && (low < bound) == (high < bound);
}

}  // namespace patchwave
