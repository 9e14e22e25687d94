#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "metric/bvh.h"
#include "remesh/remesh_internal.h"
#include "support/test_meshes.h"

using namespace patchwave;

namespace {

// The icosahedron, quadrisected once with its odd vertices at the edge midpoints (on the
// surface), as the resampler hands a level to unfoldLevel.
struct Level1 {
  TriMesh input = test::icosahedron();
  Hierarchy h = std::move(Hierarchy::build(12, input.triangles, 1)).value();
  metric::TriangleBvh bvh{input};
  std::vector<Vec3> faceNormal, vertexNormal = remeshing::smoothVertexNormals(input);
  std::vector<Vec3> cornerNormal = remeshing::smoothCornerNormals(input, {});
  std::vector<Vec3> positions, surfaceNormal;
  std::vector<int> loopOf;

  Level1() {
    for (const Triangle& t : input.triangles)
      faceNormal.push_back((input.positions[t[1]] - input.positions[t[0]])
                               .cross(input.positions[t[2]] - input.positions[t[0]])
                               .normalized());
    positions.resize(h.vertexCount(1));
    for (uint32_t v = 0; v < 12; ++v) positions[v] = input.positions[v];
    for (uint32_t e = 0; e < h.edgeCount(0); ++e) {
      const Edge& edge = h.edge(0, e);
      positions[h.oddVertex(0, e)] = 0.5 * (positions[edge.vertex[0]] + positions[edge.vertex[1]]);
    }
    surfaceNormal.assign(positions.size(), Vec3::Zero());
    for (uint32_t v = 0; v < positions.size(); ++v) surfaceNormal[v] = positions[v].normalized();
    loopOf.assign(positions.size(), -1);
  }
  remeshing::InputSurface surface() const { return {input, bvh, faceNormal, vertexNormal, cornerNormal}; }
  size_t flipped() const {
    size_t n = 0;
    for (const Triangle& t : h.faces(1))
      n += remeshing::facingInput(bvh, input, cornerNormal, positions[t[0]], positions[t[1]], positions[t[2]],
                                  nullptr) < 0;
    return n;
  }
};

}  // namespace

TEST_CASE("unfold: a vertex pushed across its ring comes back onto the input, unflipped", "[remesh]") {
  Level1 l;
  REQUIRE(l.flipped() == 0);
  // Odd vertex 12 pushed past the far side of its ring: faces around it turn over.
  const uint32_t odd = 12;
  const Edge& edge = l.h.edge(0, 0);
  const Vec3 across = l.positions[odd] + 2.5 * (l.positions[edge.vertex[1]] - l.positions[odd]);
  l.positions[odd] = across;
  const size_t before = l.flipped();
  REQUIRE(before > 0);
  std::vector<uint32_t> moves;
  const bool clean = remeshing::unfoldLevel(l.surface(), l.h, 1, 12, l.loopOf, &l.positions, &l.surfaceNormal,
                                            [&](uint32_t v, bool onInput) {
                                              CHECK(onInput);
                                              moves.push_back(v);
                                            });
  CHECK(clean);
  CHECK(l.flipped() == 0);
  REQUIRE_FALSE(moves.empty());
  CHECK(std::find(moves.begin(), moves.end(), odd) != moves.end());
  // On the input surface again, and its recorded normal is the input's there.
  CHECK(std::sqrt(l.bvh.nearest(l.positions[odd]).squaredDistance) < 1e-9);
  CHECK(l.surfaceNormal[odd].dot(l.positions[odd].normalized()) > 0.7);
}

TEST_CASE("unfold: vertices below firstMovable and on boundary curves stay, and it says so", "[remesh]") {
  Level1 l;
  l.positions[12] = l.positions[12] + 2.5 * (l.positions[l.h.edge(0, 0).vertex[1]] - l.positions[12]);
  const std::vector<Vec3> start = l.positions;
  const size_t before = l.flipped();
  REQUIRE(before > 0);
  auto none = [](uint32_t, bool) { FAIL("nothing may move"); };
  // Nothing movable: every vertex below firstMovable.
  CHECK_FALSE(remeshing::unfoldLevel(l.surface(), l.h, 1, uint32_t(l.positions.size()), l.loopOf, &l.positions,
                                     &l.surfaceNormal, none));
  // Every vertex on a boundary curve.
  std::vector<int> onCurve(l.positions.size(), 0);
  CHECK_FALSE(remeshing::unfoldLevel(l.surface(), l.h, 1, 12, onCurve, &l.positions, &l.surfaceNormal, none));
  CHECK(l.positions == start);
  CHECK(l.flipped() == before);
}
