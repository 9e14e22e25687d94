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
// Pipeline (segmentSurface(); the stages are internal, codec/segment/segment_stages.h):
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

#include "patchwave/mesh.h"
#include "patchwave/semi_regular.h"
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
  size_t vertices = 0;         // of the finest level
  size_t faces = 0;            // of the finest level
  size_t regions = 0;          // connected regions of base faces after merging, before
                               // cutting (Table 1); patchCount() counts the pieces
  size_t mergedRegions = 0;    // small regions merged into a neighbour (step 8)
  uint32_t minPatchFaces = 0;  // the merging threshold used (0 or 1: none)
  size_t splitRegions = 0;     // pieces added by cutting large patches (step 9)
  uint32_t maxPatchFaces = 0;  // the cutting threshold used (0: none)
  double roughShare = 0;       // share of finest faces in a patch of cluster >= 1
  int supportLevel = 0;
  size_t supportRegions = 0;     // connected same-cluster face sets on the support
  double supportRoughShare = 0;  // share of support faces (hence of finest faces,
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
  std::vector<double> supportValue;    // aggregated normalised magnitude per support vertex
  std::vector<double> supportAngle;    // the same for the polar angle (empty unless asked)
  std::vector<uint8_t> vertexCluster;  // K-means class per support vertex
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

// Segments a semi-regular mesh: its details by `filter`, in local frames, then the
// pipeline above. Fails if the mesh has no levels or the options are out of range.
StatusOr<Partition> segmentSurface(const SemiRegularMesh& mesh, WaveletFilter filter = WaveletFilter::kButterfly,
                                   const SegmentOptions& options = {});

// Per-face colours of the finest level (of a hierarchy of `levels` levels over the
// partition's base faces) for pictures: one hue per patch (spread by the golden ratio so
// neighbours differ), brightness by cluster so the smooth cluster is the darkest, as in
// the paper's figures.
std::vector<Rgb> patchFaceColors(const Partition& partition, int levels);

}  // namespace patchwave
