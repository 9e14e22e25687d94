#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "patchwave/io.h"
#include "patchwave/remesh.h"
#include "patchwave/semi_regular.h"
#include "patchwave/topology.h"
#include "support/test_meshes.h"

using namespace patchwave;

namespace {

RemeshReport checkRemesh(const TriMesh& input, const RemeshOptions& options) {
  RemeshReport report;
  auto sr = remesh(input, options, &report);
  REQUIRE(sr.ok());
  CHECK(report.topologyPreserved);
  CHECK(report.flippedVsInput == 0);
  CHECK(report.minAngleDegrees > 0);
  // The written mesh is detected as `levels` quadrisections of the base, in any order.
  auto tri = toTriMesh(*sr);
  REQUIRE(tri.ok());
  auto detected = detectSubdivision(test::shuffled(*tri, 7));
  REQUIRE(detected.ok());
  CHECK(detected->levels == sr->levels);
  CHECK(detected->baseFaces.size() == sr->baseFaces.size());
  CHECK(sr->levels == report.levels);
  return report;
}

}  // namespace

TEST_CASE("remesh: sphere keeps its radius and details along the normal") {
  const TriMesh sphere = test::uvSphere(48, 96);
  RemeshOptions o;
  o.levels = 3;
  o.baseFaces = 120;
  const RemeshReport r = checkRemesh(sphere, o);
  CHECK(r.levels == 3);
  CHECK(r.flippedVsInput == 0);
  // The input is a polyhedron inscribed in the unit sphere: chords sag by at most ~1e-3.
  CHECK(r.distance.rms < 1e-3);
  CHECK(r.distance.psnr > 65);
  CHECK(r.details.overall.normalShare() > 0.9);
  auto sr = remesh(sphere, o);
  REQUIRE(sr.ok());
  for (const Vec3& p : sr->positions) CHECK(std::abs(p.norm() - 1.0) < 3e-3);
}

TEST_CASE("remesh: torus, open grid and cylinder keep genus and boundary loops") {
  RemeshOptions o;
  o.levels = 2;
  o.baseFaces = 150;
  const RemeshReport torus = checkRemesh(test::torus(48, 24), o);
  CHECK(torus.outputTopology.genus == 1);

  TriMesh grid = test::grid(20);
  for (Vec3& p : grid.positions) p.z() = 0.1 * std::sin(4 * p.x() + p.y());
  o.baseFaces = 60;
  const RemeshReport open = checkRemesh(grid, o);
  CHECK(open.outputTopology.boundaryLoops == 1);
  CHECK(open.boundaryCurve > 0);

  const RemeshReport cyl = checkRemesh(test::cylinder(32, 12), o);
  CHECK(cyl.outputTopology.boundaryLoops == 2);
}

TEST_CASE("remesh: default sizing lands between 1 and 4 times the input vertices") {
  const TriMesh sphere = test::uvSphere(64, 128);
  RemeshReport report;
  auto sr = remesh(sphere, {}, &report);
  REQUIRE(sr.ok());
  const double ratio = double(sr->positions.size()) / double(sphere.positions.size());
  CHECK(ratio >= 1.0);
  CHECK(ratio <= 4.0);
  CHECK(report.topologyPreserved);
}

TEST_CASE("remesh: sizing from levels, base faces and a vertex cap") {
  RemeshOptions o;
  o.levels = 3;
  o.baseFaces = 77;
  RemeshSize s = chooseRemeshSize(1000, 2000, o);
  CHECK(s.levels == 3);
  CHECK(s.baseFaces == 77);
  // Default: ~2.5 x vertices, about F0 4^L / 2 vertices, at most 4 levels, base >= 200.
  s = chooseRemeshSize(50000, 100000, {});
  CHECK(s.levels == 4);
  CHECK(0.5 * double(s.baseFaces) * std::pow(4.0, s.levels) == Approx(125000).epsilon(0.01));
  s = chooseRemeshSize(1000, 2000, {});
  CHECK(s.levels == 2);
  CHECK(s.baseFaces >= 200);
  RemeshOptions capped;
  capped.maxVertices = 20000;
  s = chooseRemeshSize(50000, 100000, capped);
  CHECK(0.5 * double(s.baseFaces) * std::pow(4.0, s.levels) <= 20000);
  // A cap is honoured on the result.
  const TriMesh sphere = test::uvSphere(32, 64);
  capped.maxVertices = 3000;
  auto sr = remesh(sphere, capped);
  REQUIRE(sr.ok());
  CHECK(sr->positions.size() <= 3000);
  // So is the face cap, with fewer levels, over a base the decimator leaves larger than
  // planned (here: asked for more levels than the cap holds).
  RemeshOptions deep;
  deep.levels = 4;
  deep.baseFaces = 200;
  deep.maxFaces = 200 * 64 * 2;
  RemeshReport report;
  sr = remesh(sphere, deep, &report);
  REQUIRE(sr.ok());
  CHECK(report.levels == 3);
  CHECK(sr->levels == 3);
  CHECK(sr->positions.size() * 2 <= deep.maxFaces + 4);
}

