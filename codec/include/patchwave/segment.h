// Segmentation of a semi-regular surface by roughness, from its wavelet details (the
// paper's sections 3 and 4.1): patches of base faces whose details are alike.
//
// Levels. The hierarchy has levels 0 (base) .. L (finest); details of level j sit on the
// edges of level j (their odd vertices appear at level j+1). The paper names the meshes
// of a decomposition M1 (one split coarser than the input) .. Mn = Mc (the base). So:
//   - rule 1 ("first resolution level", M1) works on level L-1 of the hierarchy, the
//     coarser mesh of the finest decomposition, whose edges carry the finest details;
//   - rule 2 ("coarsest level", Mc) works on level 0, the base.
// With L = 1 both are the base. The level a rule works on is its "support".
//
// Pipeline (segment()):
//   1. Per detail level, the magnitude |d| of every coefficient, Gaussian-normalised
//      with outlier trimming into [0, 1] (normalizeLevel).
//   2. Per detail level j, a value per vertex of level j: the mean over the level-j
//      edges incident to it (vertexValues). The paper found vertex-based classification
//      best; the incident-edge mean gives coarse vertices a value too, so every level's
//      values live on a whole mesh of the hierarchy.
//   3. Aggregation onto the support: the mean over detail levels, each level weighing
//      the same (aggregateOnto). Finer levels are restricted (descendants averaged with
//      the support's hat functions), coarser ones interpolated.
//   4. K-means of the support's vertices (kmeans), clusters ordered by mean: cluster 0
//      is the smoothest, K-1 the roughest.
//   5. Region growing on the support's faces (growRegions), from seeds whose three
//      vertices share a cluster; no region merging (the paper's choice).
//   6. Rule 1 only: the face clusters projected down to the base, one level at a time,
//      by the 3-of-4 rule (projectToCoarser).
//   7. Patches: edge-connected sets of base faces of one cluster (connectedPatches).
//   8. Small patches merged into the neighbour they share most base edges with
//      (mergeSmallPatches). Every patch costs an index record and every border a seam
//      stream and one-sided stencils; the paper counts 5 to 16 regions, rule 1 here
//      finds 50 to 60 on the same models without this step, most of a few base faces.
//   9. Large patches cut into compact pieces of one cluster (splitLargePatches): a
//      roughness class spreads over the whole body (the smooth patch of a horse reaches
//      from its head to its legs), and a region of interest or a view fetches whole
//      patches, so a patch should be a place, not only a class.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "patchwave/hierarchy.h"
#include "patchwave/mesh.h"
#include "patchwave/status.h"
#include "patchwave/wavelet.h"

namespace patchwave {

enum class AggregationRule : uint8_t {
  kFirstLevel = 1,  // rule 1: support level L-1, then the 3-of-4 projection to the base
  kCoarsest = 2,    // rule 2: support level 0
};

// The level rule `rule` segments on, for a hierarchy of `levels` >= 1 levels.
inline int supportLevel(AggregationRule rule, int levels) {
  return rule == AggregationRule::kFirstLevel ? levels - 1 : 0;
}

// The patch sizes segmentation keeps (steps 8 and 9); encode takes the same.
struct PatchSizes {
  // Patches of fewer base faces are merged into a neighbour (step 8). -1: automatic,
  // base faces / 64 (at least 2); 0 or 1: no merging.
  int minFaces = -1;
  // Patches of more base faces are cut into compact pieces (step 9). 0: no cutting (the
  // default: on the horse, cutting at an eighth of the base faces costs 1.4-2.2 dB at 1-2
  // b/v for more seams, and helps a region of interest); -1: max(16, base faces / 8).
  int maxFaces = 0;
};

struct SegmentOptions {
  AggregationRule rule = AggregationRule::kFirstLevel;
  int clusters = 2;  // K of the K-means, 1 .. 16
  // Trimming of the Gaussian normalisation: values beyond mean +- trimSigmas standard
  // deviations (of that level) are clamped. 2 keeps the usual 95% confidence interval:
  // magnitude histograms have a long tail, and a handful of spikes would otherwise push
  // every other coefficient near 0 after the map to [0, 1].
  double trimSigmas = 2.0;
  // Also classify by the polar angle of each detail (its angle with the normal line,
  // 0 .. pi/2, so inward and outward details count alike), as a
  // second coordinate of the K-means. Useful for remeshes whose details are not normal.
  bool polarAngle = false;
  int maxIterations = 100;  // K-means (Lloyd) iterations at most
  PatchSizes sizes;
};

struct SegmentStatistics {
  size_t vertices = 0;       // of the finest level
  size_t faces = 0;          // of the finest level
  size_t regions = 0;        // connected regions of base faces after merging, before
                             // cutting (Table 1); patchCount() counts the pieces
  size_t mergedRegions = 0;  // small regions merged into a neighbour (step 8)
  uint32_t minPatchFaces = 0;  // the merging threshold used (0 or 1: none)
  size_t splitRegions = 0;     // pieces added by cutting large patches (step 9)
  uint32_t maxPatchFaces = 0;  // the cutting threshold used (0: none)
  double roughShare = 0;     // share of finest faces in a patch of cluster >= 1
  int supportLevel = 0;
  size_t supportRegions = 0;      // connected same-cluster face sets on the support
  double supportRoughShare = 0;   // share of support faces (hence of finest faces,
                                  // each with as many descendants) of cluster >= 1:
                                  // the paper's "rough triangle rate on the classification"
};

struct Partition {
  std::vector<uint32_t> patchOfBaseFace;  // patch id per base face, 0 .. patches-1
  std::vector<uint8_t> clusterOfPatch;    // cluster per patch, 0 = smoothest
  int clusters = 2;
  AggregationRule rule = AggregationRule::kFirstLevel;

