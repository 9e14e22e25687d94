// Decoding a bundle. Three entry points, from the most to the least control:
//   - BundleDecoder: piece by piece, as a streaming client does. Header and index first,
//     then the base mesh, then bytes of any stream in pieces of any size and any order;
//     decoding resumes where it stopped, and mesh() synthesises the surface from
//     whatever has arrived;
//   - whole files held in memory (or their first bytes): openBundleFile, then
//     feedBundleFile or feedSelective (a byte budget, a region of interest);
//   - natively, decodeBundleFile and decodeBundleSelective do all of it in one call.
//
// A bundle may end with an exact tail, the input mesh itself through Draco (FORMAT.md):
// the whole-file entry points give that mesh once its bytes are all there (ExactUse), and
// the surface of the streams otherwise; a damaged tail costs only the tail.
//
// Everything but the base chunk's Draco bitstream is portable (native and WebAssembly,
// patchwave_core). Natively decodeBaseChunk decodes it (patchwave_codec, libdraco); in the
// browser, Draco's JavaScript decoder does, and its mesh goes to setBaseMesh.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "patchwave/bundle.h"
#include "patchwave/mesh.h"
#include "patchwave/status.h"
#include "patchwave/wavelet.h"

namespace patchwave {

class Hierarchy;
class PatchLayout;

// Decoder memory is about 80 bytes a finest face over all levels (hierarchy, stream
// state, positions), so an index whose finest level exceeds this many faces is refused
// when the bundle is opened, before anything is allocated: at most ~1.3 GB, whatever the
// bundle declares.
inline constexpr uint64_t kMaxDecodedFaces = uint64_t(1) << 24;
std::string tooManyDecodedFaces(uint64_t faces, int level);

// The Draco bitstream inside a base chunk (checks the chunk's wrapper, not Draco's bytes).
struct BytesView {
  const uint8_t* data = nullptr;
  size_t size = 0;
};
StatusOr<BytesView> baseChunkDraco(const uint8_t* chunk, size_t size);
// The Draco bitstream of the exact tail's chunk (its length and CRC checked against the
// index; the chunk is the bitstream).
StatusOr<BytesView> exactTailDraco(const BundleIndex& index, const uint8_t* chunk, size_t size);

// How the decoder builds a surface from what has arrived (BundleDecoder::mesh).
struct MeshRequest {
  // Per patch depth, 0 .. levels (-1 or missing entries: the finest). Neighbours at
  // different depths are stitched without cracks.
  std::vector<int> patchDepth;
  int depth = -1;  // the depth of patches not in patchDepth (-1: the finest)
};

// A surface and the patch of each face.
struct PatchMesh {
  TriMesh mesh;
  std::vector<uint32_t> facePatch;
};

class BundleDecoder {
 public:
  // `data` holds at least the header and the index (bundleHeaderAndIndexSize()).
  static StatusOr<BundleDecoder> open(const uint8_t* data, size_t size);
  BundleDecoder(BundleDecoder&&) noexcept;
  BundleDecoder& operator=(BundleDecoder&&) noexcept;
  ~BundleDecoder();

  const BundleIndex& index() const { return index_; }

  // The base mesh decoded from the base chunk, in Draco's vertex and face order. Checks
  // it against the index, builds the hierarchy and the patch layout (whose seams must
  // be the index's).
  Status setBaseMesh(const TriMesh& base);
  bool hasBase() const;
  // Internal structures (codec/hierarchy/hierarchy.h, codec/patch/patches.h), once the
  // base is set. The hierarchy's finest level holds its faces only (FinestLevel).
  const Hierarchy& hierarchy() const;
  const PatchLayout& layout() const;

  // Streams: patches' 0 .. P-1, then seams' P .. P+S-1 (index().stream(s)).
  uint32_t streamCount() const { return index_.streamCount(); }
  // The streams patch p needs: its own, then its seams'.
  std::vector<uint32_t> streamsOfPatch(uint32_t patch) const;

  // Appends the next bytes of a stream.
  Status feedStream(uint32_t stream, const uint8_t* data, size_t size);
  // The whole stream has arrived: checks its length and CRC, decodes the tail.
  Status finishStream(uint32_t stream);
  // Forgets what a stream gave (a damaged chunk): its coefficients are then 0, and
  // feeding may start again from its first byte.
  Status dropStream(uint32_t stream);
  uint64_t bytesReceived(uint32_t stream) const;
  bool finished(uint32_t stream) const;

