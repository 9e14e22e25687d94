// Zerotree encoder: precomputes, per component, the highest significant plane below each
// set (D(e): all descendants, L(e): all but the children) bottom-up, then runs the shared
// walk with a policy that encodes the true bit of every decision.
#include <algorithm>
#include <cmath>
#include <string>

#include "zerotree_walker.h"

namespace patchwave {
namespace zerotree_detail {
namespace {

inline int topBit(uint32_t v) {
  int n = -1;
  for (; v != 0; v >>= 1) ++n;
  return n;
}
inline uint32_t magnitude(int32_t q) { return q < 0 ? uint32_t(-int64_t(q)) : uint32_t(q); }

class EncoderIO {
 public:
  EncoderIO(const State& s, const QuantizedDetails& d, const ZerotreeOptions& options,
            const std::array<std::vector<int8_t>, 3>& topD, const std::array<std::vector<int8_t>, 3>& topL,
            const std::function<void(const TruncationPoint&, const ZerotreeView&)>& observer)
      : s_(s), d_(d), options_(options), topD_(topD), topL_(topL), observer_(observer) {
    for (int c = 0; c < 3; ++c)
      weight_[c] = std::ldexp(d.params.step * d.params.step, c == 0 ? -2 * d.params.normalShift : 0);
  }

  bool ready(const BitModel*) {
    if (rc_.decodablePrefix() >= lastPointPrefix_ + options_.pointSpacing) addPoint();
    return true;
  }

  int decide(Kind kind, int c, uint32_t k, int n, BitModel* model) {
    int bit = 0;
    switch (kind) {
      case Kind::kCoefSig:
      case Kind::kChildSig:
        bit = (magnitude(d_.q[c][k]) >> n) != 0;
        break;
      case Kind::kSign:
        bit = d_.q[c][k] < 0;
        break;
      case Kind::kSetA:
        bit = topD_[c][k] >= n;
        break;
      case Kind::kSetB:
        bit = topL_[c][k] >= n;
        break;
      case Kind::kRefine:
        bit = (magnitude(d_.q[c][k]) >> n) & 1;
        break;
    }
    if (model && options_.firstBits && model->seen < BitModel::kWarm)
      ++(*options_.firstBits)[size_t(model - s_.models.data())][bit];
    if (model)
      rc_.encode(*model, bit);
    else
      rc_.encodeBypass(bit);
    return bit;
  }

  // Expected squared error of a coefficient known to lie in an interval of width W,
  // reconstructed at its midpoint: W^2 / 12. Each step below is <= 0, so the estimate
  // never increases (rounding of x + negative is monotone).
  void significant(int c, uint32_t k, int n) {
    const double x = exact(c, k);
    const double delta = weight(c) * (std::ldexp(1.0, 2 * n) / 12 - x * x);
    error_ = std::max(0.0, error_ + std::min(0.0, delta));
  }
  void refined(int c, uint32_t, int n) { error_ = std::max(0.0, error_ - weight(c) * std::ldexp(1.0, 2 * n) / 4); }
  void passEnd() { addPoint(); }

  void setInitialError(double e) { error_ = e; }
  double exact(int c, uint32_t k) const {
    if (!d_.scaled[c].empty()) return d_.scaled[c][k];
    const int32_t q = d_.q[c][k];
    return q == 0 ? 0.0 : q > 0 ? q + 0.5 : q - 0.5;
  }
  // A component's weight: (step 2^j / s_c)^2 4^-j = (step / s_c)^2, quantised units
  // squared to world units squared, times the area a detail of level j moves (~4^-j of a
  // level-0 one), so the estimate follows the surface distance; the same at every level.
  // Unweighted world units overrated fine levels up to 4^(L-1)-fold and skewed the byte
  // split between patch streams: horse rule 1 at 1.5 b/v 75.3 -> 76.7 dB, rule 2 76.4 ->
  // 77.2 dB (global unchanged, 78.3 dB).
  double weight(int c) const { return weight_[c]; }

  void addPoint() {
    TruncationPoint p;
    p.bytes = ZerotreeDecoder::kHeaderSize + rc_.decodablePrefix();
    p.decisions = s_.decisions;
    p.error = error_;
    p.plane = std::max(0, s_.cursor.plane);
    lastPointPrefix_ = rc_.decodablePrefix();
    if (!points_.empty() && points_.back().decisions == p.decisions) return;
    points_.push_back(p);
    if (observer_) observer_(p, ZerotreeView(s_));
  }

  RangeEncoder& range() { return rc_; }
  std::vector<TruncationPoint>& points() { return points_; }
  double error() const { return error_; }

