#include <catch2/catch.hpp>

#include <vector>

#include "segment/segment_stages.h"
#include "segment_test_util.h"

using namespace patchwave;
using namespace patchwave::segment_test;

namespace {

// Cluster of each grid vertex from its position.
template <class F>
std::vector<uint8_t> byPosition(const TriMesh& m, F f) {
  std::vector<uint8_t> c;
  for (const Vec3& p : m.positions) c.push_back(uint8_t(f(p)));
  return c;
}

}  // namespace

TEST_CASE("one vertex cluster gives one face cluster", "[segment][regions]") {
  const TriMesh g = test::grid(5);
  const Hierarchy h = buildOf(g, 0);
  for (uint8_t c : {0, 1})
    for (uint8_t x : growRegions(h, 0, std::vector<uint8_t>(g.positions.size(), c), 2)) CHECK(x == c);
}

TEST_CASE("seeds keep their cluster; mixed faces follow the majority of their vertices", "[segment][regions]") {
  const TriMesh g = test::grid(8);
  const Hierarchy h = buildOf(g, 0);
  const std::vector<uint8_t> vc = byPosition(g, [](const Vec3& p) { return p.x() < 0.45; });  // rough left
  const std::vector<uint8_t> fc = growRegions(h, 0, vc, 2);
  REQUIRE(fc.size() == h.faceCount(0));
  for (uint32_t f = 0; f < fc.size(); ++f) {
    const Triangle& t = h.faces(0)[f];
    const int rough = vc[t[0]] + vc[t[1]] + vc[t[2]];
    if (rough == 3) CHECK(fc[f] == 1);
    if (rough == 0) CHECK(fc[f] == 0);
    // Every mixed face here borders a seed on its majority side, and the rule takes the
    // cluster most of its vertices are in.
    if (rough == 2) CHECK(fc[f] == 1);
    if (rough == 1) CHECK(fc[f] == 0);
  }
}

TEST_CASE("a face whose vertices no neighbouring region shares joins the region it borders most",
          "[segment][regions]") {
  const TriMesh g = test::grid(6);
  const Hierarchy h = buildOf(g, 0);
  // Everything cluster 0 but one face whose corners are in clusters 1, 2, 2: its
  // neighbours all have a cluster-0 corner and join region 0; the face itself cannot
  // grow from any region and is left over.
  const uint32_t target = 25;
  std::vector<uint8_t> vc(g.positions.size(), 0);
  const Triangle& t = h.faces(0)[target];
  vc[t[0]] = 1;
  vc[t[1]] = 2;
  vc[t[2]] = 2;
  const std::vector<uint8_t> fc = growRegions(h, 0, vc, 3);
  for (uint8_t c : fc) CHECK(c == 0);

  // With cluster 2 seeded next to it (a neighbour with all corners in 2), it grows into 2.
  uint32_t neighbour = kNone, shared = kNone;
  for (uint32_t e : h.faceEdges(0, target)) {
    const Edge& edge = h.edge(0, e);
    if (vc[edge.vertex[0]] == 2 && vc[edge.vertex[1]] == 2) {
      neighbour = h.otherFace(0, e, target);
      shared = e;
    }
  }
  REQUIRE(neighbour != kNone);
  vc[h.oppositeVertex(0, shared, neighbour)] = 2;
  const std::vector<uint8_t> fc2 = growRegions(h, 0, vc, 3);
  CHECK(fc2[neighbour] == 2);
  CHECK(fc2[target] == 2);
}

TEST_CASE("a component with no seed takes its vertices' majority cluster", "[segment][regions]") {
  TriMesh tri;
  tri.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  tri.triangles = {{0, 1, 2}};
  const Hierarchy h = buildOf(tri, 0);
  CHECK(growRegions(h, 0, {0, 1, 1}, 2) == std::vector<uint8_t>{1});
  CHECK(growRegions(h, 0, {0, 1, 0}, 2) == std::vector<uint8_t>{0});
  CHECK(growRegions(h, 0, {0, 1, 2}, 3) == std::vector<uint8_t>{2});  // 1-1-1: the roughest
}

TEST_CASE("region growing runs on any level of a hierarchy", "[segment][regions]") {
  const TriMesh base = icosphere(0);
  const Hierarchy h = buildOf(base, 2);
  const std::vector<Vec3> p = midpointPositions(h, base.positions);
  std::vector<uint8_t> vc(h.vertexCount(2));
  for (uint32_t v = 0; v < vc.size(); ++v) vc[v] = p[v].z() > 0.3;
  const std::vector<uint8_t> fc = growRegions(h, 2, vc, 2);
  REQUIRE(fc.size() == h.faceCount(2));
  for (uint32_t f = 0; f < fc.size(); ++f) {
    const Triangle& t = h.faces(2)[f];
    if (vc[t[0]] == vc[t[1]] && vc[t[1]] == vc[t[2]]) CHECK(fc[f] == vc[t[0]]);
    CHECK(fc[f] <= 1);
  }
}
