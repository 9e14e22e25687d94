#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "clean_checks.h"
#include "patchwave/remesh.h"
#include "patchwave/topology.h"
#include "support/test_meshes.h"

using namespace patchwave;
using test::checkClean;
using test::cleaned;
using test::hasNote;

namespace {

// A copy of `mesh` whose face corners use fresh duplicates of every vertex (a "soup").
TriMesh soup(const TriMesh& mesh) {
  TriMesh out;
  for (const Triangle& t : mesh.triangles) {
    Triangle u;
    for (int k = 0; k < 3; ++k) {
      u[k] = uint32_t(out.positions.size());
      out.positions.push_back(mesh.positions[t[k]]);
    }
    out.triangles.push_back(u);
  }
  return out;
}

TriMesh translated(TriMesh mesh, const Vec3& d) {
  for (Vec3& p : mesh.positions) p += d;
  return mesh;
}

TriMesh joined(const TriMesh& a, const TriMesh& b) {
  TriMesh out = a;
  const uint32_t n = uint32_t(a.positions.size());
  out.positions.insert(out.positions.end(), b.positions.begin(), b.positions.end());
  for (Triangle t : b.triangles) out.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});
  return out;
}

}  // namespace

TEST_CASE("clean: a clean mesh passes unchanged") {
  const TriMesh sphere = test::uvSphere(8, 16);
  CleanReport report;
  auto out = cleanMesh(sphere, {}, &report);
  REQUIRE(out.ok());
  CHECK(out->positions.size() == sphere.positions.size());
  CHECK(out->triangles == sphere.triangles);
  CHECK(report.notes.empty());
}

TEST_CASE("clean: duplicate vertices are welded") {
  const TriMesh sphere = test::icosahedron();
  CleanReport report;
  auto out = cleanMesh(soup(sphere), {}, &report);
  REQUIRE(out.ok());
  CHECK(out->positions.size() == 12);
  CHECK(report.weldedVertices == 60 - 12);
  const TopologyStats s = analyzeTopology(*out);
  CHECK(s.manifold());
  CHECK(s.boundaryLoops == 0);
  CHECK(s.genus == 0);
  REQUIRE(report.notes.size() == 1);
  CHECK(report.notes[0] == "welded 48 duplicate vertices");
}

TEST_CASE("clean: degenerate and duplicate faces are dropped") {
  TriMesh mesh = test::icosahedron();
  mesh.triangles.push_back({0, 0, 1});                                                           // repeated vertex
  mesh.triangles.push_back(mesh.triangles[3]);                                                   // duplicate
  mesh.triangles.push_back({mesh.triangles[5][0], mesh.triangles[5][2], mesh.triangles[5][1]});  // reversed copy
  CleanReport report;
  auto out = cleanMesh(mesh, {}, &report);
  REQUIRE(out.ok());
  CHECK(out->triangles.size() == 20);
  CHECK(report.degenerateFaces == 1);
  CHECK(report.duplicateFaces == 2);
  CHECK(analyzeTopology(*out).manifold());
}

TEST_CASE("clean: tiny components are dropped, large ones kept") {
  const TriMesh big = test::uvSphere(8, 16);
  const TriMesh speck = translated(test::icosahedron(), Vec3(5, 0, 0));
  TriMesh tet;
  tet.positions = {{10, 0, 0}, {11, 0, 0}, {10, 1, 0}, {10, 0, 1}};
  tet.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  CleanReport report;
  auto out = cleanMesh(joined(joined(big, speck), tet), {}, &report);
  REQUIRE(out.ok());
  CHECK(report.droppedComponents == 1);  // the tetrahedron (4 faces); the icosahedron has 20
  CHECK(report.droppedComponentFaces == 4);
  CHECK(analyzeTopology(*out).components == 2);
  CHECK(out->positions.size() == big.positions.size() + 12);
}

TEST_CASE("clean: unreferenced vertices are dropped") {
  TriMesh mesh = test::icosahedron();
  mesh.positions.push_back({7, 7, 7});
  CleanReport report;
  auto out = cleanMesh(mesh, {}, &report);
  REQUIRE(out.ok());
  CHECK(out->positions.size() == 12);
  CHECK(report.unreferencedVertices == 1);
}

