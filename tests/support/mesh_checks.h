// Topological checks of decoded surfaces, for tests.
#pragma once

#include <map>
#include <utility>
#include <vector>

#include "patchwave/mesh.h"

namespace patchwave::test {

// Edges that break "closed, manifold, consistently oriented": every directed edge must
// appear once and its reverse once. A vertex inside another face's edge (a T-junction)
// leaves that edge with one face, so it counts too. 0 for a watertight surface.
inline size_t openEdges(const std::vector<Triangle>& faces) {
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (const Triangle& t : faces)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  size_t bad = 0;
  for (const auto& [e, n] : directed) bad += n != 1 || directed.count({e.second, e.first}) == 0;
  return bad;
}

// Entries of `vertices` where two position arrays differ (bit for bit).
inline size_t differingPositions(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                                 const std::vector<uint32_t>& vertices) {
  size_t differ = 0;
  for (const uint32_t v : vertices) differ += !(a[v] == b[v]);
  return differ;
}

}  // namespace patchwave::test