TEST_CASE("remesh: bad input is repaired or refused, never a crash") {
  // Duplicate vertices and degenerate faces: repaired.
  TriMesh dup = test::uvSphere(16, 32);
  const size_t n = dup.positions.size();
  for (size_t i = 0; i < n; ++i) dup.positions.push_back(dup.positions[i]);
  for (size_t f = 0; f < dup.triangles.size(); f += 2)
    for (uint32_t& v : dup.triangles[f]) v += uint32_t(n);
  dup.triangles.push_back({1, 1, 2});
  RemeshOptions o;
  o.levels = 2;
  o.baseFaces = 60;
  RemeshReport report;
  auto sr = remesh(dup, o, &report);
  REQUIRE(sr.ok());
  CHECK(report.clean.weldedVertices > 0);
  CHECK(report.clean.degenerateFaces == 1);
  CHECK(report.topologyPreserved);

  // Two components: both remeshed, kept apart.
  TriMesh two = test::uvSphere(12, 24);
  TriMesh other = test::torus(24, 12);
  const uint32_t m = uint32_t(two.positions.size());
  for (Vec3 p : other.positions) two.positions.push_back(p + Vec3(4, 0, 0));
  for (Triangle t : other.triangles) two.triangles.push_back({t[0] + m, t[1] + m, t[2] + m});
  auto both = remesh(two, o, &report);
  REQUIRE(both.ok());
  CHECK(report.outputTopology.components == 2);
  CHECK(report.topologyPreserved);

  // Non-manifold: cut into manifold sheets. Empty: refused with the reason.
  TriMesh fin;
  fin.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  fin.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  auto cut = remesh(fin, o, &report);
  REQUIRE(cut.ok());
  CHECK(report.clean.nonManifoldEdges == 1);
  CHECK(report.outputTopology.manifold());
  auto empty = remesh(TriMesh{}, o);
  REQUIRE_FALSE(empty.ok());
  CHECK_THAT(empty.status().message(), Catch::Contains("empty"));

  // A lone triangle and a tetrahedron: too small to decimate, still valid remeshes.
  TriMesh tri;
  tri.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  tri.triangles = {{0, 1, 2}};
  auto one = remesh(tri, o, &report);
  REQUIRE(one.ok());
  CHECK(report.topologyPreserved);
  CHECK(one->baseFaces.size() == 1);
}

TEST_CASE("remesh: shared meshes keep topology without flips", "[shared]") {
  for (const char* name : {"fertility.ply", "camelhead.ply"}) {
    const std::string path = std::string(PATCHWAVE_SHARED_DATA) + "/" + name;
    auto mesh = readMesh(path);
    REQUIRE(mesh.ok());
    RemeshReport report;
    auto sr = remesh(*mesh, {}, &report);
    REQUIRE(sr.ok());
    CAPTURE(name, report.distance.psnr);
    CHECK(report.topologyPreserved);
    // Scans fold here and there at the finest scale; at most 0.2% of faces may oppose it.
    CHECK(double(report.flippedVsInput) <= 0.002 * double(sr->baseFaces.size() << (2 * sr->levels)));
    CHECK(report.distance.psnr > 65);
  }
}

TEST_CASE("remesh: a wavy boundary is kept in the base, so its details stay along the normal") {
  // A sphere cut below z = -0.3, its rim made wavy (six waves up and down). A base whose
  // boundary loop has few vertices leaves the rim's sideways bends to the details, which
  // lie in the tangent plane there (77 % normal share with a weak boundary quadric).
  const TriMesh sphere = test::uvSphere(48, 96);
  TriMesh cap;
  std::vector<uint32_t> index(sphere.positions.size(), kNone);
  for (const Triangle& t : sphere.triangles) {
    if (!(sphere.positions[t[0]].z() > -0.3 && sphere.positions[t[1]].z() > -0.3 && sphere.positions[t[2]].z() > -0.3))
      continue;
    Triangle kept;
    for (int k = 0; k < 3; ++k) {
      if (index[t[k]] == kNone) {
        index[t[k]] = uint32_t(cap.positions.size());
        cap.positions.push_back(sphere.positions[t[k]]);
      }
      kept[k] = index[t[k]];
    }
    cap.triangles.push_back(kept);
  }
  for (Vec3& p : cap.positions)
    if (p.z() < 0) p.z() += 0.1 * std::sin(6 * std::atan2(p.y(), p.x()));
  RemeshOptions o;
  o.levels = 3;
  o.baseFaces = 100;
  o.creaseAngleDegrees = 0;  // the waves start at a kink (a crease): this is about the rim
  const RemeshReport r = checkRemesh(cap, o);
  CHECK(r.outputTopology.boundaryLoops == 1);
  CHECK(r.details.overall.normalShare() > 0.88);
  CHECK(r.distance.psnr > 70);
}

