// Adaptive binary range coder: 32-bit range, byte-wise carry propagation, adaptive
// probabilities of a 0, and bypass bits at p = 1/2.
//
// The decoder is resumable: it takes bytes in pieces of any size and, before each
// decision, shifts in the bytes that the decision needs. When a byte has not arrived yet
// it says so and keeps its state, so every byte in its code register is a real byte of the
// stream and every decision it has taken is final (no rollback, no speculative padding).
// Only after finish() does it read missing bytes as zeros.
//
// Stream layout: the encoder drops the first byte of the classic layout (always 0), so a
// stream of N decisions starts with the 4 bytes of the code register, and trailing zero
// bytes of the final flush are left out (at most 4; the decoder pads them after finish()).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace patchwave {

// Probability that the next bit is 0, in 1/2^kBits, moved 1/2^shift of the way towards
// each bit seen. Measured on zerotree streams (tests/coding/bench_coding.cpp): 11 bits and
// shift 5 match a two-rate mix (shifts 4 and 7) to within 0.3%. A fresh model adapts
// faster (shift 1, 2, 2, 3 x 4, 4 x 8, then 5: about a rate of 1 / (bits seen + 2), the
// count estimate), so a short stream does not pay ~100 bits a context to learn it: patch
// and seam streams each start their contexts afresh.
struct BitModel {
  static constexpr int kBits = 11;
  static constexpr int kShift = 5;
  static constexpr uint16_t kHalf = 1u << (kBits - 1);
  static constexpr uint8_t kWarm = 15;  // bits after which the shift stays kShift

  uint16_t p = kHalf;
  uint8_t seen = 0;

  uint32_t probabilityOfZero() const { return p; }
  void update(int bit) {
    // The shift for `seen` bits so far: 1, 2, 2, 3 x 4, 4 x 8, then kShift (a table
    // rather than a chain of compares: this runs once a decision).
    static constexpr uint8_t kShiftAfter[kWarm + 1] = {1, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 4, 4, 4, 4, kShift};
    const int shift = kShiftAfter[seen < kWarm ? seen : kWarm];
    if (seen < kWarm) ++seen;
    if (bit)
      p -= p >> shift;
    else
      p += ((1u << kBits) - p) >> shift;
  }
};

class RangeEncoder {
 public:
  RangeEncoder() = default;

  void encode(BitModel& model, int bit);
  void encodeBypass(int bit);
  // Writes out the final bytes; no decision may follow.
  void finish();

  // The length of the shortest prefix of the final stream from which a decoder takes
  // every decision encoded so far (before finish(); a prefix longer than the final
  // stream means the whole stream, finished).
  uint64_t decodablePrefix() const { return decisions_ == 0 ? 0 : 4 + shiftsBeforeLast_; }
  uint64_t decisions() const { return decisions_; }
  // Bytes written so far (final bytes only; carries may still change pending ones).
  const std::vector<uint8_t>& bytes() const { return out_; }
  std::vector<uint8_t> takeBytes() { return std::move(out_); }

 private:
  void shiftLow();
  void normalize();

  uint64_t low_ = 0;  // 33 bits: bit 32 is a carry into the pending bytes
  uint32_t range_ = 0xffffffffu;
  uint8_t cache_ = 0;       // the byte below any pending 0xff bytes
  uint64_t cacheSize_ = 1;  // the cache byte plus pending 0xff bytes
  uint64_t shifts_ = 0;     // bytes shifted out of low_ so far
  uint64_t shiftsBeforeLast_ = 0;
  uint64_t decisions_ = 0;
  bool skipFirst_ = true;  // the first byte of the classic layout is always 0
  bool finished_ = false;
  std::vector<uint8_t> out_;
};

class RangeDecoder {
 public:
  RangeDecoder() = default;

  // The piece of stream to read from next (not copied: it must stay valid until the
  // decoder has said it needs more, or the caller takes the rest with unread()).
  void setInput(const uint8_t* data, size_t size) {
    in_ = data;
    inSize_ = size;
    inPos_ = 0;
  }
  size_t unread() const { return inSize_ - inPos_; }
  const uint8_t* unreadData() const { return in_ + inPos_; }
  // No more bytes will come: missing bytes read as zeros from now on.
  void finish() { finished_ = true; }
  bool finished() const { return finished_; }

  // Makes the next decision decodable: shifts in the bytes it needs. False when a byte
  // has not arrived (state stays consistent; call again after setInput).
  bool ready() {
    // Most decisions need no byte: tested inline, the refill is out of line.
    if (placeholders_ == 0 && initLeft_ == 0 && range_ >= kTop) return true;
    return refill();
  }
  // ready() when a byte may be needed.
  bool refill() {
    if (!fillPlaceholders()) return false;
    while (initLeft_ > 0) {
      int b;
      if (!nextByte(&b)) return false;
      code_ = (code_ << 8) | uint32_t(b);
      --initLeft_;
    }
    while (range_ < kTop) {
      int b;
      if (!nextByte(&b)) return false;
      range_ <<= 8;
      code_ = (code_ << 8) | uint32_t(b);
    }
    return true;
  }
  // Like ready(), but where bytes have not arrived (before finish()) it shifts in
  // placeholders (at most kMaxPlaceholders bytes, the real ones replace them as they
  // come) and answers whether the next decision, coded with `model` (null: a bypass bit),
  // comes out the same whatever those bytes are. A prefix of a stream so decodes about
  // as far as its bytes determine, a few decisions past what ready() allows.
  bool readyFor(const BitModel* model) { return ready() || readyWithPlaceholders(model); }
  // Both only after ready() or readyFor() (with the same model) returned true. Inline:
  // they run once a decision, in the zerotree walk's inner loop.
  // Mirrors RangeEncoder::encode: same bound, same model update. ready() has already
  // shifted in the bytes this decision needs, so nothing here can run out of input.
  int decode(BitModel& model) {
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
  int decodeBypass() {
    range_ >>= 1;
    if (code_ >= range_) {
      code_ -= range_;
      return 1;
    }
    return 0;
  }

  // A valid stream always keeps code < range; garbage soon breaks it.
  bool corrupt() const { return code_ >= range_; }
  uint64_t consumed() const { return consumed_; }  // real bytes shifted in
  uint64_t padded() const { return padded_; }      // zeros read after finish()

 private:
  static constexpr uint32_t kTop = 1u << 24;

  static constexpr int kMaxPlaceholders = 3;

  // readyFor() once ready() said a byte is missing (before finish()).
  bool readyWithPlaceholders(const BitModel* model);

  // Replaces placeholder bytes (the lowest `placeholders_` bytes of code_, shifted in as
  // zeros: every later step only shifted and subtracted, so adding a byte's value at its
  // place gives the exact state). False while some are still missing.
  bool fillPlaceholders() {
    while (placeholders_ > 0) {
      int b;
      if (!nextByte(&b)) return false;
      code_ += uint32_t(b) << (8 * (placeholders_ - 1));
      --placeholders_;
    }
    return true;
  }

  bool nextByte(int* b) {
    if (inPos_ < inSize_) {
      *b = in_[inPos_++];
      ++consumed_;
      return true;
    }
    if (!finished_) return false;
    *b = 0;
    ++padded_;
    return true;
  }

  uint32_t range_ = 0xffffffffu;
  uint32_t code_ = 0;
  int initLeft_ = 4;
  int placeholders_ = 0;
  const uint8_t* in_ = nullptr;
  size_t inSize_ = 0, inPos_ = 0;
  bool finished_ = false;
  uint64_t consumed_ = 0, padded_ = 0;
};

}  // namespace patchwave
