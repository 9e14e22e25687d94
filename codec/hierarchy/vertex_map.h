// Carrying a correspondence of base vertices up the hierarchy: the odd vertex of an edge
// corresponds to the odd vertex of the corresponding edge. Detection and renumbering
// both need it.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/edge_key.h"
#include "hierarchy/hierarchy.h"

namespace patchwave::hierarchy_detail {

// Odd vertex by edge key, for one level of the other numbering.
using OddVertexTable = std::unordered_map<uint64_t, uint32_t>;

// `map` holds the images of the base vertices of `h`; fills in every finer vertex, level
// j's odd vertices through oddOfLevel[j]. Fails if an edge has no counterpart.
inline Status extendVertexMap(const Hierarchy& h, const std::vector<OddVertexTable>& oddOfLevel,
                              std::vector<uint32_t>* map) {
  map->resize(h.vertexCount(h.levels()), kNone);
  for (int j = 0; j < h.levels(); ++j)
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
      const Edge& edge = h.edge(j, e);
      auto it = oddOfLevel[j].find(edgeKey((*map)[edge.vertex[0]], (*map)[edge.vertex[1]]));
      if (it == oddOfLevel[j].end())
        return TopologyError("level-" + std::to_string(j) + " edge " + std::to_string(e) +
                             " has no counterpart in the other numbering");
      (*map)[h.oddVertex(j, e)] = it->second;
    }
  return Status::Ok();
}

}  // namespace patchwave::hierarchy_detail
