// The parametrization of the input over the base that decimation builds, as MAPS does:
// when a vertex u collapses onto v, its one-ring is flattened conformally (u at the
// origin, angles scaled to a full turn, or a half turn on the boundary, radii raised to
// the same power), every point parametrized in u's faces (and u itself) is located in the
// flattened new faces around v, and keeps its barycentric coordinates there. At the end
// every input vertex has a place in a face of the base.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "metric/bvh.h"
#include "patchwave/mesh.h"

namespace patchwave::remeshing {

// A point of a mesh's surface: barycentric coordinates (b[0], b[1], 1 - b[0] - b[1]) in
// the corners of face `face`, in that face's vertex order.
struct SurfacePoint {
  uint32_t face = kNone;
  std::array<double, 2> b{0, 0};
  Vec3 on(const std::vector<Vec3>& positions, const Triangle& t) const {
    return b[0] * positions[t[0]] + b[1] * positions[t[1]] + (1 - b[0] - b[1]) * positions[t[2]];
  }
};

// A vertex's one-ring flattened: `ring` its neighbours in order around it (from one
// boundary neighbour to the other on a boundary), `faces` the faces between them (face i
// between ring i and i+1), `flat` each ring vertex's place (the centre at the origin).
struct FlatRing {
  std::vector<uint32_t> ring, faces;
  std::vector<std::array<double, 2>> flat;
  bool closed = true;
  bool valid = false;  // false when the ring cannot be walked or flattened
};

// Builds the flattened ring of u over `faces` (u's faces, `facesOfU`; manifold, oriented).
FlatRing flattenRing(uint32_t u, const std::vector<Vec3>& positions, const std::vector<Triangle>& faces,
                     const std::vector<uint32_t>& facesOfU);

// Whether collapsing u onto ring vertex v keeps the flattened faces the right way round:
// the new fan around v (u's faces without v, u replaced by v) covers the flattened ring
// without a fold, so every point can be placed in it.
bool flatFanValid(const FlatRing& ring, uint32_t v);

// Points parametrized in the faces of a mesh under decimation.
class Parametrization {
 public:
  explicit Parametrization(size_t vertices) : point_(vertices) {}

  // Before u collapses onto v (faces still as they were): moves every point in u's faces,
  // and u's own, into the faces around v that the collapse keeps.
  void collapse(uint32_t u, uint32_t v, const FlatRing& ring, const std::vector<Triangle>& faces);

  // The largest squared distance, after that collapse, between a point that moves (u's
  // own and those in u's faces) and its place on the new fan: what the base would miss of
  // the input there (`positions`: every input vertex, the decimated mesh's among them).
  double collapseError(uint32_t u, uint32_t v, const FlatRing& ring, const std::vector<Triangle>& faces,
                       const std::vector<Vec3>& positions) const;

  // Input vertex i's place: a face of the decimated mesh (kNone while i is a vertex of it).
  const SurfacePoint& point(uint32_t i) const { return point_[i]; }

 private:
  // Where collapsing u onto v puts each moving point: visit(point, kept face, barycentric).
  template <class Visit>
  void mapCollapse(uint32_t u, uint32_t v, const FlatRing& ring, const std::vector<Triangle>& faces,
                   Visit&& visit) const;

  std::vector<SurfacePoint> point_;
  std::vector<std::vector<uint32_t>> pointsIn_;  // per face, the points placed in it
};

// The inverse of the parametrization: a point of the base surface to the input point with
// that parameter. The input's connectivity over its vertices' places on the base (the
// "mapped mesh") covers the base; a base point lies in one of its faces, whose
// barycentric coordinates there give the input point in the same input face.
class InputByParameter {
 public:
  // `place[i]` is input vertex i on the base (SurfacePoint over `baseFaces` of
  // `basePositions`).
  InputByParameter(const TriMesh& input, const std::vector<SurfacePoint>& place, const std::vector<Vec3>& basePositions,
                   const std::vector<Triangle>& baseFaces);
  // The input point whose parameter is q (a point on, or near, the base surface). `hint`
  // (may be null) seeds and receives the mapped face found.
  Vec3 at(const Vec3& q, uint32_t* hint = nullptr) const;
  // The parameter of input point x on input face f: its place on the base.
  Vec3 parameterOf(uint32_t f, const Vec3& x) const;
  const TriMesh& mapped() const { return mapped_; }

 private:
  const TriMesh& input_;
  TriMesh mapped_;
  metric::TriangleBvh bvh_;
};

}  // namespace patchwave::remeshing
