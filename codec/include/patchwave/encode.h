// Encoding a semi-regular mesh into a bundle: the base through Draco, the details through
// the wavelet transform and an embedded zerotree stream, cut to a rate target.
// Native only (patchwave_codec: Draco, the surface metric for calibration).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "patchwave/bundle.h"
#include "patchwave/decode.h"
#include "patchwave/mesh.h"
#include "patchwave/segment.h"
#include "patchwave/semi_regular.h"
#include "patchwave/status.h"
#include "patchwave/wavelet.h"

namespace patchwave {

// How the encoder cuts the surface into patches (segment.h).
enum class Segmentation : uint8_t {
  kNone = 0,   // one patch: the global chain
  kRule1 = 1,  // aggregation rule 1
  kRule2 = 2,  // aggregation rule 2
};

struct EncodeOptions {
  WaveletFilter filter = WaveletFilter::kButterfly;
  Segmentation segmentation = Segmentation::kNone;
  // Patch per base face of the input (sr.baseFaces order), instead of segmenting.
  const std::vector<uint32_t>* partition = nullptr;
  // Segmentation: the patch sizes kept (segment.h).
  PatchSizes patchSizes;
  // Per patch, the filter (Butterfly or linear) whose stream is smaller at the same step;
  // then neighbours that chose the same filter merge (a border between them costs index
  // bytes, a seam stream and one-sided predictions, and buys nothing for compression).
  // One filter everywhere gives the global chain with that filter; patches of both filters
  // are kept only if they take fewer bytes than one patch of either (streams plus about
  // 20 B a stream of index).
  bool adaptive = false;
  // Quantisation step of level-0 tangent details as a fraction of the bounding-box
  // diagonal; the full stream reaches about that precision.
  double relativeStep = 1.0 / (1 << 16);
  int normalShift = 2;
  // 12 bits: the base costs ~35 bits a vertex and caps PSNR near 100 dB (measured on
  // elephant_sr2 and bunny_open_sr3), far above what streams reach at useful rates.
  int basePositionBits = 12;
  // Rate targets, at most one (0 = none: the whole stream).
  uint64_t targetBytes = 0;  // whole bundle
  double targetBpv = 0;      // bits per input vertex, whole bundle
  double targetPsnr = 0;     // dB against the reference
  // The user's mesh, for rates (bits per input vertex) and PSNR. Empty: the SR mesh.
  uint32_t inputVertices = 0, inputFaces = 0;
  double remeshRms = 0, remeshHausdorff = 0;
  // Written as the index's 'RMSH' extension section when the input was remeshed.
  bool hasRemesh = false;
  RemeshRecord remesh;
  const TriMesh* reference = nullptr;
  unsigned threads = 0;  // for the surface metric
};

struct EncodeReport {
  uint64_t bundleBytes = 0, headerBytes = 0, baseBytes = 0, streamBytes = 0, fullStreamBytes = 0;
  double bitsPerInputVertex = 0;
  double estimatedPsnr = 0;  // from the calibrated truncation table
  double measuredPsnr = 0;   // measured on the decoded result (when a PSNR target is set)
  double normalShare = 0;    // detail energy along the normal
  uint32_t patches = 0, seams = 0;
  std::vector<std::string> notes;
};

StatusOr<std::vector<uint8_t>> encodeBundle(const SemiRegularMesh& mesh, const EncodeOptions& options,
                                            EncodeReport* report = nullptr);

// Native decoding of a whole bundle file, or of its first `maxBytes` bytes. A patch
// stream that fails its CRC or decodes as corrupt costs only that patch: it is reported
// in `damaged` and the surface is synthesised without its details. A damaged header,
// index or base mesh is an error (nothing can be decoded without them).
struct DecodeReport {
  uint64_t bytesUsed = 0;
  std::vector<uint32_t> damagedPatches;
  std::vector<std::string> notes;  // one line per damaged patch
};
StatusOr<TriMesh> decodeBundleFile(const std::vector<uint8_t>& file, uint64_t maxBytes = UINT64_MAX,
                                   int depth = -1, DecodeReport* report = nullptr);
// Selective decoding of a whole bundle file: `bytes` spent over header, index, base
// and streams in the encoder's rate-distortion order; with a region of interest, the
// ROI patches' streams (their own and their seams') get the budget, and the other
// patches are the base (depth 0), the subdivision surface without details, or get
// `othersBytes` of their streams in the same order.
enum class OthersMode : uint8_t { kBase, kSubdivision, kBytes };
struct SelectiveDecode {
  uint64_t bytes = UINT64_MAX;
  int depth = -1;              // depth of the decoded patches (-1: finest)
  std::vector<uint32_t> roi;   // empty: every patch
  OthersMode others = OthersMode::kBase;
  uint64_t othersBytes = 0;
};
StatusOr<PatchMesh> decodeBundleSelective(const std::vector<uint8_t>& file, const SelectiveDecode& request,
                                          DecodeReport* report = nullptr);

// The base chunk's mesh through libdraco.
StatusOr<TriMesh> decodeBaseChunk(const uint8_t* chunk, size_t size);

}  // namespace patchwave
