// Entropy coding of wavelet details: quantisation, and an embedded zerotree stream over
// the edge tree of the implicit hierarchy (hierarchy.h), one stream per set of roots.
//
// Coefficients. The detail of the odd vertex v is coefficient k = v - V_0, so the details
// of all levels form one array (level 0's edges first). Coefficient k of level j belongs to
// edge k - (V_j - V_0) of level j; each has 3 components, 0 = normal, 1 and 2 = tangents.
// The tree: a coefficient's children are those of its edge's children (edgeChildren);
// those of level L-1 have none.
//
// Stream. A few header bytes, then one range-coded stream in which three SPIHT-style
// coders (one a component, each with its own lists) take turns, bit-plane by bit-plane,
// from the most significant plane down. Every prefix decodes to a coarser reconstruction;
// ZerotreeDecoder resumes where it stopped when more bytes arrive.
//
// Header, 4 bytes: [0] bits 0-3 version (1), bit 4 pass order, bits 5-6 context mode,
// bit 7 reserved (0); [1..3] bit-planes of n, t1, t2 (nmax + 1, 0..30). Then the range
// coder's bytes (range_coder.h). Quantisation parameters are not in the stream: the
// container stores them next to it, and so the hierarchy and the roots.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "coding/range_coder.h"
#include "core/default_init.h"
#include "hierarchy/hierarchy.h"
#include "patchwave/mesh.h"
#include "patchwave/status.h"

