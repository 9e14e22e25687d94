// Region growing: vertex clusters become face clusters, from seed faces outwards.
#include <algorithm>

#include "segment/segment_stages.h"

namespace patchwave {
namespace {

constexpr uint8_t kFree = 0xff;

// Edge neighbours of face f at a level (kNone across a boundary).
std::array<uint32_t, 3> neighbours(const Hierarchy& h, int level, uint32_t f) {
  std::array<uint32_t, 3> out;
  for (int k = 0; k < 3; ++k) out[k] = h.otherFace(level, h.faceEdges(level, f)[k], f);
  return out;
}

// One breadth-first round: every free face next to `frontier` is judged against the
// clusters assigned before the round (so the face order does not bias the result) by
// `choose`, which returns kFree to leave it for later. Returns the faces assigned.
template <class Choose>
std::vector<uint32_t> growRound(const Hierarchy& h, int level, const std::vector<uint32_t>& frontier,
                                std::vector<uint8_t>& cluster, Choose choose) {
  std::vector<uint32_t> candidates;
  for (uint32_t f : frontier)
    for (uint32_t g : neighbours(h, level, f))
      if (g != kNone && cluster[g] == kFree) candidates.push_back(g);
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  std::vector<std::pair<uint32_t, uint8_t>> decided;
  for (uint32_t f : candidates) {
    const uint8_t c = choose(f);
    if (c != kFree) decided.push_back({f, c});
  }
  std::vector<uint32_t> assigned;
  for (const auto& [f, c] : decided) {
    cluster[f] = c;
    assigned.push_back(f);
  }
  return assigned;
}

}  // namespace

std::vector<uint8_t> growRegions(const Hierarchy& h, int level, const std::vector<uint8_t>& vertexCluster,
                                 int clusters) {
  const std::vector<Triangle>& faces = h.faces(level);
  const uint32_t nf = uint32_t(faces.size());
  std::vector<uint8_t> cluster(nf, kFree);

  // 1. Seeds.
  std::vector<uint32_t> frontier;
  for (uint32_t f = 0; f < nf; ++f) {
    const Triangle& t = faces[f];
    const uint8_t c = vertexCluster[t[0]];
    if (vertexCluster[t[1]] == c && vertexCluster[t[2]] == c) {
      cluster[f] = c;
      frontier.push_back(f);
    }
  }

  // Per cluster: (vertices of f in it, edges f shares with its region, cluster); the
  // highest wins, so the last key sends ties to the rougher cluster.
  std::vector<int> vertexVotes(clusters), edgeVotes(clusters);
  auto tally = [&](uint32_t f) {
    std::fill(vertexVotes.begin(), vertexVotes.end(), 0);
    std::fill(edgeVotes.begin(), edgeVotes.end(), 0);
    for (uint32_t v : faces[f]) ++vertexVotes[vertexCluster[v]];
    for (uint32_t g : neighbours(h, level, f))
      if (g != kNone && cluster[g] != kFree) ++edgeVotes[cluster[g]];
  };

  // 2. Growth: a region extends only to faces that have one of its vertices.
  auto byVertices = [&](uint32_t f) {
    tally(f);
    int best = -1;
    for (int c = 0; c < clusters; ++c) {
      if (edgeVotes[c] == 0 || vertexVotes[c] == 0) continue;
      if (best < 0 || vertexVotes[c] > vertexVotes[best] ||
          (vertexVotes[c] == vertexVotes[best] && edgeVotes[c] >= edgeVotes[best]))
        best = c;
    }
    return best < 0 ? kFree : uint8_t(best);
  };
  while (!frontier.empty()) frontier = growRound(h, level, frontier, cluster, byVertices);

  // 3. Leftovers join the region they border most.
  auto byBorder = [&](uint32_t f) {
    tally(f);
    int best = -1;
    for (int c = 0; c < clusters; ++c)
      if (edgeVotes[c] > 0 && (best < 0 || edgeVotes[c] >= edgeVotes[best])) best = c;
    return best < 0 ? kFree : uint8_t(best);
  };
  std::vector<uint32_t> assignedSoFar;
  for (uint32_t f = 0; f < nf; ++f)
    if (cluster[f] != kFree) assignedSoFar.push_back(f);
  frontier = assignedSoFar;
  while (!frontier.empty()) frontier = growRound(h, level, frontier, cluster, byBorder);

  // Components no region reached: the majority of their vertices' clusters. kVisited
  // marks the faces of the component being collected (clusters stay below 16).
  constexpr uint8_t kVisited = kFree - 1;
  std::vector<int> votes(clusters);
  for (uint32_t start = 0; start < nf; ++start) {
    if (cluster[start] != kFree) continue;
    std::vector<uint32_t> component{start}, stack{start};
    cluster[start] = kVisited;
    while (!stack.empty()) {
      const uint32_t f = stack.back();
      stack.pop_back();
      for (uint32_t g : neighbours(h, level, f))
        if (g != kNone && cluster[g] == kFree) {
          cluster[g] = kVisited;
          component.push_back(g);
          stack.push_back(g);
        }
    }
    std::fill(votes.begin(), votes.end(), 0);
    for (uint32_t f : component)
      for (uint32_t v : faces[f]) ++votes[vertexCluster[v]];
    int best = 0;
    for (int c = 1; c < clusters; ++c)
      if (votes[c] >= votes[best]) best = c;
    for (uint32_t f : component) cluster[f] = uint8_t(best);
  }
  return cluster;
}

}  // namespace patchwave
