// Decoding a bundle, piece by piece: header and index first, then the base mesh, then
// bytes of any patch stream in pieces of any size and any order. Decoding resumes where
// it stopped; mesh() synthesises the surface from whatever has arrived.
//
// Portable (native and WebAssembly): the base chunk's Draco bytes are decoded outside,
// natively by decodeBaseChunk (patchwave_codec) or in JavaScript, and handed to setBaseMesh.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "patchwave/bundle.h"
#include "patchwave/coding.h"
#include "patchwave/hierarchy.h"
#include "patchwave/mesh.h"
#include "patchwave/patches.h"
#include "patchwave/status.h"
#include "patchwave/wavelet.h"

namespace patchwave {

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

// How the decoder builds a surface from what has arrived (BundleDecoder::mesh).
struct MeshRequest {
  // Per patch depth, 0 .. levels (-1 or missing entries: the finest). Neighbours at
  // different depths are stitched without cracks (patchFaces in patches.h).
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

  const BundleIndex& index() const { return index_; }

  // The base mesh decoded from the base chunk, in Draco's vertex and face order. Checks
  // it against the index, builds the hierarchy and the patch layout (whose seams must
  // be the index's).
  Status setBaseMesh(const TriMesh& base);
  bool hasBase() const { return hierarchy_ != nullptr; }
  const Hierarchy& hierarchy() const { return *hierarchy_; }
  const PatchLayout& layout() const { return *layout_; }

  // Streams: patches 0 .. P-1, then seams P .. P+S-1 (index().stream(s)).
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
  uint64_t bytesReceived(uint32_t stream) const { return streams_[stream].received; }
  bool finished(uint32_t stream) const { return streams_[stream].finished; }

  // Patch-numbered shorthands (stream = patch).
  Status feedPatch(uint32_t patch, const uint8_t* data, size_t size) { return feedStream(patch, data, size); }
  Status finishPatch(uint32_t patch) { return finishStream(patch); }
  Status dropPatch(uint32_t patch) { return dropStream(patch); }

  // The surface at level `depth` (-1: the finest) from what has arrived.
  StatusOr<TriMesh> mesh(int depth = -1) const;
  // The surface with a depth per patch.
  StatusOr<PatchMesh> mesh(const MeshRequest& request) const;
  // The details decoded so far, in world units and local frames (coefficient order).
  std::vector<Vec3> details() const;
  std::vector<WaveletFilter> filters() const;

 private:
  struct StreamState {
    std::shared_ptr<const CoefficientTree> tree;
    std::unique_ptr<ZerotreeDecoder> decoder;  // made at the first byte
    uint64_t received = 0;
    uint32_t crc = 0;
    bool finished = false;
  };
  Status checkStream(uint32_t stream) const;
  std::string nameOf(uint32_t stream) const;

  BundleIndex index_;
  std::vector<Vec3> basePositions_;
  std::unique_ptr<Hierarchy> hierarchy_;  // stable address: the layout and trees point to it
  std::unique_ptr<PatchLayout> layout_;
  std::vector<StreamState> streams_;
};

}  // namespace patchwave
