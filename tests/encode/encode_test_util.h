// Shared by the bundle tests: a bumpy, shuffled subdivided icosahedron and its detection.
#pragma once

#include <catch2/catch.hpp>

#include <cmath>

#include "patchwave/metric.h"
#include "patchwave/semi_regular.h"
#include "support/test_meshes.h"

namespace patchwave::test {

// A bumpy sphere with the connectivity of a `levels`-level subdivided icosahedron, shuffled.
inline TriMesh bumpySphere(int levels) {
  TriMesh m = midpointSubdivide(icosahedron(), levels);
  for (Vec3& p : m.positions) {
    const Vec3 u = p.normalized();
    p = u * (1.0 + 0.08 * std::sin(4 * u.x()) * std::sin(3 * u.y() + 1) * std::sin(5 * u.z() + 2));
  }
  return shuffled(m, 11);
}

inline SemiRegularMesh detected(const TriMesh& m) {
  auto sr = detectSubdivision(m);
  REQUIRE(sr.ok());
  REQUIRE(sr->levels > 0);
  return std::move(sr).value();
}

// PSNR of `decoded` against `reference` (surface distance, metric.h).
inline double psnr(const TriMesh& reference, const TriMesh& decoded) {
  auto d = surfaceDistance(reference, decoded);
  REQUIRE(d.ok());
  return d->psnr;
}

}  // namespace patchwave::test
