// The stages of segmentation (patchwave/segment.h describes the pipeline), each on the
// implicit hierarchy, for the encoder, tests and tools.
#pragma once

#include <algorithm>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hierarchy/hierarchy.h"
#include "patchwave/segment.h"
#include "wavelet/transform.h"

namespace patchwave {

// Segments from details in local frames (analyze() with localFrame = true; only the
// polar angle needs the frame, the magnitude does not). Fails if the hierarchy has no
// levels, the details are too few, or the options are out of range.
StatusOr<Partition> segment(const Hierarchy& hierarchy, const std::vector<Vec3>& localDetails,
                            const SegmentOptions& options = {});

// analyze() of the finest positions with `filter`, in local frames, then segment().
StatusOr<Partition> segmentSurface(const Hierarchy& hierarchy, const std::vector<Vec3>& positions,
                                   WaveletFilter filter = WaveletFilter::kButterfly,
                                   const SegmentOptions& options = {});

// Gaussian normalisation of one level's values: clamp to [max(min, m - t s), min(max,
// m + t s)] (m mean, s standard deviation, t = trimSigmas), then map that interval
// affinely onto [0, 1]. A level with no spread maps to 0 (it holds no contrast).
std::vector<double> normalizeLevel(const std::vector<double>& values, double trimSigmas);

// Per detail level j: the normalised magnitudes (and, when `polarAngle`, the normalised
// polar angles in `angles`) of its coefficients, in edge order.
std::vector<std::vector<double>> normalizedMagnitudes(const Hierarchy& hierarchy, const std::vector<Vec3>& localDetails,
                                                      double trimSigmas,
                                                      std::vector<std::vector<double>>* angles = nullptr);

// Mean of `edgeValues` (one per edge of `level`) over the edges incident to each vertex
// of `level` (vertexCount(level) values).
std::vector<double> vertexValues(const Hierarchy& hierarchy, int level, const std::vector<double>& edgeValues);

// Hat-function weights of every vertex of level `fine` over the vertices of level
// `coarse` <= fine: a vertex of the coarse level weighs 1 on itself; an odd vertex of
// edge (a, b) takes the mean of a's and b's weights. All of a vertex's weight lies on
// the corners of one coarse face, so three entries suffice (weight 0 pads).
struct HatWeights {
  std::array<uint32_t, 3> vertex;
  std::array<double, 3> weight;
};
std::vector<HatWeights> hatWeights(const Hierarchy& hierarchy, int coarse, int fine);

// Aggregation onto the vertices of level `support`: perLevel[j] holds vertex values of
// level j (vertexCount(j) entries, j = 0 .. L-1). A finer level j > support is
// restricted: sum_w hat_v(w) x_w / sum_w hat_v(w) over level-j vertices w (the mean of
// v's descendants, nearer ones weighing more); a coarser level is interpolated at v:
// sum_c hat_c(v) x_c. The result is the mean of these over all levels.
std::vector<double> aggregateOnto(const Hierarchy& hierarchy, const std::vector<std::vector<double>>& perLevel,
                                  int support);

// K-means (Lloyd) of `count` points of `dims` coordinates (row-major in `points`) into
// k clusters. Deterministic: centre i starts at min + i / (k-1) (max - min) per
// coordinate (k = 2: the extremes), ties go to the lower centre, and iteration stops
// when no label changes. Clusters are renumbered by ascending sum of their centre's
// coordinates, so 0 is the smoothest; an empty cluster keeps its centre.
struct KMeansResult {
  std::vector<uint8_t> label;  // per point
  std::vector<double> centre;  // k x dims, row-major, in the final order
  int iterations = 0;
};
KMeansResult kmeans(const std::vector<double>& points, int dims, int k, int maxIterations = 100);

// Face clusters of a level from vertex clusters (region growing, after Lavoue et al.
// without their merging step):
//   1. seeds: a face whose three vertices share a cluster takes it;
//   2. growth, in breadth-first rounds from every region at once: a free face next to
//      a region of cluster c may join it if one of its vertices is in c. Among several
//      candidates it takes the cluster most of its vertices are in, then the one it
//      shares most edges with, then the rougher (ties favour rough, as in the 3-of-4
//      rule, so that no feature is lost to the smooth side);
//   3. faces still free (possible with K >= 3) take the cluster of the region they
//      border along most edges, ties to the rougher, repeated until none is left;
//      a connected component with no seed at all takes its vertices' majority cluster.
std::vector<uint8_t> growRegions(const Hierarchy& hierarchy, int level, const std::vector<uint8_t>& vertexCluster,
                                 int clusters);

// The 3-of-4 rule: the cluster of a coarse face from its four children's. A cluster
// held by at least three children wins; otherwise the cluster held by most children,
// and among tied ones the roughest (the paper's 2-2 tie goes to the rough cluster).
uint8_t coarseCluster(const std::array<uint8_t, 4>& children);
// One projection step: fineFaceCluster has 4 F entries (children 4f .. 4f+3 of face f),
// the result F.
std::vector<uint8_t> projectToCoarser(const std::vector<uint8_t>& fineFaceCluster);

// Patches: maximal edge-connected sets of faces of level `level` with one cluster,
// numbered in the order of their lowest face. Returns the patch of every face and
// fills `clusterOfPatch`.
std::vector<uint32_t> connectedPatches(const Hierarchy& hierarchy, int level, const std::vector<uint8_t>& faceCluster,
                                       std::vector<uint8_t>* clusterOfPatch);

// PatchSizes::minFaces = -1: a 64th of the base faces, at least 2.
inline uint32_t automaticMinPatchFaces(uint32_t baseFaces) { return std::max<uint32_t>(2, baseFaces / 64); }

// Merges, smallest first (ties: lowest id), every patch of fewer than minFaces base faces
// into the neighbour it shares the most base edges with (ties: the larger, then the
// lowest id), which keeps its cluster; a patch without neighbours stays. Renumbers the
// patches in the order of their lowest face. Returns how many patches were merged.
size_t mergeSmallPatches(const Hierarchy& hierarchy, uint32_t minFaces, std::vector<uint32_t>* patchOfBaseFace,
                         std::vector<uint8_t>* clusterOfPatch);

// Cuts every patch of more than maxFaces base faces into ceil(faces / maxFaces) edge-
// connected pieces of its cluster: seeds by farthest-point sampling in face-adjacency
// hops inside the patch (the first: the face farthest from the patch's lowest face), then
// every face to the nearest seed by a simultaneous breadth-first growth. Renumbers the
// patches in the order of their lowest face. Returns how many pieces were added.
size_t splitLargePatches(const Hierarchy& hierarchy, uint32_t maxFaces, std::vector<uint32_t>* patchOfBaseFace,
                         std::vector<uint8_t>* clusterOfPatch);

}  // namespace patchwave
