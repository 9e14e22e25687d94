// The wavelet transform of the semi-regular hierarchy (hierarchy.h).
//
// Unlifted and interpolating: coarse vertices never move, and the detail of the odd
// vertex of edge e of level j is its position at level j+1 minus a prediction made from
// level-j positions only. Details of all levels form one array indexed by coefficient
// k = v - V_0 (v the odd vertex), level by level: level j's block starts at
// detailOffset(h, j) and holds edgeCount(j) entries, in edge order.
//
// Every function that a decoder runs (predict, localFrame, synthesizeLevel, synthesize)
// uses only +, -, *, / and sqrt, in a fixed order, and no libm transcendental, so native
// and WebAssembly builds give bit-identical positions from identical details.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "hierarchy/hierarchy.h"
#include "patchwave/mesh.h"
#include "patchwave/wavelet.h"

namespace patchwave {

struct WaveletOptions {
  WaveletFilter filter = WaveletFilter::kButterfly;
  // Details as (normal, tangent, bitangent) components of localFrame() rather than x, y, z.
  bool localFrame = true;
};

// Which rule predicted an odd vertex. The Butterfly filter chooses, for edge (a, b):
// - boundary edge: kFourPoint along (before, a, b, after); kMidpoint when the boundary
//   loop is too short to hold four distinct points (before == b or after == a). There
//   is no corner rule: topology cannot tell a corner from a boundary vertex of the same
//   valence on a smooth curve, so corners (of a planar grid, say) get rounded off;
// - interior edge, an endpoint interior of valence k >= 3, k != 6 ("extraordinary"):
//   that endpoint's modified-Butterfly stencil (kExtraordinary), or the average of both
//   endpoints' stencils when both are extraordinary (kTwoExtraordinary);
// - any other interior edge: the eight-point rule. With both endpoints interior of
//   valence 6 every wing exists (kRegular). An edge touching the boundary may miss
//   wings: a missing wing across edge (x, y) of triangle (x, y, z) is replaced by its
//   reflection x + y - z (kReflectedWings). This keeps affine reproduction, needs no
//   special tables for boundary valences, and degrades to the midpoint when all four
//   wings are missing. Boundary vertices never use a modified stencil: their ring is
//   not a closed fan, which the Fourier-derived weights assume.
// Interior vertices of valence < 3 (only a two-face "pillow" has them) count as regular,
// so every configuration the hierarchy builds has a defined prediction.
enum class StencilRule : uint8_t {
  kMidpoint,
  kFourPoint,
  kRegular,
  kReflectedWings,
  kExtraordinary,
  kTwoExtraordinary,
};

// Buffers reused across predictions so that whole levels run without allocating once
// warm: two one-ring buffers and the modified-Butterfly weights per valence met so far.
// Not thread-safe: one per thread.
class PredictionScratch {
 public:
  // A buffer of at least `n` entries; `which` (0 or 1) selects one of two.
  uint32_t* ring(int which, size_t n);
  // Modified-Butterfly weights s_0 .. s_{k-1} for valence k >= 3, computed once.
  const double* butterflyWeights(size_t valence);
  // Caches the rings of base vertices at one level of one hierarchy (every edge at a base
  // vertex asks for its ring), until the next call; for loops that predict a whole level.
  void cacheBaseRings(const Hierarchy& hierarchy, int level);
  // The one-ring of base vertex v (v < vertexCount(0)) at a level: from the cache when it
  // holds that level (walked once there), else walked into ring(which). Returns the
  // valence; *out stays valid until the next cacheBaseRings or use of ring(which).
  size_t baseRing(const Hierarchy& hierarchy, int level, uint32_t v, int which, const uint32_t** out, bool* boundary);

