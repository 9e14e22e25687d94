// Remeshing: any triangle mesh to a semi-regular mesh (hierarchy.h numbering)
// whose wavelet details lie almost along the decoder's normal.
//
// Pipeline (codec/remesh/): clean (weld, drop degenerate/duplicate faces and tiny
// components, make manifold, orient) -> base mesh by half-edge QEM
// collapses that keep genus, boundary loops and orientation and refuse fold-overs, so
// base vertices are input vertices -> L quadrisections, each odd vertex pierced from its
// Butterfly prediction along the frame normal the decoder computes (wavelet.h), with a
// fallback to the closest surface point and, where a child face would fold against the
// input's smoothed normal, tangential relaxation, then the surface point closest to the
// edge midpoint, then the midpoint; odd vertices of boundary edges go to the arc-length midpoint of the input
// boundary curve between their endpoints. Last, each level's odd vertices of slivers (an
// angle below 5 degrees) and of faces still folded move tangentially towards their
// one-ring's centroid and back onto the input, when that widens the angles or unfolds;
// then faces flipped by the report's own test (flippedVsInput) are unfolded the same way,
// off the input only where no point on it unfolds as much.
// Native only (patchwave_remesh: the BVH of patchwave_metric).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "patchwave/mesh.h"
#include "patchwave/metric.h"
#include "patchwave/progress.h"
#include "patchwave/semi_regular.h"
#include "patchwave/status.h"
#include "patchwave/topology.h"
#include "patchwave/wavelet.h"

