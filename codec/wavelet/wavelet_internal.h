// Shared by the wavelet sources: explicit vector arithmetic (fixed evaluation order on
// every target, whatever Eigen's reductions do) and the stencil-level entry points that
// let the transform fetch each edge's stencil once for both prediction and frame.
#pragma once

#include <cmath>

#include "hierarchy/hierarchy.h"
#include "wavelet/transform.h"

namespace patchwave::wavelet_detail {

inline double dot3(const Vec3& u, const Vec3& v) { return u.x() * v.x() + u.y() * v.y() + u.z() * v.z(); }
inline double squaredNorm3(const Vec3& v) { return v.x() * v.x() + v.y() * v.y() + v.z() * v.z(); }
inline Vec3 cross3(const Vec3& u, const Vec3& v) {
  return Vec3(u.y() * v.z() - u.z() * v.y(), u.z() * v.x() - u.x() * v.z(), u.x() * v.y() - u.y() * v.x());
}

// Which vertices a prediction may use (patch coding, patches.h); null: all of them.
struct VertexMask {
  const void* context = nullptr;
  bool (*available)(const void* context, uint32_t vertex) = nullptr;
  bool operator()(uint32_t v) const { return available(context, v); }
};

// With a mask, the stencil's unavailable wings and boundary neighbours must already be
// kNone; a ring holding an unavailable vertex makes its centre count as a boundary
// vertex, and a boundary edge missing one neighbour takes the three-point rule.
Vec3 predictFromStencil(const Hierarchy& hierarchy, int level, const OddStencil& stencil, const Vec3* positions,
                        WaveletFilter filter, PredictionScratch& scratch, StencilRule* rule,
                        const VertexMask* mask = nullptr);

// The eight-point rule of an interior edge (StencilRule kRegular, or kReflectedWings: a
// missing wing across (x, y) of triangle (x, y, z) is reflected, x + y - z).
inline Vec3 eightPointRule(const OddStencil& s, const Vec3* p) {
  const Vec3& a = p[s.a];
  const Vec3& b = p[s.b];
  const Vec3& c = p[s.c];
  const Vec3& d = p[s.d];
  const Vec3 w0 = s.wing[0] != kNone ? p[s.wing[0]] : Vec3(a + c - b);
  const Vec3 w1 = s.wing[1] != kNone ? p[s.wing[1]] : Vec3(b + c - a);
  const Vec3 w2 = s.wing[2] != kNone ? p[s.wing[2]] : Vec3(a + d - b);
  const Vec3 w3 = s.wing[3] != kNone ? p[s.wing[3]] : Vec3(b + d - a);
  return 0.5 * (a + b) + 0.125 * (c + d) - 0.0625 * ((w0 + w1) + (w2 + w3));
}

// predictFromStencil without a mask or a rule asked for, inline where the Butterfly's
// eight-point rule needs nothing more: an interior edge off creases whose endpoints are
// both above the base (valence 6, so no modified stencil) -- most edges of every level.
inline Vec3 predictUnmasked(const Hierarchy& h, int level, const OddStencil& s, const Vec3* p, WaveletFilter filter,
                            PredictionScratch& scratch) {
  const uint32_t baseVertices = h.vertexCount(0);
  if (filter == WaveletFilter::kButterfly && !s.boundary && !s.crease && s.a >= baseVertices && s.b >= baseVertices)
    return eightPointRule(s, p);
  return predictFromStencil(h, level, s, p, filter, scratch, nullptr);
}

// The frames (localFrame's rules) are inline: synthesis computes one for most odd vertices,
// and a call a frame kept the compiler from overlapping one frame's square roots and
// divisions with the next one's.

// Below these squared lengths a direction is numerical noise: the fallbacks take over.
// Compared against unit-scale quantities (sums of unit vectors), so absolute.
inline constexpr double kTinyNormalSquared = 1e-20;
inline constexpr double kTinyCrossSquared = 1e-300;

// Unit normal of triangle (x, y, z), or false if it is degenerate.
inline bool unitNormal(const Vec3& x, const Vec3& y, const Vec3& z, Vec3* out) {
  const Vec3 n = cross3(y - x, z - x);
  const double n2 = squaredNorm3(n);
  if (!(n2 > kTinyCrossSquared) || !std::isfinite(n2)) return false;
  *out = n * (1.0 / std::sqrt(n2));  // one division, not three: frames were a sixth of decoding
  return true;
}

// The frame of a given unit normal with the tangent along b - a (frameFromStencil's rules).
inline Frame frameFromNormal(const Vec3& normal, const Vec3& a, const Vec3& b) {
  // Tangent: the edge direction without its normal part.
  const Vec3 edge = b - a;
  Vec3 tangent = edge - dot3(normal, edge) * normal;
  double t2 = squaredNorm3(tangent);
  if (!(t2 > 1e-20 * squaredNorm3(edge)) || !(t2 > 0)) {
    // The global axis least aligned with the normal (first wins a tie).
    const double ax = std::abs(normal.x()), ay = std::abs(normal.y()), az = std::abs(normal.z());
    const Vec3 axis = ax <= ay && ax <= az ? Vec3::UnitX() : ay <= az ? Vec3::UnitY() : Vec3::UnitZ();
    tangent = axis - dot3(normal, axis) * normal;
    t2 = squaredNorm3(tangent);
  }
  tangent *= 1.0 / std::sqrt(t2);
  return {normal, tangent, cross3(normal, tangent)};
}

// The frame from the stencil's edge (a, b) and opposite corners c, d (kNone on a boundary).
inline Frame frameFromCorners(uint32_t va, uint32_t vb, uint32_t vc, uint32_t vd, const Vec3* p) {
  const Vec3& a = p[va];
  const Vec3& b = p[vb];
  Vec3 n0, n1;
  const bool have0 = unitNormal(a, b, p[vc], &n0);                 // face (a, b, c)
  const bool have1 = vd != kNone && unitNormal(b, a, p[vd], &n1);  // face (b, a, d)
  Vec3 normal = Vec3::UnitZ();
  if (have0 && have1) {
    const Vec3 sum = n0 + n1;
    const double s2 = squaredNorm3(sum);
    normal = s2 > kTinyNormalSquared ? Vec3(sum * (1.0 / std::sqrt(s2))) : n0;  // folded flat: face[0]
  } else if (have0) {
    normal = n0;
  } else if (have1) {
    normal = n1;
  }
  return frameFromNormal(normal, a, b);
}

inline Frame frameFromStencil(const OddStencil& s, const Vec3* p) { return frameFromCorners(s.a, s.b, s.c, s.d, p); }

}  // namespace patchwave::wavelet_detail
