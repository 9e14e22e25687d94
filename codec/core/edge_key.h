// The key of an undirected edge (a, b): the same for (b, a), for hash maps and sorts of
// edges by their endpoints.
#pragma once

#include <algorithm>
#include <cstdint>

namespace patchwave {

inline uint64_t edgeKey(uint32_t a, uint32_t b) { return (uint64_t(std::min(a, b)) << 32) | std::max(a, b); }

}  // namespace patchwave
