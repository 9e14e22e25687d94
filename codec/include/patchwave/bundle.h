// The Patchwave bundle: one file holding a whole coded mesh, laid out for static hosts
// (see codec/bundle/FORMAT.md). A client reads the fixed header and the index with one
// range request, the base chunk with a second, then any prefix of any stream, and last,
// if it wants it, the exact tail: the input mesh itself through Draco.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "patchwave/limits.h"
#include "patchwave/status.h"

namespace patchwave {

inline constexpr uint8_t kBundleMagic[4] = {'P', 'W', 'A', 'V'};
inline constexpr uint16_t kBundleVersionMajor = 6;
inline constexpr uint16_t kBundleVersionMinor = 0;
inline constexpr size_t kBundleHeaderSize = 32;
// Refused before allocating: an index larger than this is not a Patchwave index.
inline constexpr uint32_t kMaxIndexSize = 64u << 20;
// Refused by the index reader: more base faces than any decoder holds (decode.h's limit
// on the finest level, 2^24 faces, bounds the base too); the partition costs no bytes
// for one patch, so the count alone must not decide an allocation.
inline constexpr uint32_t kMaxBaseFaces = 1u << 24;

// StreamRecord::flags: the stream is the encoder's whole stream (its decoder pads the
// final zeros the encoder left out), not a prefix cut by rate control.
inline constexpr uint8_t kStreamComplete = 1;

// The base chunk: a wrapper of kBaseChunkHeaderSize bytes (encoding, 3 reserved zero
// bytes, the bitstream's length) before the base mesh's bitstream.
inline constexpr size_t kBaseChunkHeaderSize = 8;
inline constexpr uint8_t kBaseEncodingDraco = 0;

enum class ChunkKind : uint8_t { kBase = 0, kPatchStream = 1, kSeamStream = 2, kExactMesh = 3 };

// Chunks are stored in a fixed order (base, patch streams, seam streams, the exact tail)
// and back to back after the index: a reader computes kind and offset; the writer takes
// lengths and CRCs.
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
  // A bound on the displacement still missing: how far a vertex of the stream's region
  // still moves from this point to the whole stream (measured by the encoder, rounded
  // up as stored; 0 at the last point). A viewer projects it to decide what is visible.
  float maxError = 0;
};

// A patch stream or a seam stream. The index stores some fields rounded (FORMAT.md):
// boxes outward to 1/255 of the mesh box, cones widened to whole codes, rmsError to a
// 6-bit-mantissa float (non-increasing along the table), the last point at the stream's
// length. What a reader gets is readBundleIndex(writeBundleHeaderAndIndex(x)); values
// read from an index are written back unchanged.
struct StreamRecord {
  uint32_t chunk = 0;     // index into the chunk table: 1 + stream number
  uint8_t cluster = 255;  // 0 smooth, 1 rough, 255 unclassified (always for seams)
  uint8_t filter = 0;     // WaveletFilter (patches; seams use the four-point rule)
  uint8_t normalShift = 0;
  uint8_t flags = 0;
  double step = 0;  // quantisation step, world units
  std::array<float, 3> boxMin{}, boxMax{};
  std::array<float, 3> coneAxis{};  // normal cone: unit axis and cos of its half-angle,
  float coneCos = -1;               // -1 when the stream's surface faces every way
  std::vector<TruncationRecord> truncation;
  std::array<uint32_t, 2> patches{0, 0};  // seams: the two patches, patches[0] < patches[1]
  // The stream's zerotree header (format, bit-planes), kept in the index: the chunk holds
  // the range-coded bit-planes after it, so a chunk's first byte already decodes.
  std::array<uint8_t, 4> streamHeader{};
};

// One step of the encoder's rate-distortion order: stream `stream` (patches first,
// then seams) is fetched up to its first `bytes` bytes.
struct FetchStep {
  uint32_t stream = 0;
  uint32_t bytes = 0;
  bool operator==(const FetchStep& o) const { return stream == o.stream && bytes == o.bytes; }
};

// An index extension section; readers keep (and writers write back) tags they do not know.
struct ExtensionSection {
  uint32_t tag = 0;
  std::vector<uint8_t> bytes;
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
// The connectivity made manifold (cleanMesh, remesh.h):
inline constexpr uint32_t kRepairNonManifoldEdges = 64;  // cut into manifold sheets
inline constexpr uint32_t kRepairSplitVertices = 128;    // split into their fans
inline constexpr uint32_t kRepairOrientationCuts = 256;  // edges cut where faces could not agree

// The exact mesh (FORMAT.md): the input mesh itself through Draco, for what the remesh
// cannot reach. It is either the exact tail, a chunk of its own after every stream, or
// the base chunk itself of an exact-only bundle (0 levels, one patch, an empty stream).
enum class ExactKind : uint8_t { kAbsent = 0, kTail = 1, kBase = 2 };
struct ExactRecord {
  ExactKind kind = ExactKind::kAbsent;
  uint8_t positionBits = 0;          // Draco quantisation of its positions
  uint32_t vertices = 0, faces = 0;  // of the mesh Draco decodes
  float rms = 0;                     // RMS surface distance to the input, world units
};
// Draco position quantisations an exact mesh may have (the base's range too).
inline constexpr int kMinExactBits = 8, kMaxExactBits = 30;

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
  std::vector<uint32_t> patchOfBaseFace;  // baseFaces entries, each < patches.size()
  // Base edges along sharp creases (hierarchy edge numbers of the base, increasing): the
  // decoder predicts along them as the encoder did (Hierarchy::markCreases).
  std::vector<uint32_t> creaseEdges;
  std::vector<StreamRecord> patches;
  std::vector<StreamRecord> seams;
  std::vector<FetchStep> fetchOrder;
  bool hasRemesh = false;  // extension section 'RMSH' present
  RemeshRecord remesh;
  ExactRecord exact;
  std::vector<ExtensionSection> extensions;  // other sections, kept as read

