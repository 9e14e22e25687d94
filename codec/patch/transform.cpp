// Analysis and synthesis with patch-local stencils (rules in patches.h). One loop serves
// both directions, so encoder and decoder predict every vertex identically.
#include <algorithm>
#include <cmath>
#include <limits>

#include "patch/patches.h"
#include "wavelet/wavelet_internal.h"

namespace patchwave {
namespace {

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

// The four-point rule along a seam chain (three-point at a chain end, the midpoint on a
// chain of one segment).
Vec3 predictAlongSeam(const SeamSegment& g, const Vec3* p) {
  const Vec3& x0 = p[g.x0];
  const Vec3& x1 = p[g.x1];
  if (g.o0 != kNone && g.o1 != kNone) return 0.5625 * (x0 + x1) - 0.0625 * (p[g.o0] + p[g.o1]);
  if (g.o1 != kNone) return 0.375 * x0 + 0.75 * x1 - 0.125 * p[g.o1];
  if (g.o0 != kNone) return 0.375 * x1 + 0.75 * x0 - 0.125 * p[g.o0];
  return 0.5 * (x0 + x1);
}

// The local frame of an odd vertex, computed when asked for: synthesis needs none where
// the detail is zero, and computes the others after the level's predictions (a loop of
// frames alone overlaps their chains of square roots and divisions).
class LazyFrame {
 public:
  LazyFrame(const OddStencil& s, const Vec3* positions) : a_(s.a), b_(s.b), c_(s.c), d_(s.d), p_(positions) {}
  Frame operator()() const { return wavelet_detail::frameFromCorners(a_, b_, c_, d_, p_); }

  // predicted + fromFrame(frame, 0) is `predicted` itself, bit for bit, when every
  // component of `predicted` is finite and nonzero (adding +0 or -0 changes neither) and
  // the frame is finite, so that each product with 0 is +0 or -0. frameFromStencil's
  // normal is always a unit vector (or +z), and its tangent is finite when the edge b - a
  // is finite and below 1e150 in each component.
  bool zeroDetailKeeps(const Vec3& predicted) const {
    const Vec3 edge = p_[b_] - p_[a_];
    for (int c = 0; c < 3; ++c)
      if (!(std::abs(edge[c]) < 1e150) || predicted[c] == 0 || !std::isfinite(predicted[c])) return false;
    return true;
  }

 private:
  uint32_t a_, b_, c_, d_;
  const Vec3* p_;
};

// Where the patch rules cannot change a prediction, and where the reference is read.
//
// A base face is settled when every base face that shares a vertex with it lies in its
// patch. An edge of level j >= 1 whose faces lie in settled base faces has every stencil
// vertex in faces that touch its own (wings, boundary and crease neighbours, the rings of
// base endpoints), so in that patch or on its seams: all available, no rule changed, no
// correction, and its prediction is the patch's own rule on the decoded positions.
//
// The reference is read by the other edges (seams, corrections, frames) and by the
// reference's own predictions of what those read. `needed` marks the odd vertices (by
// coefficient) whose reference position some later step reads: from the finest level
// down, each edge that reads the reference, or whose reference is needed, marks its
// stencil's vertices (the rings of base endpoints and the seam chain's neighbours too).
// Level 0 reads base vertices only, which the reference always has. The rest of the
// reference is never computed: the odd vertices of settled faces outside the band (horse,
// 4 patches: 587 of 946 base faces settled, 14,094 of 120,615 odd vertices needed).
struct ReferenceBand {
  std::vector<uint8_t> settledFace;  // per base face
  std::vector<uint8_t> needed;       // per coefficient (empty: one patch, no reference)

