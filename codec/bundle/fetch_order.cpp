// The fetch order: the rate-distortion order of streams a reader derives from the
// truncation tables (and the encoder orders its streams by), and the bytes a budget buys.
#include <algorithm>
#include <cmath>

#include "patchwave/bundle.h"

namespace patchwave {

std::vector<uint64_t> fetchGrants(const BundleIndex& index, uint64_t budget, const std::vector<uint8_t>* allowed) {
  return fetchGrants(index.fetchOrder, index.streamCount(), budget, allowed);
}

std::vector<uint64_t> fetchGrants(const std::vector<FetchStep>& order, uint32_t streams, uint64_t budget,
                                  const std::vector<uint8_t>* allowed) {
  std::vector<uint64_t> grant(streams, 0);
  for (const FetchStep& f : order) {
    if (budget == 0) break;
    if (f.stream >= grant.size() || (allowed && (f.stream >= allowed->size() || !(*allowed)[f.stream]))) continue;
    if (f.bytes <= grant[f.stream]) continue;
    const uint64_t cost = std::min<uint64_t>(f.bytes - grant[f.stream], budget);
    grant[f.stream] += cost;
    budget -= cost;
  }
  return grant;
}

uint64_t fixedBundleBytes(const BundleIndex& index) {
  const ChunkRecord& base = index.chunks[0];
  return base.offset + base.length;
}

namespace {

// The order of n items that std::stable_sort with `less` gives, by a bottom-up merge sort
// of their numbers: one small function where std::stable_sort's instantiation took 4 KB
// of WebAssembly.
template <class Less>
std::vector<uint32_t> stableOrder(size_t n, const Less& less) {
  std::vector<uint32_t> order(n), merged(n);
  for (uint32_t i = 0; i < n; ++i) order[i] = i;
  for (size_t width = 1; width < n; width *= 2) {
    for (size_t lo = 0; lo < n; lo += 2 * width) {
      const size_t mid = std::min(lo + width, n), hi = std::min(lo + 2 * width, n);
      size_t a = lo, b = mid, k = lo;
      while (a < mid && b < hi) merged[k++] = less(order[b], order[a]) ? order[b++] : order[a++];
      while (a < mid) merged[k++] = order[a++];
      while (b < hi) merged[k++] = order[b++];
    }
    order.swap(merged);
  }
  return order;
}

}  // namespace

constexpr int kSubsteps = 8;  // FORMAT.md: the derived fetch order (the powers below take 8)

std::vector<FetchStep> fetchOrderOf(const std::vector<std::vector<std::pair<double, double>>>& points) {
  struct Segment {
    uint32_t stream, bytes;
    double slope;
  };
  // Lower convex hull of (bytes, error) points, from 0 bytes at the first point's error.
  auto hullOf = [](const std::vector<std::pair<double, double>>& pts) {
    std::vector<std::pair<double, double>> hull{{0.0, pts.front().second}};
    for (const auto& q : pts) {
      if (q.first <= hull.back().first) {
        if (q.second < hull.back().second && hull.size() > 1) hull.back().second = q.second;
        continue;
      }
      while (hull.size() >= 2) {
        const auto& a = hull[hull.size() - 2];
        const auto& b = hull.back();
        // Drop b if it lies on or above the chord a-q.
        if ((b.second - a.second) * (q.first - a.first) >= (q.second - a.second) * (b.first - a.first))
          hull.pop_back();
        else
          break;
      }
      hull.push_back(q);
    }
    return hull;
  };
  std::vector<Segment> segments;
  for (uint32_t s = 0; s < points.size(); ++s) {
    const auto& pts = points[s];
    if (pts.empty()) continue;
    // Tables hold few points (about one per doubling of the stream), so whole segments
    // would hand out bytes coarsely. Each hull segment gets kSubsteps - 1 points between
    // its ends, the error falling geometrically (convex, like a bit-plane coder's), and the
    // hull is taken again: streams interleave at an eighth of a segment.
    const std::vector<std::pair<double, double>> coarse = hullOf(pts);
    std::vector<std::pair<double, double>> fine{coarse.front()};
    for (size_t i = 1; i < coarse.size(); ++i) {
      const auto& a = coarse[i - 1];
      const auto& b = coarse[i];
      const double span = b.first - a.first;
      const bool geometric = a.second > 0 && b.second > 0;
      // (e1 / e0)^(k / 8) from square roots and at most two products: IEEE rounds sqrt
      // exactly, so every platform gets the same bits (pow's do not have to agree, and
      // its tables were 5 KB of the WebAssembly module's download).
      const double r = b.second / a.second, r2 = std::sqrt(r), r4 = std::sqrt(r2), r8 = std::sqrt(r4);
      for (int k = 1; k < kSubsteps && span >= 2.0 * kSubsteps; ++k) {
        const double t = double(k) / kSubsteps;
        double power = k & 1 ? r8 : 1;
        if (k & 2) power = k & 1 ? power * r4 : r4;
        if (k & 4) power = k & 3 ? power * r2 : r2;
        const double error = geometric ? a.second * power : a.second + (b.second - a.second) * t;
        fine.push_back({std::floor(a.first + span * t), error});
      }
      fine.push_back(b);
    }
    const std::vector<std::pair<double, double>> hull = hullOf(fine);
    for (size_t i = 1; i < hull.size(); ++i)
      segments.push_back(
          {s, uint32_t(hull[i].first), (hull[i].second - hull[i - 1].second) / (hull[i].first - hull[i - 1].first)});
  }
  std::vector<FetchStep> out;
  for (const uint32_t i :
       stableOrder(segments.size(), [&](uint32_t a, uint32_t b) { return segments[a].slope < segments[b].slope; })) {
    const Segment& g = segments[i];
    if (!out.empty() && out.back().stream == g.stream)
      out.back().bytes = std::max(out.back().bytes, g.bytes);
    else
      out.push_back({g.stream, g.bytes});
  }
  return out;
}

std::vector<FetchStep> derivedFetchOrder(const BundleIndex& index) {
  std::vector<std::vector<std::pair<double, double>>> points(index.streamCount());
  for (uint32_t s = 0; s < index.streamCount(); ++s)
    for (const TruncationRecord& t : index.stream(s).truncation)
      points[s].push_back({double(t.bytes), double(t.rmsError) * double(t.rmsError)});
  return fetchOrderOf(points);
}

}  // namespace patchwave
