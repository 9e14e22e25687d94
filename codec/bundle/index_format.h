// The bundle index's value codes (FORMAT.md), shared by its writer (index_writer.cpp) and
// its reader (index_reader.cpp): constants, the decoded value of every code, and the
// adaptive models both sides keep in step.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>

#include "coding/range_coder.h"
#include "core/constants.h"
#include "core/message.h"
#include "patchwave/bundle.h"
#include "patchwave/status.h"

namespace patchwave::index_format {

inline constexpr size_t kMeshDescriptionSize = 100;
// Smallest stream record: flags, CRC and a 1-byte length (a seam may imply its box and
// cone; errors are in the range-coded block after the records).
inline constexpr size_t kMinStreamRecordSize = 1 + 4 + 1;

// Stream record flags (FORMAT.md).
inline constexpr uint8_t kClusterMask = 3, kFilterLinear = 4, kComplete = 8, kOwnStep = 16, kOwnNormalShift = 32,
                         kDoublingTable = 64, kUnionBoxAndCone = 128;
inline constexpr uint8_t kUnclassified = 3;

// Box codes: 1/255 of the mesh box per axis; cone half-angle codes: pi/255.
inline constexpr int kBoxSteps = 255;
inline constexpr int kAngleSteps = 255;

// Error codes: 0 is 0, code c >= 1 is (32 + m) 2^(e - 69) with e = (c - 1) >> 5 and
// m = (c - 1) & 31: a float of 6 significant bits from 2^-64 up to about 2^64.
inline constexpr uint32_t kRmsMantissa = 32;
inline constexpr uint32_t kMaxRmsCode = 128 * kRmsMantissa;
inline constexpr int kMaxExpGolombBits = 16;  // codes are at most 4096, changes 2 x 4096

// "bundle index: byte N: " and the pieces of `what` (core/message.h).
Status indexError(size_t at, std::initializer_list<MessagePiece> what);
// Bits of a patch id: ceil(log2(patchCount)), 0 when there is one patch.
uint8_t patchIdBits(uint32_t patchCount);

// ---- the partition: base faces' patch ids as runs, and seam pairs, range-coded ----
// Faces in Draco's order mostly follow a neighbour, and its traversal often comes back to
// the patch it left: per face after the first a change bit (its context: whether the face
// before changed), per change a bit for "back to the patch before" (once there is one),
// else the new id in idBits bypass bits; then the seam pairs in idBits bits each.
// Horse, 946 base faces: 6 patches 160 -> 73 bytes, 11 patches 182 -> 101 bytes (one bit a
// face and each run's id before).
struct PartitionModels {
  BitModel change[2];
  BitModel back;
};

// ---- boxes: codes of the mesh box's 255ths, decoded outward to floats ----
float floatDown(double d);
float floatUp(double d);
float boxLow(double lo, double hi, int code);
float boxHigh(double lo, double hi, int code);

// ---- normal cones: octahedral axis codes, half-angle in codes of pi/255 ----
std::array<double, 3> octahedralAxis(uint8_t u, uint8_t v);
float coneCosOf(uint8_t angle);
struct ConeCodes {
  uint8_t u = 0, v = 0, angle = kAngleSteps;
};
// The cone a reader decodes from a record's codes.
void decodedCone(const ConeCodes& c, std::array<float, 3>* axis, float* cosine);
// Angle between two directions (not necessarily unit), 0 to pi.
double angleBetween(const std::array<float, 3>& a, const std::array<float, 3>& b);
double halfAngle(float cosine);

// ---- truncation errors ----
float rmsOfCode(uint32_t c);
// A point's bound (maxError) is stored as steps of kBoundStep codes (a quarter octave)
// above its rmsError's code, rounded up: the stored bound is never below the one given.
inline constexpr uint32_t kBoundStep = 8;
float boundOfSteps(uint32_t rmsCode, uint32_t steps);

// ---- stream records ----
const ChunkRecord& chunkOf(const BundleIndex& index, uint32_t s);

// ---- stream headers and truncation errors, range-coded after the records ----
// Per stream its zerotree header (the format byte, 1 bit when it repeats the stream
// before's; each component's bit-planes as the change from the stream before's), then
// its first point's error code as the change from the first code of the stream of its
// kind before (they are close: every stream's error with nothing decoded), then each
// further point's decrement, all in adaptive Exp-Golomb codes, errors with one set of
// models per kind (patch, seam). Horse, rule 1 (13 patches, 17 seams): 30 headers and 217
// error codes in 218 bytes; they took 120 bytes in the chunks and 247 in the records before.
// Then the bounds of every point but the last (whose bound is 0), in steps above the
// point's error code: the first as its change from the stream before's first, each
// further one as its change from the point before (both zigzag mapped).
struct ExpGolombModels {
  BitModel unary[24];
};
struct StreamFieldModels {
  BitModel sameFormat;
  ExpGolombModels planes[3];
  ExpGolombModels first[2], drop[2];
  ExpGolombModels boundFirst, boundStep;
};
inline uint32_t zigzag(int64_t d) { return uint32_t(d >= 0 ? 2 * d : -2 * d - 1); }
inline int64_t unzigzag(uint32_t z) { return (z & 1) ? -int64_t(z >> 1) - 1 : int64_t(z >> 1); }

}  // namespace patchwave::index_format