namespace patchwave {

// ---- cleaning -------------------------------------------------------------------------

struct CleanReport {
  size_t weldedVertices = 0;     // merged into an earlier vertex at the same position
  size_t degenerateFaces = 0;    // dropped: a repeated vertex (after welding)
  size_t duplicateFaces = 0;     // dropped: same three vertices as an earlier face
  size_t droppedComponents = 0;  // components of few faces beside a larger one
  size_t droppedComponentFaces = 0;
  size_t unreferencedVertices = 0;  // dropped
  size_t reorientedFaces = 0;       // flipped to agree with their component
  // Connectivity made manifold (after welding, which can make it non-manifold):
  size_t nonManifoldEdges = 0;     // edges of more than two faces, cut into manifold sheets
  size_t separatedFaces = 0;       // faces of those edges left alone there (a sheet's border)
  size_t sheetCuts = 0;            // further edges cut where two sheets still met
  size_t orientationCuts = 0;      // edges cut where two faces could not agree (Moebius-like)
  size_t splitVertices = 0;        // vertices split into one copy per fan of faces
  size_t addedVertices = 0;        // the copies (at the same positions)
  std::vector<std::string> notes;  // one line per repair, for the user
};

struct CleanOptions {
  // Components of at most this many faces are dropped when a larger one exists.
  size_t tinyComponentFaces = 8;
};

// A mesh the remesher can take: manifold, consistently oriented, no degenerate,
// duplicate or unreferenced elements. Non-manifold edges are cut into manifold sheets
// (faces on either side of a solid's inside paired first), non-manifold vertices split
// into their fans, and components that cannot be oriented (Moebius-like) cut where their
// faces disagree. Fails only on an empty mesh, one without faces (a point cloud), an
// index out of range or a position that is not finite, naming the first offender.
StatusOr<TriMesh> cleanMesh(const TriMesh& input, const CleanOptions& options = {}, CleanReport* report = nullptr);

// ---- sizing and remeshing -------------------------------------------------------------

struct RemeshOptions {
  int levels = 0;          // 0: chosen from the target
  size_t baseFaces = 0;    // 0: chosen from the target
  size_t maxVertices = 0;  // 0: no cap; else the semi-regular mesh has at most this many
  // Semi-regular vertices per input vertex of the first try, when nothing else is given.
  double vertexRatio = 2.5;
  // Sized by quality: while the remesh's PSNR against the input stays below this, it is
  // made again with twice the vertices, up to maxVertexRatio times the input's and at
  // most maxFaces faces, and stops early when growing stops paying (under
  // kMinSizingGain dB). 0: one try. Needs `measure`; explicit levels and base faces
  // leave nothing to size.
  double targetPsnr = 80;
  double maxVertexRatio = 8;
  // Edges whose faces meet at more than this dihedral angle are creases: kept as base
  // edges, their odd vertices on the input's crease curves (0: no creases).
  double creaseAngleDegrees = 40;
  // A parametrization of the input over the base, built while decimating (MAPS): a
  // normal crossing is taken only on the sheet its parameter says, and where none is,
  // the input point with the odd vertex's parameter.
  bool parametrize = true;
  // Last, every vertex off boundaries and creases moves along its normal so that the
  // finest faces pass through the input in the least-squares sense, rather than cutting
  // chords under it from vertices on it (remesh/fit.cpp): bunny 82.83 -> 84.98 dB,
  // horse 88.20 -> 90.02, venus 85.23 -> 88.01 at the default sizes.
  bool fit = true;
  // > 0: the base is decimated by bounded error instead of quadric order alone: no
  // collapse moves an input point (through the parametrization) farther than this share
  // of the diagonal from the base, the bound growing by half whenever nothing is left
  // within it. An experiment for coarse bases, off by default. On 240 base faces, 5
  // levels, creases off, 5e-4: the horse 60.2 -> 82.8 dB (its hooves kept), venus 84.8
  // -> 84.6, the bunny 83.2 -> 66.4 (an ear lost; 79.9 at 1e-3). The base takes about
  // twice as long.
  double baseErrorBound = 0;
  size_t maxFaces = size_t(1) << 22;  // ~2M vertices: the remesher's memory and time bound
  unsigned threads = 0;               // for measuring (surface metric)
  bool measure = true;                // fill RemeshReport's error, share, flips
  // Stages clean, base mesh, then levels and measure for each try, as they run
  // (progress.h); none by default.
  ProgressSink progress;
};

// Sizing stops growing when a try gains less than this over the one before (dB).
inline constexpr double kMinSizingGain = 0.5;
// Area samples a surface, at most, of the remesh's measure (every face keeps one).
inline constexpr size_t kMaxRemeshSamples = size_t(3) << 20;

// A try of the sizing loop, for the report.
struct RemeshTry {
  int levels = 0;
  size_t baseFaces = 0, vertices = 0;
  double vertexRatio = 0, psnr = 0;
};

struct RemeshReport {
  CleanReport clean;
  size_t inputVertices = 0, inputFaces = 0;  // after cleaning
  int levels = 0;
  size_t baseVertices = 0, baseFaces = 0;
  size_t targetBaseFaces = 0;    // what sizing asked of the decimator
  std::vector<RemeshTry> tries;  // the sizing loop's, in order; the result is the best
  std::string sizing;            // what sizing chose and why, one line
  // Placement of odd vertices, over all levels.
  size_t pierced = 0, closestPoint = 0, relaxed = 0, smoothed = 0, midpoint = 0, boundaryCurve = 0, creaseCurve = 0;
  size_t parametric = 0;  // at their parametric point: no normal crossing on their sheet
  // The least-squares fit (RemeshOptions::fit): vertices moved along their normals, and
  // moves taken back where a face would have turned.
  size_t fitMoved = 0, fitReverted = 0;
  // Sharp creases of the input (RemeshOptions::creaseAngleDegrees): chains, the vertices
  // on them, and the base edges that follow them.
  size_t creaseChains = 0, creaseVertices = 0, baseCreaseEdges = 0;
  // relaxed: moved tangentially (then back onto the surface) to undo a fold;
  // smoothed: moved the same way to widen the smallest angle of a sliver around it;
  // midpoint: left off the surface (an edge midpoint, or a relaxed place that alone
  // unfolds its one-ring).
  // Measured when options.measure.
  SurfaceDistance distance;  // input (reference) vs remesh
  DetailStatistics details;  // Butterfly, decoder frames
  double minAngleDegrees = 0;
  double sliverShare = 0;      // share of faces with an angle below 5 degrees
  size_t flippedVsParent = 0;  // children whose normal opposes their parent's
  size_t flippedVsInput = 0;   // faces whose normal opposes the input's nearby
  TopologyStats inputTopology, outputTopology;
  bool topologyPreserved = false;  // genus, boundary loops, components, manifold
  double cleanSeconds = 0, decimateSeconds = 0, resampleSeconds = 0, measureSeconds = 0;
};

// How many levels and base faces `options` asks for on a mesh of `vertices` vertices
// and `faces` faces: explicit values win; otherwise about vertexRatio x vertices (capped
// by maxVertices) in at most 5 levels over a base of at least a few hundred faces.
struct RemeshSize {
  int levels = 0;
  size_t baseFaces = 0;
};
RemeshSize chooseRemeshSize(size_t vertices, size_t faces, const RemeshOptions& options);

// The whole pipeline. The result's positions are in the implicit numbering, base
// vertices first; toTriMesh() gives faces in hierarchical order.
StatusOr<SemiRegularMesh> remesh(const TriMesh& input, const RemeshOptions& options = {},
                                 RemeshReport* report = nullptr);

// Quality figures of a semi-regular mesh against the surface it samples (fills the
// measured fields of `report`; `input` is the reference of the distance).
// Flips are judged by the input's normals on each side of its creases (as remeshing
// finds them at `creaseAngleDegrees`).
Status measureRemesh(const TriMesh& input, const SemiRegularMesh& sr, unsigned threads, RemeshReport* report,
                     double creaseAngleDegrees = 40);

}  // namespace patchwave