  uint32_t streamCount() const { return uint32_t(patches.size() + seams.size()); }
  // The exact tail's chunk (chunks[1 + streamCount()]), or null when there is none.
  const ChunkRecord* exactTail() const {
    return exact.kind == ExactKind::kTail && chunks.size() == 2 + size_t(streamCount()) ? &chunks.back() : nullptr;
  }
  const StreamRecord& stream(uint32_t s) const { return s < patches.size() ? patches[s] : seams[s - patches.size()]; }
  StreamRecord& stream(uint32_t s) { return s < patches.size() ? patches[s] : seams[s - patches.size()]; }
  // "patch 3" or "seam 0", for messages.
  std::string streamName(uint32_t s) const;
};

// Bytes of each stream (streamCount() entries) that a client spending `budget` stream
// bytes in the index's fetch order gets. `allowed` (optional, one flag a stream) skips
// the steps of other streams. A step that does not fit entirely is taken in part.
std::vector<uint64_t> fetchGrants(const BundleIndex& index, uint64_t budget,
                                  const std::vector<uint8_t>* allowed = nullptr);
// The same for a fetch order over `streams` streams.
std::vector<uint64_t> fetchGrants(const std::vector<FetchStep>& order, uint32_t streams, uint64_t budget,
                                  const std::vector<uint8_t>* allowed = nullptr);
// The rate-distortion order of streams given their (bytes, squared error) points, 0 bytes
// meaning the first point's error: every stream's lower convex hull, all hull segments by
// decreasing error drop per byte (a greedy Lagrangian allocation), consecutive steps of a
// stream merged. The encoder orders its streams so; a reader derives the order of an index
// that stores none from its truncation tables (rmsError squared).
std::vector<FetchStep> fetchOrderOf(const std::vector<std::vector<std::pair<double, double>>>& points);
std::vector<FetchStep> derivedFetchOrder(const BundleIndex& index);

// The value an index stores for a truncation point's rmsError (the nearest of its 6-bit
// mantissa floats, 2^-64 to 2^64, or 0): the encoder orders streams by these, as readers do.
float storedRmsError(double rms);

// The byte points of a doubling truncation table for a chunk of `length` bytes: 0
// (nothing fetched), every power of two from 16 below `length`, then `length` (only 0
// when the chunk is empty). The index stores such a table as its errors
// alone (range-coded); a cut stream's points are the whole stream's before the cut.
std::vector<uint32_t> doublingTruncationBytes(uint64_t length);

// Sets `seam`'s box to patches `a` and `b`'s together: they hold every face along it.
void setUnionBox(const StreamRecord& a, const StreamRecord& b, StreamRecord* seam);
// Sets `seam`'s normal cone to the smallest one holding `a`'s and `b`'s (a little wider).
// The index stores neither box nor cone for a seam whose box is its patches' together and
// whose cone lies in theirs (FORMAT.md, flag bit 7): a reader sets these.
void setUnionCone(const StreamRecord& a, const StreamRecord& b, StreamRecord* seam);

// Bytes of header, index and base chunk: what every decoding spends first.
uint64_t fixedBundleBytes(const BundleIndex& index);

// Header + index bytes for `index`: chunks[0] the base, chunks[1 + s] stream s and, with
// an exact tail, chunks[1 + streamCount()] the tail (their lengths and CRCs; offsets and
// the file size follow from them and are not read).
std::vector<uint8_t> writeBundleHeaderAndIndex(const BundleIndex& index);
// Size of header + index once the first kBundleHeaderSize bytes are known.
StatusOr<size_t> bundleHeaderAndIndexSize(const uint8_t* data, size_t size);
// Parses header and index; checks magic, version, CRCs and that every range lies in the file.
StatusOr<BundleIndex> readBundleIndex(const uint8_t* data, size_t size);

// What a bundle's first bytes tell before the whole index has arrived (a streaming
// client's first range request): the header and index size, the file size and, once the
// index's first 24 bytes are there too, the base chunk's range and CRC, so that the base
// can be fetched (and shown once its own CRC holds) before the rest of the index. The
// header is checked as bundleHeaderAndIndexSize checks it; the base's fields only against
// the file size (the index's CRC needs the whole index), and a base larger than an index
// may be (kMaxIndexSize) is left for the index to confirm. `needed` is how many first
// bytes tell more (0 once everything here is known).
struct BundlePrefix {
  size_t needed = 0;
  size_t headerAndIndexSize = 0;
  uint64_t fileSize = 0;
  bool hasBase = false;
  ChunkRecord base;
};
StatusOr<BundlePrefix> readBundlePrefix(const uint8_t* data, size_t size);

}  // namespace patchwave
