// Stages of the remesher shared between its source files (not public API).
#pragma once

#include <vector>

#include "metric/bvh.h"
#include "patchwave/mesh.h"
#include "patchwave/remesh.h"
#include "patchwave/semi_regular.h"
#include "patchwave/status.h"

namespace patchwave::remeshing {

// A base mesh whose vertices are input vertices: base vertex i is input vertex
// inputVertex[i]; faces keep the input's orientation.
struct BaseMesh {
  std::vector<uint32_t> inputVertex;
  std::vector<Triangle> faces;
};

// Half-edge QEM collapses of a clean mesh (cleanMesh) down to about `targetFaces` faces,
// or as far as topology and the fold-over tests allow. Keeps genus, boundary loops
// (each at least 3 vertices), components and orientation.
BaseMesh decimate(const TriMesh& mesh, size_t targetFaces);

// Vertex normals (vertexNormals()) averaged `iterations` times over each vertex's faces:
// the orientation the remesher keeps. A few folded triangles of a scan then no longer
// decide what counts as a fold-over.
std::vector<Vec3> smoothVertexNormals(const TriMesh& mesh, int iterations = 2);

// The input's smooth normal at point p of face f: the barycentric blend of its vertex
// normals (vertexNormals()), normalised; zero on a degenerate face.
Vec3 smoothNormalAt(const TriMesh& mesh, const std::vector<Vec3>& vertexNormal, uint32_t f, const Vec3& p);

// The smallest angle of triangle abc, in degrees (0 if degenerate).
double smallestAngle(const Vec3& a, const Vec3& b, const Vec3& c);

// How triangle abc faces the input, by the test RemeshReport::flippedVsInput counts: its
// (unnormalised) normal dotted with smoothNormalAt() at the input point nearest its
// centroid; below zero it is flipped. `hint` (may be null) seeds and receives the BVH face.
double facingInput(const metric::TriangleBvh& bvh, const TriMesh& mesh, const std::vector<Vec3>& vertexNormal,
                   const Vec3& a, const Vec3& b, const Vec3& c, uint32_t* hint);

// Quadrisects the base `levels` times, placing every odd vertex on the surface of
// `mesh` (see remesh.h). Counts placements in `report` (pierced, closestPoint, ...).
StatusOr<SemiRegularMesh> resample(const TriMesh& mesh, const BaseMesh& base, int levels,
                                   RemeshReport* report);

}  // namespace patchwave::remeshing