TEST_CASE("remesh: progress names each stage in order, from 0 to 1, fractions rising") {
  std::vector<std::pair<Stage, double>> calls;
  RemeshOptions o;
  o.levels = 2;
  o.baseFaces = 100;
  o.progress = [&](Stage stage, double fraction) { calls.push_back({stage, fraction}); };
  auto sr = remesh(test::uvSphere(24, 48), o);
  REQUIRE(sr.ok());
  std::vector<Stage> stages;
  for (size_t i = 0; i < calls.size(); ++i) {
    const auto [stage, fraction] = calls[i];
    CHECK(fraction >= 0);
    CHECK(fraction <= 1);
    if (i == 0 || calls[i - 1].first != stage) {
      CHECK(fraction == 0);                        // a stage starts at 0 ...
      if (i > 0) CHECK(calls[i - 1].second == 1);  // ... after the one before ended at 1
      stages.push_back(stage);
    } else {
      CHECK(fraction > calls[i - 1].second);
    }
  }
  CHECK(calls.back().second == 1);
  CHECK(stages == std::vector<Stage>{Stage::kClean, Stage::kBaseMesh, Stage::kLevels, Stage::kMeasure});
  CHECK(calls.size() > 2 * stages.size());  // the long loops report between
  CHECK(std::string(stageName(Stage::kBaseMesh)) == "base mesh");
}

TEST_CASE("remesh: a crease chain between two boundary vertices, whose side folds away, stays a boundary") {
  // A disk whose cap beyond a chord is folded up by 90 degrees: the chord is a crease
  // chain from boundary to boundary, and the thin cap collapses in a coarse base, leaving
  // the chord's base edge on the base's boundary. The codec refuses creases there (the
  // remesh failed: "creases: base edge 9 is a boundary edge"); it stays a boundary curve.
  for (const double fold : {0.9, 0.95}) {
    TriMesh cap;
    std::vector<double> ys;
    for (int j = 0; j <= 30; ++j) ys.push_back(-0.99 + 1.98 * j / 30);
    ys.push_back(fold);
    std::sort(ys.begin(), ys.end());
    std::vector<std::vector<uint32_t>> rows;
    for (const double y : ys) {
      const double w = std::sqrt(std::max(1 - y * y, 1e-6));
      rows.emplace_back();
      for (int i = 0; i <= 20; ++i) {
        const double x = -w + 2 * w * i / 20;
        rows.back().push_back(uint32_t(cap.positions.size()));
        cap.positions.push_back(y > fold ? Vec3(x, fold, y - fold) : Vec3(x, y, 0));
      }
    }
    for (size_t j = 0; j + 1 < rows.size(); ++j)
      for (size_t i = 0; i < 20; ++i) {
        cap.triangles.push_back({rows[j][i], rows[j][i + 1], rows[j + 1][i + 1]});
        cap.triangles.push_back({rows[j][i], rows[j + 1][i + 1], rows[j + 1][i]});
      }
    RemeshOptions o;
    o.levels = 2;
    o.baseFaces = 6;
    RemeshReport report;
    auto sr = remesh(cap, o, &report);
    REQUIRE(sr.ok());
    CHECK(report.creaseChains == 1);
    std::map<std::pair<uint32_t, uint32_t>, int> uses;
    for (const Triangle& t : sr->baseFaces)
      for (int k = 0; k < 3; ++k) ++uses[std::minmax(t[k], t[(k + 1) % 3])];
    for (const auto& e : sr->creaseEdges) CHECK(uses[std::minmax(e[0], e[1])] == 2);
  }
}

TEST_CASE("remesh: a coarse base by bounded error keeps thin extremities") {
  // A sphere with 12 spikes on 120 base faces: quadric order loses spikes from the base
  // and piercing cannot grow them back; the bounded base keeps their tips.
  TriMesh spiky = test::uvSphere(24, 48);
  for (uint32_t i = 37; i < spiky.positions.size(); i += 97) spiky.positions[i] *= 1.5;
  RemeshOptions o;
  o.levels = 3;
  o.baseFaces = 120;
  o.creaseAngleDegrees = 0;
  RemeshReport quadric, bounded;
  REQUIRE(remesh(spiky, o, &quadric).ok());
  o.baseErrorBound = 1e-3;
  REQUIRE(remesh(spiky, o, &bounded).ok());
  CAPTURE(quadric.distance.psnr, bounded.distance.psnr, quadric.distance.hausdorff, bounded.distance.hausdorff);
  CHECK(bounded.distance.hausdorff < 0.5 * quadric.distance.hausdorff);
  CHECK(bounded.distance.psnr > quadric.distance.psnr + 3);
}
