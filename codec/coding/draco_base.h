// Meshes through Draco: the base mesh (Edgebreaker connectivity, quantised positions) and
// the exact tail, the input mesh itself (FORMAT.md).
//
// Edgebreaker reorders vertices and faces, and the hierarchy's numbering follows the
// base's order, so the encoder adopts the decoded base (order and quantised positions)
// as the base of everything it codes after it. Native only (links libdraco).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "patchwave/mesh.h"
#include "patchwave/status.h"

namespace patchwave {

struct BaseMeshOptions {
  int positionBits = 16;    // Draco position quantisation, over the mesh's largest extent
  int speed = 0;            // Draco encoding/decoding speed, 0 = smallest
  bool sequential = false;  // Draco's sequential connectivity instead of Edgebreaker
  // Merge vertices of equal positions first, as Draco's own tools do on reading a file
  // (the exact tail: it codes the input's surface, not its vertex list). The base keeps
  // its vertices one for one (the hierarchy numbers them).
  bool deduplicate = false;
};

// A mesh's Draco bitstream (positions only). `what` names it in messages.
StatusOr<std::vector<uint8_t>> encodeDracoMesh(const TriMesh& mesh, const BaseMeshOptions& options,
                                               const std::string& what);
// A Draco bitstream's mesh, in Draco's vertex and face order, as the decoders read it.
StatusOr<TriMesh> decodeDracoMesh(const uint8_t* data, size_t size, const std::string& what);

struct EncodedBaseMesh {
  std::vector<uint8_t> bytes;            // the Draco bitstream
  TriMesh decoded;                       // exactly what a decoder of `bytes` gets
  std::vector<uint32_t> originalVertex;  // decoded vertex -> vertex of the input base
  // Decoded vertices that quantisation put at the very place of another one although
  // their input vertices lie apart (closer than a step): more bits would part them.
  size_t mergedVertices = 0;
};

// Vertices closer together than the quantisation step, and copies of one place, are
// told apart by the faces around them. Fails when Draco refuses the mesh or changes its
// connectivity.
StatusOr<EncodedBaseMesh> encodeBaseMesh(const TriMesh& base, const BaseMeshOptions& options = {});
StatusOr<TriMesh> decodeBaseMesh(const uint8_t* data, size_t size);

}  // namespace patchwave