TEST_CASE("clean: inconsistent orientation is repaired") {
  TriMesh mesh = test::uvSphere(8, 16);
  for (size_t f = 0; f < mesh.triangles.size(); f += 7) std::swap(mesh.triangles[f][1], mesh.triangles[f][2]);
  CleanReport report;
  auto out = cleanMesh(mesh, {}, &report);
  REQUIRE(out.ok());
  CHECK(report.reorientedFaces == (mesh.triangles.size() + 6) / 7);
  CHECK(analyzeTopology(*out).consistentlyOriented());
}

TEST_CASE("clean: a non-manifold vertex is split into its fans") {
  // Two triangles touching at vertex 0: a bowtie.
  TriMesh bowtie;
  bowtie.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
  bowtie.triangles = {{0, 1, 2}, {0, 3, 4}};
  CleanReport report;
  const TriMesh out = cleaned(bowtie, &report);
  CHECK(report.splitVertices == 1);
  CHECK(report.addedVertices == 1);
  CHECK(report.nonManifoldEdges == 0);
  REQUIRE(out.positions.size() == 6);
  CHECK(out.positions[5] == bowtie.positions[0]);  // the copy, at the same place
  CHECK(out.triangles[0] == bowtie.triangles[0]);  // the first fan keeps the vertex
  CHECK(out.triangles[1] == Triangle{5, 3, 4});
  CHECK(analyzeTopology(out).components == 2);
  CHECK(hasNote(report, "split 1 vertex into one copy per fan of faces (1 vertex added)"));
}

TEST_CASE("clean: three faces on one edge are cut into manifold sheets") {
  TriMesh fin;
  fin.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  fin.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  CleanReport report;
  const TriMesh out = cleaned(fin, &report);
  CHECK(report.nonManifoldEdges == 1);
  CHECK(report.separatedFaces == 1);
  // The two faces that run opposite ways stay one sheet; the third gets its own copies
  // of the edge's vertices.
  CHECK(out.triangles[0] == fin.triangles[0]);
  CHECK(out.triangles[1] == fin.triangles[1]);
  CHECK(out.triangles[2] == Triangle{5, 6, 4});
  CHECK(report.addedVertices == 2);
  CHECK(hasNote(report, "cut 1 non-manifold edge into manifold sheets (1 face left without a partner there)"));
}

TEST_CASE("clean: two solids sharing an edge are parted, each closed") {
  // Two tetrahedra on either side of the edge 0-1 (four faces on it).
  TriMesh two;
  two.positions = {{0, 0, 0}, {0, 0, 1}, {1, 0.2, 0.5}, {1, -0.2, 0.5}, {-1, 0.2, 0.5}, {-1, -0.2, 0.5}};
  auto tetra = [&](uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
    // Outward faces of abcd, whatever its handedness.
    const Vec3 n = (two.positions[b] - two.positions[a]).cross(two.positions[c] - two.positions[a]);
    const bool flip = n.dot(two.positions[d] - two.positions[a]) > 0;
    for (Triangle t : {Triangle{a, b, c}, Triangle{a, d, b}, Triangle{b, d, c}, Triangle{a, c, d}}) {
      if (flip) std::swap(t[1], t[2]);
      two.triangles.push_back(t);
    }
  };
  tetra(0, 1, 2, 3);
  tetra(0, 1, 4, 5);
  CleanReport report;
  const TriMesh out = cleaned(two, &report);
  CHECK(report.nonManifoldEdges == 1);
  CHECK(report.separatedFaces == 0);
  CHECK(report.reorientedFaces == 0);
  const TopologyStats s = analyzeTopology(out);
  CHECK(s.components == 2);  // each tetrahedron's faces paired with each other
  CHECK(s.boundaryLoops == 0);
  CHECK(s.genus == 0);
}

