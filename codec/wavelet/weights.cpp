// Modified-Butterfly weights, computed identically on every platform: libm's cos may
// differ in the last bit between glibc and the WebAssembly libc, which would make the
// decoder's positions drift apart. So the angle is reduced exactly, in integers, to
// [0, pi/4], where a Taylor polynomial in Horner form (+ and * only) is accurate to an ulp.
#include <cassert>

#include "wavelet/transform.h"

namespace patchwave {
namespace {

constexpr double kQuarterPi = 0x1.921fb54442d18p-1;  // pi / 4, correctly rounded
constexpr int kTerms = 11;                           // x^20/20! < 1e-21 on [0, pi/4]

// Taylor coefficients 1/(2i)! (cosine) and 1/(2i+1)! (sine) with alternating signs, by
// division, so that no decimal literal has to be trusted.
struct Taylor {
  double cosine[kTerms], sine[kTerms];
  Taylor() {
    double c = 1.0, s = 1.0;
    for (int i = 0; i < kTerms; ++i) {
      cosine[i] = c;
      sine[i] = s;
      c = -c / double((2 * i + 1) * (2 * i + 2));
      s = -s / double((2 * i + 2) * (2 * i + 3));
    }
  }
};

const Taylor& taylor() {
  static const Taylor t;
  return t;
}

// cos x and sin x for x in [0, pi/4].
double cosSmall(double x) {
  const double x2 = x * x;
  const Taylor& t = taylor();
  double r = t.cosine[kTerms - 1];
  for (int i = kTerms - 2; i >= 0; --i) r = t.cosine[i] + x2 * r;
  return r;
}

double sinSmall(double x) {
  const double x2 = x * x;
  const Taylor& t = taylor();
  double r = t.sine[kTerms - 1];
  for (int i = kTerms - 2; i >= 0; --i) r = t.sine[i] + x2 * r;
  return x * r;
}

}  // namespace

double cosTwoPiFraction(int64_t numerator, int64_t denominator) {
  assert(denominator > 0 && denominator <= (int64_t(1) << 40));
  int64_t n = numerator % denominator;
  if (n < 0) n += denominator;
  // The angle is (pi/4) * q / d with q = 8n in [0, 8d): fold it by the symmetries of cos
  // into [0, d] while keeping q an exact integer.
  const int64_t d = denominator;
  int64_t q = 8 * n;
  if (q > 4 * d) q = 8 * d - q;  // cos(2 pi - x) = cos x
  double sign = 1.0;
  if (q > 2 * d) {  // cos(pi - x) = -cos x
    q = 4 * d - q;
    sign = -1.0;
  }
  if (q > d) {  // cos(pi/2 - x) = sin x
    const double x = kQuarterPi * (double(2 * d - q) / double(d));
    return sign * sinSmall(x);
  }
  const double x = kQuarterPi * (double(q) / double(d));
  return sign * cosSmall(x);
}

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