 private:
  const State& s_;
  const QuantizedDetails& d_;
  std::array<double, 3> weight_{};
  const ZerotreeOptions& options_;
  const std::array<std::vector<int8_t>, 3>& topD_;
  const std::array<std::vector<int8_t>, 3>& topL_;
  const std::function<void(const TruncationPoint&, const ZerotreeView&)>& observer_;
  RangeEncoder rc_;
  double error_ = 0;
  uint64_t lastPointPrefix_ = 0;
  std::vector<TruncationPoint> points_;
};

}  // namespace
}  // namespace zerotree_detail

StatusOr<ZerotreeStream> encodeZerotree(
    const Hierarchy& hierarchy, const std::vector<uint32_t>& roots, const QuantizedDetails& details,
    const ZerotreeOptions& options, const std::function<void(const TruncationPoint&, const ZerotreeView&)>& observer) {
  auto tree = buildCoefficientTree(hierarchy, roots, {}, true);
  if (!tree.ok()) return tree.status();
  const uint32_t count = tree->coefficientCount;
  for (int c = 0; c < 3; ++c) {
    if (details.q[c].size() != count)
      return InvalidArgument("encodeZerotree: component " + std::to_string(c) + " has " +
                             std::to_string(details.q[c].size()) + " values for " + std::to_string(count) +
                             " coefficients");
    if (!details.scaled[c].empty() && details.scaled[c].size() != count)
      return InvalidArgument("encodeZerotree: scaled values do not match the coefficients");
  }
  // Gather the tree's values into node order.
  QuantizedDetails local;
  local.params = details.params;
  for (int c = 0; c < 3; ++c) {
    local.q[c].resize(tree->size());
    if (!details.scaled[c].empty()) local.scaled[c].resize(tree->size());
    for (uint32_t i = 0; i < tree->size(); ++i) {
      local.q[c][i] = details.q[c][tree->coefficient[i]];
      if (!details.scaled[c].empty()) local.scaled[c][i] = details.scaled[c][tree->coefficient[i]];
    }
  }
  return encodeZerotree(*tree, local, options, observer);
}

StatusOr<ZerotreeStream> encodeZerotree(
    const CoefficientTree& treeIn, const QuantizedDetails& details, const ZerotreeOptions& options,
    const std::function<void(const TruncationPoint&, const ZerotreeView&)>& observer) {
  using namespace zerotree_detail;
  State s;
  PW_RETURN_IF_ERROR(initState(&treeIn, &s));  // the tree outlives this call
  const uint32_t count = treeIn.size();
  for (int c = 0; c < 3; ++c) {
    if (details.q[c].size() != count)
      return InvalidArgument("encodeZerotree: component " + std::to_string(c) + " has " +
                             std::to_string(details.q[c].size()) + " values for " + std::to_string(count) + " nodes");
    if (!details.scaled[c].empty() && details.scaled[c].size() != count)
      return InvalidArgument("encodeZerotree: scaled values do not match the nodes");
  }
  if (options.order != PassOrder::kPassMajor && options.order != PassOrder::kComponentMajor)
    return InvalidArgument("encodeZerotree: unknown pass order");
  if (options.contexts != ContextMode::kFull && options.contexts != ContextMode::kPerKind &&
      options.contexts != ContextMode::kSingle && options.contexts != ContextMode::kPrimed)
    return InvalidArgument("encodeZerotree: unknown context mode");

  // Nodes are numbered parents first: reverse order is bottom-up.
  std::vector<uint32_t> nodes(count);
  for (uint32_t i = 0; i < count; ++i) nodes[i] = i;

  // Highest significant plane of each coefficient, of D(e) and of L(e), bottom-up.
  std::array<std::vector<int8_t>, 3> topD, topL;
  std::array<int, 3> planes{};
  for (int c = 0; c < 3; ++c) {
    topD[c].assign(count, -1);
    topL[c].assign(count, -1);
    int top = -1;
    for (auto it = nodes.rbegin(); it != nodes.rend(); ++it) {
      const uint32_t k = *it;
      const uint32_t m = magnitude(details.q[c][k]);
      if (m >= (uint32_t(1) << (kMaxPlanes - 1)))
        return InvalidArgument("encodeZerotree: coefficient " + std::to_string(k) + " needs more than " +
                               std::to_string(kMaxPlanes) + " planes");
      top = std::max(top, topBit(m));
      uint32_t child[4];
      const int n = childrenOf(s, k, levelOf(s, k), child);
      int8_t d = -1, l = -1;
      for (int i = 0; i < n; ++i) {
        const int8_t below = topD[c][child[i]];
        d = std::max({d, below, int8_t(topBit(magnitude(details.q[c][child[i]])))});
        l = std::max(l, below);
      }
      topD[c][k] = d;
      topL[c][k] = l;
    }
    planes[c] = top + 1;
  }

  startStream(&s, planes, options.order, options.contexts);
  EncoderIO io(s, details, options, topD, topL, observer);
  double initial = 0;
  for (const uint32_t k : nodes)
    for (int c = 0; c < 3; ++c) {
      const double x = io.exact(c, k);
      initial += io.weight(c) * x * x;
    }
  io.setInitialError(initial);
  io.addPoint();  // the header alone: nothing decoded yet
  walk(s, io);
  io.addPoint();

  ZerotreeStream out;
  out.planes = planes;
  out.bytes.push_back(uint8_t(1 | (uint8_t(options.order) << 4) | (uint8_t(options.contexts) << 5)));
  for (int c = 0; c < 3; ++c) out.bytes.push_back(uint8_t(planes[c]));
  io.range().finish();
  const std::vector<uint8_t>& body = io.range().bytes();
  out.bytes.insert(out.bytes.end(), body.begin(), body.end());
  out.points = std::move(io.points());
  // Points past the trimmed end mean the whole stream; the last point is the whole stream.
  for (TruncationPoint& p : out.points) p.bytes = std::min<uint64_t>(p.bytes, out.bytes.size());
  out.points.back().bytes = out.bytes.size();
  return out;
}

}  // namespace patchwave
