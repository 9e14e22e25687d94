#include "patchwave/topology.h"
#include "core/edge_key.h"

#include <algorithm>
#include <vector>

#include "core/disjoint_sets.h"

namespace patchwave {

TopologyStats analyzeTopology(const TriMesh& mesh) {
  TopologyStats s;
  const size_t V = mesh.positions.size();
  s.vertices = V;
  s.faces = mesh.triangles.size();

  std::vector<Triangle> faces;
  faces.reserve(mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    const bool inRange = t[0] < V && t[1] < V && t[2] < V;
    if (!inRange || t[0] == t[1] || t[1] == t[2] || t[2] == t[0])
      ++s.degenerateFaces;
    else
      faces.push_back(t);
  }
  const uint32_t F = uint32_t(faces.size());

  std::vector<uint8_t> used(V, 0);
  DisjointSets vertexSets(V);
  for (const Triangle& t : faces) {
    for (uint32_t v : t) used[v] = 1;
    vertexSets.unite(t[0], t[1]);
    vertexSets.unite(t[1], t[2]);
  }
  size_t referenced = 0;
  for (size_t v = 0; v < V; ++v) {
    if (!used[v]) {
      ++s.unreferencedVertices;
      continue;
    }
    ++referenced;
    if (vertexSets.find(uint32_t(v)) == v) ++s.components;
  }

  // Half-edges grouped by undirected edge.
  struct Half {
    uint64_t key;
    uint32_t corner;
  };
  std::vector<Half> half;
  half.reserve(size_t(F) * 3);
  for (uint32_t f = 0; f < F; ++f)
    for (uint32_t k = 0; k < 3; ++k) {
      const uint32_t a = faces[f][k], b = faces[f][(k + 1) % 3];
      half.push_back({edgeKey(a, b), f * 3 + k});
    }
  std::sort(half.begin(), half.end(),
            [](const Half& x, const Half& y) { return x.key != y.key ? x.key < y.key : x.corner < y.corner; });

  // Corners of one vertex are joined across manifold edges; the groups left are its fans.
  DisjointSets cornerSets(size_t(F) * 3);
  DisjointSets boundarySets(V);
  std::vector<uint8_t> onBoundary(V, 0);
  auto cornerOf = [&](uint32_t f, uint32_t v) {
    const Triangle& t = faces[f];
    return f * 3 + (t[0] == v ? 0 : t[1] == v ? 1 : 2);
  };
  for (size_t i = 0; i < half.size();) {
    size_t j = i + 1;
    while (j < half.size() && half[j].key == half[i].key) ++j;
    ++s.edges;
    const uint32_t a = uint32_t(half[i].key >> 32), b = uint32_t(half[i].key);
    if (j - i == 1) {
      ++s.boundaryEdges;
      onBoundary[a] = onBoundary[b] = 1;
      boundarySets.unite(a, b);
    } else if (j - i == 2) {
      const uint32_t c0 = half[i].corner, c1 = half[i + 1].corner;
      if (faces[c0 / 3][c0 % 3] == faces[c1 / 3][c1 % 3]) ++s.misorientedEdges;
      cornerSets.unite(cornerOf(c0 / 3, a), cornerOf(c1 / 3, a));
      cornerSets.unite(cornerOf(c0 / 3, b), cornerOf(c1 / 3, b));
    } else {
      ++s.nonManifoldEdges;
    }
    i = j;
  }
  std::vector<uint32_t> fans(V, 0);
  for (uint32_t c = 0; c < F * 3; ++c)
    if (cornerSets.find(c) == c) ++fans[faces[c / 3][c % 3]];
  for (size_t v = 0; v < V; ++v) {
    if (fans[v] > 1) ++s.nonManifoldVertices;
    if (onBoundary[v] && boundarySets.find(uint32_t(v)) == v) ++s.boundaryLoops;
  }

  s.eulerCharacteristic = (long long)referenced - (long long)s.edges + (long long)F;
  s.genus = (2 * (long long)s.components - (long long)s.boundaryLoops - s.eulerCharacteristic) / 2;
  return s;
}

}  // namespace patchwave
