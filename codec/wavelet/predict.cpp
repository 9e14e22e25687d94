// Prediction of odd vertices: the modified Butterfly (with the four-point rule along
// boundaries) and the midpoint. The rule choice is documented at StencilRule.
#include "wavelet/transform.h"
#include "wavelet_internal.h"

namespace patchwave {
namespace wavelet_detail {
namespace {

bool isExtraordinary(size_t valence, bool boundary) { return !boundary && valence >= 3 && valence != 6; }

// 3/4 v + sum_j s_j e_j with the ring rotated to start at the other endpoint `w`.
// Returns false if w is not in the ring (cannot happen on a valid hierarchy).
bool modifiedStencil(const Vec3* p, uint32_t v, uint32_t w, const uint32_t* ring, size_t k, PredictionScratch& scratch,
                     Vec3* out) {
  size_t start = 0;
  while (start < k && ring[start] != w) ++start;
  if (start == k) return false;
  const double* s = scratch.butterflyWeights(k);
  Vec3 sum = kButterflyCenterWeight * p[v];
  for (size_t j = 0, i = start; j < k; ++j) {
    sum += s[j] * p[ring[i]];
    if (++i == k) i = 0;
  }
  *out = sum;
  return true;
}

}  // namespace

Vec3 predictFromStencil(const Hierarchy& h, int level, const OddStencil& s, const Vec3* p, WaveletFilter filter,
                        PredictionScratch& scratch, StencilRule* rule, const VertexMask* mask) {
  StencilRule used = StencilRule::kMidpoint;
  Vec3 result;
  const Vec3& a = p[s.a];
  const Vec3& b = p[s.b];
  if (filter == WaveletFilter::kLinear) {
    result = 0.5 * (a + b);
  } else if (s.boundary || s.crease) {
    // A loop of three boundary vertices still has four (repeated) points; only the
    // degenerate before == b / after == a leaves no curve to follow.
    if ((mask || s.crease) && (s.before == kNone) != (s.after == kNone) && s.before != s.b && s.after != s.a) {
      // A patch border cuts the boundary curve on one side, or a crease chain ends at a
      // corner: quadratic through the three points there are.
      result = s.before == kNone ? Vec3(0.375 * a + 0.75 * b - 0.125 * p[s.after])
                                 : Vec3(0.375 * b + 0.75 * a - 0.125 * p[s.before]);
      used = StencilRule::kFourPoint;
    } else if (s.before == kNone || s.after == kNone || s.before == s.b || s.after == s.a) {
      result = 0.5 * (a + b);
    } else {
      result = 0.5625 * (a + b) - 0.0625 * (p[s.before] + p[s.after]);
      used = StencilRule::kFourPoint;
    }
  } else {
    // Only base vertices can be extraordinary: an odd vertex of any level has valence 6
    // inside the surface and lies on its boundary otherwise, so its ring (and the mask
    // over it) cannot change the rule. The rings of base vertices only are walked, once a level
    // (PredictionScratch::baseRing).
    const uint32_t baseVertices = h.vertexCount(0);
    bool boundaryA = false, boundaryB = false;
    const uint32_t *ringA = nullptr, *ringB = nullptr;
    const size_t ka = s.a < baseVertices ? scratch.baseRing(h, level, s.a, 0, &ringA, &boundaryA) : 0;
    const size_t kb = s.b < baseVertices ? scratch.baseRing(h, level, s.b, 1, &ringB, &boundaryB) : 0;
    boundaryA |= s.creaseA;  // a crease parts the ring in two sides
    boundaryB |= s.creaseB;
    if (mask) {
      // A centre whose ring the patch does not hold entirely is a border vertex.
      for (size_t i = 0; i < ka && !boundaryA; ++i) boundaryA = !(*mask)(ringA[i]);
      for (size_t i = 0; i < kb && !boundaryB; ++i) boundaryB = !(*mask)(ringB[i]);
    }
    const bool exA = isExtraordinary(ka, boundaryA), exB = isExtraordinary(kb, boundaryB);
    Vec3 fromA, fromB;
    const bool okA = exA && modifiedStencil(p, s.a, s.b, ringA, ka, scratch, &fromA);
    const bool okB = exB && modifiedStencil(p, s.b, s.a, ringB, kb, scratch, &fromB);
    if (okA && okB) {
      result = 0.5 * (fromA + fromB);
      used = StencilRule::kTwoExtraordinary;
    } else if (okA || okB) {
      result = okA ? fromA : fromB;
      used = StencilRule::kExtraordinary;
    } else {
      result = eightPointRule(s, p);
      const bool complete = s.wing[0] != kNone && s.wing[1] != kNone && s.wing[2] != kNone && s.wing[3] != kNone;
      used = complete ? StencilRule::kRegular : StencilRule::kReflectedWings;
    }
  }
  if (rule) *rule = used;
  return result;
}

}  // namespace wavelet_detail

Vec3 predict(const Hierarchy& h, int level, uint32_t edge, const Vec3* positions, WaveletFilter filter,
             PredictionScratch& scratch, StencilRule* rule) {
  return wavelet_detail::predictFromStencil(h, level, h.stencil(level, edge), positions, filter, scratch, rule);
}

}  // namespace patchwave