TEST_CASE("clean: a Moebius strip is cut where its faces cannot agree") {
  TriMesh strip;
  const int n = 24;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n;
    for (double w : {-0.2, 0.2}) {
      const double r = 1 + w * std::cos(t / 2);
      strip.positions.push_back({r * std::cos(t), r * std::sin(t), w * std::sin(t / 2)});
    }
  }
  for (uint32_t i = 0; i < uint32_t(n); ++i) {
    const uint32_t a = 2 * i, b = 2 * i + 1;
    // The last quad joins the strip to its own start, turned over.
    const uint32_t c = i + 1 < uint32_t(n) ? a + 2 : 1, d = i + 1 < uint32_t(n) ? b + 2 : 0;
    strip.triangles.push_back({a, c, b});
    strip.triangles.push_back({b, c, d});
  }
  const TopologyStats before = analyzeTopology(strip);
  REQUIRE(before.manifold());
  REQUIRE_FALSE(before.consistentlyOriented());
  CleanReport report;
  const TriMesh out = cleaned(strip, &report);
  CHECK(report.orientationCuts >= 1);
  CHECK(out.triangles.size() == strip.triangles.size());
  CHECK(analyzeTopology(out).components == 1);
  CHECK(hasNote(report, "could not agree on an orientation"));
}

TEST_CASE("clean: random triangle soups come out manifold and oriented") {
  std::mt19937 rng(7);
  CleanReport total;  // every repair must have been needed somewhere
  for (int round = 0; round < 300; ++round) {
    TriMesh soupMesh;
    const uint32_t vertices = 4 + rng() % 12;
    for (uint32_t v = 0; v < vertices; ++v)
      soupMesh.positions.push_back({double(rng() % 5), double(rng() % 5), double(rng() % 5)});
    const size_t faces = 1 + rng() % 40;
    for (size_t f = 0; f < faces; ++f)
      soupMesh.triangles.push_back(
          {uint32_t(rng() % vertices), uint32_t(rng() % vertices), uint32_t(rng() % vertices)});
    CleanReport report;
    auto out = cleanMesh(soupMesh, {}, &report);
    if (!out.ok()) {  // only when every face repeats a vertex
      CHECK_THAT(out.status().message(), Catch::Contains("every face is degenerate"));
      continue;
    }
    INFO("round " << round);
    checkClean(*out);
    total.nonManifoldEdges += report.nonManifoldEdges;
    total.sheetCuts += report.sheetCuts;
    total.orientationCuts += report.orientationCuts;
    total.splitVertices += report.splitVertices;
  }
  CHECK(total.nonManifoldEdges > 0);
  CHECK(total.sheetCuts > 0);
  CHECK(total.orientationCuts > 0);
  CHECK(total.splitVertices > 0);
}

TEST_CASE("clean: empty, out-of-range and non-finite input is refused") {
  auto empty = cleanMesh(TriMesh{});
  REQUIRE_FALSE(empty.ok());
  CHECK_THAT(empty.status().message(), Catch::Contains("empty mesh"));

  TriMesh cloud;
  cloud.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  auto points = cleanMesh(cloud);
  REQUIRE_FALSE(points.ok());
  CHECK(points.status().message() == "no faces: a point cloud of 3 vertices, which Patchwave does not code");

  TriMesh range = test::icosahedron();
  range.triangles[4][1] = 99;
  auto bad = cleanMesh(range);
  REQUIRE_FALSE(bad.ok());
  CHECK_THAT(bad.status().message(), Catch::Contains("face 4 names vertex 99 of 12"));

  TriMesh nan = test::icosahedron();
  nan.positions[3].y() = std::numeric_limits<double>::quiet_NaN();
  auto bad2 = cleanMesh(nan);
  REQUIRE_FALSE(bad2.ok());
  CHECK_THAT(bad2.status().message(), Catch::Contains("vertex 3") && Catch::Contains("not finite"));

  TriMesh allDegenerate;
  allDegenerate.positions = {{0, 0, 0}, {1, 0, 0}};
  allDegenerate.triangles = {{0, 1, 1}, {0, 0, 0}};
  auto bad3 = cleanMesh(allDegenerate);
  REQUIRE_FALSE(bad3.ok());
  CHECK_THAT(bad3.status().message(), Catch::Contains("every face is degenerate"));
}
