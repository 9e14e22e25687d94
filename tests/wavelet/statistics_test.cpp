#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <random>

#include "patchwave/io.h"
#include "patchwave/semi_regular.h"
#include "wavelet/transform.h"
#include "wavelet_test_util.h"

using namespace patchwave;
using namespace patchwave::wavelet_test;

namespace {

// Finest positions built level by level as prediction + an offset chosen per odd vertex
// from a frame the test computes itself (face normals summed, edge direction).
enum class Displacement { kNormal, kTangent };

std::vector<Vec3> displaced(const Hierarchy& h, const std::vector<Vec3>& base, Displacement how,
                            std::vector<double>* amounts) {
  std::vector<Vec3> p(base);
  p.resize(h.vertexCount(h.levels()));
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> size(-1, 1);
  PredictionScratch scratch;
  for (int j = 0; j < h.levels(); ++j)
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
      const Edge& edge = h.edge(j, e);
      const Vec3& a = p[edge.vertex[0]];
      const Vec3& b = p[edge.vertex[1]];
      Vec3 n = Vec3::Zero();
      for (uint32_t f : edge.face) {
        if (f == kNone) continue;
        const Triangle& t = h.faces(j)[f];
        n += (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).normalized();
      }
      n.normalize();
      const Vec3 t = ((b - a) - (b - a).dot(n) * n).normalized();
      const double amount = 0.1 * (b - a).norm() * size(rng);
      amounts->push_back(amount);
      const Vec3 q = predict(h, j, e, p.data(), WaveletFilter::kButterfly, scratch);
      p[h.oddVertex(j, e)] = q + amount * (how == Displacement::kNormal ? n : t);
    }
  return p;
}

}  // namespace

TEST_CASE("normal displacement has a normal share near 1, tangential near 0", "[wavelet][statistics]") {
  for (const TriMesh& base : {test::icosahedron(), test::cylinder(8, 3), test::torus(7, 5)}) {
    const Hierarchy h = buildOf(base, 4);
    std::vector<double> amounts;
    const std::vector<Vec3> normal = displaced(h, base.positions, Displacement::kNormal, &amounts);
    const std::vector<Vec3> details = analyze(h, normal);
    // Component 0 is the normal, and it carries the displacement with its sign.
    REQUIRE(details.size() == amounts.size());
    double worst = 0;
    for (size_t k = 0; k < details.size(); ++k) worst = std::max(worst, (details[k] - Vec3(amounts[k], 0, 0)).norm());
    CHECK(worst <= 1e-12);
    const DetailStatistics ns = detailStatistics(h, details);
    REQUIRE(ns.levels.size() == 4);
    for (int j = 0; j < 4; ++j) {
      CHECK(ns.levels[j].count == h.edgeCount(j));
      CHECK(ns.levels[j].normalShare() > 0.99);
    }
    CHECK(ns.overall.normalShare() > 0.99);
    CHECK(ns.overall.count == details.size());

    amounts.clear();
    const std::vector<Vec3> tangent = displaced(h, base.positions, Displacement::kTangent, &amounts);
    const DetailStatistics ts = detailStatistics(h, analyze(h, tangent));
    for (const DetailEnergy& level : ts.levels) CHECK(level.normalShare() < 0.01);
    CHECK(ts.overall.normalShare() < 0.01);
    CHECK(ts.overall.rmsTangent() > 100 * ts.overall.rmsBitangent());
    // Midpoint prediction of the same surface leaves the curvature in the normal.
    const DetailStatistics lin = detailStatistics(h, analyze(h, normal, {WaveletFilter::kLinear, true}));
    CHECK(lin.overall.rms() > ns.overall.rms());
  }
}

