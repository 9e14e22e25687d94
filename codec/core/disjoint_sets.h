// Disjoint sets (union-find) over 0 .. n-1 with path halving: connected components of
// meshes, merged patches.
#pragma once

#include <cstdint>
#include <numeric>
#include <vector>

namespace patchwave {

struct DisjointSets {
  std::vector<uint32_t> parent;
  explicit DisjointSets(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  bool isRoot(uint32_t x) const { return parent[x] == x; }
  // a's set joins b's (b's root stays the root).
  void unite(uint32_t a, uint32_t b) { parent[find(a)] = find(b); }
};

}  // namespace patchwave
