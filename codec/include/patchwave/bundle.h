// The Patchwave bundle: one file holding a whole coded mesh, laid out for static hosts
// (see codec/bundle/FORMAT.md). A client reads the fixed header and the index with one
// range request, the base chunk with a second, then any prefix of any stream.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "patchwave/status.h"

namespace patchwave {

inline constexpr uint8_t kBundleMagic[4] = {'P', 'W', 'A', 'V'};
inline constexpr uint16_t kBundleVersionMajor = 1;
inline constexpr uint16_t kBundleVersionMinor = 0;
inline constexpr size_t kBundleHeaderSize = 32;
// Refused before allocating: an index larger than this is not a Patchwave index.
inline constexpr uint32_t kMaxIndexSize = 64u << 20;

// PatchRecord::flags: the stream is the encoder's whole stream (its decoder pads the
// final zeros the encoder left out), not a prefix cut by rate control.
inline constexpr uint8_t kPatchStreamComplete = 1;

enum class ChunkKind : uint8_t { kBase = 0, kPatchStream = 1, kSeamStream = 2 };

struct ChunkRecord {
  ChunkKind kind = ChunkKind::kBase;
  uint32_t crc32 = 0;
  uint64_t offset = 0;  // from the start of the file
  uint64_t length = 0;
};

// A prefix of a stream and the surface error a decoder of that prefix has.
struct TruncationRecord {
  uint32_t bytes = 0;
  float rmsError = 0;  // estimated RMS surface distance to the coded mesh, world units
};

struct PatchRecord {
  uint32_t chunk = 0;     // index into the chunk table
  uint8_t cluster = 255;  // 0 smooth, 1 rough, 255 unclassified
  uint8_t filter = 0;     // WaveletFilter
  uint8_t normalShift = 0;
  uint8_t flags = 0;
  double step = 0;        // quantisation step, world units
  std::array<float, 3> boxMin{}, boxMax{};
  std::array<float, 3> coneAxis{};  // normal cone: unit axis and cos of its half-angle,
  float coneCos = -1;               // -1 when the patch faces every way
  std::vector<TruncationRecord> truncation;
};

// Extension section 'RMSH' (FORMAT.md): how the coded mesh was made from an irregular
// input by remeshing (remesh.h). Absent when the input was semi-regular already.
inline constexpr uint32_t kRemeshSectionTag = 0x48534d52u;  // "RMSH" in file byte order
inline constexpr uint32_t kRemeshSectionSize = 40;
struct RemeshRecord {
  double psnr = 0;              // remeshing PSNR against the input, dB
  double inputDiagonal = 0;     // bounding-box diagonal of the input (the PSNR's peak)
  float normalShare = 0;        // detail energy along the normal (Butterfly, decoder frames)
  float minAngleDegrees = 0;    // smallest angle of the remesh
  uint32_t flippedFaces = 0;    // faces opposing the input's normal nearby
  uint32_t repairs = 0;         // kRepair* bits: what cleaning did to the input
  uint32_t targetVertices = 0;  // semi-regular vertices of the remesh
  uint32_t reserved = 0;
};
inline constexpr uint32_t kRepairWelded = 1, kRepairDegenerate = 2, kRepairDuplicateFaces = 4,
                          kRepairTinyComponents = 8, kRepairUnreferenced = 16, kRepairReoriented = 32;

struct BundleIndex {
  uint16_t versionMajor = kBundleVersionMajor, versionMinor = kBundleVersionMinor;
  uint32_t flags = 0;
  uint64_t fileSize = 0;
  uint32_t inputVertices = 0, inputFaces = 0;  // of the mesh the user gave
  uint32_t baseVertices = 0, baseFaces = 0;
  uint8_t levels = 0;
  std::array<double, 3> boxMin{}, boxMax{};
  double remeshRms = 0, remeshHausdorff = 0;  // 0 when the input was semi-regular
  std::vector<ChunkRecord> chunks;
  std::vector<PatchRecord> patches;
  bool hasRemesh = false;  // extension section 'RMSH' present
  RemeshRecord remesh;
};

// Header + index bytes for `index` (offsets must already be final).
std::vector<uint8_t> writeBundleHeaderAndIndex(const BundleIndex& index);
// Size of header + index once the first kBundleHeaderSize bytes are known.
StatusOr<size_t> bundleHeaderAndIndexSize(const uint8_t* data, size_t size);
// Parses header and index; checks magic, version, CRCs and that every range lies in the file.
StatusOr<BundleIndex> readBundleIndex(const uint8_t* data, size_t size);

}  // namespace patchwave
