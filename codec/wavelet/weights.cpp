// Modified-Butterfly weights, computed identically on every platform: libm's cos may
// differ in the last bit between glibc and the WebAssembly libc, which would make the
// decoder's positions drift apart, so the cosines are core/trig.h's.
#include <cassert>

#include "core/trig.h"
#include "wavelet/transform.h"

namespace patchwave {

void modifiedButterflyWeights(size_t valence, double* out) {
  assert(valence >= 3);
  const size_t k = valence;
  if (k == 3) {
    out[0] = 5.0 / 12.0;
    out[1] = out[2] = -1.0 / 12.0;
    return;
  }
  if (k == 4) {
    out[0] = 3.0 / 8.0;
    out[1] = out[3] = 0.0;
    out[2] = -1.0 / 8.0;
    return;
  }
  for (size_t j = 0; j < k; ++j) {
    const double c1 = cosTwoPiFraction(int64_t(j), int64_t(k));
    const double c2 = cosTwoPiFraction(int64_t(2 * j), int64_t(k));
    out[j] = ((0.25 + c1) + 0.5 * c2) / double(k);
  }
}

uint32_t* PredictionScratch::ring(int which, size_t n) {
  std::vector<uint32_t>& r = ring_[which];
  if (r.size() < n) r.resize(n < 32 ? 32 : 2 * n);
  return r.data();
}

void PredictionScratch::cacheBaseRings(const Hierarchy& h, int level) {
  const uint32_t baseVertices = h.vertexCount(0);
  ringHierarchy_ = &h;
  ringLevel_ = level;
  ringStart_.assign(baseVertices, kNone);
  ringValence_.assign(baseVertices, 0);
  ringBoundary_.assign(baseVertices, 0);
  rings_.clear();
  // A vertex has at most one neighbour more than faces around it (on a boundary), and
  // base vertices keep their valence at every level: 3 F_0 + V_0 holds every ring.
  rings_.reserve(size_t(3) * h.faceCount(0) + baseVertices);
}

size_t PredictionScratch::baseRing(const Hierarchy& h, int level, uint32_t v, int which, const uint32_t** ring,
                                   bool* boundary) {
  if (ringHierarchy_ != &h || ringLevel_ != level) {  // not cached: walk it
    constexpr size_t kTypical = 32;
    uint32_t* out = this->ring(which, kTypical);
    size_t n = h.oneRing(level, v, out, kTypical, boundary);
    if (n > kTypical) {
      out = this->ring(which, n);
      n = h.oneRing(level, v, out, n, boundary);
    }
    *ring = out;
    return n;
  }
  if (ringStart_[v] == kNone) {
    constexpr size_t kTypical = 32;
    uint32_t* out = this->ring(which, kTypical);
    bool onBoundary = false;
    size_t n = h.oneRing(level, v, out, kTypical, &onBoundary);
    if (n > kTypical) {
      out = this->ring(which, n);
      n = h.oneRing(level, v, out, n, &onBoundary);
    }
    if (rings_.size() + n > rings_.capacity()) {  // not a valid hierarchy: do not cache
      *ring = out;
      *boundary = onBoundary;
      return n;
    }
    ringStart_[v] = uint32_t(rings_.size());
    ringValence_[v] = uint32_t(n);
    ringBoundary_[v] = onBoundary;
    rings_.insert(rings_.end(), out, out + n);
  }
  *ring = rings_.data() + ringStart_[v];
  *boundary = ringBoundary_[v] != 0;
  return ringValence_[v];
}

const double* PredictionScratch::butterflyWeights(size_t valence) {
  if (haveWeights_.size() <= valence) {
    haveWeights_.resize(valence + 1, 0);
    weights_.resize((valence + 1) * valence / 2);
  }
  double* w = weights_.data() + valence * (valence - 1) / 2;
  if (!haveWeights_[valence]) {
    modifiedButterflyWeights(valence, w);
    haveWeights_[valence] = 1;
  }
  return w;
}

}  // namespace patchwave