namespace patchwave {

// ---------------------------------------------------------------------------------------
// Quantisation: q = trunc(w_j * s_c * c / step), a uniform quantiser whose dead zone is
// twice its step. w_j = 2^-j makes coarse details finer (a detail of level j moves an area
// ~4^-j, so equal thresholds give about equal distortion); s_c = 2^normalShift for the
// normal, 1 for the tangents, so the normal enters normalShift planes earlier.

struct QuantizerParams {
  double step = 1.0 / 4096;  // world units at level 0, tangent components
  // 0..16. Measured (bench_coding --rd, bunny, midpoint details): 2 gives the best PSNR
  // from 4 to 16 KB, 1 is 0.4 dB better at 1 KB, 0 loses 1-2 dB, 3 loses at low rates.
  int normalShift = 2;
};

inline constexpr int kMaxPlanes = 30;  // |q| < 2^29

struct QuantizedDetails {
  QuantizerParams params;
  std::array<std::vector<int32_t>, 3> q;
  // w_j s_c c / step before truncation: the encoder's error estimates use it; may be
  // left empty (then |q| + 1/2 stands in).
  std::array<std::vector<double>, 3> scaled;
};

// Number of coefficients of a hierarchy: V_L - V_0.
uint32_t coefficientCount(const Hierarchy& hierarchy);
// The level of coefficient k (k < coefficientCount).
int coefficientLevel(const Hierarchy& hierarchy, uint32_t k);

// Fails on a size other than coefficientCount, a step that is not positive and finite, a
// shift out of range, a detail that is not finite, or a quantised value of 2^29 or more.
StatusOr<QuantizedDetails> quantize(const Hierarchy& hierarchy, const std::vector<Vec3>& details,
                                    const QuantizerParams& params);

// A value in quantised units (as decoded: the midpoint of the known interval) back to
// world units. Exact up to one rounding (value * step), identical on every IEEE target.
inline double dequantize(double value, int component, int level, const QuantizerParams& params) {
  return std::ldexp(value * params.step, level - (component == 0 ? params.normalShift : 0));
}

// ---------------------------------------------------------------------------------------
// Zerotree stream.

// Both orders give the same stream length; their prefixes differ by -0.8..+0.5 dB with
// no clear winner on the bunny (bench_coding --rd).
enum class PassOrder : uint8_t {
  kPassMajor = 0,       // per plane: LIP of n, t1, t2; LIS of n, t1, t2; refinement of n, t1, t2
  kComponentMajor = 1,  // per plane: n (LIP, LIS, refinement), then t1, then t2
};

enum class ContextMode : uint8_t {
  kFull = 0,     // component x level x neighbourhood, every model starting at 1/2
  kPerKind = 1,  // one model per kind of decision (for measurements)
  kSingle = 2,   // one model for every decision but signs (for measurements)
  // kFull's models starting from trained probabilities (context_priors.cpp), as if each
  // had seen a few bits: a patch or seam stream does not pay to learn what every stream
  // shares (the default; horse, 6 patches + 5 seams at diag/4096: 7877 -> 7724 bytes).
  kPrimed = 3,
};

// A context's first bits: [context][bit] counts of the decisions coded while its model
// was fresh (fewer than BitModel::kWarm bits seen), summed over streams (to train priors).
inline constexpr int kContextModels = 224;
using ContextCounts = std::array<std::array<uint64_t, 2>, kContextModels>;

struct ZerotreeOptions {
  PassOrder order = PassOrder::kPassMajor;
  ContextMode contexts = ContextMode::kPrimed;
  size_t pointSpacing = 512;           // bytes between truncation points within a pass
  ContextCounts* firstBits = nullptr;  // if set, the encoder adds its fresh models' bits
};

// A prefix of the stream and what it buys.
struct TruncationPoint {
  uint64_t bytes = 0;      // a prefix this long decodes at least `decisions` decisions (no
                           // finish() needed unless it is the whole stream; the decoder
                           // takes a few more where the missing bytes cannot change them)
  uint64_t decisions = 0;  // decisions coded up to this point
  // Estimated squared surface error: per coefficient its squared error in world units
  // (exact for coefficients still at 0, interval^2 / 12 for the others) times 4^-j, the
  // area a detail of level j moves; summed over the trees. Non-increasing.
  double error = 0;
  int plane = 0;  // the bit-plane being coded
};

struct ZerotreeStream {
  std::vector<uint8_t> bytes;
  std::vector<TruncationPoint> points;  // increasing bytes; the last is the whole stream
  std::array<int, 3> planes{};          // planes of each component (nmax + 1; 0 if all zero)
};

class ZerotreeView;

// The trees one stream codes, numbered locally (node 0 .. size()-1), so that a stream's
// coder holds state for its own coefficients only. Node i is coefficient coefficient[i]
// (of level level[i]); its children are nodes firstChild[i] .. firstChild[i+1]-1, in the
// edge tree's order restricted to the stream: numbered breadth-first, the roots first,
// so siblings are neighbours in every per-node array (the walk reads their significance
// for its contexts). A node of level j < L-1 always has children (every stream's trees
// reach the finest details).
struct CoefficientTree {
  int levels = 0;                     // L of the hierarchy
  uint32_t coefficientCount = 0;      // V_L - V_0 of the hierarchy
  std::vector<uint32_t> coefficient;  // local -> global coefficient index
  std::vector<uint8_t> level;
  std::vector<uint32_t> parent;      // local; kNone for a root
  std::vector<uint32_t> firstChild;  // size() + 1 entries, non-decreasing
  uint32_t rootCount = 0;            // nodes 0 .. rootCount-1 are the roots
  // Global -> local (kNone outside), kept only when asked for (whole-hierarchy trees).
  std::vector<uint32_t> localOf;

