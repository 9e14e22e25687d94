// Patches and seams: the surface cut into parts that decode on their own.
//
// A partition gives every base face a patch. An odd vertex of any level belongs to
// - its patch, when its edge lies inside one patch or on the mesh boundary (one face);
// - a seam, when its edge lies on a base edge between two patches: the seam of that
//   pair of patches. Each seam is coded once, in its own stream, shared by both sides.
// Streams are numbered patches first (0 .. P-1), then seams (P .. P+S-1).
//
// Independence. The decoder of patch p has the base, p's stream and the streams of p's
// seams: "available" vertices are base vertices, p's own and its seams' vertices.
// - Level 0 needs base vertices only: every vertex there takes the global stencil.
// - Above it, a patch vertex is predicted from available vertices only: a wing that is
//   not available is reflected (x + y - z, as at a mesh boundary), a ring with an
//   unavailable vertex makes its centre a boundary vertex (no modified stencil), a
//   boundary neighbour that is not available gives the three-point rule.
// - A seam vertex is predicted along its seam only: the four-point rule on the seam's
//   chain of the same level (a chain is a path of the seam's base edges through
//   vertices where exactly two of them meet, or a loop), the three-point rule at a chain
//   end, the midpoint on a chain of one segment.
// - Both corrected by the reference: the base subdivided by the global Butterfly with
//   no details, which every decoder can make. A vertex whose rule the patches change
//   gets its rule's prediction plus (global stencil - its rule) evaluated on the
//   reference, so the one-sided rules' sideways pull (a shape term) is not coded; what
//   is left is their difference applied to the details, which is small.
// - Seam frames: the global stencil's frame on the reference (both sides have it).
//   Nothing outside the seam's stream and the base enters, so both sides decode a seam
//   identically.
// With one patch there are no seams and every vertex is available: the global codec.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "coding/coding.h"
#include "hierarchy/hierarchy.h"
#include "patchwave/mesh.h"
#include "patchwave/status.h"
#include "wavelet/transform.h"

namespace patchwave {

struct SeamInfo {
  std::array<uint32_t, 2> patch{};  // the two patches, patch[0] < patch[1]
  std::vector<uint32_t> baseEdges;  // its base edges, increasing
};

// One seam edge of some level and its four-point support along the chain: x0, x1 the
// edge's endpoints in chain order, o0 next to x0 and o1 next to x1 (kNone at a chain end).
struct SeamSegment {
  uint32_t edge = 0, baseEdge = 0;
  uint32_t x0 = 0, x1 = 0, o0 = kNone, o1 = kNone;
};

class PatchLayout {
 public:
  // Fails if a base face names a patch >= patchCount or if patchCount is 0.
  static StatusOr<PatchLayout> build(const Hierarchy& hierarchy, const std::vector<uint32_t>& patchOfBaseFace,
                                     uint32_t patchCount);

  uint32_t patchCount() const { return patchCount_; }
  uint32_t seamCount() const { return uint32_t(seams_.size()); }
  uint32_t streamCount() const { return patchCount_ + seamCount(); }
  bool isSeamStream(uint32_t stream) const { return stream >= patchCount_; }
  const SeamInfo& seam(uint32_t s) const { return seams_[s]; }
  const std::vector<uint32_t>& patchOfBaseFace() const { return patchOfBaseFace_; }
  // Seams of patch p, increasing.
  const std::vector<uint32_t>& seamsOfPatch(uint32_t p) const { return seamsOfPatch_[p]; }
  // The streams patch p's decoder needs: p, then the seam streams of its seams.
  std::vector<uint32_t> streamsOfPatch(uint32_t p) const;

  // Stream owning coefficient k (k = odd vertex - V_0).
  uint32_t owner(uint32_t k) const { return owner_[k]; }
  // Whether patch p's decoder has vertex v exactly.
  bool available(uint32_t v, uint32_t p) const {
    if (v < baseVertexCount_) return true;
    const uint32_t o = owner_[v - baseVertexCount_];
    if (o == p) return true;
    if (o < patchCount_) return false;
    const SeamInfo& s = seams_[o - patchCount_];
    return s.patch[0] == p || s.patch[1] == p;
  }
  // Seam edges of a level with their chain support, in increasing edge order.
  const std::vector<SeamSegment>& seamSegments(int level) const { return segments_[level]; }

  // Roots of a stream's trees (global coefficients), and the trees themselves.
  const std::vector<uint32_t>& roots(uint32_t stream) const { return roots_[stream]; }
  StatusOr<CoefficientTree> tree(const Hierarchy& hierarchy, uint32_t stream) const;

 private:
  uint32_t patchCount_ = 0, baseVertexCount_ = 0;
  std::vector<uint32_t> patchOfBaseFace_;
  std::vector<SeamInfo> seams_;
  std::vector<std::vector<uint32_t>> seamsOfPatch_;
  std::vector<uint32_t> owner_;
  std::vector<std::vector<SeamSegment>> segments_;  // per level < L
  std::vector<std::vector<uint32_t>> roots_;
};

// Details (coefficient order, local frames) of the finest positions, every patch with
// its own filter (filters[p]; a single entry applies to all) and the rules above.
std::vector<Vec3> analyzePatches(const Hierarchy& hierarchy, const PatchLayout& layout,
                                 const std::vector<Vec3>& positions, const std::vector<WaveletFilter>& filters);

// Positions of every level up to `depth` (levels() when negative) from the base and the
// details (coefficient order; missing entries count as 0).
std::vector<Vec3> synthesizePatches(const Hierarchy& hierarchy, const PatchLayout& layout,
                                    const std::vector<Vec3>& basePositions, const std::vector<Vec3>& details,
                                    const std::vector<WaveletFilter>& filters, int depth = -1);

// The faces of a surface whose patches stop at different depths (patchDepth[p], 0 ..
// levels()), over positions of every level up to the largest depth (synthesizePatches).
// A seam is refined to the finer of its two sides; a face of the coarser side whose edge
// carries those finer seam vertices is split into a fan (from its opposite corner when
// one edge is refined, else from a new centre vertex appended to `positions`), so the
// result has no cracks and no T-junctions. facePatch (optional) gets each face's patch.
std::vector<Triangle> patchFaces(const Hierarchy& hierarchy, const PatchLayout& layout,
                                 const std::vector<int>& patchDepth, std::vector<Vec3>* positions,
                                 std::vector<uint32_t>* facePatch = nullptr);

}  // namespace patchwave
