// The base level of the hierarchy: checks that the base is a manifold, consistently
// oriented triangle mesh and numbers its edges. Once a bundle, on the base only: the
// WebAssembly build compiles it for size (wasm/CMakeLists.txt).
#include <algorithm>
#include <string>

#include "core/message.h"
#include "hierarchy/corners.h"
#include "hierarchy/hierarchy.h"

namespace patchwave {

using hierarchy_detail::next3;
using hierarchy_detail::prev3;

Status Hierarchy::buildBase(uint32_t vertexCount, const std::vector<Triangle>& faces, Level* out) {
  const size_t faceCount = faces.size();
  if (faceCount == 0) return TopologyError("base mesh has no faces");
  if (faceCount > 0x3fffffffu) return TopologyError("base mesh has too many faces");
  for (size_t f = 0; f < faceCount; ++f) {
    const Triangle& t = faces[f];
    for (uint32_t v : t)
      if (v >= vertexCount) return TopologyError(str("face ", f, " names vertex ", v, " of ", vertexCount));
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0])
      return TopologyError(str("face ", f, " is degenerate (repeated vertex)"));
  }

  // Half-edges (corners: corner 3f + k leaves faces[f][k]) in the order of their
  // undirected key (low endpoint, then high) and, for equal keys, of their corner: two
  // stable counting sorts, by the high endpoint and then by the low one. Linear, and one
  // small loop where a comparison sort's instantiation is kilobytes of WebAssembly.
  const uint32_t corners = uint32_t(faceCount * 3);
  auto low = [&](uint32_t c) { return std::min(faces[c / 3][c % 3], faces[c / 3][next3(c % 3)]); };
  auto high = [&](uint32_t c) { return std::max(faces[c / 3][c % 3], faces[c / 3][next3(c % 3)]); };
  std::vector<uint32_t> byHigh(corners), sorted(corners), start(size_t(vertexCount) + 1);
  auto countingSort = [&](const auto& endpoint, const uint32_t* from, uint32_t* to) {
    std::fill(start.begin(), start.end(), 0);
    for (uint32_t i = 0; i < corners; ++i) ++start[endpoint(from ? from[i] : i) + 1];
    for (uint32_t v = 0; v < vertexCount; ++v) start[v + 1] += start[v];
    for (uint32_t i = 0; i < corners; ++i) {
      const uint32_t c = from ? from[i] : i;
      to[start[endpoint(c)]++] = c;
    }
  };
  countingSort(high, nullptr, byHigh.data());
  countingSort(low, byHigh.data(), sorted.data());
  // mate[corner] = the other half-edge of the same edge (kNone on a boundary).
  std::vector<uint32_t> mate(corners, kNone);
  for (size_t i = 0; i < sorted.size();) {
    const uint32_t a = low(sorted[i]), b = high(sorted[i]);
    size_t j = i + 1;
    while (j < sorted.size() && low(sorted[j]) == a && high(sorted[j]) == b) ++j;
    if (j - i > 2) return TopologyError(str("edge (", a, ", ", b, ") has ", j - i, " faces (non-manifold)"));
    if (j - i == 2) {
      const uint32_t c0 = sorted[i], c1 = sorted[i + 1];
      if (faces[c0 / 3][c0 % 3] == faces[c1 / 3][c1 % 3])
        return TopologyError(
            str("faces ", c0 / 3, " and ", c1 / 3, " disagree in orientation across edge (", a, ", ", b, ")"));
      mate[c0] = c1;
      mate[c1] = c0;
    }
    i = j;
  }

  out->vertexCount = vertexCount;
  out->faces = faces;
  out->faceEdges.assign(faceCount, {kNone, kNone, kNone});
  out->edges.clear();
  out->edges.reserve(faceCount * 3 / 2 + 1);
  for (uint32_t f = 0; f < faceCount; ++f)
    for (uint32_t k = 0; k < 3; ++k) {
      if (out->faceEdges[f][k] != kNone) continue;
      const uint32_t id = uint32_t(out->edges.size());
      out->faceEdges[f][k] = id;
      const uint32_t m = mate[f * 3 + k];
      out->edges.push_back({{faces[f][k], faces[f][next3(k)]}, {f, m == kNone ? kNone : m / 3}});
      if (m != kNone) out->faceEdges[m / 3][m % 3] = id;
    }

  // Start corners; a boundary vertex starts where its outgoing boundary half-edge is.
  out->startCorner.assign(vertexCount, kNone);
  std::vector<uint32_t> incident(vertexCount, 0);
  for (uint32_t c = 0; c < corners; ++c) {
    const uint32_t v = faces[c / 3][c % 3];
    ++incident[v];
    if (out->startCorner[v] == kNone || mate[c] == kNone) {
      if (out->startCorner[v] != kNone && mate[out->startCorner[v]] == kNone)
        return TopologyError(str("vertex ", v, " has two boundary fans (non-manifold vertex)"));
      out->startCorner[v] = c;
    }
  }
  // Every face around a vertex must be reachable from its start corner (one fan).
  for (uint32_t v = 0; v < vertexCount; ++v) {
    if (out->startCorner[v] == kNone) continue;
    uint32_t c = out->startCorner[v], count = 0;
    do {
      ++count;
      const uint32_t m = mate[c / 3 * 3 + prev3(c % 3)];  // across (prev, v)
      if (m == kNone) break;
      c = m;  // the mate (v, prev) starts at v: it is v's corner in the face beyond
    } while (c != out->startCorner[v] && count <= incident[v]);
    if (count != incident[v])
      return TopologyError(
          str("vertex ", v, " joins ", incident[v], " faces in more than one fan (non-manifold vertex)"));
  }
  return Status::Ok();
}

}  // namespace patchwave
