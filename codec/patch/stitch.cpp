// Faces of a surface whose patches stop at different depths, without cracks: the coarser
// side of a seam is fanned onto the finer side's seam vertices (patches.h).
#include <algorithm>

#include "patch/patches.h"

namespace patchwave {
namespace {

// Vertices strictly inside edge e of level j, from `from` to `to`, down to level `target`.
void innerPoints(const Hierarchy& h, int j, uint32_t e, uint32_t from, int target, std::vector<uint32_t>* out) {
  if (j >= target) return;
  uint32_t child[4] = {kNone, kNone, kNone, kNone};
  if (j + 1 < target) h.edgeChildren(j, e, child);  // at the last level only the odd vertex is asked
  const bool forward = h.edge(j, e).vertex[0] == from;
  const uint32_t m = h.oddVertex(j, e);
  innerPoints(h, j + 1, forward ? child[0] : child[1], from, target, out);
  out->push_back(m);
  innerPoints(h, j + 1, forward ? child[1] : child[0], m, target, out);
}

// The base edge below edge e of level j (e lies on it), or kNone if e is inside a face.
uint32_t baseEdgeBelow(const Hierarchy& h, int j, uint32_t e) {
  for (; j > 0; --j) {
    const uint32_t parent = h.edgeParent(j, e);
    // A half keeps an endpoint of its parent; an interior child keeps none.
    const Edge& pe = h.edge(j - 1, parent);
    const Edge& ce = h.edge(j, e);
    const bool half = ce.vertex[0] == pe.vertex[0] || ce.vertex[0] == pe.vertex[1] || ce.vertex[1] == pe.vertex[0] ||
                      ce.vertex[1] == pe.vertex[1];
    if (!half) return kNone;
    e = parent;
  }
  return e;
}

}  // namespace

std::vector<Triangle> patchFaces(const Hierarchy& h, const PatchLayout& layout, const std::vector<int>& patchDepthIn,
                                 std::vector<Vec3>* positions, std::vector<uint32_t>* facePatch) {
  const int L = h.levels();
  std::vector<int> depth(layout.patchCount(), L);
  for (uint32_t p = 0; p < layout.patchCount() && p < patchDepthIn.size(); ++p)
    depth[p] = std::clamp(patchDepthIn[p], 0, L);
  const std::vector<uint32_t>& facePatchOf = layout.patchOfBaseFace();
  // Depth of each seam's vertices: the finer side's.
  std::vector<int> seamDepth(layout.seamCount());
  std::vector<uint32_t> seamOfBaseEdge(h.edgeCount(0), kNone);
  int deepestSeam = 0;
  for (uint32_t s = 0; s < layout.seamCount(); ++s) {
    const SeamInfo& info = layout.seam(s);
    seamDepth[s] = std::max(depth[info.patch[0]], depth[info.patch[1]]);
    deepestSeam = std::max(deepestSeam, seamDepth[s]);
    for (const uint32_t e : info.baseEdges) seamOfBaseEdge[e] = s;
  }
  std::vector<Triangle> out;
  if (facePatch) facePatch->clear();
  std::vector<uint32_t> polygon, inner;
  for (uint32_t f0 = 0; f0 < h.faceCount(0); ++f0) {
    const uint32_t p = facePatchOf[f0];
    const int d = depth[p];
    const uint32_t first = f0 << (2 * d), count = 1u << (2 * d);
    if (d >= deepestSeam) {
      // No seam is finer than this patch: its faces as they are (no edges asked, so the
      // finest level may hold faces only).
      out.insert(out.end(), h.faces(d).begin() + first, h.faces(d).begin() + first + count);
      if (facePatch) facePatch->insert(facePatch->end(), count, p);
      continue;
    }
    for (uint32_t f = first; f < first + count; ++f) {
      const Triangle& t = h.faces(d)[f];
      polygon.clear();
      int refinedEdges = 0, refinedEdge = -1;
      for (int k = 0; k < 3; ++k) {
        polygon.push_back(t[k]);
        const uint32_t e = h.faceEdges(d, f)[k];
        const uint32_t be = h.edge(d, e).isBoundary() ? kNone : baseEdgeBelow(h, d, e);
        const uint32_t s = be == kNone ? kNone : seamOfBaseEdge[be];
        if (s == kNone || seamDepth[s] <= d) continue;
        inner.clear();
        innerPoints(h, d, e, t[k], seamDepth[s], &inner);
        polygon.insert(polygon.end(), inner.begin(), inner.end());
        ++refinedEdges;
        refinedEdge = k;
      }
      if (refinedEdges == 0) {
        out.push_back(t);
        if (facePatch) facePatch->push_back(p);
        continue;
      }
      const size_t n = polygon.size();
      if (refinedEdges == 1) {
        // Fan from the corner opposite the refined edge k: polygon index of t[k+2].
        size_t apex = 0;
        while (polygon[apex] != t[(refinedEdge + 2) % 3]) ++apex;
        for (size_t i = 1; i + 1 < n; ++i) {
          out.push_back({polygon[apex], polygon[(apex + i) % n], polygon[(apex + i + 1) % n]});
          if (facePatch) facePatch->push_back(p);
        }
        continue;
      }
      Vec3 centre = Vec3::Zero();
      for (const uint32_t v : polygon) centre += (*positions)[v];
      const uint32_t c = uint32_t(positions->size());
      positions->push_back(centre / double(n));
      for (size_t i = 0; i < n; ++i) {
        out.push_back({c, polygon[i], polygon[(i + 1) % n]});
        if (facePatch) facePatch->push_back(p);
      }
    }
  }
  return out;
}

}  // namespace patchwave
