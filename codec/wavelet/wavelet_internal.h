// Shared by the wavelet sources: explicit vector arithmetic (fixed evaluation order on
// every target, whatever Eigen's reductions do) and the stencil-level entry points that
// let the transform fetch each edge's stencil once for both prediction and frame.
#pragma once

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
Frame frameFromStencil(const OddStencil& stencil, const Vec3* positions);
// The same from the stencil's edge (a, b) and opposite corners c, d (kNone on a boundary).
Frame frameFromCorners(uint32_t a, uint32_t b, uint32_t c, uint32_t d, const Vec3* positions);
// The frame of a given unit normal with the tangent along b - a (frameFromStencil's rules).
Frame frameFromNormal(const Vec3& normal, const Vec3& a, const Vec3& b);

}  // namespace patchwave::wavelet_detail
