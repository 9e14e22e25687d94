#include <catch2/catch.hpp>

#include <cmath>
#include <map>

#include "wavelet/transform.h"
#include "wavelet_test_util.h"

using namespace patchwave;
using namespace patchwave::wavelet_test;

namespace {

std::map<StencilRule, size_t> ruleCounts(const Hierarchy& h, const std::vector<Vec3>& p) {
  std::map<StencilRule, size_t> counts;
  PredictionScratch scratch;
  for (int j = 0; j < h.levels(); ++j)
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
      StencilRule rule;
      predict(h, j, e, p.data(), WaveletFilter::kButterfly, scratch, &rule);
      ++counts[rule];
    }
  return counts;
}

}  // namespace

TEST_CASE("the eight-point rule reproduces quadratics, the four-point rule along lines", "[wavelet][predict]") {
  // Butterfly with w = 1/16 has cubic precision on the regular lattice: a quadratic
  // height field is predicted exactly, which wrong weights (that still sum to 1) are not.
  const TriMesh base = test::grid(4);
  const Hierarchy h = buildOf(base, 3);
  std::vector<Vec3> p = midpointPositions(h, base.positions);
  auto height = [](const Vec3& x) { return 0.7 * x.x() * x.x() - 0.5 * x.x() * x.y() + 2 * x.y() * x.y() - x.y(); };
  for (Vec3& x : p) x.z() = height(x);
  PredictionScratch scratch;
  size_t regular = 0, fourPoint = 0;
  for (int j = 0; j < 2; ++j)
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
      StencilRule rule;
      const Vec3 q = predict(h, j, e, p.data(), WaveletFilter::kButterfly, scratch, &rule);
      const Vec3& exact = p[h.oddVertex(j, e)];
      const OddStencil s = h.stencil(j, e);
      if (rule == StencilRule::kRegular) {
        CHECK((q - exact).norm() <= 1e-14);
        ++regular;
      } else if (rule == StencilRule::kFourPoint) {
        const Vec3 step = p[s.b] - p[s.a];
        const bool straight = (p[s.a] - p[s.before] - step).head<2>().norm() < 1e-12 &&
                              (p[s.after] - p[s.b] - step).head<2>().norm() < 1e-12;
        if (!straight) continue;
        CHECK((q - exact).norm() <= 1e-14);
        ++fourPoint;
      }
    }
  CHECK(regular > 100);
  CHECK(fourPoint > 30);
}

TEST_CASE("extraordinary interior vertices use the modified stencil", "[wavelet][predict]") {
  // A planar regular fan of valence k: the modified stencil has linear precision there,
  // so every spoke is predicted at its midpoint; a ring not rotated to start at the
  // spoke's far end would land at another spoke's midpoint.
  for (int k = 3; k <= 12; ++k) {
    INFO("valence " << k);
    const TriMesh flat = fan(k);
    const Hierarchy h = buildOf(flat, 1);
    PredictionScratch scratch;
    size_t spokes = 0;
    for (uint32_t e = 0; e < h.edgeCount(0); ++e) {
      const Edge& edge = h.edge(0, e);
      if (edge.isBoundary()) continue;
      StencilRule rule;
      const Vec3 q = predict(h, 0, e, flat.positions.data(), WaveletFilter::kButterfly, scratch, &rule);
      CHECK(rule == (k == 6 ? StencilRule::kReflectedWings : StencilRule::kExtraordinary));
      const Vec3 mid = 0.5 * (flat.positions[edge.vertex[0]] + flat.positions[edge.vertex[1]]);
      CHECK((q - mid).norm() <= 1e-15);
      ++spokes;
    }
    CHECK(spokes == size_t(k));
    // The centre carries 3/4 of the weight: lifting it alone lifts every spoke by 3/4.
    if (k == 6) continue;
    const TriMesh cone = fan(k, 1.0);
    for (uint32_t e = 0; e < h.edgeCount(0); ++e) {
      if (h.edge(0, e).isBoundary()) continue;
      const Vec3 q = predict(h, 0, e, cone.positions.data(), WaveletFilter::kButterfly, scratch);
      CHECK(std::abs(q.z() - 0.75) <= 1e-15);
    }
  }
}

