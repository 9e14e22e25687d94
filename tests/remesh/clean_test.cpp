#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "patchwave/remesh.h"
#include "patchwave/topology.h"
#include "support/test_meshes.h"

using namespace patchwave;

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

TEST_CASE("clean: non-manifold meshes are refused with a clear message") {
  // Three triangles on one edge.
  TriMesh fin;
  fin.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  fin.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  auto out = cleanMesh(fin);
  REQUIRE_FALSE(out.ok());
  CHECK(out.status().code() == StatusCode::kTopologyError);
  CHECK_THAT(out.status().message(), Catch::Contains("not a manifold") && Catch::Contains("1 non-manifold edge") &&
                                         Catch::Contains("has 3 faces"));
  // Two cones touching at their apex: a non-manifold vertex.
  TriMesh bowtie;
  bowtie.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
  bowtie.triangles = {{0, 1, 2}, {0, 3, 4}};
  auto out2 = cleanMesh(bowtie);
  REQUIRE_FALSE(out2.ok());
  CHECK_THAT(out2.status().message(), Catch::Contains("1 non-manifold vertex"));
}

TEST_CASE("clean: empty, out-of-range and non-finite input is refused") {
  auto empty = cleanMesh(TriMesh{});
  REQUIRE_FALSE(empty.ok());
  CHECK_THAT(empty.status().message(), Catch::Contains("empty mesh"));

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
