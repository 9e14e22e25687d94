// Corners of a face (local indices 0..2) and its edges, shared by the hierarchy's sources.
#pragma once

#include <array>
#include <cstdint>

namespace patchwave::hierarchy_detail {

inline uint32_t next3(uint32_t k) { return k == 2 ? 0 : k + 1; }
inline uint32_t prev3(uint32_t k) { return k == 0 ? 2 : k - 1; }

// Local index (0..2) of edge e in the face-edge triple, or 3 if absent.
inline uint32_t localEdge(const std::array<uint32_t, 3>& fe, uint32_t e) {
  return fe[0] == e ? 0 : fe[1] == e ? 1 : fe[2] == e ? 2 : 3;
}

}  // namespace patchwave::hierarchy_detail
