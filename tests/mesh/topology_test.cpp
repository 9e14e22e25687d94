#include <catch2/catch.hpp>

#include "patchwave/topology.h"
#include "support/test_meshes.h"

using namespace patchwave;

TEST_CASE("closed genus-0 meshes", "[topology]") {
  for (const TriMesh& m : {test::icosahedron(), test::cube(), test::uvSphere(8, 12)}) {
    const TopologyStats s = analyzeTopology(m);
    CHECK(s.boundaryEdges == 0);
    CHECK(s.boundaryLoops == 0);
    CHECK(s.components == 1);
    CHECK(s.genus == 0);
    CHECK(s.eulerCharacteristic == 2);
    CHECK(s.manifold());
    CHECK(s.consistentlyOriented());
    CHECK(s.edges * 2 == s.faces * 3);
  }
}

TEST_CASE("torus, cylinder and grid", "[topology]") {
  const TopologyStats torus = analyzeTopology(test::torus(8, 6));
  CHECK(torus.genus == 1);
  CHECK(torus.eulerCharacteristic == 0);
  const TopologyStats cyl = analyzeTopology(test::cylinder(10, 3));
  CHECK(cyl.boundaryLoops == 2);
  CHECK(cyl.boundaryEdges == 20);
  CHECK(cyl.genus == 0);
  const TopologyStats grid = analyzeTopology(test::grid(4));
  CHECK(grid.boundaryLoops == 1);
  CHECK(grid.boundaryEdges == 16);
  CHECK(grid.eulerCharacteristic == 1);
}

TEST_CASE("two components, unreferenced and degenerate elements", "[topology]") {
  TriMesh m = test::icosahedron();
  const TriMesh other = test::cube();
  const uint32_t offset = uint32_t(m.positions.size());
  m.positions.insert(m.positions.end(), other.positions.begin(), other.positions.end());
  for (Triangle t : other.triangles) m.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  m.positions.push_back(Vec3(9, 9, 9));  // unreferenced
  m.triangles.push_back({0, 0, 1});      // degenerate
  const TopologyStats s = analyzeTopology(m);
  CHECK(s.components == 2);
  CHECK(s.unreferencedVertices == 1);
  CHECK(s.degenerateFaces == 1);
  CHECK(s.eulerCharacteristic == 4);
  CHECK(s.genus == 0);
}

TEST_CASE("non-manifold edge, non-manifold vertex, flipped face", "[topology]") {
  // Three triangles on one edge.
  TriMesh fin;
  fin.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1)};
  fin.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  CHECK(analyzeTopology(fin).nonManifoldEdges == 1);

  // Two triangles touching at one vertex (a bow tie).
  TriMesh bowtie;
  bowtie.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(-1, 0, 0), Vec3(-1, -1, 0)};
  bowtie.triangles = {{0, 1, 2}, {0, 3, 4}};
  const TopologyStats s = analyzeTopology(bowtie);
  CHECK(s.nonManifoldVertices == 1);
  CHECK(s.nonManifoldEdges == 0);
  CHECK(s.components == 1);

  TriMesh flipped = test::icosahedron();
  std::swap(flipped.triangles[3][0], flipped.triangles[3][1]);
  CHECK(analyzeTopology(flipped).misorientedEdges == 3);
  CHECK_FALSE(analyzeTopology(flipped).consistentlyOriented());
}

TEST_CASE("out-of-range indices do not crash the statistics", "[topology]") {
  TriMesh m = test::icosahedron();
  m.triangles.push_back({0, 1, 99});
  CHECK(analyzeTopology(m).degenerateFaces == 1);
}
