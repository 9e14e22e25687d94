// Stages of the remesher shared between its source files (not public API).
#pragma once

#include <algorithm>
#include <functional>
#include <vector>

#include "core/progress.h"
#include "hierarchy/hierarchy.h"
#include "metric/bvh.h"
#include "patchwave/mesh.h"
#include "patchwave/remesh.h"
#include "patchwave/semi_regular.h"
#include "patchwave/status.h"
#include "remesh/parametrization.h"
#include "wavelet/transform.h"

namespace patchwave::remeshing {

// One-ring buffers hold this many vertices; a vertex of a larger ring is left where it is.
inline constexpr size_t kMaxRing = 64;

// Faces with an angle below this are slivers: the resampler relaxes their odd vertices,
// the report counts their share.
inline constexpr double kSliverDegrees = 5.0;

// Sorts `v` and drops repeats.
template <class T>
void sortUnique(std::vector<T>* v) {
  std::sort(v->begin(), v->end());
  v->erase(std::unique(v->begin(), v->end()), v->end());
}

// An edge along a crease chain: the part of chain `chain` from arc length s0 at vertex a
// to s1 at vertex b (s1 may pass a closed chain's length: at() wraps).
struct CreaseSpan {
  uint32_t a = kNone, b = kNone;
  uint32_t chain = kNone;
  double s0 = 0, s1 = 0;
};

// The input's sharp creases (creases.cpp): chains of input vertices between corners (or
// closed loops), each with its cumulative arc length.
struct CreaseChains {
  std::vector<std::vector<uint32_t>> chains;
  std::vector<std::vector<double>> arc;
  std::vector<uint8_t> closed;
  std::vector<uint32_t> chainOf;  // per input vertex inside a chain (not a corner), else kNone
  std::vector<double> paramOf;    // its arc length along that chain
  std::vector<uint8_t> corner;    // per input vertex: a chain ends, meets others or turns here
  size_t creaseVertices = 0;      // vertices on chains (corners once per chain end)

