// Analysis and synthesis with patch-local stencils (rules in patches.h). One loop serves
// both directions, so encoder and decoder predict every vertex identically.
#include <algorithm>

#include "patchwave/patches.h"
#include "wavelet/wavelet_internal.h"

namespace patchwave {
namespace {

using wavelet_detail::frameFromNormal;
using wavelet_detail::frameFromStencil;
using wavelet_detail::predictFromStencil;
using wavelet_detail::VertexMask;

struct MaskContext {
  const PatchLayout* layout;
  uint32_t patch;
};
bool availableIn(const void* context, uint32_t v) {
  const MaskContext* m = static_cast<const MaskContext*>(context);
  return m->layout->available(v, m->patch);
}

WaveletFilter filterOf(const std::vector<WaveletFilter>& filters, uint32_t patch) {
  if (filters.empty()) return WaveletFilter::kButterfly;
  return filters.size() == 1 ? filters[0] : filters[patch];
}

// Prediction and frame of the odd vertex of every edge of a level; `visit(e, k,
// predicted, frame)` does the rest (analysis or synthesis).
template <class Visit>
void forEachOdd(const Hierarchy& h, const PatchLayout& layout, int j, const Vec3* p, const Vec3* base,
                const std::vector<WaveletFilter>& filters, PredictionScratch& scratch, Visit&& visit) {
  const uint32_t offset = uint32_t(detailOffset(h, j));
  const std::vector<SeamSegment>& segments = layout.seamSegments(j);
  const bool single = layout.patchCount() == 1;
  size_t next = 0;
  for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
    const uint32_t k = offset + e;
    const uint32_t owner = layout.owner(k);
    if (layout.isSeamStream(owner)) {
      while (next < segments.size() && segments[next].edge < e) ++next;
      const SeamSegment& g = segments[next];
      const Vec3& x0 = p[g.x0];
      const Vec3& x1 = p[g.x1];
      Vec3 predicted;
      if (g.o0 != kNone && g.o1 != kNone)
        predicted = 0.5625 * (x0 + x1) - 0.0625 * (p[g.o0] + p[g.o1]);
      else if (g.o1 != kNone)
        predicted = 0.375 * x0 + 0.75 * x1 - 0.125 * p[g.o1];
      else if (g.o0 != kNone)
        predicted = 0.375 * x1 + 0.75 * x0 - 0.125 * p[g.o0];
      else
        predicted = 0.5 * (x0 + x1);
      // The base edge's normal: both sides have the base exactly.
      const Vec3 normal = frameFromStencil(h.stencil(0, g.baseEdge), base).normal;
      visit(e, k, predicted, frameFromNormal(normal, x0, x1));
      continue;
    }
    OddStencil s = h.stencil(j, e);
    if (single) {
      visit(e, k, predictFromStencil(h, j, s, p, filterOf(filters, 0), scratch, nullptr), frameFromStencil(s, p));
      continue;
    }
    MaskContext context{&layout, owner};
    const VertexMask mask{&context, &availableIn};
    for (uint32_t& w : s.wing)
      if (w != kNone && !mask(w)) w = kNone;
    if (s.boundary) {
      if (s.before != kNone && !mask(s.before)) s.before = kNone;
      if (s.after != kNone && !mask(s.after)) s.after = kNone;
    }
    visit(e, k, predictFromStencil(h, j, s, p, filterOf(filters, owner), scratch, nullptr, &mask),
          frameFromStencil(s, p));
  }
}

}  // namespace

std::vector<Vec3> analyzePatches(const Hierarchy& h, const PatchLayout& layout, const std::vector<Vec3>& positions,
                                 const std::vector<WaveletFilter>& filters) {
  const int L = h.levels();
  if (positions.size() < h.vertexCount(L)) return {};
  std::vector<Vec3> details(detailOffset(h, L));
  PredictionScratch scratch;
  const Vec3* p = positions.data();
  for (int j = 0; j < L; ++j)
    forEachOdd(h, layout, j, p, p, filters, scratch, [&](uint32_t e, uint32_t k, const Vec3& predicted, const Frame& f) {
      details[k] = toFrame(f, p[h.oddVertex(j, e)] - predicted);
    });
  return details;
}

std::vector<Vec3> synthesizePatches(const Hierarchy& h, const PatchLayout& layout,
                                    const std::vector<Vec3>& basePositions, const std::vector<Vec3>& details,
                                    const std::vector<WaveletFilter>& filters, int depth) {
  const int L = h.levels();
  if (depth < 0 || depth > L) depth = L;
  std::vector<Vec3> positions(h.vertexCount(depth), Vec3::Zero());
  std::copy(basePositions.begin(), basePositions.begin() + std::min<size_t>(basePositions.size(), h.vertexCount(0)),
            positions.begin());
  PredictionScratch scratch;
  Vec3* p = positions.data();
  for (int j = 0; j < depth; ++j)
    forEachOdd(h, layout, j, p, p, filters, scratch, [&](uint32_t e, uint32_t k, const Vec3& predicted, const Frame& f) {
      p[h.oddVertex(j, e)] = k < details.size() ? Vec3(predicted + fromFrame(f, details[k])) : predicted;
    });
  return positions;
}

}  // namespace patchwave
