// Per-level Gaussian normalisation of coefficient magnitudes (and polar angles), and
// their transfer from edges to vertices.
#include <algorithm>
#include <cmath>

#include "segment/segment_stages.h"

namespace patchwave {

std::vector<double> normalizeLevel(const std::vector<double>& values, double trimSigmas) {
  std::vector<double> out(values.size(), 0.0);
  if (values.empty()) return out;
  double sum = 0, lo = values[0], hi = values[0];
  for (double x : values) {
    sum += x;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  const double mean = sum / double(values.size());
  double var = 0;
  for (double x : values) var += (x - mean) * (x - mean);
  const double sigma = std::sqrt(var / double(values.size()));
  // The confidence interval, but never wider than the data: without outliers the
  // whole [0, 1] range is used.
  const double a = std::max(lo, mean - trimSigmas * sigma);
  const double b = std::min(hi, mean + trimSigmas * sigma);
  if (!(b > a)) return out;
  for (size_t i = 0; i < values.size(); ++i) out[i] = (std::clamp(values[i], a, b) - a) / (b - a);
  return out;
}

std::vector<std::vector<double>> normalizedMagnitudes(const Hierarchy& h, const std::vector<Vec3>& details,
                                                      double trimSigmas, std::vector<std::vector<double>>* angles) {
  std::vector<std::vector<double>> magnitudes(h.levels());
  if (angles) angles->assign(h.levels(), {});
  for (int j = 0; j < h.levels(); ++j) {
    const size_t offset = detailOffset(h, j), n = h.edgeCount(j);
    std::vector<double> m(n), a(angles ? n : 0);
    for (size_t e = 0; e < n; ++e) {
      const Vec3& d = details[offset + e];
      m[e] = d.norm();
      // Angle with the normal line (component 0 of the local frame), in [0, pi/2]: a
      // detail along -n is as "normal" as one along +n. 0 for a zero detail.
      if (angles) a[e] = m[e] > 0 ? std::atan2(std::hypot(d.y(), d.z()), std::abs(d.x())) : 0.0;
    }
    magnitudes[j] = normalizeLevel(m, trimSigmas);
    if (angles) (*angles)[j] = normalizeLevel(a, trimSigmas);
  }
  return magnitudes;
}

std::vector<double> vertexValues(const Hierarchy& h, int level, const std::vector<double>& edgeValues) {
  const uint32_t nv = h.vertexCount(level);
  std::vector<double> sum(nv, 0.0);
  std::vector<uint32_t> count(nv, 0);
  for (uint32_t e = 0; e < h.edgeCount(level); ++e)
    for (uint32_t v : h.edge(level, e).vertex) {
      sum[v] += edgeValues[e];
      ++count[v];
    }
  for (uint32_t v = 0; v < nv; ++v)
    if (count[v]) sum[v] /= double(count[v]);
  return sum;
}

}  // namespace patchwave
