// Exact closest point on a triangle to a point in space.
#pragma once

#include "patchwave/mesh.h"

namespace patchwave::metric {

// The point of triangle (a, b, c) nearest to p, found by testing which Voronoi region
// of the triangle (three vertices, three edges, the face) contains p. Degenerate
// triangles (repeated or collinear corners) are treated as the union of their edges, so
// the answer is always finite and exact up to rounding.
Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// The point of segment [a, b] nearest to p; a point when a == b.
Vec3 closestPointOnSegment(const Vec3& p, const Vec3& a, const Vec3& b);

inline double squaredDistanceToTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return (closestPointOnTriangle(p, a, b, c) - p).squaredNorm();
}

}  // namespace patchwave::metric
