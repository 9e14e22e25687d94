// The encoder's stages, in the order encodeBundle (encoder.cpp) runs them:
//   1. base coding      the base through Draco; its decoded form is the base of the rest
//   2. partition        patches of base faces: given, segmented, or one
//   3. stream coding    wavelets per patch filter, one embedded stream per patch and seam,
//                       and the adaptive filter choice
//   4. calibration      the streams' error estimates against the measured surface distance
//   5. rate control     how much of each stream a rate target keeps
//   6. assembly         header and index, base chunk, streams
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "coding/coding.h"
#include "hierarchy/hierarchy.h"
#include "patch/patches.h"
#include "patchwave/bundle.h"
#include "patchwave/encode.h"

namespace patchwave::encode {

// ---- 1. Base coding (base_coding.cpp) ---------------------------------------------------

// Draco reorders the base and quantises its positions; everything after it is coded over
// what a decoder of `draco` gets, so the details correct the quantisation error too.
struct CodedBase {
  std::vector<uint8_t> draco;            // the Draco bitstream
  std::vector<uint32_t> originalVertex;  // coded base vertex -> vertex of the input's base
  Hierarchy hierarchy;                   // over the coded base
  std::vector<Vec3> positions;           // every level, implicit numbering of `hierarchy`
  uint32_t baseVertexCount() const { return hierarchy.vertexCount(0); }
};
StatusOr<CodedBase> codeBase(const SemiRegularMesh& mesh, int positionBits);

// ---- 2. Partition (partition.cpp) -------------------------------------------------------

struct PatchPartition {
  std::vector<uint32_t> patchOfBaseFace;  // coded base faces' order
  std::vector<uint8_t> clusterOfPatch;    // 255: unclassified
  uint32_t patchCount() const { return uint32_t(clusterOfPatch.size()); }
};
StatusOr<PatchPartition> choosePartition(const SemiRegularMesh& mesh, const CodedBase& base,
                                         const EncodeOptions& options);

// ---- 3. Stream coding (stream_coding.cpp, adaptive_filters.cpp) -------------------------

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
// Every stream of `partition`, patch p analysed with filters[p].
StatusOr<StreamCoding> codeStreams(const CodedBase& base, const PatchPartition& partition,
                                   std::vector<WaveletFilter> filters, const QuantizerParams& params);
// The adaptive chain (EncodeOptions::adaptive): per patch the filter whose stream is
// smaller, alike neighbours merged, and one patch of either filter when that is smaller
// still. Updates `partition` to the coding it returns.
StatusOr<StreamCoding> chooseFilters(const CodedBase& base, const QuantizerParams& params, WaveletFilter preferred,
                                     StreamCoding coding, PatchPartition* partition, std::vector<std::string>* notes);

// ---- 4. Calibration (calibration.cpp) ---------------------------------------------------

// The streams' estimated errors, calibrated on measured surface distances, and what
// follows from them: truncation tables, the fetch order and the bytes a budget grants.
class RateModel {
 public:
  RateModel(const CodedBase& base, const StreamCoding& coding) : base_(&base), coding_(&coding) {}

  // Measures the surface distance of decodings at a few budgets of the fetch order
  // against the coded mesh, and scales the estimates by them from then on; then the
  // bounds (measureBounds).
  Status calibrate(unsigned threads);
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

// ---- 5. Rate control (rate_control.cpp) -------------------------------------------------

struct RateCut {
  std::vector<uint64_t> cut;  // bytes kept of each stream
  uint64_t budget = 0;        // the budget whose calibration the tables use
  double measuredPsnr = 0;    // when a PSNR target was measured
  double estimatedPsnr = 0;   // of the kept bytes, calibrated
};
class BundleDraft;
StatusOr<RateCut> controlRate(const EncodeOptions& options, const EncodeSource& source, const CodedBase& base,
                              const StreamCoding& coding, const RateModel& model, BundleDraft* draft,
                              std::vector<std::string>* notes);

// ---- 6. Assembly (assembly.cpp) ---------------------------------------------------------

// The index as the streams and the base make it, before the cuts are known.
class BundleDraft {
 public:
  BundleDraft(const SemiRegularMesh& mesh, const EncodeOptions& options, const EncodeSource& source,
              const CodedBase& base, const PatchPartition& partition, const StreamCoding& coding);

  const BundleIndex& index() const { return index_; }
  // Header, index and base chunk bytes with streams cut at `cut`, tables calibrated at
  // `budget` (the index shrinks with the cuts).
  size_t fixedBytes(const std::vector<uint64_t>& cut, uint64_t budget, const RateModel& model);
  // The bundle file.
  StatusOr<std::vector<uint8_t>> assemble(const RateCut& cut, const RateModel& model, EncodeReport* report);

 private:
  void setTables(const std::vector<uint64_t>& cut, uint64_t budget, const RateModel& model);

  const StreamCoding* coding_;
  std::vector<uint8_t> baseChunk_;
  BundleIndex index_;
};

}  // namespace patchwave::encode