  // The surface at level `depth` (-1: the finest) from what has arrived.
  StatusOr<TriMesh> mesh(int depth = -1) const;
  // The surface with a depth per patch.
  StatusOr<PatchMesh> mesh(const MeshRequest& request) const;
  // The details decoded so far, in world units and local frames (coefficient order).
  std::vector<Vec3> details() const;
  std::vector<WaveletFilter> filters() const;

 private:
  struct Decoded;  // what the base and the streams gave
  BundleDecoder();
  Status checkStream(uint32_t stream) const;

  BundleIndex index_;
  std::unique_ptr<Decoded> decoded_;
};

// ---- Whole files --------------------------------------------------------------------

// What whole-file and selective decoding report: a stream that fails its CRC or decodes
// as corrupt costs only that stream; it is listed, and the surface is synthesised
// without its details. A damaged header, index or base mesh is an error (nothing can be
// decoded without them).
struct DecodeReport {
  uint64_t bytesUsed = 0;
  std::vector<uint32_t> damagedStreams;
  std::vector<std::string> notes;  // one line per damaged stream (or exact tail)
  // The surface is the exact mesh: the exact tail, or an exact-only bundle's base.
  bool exact = false;
};

// Whether whole-file decoding gives the exact mesh of a bundle with an exact tail: once
// the tail's bytes are all there (and only at the finest depth), or never (the surface
// of the streams, the remesh).
enum class ExactUse : uint8_t { kWhenWhole, kNever };

// A bundle file in memory, or its first `size` bytes: the decoder over its header and
// index, and the base chunk's Draco bytes (within `size`, their CRC checked) for the
// caller to decode and give to decoder.setBaseMesh.
struct OpenedFile {
  BundleDecoder decoder;
  BytesView baseDraco;
};
StatusOr<OpenedFile> openBundleFile(const uint8_t* data, size_t size);

// After setBaseMesh: feeds every stream as far as the first `size` bytes of the file go
// (a short file is a prefix, an interrupted download).
Status feedBundleFile(BundleDecoder* decoder, const uint8_t* data, size_t size, DecodeReport* report = nullptr);

// Selective decoding: `bytes` spent over header, index, base and streams in the
// encoder's rate-distortion order; with a region of interest, the ROI patches' streams
// (their own and their seams') get the budget, and the other patches are the base
// (depth 0), the subdivision surface without details, or get `othersBytes` of their
// streams in the same order.
enum class OthersMode : uint8_t { kBase, kSubdivision, kBytes };
// The exact tail comes last: a budget of the whole file, without a region of interest,
// gets it (`exact`), and the streams' surface is not synthesised then.
struct SelectiveDecode {
  uint64_t bytes = UINT64_MAX;
  int depth = -1;             // depth of the decoded patches (-1: finest)
  std::vector<uint32_t> roi;  // empty: every patch
  OthersMode others = OthersMode::kBase;
  uint64_t othersBytes = 0;
  ExactUse exact = ExactUse::kWhenWhole;
};
// After setBaseMesh: feeds what `request` grants from the whole file at `data`, and
// returns the depths to synthesise with (BundleDecoder::mesh).
StatusOr<MeshRequest> feedSelective(BundleDecoder* decoder, const uint8_t* data, const SelectiveDecode& request,
                                    DecodeReport* report = nullptr);

// ---- Native only (patchwave_codec: libdraco) ------------------------------------------

// The base chunk's mesh.
StatusOr<TriMesh> decodeBaseChunk(const uint8_t* chunk, size_t size);
// The exact tail's mesh, in Draco's vertex and face order.
StatusOr<TriMesh> decodeExactTail(const BundleIndex& index, const uint8_t* chunk, size_t size);
// A whole bundle file, or its first `maxBytes` bytes, at `depth` (-1: finest; the exact
// mesh when `exact` allows and the bytes hold its tail).
StatusOr<TriMesh> decodeBundleFile(const std::vector<uint8_t>& file, uint64_t maxBytes = UINT64_MAX, int depth = -1,
                                   DecodeReport* report = nullptr, ExactUse exact = ExactUse::kWhenWhole);
// The exact mesh comes with no face patches (facePatch empty).
StatusOr<PatchMesh> decodeBundleSelective(const std::vector<uint8_t>& file, const SelectiveDecode& request,
                                          DecodeReport* report = nullptr);

}  // namespace patchwave
