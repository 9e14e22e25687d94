// Patches: connected components of same-cluster faces across shared edges, and the
// merging of small ones.
#include <algorithm>
#include <deque>
#include <map>
#include <queue>
#include <utility>

#include "core/disjoint_sets.h"
#include "segment/segment_stages.h"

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

namespace {

// Patch ids in the order of their lowest face, each keeping its cluster.
void renumberPatches(std::vector<uint32_t>* patchOfBaseFace, std::vector<uint8_t>* clusterOfPatch) {
  std::vector<uint32_t> renumber(clusterOfPatch->size(), kNone);
  std::vector<uint8_t> clusters;
  for (uint32_t& q : *patchOfBaseFace) {
    if (renumber[q] == kNone) {
      renumber[q] = uint32_t(clusters.size());
      clusters.push_back((*clusterOfPatch)[q]);
    }
    q = renumber[q];
  }
  *clusterOfPatch = std::move(clusters);
}

}  // namespace

size_t mergeSmallPatches(const Hierarchy& h, uint32_t minFaces, std::vector<uint32_t>* patchOfBaseFace,
                         std::vector<uint8_t>* clusterOfPatch) {
  std::vector<uint32_t>& patch = *patchOfBaseFace;
  const uint32_t count = uint32_t(clusterOfPatch->size());
  std::vector<uint32_t> size(count, 0);
  for (const uint32_t q : patch) ++size[q];
  DisjointSets merges(count);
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
  // The smallest patch first (ties: the lowest id): a heap of (size, patch), entries of
  // merged or grown patches skipped when they come up.
  using Entry = std::pair<uint32_t, uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> smallest;
  for (uint32_t q = 0; q < count; ++q)
    if (size[q] < minFaces) smallest.push({size[q], q});
  while (!smallest.empty()) {
    const auto [entrySize, small] = smallest.top();
    smallest.pop();
    if (settled[small] || !merges.isRoot(small) || size[small] != entrySize) continue;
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
    merges.unite(small, best);
    size[best] += size[small];
    settled[small] = 1;
    ++merged;
    if (size[best] < minFaces) smallest.push({size[best], best});
  }
  if (merged == 0) return 0;
  for (uint32_t& q : patch) q = merges.find(q);
  renumberPatches(patchOfBaseFace, clusterOfPatch);
  return merged;
}

size_t splitLargePatches(const Hierarchy& h, uint32_t maxFaces, std::vector<uint32_t>* patchOfBaseFace,
                         std::vector<uint8_t>* clusterOfPatch) {
  std::vector<uint32_t>& patch = *patchOfBaseFace;
  if (maxFaces == 0) return 0;
  const uint32_t count = uint32_t(clusterOfPatch->size());
  const uint32_t nf = h.faceCount(0);
  std::vector<std::vector<uint32_t>> facesOf(count);
  for (uint32_t f = 0; f < nf; ++f) facesOf[patch[f]].push_back(f);
  std::vector<uint32_t> hops(nf, kNone), owner(nf, kNone);
  // Breadth-first hops from `sources` over faces of patch q; owner = the nearest source.
  auto grow = [&](uint32_t q, const std::vector<uint32_t>& sources) {
    for (const uint32_t f : facesOf[q]) hops[f] = owner[f] = kNone;
    std::deque<uint32_t> queue;
    for (uint32_t i = 0; i < sources.size(); ++i) {
      hops[sources[i]] = 0;
      owner[sources[i]] = i;
      queue.push_back(sources[i]);
    }
    while (!queue.empty()) {
      const uint32_t f = queue.front();
      queue.pop_front();
      for (const uint32_t e : h.faceEdges(0, f)) {
        const uint32_t g = h.otherFace(0, e, f);
        if (g == kNone || patch[g] != q || hops[g] != kNone) continue;
        hops[g] = hops[f] + 1;
        owner[g] = owner[f];
        queue.push_back(g);
      }
    }
  };
  auto farthest = [&](uint32_t q) {
    uint32_t best = facesOf[q].front();
    for (const uint32_t f : facesOf[q])
      if (hops[f] != kNone && hops[f] > hops[best]) best = f;
    return best;
  };
  size_t added = 0;
  uint32_t next = count;
  for (uint32_t q = 0; q < count; ++q) {
    const size_t n = facesOf[q].size();
    if (n <= maxFaces) continue;
    const uint32_t pieces = uint32_t((n + maxFaces - 1) / maxFaces);
    std::vector<uint32_t> seeds;
    grow(q, {facesOf[q].front()});
    seeds.push_back(farthest(q));
    while (seeds.size() < pieces) {
      grow(q, seeds);
      const uint32_t f = farthest(q);
      if (hops[f] == 0 || hops[f] == kNone) break;  // fewer faces than pieces reachable
      seeds.push_back(f);
    }
    grow(q, seeds);
    // A few Lloyd steps: each seed moves to its piece's deepest face (farthest from the
    // piece's border), and the pieces regrow; farthest-point seeds alone leave strips.
    for (int step = 0; step < 3 && seeds.size() > 1; ++step) {
      std::vector<uint32_t> depth(nf, kNone);
      std::deque<uint32_t> queue;
      for (const uint32_t f : facesOf[q]) {
        bool border = false;
        for (const uint32_t e : h.faceEdges(0, f)) {
          const uint32_t g = h.otherFace(0, e, f);
          border = border || g == kNone || patch[g] != q || owner[g] != owner[f];
        }
        if (border) {
          depth[f] = 0;
          queue.push_back(f);
        }
      }
      while (!queue.empty()) {
        const uint32_t f = queue.front();
        queue.pop_front();
        for (const uint32_t e : h.faceEdges(0, f)) {
          const uint32_t g = h.otherFace(0, e, f);
          if (g == kNone || patch[g] != q || owner[g] != owner[f] || depth[g] != kNone) continue;
          depth[g] = depth[f] + 1;
          queue.push_back(g);
        }
      }
      std::vector<uint32_t> moved = seeds;
      for (const uint32_t f : facesOf[q])
        if (depth[f] != kNone && depth[f] > depth[moved[owner[f]]]) moved[owner[f]] = f;
      if (moved == seeds) break;
      seeds = moved;
      grow(q, seeds);
    }
    for (const uint32_t f : facesOf[q])
      if (owner[f] != kNone && owner[f] > 0) patch[f] = next + owner[f] - 1;
    for (uint32_t i = 1; i < seeds.size(); ++i) clusterOfPatch->push_back((*clusterOfPatch)[q]);
    next += uint32_t(seeds.size()) - 1;
    added += seeds.size() - 1;
  }
  if (added) renumberPatches(patchOfBaseFace, clusterOfPatch);
  return added;
}

}  // namespace patchwave
