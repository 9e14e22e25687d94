#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

#include "segment/segment_stages.h"
#include "segment_test_util.h"
#include "wavelet/transform.h"

using namespace patchwave;
using namespace patchwave::segment_test;

TEST_CASE("normalisation without outliers maps the range affinely onto [0, 1]", "[segment][normalize]") {
  // mean 2.5, sigma 1.118: 2 sigma reaches past both ends, so nothing is trimmed.
  const std::vector<double> out = normalizeLevel({1, 2, 3, 4}, 2.0);
  REQUIRE(out.size() == 4);
  CHECK(out[0] == Approx(0.0).margin(1e-15));
  CHECK(out[1] == Approx(1.0 / 3));
  CHECK(out[2] == Approx(2.0 / 3));
  CHECK(out[3] == Approx(1.0));
}

TEST_CASE("normalisation trims outliers so the bulk keeps its spread", "[segment][normalize]") {
  std::mt19937 rng(5);
  std::normal_distribution<double> bulk(10.0, 1.0);
  std::vector<double> v;
  for (int i = 0; i < 1000; ++i) v.push_back(bulk(rng));
  for (int i = 0; i < 5; ++i) v.push_back(100.0);
  const std::vector<double> out = normalizeLevel(v, 2.0);
  for (int i = 1000; i < 1005; ++i) CHECK(out[i] == 1.0);
  std::vector<double> inliers(out.begin(), out.begin() + 1000);
  std::sort(inliers.begin(), inliers.end());
  // A plain min-max map would squeeze the bulk below ~0.05; trimmed, it spreads.
  CHECK(inliers[900] > 0.2);
  CHECK(inliers.front() == Approx(0.0).margin(1e-15));
  for (double x : out) {
    CHECK(x >= 0.0);
    CHECK(x <= 1.0);
  }
  // On the bulk alone, 2 sigma clamps its ~2.3% upper tail to 1, 0.5 sigma its ~31%.
  const std::vector<double> bulkOnly(v.begin(), v.begin() + 1000);
  const auto ones = [](const std::vector<double>& x) { return std::count(x.begin(), x.end(), 1.0); };
  const auto wide = ones(normalizeLevel(bulkOnly, 2.0)), tight = ones(normalizeLevel(bulkOnly, 0.5));
  CHECK(wide > 5);
  CHECK(wide < 50);
  CHECK(tight > 250);
  CHECK(tight < 370);
}

TEST_CASE("a level without spread normalises to 0", "[segment][normalize]") {
  for (double x : normalizeLevel({3, 3, 3}, 2.0)) CHECK(x == 0.0);
  CHECK(normalizeLevel({}, 2.0).empty());
}

TEST_CASE("each level is normalised on its own; the polar angle follows the frame", "[segment][normalize]") {
  const Hierarchy h = buildOf(test::icosahedron(), 2);
  const size_t n = detailOffset(h, 2);
  std::vector<Vec3> details(n);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.5, 1.5);
  for (size_t k = 0; k < n; ++k) details[k] = Vec3(u(rng), 0, 0);
  // Half of level 1's details lie in the tangent plane.
  const size_t l1 = detailOffset(h, 1);
  for (size_t k = l1; k < n; k += 2) details[k] = Vec3(0, 0, details[k].x());
  std::vector<std::vector<double>> angles;
  const auto a = normalizedMagnitudes(h, details, 2.0, &angles);
  std::vector<Vec3> scaled = details;
  for (size_t k = l1; k < n; ++k) scaled[k] *= 1000.0;  // level 1 only
  const auto b = normalizedMagnitudes(h, scaled, 2.0);
  REQUIRE(a.size() == 2);
  REQUIRE(a[0].size() == h.edgeCount(0));
  REQUIRE(a[1].size() == h.edgeCount(1));
  for (int j = 0; j < 2; ++j)
    for (size_t e = 0; e < a[j].size(); ++e) CHECK(a[j][e] == Approx(b[j][e]).margin(1e-12));
  REQUIRE(angles.size() == 2);
  for (double x : angles[0]) CHECK(x == 0.0);  // all along the normal: no spread
  for (size_t e = 0; e < angles[1].size(); ++e) CHECK(angles[1][e] == (e % 2 == 0 ? 1.0 : 0.0));
  // -n is as normal as +n.
  std::vector<Vec3> flipped = details;
  for (size_t k = l1 + 1; k < n; k += 2) flipped[k] = -flipped[k];
  std::vector<std::vector<double>> flippedAngles;
  normalizedMagnitudes(h, flipped, 2.0, &flippedAngles);
  CHECK(flippedAngles[1] == angles[1]);
}

TEST_CASE("vertex values are the mean over incident edges", "[segment][normalize]") {
  TriMesh quad;  // two triangles (0,1,2), (0,2,3): edges 01, 12, 20, 23, 30
  quad.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  const Hierarchy h = buildOf(quad, 1);
  REQUIRE(h.edgeCount(0) == 5);
  std::vector<double> edgeValue(5);
  for (uint32_t e = 0; e < 5; ++e) {
    const Edge& edge = h.edge(0, e);
    edgeValue[e] = double(edge.vertex[0] * 10 + edge.vertex[1]);  // names the edge
  }
  const std::vector<double> v = vertexValues(h, 0, edgeValue);
  REQUIRE(v.size() == 4);
  auto value = [&](uint32_t a, uint32_t b) {
    for (uint32_t e = 0; e < 5; ++e) {
      const Edge& edge = h.edge(0, e);
      if ((edge.vertex[0] == a && edge.vertex[1] == b) || (edge.vertex[0] == b && edge.vertex[1] == a))
        return edgeValue[e];
    }
    FAIL("no edge");
    return 0.0;
  };
  CHECK(v[0] == Approx((value(0, 1) + value(0, 2) + value(0, 3)) / 3));
  CHECK(v[1] == Approx((value(0, 1) + value(1, 2)) / 2));
  CHECK(v[2] == Approx((value(1, 2) + value(0, 2) + value(2, 3)) / 3));
  CHECK(v[3] == Approx((value(2, 3) + value(0, 3)) / 2));
}
