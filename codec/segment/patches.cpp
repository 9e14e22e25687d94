// Patches: connected components of same-cluster faces across shared edges.
#include "patchwave/segment.h"

namespace patchwave {

std::vector<uint32_t> connectedPatches(const Hierarchy& h, int level, const std::vector<uint8_t>& faceCluster,
                                       std::vector<uint8_t>* clusterOfPatch) {
  const uint32_t nf = h.faceCount(level);
  std::vector<uint32_t> patch(nf, kNone);
  std::vector<uint8_t> clusters;
  std::vector<uint32_t> stack;
  for (uint32_t start = 0; start < nf; ++start) {
    if (patch[start] != kNone) continue;
    const uint32_t id = uint32_t(clusters.size());
    const uint8_t c = faceCluster[start];
    clusters.push_back(c);
    patch[start] = id;
    stack.push_back(start);
    while (!stack.empty()) {
      const uint32_t f = stack.back();
      stack.pop_back();
      for (uint32_t e : h.faceEdges(level, f)) {
        const uint32_t g = h.otherFace(level, e, f);
        if (g != kNone && patch[g] == kNone && faceCluster[g] == c) {
          patch[g] = id;
          stack.push_back(g);
        }
      }
    }
  }
  if (clusterOfPatch) *clusterOfPatch = std::move(clusters);
  return patch;
}

}  // namespace patchwave