  bool settled(const Hierarchy& h, int j, uint32_t e) const {
    const Edge& edge = h.edge(j, e);
    return settledFace[Hierarchy::baseAncestor(j, edge.face[0])] &&
           (edge.face[1] == kNone || settledFace[Hierarchy::baseAncestor(j, edge.face[1])]);
  }
};

ReferenceBand referenceBand(const Hierarchy& h, const PatchLayout& layout, int depth, PredictionScratch& scratch) {
  ReferenceBand band;
  if (layout.patchCount() == 1 || depth <= 1) return band;
  const std::vector<uint32_t>& patchOf = layout.patchOfBaseFace();
  const std::vector<Triangle>& baseFaces = h.faces(0);
  // Per base vertex the patch of its faces, kNone when they are in several.
  std::vector<uint32_t> vertexPatch(h.vertexCount(0), kNone - 1);
  for (uint32_t f = 0; f < baseFaces.size(); ++f)
    for (const uint32_t v : baseFaces[f]) {
      uint32_t& p = vertexPatch[v];
      p = p == kNone - 1 || p == patchOf[f] ? patchOf[f] : kNone;
    }
  band.settledFace.resize(baseFaces.size());
  for (uint32_t f = 0; f < baseFaces.size(); ++f) {
    bool settled = true;
    for (const uint32_t v : baseFaces[f]) settled &= vertexPatch[v] == patchOf[f];
    band.settledFace[f] = settled;
  }
  const uint32_t base = h.vertexCount(0);
  band.needed.assign(detailOffset(h, depth), 0);
  auto mark = [&](uint32_t v) {
    if (v != kNone && v >= base) band.needed[v - base] = 1;
  };
  for (int j = depth - 1; j >= 1; --j) {
    const uint32_t offset = uint32_t(detailOffset(h, j));
    scratch.cacheBaseRings(h, j);
    for (const SeamSegment& g : layout.seamSegments(j)) {
      mark(g.o0);
      mark(g.o1);
    }
    for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
      if (band.settled(h, j, e) && !band.needed[offset + e]) continue;
      const OddStencil s = h.stencil(j, e);
      for (const uint32_t v : {s.a, s.b, s.c, s.d, s.before, s.after}) mark(v);
      for (const uint32_t v : s.wing) mark(v);
      for (const uint32_t end : {s.a, s.b}) {
        if (end >= base) continue;
        const uint32_t* ring = nullptr;
        bool boundary = false;
        const size_t n = scratch.baseRing(h, j, end, 0, &ring, &boundary);
        for (size_t i = 0; i < n; ++i) mark(ring[i]);
      }
    }
  }
  return band;
}

// Prediction and frame of the odd vertex of every edge of a level; `visit(e, k,
// predicted, frame)` does the rest (analysis or synthesis), `frame` a LazyFrame.
//
// With several patches, `reference` is the base subdivided by the global Butterfly with no
// details (every decoder has the base, so every decoder has it); forEachOdd extends it one
// level per call. A vertex whose stencil the patch rules change (a seam vertex, a patch
// vertex next to a border) is predicted by its own rule on the decoded positions plus
// what the global stencil adds to that rule on the reference. On the reference itself the
// sum is exactly the global prediction, so only the rules' difference applied to the
// details' displacement is left to code, not the rules' difference applied to the shape
// (the sideways pull of a one-sided stencil). Seam frames come from the reference too.
// `stencils` is a buffer the level's stencils go into (levelStencils).
template <class Visit>
void forEachOdd(const Hierarchy& h, const PatchLayout& layout, int j, const Vec3* p, Vec3* reference,
                const ReferenceBand& band, const std::vector<WaveletFilter>& filters, PredictionScratch& scratch,
                UninitializedVector<OddStencil>& stencils, Visit&& visit) {
  const uint32_t offset = uint32_t(detailOffset(h, j));
  const std::vector<SeamSegment>& segments = layout.seamSegments(j);
  const bool single = layout.patchCount() == 1;
  const uint32_t oddBase = h.vertexCount(j);
  size_t next = 0;
  scratch.cacheBaseRings(h, j);
  h.levelStencils(j, &stencils);
  for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
    const uint32_t k = offset + e;
    const uint32_t owner = layout.owner(k);
    OddStencil s = stencils[e];
    if (single) {
      visit(e, k, wavelet_detail::predictUnmasked(h, j, s, p, filterOf(filters, 0), scratch), LazyFrame(s, p));
      continue;
    }
    const bool seam = layout.isSeamStream(owner);
    const WaveletFilter filter = seam ? WaveletFilter::kButterfly : filterOf(filters, owner);
    if (j > 0 && !band.needed[k] && band.settled(h, j, e)) {
      visit(e, k, wavelet_detail::predictUnmasked(h, j, s, p, filter, scratch), LazyFrame(s, p));
      continue;
    }
    StencilRule globalRule, ownRule;
    const Vec3 global = predictFromStencil(h, j, s, reference, WaveletFilter::kButterfly, scratch, &globalRule);
    ownRule = globalRule;
    const Vec3 own = filter == WaveletFilter::kButterfly
                         ? global
                         : predictFromStencil(h, j, s, reference, filter, scratch, &ownRule);
    reference[oddBase + e] = global;
    // Level 0 needs base vertices only, which every decoder has: the global stencil. The
    // reference's base is the decoded base, so `own` is that prediction already.
    if (j == 0) {
      visit(e, k, own, LazyFrame(s, p));
      continue;
    }
    if (seam) {
      while (next < segments.size() && segments[next].edge < e) ++next;
      const SeamSegment& g = segments[next];
      const Vec3 predicted = predictAlongSeam(g, p) + (global - predictAlongSeam(g, reference));
      visit(e, k, predicted, LazyFrame(s, reference));
      continue;
    }
    MaskContext context{&layout, owner};
    const VertexMask mask{&context, &availableIn};
    bool masked = false;  // a stencil vertex the patch's decoder lacks
    auto drop = [&](uint32_t& v) {
      if (v != kNone && !mask(v)) v = kNone, masked = true;
    };
    for (uint32_t& w : s.wing) drop(w);
    if (s.boundary || s.crease) {
      drop(s.before);
      drop(s.after);
    }
    StencilRule localRule;
    const Vec3 local = predictFromStencil(h, j, s, p, filter, scratch, &localRule, &mask);
    // An interior vertex (same vertices, same rule) needs no correction: it would be 0.
    const Vec3 correction = !masked && localRule == ownRule
                                ? Vec3::Zero()
                                : Vec3(own - predictFromStencil(h, j, s, reference, filter, scratch, nullptr, &mask));
    visit(e, k, local + correction, LazyFrame(s, p));
  }
}

