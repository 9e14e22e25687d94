// The encoder's stages, in the order encodeBundle (encoder.cpp) runs them:
//   1. precision        the finest step and the base's bits, from the fidelity aimed at
//      base coding      the base through Draco; its decoded form is the base of the rest
//   2. exact mesh       whether the bundle ends with the input itself through Draco (the
//                       exact tail), and that mesh; or an exact-only bundle
//   3. partition        patches of base faces: given, segmented, or one
//   4. stream coding    wavelets per patch filter, one embedded stream per patch and seam,
//                       and the adaptive filter choice
//   5. calibration      the streams' error estimates against the measured surface distance
//   6. rate control     how much of each stream a rate target (or the exact tail) keeps
//   7. assembly         header and index, base chunk, streams, exact tail
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "coding/coding.h"
#include "core/progress.h"
#include "hierarchy/hierarchy.h"
#include "patch/patches.h"
#include "patchwave/bundle.h"
#include "patchwave/encode.h"

namespace patchwave::encode {

// PSNR of an RMS error against a diagonal (+inf for no error), and back.
inline double psnrOf(double diagonal, double rms) {
  return rms > 0 ? 20.0 * std::log10(diagonal / rms) : std::numeric_limits<double>::infinity();
}
inline double rmsOf(double diagonal, double psnr) { return diagonal * std::pow(10.0, -psnr / 20); }

// ---- 1. Precision (precision.cpp) ------------------------------------------------------

// How fine the full stream goes: EncodeOptions' step and base bits where given, else from
// the quantisation error the full stream may add (Precision::targetRms).
struct Precision {
  double step = 0;       // world units, level-0 tangent details
  int baseBits = 12;     // Draco position bits of the base, at least
  double targetRms = 0;  // the quantisation error aimed at; 0: a given step
  std::string why;       // for the report
};
Precision choosePrecision(const SemiRegularMesh& mesh, const EncodeOptions& options, const EncodeSource& source);
// RMS of rounding `positions` to float32 (uniform over an ulp).
double floatRoundingRms(const std::vector<Vec3>& positions);
// The finest step at which every detail stays within the zerotree coder's range.
double leastStep(const Hierarchy& hierarchy, const std::vector<Vec3>& details, int normalShift);

// ---- Base coding (base_coding.cpp) ------------------------------------------------------

// Draco reorders the base and quantises its positions; everything after it is coded over
// what a decoder of `draco` gets, so the details correct the quantisation error too.
struct CodedBase {
  std::vector<uint8_t> draco;            // the Draco bitstream
  std::vector<uint32_t> originalVertex;  // coded base vertex -> vertex of the input's base
  Hierarchy hierarchy;                   // over the coded base, its creases marked
  std::vector<Vec3> positions;           // every level, implicit numbering of `hierarchy`
  std::vector<uint32_t> creaseEdges;     // base edges of `hierarchy` along creases, increasing
  uint32_t baseVertexCount() const { return hierarchy.vertexCount(0); }
};
// The most position bits Draco takes.
inline constexpr int kMaxBasePositionBits = 30;
// The base at `positionBits`, or at the fewest more that keep apart the vertices those
// would merge (with a note saying so).
StatusOr<CodedBase> codeBase(const SemiRegularMesh& mesh, int positionBits, std::vector<std::string>* notes);

// ---- 2. Exact mesh (exact_mesh.cpp) -----------------------------------------------------

// Whether the bundle gets an exact tail, and why (or why not), for the report.
struct ExactDecision {
  bool tail = false;
  std::string why;
};
ExactDecision decideExactTail(const EncodeOptions& options, const EncodeSource& source);

// The input mesh itself through Draco: the exact tail, or an exact-only bundle's base.
struct ExactMesh {
  std::vector<uint8_t> draco;  // the bitstream
  TriMesh decoded;             // what a decoder of `draco` gets
  int bits = 0;                // position quantisation
  double rms = 0, psnr = 0;    // against the input
};
StatusOr<ExactMesh> codeExactMesh(const TriMesh& input, int bits, unsigned threads);
// Its two steps: the Draco bitstream at `bits`, then its decode and error against `input`.
StatusOr<std::vector<uint8_t>> encodeExactDraco(const TriMesh& input, int bits);
StatusOr<ExactMesh> measureExactMesh(const TriMesh& input, std::vector<uint8_t> draco, int bits, unsigned threads);

// The report's sentence: which exact mesh the bundle holds, its size and PSNR, and why.
std::string exactSentence(const ExactMesh& exact, bool only, const std::string& why);
// Why a bundle is exact-only: what would come before the tail (`least`: at least that) is
// too large.
std::string prefixTooLarge(uint64_t prefixBytes, bool least, const EncodeOptions& options);
// "41,230 bytes"; "84.7 dB": the report's sentences (exact tail, precision).
std::string groupedBytes(uint64_t bytes);
std::string decibels(double db);
// The bundle whose base is `exact`'s mesh (0 levels, one empty stream).
StatusOr<std::vector<uint8_t>> exactOnlyBundle(const ExactMesh& exact, const EncodeOptions& options,
                                               const EncodeSource& source, const std::string& why,
                                               EncodeReport* report);

// ---- 3. Partition (partition.cpp) -------------------------------------------------------

struct PatchPartition {
  std::vector<uint32_t> patchOfBaseFace;  // coded base faces' order
  std::vector<uint8_t> clusterOfPatch;    // 255: unclassified
  uint32_t patchCount() const { return uint32_t(clusterOfPatch.size()); }
};
// The encoder's automatic least patch size, in base faces: the segmentation's (base faces
// / 64, at least 2), and at least kMinPatchFineFaces faces at the finest level. Each patch
// costs its index entry, its seams and its stream's own start (60-90 bytes a patch with
// its seams): a small mesh split as finely as a large one paid that at every rate (the
// horse's 10 patches took 864 of the 3,172 bytes of its 60 dB prefix; the wild corpus's
// cylinder_locally_refined, 8k vertices in 11 patches, 775 bytes of index for a bundle
// 9 % above Draco's). Large meshes keep patches for view-dependent streams.
inline constexpr uint64_t kMinPatchFineFaces = 16384;
uint32_t minPatchBaseFaces(const Hierarchy& hierarchy);
StatusOr<PatchPartition> choosePartition(const SemiRegularMesh& mesh, const CodedBase& base,
                                         const EncodeOptions& options);

// ---- 4. Stream coding (stream_coding.cpp, adaptive_filters.cpp) -------------------------

// A stream as the bundle holds it: its zerotree header goes to the index record, the
// chunk (stream.bytes, points in chunk bytes) is what follows it.
struct CodedStream {
  std::shared_ptr<const CoefficientTree> tree;
  std::array<uint8_t, ZerotreeDecoder::kHeaderSize> header{};
  ZerotreeStream stream;
  QuantizerParams params;
};

struct StreamCoding {
  std::unique_ptr<PatchLayout> layout;
  std::vector<WaveletFilter> filters;  // per patch
  std::vector<Vec3> details;           // coefficient order, local frames
  std::vector<CodedStream> streams;    // patches', then seams'
  // Full streams plus about what a stream's index record and fields take (horse, rule 1:
  // 760 B of index for 30 streams), to compare partitions.
  uint64_t cost() const;
  uint64_t fullBytes() const;
};

// Codes stream s of `layout` from `details`; keeps out->tree when it is set already.
Status codeStream(const Hierarchy& hierarchy, const PatchLayout& layout, uint32_t s, const std::vector<Vec3>& details,
                  const QuantizerParams& params, CodedStream* out);
// Every stream of `partition`, patch p analysed with filters[p]; `progress`: the share of
// the streams coded. A step below the details' leastStep is raised to it.
StatusOr<StreamCoding> codeStreams(const CodedBase& base, const PatchPartition& partition,
                                   std::vector<WaveletFilter> filters, const QuantizerParams& params,
                                   const FractionSink& progress = {});
// The adaptive chain (EncodeOptions::adaptive): per patch the filter whose stream is
// smaller, alike neighbours merged, and one patch of either filter when that is smaller
// still. Updates `partition` to the coding it returns.
StatusOr<StreamCoding> chooseFilters(const CodedBase& base, const QuantizerParams& params, WaveletFilter preferred,
                                     StreamCoding coding, PatchPartition* partition, std::vector<std::string>* notes);

// ---- 5. Calibration (calibration.cpp) ---------------------------------------------------

// The streams' estimated errors, calibrated on measured surface distances, and what
// follows from them: truncation tables, the fetch order and the bytes a budget grants.
class RateModel {
 public:
  RateModel(const CodedBase& base, const StreamCoding& coding) : base_(&base), coding_(&coding) {}

