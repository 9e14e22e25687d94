// K-means (Lloyd's algorithm) with a deterministic start, clusters ordered smooth to rough.
#include <algorithm>
#include <numeric>

#include "segment/segment_stages.h"

namespace patchwave {

KMeansResult kmeans(const std::vector<double>& points, int dims, int k, int maxIterations) {
  KMeansResult r;
  const size_t n = dims > 0 ? points.size() / size_t(dims) : 0;
  k = std::max(k, 1);
  r.label.assign(n, 0);
  r.centre.assign(size_t(k) * dims, 0.0);
  if (n == 0) return r;

  // Start on the diagonal of the bounding box, extremes included: the same data always
  // gives the same clusters, and for k = 2 the two most different points seed them.
  std::vector<double> lo(points.begin(), points.begin() + dims), hi = lo;
  for (size_t p = 0; p < n; ++p)
    for (int d = 0; d < dims; ++d) {
      lo[d] = std::min(lo[d], points[p * dims + d]);
      hi[d] = std::max(hi[d], points[p * dims + d]);
    }
  for (int c = 0; c < k; ++c)
    for (int d = 0; d < dims; ++d)
      r.centre[c * dims + d] = k == 1 ? 0.5 * (lo[d] + hi[d]) : lo[d] + (hi[d] - lo[d]) * c / double(k - 1);

  std::vector<double> sum(size_t(k) * dims);
  std::vector<size_t> count(k);
  bool first = true;
  for (r.iterations = 0; r.iterations < maxIterations; ++r.iterations) {
    bool changed = first;
    first = false;
    for (size_t p = 0; p < n; ++p) {
      int best = 0;
      double bestDistance = 0;
      for (int c = 0; c < k; ++c) {
        double d2 = 0;
        for (int d = 0; d < dims; ++d) {
          const double t = points[p * dims + d] - r.centre[c * dims + d];
          d2 += t * t;
        }
        if (c == 0 || d2 < bestDistance) {  // strict: ties stay with the lower centre
          best = c;
          bestDistance = d2;
        }
      }
      if (r.label[p] != best) changed = true;
      r.label[p] = uint8_t(best);
    }
    if (!changed) break;
    std::fill(sum.begin(), sum.end(), 0.0);
    std::fill(count.begin(), count.end(), 0);
    for (size_t p = 0; p < n; ++p) {
      ++count[r.label[p]];
      for (int d = 0; d < dims; ++d) sum[r.label[p] * dims + d] += points[p * dims + d];
    }
    for (int c = 0; c < k; ++c)
      if (count[c])
        for (int d = 0; d < dims; ++d) r.centre[c * dims + d] = sum[c * dims + d] / double(count[c]);
  }

  // Smoothest first: sort by the sum of the centre's coordinates (stable, so equal
  // centres keep their start order).
  std::vector<int> order(k);
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](int c) {
    return std::accumulate(r.centre.begin() + c * dims, r.centre.begin() + (c + 1) * dims, 0.0);
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key(a) < key(b); });
  std::vector<uint8_t> rank(k);
  std::vector<double> centre(r.centre.size());
  for (int i = 0; i < k; ++i) {
    rank[order[i]] = uint8_t(i);
    std::copy(r.centre.begin() + order[i] * dims, r.centre.begin() + (order[i] + 1) * dims, centre.begin() + i * dims);
  }
  for (uint8_t& l : r.label) l = rank[l];
  r.centre = std::move(centre);
  return r;
}

}  // namespace patchwave