  // For pictures and reports:
  int supportLevel = 0;
  std::vector<double> supportValue;   // aggregated normalised magnitude per support vertex
  std::vector<double> supportAngle;   // the same for the polar angle (empty unless asked)
  std::vector<uint8_t> vertexCluster; // K-means class per support vertex
  // K-means centres, clusters x dims row-major: (magnitude) or (magnitude, angle).
  std::vector<double> clusterCentre;
  // faceCluster[j]: cluster per face of level j for j = supportLevel down to 0 (rule 1:
  // the region growing, then each projection step; rule 2: level 0 only). Other levels
  // are empty.
  std::vector<std::vector<uint8_t>> faceCluster;

  SegmentStatistics stats;

  size_t patchCount() const { return clusterOfPatch.size(); }
  uint8_t clusterOfBaseFace(uint32_t f) const { return clusterOfPatch[patchOfBaseFace[f]]; }
};

// Segments from details in local frames (analyze() with localFrame = true; only the
// polar angle needs the frame, the magnitude does not). Fails if the hierarchy has no
// levels, the details are too few, or the options are out of range.
StatusOr<Partition> segment(const Hierarchy& hierarchy, const std::vector<Vec3>& localDetails,
                            const SegmentOptions& options = {});

// analyze() of the finest positions with `filter`, in local frames, then segment().
StatusOr<Partition> segmentSurface(const Hierarchy& hierarchy, const std::vector<Vec3>& positions,
                                   WaveletFilter filter = WaveletFilter::kButterfly,
                                   const SegmentOptions& options = {});

// Per-face colours of the finest level for pictures: one hue per patch (spread by the
// golden ratio so neighbours differ), brightness by cluster so the smooth cluster is the
// darkest, as in the paper's figures.
std::vector<Rgb> patchFaceColors(const Hierarchy& hierarchy, const Partition& partition);

// ---- The stages, for tests and tools -------------------------------------------------

// Gaussian normalisation of one level's values: clamp to [max(min, m - t s), min(max,
// m + t s)] (m mean, s standard deviation, t = trimSigmas), then map that interval
// affinely onto [0, 1]. A level with no spread maps to 0 (it holds no contrast).
std::vector<double> normalizeLevel(const std::vector<double>& values, double trimSigmas);

// Per detail level j: the normalised magnitudes (and, when `polarAngle`, the normalised
// polar angles in `angles`) of its coefficients, in edge order.
std::vector<std::vector<double>> normalizedMagnitudes(const Hierarchy& hierarchy,
                                                      const std::vector<Vec3>& localDetails,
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
  std::vector<uint8_t> label;   // per point
  std::vector<double> centre;   // k x dims, row-major, in the final order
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
