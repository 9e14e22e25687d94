#include <catch2/catch.hpp>

#include <set>

#include "segment/segment_stages.h"
#include "segment_test_util.h"

using namespace patchwave;
using namespace patchwave::segment_test;

TEST_CASE("hat weights reproduce linear subdivision and sit on one coarse face", "[segment][aggregate]") {
  const TriMesh base = test::icosahedron();
  const Hierarchy h = buildOf(base, 3);
  const std::vector<Vec3> mid = midpointPositions(h, base.positions);
  for (int coarse = 0; coarse <= 2; ++coarse) {
    const std::vector<HatWeights> w = hatWeights(h, coarse, 3);
    REQUIRE(w.size() == h.vertexCount(3));
    for (uint32_t v = 0; v < w.size(); ++v) {
      double sum = 0;
      Vec3 p = Vec3::Zero();
      std::set<uint32_t> corners;
      for (int i = 0; i < 3; ++i) {
        if (w[v].weight[i] == 0) continue;
        REQUIRE(w[v].vertex[i] < h.vertexCount(coarse));
        sum += w[v].weight[i];
        p += w[v].weight[i] * mid[w[v].vertex[i]];
        corners.insert(w[v].vertex[i]);
      }
      CHECK(sum == Approx(1.0));
      CHECK((p - mid[v]).norm() < 1e-12);
      if (v < h.vertexCount(coarse)) CHECK(w[v].weight[0] == 1.0);
      // The corners with weight are corners of one coarse face.
      bool inOneFace = false;
      for (const Triangle& t : h.faces(coarse)) {
        bool all = true;
        for (uint32_t c : corners) all = all && (c == t[0] || c == t[1] || c == t[2]);
        inOneFace = inOneFace || all;
      }
      CHECK(inOneFace);
    }
  }
}

TEST_CASE("aggregation averages levels, each weighing the same", "[segment][aggregate]") {
  const Hierarchy h = buildOf(test::icosahedron(), 3);
  std::vector<std::vector<double>> perLevel(3);
  for (int j = 0; j < 3; ++j) perLevel[j].assign(h.vertexCount(j), double(j + 1));  // 1, 2, 3
  for (int support : {0, 1, 2}) {
    const std::vector<double> a = aggregateOnto(h, perLevel, support);
    REQUIRE(a.size() == h.vertexCount(support));
    for (double x : a) CHECK(x == Approx(2.0));
  }
}

TEST_CASE("restriction and interpolation keep a linear field at interior vertices", "[segment][aggregate]") {
  const TriMesh base = test::grid(4);
  const Hierarchy h = buildOf(base, 3);
  const std::vector<Vec3> mid = midpointPositions(h, base.positions);
  // A linear field on each level's vertices: interpolation reproduces it exactly, and
  // restriction over the centrally symmetric stars of a regular grid does too.
  std::vector<std::vector<double>> perLevel(3);
  for (int j = 0; j < 3; ++j)
    for (uint32_t v = 0; v < h.vertexCount(j); ++v) perLevel[j].push_back(2 * mid[v].x() - mid[v].y());
  for (int support : {0, 1, 2}) {
    const std::vector<double> a = aggregateOnto(h, perLevel, support);
    for (uint32_t v = 0; v < a.size(); ++v) {
      const Vec3& p = mid[v];
      const bool interior = p.x() > 1e-9 && p.x() < 1 - 1e-9 && p.y() > 1e-9 && p.y() < 1 - 1e-9;
      if (interior) CHECK(a[v] == Approx(2 * p.x() - p.y()).margin(1e-12));
    }
  }
}

TEST_CASE("a fine-level spike reaches only the support vertices whose hats cover it", "[segment][aggregate]") {
  const TriMesh base = test::icosahedron();
  const Hierarchy h = buildOf(base, 3);
  std::vector<std::vector<double>> perLevel(3);
  for (int j = 0; j < 3; ++j) perLevel[j].assign(h.vertexCount(j), 0.0);
  const uint32_t spike = h.vertexCount(2) - 1;  // an odd vertex of level 2, inside base face
  perLevel[2][spike] = 1.0;
  const std::vector<HatWeights> w = hatWeights(h, 0, 2);
  const std::vector<double> a = aggregateOnto(h, perLevel, 0);
  int touched = 0;
  for (uint32_t v = 0; v < a.size(); ++v) {
    bool covers = false;
    for (int i = 0; i < 3; ++i) covers = covers || (w[spike].weight[i] > 0 && w[spike].vertex[i] == v);
    CHECK((a[v] > 0) == covers);
    touched += a[v] > 0;
  }
  CHECK(touched >= 1);
  CHECK(touched <= 3);
}
