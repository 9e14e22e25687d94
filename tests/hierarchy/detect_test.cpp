#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>

#include "hierarchy/hierarchy.h"
#include "patchwave/io.h"
#include "patchwave/semi_regular.h"
#include "support/test_meshes.h"

using namespace patchwave;

namespace {

// The implicit faces of a detected mesh, mapped back, are the input's faces.
void checkFaces(const SemiRegularMesh& sr, const TriMesh& fine) {
  auto mesh = toTriMesh(sr);
  REQUIRE(mesh.ok());
  CHECK(sameFaces(mesh->triangles, sr.inputIndex, fine.triangles));
}

// Detects the hierarchy of a shuffled copy and checks it reproduces that copy. With an
// extraordinary vertex the split is unique, and it must be the one that made the mesh;
// a fully regular mesh (torus, cylinder) has several, any of which is correct.
void checkRoundTrip(const TriMesh& base, int levels, uint32_t seed, bool uniqueSplit = true) {
  const TriMesh fine = test::shuffled(test::midpointSubdivide(base, levels), seed);
  auto sr = detectSubdivision(fine);
  REQUIRE(sr.ok());
  CHECK(sr->levels == levels);
  checkFaces(*sr, fine);
  CHECK(sr->baseVertexCount == base.positions.size());
  CHECK(sr->baseFaces.size() == base.triangles.size());
  REQUIRE(sr->inputIndex.size() == fine.positions.size());
  for (size_t i = 0; i < fine.positions.size(); ++i) CHECK(sr->positions[i] == fine.positions[sr->inputIndex[i]]);
  // Every odd vertex sits at the midpoint of its edge, as the subdivision put it.
  if (!uniqueSplit) return;
  auto h = Hierarchy::build(sr->baseVertexCount, sr->baseFaces, sr->levels);
  REQUIRE(h.ok());
  for (int j = 0; j < levels; ++j)
    for (uint32_t e = 0; e < h->edgeCount(j); ++e) {
      const Edge& edge = h->edge(j, e);
      const Vec3 mid = 0.5 * (sr->positions[edge.vertex[0]] + sr->positions[edge.vertex[1]]);
      CHECK((sr->positions[h->oddVertex(j, e)] - mid).norm() < 1e-12);
    }
}

}  // namespace

TEST_CASE("detection round trip on shuffled semi-regular meshes", "[detect]") {
  checkRoundTrip(test::icosahedron(), 3, 1);
  checkRoundTrip(test::uvSphere(5, 7), 2, 2);         // extraordinary poles
  checkRoundTrip(test::grid(3), 2, 3);                // boundary
  checkRoundTrip(test::torus(5, 4), 2, 4, false);     // genus 1, no extraordinary vertex
  checkRoundTrip(test::cylinder(5, 3), 1, 5, false);  // two boundaries, all valences regular
}

TEST_CASE("irregular meshes have no levels and are their own base", "[detect]") {
  const TriMesh sphere = test::uvSphere(6, 9);
  auto sr = detectSubdivision(test::shuffled(sphere, 7));
  REQUIRE(sr.ok());
  CHECK(sr->levels == 0);
  CHECK(sr->baseFaces.size() == sphere.triangles.size());
  // One split of an irregular base finds exactly that one level.
  auto once = detectSubdivision(test::midpointSubdivide(sphere, 1));
  REQUIRE(once.ok());
  CHECK(once->levels == 1);
}

TEST_CASE("maxLevels caps the detection", "[detect]") {
  auto sr = detectSubdivision(test::midpointSubdivide(test::icosahedron(), 3), 2);
  REQUIRE(sr.ok());
  CHECK(sr->levels == 2);
  CHECK(sr->baseFaces.size() == 80);
}

TEST_CASE("detection refuses meshes it cannot number", "[detect]") {
  TriMesh m = test::icosahedron();
  m.positions.push_back(Vec3(5, 5, 5));
  auto unused = detectSubdivision(m);
  REQUIRE_FALSE(unused.ok());
  CHECK(unused.status().message().find("not used") != std::string::npos);
  TriMesh flipped = test::icosahedron();
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  CHECK_FALSE(detectSubdivision(flipped).ok());
}

TEST_CASE("subdivision levels of the shared meshes", "[detect][shared]") {
  const std::filesystem::path dir = PATCHWAVE_SHARED_DATA;
  const std::pair<const char*, int> expected[] = {
      {"3holes_sr2.ply", 2},     {"elephant_sr2.ply", 2}, {"eight_sr2.ply", 2},  {"bunny_open_sr3.ply", 3},
      {"bunny_sgim_sr7.ply", 7}, {"casting.ply", 1},      {"david-head.ply", 1}, {"horse.ply", 0}};
  for (const auto& [name, levels] : expected) {
    INFO(name);
    auto mesh = readMesh((dir / name).string());
    REQUIRE(mesh.ok());
    auto sr = detectSubdivision(*mesh);
    REQUIRE(sr.ok());
    CHECK(sr->levels == levels);
  }
}

TEST_CASE("renumbering onto a reordered base keeps every position", "[detect]") {
  auto sr = detectSubdivision(test::midpointSubdivide(test::uvSphere(4, 5), 2));
  REQUIRE(sr.ok());
  // A new base numbering: vertices reversed, faces reversed and rotated.
  const uint32_t V0 = sr->baseVertexCount;
  std::vector<uint32_t> newToOld(V0), oldToNew(V0);
  for (uint32_t v = 0; v < V0; ++v) newToOld[v] = V0 - 1 - v, oldToNew[V0 - 1 - v] = v;
  std::vector<Triangle> faces;
  for (auto it = sr->baseFaces.rbegin(); it != sr->baseFaces.rend(); ++it)
    faces.push_back({oldToNew[(*it)[1]], oldToNew[(*it)[2]], oldToNew[(*it)[0]]});
  auto moved = renumberOntoBase(*sr, V0, faces, newToOld);
  REQUIRE(moved.ok());
  CHECK(moved->baseFaces == faces);
  REQUIRE(moved->positions.size() == sr->positions.size());
  for (uint32_t v = 0; v < V0; ++v) CHECK(moved->positions[v] == sr->positions[newToOld[v]]);
  // Same surface: the face sets agree through the input indices.
  auto a = toTriMesh(*sr), b = toTriMesh(*moved);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  std::vector<Triangle> aFaces = a->triangles, bFaces = b->triangles;
  for (Triangle& t : aFaces)
    for (uint32_t& v : t) v = sr->inputIndex[v];
  CHECK(sameFaces(bFaces, moved->inputIndex, aFaces));
  // A map that does not fit the base is refused.
  CHECK_FALSE(renumberOntoBase(*sr, V0, faces, std::vector<uint32_t>(V0, 0)).ok());
}
