#include <catch2/catch.hpp>

#include <set>
#include <vector>

#include "segment/segment_stages.h"
#include "segment_test_util.h"

using namespace patchwave;
using namespace patchwave::segment_test;

namespace {

TriMesh octahedron() {
  TriMesh m;
  m.positions = {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)};
  m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return m;
}

}  // namespace

TEST_CASE("patches are the edge-connected components of one cluster", "[segment][patches]") {
  const Hierarchy h = buildOf(octahedron(), 0);
  std::vector<uint8_t> clusters;
  // Top half rough, bottom smooth: two patches, numbered by their lowest face.
  const std::vector<uint32_t> halves = connectedPatches(h, 0, {1, 1, 1, 1, 0, 0, 0, 0}, &clusters);
  CHECK(halves == std::vector<uint32_t>{0, 0, 0, 0, 1, 1, 1, 1});
  CHECK(clusters == std::vector<uint8_t>{1, 0});

  // A checkerboard: same-cluster faces touch at vertices only, so every face is a patch.
  // (Faces across an edge of the octahedron alternate between top and bottom or between
  // neighbours around a pole.)
  const std::vector<uint8_t> checker = {0, 1, 0, 1, 1, 0, 1, 0};
  for (uint32_t e = 0; e < h.edgeCount(0); ++e) REQUIRE(checker[h.edge(0, e).face[0]] != checker[h.edge(0, e).face[1]]);
  const std::vector<uint32_t> each = connectedPatches(h, 0, checker, &clusters);
  CHECK(std::set<uint32_t>(each.begin(), each.end()).size() == 8);
  CHECK(clusters == checker);

  // One cluster: one patch.
  const std::vector<uint32_t> one = connectedPatches(h, 0, std::vector<uint8_t>(8, 1), &clusters);
  CHECK(one == std::vector<uint32_t>(8, 0));
  CHECK(clusters == std::vector<uint8_t>{1});
}

TEST_CASE("patches on an open mesh with a ring of one cluster", "[segment][patches]") {
  const TriMesh g = test::grid(4);  // 32 faces
  const Hierarchy h = buildOf(g, 0);
  // Rough: faces in the border ring; smooth: the 2 x 2 squares in the middle.
  std::vector<uint8_t> cluster(h.faceCount(0));
  for (uint32_t f = 0; f < cluster.size(); ++f) {
    Vec3 c = Vec3::Zero();
    for (uint32_t v : h.faces(0)[f]) c += g.positions[v] / 3.0;
    cluster[f] = !(c.x() > 0.25 && c.x() < 0.75 && c.y() > 0.25 && c.y() < 0.75);
  }
  std::vector<uint8_t> clusters;
  const std::vector<uint32_t> patch = connectedPatches(h, 0, cluster, &clusters);
  CHECK(clusters.size() == 2);
  for (uint32_t f = 0; f < patch.size(); ++f) CHECK(clusters[patch[f]] == cluster[f]);
}

TEST_CASE("small patches merge into the neighbour they share most edges with", "[segment][patches]") {
  const TriMesh g = test::grid(4);  // 32 faces, 4 x 4 squares of two faces
  const Hierarchy h = buildOf(g, 0);
  REQUIRE(h.faces(0) == g.triangles);
  // Left half (x < 0.5) patch 0, right half patch 1, and one square of the right half
  // at the top-right corner its own patch 2 (2 faces), cluster 1.
  std::vector<uint32_t> patch(h.faceCount(0));
  for (uint32_t f = 0; f < patch.size(); ++f) {
    const Vec3 c = centroid(g, f);  // level 0 keeps the grid's faces
    patch[f] = c.x() < 0.5 ? 0 : (c.x() > 0.75 && c.y() > 0.75) ? 2 : 1;
  }
  std::vector<uint8_t> clusters = {0, 0, 1};

  SECTION("below the threshold: merged into the right half, which keeps its cluster") {
    std::vector<uint32_t> merged = patch;
    std::vector<uint8_t> mergedClusters = clusters;
    CHECK(mergeSmallPatches(h, 3, &merged, &mergedClusters) == 1);
    CHECK(mergedClusters == std::vector<uint8_t>{0, 0});
    for (uint32_t f = 0; f < patch.size(); ++f) CHECK(merged[f] == (patch[f] == 0 ? 0u : 1u));
  }
  SECTION("at the threshold: kept") {
    std::vector<uint32_t> kept = patch;
    std::vector<uint8_t> keptClusters = clusters;
    CHECK(mergeSmallPatches(h, 2, &kept, &keptClusters) == 0);
    CHECK(kept == patch);
    CHECK(keptClusters == clusters);
  }
  SECTION("a threshold above every patch leaves one patch") {
    std::vector<uint32_t> all = patch;
    std::vector<uint8_t> allClusters = clusters;
    CHECK(mergeSmallPatches(h, 1000, &all, &allClusters) == 2);
    CHECK(all == std::vector<uint32_t>(patch.size(), 0));
    CHECK(allClusters.size() == 1);
  }
}