// The reference surface's storage, its base vertices filled (none with one patch). The
// rest starts as NaN: forEachOdd computes only the band (ReferenceBand), and a read
// outside it would carry NaN into the surface, which every round trip test would see,
// rather than whatever the memory held.
std::vector<Vec3> referenceStart(const Hierarchy& h, const PatchLayout& layout, const std::vector<Vec3>& positions,
                                 int depth) {
  if (layout.patchCount() == 1) return {};
  std::vector<Vec3> reference(h.vertexCount(depth), Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  std::copy(positions.begin(), positions.begin() + h.vertexCount(0), reference.begin());
  return reference;
}

}  // namespace

std::vector<Vec3> analyzePatches(const Hierarchy& h, const PatchLayout& layout, const std::vector<Vec3>& positions,
                                 const std::vector<WaveletFilter>& filters) {
  const int L = h.levels();
  if (positions.size() < h.vertexCount(L)) return {};
  std::vector<Vec3> details(detailOffset(h, L));
  PredictionScratch scratch;
  const Vec3* p = positions.data();
  std::vector<Vec3> reference = referenceStart(h, layout, positions, L);
  const ReferenceBand band = referenceBand(h, layout, L, scratch);
  UninitializedVector<OddStencil> stencils;
  for (int j = 0; j < L; ++j)
    forEachOdd(h, layout, j, p, reference.data(), band, filters, scratch, stencils,
               [&](uint32_t e, uint32_t k, const Vec3& predicted, const LazyFrame& frame) {
                 details[k] = toFrame(frame(), p[h.oddVertex(j, e)] - predicted);
               });
  return details;
}

std::vector<Vec3> synthesizePatches(const Hierarchy& h, const PatchLayout& layout,
                                    const std::vector<Vec3>& basePositions, const std::vector<Vec3>& details,
                                    const std::vector<WaveletFilter>& filters, int depth) {
  const int L = h.levels();
  if (depth < 0 || depth > L) depth = L;
  // Vec3() is uninitialised: the base is copied (zeros where it is short) and every odd
  // vertex up to `depth` is written once, so no pass zero-fills the surface first.
  std::vector<Vec3> positions(h.vertexCount(depth));
  const size_t given = std::min<size_t>(basePositions.size(), h.vertexCount(0));
  std::copy(basePositions.begin(), basePositions.begin() + given, positions.begin());
  std::fill(positions.begin() + given, positions.begin() + h.vertexCount(0), Vec3::Zero());
  PredictionScratch scratch;
  Vec3* p = positions.data();
  std::vector<Vec3> reference = referenceStart(h, layout, positions, depth);
  const ReferenceBand band = referenceBand(h, layout, depth, scratch);
  // A level's predictions read its coarser positions only, as do its frames: every odd
  // vertex takes its prediction first, then those with a detail add it in a second loop.
  struct Pending {
    LazyFrame frame;
    uint32_t vertex, k;
  };
  std::vector<Pending> pending;
  UninitializedVector<OddStencil> stencils;
  for (int j = 0; j < depth; ++j) {
    pending.clear();
    pending.reserve(h.edgeCount(j));
    forEachOdd(h, layout, j, p, reference.data(), band, filters, scratch, stencils,
               [&](uint32_t e, uint32_t k, const Vec3& predicted, const LazyFrame& frame) {
                 const uint32_t v = h.oddVertex(j, e);
                 p[v] = predicted;
                 if (k >= details.size()) return;
                 const Vec3& d = details[k];
                 const bool zero = d.x() == 0 && d.y() == 0 && d.z() == 0;
                 if (!zero || !frame.zeroDetailKeeps(predicted)) pending.push_back({frame, v, k});
               });
    for (const Pending& x : pending) p[x.vertex] = p[x.vertex] + fromFrame(x.frame(), details[x.k]);
  }
  return positions;
}

}  // namespace patchwave