  uint32_t size() const { return uint32_t(coefficient.size()); }
};

// Which children a tree keeps: those whose coefficient k has owner[k] == stream (a
// patch layout's streams), or every child when owner is null.
struct TreeFilter {
  const uint32_t* owner = nullptr;
  uint32_t stream = 0;
  bool keeps(uint32_t k) const { return !owner || owner[k] == stream; }
};

// The trees below `roots` (global coefficient indices; none below another), keeping the
// children `filter` keeps. Fails on roots out of range, repeated or nested, and on a node
// of level < L-1 left without children.
StatusOr<CoefficientTree> buildCoefficientTree(const Hierarchy& hierarchy, const std::vector<uint32_t>& roots,
                                               const TreeFilter& filter = {}, bool withGlobalMap = false);

// Quantises the tree's coefficients of `details` (global, coefficientCount entries) into
// local arrays (node order). Fails as quantize() does.
StatusOr<QuantizedDetails> quantizeTree(const CoefficientTree& tree, const std::vector<Vec3>& details,
                                        const QuantizerParams& params);

// Encodes a tree's coefficients; `details` holds one value per node (quantizeTree).
StatusOr<ZerotreeStream> encodeZerotree(
    const CoefficientTree& tree, const QuantizedDetails& details, const ZerotreeOptions& options = {},
    const std::function<void(const TruncationPoint&, const ZerotreeView&)>& observer = {});

// Encodes the trees below `roots` (coefficient indices: base edges are k = 0 .. E_0-1; no
// root may lie below another). `observer`, if given, sees the encoder's reconstruction at
// every truncation point (for tests and rate-distortion reports).
StatusOr<ZerotreeStream> encodeZerotree(
    const Hierarchy& hierarchy, const std::vector<uint32_t>& roots, const QuantizedDetails& details,
    const ZerotreeOptions& options = {},
    const std::function<void(const TruncationPoint&, const ZerotreeView&)>& observer = {});

// All base edges as roots.
std::vector<uint32_t> baseRoots(const Hierarchy& hierarchy);

namespace zerotree_detail {

inline constexpr int kStages = 9;  // 3 passes x 3 components
inline constexpr int kModelCount = kContextModels;

// Which decision comes next, saved between feeds.
struct Cursor {
  int plane = -1;      // bit-plane n (threshold 2^n); -1 when the stream is complete
  uint8_t stage = 0;   // index into State::order
  uint8_t phase = 0;   // step inside the current entry (significance, sign, children)
  uint8_t child = 0;   // child index inside a set expansion
  uint32_t read = 0;   // list position being visited
  uint32_t write = 0;  // list position where the next kept entry goes
};

struct ComponentState {
  int topPlane = -1;  // nmax: most significant plane (-1: all zero)
  // Lists with their capacity allocated once (bounded by the tree size); *Size in use.
  UninitializedVector<uint32_t> lip, lis, lsp;  // lis entries: k | kTypeB for type B sets
  uint32_t lipSize = 0, lisSize = 0, lspSize = 0;
  uint32_t refineEnd = 0;  // LSP entries found in earlier planes (refined in this one)
  // Per coefficient: signed magnitude bits known so far (0: not significant) and the
  // plane of the lowest known bit, i.e. |q| lies in [|mag|, |mag| + 2^plane).
  UninitializedVector<int32_t> mag;  // both zeroed by initState
  UninitializedVector<int8_t> plane;
};

struct State {
  // Not owned: the encoder's tree lives through its call, a decoder's as long as it
  // (ZerotreeDecoder::create). A plain pointer: a shared one pulled the C++ runtime's
  // type information into the WebAssembly module (2.9 KB of code for no use).
  const CoefficientTree* tree = nullptr;
  int levels = 0;
  uint32_t treeSize = 0;  // nodes of the tree
  PassOrder order = PassOrder::kPassMajor;
  ContextMode contexts = ContextMode::kFull;
  std::array<uint8_t, kStages> stages{};  // pass * 3 + component, in coding order
  std::array<ComponentState, 3> component;
  std::array<BitModel, kModelCount> models{};
  Cursor cursor;
  uint64_t decisions = 0;
  uint64_t decisionLimit = UINT64_MAX;
};

}  // namespace zerotree_detail

// Read access to a reconstruction (the encoder's at a truncation point, or a decoder's).
class ZerotreeView {
 public:
  explicit ZerotreeView(const zerotree_detail::State& state) : s_(&state) {}
  // Coefficients of the hierarchy (global numbering).
  uint32_t coefficientCount() const { return s_->tree->coefficientCount; }
  const CoefficientTree& tree() const { return *s_->tree; }
  // Value of node i (local numbering) in quantised units: 0, or +-(known bits + half the
  // remaining interval).
  double nodeValue(int component, uint32_t i) const {
    const auto& c = s_->component[component];
    const int32_t m = c.mag[i];
    if (m == 0) return 0.0;
    // 2^(plane - 1), plane 0 .. 29, exactly (ldexp is a library call, once a coefficient).
    const int plane = c.plane[i];
    const double half = plane == 0 ? 0.5 : double(uint32_t(1) << (plane - 1));
    return m > 0 ? double(m) + half : double(m) - half;
  }
  // The same by global coefficient index: only for trees built with the global map (the
  // Hierarchy-based entry points); 0 outside the trees.
  double value(int component, uint32_t k) const {
    const uint32_t i = s_->tree->localOf.empty() ? kNone : s_->tree->localOf[k];
    return i == kNone ? 0.0 : nodeValue(component, i);
  }
  bool nodeSignificant(int component, uint32_t i) const { return s_->component[component].mag[i] != 0; }
  // Every coefficient in world units (0 outside the trees; coefficientCount entries).
  void dequantized(const QuantizerParams& params, std::vector<Vec3>* details) const;
  // Writes the tree's coefficients into `details` (resized to coefficientCount if
  // shorter), leaving the others as they are.
  void scatter(const QuantizerParams& params, std::vector<Vec3>* details) const;
  uint64_t decisions() const { return s_->decisions; }
  int planesCompleted() const;