  // Measures the surface distance of decodings at a few budgets of the fetch order
  // against the coded mesh, and scales the estimates by them from then on; then the
  // bounds (measureBounds). `progress`: the share of the budgets measured.
  Status calibrate(unsigned threads, const FractionSink& progress = {});
  // Each stream's bound at each doubling point of the whole stream: the largest distance
  // a vertex it owns moves from a decode with every stream cut at that point (point 0:
  // nothing) to the decode of every stream whole, the largest from that point on.
  Status measureBounds();

  // Estimated squared error with the first grant[s] bytes of every stream s.
  double totalError(const std::vector<uint64_t>& grant) const;
  // Calibrated RMS of an estimated error at a budget of stream bytes.
  double rms(double budget, double error) const;
  // Stream s's truncation table as the index stores it, cut at `cut` bytes, errors as
  // calibrated at `budget`: the doubling points (FORMAT.md), rounded as stored.
  std::vector<TruncationRecord> table(uint32_t s, uint64_t cut, uint64_t budget) const;
  // Bytes of each stream for `budget` stream bytes, in the order a reader derives from
  // the tables calibrated at that budget.
  std::vector<uint64_t> grants(uint64_t budget) const;

 private:
  const CodedBase* base_;
  const StreamCoding* coding_;
  std::vector<double> bytes_, ratio_;       // measured RMS^2 / estimate at increasing budgets
  std::vector<std::vector<float>> bounds_;  // per stream, per doubling point before the whole
};

// The surface a decoder gets from the first grant[s] bytes of every stream s.
StatusOr<TriMesh> decodeGrants(const CodedBase& base, const StreamCoding& coding, const std::vector<uint64_t>& grant);

// ---- 6. Rate control (rate_control.cpp) -------------------------------------------------

struct RateCut {
  std::vector<uint64_t> cut;  // bytes kept of each stream
  uint64_t budget = 0;        // the budget whose calibration the tables use
  double measuredPsnr = 0;    // when a PSNR target was measured
  double estimatedPsnr = 0;   // of the kept bytes, calibrated
};
class BundleDraft;
// With an exact tail of `exactBytes` (0: none) and no rate target, the part before the
// tail is cut to EncodeOptions::exactPrefixShare of it. `progress`: the share of a PSNR
// target's measurements made (of the most it takes).
StatusOr<RateCut> controlRate(const EncodeOptions& options, const EncodeSource& source, const CodedBase& base,
                              const StreamCoding& coding, const RateModel& model, uint64_t exactBytes,
                              BundleDraft* draft, std::vector<std::string>* notes, const FractionSink& progress = {});

// ---- 7. Assembly (assembly.cpp) ---------------------------------------------------------

// The index as the streams and the base make it, before the cuts are known. `exact`
// describes the exact mesh; `tail` holds the exact tail's bytes when it is one.
class BundleDraft {
 public:
  BundleDraft(const SemiRegularMesh& mesh, const EncodeOptions& options, const EncodeSource& source,
              const CodedBase& base, const PatchPartition& partition, const StreamCoding& coding,
              const ExactRecord& exact = {}, const std::vector<uint8_t>* tail = nullptr);

  const BundleIndex& index() const { return index_; }
  // Header, index and base chunk bytes with streams cut at `cut`, tables calibrated at
  // `budget` (the index shrinks with the cuts).
  size_t fixedBytes(const std::vector<uint64_t>& cut, uint64_t budget, const RateModel& model);
  // The bundle file.
  StatusOr<std::vector<uint8_t>> assemble(const RateCut& cut, const RateModel& model, EncodeReport* report);

 private:
  void setTables(const std::vector<uint64_t>& cut, uint64_t budget, const RateModel& model);

  const StreamCoding* coding_;
  const std::vector<uint8_t>* tail_;
  std::vector<uint8_t> baseChunk_;
  BundleIndex index_;
};

}  // namespace patchwave::encode