TEST_CASE("merging: the neighbour with the longest shared border wins, and ids stay compact", "[segment][patches]") {
  const TriMesh g = test::grid(4);
  const Hierarchy h = buildOf(g, 0);
  REQUIRE(h.faces(0) == g.triangles);
  // Patch 0: the left column below y = 0.75 (3 squares, 6 faces); patch 1: the second
  // column and the left column's top square (5 squares, 10 faces); patch 2: the right
  // half (16 faces). Patch 1 borders patch 2 along 4 base edges.
  std::vector<uint32_t> patch(h.faceCount(0));
  for (uint32_t f = 0; f < patch.size(); ++f) {
    const Vec3 c = centroid(g, f);  // level 0 keeps the grid's faces
    patch[f] = c.x() < 0.25 && c.y() < 0.75 ? 0 : c.x() < 0.5 ? 1 : 2;
  }
  std::vector<uint8_t> clusters = {1, 0, 1};
  std::vector<uint32_t> shared(3, 0);  // edges patch 1 shares with 0 and 2
  for (uint32_t e = 0; e < h.edgeCount(0); ++e) {
    const Edge& ed = h.edge(0, e);
    if (ed.isBoundary()) continue;
    const uint32_t a = patch[ed.face[0]], b = patch[ed.face[1]];
    if (a == 1 && b != 1) ++shared[b];
    if (b == 1 && a != 1) ++shared[a];
  }
  REQUIRE(shared[2] == 4);
  REQUIRE(shared[0] >= 3);
  std::vector<uint8_t> mergedClusters = clusters;
  std::vector<uint32_t> merged = patch;
  // Patch 0 has 6 faces, patch 1 10: with a threshold of 11 both are small; patch 0
  // (smallest) goes first, into patch 1 (its only neighbour), then patch 0+1 (16 faces)
  // is no longer small.
  CHECK(mergeSmallPatches(h, 11, &merged, &mergedClusters) == 1);
  CHECK(mergedClusters == std::vector<uint8_t>{0, 1});
  for (uint32_t f = 0; f < patch.size(); ++f) CHECK(merged[f] == (patch[f] == 2 ? 1u : 0u));
}

TEST_CASE("large patches are cut into compact connected pieces of their cluster", "[segment][patches]") {
  const TriMesh g = test::grid(8);  // 128 faces
  const Hierarchy h = buildOf(g, 0);
  REQUIRE(h.faces(0) == g.triangles);
  // Patch 0: the left quarter (32 faces), patch 1 (rough): the rest (96 faces).
  std::vector<uint32_t> patch(h.faceCount(0));
  for (uint32_t f = 0; f < patch.size(); ++f) patch[f] = centroid(g, f).x() < 0.25 ? 0 : 1;
  std::vector<uint8_t> clusters = {0, 1};
  std::vector<uint32_t> cut = patch;
  std::vector<uint8_t> cutClusters = clusters;
  // 96 faces over at most 40: 3 pieces; 32 faces stay whole.
  CHECK(splitLargePatches(h, 40, &cut, &cutClusters) == 2);
  REQUIRE(cutClusters.size() == 4);
  std::vector<uint32_t> size(4, 0);
  for (uint32_t f = 0; f < cut.size(); ++f) {
    REQUIRE(cut[f] < 4);
    ++size[cut[f]];
    CHECK(cutClusters[cut[f]] == clusters[patch[f]]);  // a piece keeps its patch's cluster
    if (patch[f] == 0) CHECK(cut[f] == cut[0]);        // the small patch stays whole
  }
  // Each piece is edge-connected and compact: no two faces of a piece are as far apart
  // (in x or y) as the whole rough patch's extent.
  for (uint32_t q = 0; q < 4; ++q) {
    CHECK(size[q] > 0);
    uint32_t start = kNone;
    for (uint32_t f = 0; f < cut.size() && start == kNone; ++f)
      if (cut[f] == q) start = f;
    std::vector<bool> seen(cut.size(), false);
    std::vector<uint32_t> stack{start};
    seen[start] = true;
    uint32_t reached = 1;
    Vec3 lo = centroid(g, start), hi = lo;
    while (!stack.empty()) {
      const uint32_t f = stack.back();
      stack.pop_back();
      lo = lo.cwiseMin(centroid(g, f));
      hi = hi.cwiseMax(centroid(g, f));
      for (uint32_t e : h.faceEdges(0, f)) {
        const uint32_t o = h.otherFace(0, e, f);
        if (o != kNone && !seen[o] && cut[o] == q) {
          seen[o] = true;
          ++reached;
          stack.push_back(o);
        }
      }
    }
    CHECK(reached == size[q]);
    if (cutClusters[q] == 1) CHECK((hi - lo).x() * (hi - lo).y() < 0.75 * 0.75 * 0.75);
  }
  // Nothing above the threshold: nothing changes; 0 disables cutting.
  std::vector<uint32_t> same = patch;
  std::vector<uint8_t> sameClusters = clusters;
  CHECK(splitLargePatches(h, 96, &same, &sameClusters) == 0);
  CHECK(splitLargePatches(h, 0, &same, &sameClusters) == 0);
  CHECK(same == patch);
  // Every face its own piece at a threshold of 1.
  CHECK(splitLargePatches(h, 1, &same, &sameClusters) == 126);
  CHECK(sameClusters.size() == 128);
}