 private:
  std::vector<uint32_t> ring_[2];
  std::vector<double> weights_;  // valence k at offset k (k - 1) / 2
  std::vector<uint8_t> haveWeights_;
  // The cache: the level (of which hierarchy) it holds, per base vertex the start
  // of its ring in rings_ (kNone: not walked yet), its valence and boundary flag.
  const Hierarchy* ringHierarchy_ = nullptr;
  int ringLevel_ = -1;
  std::vector<uint32_t> ringStart_, ringValence_;
  std::vector<uint8_t> ringBoundary_;
  std::vector<uint32_t> rings_;  // capacity for every base ring: pointers into it stay valid
  size_t walkRing(const Hierarchy& hierarchy, int level, uint32_t v, int which, const uint32_t** out, bool* boundary);
};

// Weight of the extraordinary vertex itself in its modified-Butterfly stencil.
inline constexpr double kButterflyCenterWeight = 0.75;
// Modified Butterfly (Zorin, Schroeder, Sweldens 1996) ring weights for an interior vertex
// of valence k >= 3, ring e_0 .. e_{k-1} with e_0 the other endpoint of the edge:
//   k = 3: (5/12, -1/12, -1/12);  k = 4: (3/8, 0, -1/8, 0);
//   k >= 5: s_j = (1/4 + cos(2 pi j / k) + 1/2 cos(4 pi j / k)) / k.
// The s_j sum to 1/4, so with the centre's 3/4 the stencil sums to 1. Writes k values.
void modifiedButterflyWeights(size_t valence, double* out);

// Prediction of the odd vertex of edge e of level j from level-j positions
// (positions[v] for v < vertexCount(level)).
Vec3 predict(const Hierarchy& hierarchy, int level, uint32_t edge, const Vec3* positions, WaveletFilter filter,
             PredictionScratch& scratch, StencilRule* rule = nullptr);

// Orthonormal frame at the odd vertex of edge e of level j, from level-j positions:
// - normal: the normalised sum of the unit normals of the edge's one or two faces. Unit
//   (not area-weighted) normals, so a sliver on one side does not tilt the frame;
//   if they cancel, face[0]'s normal; if that face is degenerate too, +z;
// - tangent: b - a made orthogonal to the normal and normalised; if b - a is (nearly)
//   parallel to the normal or zero, the global axis least aligned with the normal;
// - bitangent = normal x tangent.
struct Frame {
  Vec3 normal, tangent, bitangent;
};
Frame localFrame(const Hierarchy& hierarchy, int level, uint32_t edge, const Vec3* positions);

// (normal . v, tangent . v, bitangent . v), and back (in a fixed order: normal part, then
// tangent, then bitangent). Inline: synthesis applies one a vertex.
inline Vec3 toFrame(const Frame& f, const Vec3& v) {
  return Vec3(f.normal.x() * v.x() + f.normal.y() * v.y() + f.normal.z() * v.z(),
              f.tangent.x() * v.x() + f.tangent.y() * v.y() + f.tangent.z() * v.z(),
              f.bitangent.x() * v.x() + f.bitangent.y() * v.y() + f.bitangent.z() * v.z());
}
inline Vec3 fromFrame(const Frame& f, const Vec3& c) {
  return Vec3(f.normal.x() * c.x() + f.tangent.x() * c.y() + f.bitangent.x() * c.z(),
              f.normal.y() * c.x() + f.tangent.y() * c.y() + f.bitangent.y() * c.z(),
              f.normal.z() * c.x() + f.tangent.z() * c.y() + f.bitangent.z() * c.z());
}

// Coefficient index of the first detail of a level: vertexCount(level) - vertexCount(0).
inline size_t detailOffset(const Hierarchy& h, int level) { return size_t(h.vertexCount(level)) - h.vertexCount(0); }

// Details of every level (detailOffset(h, levels()) entries) from the finest positions
// (vertexCount(levels()) entries; an empty result if there are fewer).
std::vector<Vec3> analyze(const Hierarchy& hierarchy, const std::vector<Vec3>& positions,
                          const WaveletOptions& options = {});

// One synthesis step (0 <= level < levels(), else nothing happens): from
// positions[0 .. vertexCount(level)) writes the odd vertices of level + 1, growing
// `positions` to vertexCount(level + 1) if shorter. `details` points
// at this level's edgeCount(level) details (the block at detailOffset(h, level)), or is
// nullptr for pure subdivision. `scratch` may be nullptr (then a local one is used).
void synthesizeLevel(const Hierarchy& hierarchy, int level, const Vec3* details, const WaveletOptions& options,
                     std::vector<Vec3>* positions, PredictionScratch* scratch = nullptr);

// Positions of level `depth` (levels() when negative or too large) from the base
// positions and the details. A level whose block lies beyond details.size() is
// subdivided without details, so empty `details` gives the pure subdivision surface.
std::vector<Vec3> synthesize(const Hierarchy& hierarchy, const std::vector<Vec3>& basePositions,
                             const std::vector<Vec3>& details, const WaveletOptions& options = {}, int depth = -1);

// Statistics of details in local-frame components (analyze with localFrame = true).
DetailStatistics detailStatistics(const Hierarchy& hierarchy, const std::vector<Vec3>& localDetails);
// The same for details analysed with any options: global details are expressed in the
// local frames of `positions` (the finest positions) first; empty if they are too few.
DetailStatistics detailStatistics(const Hierarchy& hierarchy, const std::vector<Vec3>& positions,
                                  const std::vector<Vec3>& details, const WaveletOptions& options);

}  // namespace patchwave
