#include "patchwave/range_coder.h"

namespace patchwave {

// Mirrors RangeEncoder::encode: same bound, same model update. ready() has already
// shifted in the bytes this decision needs, so nothing here can run out of input.
int RangeDecoder::decode(BitModel& model) {
  const uint32_t bound = (range_ >> BitModel::kBits) * model.probabilityOfZero();
  int bit;
  if (code_ < bound) {
    range_ = bound;
    bit = 0;
  } else {
    code_ -= bound;
    range_ -= bound;
    bit = 1;
  }
  model.update(bit);
  return bit;
}

int RangeDecoder::decodeBypass() {
  range_ >>= 1;
  if (code_ >= range_) {
    code_ -= range_;
    return 1;
  }
  return 0;
}

}  // namespace patchwave
