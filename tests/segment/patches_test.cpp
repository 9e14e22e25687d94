#include <catch2/catch.hpp>

#include <set>
#include <vector>

#include "patchwave/segment.h"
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
  for (uint32_t e = 0; e < h.edgeCount(0); ++e)
    REQUIRE(checker[h.edge(0, e).face[0]] != checker[h.edge(0, e).face[1]]);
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
