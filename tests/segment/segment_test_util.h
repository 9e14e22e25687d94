// Meshes and checks the segmentation tests share.
#pragma once

#include <catch2/catch.hpp>

#include <random>
#include <vector>

#include "hierarchy/hierarchy.h"
#include "patchwave/mesh.h"
#include "segment/segment_stages.h"
#include "support/hierarchy_helpers.h"
#include "support/test_meshes.h"

namespace patchwave::segment_test {

using test::buildOf;

// An icosahedron split `splits` times, on the unit sphere: a base of 20 * 4^splits faces.
inline TriMesh icosphere(int splits) {
  const TriMesh ico = test::icosahedron();
  const Hierarchy h = buildOf(ico, splits);
  TriMesh m;
  m.positions = midpointPositions(h, ico.positions);
  for (Vec3& p : m.positions) p.normalize();
  m.triangles = h.faces(splits);
  return m;
}

// Finest positions of `h` over `base` on the unit sphere; vertices that appear at level
// `fromLevel` or later with z > capZ are moved radially by uniform noise of `amplitude`:
// a cap that is rough at the fine levels only, on an otherwise smooth sphere.
inline std::vector<Vec3> roughCapSphere(const Hierarchy& h, const TriMesh& base, double capZ, int fromLevel,
                                        double amplitude, uint32_t seed) {
  std::vector<Vec3> p = midpointPositions(h, base.positions);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (uint32_t v = 0; v < p.size(); ++v) {
    p[v].normalize();
    const double r = u(rng);  // drawn for every vertex, so the noise does not depend on capZ
    if (h.vertexLevel(v) >= fromLevel && p[v].z() > capZ) p[v] *= 1.0 + amplitude * r;
  }
  return p;
}

inline Vec3 centroid(const TriMesh& m, uint32_t f) {
  const Triangle& t = m.triangles[f];
  return (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0;
}

// Patches cover every base face once and each is edge-connected. Without merging, each
// has its faces' cluster and no shared edge joins two patches of one cluster (they would
// be one patch); with merging (step 8), every patch that has a neighbour holds at least
// the threshold's faces; with cutting (step 9), neighbours may share a cluster.
inline void checkPatches(const Hierarchy& h, const Partition& p) {
  const uint32_t nf = h.faceCount(0);
  REQUIRE(p.patchOfBaseFace.size() == nf);
  std::vector<size_t> size(p.patchCount(), 0);
  for (uint32_t f = 0; f < nf; ++f) {
    REQUIRE(p.patchOfBaseFace[f] < p.patchCount());
    ++size[p.patchOfBaseFace[f]];
    if (p.stats.mergedRegions == 0) REQUIRE(p.clusterOfBaseFace(f) == p.faceCluster[0][f]);
  }
  if (p.stats.mergedRegions > 0 && p.patchCount() > 1)
    for (size_t s : size) CHECK(s >= p.stats.minPatchFaces);
  for (size_t s : size) CHECK(s > 0);
  for (uint32_t id = 0; id < p.patchCount(); ++id) {
    uint32_t start = kNone;
    for (uint32_t f = 0; f < nf && start == kNone; ++f)
      if (p.patchOfBaseFace[f] == id) start = f;
    std::vector<bool> seen(nf, false);
    std::vector<uint32_t> stack{start};
    seen[start] = true;
    size_t reached = 1;
    while (!stack.empty()) {
      const uint32_t f = stack.back();
      stack.pop_back();
      for (uint32_t e : h.faceEdges(0, f)) {
        const uint32_t g = h.otherFace(0, e, f);
        if (g != kNone && !seen[g] && p.patchOfBaseFace[g] == id) {
          seen[g] = true;
          ++reached;
          stack.push_back(g);
        }
      }
    }
    CHECK(reached == size[id]);
  }
  if (p.stats.mergedRegions > 0 || p.stats.splitRegions > 0) return;
  for (uint32_t e = 0; e < h.edgeCount(0); ++e) {
    const Edge& edge = h.edge(0, e);
    if (edge.isBoundary()) continue;
    const uint32_t a = edge.face[0], b = edge.face[1];
    if (p.clusterOfBaseFace(a) == p.clusterOfBaseFace(b)) CHECK(p.patchOfBaseFace[a] == p.patchOfBaseFace[b]);
  }
}

}  // namespace patchwave::segment_test
