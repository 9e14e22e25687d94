// Shared by the patch tests: a bumpy subdivided icosahedron and a few partitions of its
// 20 base faces, from the ordinary to the degenerate.
#pragma once

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "hierarchy/hierarchy.h"
#include "patch/patches.h"
#include "support/hierarchy_helpers.h"
#include "support/test_meshes.h"

namespace patchwave::test {

struct NamedPartition {
  std::string name;
  std::vector<uint32_t> patchOfBaseFace;
  uint32_t patches;
};

// Faces by the sign of their centroid's z (two patches), every face its own patch, one
// patch, a patch of one face, and three bands.
inline std::vector<NamedPartition> partitionsOf(const TriMesh& base) {
  const uint32_t F = uint32_t(base.triangles.size());
  std::vector<NamedPartition> out;
  auto centroid = [&](uint32_t f) {
    const Triangle& t = base.triangles[f];
    return (base.positions[t[0]] + base.positions[t[1]] + base.positions[t[2]]) / 3.0;
  };
  NamedPartition halves{"halves", std::vector<uint32_t>(F), 2};
  NamedPartition bands{"bands", std::vector<uint32_t>(F), 3};
  NamedPartition each{"every face a patch", std::vector<uint32_t>(F), F};
  NamedPartition one{"one patch", std::vector<uint32_t>(F, 0), 1};
  NamedPartition single{"one-face patch", std::vector<uint32_t>(F, 0), 2};
  single.patchOfBaseFace[3] = 1;
  for (uint32_t f = 0; f < F; ++f) {
    const double z = centroid(f).z();
    halves.patchOfBaseFace[f] = z > 0;
    bands.patchOfBaseFace[f] = z < -0.3 ? 0 : z < 0.3 ? 1 : 2;
    each.patchOfBaseFace[f] = f;
  }
  return {halves, bands, each, one, single};
}

inline std::vector<Vec3> bumpyPositions(const Hierarchy& h, const TriMesh& base) {
  std::vector<Vec3> p = midpointPositions(h, base.positions);
  for (Vec3& x : p) {
    const Vec3 u = x.normalized();
    x = u * (1.0 + 0.08 * std::sin(4 * u.x()) * std::sin(3 * u.y() + 1) * std::sin(5 * u.z() + 2));
  }
  return p;
}

// The bumpy icosahedron of `levels` levels: base, hierarchy, finest and base positions.
// `baseSplits` quadrisects the base first (on the sphere): 80 faces for 1, where a patch
// of half the faces has faces whose every vertex lies in it alone (settled faces).
struct Bumpy {
  TriMesh base;
  Hierarchy h;
  std::vector<Vec3> p, basePositions;
};
inline Bumpy bumpy(int levels, int baseSplits = 0) {
  Bumpy b{midpointSubdivide(icosahedron(), baseSplits), {}, {}, {}};
  for (Vec3& x : b.base.positions) x.normalize();
  b.h = buildOf(b.base, levels);
  b.p = bumpyPositions(b.h, b.base);
  b.basePositions.assign(b.p.begin(), b.p.begin() + b.h.vertexCount(0));
  return b;
}

inline std::vector<Vec3> randomDetails(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  std::vector<Vec3> d(n);
  for (Vec3& x : d) x = Vec3(u(rng), u(rng), u(rng));
  return d;
}

inline PatchLayout layoutOf(const Hierarchy& h, const NamedPartition& p) {
  auto layout = PatchLayout::build(h, p.patchOfBaseFace, p.patches);
  REQUIRE(layout.ok());
  return std::move(layout).value();
}

// Vertices of the finest faces of patch p.
inline std::vector<uint32_t> patchVertices(const Hierarchy& h, const PatchLayout& layout, uint32_t p) {
  const int L = h.levels();
  std::vector<uint8_t> in(h.vertexCount(L), 0);
  for (uint32_t f = 0; f < h.faceCount(L); ++f)
    if (layout.patchOfBaseFace()[Hierarchy::baseAncestor(L, f)] == p)
      for (const uint32_t v : h.faces(L)[f]) in[v] = 1;
  std::vector<uint32_t> out;
  for (uint32_t v = 0; v < in.size(); ++v)
    if (in[v]) out.push_back(v);
  return out;
}

}  // namespace patchwave::test
