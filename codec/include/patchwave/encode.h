// Encoding a semi-regular mesh into a bundle (patchwave/bundle.h): the base through
// Draco, the details through the wavelet transform and one embedded zerotree stream per
// patch and per seam, cut to a rate target; and, where the remesh cannot reach the
// input's fidelity, the exact tail: the input mesh itself through Draco, after every
// stream. The stages are codec/encode/stages.h. Native only (patchwave_codec: Draco,
// the surface metric for calibration).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "patchwave/bundle.h"
#include "patchwave/mesh.h"
#include "patchwave/progress.h"
#include "patchwave/segment.h"
#include "patchwave/semi_regular.h"
#include "patchwave/status.h"
#include "patchwave/wavelet.h"

namespace patchwave {

// How the encoder cuts the surface into patches (segment.h).
enum class Segmentation : uint8_t {
  kOnePatch = 0,  // one patch: the global chain
  kRule1 = 1,     // aggregation rule 1
  kRule2 = 2,     // aggregation rule 2
};

// Whether a bundle ends with the exact tail (FORMAT.md).
enum class ExactTail : uint8_t {
  kAuto,    // when the remesh's PSNR against the input is below exactBelowPsnr (a
            // semi-regular input that was not remeshed needs none)
  kAlways,  // always
  kNever,   // never
};

// The coding parameters.
struct EncodeOptions {
  WaveletFilter filter = WaveletFilter::kButterfly;
  Segmentation segmentation = Segmentation::kOnePatch;
  // Patch per base face of the input (sr.baseFaces order), instead of segmenting.
  const std::vector<uint32_t>* partition = nullptr;
  // Segmentation: the patch sizes kept (segment.h); an automatic minFaces (-1) keeps at
  // least 16,384 faces of the finest level a patch, too (encode/stages.h).
  PatchSizes patchSizes;
  // Per patch, the filter (Butterfly or linear) whose stream is smaller at the same step;
  // then neighbours that chose the same filter merge (a border between them costs index
  // bytes, a seam stream and one-sided predictions, and buys nothing for compression).
  // One filter everywhere gives the global chain with that filter; patches of both filters
  // are kept only if they take fewer bytes than one patch of either (streams plus about
  // 20 B a stream of index).
  bool adaptive = false;
  // Quantisation step of level-0 tangent details as a fraction of the bounding-box
  // diagonal; 0: it follows the fidelity the full stream is to reach (encode/precision.cpp):
  // fullPsnr when given, else within 0.5 dB of the remesh's own PSNR, or for a mesh that
  // was not remeshed the float32 precision of its positions.
  double relativeStep = 0;
  double fullPsnr = 0;  // dB against the reference; 0: automatic
  int normalShift = 2;  // 0 .. kMaxNormalShift
  // Draco position bits of the base; 0: at least 12 (the base costs ~35 bits a vertex
  // there and caps PSNR near 100 dB, elephant_sr2 and bunny_open_sr3), more where the
  // fidelity aimed at needs them (base vertices keep Draco's error). Where these would put
  // base vertices that lie apart on one place, the encoder takes the fewest more (up to
  // 30) that part them, and notes it.
  int basePositionBits = 0;
  // Rate targets, at most one (0 = none: the whole stream).
  uint64_t targetBytes = 0;  // whole bundle
  double targetBpv = 0;      // bits per input vertex, whole bundle
  double targetPsnr = 0;     // dB against the reference
  unsigned threads = 0;      // for the surface metric
  // The stages of codec/encode/stages.h as they run (progress.h); none by default.
  ProgressSink progress;
  // The exact tail: when, at what Draco quantisation of its positions (Edgebreaker at
  // speed 0, the smallest: bench_exact_tail), and below what remesh fidelity (dB against
  // the input; `patchwave encode` gives the remesher's target, RemeshOptions::targetPsnr,
  // so that a remesh that misses it gets a tail; 0: never by itself).
  ExactTail exact = ExactTail::kAuto;
  int exactBits = 14;
  double exactBelowPsnr = 80;
  // With a tail and no rate target, everything before it (header, index, base, streams)
  // is cut to at most this share of the tail's bytes, so that the bundle costs at most
  // that much more than the input through Draco alone at the tail's precision; when the
  // header, index and base alone exceed it, the bundle is exact-only (its base is the
  // exact mesh, with 0 levels). A rate target cuts the part before the tail instead.
  double exactPrefixShare = 0.05;
};

// What the semi-regular mesh was made from, for rates (bits per input vertex), PSNR and
// the index's remeshing record. Empty: the semi-regular mesh is the user's mesh.
struct EncodeSource {
  uint32_t inputVertices = 0, inputFaces = 0;
  double remeshRms = 0, remeshHausdorff = 0;
  // Written as the index's 'RMSH' extension section when the input was remeshed.
  bool hasRemesh = false;
  RemeshRecord remesh;
  const TriMesh* reference = nullptr;  // the user's mesh, for PSNR targets
};

struct EncodeReport {
  uint64_t bundleBytes = 0, headerBytes = 0, baseBytes = 0, streamBytes = 0, fullStreamBytes = 0;
  double bitsPerInputVertex = 0;
  double estimatedPsnr = 0;  // from the calibrated truncation table
  double measuredPsnr = 0;   // measured on the decoded result (when a PSNR target is set)
  double normalShare = 0;    // detail energy along the normal
  uint32_t patches = 0, seams = 0;
  // The finest step and the base's bits, and what they follow, as a sentence.
  std::string precision;
  // The exact mesh: its bytes (the tail's, or an exact-only bundle's base) and PSNR
  // against the input, and which the bundle holds and why, as a sentence ("exact tail:
  // 14-bit Draco of the input, 41,230 bytes: the remesh reaches 72.3 dB, below the
  // 80 dB target"; also when there is none).
  uint64_t exactBytes = 0;
  double exactPsnr = 0;
  std::string exact;
  bool exactOnly = false;  // the bundle's base is the exact mesh: no streams refine it
  std::vector<std::string> notes;
};

StatusOr<std::vector<uint8_t>> encodeBundle(const SemiRegularMesh& mesh, const EncodeOptions& options,
                                            const EncodeSource& source = {}, EncodeReport* report = nullptr);

// An exact-only bundle: `mesh` through Draco at options.exactBits as the base, 0 levels,
// one empty stream. For meshes the remesh cannot help (too small, or that it cannot
// follow); `why` ends the report's sentence. Fails when Draco's decoded mesh is not one
// the decoders take (an edge- and vertex-manifold, consistently oriented mesh).
StatusOr<std::vector<uint8_t>> encodeExactBundle(const TriMesh& mesh, const EncodeOptions& options,
                                                 const EncodeSource& source, const std::string& why,
                                                 EncodeReport* report = nullptr);

}  // namespace patchwave