TEST_CASE("detail statistics of known details", "[wavelet][statistics]") {
  const Hierarchy h = buildOf(test::icosahedron(), 2);
  const size_t e0 = h.edgeCount(0), e1 = h.edgeCount(1);
  std::vector<Vec3> d(e0 + e1, Vec3::Zero());
  for (size_t k = 0; k < e0; ++k) d[k] = Vec3(3, 0, 4);        // level 0: |d| = 5
  for (size_t k = e0; k < e0 + e1; ++k) d[k] = Vec3(0, 1, 0);  // level 1: tangential
  const DetailStatistics s = detailStatistics(h, d);
  REQUIRE(s.levels.size() == 2);
  CHECK(s.levels[0].count == e0);
  CHECK(s.levels[0].normal == Approx(9.0 * e0));
  CHECK(s.levels[0].normalShare() == Approx(9.0 / 25));
  CHECK(s.levels[0].rmsNormal() == Approx(3));
  CHECK(s.levels[0].rmsTangent() == 0);
  CHECK(s.levels[0].rmsBitangent() == Approx(4));
  CHECK(s.levels[0].rms() == Approx(5));
  CHECK(s.levels[1].normalShare() == 0);
  CHECK(s.levels[1].rmsTangent() == Approx(1));
  CHECK(s.overall.count == e0 + e1);
  CHECK(s.overall.normalShare() == Approx(9.0 * e0 / (25.0 * e0 + e1)));
  CHECK(DetailEnergy().normalShare() == 0);
  // Details of fewer levels than the hierarchy has: only whole levels count.
  CHECK(detailStatistics(h, std::vector<Vec3>(d.begin(), d.begin() + e0 + 1)).levels.size() == 1);
}

TEST_CASE("global details are framed before counting", "[wavelet][statistics]") {
  const TriMesh base = test::torus(6, 5);
  const Hierarchy h = buildOf(base, 3);
  const std::vector<Vec3> p = perturbed(h, base, 0.01, 4);
  const WaveletOptions local{WaveletFilter::kButterfly, true}, global{WaveletFilter::kButterfly, false};
  const DetailStatistics a = detailStatistics(h, p, analyze(h, p, local), local);
  const DetailStatistics b = detailStatistics(h, p, analyze(h, p, global), global);
  REQUIRE(a.levels.size() == 3);
  REQUIRE(b.levels.size() == 3);
  for (int j = 0; j < 3; ++j) {
    CHECK(b.levels[j].normal == Approx(a.levels[j].normal).epsilon(1e-9));
    CHECK(b.levels[j].tangent == Approx(a.levels[j].tangent).epsilon(1e-9));
    CHECK(b.levels[j].bitangent == Approx(a.levels[j].bitangent).epsilon(1e-9));
  }
  CHECK(detailStatistics(h, {}, analyze(h, p, global), global).levels.empty());
}

TEST_CASE("Butterfly and linear details of the semi-regular bunny", "[wavelet][statistics][shared]") {
  const std::filesystem::path path = std::filesystem::path(PATCHWAVE_SHARED_DATA) / "bunny_sgim_sr7.ply";
  auto mesh = readMesh(path.string());
  REQUIRE(mesh.ok());
  auto sr = detectSubdivision(*mesh);
  REQUIRE(sr.ok());
  REQUIRE(sr->levels == 7);
  auto built = Hierarchy::build(sr->baseVertexCount, sr->baseFaces, sr->levels);
  REQUIRE(built.ok());
  const Hierarchy& h = *built;
  const double diag = boundingBox(sr->positions).diagonal();
  DetailStatistics stats[2];
  for (WaveletFilter filter : {WaveletFilter::kButterfly, WaveletFilter::kLinear}) {
    const WaveletOptions options{filter, true};
    const std::vector<Vec3> details = analyze(h, sr->positions, options);
    const std::vector<Vec3> base(sr->positions.begin(), sr->positions.begin() + h.vertexCount(0));
    CHECK(maxDistance(synthesize(h, base, details, options), sr->positions) <= 1e-12 * diag);
    stats[int(filter)] = detailStatistics(h, details);
  }
  const char* names[2] = {"Butterfly", "linear"};
  for (int f = 0; f < 2; ++f) {
    const DetailStatistics& s = stats[f];
    for (size_t j = 0; j < s.levels.size(); ++j) {
      const DetailEnergy& e = s.levels[j];
      WARN(names[f] << " level " << j << ": " << e.count << " details, normal share " << e.normalShare()
                    << ", RMS/diag n " << e.rmsNormal() / diag << " t " << e.rmsTangent() / diag << " b "
                    << e.rmsBitangent() / diag);
    }
    WARN(names[f] << " overall: normal share " << s.overall.normalShare() << ", RMS/diag " << s.overall.rms() / diag);
  }
  // The finer levels of a smooth remesh are predicted better by the Butterfly.
  CHECK(stats[0].levels[6].rms() < stats[1].levels[6].rms());
}
