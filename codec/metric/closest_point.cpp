#include "metric/closest_point.h"

#include <algorithm>

namespace patchwave::metric {

namespace {

// Below this value of sin^2 of the angle at `a`, the triangle is treated as its three
// edges: the face-region formulas divide by |ab x ac|^2 and lose all precision there.
constexpr double kDegenerateSin2 = 1e-20;

Vec3 closestPointOnEdges(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 candidates[3] = {closestPointOnSegment(p, a, b), closestPointOnSegment(p, b, c),
                              closestPointOnSegment(p, c, a)};
  int best = 0;
  double bestSquared = (candidates[0] - p).squaredNorm();
  for (int i = 1; i < 3; ++i) {
    const double d = (candidates[i] - p).squaredNorm();
    if (d < bestSquared) bestSquared = d, best = i;
  }
  return candidates[best];
}

}  // namespace

Vec3 closestPointOnSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double length2 = ab.squaredNorm();
  if (!(length2 > 0)) return a;
  const double t = std::clamp((p - a).dot(ab) / length2, 0.0, 1.0);
  return a + t * ab;
}

Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a;
  const double ab2 = ab.squaredNorm(), ac2 = ac.squaredNorm();
  if (!(ab.cross(ac).squaredNorm() > kDegenerateSin2 * ab2 * ac2)) {
    return closestPointOnEdges(p, a, b, c);
  }

  // Each test below is one Voronoi region; the dot products are shared between them.
  // Past the degeneracy test every edge has nonzero length, so no division is by zero.
  const Vec3 ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;

  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;

  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }

  // Inside the face: va, vb, vc are the (unnormalised) barycentric coordinates. Rounding
  // on a nearly flat triangle far from p can spoil their sum; the edges are exact then.
  const double sum = va + vb + vc;
  if (!(sum > 0)) return closestPointOnEdges(p, a, b, c);
  return a + (vb / sum) * ab + (vc / sum) * ac;
}

}  // namespace patchwave::metric
