// Surface distance between two meshes: the yardstick of every Patchwave result.
//
// Area sampling as the MESH and Metro tools do: points are spread over the faces of one
// surface in proportion to area, and each is measured against the other surface with an
// exact point-to-triangle distance found through a BVH.
//   d(X,Y)  = sqrt(1/area(X) * integral over X of d(x,Y)^2)      (RMS)
//   h(X,Y)  = max over x of d(x,Y)                                (Hausdorff)
//   symmetric = max of both directions; PSNR = 20 log10(diag(A) / RMS), A the reference.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "patchwave/mesh.h"
#include "patchwave/status.h"

namespace patchwave {

struct MetricOptions {
  // Samples on each surface: 0 means the default, 10 x max(faces of A, faces of B).
  // Each face of nonzero area gets at least one, so a surface with more such faces than
  // this gets one per face.
  size_t samples = 0;
  // When > 0, overrides `samples`: one sample per (step * diag(A))^2 of area.
  double step = 0.0;
  // Worker threads (0 = hardware concurrency). The result does not depend on it, bit
  // for bit.
  unsigned threads = 0;
  // When set, only samples and vertices of either surface inside this box are measured
  // (the error of a region, e.g. a region of interest); RMS and mean are then over the
  // area inside. The sampling density stays that of the whole surface.
  bool hasRegion = false;
  Box3 region;
  // Called on the caller's thread with the share of the samples measured (both ways);
  // none by default.
  std::function<void(double)> progress;
};

struct OneSidedDistance {
  double rms = 0;        // sqrt(mean of d^2 over the area)
  double mean = 0;       // mean of d over the area
  double hausdorff = 0;  // max of d over the samples and the vertices
  size_t samples = 0;    // area samples measured (vertices are added for the max only)
  size_t vertices = 0;   // vertices measured for the max (those referenced by a face)
  double seconds = 0;    // wall time of this direction's queries, for reports only
};

struct SurfaceDistance {
  OneSidedDistance forward;   // A -> B
  OneSidedDistance backward;  // B -> A
  double rms = 0;             // max(forward.rms, backward.rms)
  double hausdorff = 0;       // max(forward.hausdorff, backward.hausdorff)
  double diagonal = 0;        // bounding-box diagonal of A (the reference)
  double psnr = 0;            // 20 log10(diagonal / rms); +inf when rms == 0
  double buildSeconds = 0;    // wall time of building both BVHs, for reports only
};

// Fails on a mesh without faces, with a face index out of range, with a position that
// is not finite, or whose faces all have zero area; on a negative or NaN step; and on a
// region that holds no sample of one of the surfaces.
// Vertices referenced by a face count towards the Hausdorff distance; unreferenced
// vertices are not part of the surface and are ignored.
StatusOr<SurfaceDistance> surfaceDistance(const TriMesh& reference, const TriMesh& other,
                                          const MetricOptions& options = {});

// Distance from every vertex of `from` (referenced or not) to the surface of `to`, in
// vertex order: the per-vertex error that colours a mesh. Fails when `to` would fail
// above or a position of `from` is not finite.
StatusOr<std::vector<double>> vertexDistances(const TriMesh& from, const TriMesh& to, unsigned threads = 0);

}  // namespace patchwave
