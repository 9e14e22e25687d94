#include <catch2/catch.hpp>

#include <algorithm>

#include "patchwave/topology.h"
#include "remesh/remesh_internal.h"
#include "support/test_meshes.h"

using namespace patchwave;
using remeshing::BaseMesh;
using remeshing::decimate;

namespace {

TriMesh baseAsMesh(const TriMesh& input, const BaseMesh& base) {
  TriMesh m;
  for (uint32_t v : base.inputVertex) m.positions.push_back(input.positions[v]);
  m.triangles = base.faces;
  return m;
}

// The base keeps topology and orientation, and no face turns against the input normals
// at its corners.
void checkBase(const TriMesh& input, size_t target, size_t slack) {
  const BaseMesh base = decimate(input, target);
  const TriMesh m = baseAsMesh(input, base);
  CAPTURE(target, base.faces.size());
  CHECK(base.faces.size() <= target + slack);
  const TopologyStats a = analyzeTopology(input), b = analyzeTopology(m);
  CHECK(b.manifold());
  CHECK(b.consistentlyOriented());
  CHECK(b.degenerateFaces == 0);
  CHECK(b.unreferencedVertices == 0);
  CHECK(a.genus == b.genus);
  CHECK(a.boundaryLoops == b.boundaryLoops);
  CHECK(a.components == b.components);
  const std::vector<Vec3> normals = vertexNormals(input.positions, input.triangles);
  size_t against = 0;
  for (const Triangle& t : base.faces) {
    const Vec3 n = (m.positions[t[1]] - m.positions[t[0]]).cross(m.positions[t[2]] - m.positions[t[0]]);
    for (uint32_t v : t) against += n.dot(normals[base.inputVertex[v]]) <= 0;
  }
  CHECK(against == 0);
}

}  // namespace

TEST_CASE("decimate: sphere, torus, grid, cylinder keep their topology") {
  checkBase(test::uvSphere(24, 48), 100, 10);
  checkBase(test::torus(40, 20), 200, 20);
  checkBase(test::grid(24), 60, 10);
  checkBase(test::cylinder(32, 16), 80, 10);
}

TEST_CASE("decimate: base vertices are input vertices, each once") {
  const TriMesh sphere = test::uvSphere(16, 32);
  const BaseMesh base = decimate(sphere, 50);
  std::vector<int> seen(sphere.positions.size(), 0);
  for (uint32_t v : base.inputVertex) {
    REQUIRE(v < sphere.positions.size());
    CHECK(++seen[v] == 1);
  }
}

TEST_CASE("decimate: an asked size below the topological minimum stops there, valid") {
  // A tetrahedron is the smallest closed genus-0 manifold; a torus needs more.
  const BaseMesh sphere = decimate(test::uvSphere(12, 24), 1);
  CHECK(sphere.faces.size() >= 4);
  checkBase(test::uvSphere(12, 24), 1, 1000);
  checkBase(test::torus(24, 12), 1, 1000);
  checkBase(test::grid(8), 1, 1000);
}

TEST_CASE("decimate: boundary loops keep at least three vertices") {
  const TriMesh cyl = test::cylinder(12, 4);
  const BaseMesh base = decimate(cyl, 1);
  const TopologyStats s = analyzeTopology(baseAsMesh(cyl, base));
  CHECK(s.boundaryLoops == 2);
  CHECK(s.boundaryEdges >= 6);
}

namespace {

// Faces facing against the input's smoothed normals at their corners (their sum).
size_t foldedFaces(const TriMesh& input, const BaseMesh& base) {
  const std::vector<Vec3> normals = remeshing::smoothVertexNormals(input);
  size_t folded = 0;
  for (const Triangle& t : base.faces) {
    const Vec3 &a = input.positions[base.inputVertex[t[0]]], &b = input.positions[base.inputVertex[t[1]]],
               &c = input.positions[base.inputVertex[t[2]]];
    const Vec3 sum =
        normals[base.inputVertex[t[0]]] + normals[base.inputVertex[t[1]]] + normals[base.inputVertex[t[2]]];
    folded += !((b - a).cross(c - a).dot(sum) > 0);
  }
  return folded;
}

}  // namespace

TEST_CASE("decimate: folds of the input itself do not survive into the base") {
  // A sphere with one equator vertex dragged sideways across its neighbour: the faces
  // around it fold over (as a scan's crumples do); the base must not keep them.
  TriMesh sphere = test::uvSphere(32, 64);
  uint32_t moved = 0;
  for (uint32_t v = 0; v < sphere.positions.size(); ++v)
    if ((sphere.positions[v] - Vec3(1, 0, 0)).norm() < (sphere.positions[moved] - Vec3(1, 0, 0)).norm()) moved = v;
  sphere.positions[moved] = (sphere.positions[moved] + Vec3(0, 0.3, 0)).normalized();
  BaseMesh identity;
  for (uint32_t v = 0; v < sphere.positions.size(); ++v) identity.inputVertex.push_back(v);
  identity.faces = sphere.triangles;
  REQUIRE(foldedFaces(sphere, identity) > 0);  // the input is folded
  // 3000 of 4032 faces: the fold must go even when the target is met before QEM reaches it.
  for (size_t target : {400, 1500, 3000}) {
    CAPTURE(target);
    const BaseMesh base = decimate(sphere, target);
    CHECK(base.faces.size() <= target + 10);
    CHECK(foldedFaces(sphere, base) == 0);
  }
}

TEST_CASE("decimate: a tall spike of valence 3 does not stay in the base") {
  // Its side faces stand almost upright on the triangle of its neighbours, so every
  // ordinary collapse turns a face too far; left in the base, its tiny fan folds at
  // every level of the remesh (as one in a crumple of the horse did).
  TriMesh sphere = test::uvSphere(12, 24);
  const uint32_t f = 100;
  const Triangle t = sphere.triangles[f];
  const Vec3 c = (sphere.positions[t[0]] + sphere.positions[t[1]] + sphere.positions[t[2]]) / 3.0;
  const uint32_t spike = uint32_t(sphere.positions.size());
  sphere.positions.push_back(c + 0.5 * c.normalized());
  sphere.triangles[f] = {t[0], t[1], spike};
  sphere.triangles.push_back({t[1], t[2], spike});
  sphere.triangles.push_back({t[2], t[0], spike});
  for (size_t target : {200, 80}) {
    const BaseMesh base = decimate(sphere, target);
    CAPTURE(target, base.faces.size());
    CHECK(std::find(base.inputVertex.begin(), base.inputVertex.end(), spike) == base.inputVertex.end());
  }
}
