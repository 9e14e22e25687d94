// The 3-of-4 rule: face clusters of one level carried to the next coarser level.
#include "segment/segment_stages.h"

namespace patchwave {

uint8_t coarseCluster(const std::array<uint8_t, 4>& children) {
  // Counting serves both cases: a cluster held by three or four children is the unique
  // maximum; otherwise the largest count wins, ties going to the higher (rougher)
  // cluster so that no feature is left out of the rough side.
  uint8_t best = children[0];
  int bestCount = 0;
  for (uint8_t c : children) {
    int count = 0;
    for (uint8_t d : children) count += d == c;
    if (count > bestCount || (count == bestCount && c > best)) {
      best = c;
      bestCount = count;
    }
  }
  return best;
}

std::vector<uint8_t> projectToCoarser(const std::vector<uint8_t>& fine) {
  std::vector<uint8_t> coarse(fine.size() / 4);
  for (size_t f = 0; f < coarse.size(); ++f)
    coarse[f] = coarseCluster({fine[4 * f], fine[4 * f + 1], fine[4 * f + 2], fine[4 * f + 3]});
  return coarse;
}

}  // namespace patchwave