 private:
  const zerotree_detail::State* s_;
};

// Resumable decoder: feed() the stream in pieces of any size; it decodes as far as the
// bytes determine (RangeDecoder::readyFor) and resumes there on the next feed(). Memory is bounded by the tree size
// whatever the bytes say; a piece is read in place, not copied (except the unread rest of
// a piece when a decision limit stops decoding early).
class ZerotreeDecoder {
 public:
  // Keeps a pointer to `hierarchy`, which must outlive the decoder. Fails on roots out of
  // range, repeated, or below one another.
  static StatusOr<ZerotreeDecoder> create(const Hierarchy& hierarchy, const std::vector<uint32_t>& roots);
  // A decoder of the stream of `tree` (not copied: it must outlive the decoder).
  static StatusOr<ZerotreeDecoder> create(const CoefficientTree& tree);
  // The same, given the stream's header apart (a bundle keeps it in its index): feed()
  // then takes the bytes after it. Fails on a bad header.
  static StatusOr<ZerotreeDecoder> create(const CoefficientTree& tree, const std::array<uint8_t, 4>& header);

  // Appends bytes and decodes. An error (bad header, corrupt stream) is final: every later
  // call returns it again.
  Status feed(const uint8_t* data, size_t size);
  Status feed(const std::vector<uint8_t>& bytes) { return feed(bytes.data(), bytes.size()); }
  // The stream is complete: decode the rest, reading the trailing zeros the encoder left
  // out. Only for a whole stream; a cut stream gives an error or a wrong tail.
  Status finish();

  // Stop after this many decisions (previews, tests); feed() keeps later bytes.
  void setDecisionLimit(uint64_t limit) { state_.decisionLimit = limit; }

  bool headerRead() const { return headerSize_ == kHeaderSize; }
  bool done() const { return headerRead() && state_.cursor.plane < 0; }
  const Status& status() const { return status_; }
  uint64_t bytesConsumed() const { return headerSize_ + range_.consumed(); }
  std::array<int, 3> planes() const;
  ZerotreeView view() const { return ZerotreeView(state_); }
  uint64_t decisions() const { return state_.decisions; }
  int planesCompleted() const { return view().planesCompleted(); }
  size_t memoryBytes() const;

  static constexpr size_t kHeaderSize = 4;

 private:
  ZerotreeDecoder() = default;
  Status parseHeader();
  Status decode();
  void keepUnread();

  // The tree create(hierarchy, roots) built, shared by copies (a copy previews more bytes).
  std::shared_ptr<const CoefficientTree> ownTree_;
  zerotree_detail::State state_;
  RangeDecoder range_;
  std::array<uint8_t, kHeaderSize> header_{};
  size_t headerSize_ = 0;
  std::vector<uint8_t> held_;  // unread bytes kept while a decision limit holds decoding
  Status status_;
};

}  // namespace patchwave