TEST_CASE("two extraordinary endpoints average their stencils", "[wavelet][predict]") {
  // Every base edge of the icosahedron joins two valence-5 vertices. By symmetry the
  // prediction lies on the ray through the edge midpoint, and bulges out of the chord.
  const TriMesh base = test::icosahedron();
  const Hierarchy h = buildOf(base, 1);
  PredictionScratch scratch;
  for (uint32_t e = 0; e < h.edgeCount(0); ++e) {
    StencilRule rule;
    const Vec3 q = predict(h, 0, e, base.positions.data(), WaveletFilter::kButterfly, scratch, &rule);
    CHECK(rule == StencilRule::kTwoExtraordinary);
    const Vec3 mid = 0.5 * (base.positions[h.edge(0, e).vertex[0]] + base.positions[h.edge(0, e).vertex[1]]);
    CHECK(q.cross(mid).norm() <= 1e-15);
    CHECK(q.norm() > mid.norm() + 0.01);
    CHECK(q.norm() < 1.0);
  }
  // At level 1 the new vertices are regular: edges between them use the eight-point rule.
  const Hierarchy h2 = buildOf(base, 2);
  const auto counts = ruleCounts(h2, midpointPositions(h2, base.positions));
  CHECK(counts.at(StencilRule::kRegular) > 0);
  CHECK(counts.at(StencilRule::kExtraordinary) > 0);
  CHECK(counts.count(StencilRule::kReflectedWings) == 0);
  CHECK(counts.count(StencilRule::kFourPoint) == 0);
}

TEST_CASE("boundary edges follow the four-point rule", "[wavelet][predict]") {
  // On a circle the four-point rule stays far closer to the curve than the midpoint.
  const TriMesh base = test::cylinder(8, 1);
  const Hierarchy h = buildOf(base, 1);
  const Vec3* p = base.positions.data();
  PredictionScratch scratch;
  size_t boundary = 0;
  for (uint32_t e = 0; e < h.edgeCount(0); ++e) {
    if (!h.edge(0, e).isBoundary()) continue;
    StencilRule rule;
    const Vec3 q = predict(h, 0, e, p, WaveletFilter::kButterfly, scratch, &rule);
    CHECK(rule == StencilRule::kFourPoint);
    const OddStencil s = h.stencil(0, e);
    const Vec3 expected = (9 * (p[s.a] + p[s.b]) - (p[s.before] + p[s.after])) / 16;
    CHECK((q - expected).norm() <= 1e-15);
    const double radius = q.head<2>().norm();
    CHECK(std::abs(radius - 1) < 0.01);
    CHECK((0.5 * (p[s.a] + p[s.b])).head<2>().norm() < 0.93);  // cos(pi / 8)
    const Vec3 linear = predict(h, 0, e, p, WaveletFilter::kLinear, scratch, &rule);
    CHECK(rule == StencilRule::kMidpoint);
    CHECK((linear - 0.5 * (p[s.a] + p[s.b])).norm() == 0.0);
    ++boundary;
  }
  CHECK(boundary == 16);
}

TEST_CASE("every configuration the hierarchy builds gets a finite prediction", "[wavelet][predict]") {
  const std::vector<TriMesh> bases = {
      tetrahedron(),        singleTriangle(),     pillow(),          test::cube(), test::grid(1),
      test::cylinder(3, 1), test::uvSphere(3, 3), test::torus(3, 3), fan(3),       fan(9)};
  for (size_t i = 0; i < bases.size(); ++i) {
    INFO("base " << i);
    const Hierarchy h = buildOf(bases[i], 3);
    const std::vector<Vec3> p = perturbed(h, bases[i], 0.01, uint32_t(i));
    PredictionScratch scratch;
    size_t finite = 0, total = 0;
    for (WaveletFilter filter : {WaveletFilter::kButterfly, WaveletFilter::kLinear})
      for (int j = 0; j < 3; ++j)
        for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
          finite += predict(h, j, e, p.data(), filter, scratch).allFinite();
          ++total;
        }
    CHECK(finite == total);
  }
  // The tetrahedron exercises valence 3, the triangle a three-vertex boundary loop.
  const Hierarchy tet = buildOf(tetrahedron(), 1);
  CHECK(ruleCounts(tet, tetrahedron().positions).at(StencilRule::kTwoExtraordinary) == 6);
  const Hierarchy tri = buildOf(singleTriangle(), 1);
  CHECK(ruleCounts(tri, singleTriangle().positions).at(StencilRule::kFourPoint) == 3);
}
