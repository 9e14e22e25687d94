// Stage 3: the patches, as base faces of the coded base: the caller's partition (matched
// through Draco's reordering), a segmentation by roughness, or one patch.
#include <algorithm>
#include <map>
#include <string>

#include "encode/stages.h"
#include "segment/segment_stages.h"

namespace patchwave::encode {
namespace {

// The caller's patch ids, given per face of the input's base, moved to the coded base's
// faces (Draco reorders faces: they are matched by their original vertex sets).
StatusOr<PatchPartition> givenPartition(const SemiRegularMesh& sr, const CodedBase& base,
                                        const std::vector<uint32_t>& patchOfFace) {
  if (patchOfFace.size() != sr.baseFaces.size())
    return InvalidArgument("partition: " + std::to_string(patchOfFace.size()) + " patch ids for " +
                           std::to_string(sr.baseFaces.size()) + " base faces");
  std::map<std::array<uint32_t, 3>, uint32_t> faceOf;
  for (uint32_t f = 0; f < sr.baseFaces.size(); ++f) {
    std::array<uint32_t, 3> key = sr.baseFaces[f];
    std::sort(key.begin(), key.end());
    faceOf[key] = f;
  }
  const Hierarchy& h = base.hierarchy;
  PatchPartition p;
  p.patchOfBaseFace.assign(h.faceCount(0), 0);
  uint32_t count = 0;
  for (uint32_t f = 0; f < h.faceCount(0); ++f) {
    std::array<uint32_t, 3> key;
    for (int k = 0; k < 3; ++k) key[k] = base.originalVertex[h.faces(0)[f][k]];
    std::sort(key.begin(), key.end());
    auto it = faceOf.find(key);
    if (it == faceOf.end()) return InvalidArgument("partition: a coded base face has no original");
    p.patchOfBaseFace[f] = patchOfFace[it->second];
    count = std::max(count, p.patchOfBaseFace[f] + 1);
  }
  p.clusterOfPatch.assign(count, 255);
  return p;
}

}  // namespace

uint32_t minPatchBaseFaces(const Hierarchy& h) {
  const uint64_t fineFacesPerBaseFace = uint64_t(1) << (2 * h.levels());
  const uint64_t floor = (kMinPatchFineFaces + fineFacesPerBaseFace - 1) / fineFacesPerBaseFace;
  return uint32_t(std::max<uint64_t>(automaticMinPatchFaces(h.faceCount(0)), floor));
}

StatusOr<PatchPartition> choosePartition(const SemiRegularMesh& sr, const CodedBase& base, const EncodeOptions& o) {
  if (o.partition) return givenPartition(sr, base, *o.partition);
  const Hierarchy& h = base.hierarchy;
  if (o.segmentation == Segmentation::kOnePatch) return PatchPartition{std::vector<uint32_t>(h.faceCount(0), 0), {255}};
  SegmentOptions so;
  so.rule = o.segmentation == Segmentation::kRule1 ? AggregationRule::kFirstLevel : AggregationRule::kCoarsest;
  so.sizes = o.patchSizes;
  if (so.sizes.minFaces < 0) so.sizes.minFaces = int(minPatchBaseFaces(h));
  auto segmented = segmentSurface(h, base.positions, o.filter, so);
  if (!segmented.ok()) return segmented.status();
  return PatchPartition{segmented->patchOfBaseFace, segmented->clusterOfPatch};
}

}  // namespace patchwave::encode
