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

class BundleDecoder {
 public:
  // `data` holds at least the header and the index (bundleHeaderAndIndexSize()).
  static StatusOr<BundleDecoder> open(const uint8_t* data, size_t size);

  const BundleIndex& index() const { return index_; }

  // The base mesh decoded from the base chunk, in Draco's vertex and face order. Checks
  // it against the index and builds the hierarchy.
  Status setBaseMesh(const TriMesh& base);
  bool hasBase() const { return hierarchy_ != nullptr; }
  const Hierarchy& hierarchy() const { return *hierarchy_; }

  // Forgets what a patch's stream gave (a damaged chunk): the patch is then synthesised
  // without details, and feeding may start again from its first byte.
  Status dropPatch(uint32_t patch);

  // Appends the next bytes of patch `patch`'s stream.
  Status feedPatch(uint32_t patch, const uint8_t* data, size_t size);
  // The whole stream has arrived: checks its length and CRC, decodes the tail.
  Status finishPatch(uint32_t patch);
  uint64_t bytesReceived(uint32_t patch) const { return patches_[patch].received; }

  // The surface at level `depth` (-1: the finest) from what has arrived.
  StatusOr<TriMesh> mesh(int depth = -1) const;
  // The details decoded so far, in world units and local frames (coefficient order).
  std::vector<Vec3> details() const;

 private:
  struct PatchState {
    std::unique_ptr<ZerotreeDecoder> decoder;
    uint64_t received = 0;
    uint32_t crc = 0;
    bool finished = false;
  };
  Status checkPatch(uint32_t patch) const;

  BundleIndex index_;
  std::vector<Vec3> basePositions_;
  std::unique_ptr<Hierarchy> hierarchy_;  // stable address: the stream decoders point to it
  std::vector<PatchState> patches_;
};

}  // namespace patchwave
