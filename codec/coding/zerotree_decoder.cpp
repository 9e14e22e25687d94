// Zerotree decoder: the shared walk over a policy that decodes each bit. The walk stops
// before any decision that the bytes arrived so far do not determine; feed() resumes it
// there.
#include <string>

#include "core/message.h"
#include "zerotree_walker.h"

namespace patchwave {
namespace zerotree_detail {
namespace {

class DecoderIO {
 public:
  explicit DecoderIO(RangeDecoder& rc) : rc_(rc) {}

  // Ready for a decision coded with `model` (null: bypass): its bytes are there, or the
  // missing ones cannot change it.
  bool ready(const BitModel* model) {
    if (broken_) return false;
    if (!rc_.readyFor(model)) return false;
    // A valid stream keeps code < range and never needs more than the (at most 4)
    // trailing zeros the encoder left out.
    if (rc_.corrupt() || rc_.padded() > 4) {
      broken_ = true;
      return false;
    }
    return true;
  }
  int decide(Kind, int, uint32_t, int, BitModel* model) { return model ? rc_.decode(*model) : rc_.decodeBypass(); }
  void significant(int, uint32_t, int) {}
  void refined(int, uint32_t, int) {}
  void passEnd() {}

  bool broken() const { return broken_; }

 private:
  RangeDecoder& rc_;
  bool broken_ = false;
};

}  // namespace
}  // namespace zerotree_detail

StatusOr<ZerotreeDecoder> ZerotreeDecoder::create(const Hierarchy& hierarchy, const std::vector<uint32_t>& roots) {
  auto tree = buildCoefficientTree(hierarchy, roots, {}, true);
  if (!tree.ok()) return tree.status();
  auto own = std::make_shared<const CoefficientTree>(std::move(tree).value());
  auto d = create(*own);
  if (d.ok()) d->ownTree_ = std::move(own);  // the state's pointer stays valid: the tree does not move
  return d;
}

StatusOr<ZerotreeDecoder> ZerotreeDecoder::create(const CoefficientTree& tree) {
  ZerotreeDecoder d;
  PW_RETURN_IF_ERROR(zerotree_detail::initState(&tree, &d.state_));
  return d;
}

StatusOr<ZerotreeDecoder> ZerotreeDecoder::create(const CoefficientTree& tree, const std::array<uint8_t, 4>& header) {
  static_assert(sizeof(header) == kHeaderSize, "a stream header is kHeaderSize bytes");
  auto d = create(tree);
  if (d.ok()) PW_RETURN_IF_ERROR(d->feed(header.data(), header.size()));
  return d;
}

Status ZerotreeDecoder::parseHeader() {
  const uint8_t format = header_[0];
  if ((format & 0x0f) != 1) return FormatError(str("zerotree stream: unknown version ", format & 0x0f));
  if (format & 0x80) return FormatError("zerotree stream: reserved header bit set");
  const int contexts = (format >> 5) & 3;  // every value is a mode
  std::array<int, 3> planes{};
  for (int c = 0; c < 3; ++c) {
    planes[c] = header_[1 + c];
    if (planes[c] > kMaxPlanes)
      return FormatError(
          str("zerotree stream: component ", c, " claims ", planes[c], " bit-planes (at most ", kMaxPlanes, ")"));
  }
  zerotree_detail::startStream(&state_, planes, PassOrder((format >> 4) & 1), ContextMode(contexts));
  return Status::Ok();
}

std::array<int, 3> ZerotreeDecoder::planes() const {
  std::array<int, 3> p{};
  for (int c = 0; c < 3; ++c) p[c] = state_.component[c].topPlane + 1;
  return p;
}

Status ZerotreeDecoder::decode() {
  zerotree_detail::DecoderIO io(range_);
  zerotree_detail::walk(state_, io);
  if (io.broken())
    return FormatError(range_.corrupt() ? "zerotree stream: corrupt (code outside the range)"
                                        : "zerotree stream: ends before its last decision");
  return Status::Ok();
}

// Unread bytes remain only when a decision limit (or the end of the stream) stopped the
// walk; keep them for the next call unless the stream is complete.
void ZerotreeDecoder::keepUnread() {
  if (range_.unread() > 0 && !done()) {
    std::vector<uint8_t> rest(range_.unreadData(), range_.unreadData() + range_.unread());
    held_.swap(rest);
  } else {
    held_.clear();
  }
  range_.setInput(nullptr, 0);
}

Status ZerotreeDecoder::feed(const uint8_t* data, size_t size) {
  if (!status_.ok()) return status_;
  if (range_.finished()) return InvalidArgument("zerotree stream: feed() after finish()");
  while (headerSize_ < kHeaderSize && size > 0) {
    header_[headerSize_++] = *data++;
    --size;
    if (headerSize_ == kHeaderSize) {
      status_ = parseHeader();
      if (!status_.ok()) return status_;
    }
  }
  if (!headerRead()) return status_;
  if (!held_.empty()) {
    held_.insert(held_.end(), data, data + size);
    range_.setInput(held_.data(), held_.size());
  } else {
    range_.setInput(data, size);
  }
  status_ = decode();
  keepUnread();
  return status_;
}

Status ZerotreeDecoder::finish() {
  if (!status_.ok()) return status_;
  if (!headerRead()) {
    status_ = FormatError(str("zerotree stream: ", headerSize_, " bytes, shorter than its header"));
    return status_;
  }
  range_.finish();
  range_.setInput(held_.data(), held_.size());
  status_ = decode();
  keepUnread();
  return status_;
}

size_t ZerotreeDecoder::memoryBytes() const {
  size_t bytes = sizeof(*this) + held_.capacity();
  for (const auto& cs : state_.component)
    bytes += (cs.lip.capacity() + cs.lis.capacity() + cs.lsp.capacity() + cs.mag.capacity()) * 4 + cs.plane.capacity();
  return bytes;
}

}  // namespace patchwave