  bool empty() const { return chains.empty(); }
  // The point at arc length s of a chain.
  Vec3 at(const TriMesh& mesh, uint32_t chain, double s) const;
  // Every input edge along a chain.
  std::vector<CreaseSpan> inputEdges() const;
};

// Creases of a clean mesh: edges whose faces' normals part by more than `angleDegrees`
// (0: none), joined into chains; isolated chains of fewer than three edges are noise.
CreaseChains findCreases(const TriMesh& mesh, double angleDegrees);

// A base mesh whose vertices are input vertices: base vertex i is input vertex
// inputVertex[i]; faces keep the input's orientation. `creases` are its edges along the
// input's crease chains (a and b base vertices).
struct BaseMesh {
  std::vector<uint32_t> inputVertex;
  std::vector<Triangle> faces;
  std::vector<CreaseSpan> creases;
  // Per input vertex, its place on the base (parametrization.h): a base face and
  // barycentric coordinates in it; a base vertex sits at a corner of one of its faces.
  std::vector<SurfacePoint> param;
};

// Half-edge QEM collapses of a clean mesh (cleanMesh) down to about `targetFaces` faces,
// or as far as topology and the fold-over tests allow. Keeps genus, boundary loops
// (each at least 3 vertices), components and orientation, and the creases: corners stay,
// a crease vertex only moves along its chain, so every chain stays a path of base edges.
// With `parametrize`, collapses keep the parametrization unfolded and the base records
// every input vertex's place (BaseMesh::param). `progress`: the share of the collapses
// down to the (smallest) target made. `errorBound` > 0 (with `parametrize`): a collapse
// may move no input point farther than the bound (a share of the bounding box diagonal)
// from its place on the base, the bound growing by kBoundGrowth while nothing collapses
// (RemeshOptions::baseErrorBound).
BaseMesh decimate(const TriMesh& mesh, size_t targetFaces, const CreaseChains& creases = {}, bool parametrize = true,
                  const FractionSink& progress = {}, double errorBound = 0);
// One decimation passing several targets (any order): the base at each, as decimate()
// to that target alone gives it, in the order of `targetFaces`.
std::vector<BaseMesh> decimate(const TriMesh& mesh, const std::vector<size_t>& targetFaces,
                               const CreaseChains& creases = {}, bool parametrize = true,
                               const FractionSink& progress = {}, double errorBound = 0);

// Vertex normals (vertexNormals()) averaged `iterations` times over each vertex's faces:
// the orientation the remesher keeps. A few folded triangles of a scan then no longer
// decide what counts as a fold-over.
std::vector<Vec3> smoothVertexNormals(const TriMesh& mesh, int iterations = 2);

// Smoothed normals per face corner (3 f + k), as smoothVertexNormals but never across a
// crease: each side of a crease keeps its own. Without creases, the vertex normals.
std::vector<Vec3> smoothCornerNormals(const TriMesh& mesh, const CreaseChains& creases, int iterations = 2);

// The input's smooth normal at point p of face f: the barycentric blend of its corner
// normals (smoothCornerNormals()), normalised; zero on a degenerate face.
Vec3 smoothNormalAt(const TriMesh& mesh, const std::vector<Vec3>& cornerNormal, uint32_t f, const Vec3& p);

// The smallest angle of triangle abc, in degrees (0 if degenerate).
double smallestAngle(const Vec3& a, const Vec3& b, const Vec3& c);

// Unit normal of every face (zero where degenerate).
std::vector<Vec3> unitFaceNormals(const TriMesh& mesh);
// Barycentric coordinates of p (in the plane of triangle abc) in abc; (1, 0, 0) when the
// triangle is degenerate.
std::array<double, 3> barycentric3(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// How triangle abc faces the input, by the test RemeshReport::flippedVsInput counts: its
// (unnormalised) normal dotted with smoothNormalAt() at the input point nearest its
// centroid; below zero it is flipped. `hint` (may be null) seeds and receives the BVH face.
double facingInput(const metric::TriangleBvh& bvh, const TriMesh& mesh, const std::vector<Vec3>& cornerNormal,
                   const Vec3& a, const Vec3& b, const Vec3& c, uint32_t* hint);

// No repair move may make an angle around the moved vertex smaller than this (or than
// the smallest one before, if that is smaller already).
inline constexpr double kUnfoldMinDegrees = 1.0;

// The input surface as the resampler's repair passes query it.
struct InputSurface {
  const TriMesh& mesh;
  const metric::TriangleBvh& bvh;
  const std::vector<Vec3>& faceNormal;    // unit normals of the input's faces
  const std::vector<Vec3>& vertexNormal;  // smoothVertexNormals(mesh)
  const std::vector<Vec3>& cornerNormal;  // smoothCornerNormals(mesh, creases)

  Vec3 normalAt(uint32_t f, const Vec3& p) const;  // smoothNormalAt
  // The crossing of the line x + t n, |t| <= reach, nearest to x among input faces facing
  // along n: a thin wall's other side is skipped. False if there is none.
  bool orientedPierce(const Vec3& x, const Vec3& n, double reach, Vec3* out) const;
};

// Unfolding, by the very test RemeshReport::flippedVsInput counts (facingInput): the
// resampler's passes judge a face by the normals where its corners lie, which a face
// across a crease or a thin part can pass while the input under its centroid faces the
// other way, and they stop where even the midpoint stays folded. Movable vertices (from
// `firstMovable` on, not on boundary curves: loopOf < 0) of faces of level `fine` flipped
// by that test move to where fewer faces of their one-ring are flipped: towards the
// ring's centroid, back onto the input first (pierced along the ring's facing, then the
// nearest point, then a wider search inside the ring), left off it only when no point on
// it unfolds more. `surfaceNormal` follows each move; `moved(v, onInput)` hears of it.
// Returns whether no face of that level is left flipped (false: some may be).
// `progress`: the share of its rounds done.
bool unfoldLevel(const InputSurface& input, const Hierarchy& h, int fine, uint32_t firstMovable,
                 const std::vector<int>& loopOf, std::vector<Vec3>* positions, std::vector<Vec3>* surfaceNormal,
                 const std::function<void(uint32_t, bool)>& moved, const FractionSink& progress = {});

// The last resort on the finest level, after unfoldLevel: a face still flipped moves its
// movable corners together (a face bridging a crease, whose corners each keep the
// other's faces flipped when moved alone). Every combination of a few places per corner
// (where it is; halfway to its ring's centroid and there, pierced along the ring's facing
// or nearest; small steps towards each ring vertex, onto the input) is tried, and the one
// with fewest flipped faces around them kept, no angle falling below kUnfoldMinDegrees
// (or the smallest before). `moved(v)` hears of each corner that moved.
void unfoldCorners(const InputSurface& input, const Hierarchy& h, uint32_t firstMovable, const std::vector<int>& loopOf,
                   std::vector<Vec3>* positions, std::vector<Vec3>* surfaceNormal,
                   const std::function<void(uint32_t)>& moved);

// Quadrisects the base `levels` times, placing every odd vertex on the surface of
// `mesh` (see remesh.h). Counts placements in `report` (pierced, closestPoint, ...).
// The crease flag of every base edge of `h` (the hierarchy of `base`).
std::vector<uint8_t> baseCreaseFlags(const Hierarchy& h, const BaseMesh& base);

// Least-squares fit of a remesh's vertices to the input, each along its vertex normal
// (fit.cpp says why and how); vertices flagged in `fixed` stay. The result does not
// depend on `threads` (0: every core).
struct FitReport {
  size_t samples = 0;   // input samples matched to the remesh
  size_t moved = 0;     // vertices moved
  size_t reverted = 0;  // moves taken back where a face would turn too far
  size_t unstable = 0;  // vertices kept at corners of edges whose frames are unstable (fitLevels)
};
// `remeshBvh`: the remesh's, when the caller has it (else built here).
FitReport fitToInput(const TriMesh& input, const std::vector<uint8_t>& fixed, unsigned threads, TriMesh* remesh,
                     const metric::TriangleBvh* remeshBvh = nullptr);
// The same for the finest level of hierarchy `h` (creases marked) at `positions`: its
// boundary and crease vertices stay, and the corners of edges with unstable frames.
FitReport fitLevels(const TriMesh& input, const Hierarchy& h, unsigned threads, std::vector<Vec3>* positions);
// Whether resample() ends with the fit, on how many threads (0: every core).
struct FitRequest {
  bool enabled = false;
  unsigned threads = 0;
};

// Odd vertices of crease edges go to the arc-length midpoint of their chain; the others
// are pierced from their prediction (along the creases) and, with the base's
// parametrization, kept on the right sheet by it or put at their parametric point.
// `progress`: the share of the work done, each level weighed by its edges.
// With `fit` enabled, the finest level is then fitted to `mesh` (fitLevels).
StatusOr<SemiRegularMesh> resample(const TriMesh& mesh, const BaseMesh& base, int levels, const CreaseChains& creases,
                                   RemeshReport* report, const FractionSink& progress = {}, FitRequest fit = {});

}  // namespace patchwave::remeshing
