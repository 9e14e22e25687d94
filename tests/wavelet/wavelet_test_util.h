// Meshes and positions the wavelet tests share.
#pragma once

#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <vector>

#include "hierarchy/hierarchy.h"
#include "patchwave/mesh.h"
#include "support/hierarchy_helpers.h"
#include "support/test_meshes.h"

namespace patchwave::wavelet_test {

using test::buildOf;

// Midpoint subdivision with every vertex, coarse ones too, moved by uniform noise of
// `amplitude` times the base's bounding-box diagonal: a surface no filter predicts.
inline std::vector<Vec3> perturbed(const Hierarchy& h, const TriMesh& base, double amplitude, uint32_t seed) {
  std::vector<Vec3> p = midpointPositions(h, base.positions);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-1.0, 1.0);
  const double scale = amplitude * boundingBox(base.positions).diagonal();
  for (Vec3& x : p) x += scale * Vec3(noise(rng), noise(rng), noise(rng));
  return p;
}

// Midpoint subdivision pushed onto the unit sphere: a smooth closed surface.
inline std::vector<Vec3> onUnitSphere(const Hierarchy& h, const TriMesh& base) {
  std::vector<Vec3> p = midpointPositions(h, base.positions);
  for (Vec3& x : p) x.normalize();
  return p;
}

inline double maxDistance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  REQUIRE(a.size() == b.size());
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i] - b[i]).norm());
  return worst;
}

// Small bases that reach the corners of the stencil rules.
inline TriMesh tetrahedron() {  // closed, every vertex of valence 3
  TriMesh m;
  m.positions = {Vec3(1, 1, 1), Vec3(1, -1, -1), Vec3(-1, 1, -1), Vec3(-1, -1, 1)};
  m.triangles = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  return m;
}

inline TriMesh singleTriangle() {  // three boundary corners of valence 2
  TriMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0.2), Vec3(0.3, 1, 0)};
  m.triangles = {{0, 1, 2}};
  return m;
}

inline TriMesh pillow() {  // two faces glued along all three edges: interior valence 2
  TriMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  m.triangles = {{0, 1, 2}, {1, 0, 2}};
  return m;
}

// A planar regular fan: vertex 0 at the centre (interior, valence k) and a k-gon of
// boundary vertices around it, centre lifted to `height`.
inline TriMesh fan(int k, double height = 0) {
  TriMesh m;
  m.positions.push_back(Vec3(0, 0, height));
  for (int i = 0; i < k; ++i) {
    const double t = 2 * M_PI * i / k;
    m.positions.push_back(Vec3(std::cos(t), std::sin(t), 0));
  }
  for (int i = 0; i < k; ++i) m.triangles.push_back({0, uint32_t(1 + i), uint32_t(1 + (i + 1) % k)});
  return m;
}

}  // namespace patchwave::wavelet_test
