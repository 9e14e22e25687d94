// Patches: connected components of same-cluster faces across shared edges, and the
// merging of small ones.
#include <map>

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

size_t mergeSmallPatches(const Hierarchy& h, uint32_t minFaces, std::vector<uint32_t>* patchOfBaseFace,
                         std::vector<uint8_t>* clusterOfPatch) {
  std::vector<uint32_t>& patch = *patchOfBaseFace;
  const uint32_t count = uint32_t(clusterOfPatch->size());
  std::vector<uint32_t> size(count, 0), into(count);  // into: union-find parent
  for (uint32_t q = 0; q < count; ++q) into[q] = q;
  for (const uint32_t q : patch) ++size[q];
  auto root = [&](uint32_t q) {
    while (into[q] != q) q = into[q] = into[into[q]];
    return q;
  };
  // Shared base edges between patches (current roots), kept up to date on merges.
  std::vector<std::map<uint32_t, uint32_t>> shared(count);
  for (uint32_t e = 0; e < h.edgeCount(0); ++e) {
    const Edge& ed = h.edge(0, e);
    if (ed.isBoundary()) continue;
    const uint32_t a = patch[ed.face[0]], b = patch[ed.face[1]];
    if (a == b) continue;
    ++shared[a][b];
    ++shared[b][a];
  }
  std::vector<uint8_t> settled(count, 0);  // merged away, or without neighbours
  size_t merged = 0;
  for (;;) {
    uint32_t small = kNone;
    for (uint32_t q = 0; q < count; ++q)
      if (!settled[q] && into[q] == q && size[q] < minFaces && (small == kNone || size[q] < size[small])) small = q;
    if (small == kNone) break;
    uint32_t best = kNone;
    for (const auto& [q, edges] : shared[small]) {
      if (best == kNone) {
        best = q;
        continue;
      }
      const uint32_t be = shared[small][best];
      if (edges > be || (edges == be && (size[q] > size[best] || (size[q] == size[best] && q < best)))) best = q;
    }
    if (best == kNone) {
      settled[small] = 1;
      continue;
    }
    // small joins best: its borders become best's.
    for (const auto& [q, edges] : shared[small]) {
      shared[q].erase(small);
      if (q == best) continue;
      shared[q][best] += edges;
      shared[best][q] += edges;
    }
    shared[small].clear();
    into[small] = best;
    size[best] += size[small];
    settled[small] = 1;
    ++merged;
  }
  if (merged == 0) return 0;
  std::vector<uint32_t> renumber(count, kNone);
  std::vector<uint8_t> clusters;
  for (uint32_t& q : patch) {
    const uint32_t r = root(q);
    if (renumber[r] == kNone) {
      renumber[r] = uint32_t(clusters.size());
      clusters.push_back((*clusterOfPatch)[r]);
    }
    q = renumber[r];
  }
  *clusterOfPatch = std::move(clusters);
  return merged;
}

}  // namespace patchwave
