// Header and index of a bundle, version 5 (FORMAT.md). The index is a client's first
// fetch, so it is packed: varints, chunk ranges implied by their order, boxes and cones in
// a byte or two, seams' boxes and cones implied by their patches', truncation errors
// range-coded. The reader trusts no length: every varint is bounded, every
// count checked against the bytes left before anything is allocated.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>

#include "core/byte_io.h"
#include "core/crc32.h"
#include "patchwave/bundle.h"
#include "coding/range_coder.h"

namespace patchwave {
namespace {

constexpr size_t kMeshDescriptionSize = 100;
// Smallest stream record: flags, CRC and a 1-byte length (a seam may imply its box and
// cone; errors are in the range-coded block after the records).
constexpr size_t kMinStreamRecordSize = 1 + 4 + 1;

// Stream record flags (FORMAT.md).
constexpr uint8_t kClusterMask = 3, kFilterLinear = 4, kComplete = 8, kOwnStep = 16, kOwnNormalShift = 32,
                  kDoublingTable = 64, kUnionBoxAndCone = 128;
constexpr uint8_t kUnclassified = 3;

// Box codes: 1/255 of the mesh box per axis; cone half-angle codes: pi/255.
constexpr int kBoxSteps = 255;
constexpr int kAngleSteps = 255;
constexpr double kPi = 3.14159265358979323846;

// Error codes: 0 is 0, code c >= 1 is (32 + m) 2^(e - 69) with e = (c - 1) >> 5 and
// m = (c - 1) & 31: a float of 6 significant bits from 2^-64 up to about 2^64.
constexpr uint32_t kRmsMantissa = 32;
constexpr uint32_t kMaxRmsCode = 128 * kRmsMantissa;

Status indexError(size_t at, const std::string& what) {
  return FormatError("bundle index: byte " + std::to_string(kBundleHeaderSize + at) + ": " + what);
}

// Bits of a patch id: ceil(log2(patchCount)), 0 when there is one patch.
uint8_t patchIdBits(uint32_t patchCount) {
  uint8_t bits = 0;
  while (bits < 32 && (uint64_t(1) << bits) < patchCount) ++bits;
  return bits;
}

// ---- varints (unsigned LEB128) ----

void putVarint(ByteWriter& w, uint64_t v) {
  while (v >= 0x80) {
    w.put(uint8_t(v | 0x80));
    v >>= 7;
  }
  w.put(uint8_t(v));
}

// Reads a varint of at most `max`; refuses a truncated one, an overlong one (a last byte
// of 0 after the first: every value has one encoding) and one above `max`.
Status getVarint(ByteReader& r, uint64_t max, const std::string& what, uint64_t* out) {
  const size_t at = r.offset();
  uint64_t value = 0;
  for (int shift = 0;; shift += 7) {
    const uint8_t b = r.get<uint8_t>();
    if (r.failed()) return indexError(at, "truncated varint (" + what + ")");
    if (shift == 63 && b > 1) return indexError(at, "varint above 2^64 (" + what + ")");
    value |= uint64_t(b & 0x7f) << shift;
    if (!(b & 0x80)) {
      if (b == 0 && shift > 0) return indexError(at, "overlong varint (" + what + ")");
      break;
    }
  }
  if (value > max) return indexError(at, what + " " + std::to_string(value) + " above " + std::to_string(max));
  *out = value;
  return Status::Ok();
}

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

std::vector<uint8_t> encodePartition(const BundleIndex& index, int bits) {
  RangeEncoder rc;
  PartitionModels m;
  auto put = [&](uint32_t v) {
    for (int k = 0; k < bits; ++k) rc.encodeBypass(int((v >> k) & 1u));
  };
  const std::vector<uint32_t>& ids = index.patchOfBaseFace;
  uint32_t current = ids.empty() ? 0 : ids[0], before = UINT32_MAX;
  int changed = 0;
  if (!ids.empty()) put(current);
  for (size_t f = 1; f < ids.size(); ++f) {
    const int change = ids[f] != current;
    rc.encode(m.change[changed], change);
    changed = change;
    if (!change) continue;
    const int back = ids[f] == before;
    if (before != UINT32_MAX) rc.encode(m.back, back);
    if (!back) put(ids[f]);
    before = current;
    current = ids[f];
  }
  for (const StreamRecord& seam : index.seams) {
    put(seam.patches[0]);
    put(seam.patches[1]);
  }
  rc.finish();
  return rc.takeBytes();
}

// ---- boxes: codes of the mesh box's 255ths, decoded outward to floats ----

float floatDown(double d) {
  float f = float(d);
  if (double(f) > d) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
float floatUp(double d) {
  float f = float(d);
  if (double(f) < d) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}
double boxCoordinate(double lo, double hi, int code) { return lo + (hi - lo) * double(code) / kBoxSteps; }
float boxLow(double lo, double hi, int code) { return floatDown(boxCoordinate(lo, hi, code)); }
float boxHigh(double lo, double hi, int code) { return floatUp(boxCoordinate(lo, hi, code)); }

// Codes of [v0, v1] within the mesh's [lo, hi]: the largest low code and smallest high
// code whose decoded values still contain it (clamped to the mesh box).
std::pair<uint8_t, uint8_t> boxCodes(double lo, double hi, float v0, float v1) {
  if (!(hi > lo)) return {0, 0};
  // Divided, not multiplied by kBoxSteps / (hi - lo): that overflows to infinity for a
  // subnormal extent, and 0 x infinity is no code (found by fuzz_bundle_index).
  auto code = [&](double v, bool up) {
    const double x = (v - lo) / (hi - lo) * kBoxSteps, t = up ? std::ceil(x) : std::floor(x);
    return t >= 0 ? int(std::min(t, double(kBoxSteps))) : 0;  // NaN: 0
  };
  int a = code(v0, false);
  while (a < kBoxSteps && boxLow(lo, hi, a + 1) <= v0) ++a;
  while (a > 0 && boxLow(lo, hi, a) > v0) --a;
  int b = code(v1, true);
  while (b > 0 && boxHigh(lo, hi, b - 1) >= v1) --b;
  while (b < kBoxSteps && boxHigh(lo, hi, b) < v1) ++b;
  return {uint8_t(std::min(a, b)), uint8_t(b)};
}

// ---- normal cones: octahedral axis codes, half-angle in codes of pi/255 ----

std::array<double, 3> octahedralAxis(uint8_t u, uint8_t v) {
  double x = double(u) / 127.5 - 1, y = double(v) / 127.5 - 1;
  const double z = 1 - std::abs(x) - std::abs(y);
  if (z < 0) {
    const double fx = (1 - std::abs(y)) * (x < 0 ? -1 : 1), fy = (1 - std::abs(x)) * (y < 0 ? -1 : 1);
    x = fx;
    y = fy;
  }
  const double n = std::sqrt(x * x + y * y + z * z);
  return {x / n, y / n, z / n};
}

// The codes whose axis is nearest `a` (a unit vector): the four around its projection.
std::pair<uint8_t, uint8_t> octahedralCodes(const std::array<double, 3>& a) {
  const double s = std::abs(a[0]) + std::abs(a[1]) + std::abs(a[2]);
  double x = a[0] / s, y = a[1] / s;
  if (a[2] < 0) {
    const double fx = (1 - std::abs(y)) * (x < 0 ? -1 : 1), fy = (1 - std::abs(x)) * (y < 0 ? -1 : 1);
    x = fx;
    y = fy;
  }
  const double cu = std::clamp((x + 1) * 127.5, 0.0, 255.0), cv = std::clamp((y + 1) * 127.5, 0.0, 255.0);
  std::pair<uint8_t, uint8_t> best{0, 0};
  double bestDot = -2;
  for (const double u : {std::floor(cu), std::ceil(cu)})
    for (const double v : {std::floor(cv), std::ceil(cv)}) {
      const auto d = octahedralAxis(uint8_t(u), uint8_t(v));
      const double dot = d[0] * a[0] + d[1] * a[1] + d[2] * a[2];
      if (dot > bestDot) {
        bestDot = dot;
        best = {uint8_t(u), uint8_t(v)};
      }
    }
  return best;
}

float coneCosOf(uint8_t angle) {
  if (angle >= kAngleSteps) return -1;
  return floatDown(std::cos(double(angle) * kPi / kAngleSteps));
}

struct ConeCodes {
  uint8_t u = 0, v = 0, angle = kAngleSteps;
};

// The stored cone holds every direction the given one does: the half-angle grows by the
// angle between the axis and its code's, then is rounded up to a whole code (less a
// slack of 1/100 of a code, 1.2e-4 rad, so that a cone read back, its cosine rounded to
// a float, is written back unchanged; the encoder's cones are wider than that).
ConeCodes coneCodes(const std::array<float, 3>& axis, float cosine) {
  ConeCodes c;
  const double n = std::sqrt(double(axis[0]) * axis[0] + double(axis[1]) * axis[1] + double(axis[2]) * axis[2]);
  if (!(n > 0) || !std::isfinite(n) || !(cosine > -1)) {
    std::tie(c.u, c.v) = octahedralCodes({0, 0, 1});
    return c;
  }
  const std::array<double, 3> a{axis[0] / n, axis[1] / n, axis[2] / n};
  std::tie(c.u, c.v) = octahedralCodes(a);
  const auto d = octahedralAxis(c.u, c.v);
  const double offAxis = std::acos(std::clamp(a[0] * d[0] + a[1] * d[1] + a[2] * d[2], -1.0, 1.0));
  const double need = std::acos(std::clamp(double(cosine), -1.0, 1.0)) + offAxis;
  const double code = std::ceil(need * kAngleSteps / kPi - 1e-2);
  c.angle = uint8_t(std::clamp(code, 0.0, double(kAngleSteps)));
  return c;
}

// ---- truncation errors ----

float rmsOfCode(uint32_t c) {
  if (c == 0) return 0;
  const uint32_t e = (c - 1) / kRmsMantissa, m = (c - 1) % kRmsMantissa;
  return std::ldexp(float(kRmsMantissa + m), int(e) - 69);
}

uint32_t rmsCodeOf(double v) {
  if (!(v > 0)) return 0;  // also NaN
  if (v < std::ldexp(1.0, -65)) return 0;
  if (v >= double(rmsOfCode(kMaxRmsCode))) return kMaxRmsCode;
  int x = 0;
  const double f = std::frexp(v, &x);  // v = f 2^x, f in [0.5, 1)
  int e = x - 1 + 64;
  int m = int(std::lround((2 * f - 1) * kRmsMantissa));
  if (m == int(kRmsMantissa)) {
    m = 0;
    ++e;
  }
  if (e < 0) return 1;
  return std::min<uint32_t>(kMaxRmsCode, uint32_t(e) * kRmsMantissa + uint32_t(m) + 1);
}

// ---- stream records ----

const ChunkRecord& chunkOf(const BundleIndex& index, uint32_t s) {
  static const ChunkRecord none{};
  return 1 + s < index.chunks.size() ? index.chunks[1 + s] : none;
}

// A stream's box as codes: low x, y, z, then high x, y, z.
std::array<uint8_t, 6> boxCodesOf(const BundleIndex& index, const StreamRecord& p) {
  std::array<uint8_t, 6> c{};
  for (int a = 0; a < 3; ++a)
    std::tie(c[a], c[3 + a]) = boxCodes(index.boxMin[a], index.boxMax[a], p.boxMin[a], p.boxMax[a]);
  return c;
}

// The cone a reader decodes from a record's codes.
void decodedCone(const ConeCodes& c, std::array<float, 3>* axis, float* cosine) {
  const auto a = octahedralAxis(c.u, c.v);
  for (int k = 0; k < 3; ++k) (*axis)[k] = float(a[k]);
  *cosine = coneCosOf(c.angle);
}

// Angle between two directions (not necessarily unit), 0 to pi.
double angleBetween(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  const double na = std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2]),
               nb = std::sqrt(double(b[0]) * b[0] + double(b[1]) * b[1] + double(b[2]) * b[2]);
  if (!(na > 0) || !(nb > 0)) return kPi;
  const double d = (double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2]) / (na * nb);
  return std::acos(std::clamp(d, -1.0, 1.0));
}
double halfAngle(float cosine) { return std::acos(std::clamp(double(cosine), -1.0, 1.0)); }

// True if the cone (axis, cosine) lies in `outer` (up to 1e-5 rad: a union cone read back
// and tested against itself).
bool coneWithin(const std::array<float, 3>& axis, float cosine, const StreamRecord& outer) {
  if (outer.coneCos <= -1) return true;
  if (cosine <= -1) return false;
  return angleBetween(axis, outer.coneAxis) + halfAngle(cosine) <= halfAngle(outer.coneCos) + 1e-5;
}

void putStream(ByteWriter& w, const BundleIndex& index, uint32_t s, double step, uint8_t normalShift) {
  const StreamRecord& p = index.stream(s);
  const std::array<uint8_t, 6> box = boxCodesOf(index, p);
  const ConeCodes cone = coneCodes(p.coneAxis, p.coneCos);
  // A seam whose box is its two patches' together, and whose cone lies in theirs
  // together (as the reader decodes them), stores neither.
  bool unionBoxAndCone = s >= index.patches.size() && p.patches[0] < index.patches.size() &&
                         p.patches[1] < index.patches.size();
  if (unionBoxAndCone) {
    const StreamRecord &pa = index.patches[p.patches[0]], &pb = index.patches[p.patches[1]];
    const std::array<uint8_t, 6> ca = boxCodesOf(index, pa), cb = boxCodesOf(index, pb);
    for (int k = 0; k < 3; ++k)
      unionBoxAndCone = unionBoxAndCone && box[k] == std::min(ca[k], cb[k]) && box[3 + k] == std::max(ca[3 + k], cb[3 + k]);
    // The patches' cones as a reader decodes them (only the cone fields are set).
    StreamRecord a, b, both;
    decodedCone(coneCodes(pa.coneAxis, pa.coneCos), &a.coneAxis, &a.coneCos);
    decodedCone(coneCodes(pb.coneAxis, pb.coneCos), &b.coneAxis, &b.coneCos);
    setUnionCone(a, b, &both);
    unionBoxAndCone = unionBoxAndCone && coneWithin(p.coneAxis, p.coneCos, both);
  }
  const ChunkRecord& chunk = chunkOf(index, s);
  const bool ownStep = p.step != step, ownShift = p.normalShift != normalShift;
  const std::vector<uint32_t> doubling = doublingTruncationBytes(chunk.length);
  bool implied = p.truncation.size() == doubling.size();
  for (size_t i = 0; implied && i < doubling.size(); ++i) implied = p.truncation[i].bytes == doubling[i];
  w.put(uint8_t((p.cluster > 1 ? kUnclassified : p.cluster) | (p.filter ? kFilterLinear : 0) |
                ((p.flags & kStreamComplete) ? kComplete : 0) | (ownStep ? kOwnStep : 0) |
                (ownShift ? kOwnNormalShift : 0) | (implied ? kDoublingTable : 0) |
                (unionBoxAndCone ? kUnionBoxAndCone : 0)));
  w.put(chunk.crc32);
  putVarint(w, chunk.length);
  if (ownStep) w.put(p.step);
  if (ownShift) w.put(p.normalShift);
  if (!unionBoxAndCone) {
    w.putBytes(box.data(), 6);
    w.put(cone.u);
    w.put(cone.v);
    w.put(cone.angle);
  }
  // Points: unless implied (a doubling table), their count and all but the last as byte
  // increments (the last is at the stream's length). Their errors follow all records.
  const size_t n = std::max<size_t>(1, p.truncation.size());
  if (!implied) putVarint(w, n);
  uint64_t previous = 0;
  for (size_t i = 0; i + 1 < n && !implied; ++i) {
    // Written as given: a table out of order or past its stream is the reader's to refuse.
    const uint64_t bytes = std::max<uint64_t>(p.truncation[i].bytes, previous);
    putVarint(w, bytes - previous);
    previous = bytes;
  }
}

// ---- stream headers and truncation errors, range-coded after the records ----
// Per stream its zerotree header (the format byte, 1 bit when it repeats the stream
// before's; each component's bit-planes as the change from the stream before's), then
// its first point's error code as the change from the first code of the stream of its
// kind before (they are close: every stream's error with nothing decoded), then each
// further point's decrement, all in adaptive Exp-Golomb codes, errors with one set of
// models per kind (patch, seam). Horse, rule 1 (13 patches, 17 seams): 30 headers and 217
// error codes in 218 bytes; they took 120 bytes in the chunks and 247 in the records before.
struct ExpGolombModels {
  BitModel unary[24];
};
struct StreamFieldModels {
  BitModel sameFormat;
  ExpGolombModels planes[3];
  ExpGolombModels first[2], drop[2];
};
constexpr int kMaxExpGolombBits = 16;  // codes are at most 4096, changes 2 x 4096

void putExpGolomb(RangeEncoder& rc, ExpGolombModels& m, uint32_t v) {
  const uint64_t x = uint64_t(v) + 1;
  int n = 0;
  while ((x >> (n + 1)) != 0) ++n;
  for (int j = 0; j < n; ++j) rc.encode(m.unary[std::min(j, 23)], 1);
  rc.encode(m.unary[std::min(n, 23)], 0);
  for (int j = n - 1; j >= 0; --j) rc.encodeBypass(int((x >> j) & 1));
}

// Refuses (returns false on) a code longer than kMaxExpGolombBits.
bool getExpGolomb(RangeDecoder& rd, ExpGolombModels& m, uint32_t* v) {
  int n = 0;
  while (rd.ready() && rd.decode(m.unary[std::min(n, 23)])) {
    if (++n > kMaxExpGolombBits) return false;
  }
  uint64_t x = 1;
  for (int j = 0; j < n; ++j) x = (x << 1) | uint64_t(rd.ready() ? rd.decodeBypass() : 0);
  *v = uint32_t(x - 1);
  return true;
}

uint32_t zigzag(int64_t d) { return uint32_t(d >= 0 ? 2 * d : -2 * d - 1); }
int64_t unzigzag(uint32_t z) { return (z & 1) ? -int64_t(z >> 1) - 1 : int64_t(z >> 1); }

std::vector<uint8_t> encodeStreamFields(const BundleIndex& index) {
  RangeEncoder rc;
  StreamFieldModels m;
  int64_t first[2] = {0, 0};
  std::array<uint8_t, 4> header{};  // the stream before's
  for (uint32_t s = 0; s < index.streamCount(); ++s) {
    const StreamRecord& p = index.stream(s);
    const int kind = s >= index.patches.size();
    const int sameFormat = s > 0 && p.streamHeader[0] == header[0];
    if (s > 0) rc.encode(m.sameFormat, sameFormat);
    for (int k = 0; k < 8 && !sameFormat; ++k) rc.encodeBypass((p.streamHeader[0] >> k) & 1);
    for (int c = 0; c < 3; ++c)
      putExpGolomb(rc, m.planes[c], zigzag(int64_t(p.streamHeader[1 + c]) - int64_t(header[1 + c])));
    header = p.streamHeader;
    const size_t n = std::max<size_t>(1, p.truncation.size());
    uint32_t code = p.truncation.empty() ? 0 : rmsCodeOf(p.truncation[0].rmsError);
    putExpGolomb(rc, m.first[kind], zigzag(int64_t(code) - first[kind]));
    first[kind] = code;
    for (size_t i = 1; i < n; ++i) {
      const uint32_t next = std::min(code, rmsCodeOf(p.truncation[i].rmsError));
      putExpGolomb(rc, m.drop[kind], code - next);
      code = next;
    }
  }
  rc.finish();
  return rc.takeBytes();
}

Status getStream(ByteReader& r, BundleIndex* index, uint32_t s, double step, uint8_t normalShift,
                 uint64_t* chunkEnd) {
  StreamRecord& p = index->stream(s);
  ChunkRecord& chunk = index->chunks[1 + s];
  const std::string what = index->streamName(s);
  const size_t at = r.offset();
  const uint8_t flags = r.get<uint8_t>();
  chunk.kind = s < index->patches.size() ? ChunkKind::kPatchStream : ChunkKind::kSeamStream;
  chunk.crc32 = r.get<uint32_t>();
  if (r.failed()) return indexError(at, "truncated " + what + " record");
  const bool seam = s >= index->patches.size();
  if ((flags & kUnionBoxAndCone) && !seam) return indexError(at, what + ": unknown flags " + std::to_string(flags));
  if ((flags & kClusterMask) == 2) return indexError(at, what + ": cluster code 2");
  p.chunk = 1 + s;
  p.cluster = (flags & kClusterMask) == kUnclassified ? 255 : flags & kClusterMask;
  p.filter = (flags & kFilterLinear) ? 1 : 0;
  p.flags = (flags & kComplete) ? kStreamComplete : 0;
  uint64_t length = 0;
  PW_RETURN_IF_ERROR(getVarint(r, std::min<uint64_t>(index->fileSize - *chunkEnd, UINT32_MAX),
                               what + " stream length past the file", &length));
  chunk.offset = *chunkEnd;
  chunk.length = length;
  *chunkEnd += length;
  p.step = step;
  p.normalShift = normalShift;
  if (flags & kOwnStep) {
    p.step = r.get<double>();
    if (!r.failed() && (!(p.step > 0) || !std::isfinite(p.step)))
      return indexError(r.offset() - 8, what + ": quantisation step is not positive");
  }
  if (flags & kOwnNormalShift) {
    p.normalShift = r.get<uint8_t>();
    if (!r.failed() && p.normalShift > 16)
      return indexError(r.offset() - 1, what + ": normal shift " + std::to_string(p.normalShift));
  }
  const size_t boxAt = r.offset();
  if (flags & kUnionBoxAndCone) {
    // The seam's two patches' (read before it; the partition checked their ids).
    setUnionBox(index->patches[p.patches[0]], index->patches[p.patches[1]], &p);
    setUnionCone(index->patches[p.patches[0]], index->patches[p.patches[1]], &p);
  } else {
    const uint8_t* box = r.take(6);
    const uint8_t* cone = r.take(3);
    if (r.failed()) return indexError(at, "truncated " + what + " record");
    for (int a = 0; a < 3; ++a) {
      if (box[a] > box[3 + a])
        return indexError(boxAt + a, what + ": box codes " + std::to_string(box[a]) + " > " + std::to_string(box[3 + a]));
      p.boxMin[a] = boxLow(index->boxMin[a], index->boxMax[a], box[a]);
      p.boxMax[a] = boxHigh(index->boxMin[a], index->boxMax[a], box[3 + a]);
    }
    decodedCone({cone[0], cone[1], cone[2]}, &p.coneAxis, &p.coneCos);
  }

  uint64_t points = 0;
  if (flags & kDoublingTable) {
    const std::vector<uint32_t> doubling = doublingTruncationBytes(length);
    points = doubling.size();
    p.truncation.assign(size_t(points), {});
    for (size_t i = 0; i < doubling.size(); ++i) p.truncation[i].bytes = doubling[i];
  } else {
    PW_RETURN_IF_ERROR(getVarint(r, UINT32_MAX, what + " truncation points", &points));
    // Each point but the last costs at least one byte (its increment) besides the count.
    if (points == 0 || points - 1 > r.remaining())
      return indexError(r.offset() - 1, what + ": " + std::to_string(points) + " truncation points");
    p.truncation.assign(size_t(points), {});
    uint64_t bytes = 0;
    for (size_t i = 0; i + 1 < points; ++i) {
      const size_t pointAt = r.offset();
      uint64_t increment = 0;
      PW_RETURN_IF_ERROR(getVarint(r, uint64_t(kMaxIndexSize) << 8, what + " truncation point bytes", &increment));
      // Strictly increasing, and before the last point (the stream's length).
      if ((i > 0 && increment == 0) || increment >= length - bytes)
        return indexError(pointAt, what + ": truncation point at " + std::to_string(bytes + increment) +
                                       " bytes is out of order or past its stream of " + std::to_string(length));
      bytes += increment;
      p.truncation[i].bytes = uint32_t(bytes);
    }
    p.truncation.back().bytes = uint32_t(length);
  }
  return Status::Ok();
}

// Every stream's header and its table's errors (the points are read): the range-coded
// block after the records.
Status getStreamFields(ByteReader& r, BundleIndex* index) {
  uint64_t size = 0;
  PW_RETURN_IF_ERROR(getVarint(r, UINT32_MAX, "stream fields length", &size));
  const size_t at = r.offset();
  if (size > r.remaining())
    return indexError(at, "stream fields of " + std::to_string(size) + " bytes, " + std::to_string(r.remaining()) +
                              " left in the index");
  RangeDecoder rd;
  rd.setInput(r.take(size_t(size)), size_t(size));
  rd.finish();  // past its bytes it reads zeros
  StreamFieldModels m;
  int64_t first[2] = {0, 0};
  std::array<uint8_t, 4> header{};
  for (uint32_t s = 0; s < index->streamCount(); ++s) {
    const bool seam = s >= index->patches.size();
    StreamRecord& p = index->stream(s);
    const std::string what = index->streamName(s);
    auto bad = [&](const std::string& why) { return indexError(at, "stream fields: " + what + ": " + why); };
    if (!(s > 0 && rd.ready() && rd.decode(m.sameFormat))) {
      header[0] = 0;
      for (int k = 0; k < 8; ++k) header[0] |= uint8_t((rd.ready() ? rd.decodeBypass() : 0) << k);
    }
    for (int c = 0; c < 3; ++c) {
      uint32_t change = 0;
      if (!getExpGolomb(rd, m.planes[c], &change)) return bad("corrupt code");
      const int64_t planes = int64_t(header[1 + c]) + unzigzag(change);
      if (planes < 0 || planes > 255) return bad("bit-planes " + std::to_string(planes) + " outside 0..255");
      header[1 + c] = uint8_t(planes);
    }
    p.streamHeader = header;
    uint32_t change = 0;
    if (!getExpGolomb(rd, m.first[seam], &change)) return bad("corrupt code");
    const int64_t code0 = first[seam] + unzigzag(change);
    if (code0 < 0 || code0 > int64_t(kMaxRmsCode))
      return bad("error code " + std::to_string(code0) + " outside 0.." + std::to_string(kMaxRmsCode));
    first[seam] = code0;
    uint32_t code = uint32_t(code0);
    p.truncation[0].rmsError = rmsOfCode(code);
    for (size_t i = 1; i < p.truncation.size(); ++i) {
      uint32_t drop = 0;
      if (!getExpGolomb(rd, m.drop[seam], &drop)) return bad("corrupt code");
      if (drop > code) return bad("error decrement " + std::to_string(drop) + " above the code " + std::to_string(code));
      code -= drop;
      p.truncation[i].rmsError = rmsOfCode(code);
    }
  }
  if (rd.corrupt()) return indexError(at, "stream fields: corrupt range code");
  return Status::Ok();
}

// The stored form of a table (what a reader will see), for comparing fetch orders.
BundleIndex storedTables(const BundleIndex& index) {
  BundleIndex out = index;
  for (uint32_t s = 0; s < out.streamCount(); ++s) {
    StreamRecord& p = out.stream(s);
    const uint64_t length = chunkOf(index, s).length;
    if (p.truncation.empty()) p.truncation.push_back({0, 0});
    uint32_t code = rmsCodeOf(p.truncation[0].rmsError), previous = 0;
    for (size_t i = 0; i < p.truncation.size(); ++i) {
      TruncationRecord& t = p.truncation[i];
      code = std::min(code, rmsCodeOf(t.rmsError));
      t.rmsError = rmsOfCode(code);
      t.bytes = i + 1 == p.truncation.size() ? uint32_t(length) : std::clamp<uint32_t>(t.bytes, previous, uint32_t(length));
      previous = t.bytes;
    }
  }
  return out;
}

}  // namespace

float storedRmsError(double rms) { return rmsOfCode(rmsCodeOf(rms)); }

void setUnionBox(const StreamRecord& a, const StreamRecord& b, StreamRecord* seam) {
  for (int k = 0; k < 3; ++k) {
    seam->boxMin[k] = std::min(a.boxMin[k], b.boxMin[k]);
    seam->boxMax[k] = std::max(a.boxMax[k], b.boxMax[k]);
  }
}

void setUnionCone(const StreamRecord& a, const StreamRecord& b, StreamRecord* seam) {
  // The smallest cone holding both: from a's far side to b's, widened by 2e-5 rad so that
  // rounding to floats keeps it holding them.
  const double ta = halfAngle(a.coneCos), tb = halfAngle(b.coneCos), phi = angleBetween(a.coneAxis, b.coneAxis);
  const StreamRecord* wide = ta >= tb ? &a : &b;
  double angle = 0;
  std::array<double, 3> axis{};
  if (a.coneCos <= -1 || b.coneCos <= -1 || phi >= kPi) {
    angle = kPi;
  } else if (phi + std::min(ta, tb) <= std::max(ta, tb)) {
    angle = std::max(ta, tb);  // one holds the other
    for (int k = 0; k < 3; ++k) axis[k] = wide->coneAxis[k];
  } else {
    angle = (phi + ta + tb) / 2;
    // a's axis turned towards b's by angle - ta, in their plane.
    std::array<double, 3> u{}, v{};
    double nu = 0, nv = 0;
    for (int k = 0; k < 3; ++k) {
      u[k] = a.coneAxis[k];
      nu += u[k] * u[k];
    }
    nu = std::sqrt(nu);
    for (double& x : u) x /= nu;
    double d = 0;
    for (int k = 0; k < 3; ++k) d += u[k] * b.coneAxis[k];
    for (int k = 0; k < 3; ++k) {
      v[k] = b.coneAxis[k] - d * u[k];
      nv += v[k] * v[k];
    }
    nv = std::sqrt(nv);
    const double t = angle - ta;
    for (int k = 0; k < 3; ++k) axis[k] = nv > 0 ? u[k] * std::cos(t) + v[k] / nv * std::sin(t) : u[k];
  }
  angle += 2e-5;
  if (angle >= kPi) {
    seam->coneAxis = {0, 0, 1};
    seam->coneCos = -1;
    return;
  }
  for (int k = 0; k < 3; ++k) seam->coneAxis[k] = float(axis[k]);
  seam->coneCos = floatDown(std::cos(angle));
}

std::vector<uint32_t> doublingTruncationBytes(uint64_t length) {
  const uint32_t end = uint32_t(std::min<uint64_t>(length, UINT32_MAX));
  std::vector<uint32_t> out{0};
  for (uint64_t b = 16; b < end; b *= 2) out.push_back(uint32_t(b));
  if (end > 0) out.push_back(end);
  return out;
}

std::vector<uint8_t> writeBundleHeaderAndIndex(const BundleIndex& index) {
  ByteWriter w;
  // The bundle's step and normal shift: stream 0's; a stream that differs carries its own.
  const double step = index.streamCount() ? index.stream(0).step : 1.0;
  const uint8_t normalShift = index.streamCount() ? index.stream(0).normalShift : 0;
  const ChunkRecord base = index.chunks.empty() ? ChunkRecord{} : index.chunks[0];
  // Mesh description (fixed size: a client finds the base chunk's length and CRC at
  // index bytes 16..23 before it has the rest).
  w.put(index.inputVertices);
  w.put(index.inputFaces);
  w.put(index.baseVertices);
  w.put(index.baseFaces);
  w.put(uint32_t(base.length));
  w.put(base.crc32);
  w.put(index.levels);
  w.put(normalShift);
  w.putZeros(2);
  w.put(step);
  for (const double x : index.boxMin) w.put(x);
  for (const double x : index.boxMax) w.put(x);
  w.put(index.remeshRms);
  w.put(index.remeshHausdorff);
  // Partition: counts, then (more than one patch) the range-coded ids and seam pairs.
  const uint32_t P = uint32_t(index.patches.size()), S = uint32_t(index.seams.size());
  putVarint(w, P);
  putVarint(w, S);
  const int bits = patchIdBits(P);
  if (bits > 0) {
    const std::vector<uint8_t> partition = encodePartition(index, bits);
    putVarint(w, partition.size());
    w.putBytes(partition.data(), partition.size());
  }
  // Streams, patches first: each its chunk's CRC and length, then its record.
  for (uint32_t s = 0; s < index.streamCount(); ++s) putStream(w, index, s, step, normalShift);
  const std::vector<uint8_t> fields = encodeStreamFields(index);
  putVarint(w, fields.size());
  w.putBytes(fields.data(), fields.size());
  // Steps only when they are not the order a reader derives from the tables anyway.
  const bool derived = index.fetchOrder.empty() || index.fetchOrder == derivedFetchOrder(storedTables(index));
  putVarint(w, derived ? 0 : index.fetchOrder.size());
  for (const FetchStep& f : derived ? std::vector<FetchStep>{} : index.fetchOrder) {
    putVarint(w, f.stream);
    putVarint(w, f.bytes);
  }
  // Extension sections: readers skip (and keep) tags they do not know.
  uint32_t others = 0;
  for (const ExtensionSection& x : index.extensions) others += x.tag != kRemeshSectionTag;
  putVarint(w, uint32_t(index.hasRemesh ? 1 : 0) + others);
  if (index.hasRemesh) {
    const RemeshRecord& m = index.remesh;
    w.put(kRemeshSectionTag);
    putVarint(w, kRemeshSectionSize);
    w.put(m.psnr);
    w.put(m.inputDiagonal);
    w.put(m.normalShare);
    w.put(m.minAngleDegrees);
    w.put(m.flippedFaces);
    w.put(m.repairs);
    w.put(m.targetVertices);
    w.put(m.reserved);
  }
  for (const ExtensionSection& x : index.extensions) {
    if (x.tag == kRemeshSectionTag) continue;  // written from index.remesh
    w.put(x.tag);
    putVarint(w, x.bytes.size());
    w.putBytes(x.bytes.data(), x.bytes.size());
  }

  std::vector<uint8_t>& body = w.bytes();
  uint64_t fileSize = kBundleHeaderSize + body.size() + base.length;
  for (uint32_t s = 0; s < index.streamCount(); ++s) fileSize += chunkOf(index, s).length;
  ByteWriter h;
  h.putBytes(kBundleMagic, 4);
  h.put(index.versionMajor);
  h.put(index.versionMinor);
  h.put(index.flags);
  h.put(uint32_t(body.size()));
  h.put(crc32(body.data(), body.size()));
  h.put(fileSize);
  h.put(crc32(h.bytes().data(), h.size()));
  std::vector<uint8_t> out = std::move(h.bytes());
  out.insert(out.end(), body.begin(), body.end());
  return out;
}

StatusOr<size_t> bundleHeaderAndIndexSize(const uint8_t* data, size_t size) {
  if (size < kBundleHeaderSize)
    return FormatError("bundle header: " + std::to_string(size) + " bytes, needs " +
                       std::to_string(kBundleHeaderSize));
  if (!std::equal(kBundleMagic, kBundleMagic + 4, data)) return FormatError("not a Patchwave bundle (bad magic)");
  ByteReader r(data, kBundleHeaderSize);
  r.skip(4);
  const uint16_t major = r.get<uint16_t>();
  r.get<uint16_t>();
  r.get<uint32_t>();
  const uint32_t indexSize = r.get<uint32_t>();
  r.get<uint32_t>();
  r.get<uint64_t>();
  const uint32_t headerCrc = r.get<uint32_t>();
  if (crc32(data, kBundleHeaderSize - 4) != headerCrc) return FormatError("bundle header: CRC mismatch");
  if (major != kBundleVersionMajor)
    return Unsupported("bundle version " + std::to_string(major) + ".x: this decoder reads version " +
                       std::to_string(kBundleVersionMajor) + " only" +
                       (major < kBundleVersionMajor ? " (re-encode the mesh with this Patchwave)" : ""));
  if (indexSize > kMaxIndexSize) return FormatError("bundle header: index of " + std::to_string(indexSize) + " bytes");
  return kBundleHeaderSize + size_t(indexSize);
}

StatusOr<BundlePrefix> readBundlePrefix(const uint8_t* data, size_t size) {
  BundlePrefix prefix;
  if (size < kBundleHeaderSize) {
    prefix.needed = kBundleHeaderSize;
    return prefix;
  }
  auto total = bundleHeaderAndIndexSize(data, size);
  if (!total.ok()) return total.status();
  prefix.headerAndIndexSize = *total;
  ByteReader h(data, kBundleHeaderSize);
  h.skip(20);
  prefix.fileSize = h.get<uint64_t>();
  // The mesh description's base chunk length and CRC (index bytes 16..23).
  constexpr size_t kBaseFieldsEnd = kBundleHeaderSize + 24;
  if (size < kBaseFieldsEnd) {
    prefix.needed = kBaseFieldsEnd;
    return prefix;
  }
  ByteReader r(data + kBaseFieldsEnd - 8, 8);
  const uint32_t length = r.get<uint32_t>();
  const uint32_t crc = r.get<uint32_t>();
  prefix.hasBase = length >= kBaseChunkHeaderSize && length <= kMaxIndexSize && *total <= prefix.fileSize &&
                   length <= prefix.fileSize - *total;
  if (prefix.hasBase) prefix.base = {ChunkKind::kBase, crc, *total, length};
  return prefix;
}

StatusOr<BundleIndex> readBundleIndex(const uint8_t* data, size_t size) {
  auto total = bundleHeaderAndIndexSize(data, size);
  if (!total.ok()) return total.status();
  if (size < *total)
    return FormatError("bundle index: " + std::to_string(size) + " bytes given, header and index need " +
                       std::to_string(*total));
  BundleIndex index;
  {
    ByteReader h(data, kBundleHeaderSize);
    h.skip(4);
    index.versionMajor = h.get<uint16_t>();
    index.versionMinor = h.get<uint16_t>();
    index.flags = h.get<uint32_t>();
    h.get<uint32_t>();
    const uint32_t indexCrc = h.get<uint32_t>();
    index.fileSize = h.get<uint64_t>();
    if (crc32(data + kBundleHeaderSize, *total - kBundleHeaderSize) != indexCrc)
      return FormatError("bundle index: CRC mismatch");
  }
  ByteReader r(data + kBundleHeaderSize, *total - kBundleHeaderSize);
  if (r.remaining() < kMeshDescriptionSize) return indexError(0, "truncated mesh description");
  index.inputVertices = r.get<uint32_t>();
  index.inputFaces = r.get<uint32_t>();
  index.baseVertices = r.get<uint32_t>();
  index.baseFaces = r.get<uint32_t>();
  const uint32_t baseLength = r.get<uint32_t>();
  const uint32_t baseCrc = r.get<uint32_t>();
  index.levels = r.get<uint8_t>();
  const uint8_t normalShift = r.get<uint8_t>();
  const uint16_t reserved = r.get<uint16_t>();
  const double step = r.get<double>();
  for (double& x : index.boxMin) x = r.get<double>();
  for (double& x : index.boxMax) x = r.get<double>();
  index.remeshRms = r.get<double>();
  index.remeshHausdorff = r.get<double>();
  if (index.levels > 12) return indexError(24, std::to_string(index.levels) + " levels (at most 12)");
  if (normalShift > 16) return indexError(25, "normal shift " + std::to_string(normalShift));
  if (reserved != 0) return indexError(26, "reserved bytes are not 0");
  if (!(step > 0) || !std::isfinite(step)) return indexError(28, "quantisation step is not positive");
  if (index.baseFaces == 0 || index.baseVertices < 3) return indexError(8, "empty base mesh");
  if (index.baseFaces > kMaxBaseFaces)
    return indexError(12, std::to_string(index.baseFaces) + " base faces (at most " + std::to_string(kMaxBaseFaces) + ")");
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(index.boxMin[a]) || !std::isfinite(index.boxMax[a]) || !(index.boxMin[a] <= index.boxMax[a]) ||
        !std::isfinite(index.boxMax[a] - index.boxMin[a]))
      return indexError(36, "the mesh bounding box is not a box");
  // Chunks follow the index back to back: base, patch streams, seam streams.
  uint64_t chunkEnd = *total;
  if (chunkEnd > index.fileSize || baseLength > index.fileSize - chunkEnd)
    return indexError(16, "base chunk of " + std::to_string(baseLength) + " bytes past the file of " +
                              std::to_string(index.fileSize) + " bytes");
  index.chunks.push_back({ChunkKind::kBase, baseCrc, chunkEnd, baseLength});
  chunkEnd += baseLength;

  uint64_t P = 0, S = 0;
  PW_RETURN_IF_ERROR(getVarint(r, r.remaining() / kMinStreamRecordSize, "patch count", &P));
  PW_RETURN_IF_ERROR(getVarint(r, r.remaining() / kMinStreamRecordSize, "seam count", &S));
  if (P == 0) return indexError(r.offset() - 1, "0 patches");
  // Counts are checked against the bytes present before anything is allocated: the
  // records, and the base faces against the base chunk (Draco spends more than a bit on
  // 64 faces; a coded partition may spend less).
  if ((P + S) * kMinStreamRecordSize > r.remaining())
    return indexError(r.offset(), std::to_string(P) + " patches and " + std::to_string(S) +
                                      " seams do not fit in the index");
  if (index.baseFaces > 64 * uint64_t(baseLength) + 64)
    return indexError(12, std::to_string(index.baseFaces) + " base faces in a base chunk of " +
                              std::to_string(baseLength) + " bytes");
  const int bits = patchIdBits(uint32_t(P));
  if (P == 1 && S > 0) return indexError(r.offset() - 1, "one patch with " + std::to_string(S) + " seams");
  index.patchOfBaseFace.assign(index.baseFaces, 0);
  index.patches.resize(size_t(P));
  index.seams.resize(size_t(S));
  if (bits > 0) {
    uint64_t size = 0;
    PW_RETURN_IF_ERROR(getVarint(r, r.remaining() - (P + S) * kMinStreamRecordSize, "partition length", &size));
    const size_t idsAt = r.offset();
    if (size > r.remaining()) return indexError(idsAt, "partition of " + std::to_string(size) + " bytes past the index");
    RangeDecoder rd;
    rd.setInput(r.take(size_t(size)), size_t(size));
    rd.finish();  // past its bytes it reads zeros: ids out of range, or a corrupt code
    PartitionModels m;
    auto get = [&] {
      uint32_t v = 0;
      for (int k = 0; k < bits; ++k)
        if (rd.ready()) v |= uint32_t(rd.decodeBypass()) << k;
      return v;
    };
    auto bitOf = [&](BitModel& model) { return rd.ready() ? rd.decode(model) : 0; };
    auto idError = [&](const std::string& what) { return indexError(idsAt, "partition: " + what); };
    uint32_t current = get(), before = UINT32_MAX;
    int changed = 0;
    if (current >= P) return idError("base face 0 names patch " + std::to_string(current) + " of " + std::to_string(P));
    index.patchOfBaseFace[0] = current;
    for (size_t f = 1; f < index.patchOfBaseFace.size(); ++f) {
      changed = bitOf(m.change[changed]);
      if (changed) {
        const bool back = before != UINT32_MAX && bitOf(m.back);
        const uint32_t p = back ? before : get();
        if (p >= P)
          return idError("base face " + std::to_string(f) + " names patch " + std::to_string(p) + " of " + std::to_string(P));
        if (p == current)
          return idError("base face " + std::to_string(f) + ": a patch change to the same patch " + std::to_string(p));
        before = current;
        current = p;
      }
      index.patchOfBaseFace[f] = current;
    }
    for (StreamRecord& seam : index.seams) {
      seam.patches[0] = get();
      seam.patches[1] = get();
      if (seam.patches[0] >= seam.patches[1] || seam.patches[1] >= P)
        return idError("seam joins patches " + std::to_string(seam.patches[0]) + " and " +
                       std::to_string(seam.patches[1]) + " of " + std::to_string(P));
    }
    if (rd.corrupt()) return idError("corrupt range code");
  }
  index.chunks.resize(1 + size_t(P + S));
  for (uint32_t s = 0; s < P + S; ++s) PW_RETURN_IF_ERROR(getStream(r, &index, s, step, normalShift, &chunkEnd));
  PW_RETURN_IF_ERROR(getStreamFields(r, &index));
  if (chunkEnd != index.fileSize)
    return indexError(r.offset(), "the chunks end at byte " + std::to_string(chunkEnd) + ", the file at " +
                                      std::to_string(index.fileSize));

  uint64_t steps = 0;
  PW_RETURN_IF_ERROR(getVarint(r, r.remaining() / 2, "fetch step count", &steps));
  const bool derive = steps == 0;
  index.fetchOrder.resize(size_t(steps));
  for (FetchStep& f : index.fetchOrder) {
    uint64_t stream = 0, bytes = 0;
    PW_RETURN_IF_ERROR(getVarint(r, P + S - 1, "fetch step stream", &stream));
    const uint64_t length = index.chunks[1 + stream].length;
    PW_RETURN_IF_ERROR(getVarint(r, length, "fetch step bytes of stream " + std::to_string(stream), &bytes));
    f = {uint32_t(stream), uint32_t(bytes)};
  }
  uint64_t sections = 0;
  PW_RETURN_IF_ERROR(getVarint(r, r.remaining() / 5, "extension section count", &sections));
  for (uint64_t s = 0; s < sections; ++s) {
    const size_t at = r.offset();
    const uint32_t tag = r.get<uint32_t>();
    if (r.failed()) return indexError(at, "truncated extension section");
    uint64_t length = 0;
    PW_RETURN_IF_ERROR(getVarint(r, UINT32_MAX, "extension section length", &length));
    if (length > r.remaining())
      return indexError(at, "extension section of " + std::to_string(length) + " bytes, " +
                                std::to_string(r.remaining()) + " left in the index");
    if (tag == kRemeshSectionTag && length >= kRemeshSectionSize) {
      // Longer sections are a later minor version's: read what this one knows.
      RemeshRecord& m = index.remesh;
      m.psnr = r.get<double>();
      m.inputDiagonal = r.get<double>();
      m.normalShare = r.get<float>();
      m.minAngleDegrees = r.get<float>();
      m.flippedFaces = r.get<uint32_t>();
      m.repairs = r.get<uint32_t>();
      m.targetVertices = r.get<uint32_t>();
      m.reserved = r.get<uint32_t>();
      index.hasRemesh = true;
      r.skip(length - kRemeshSectionSize);
    } else {
      // Kept, so that a rewrite (info, tools) does not lose what a newer writer added.
      const uint8_t* bytes = r.take(length);
      index.extensions.push_back({tag, std::vector<uint8_t>(bytes, bytes + length)});
    }
  }
  if (r.remaining() != 0) return indexError(r.offset(), std::to_string(r.remaining()) + " bytes after the last section");
  if (derive) index.fetchOrder = derivedFetchOrder(index);
  return index;
}

std::vector<uint64_t> fetchGrants(const BundleIndex& index, uint64_t budget, const std::vector<uint8_t>* allowed) {
  return fetchGrants(index.fetchOrder, index.streamCount(), budget, allowed);
}

std::vector<uint64_t> fetchGrants(const std::vector<FetchStep>& order, uint32_t streams, uint64_t budget,
                                  const std::vector<uint8_t>* allowed) {
  std::vector<uint64_t> grant(streams, 0);
  for (const FetchStep& f : order) {
    if (budget == 0) break;
    if (f.stream >= grant.size() || (allowed && (f.stream >= allowed->size() || !(*allowed)[f.stream]))) continue;
    if (f.bytes <= grant[f.stream]) continue;
    const uint64_t cost = std::min<uint64_t>(f.bytes - grant[f.stream], budget);
    grant[f.stream] += cost;
    budget -= cost;
  }
  return grant;
}

uint64_t fixedBundleBytes(const BundleIndex& index) {
  const ChunkRecord& base = index.chunks[0];
  return base.offset + base.length;
}

constexpr int kSubsteps = 8;  // FORMAT.md: the derived fetch order

std::vector<FetchStep> fetchOrderOf(const std::vector<std::vector<std::pair<double, double>>>& points) {
  struct Segment {
    uint32_t stream, bytes;
    double slope;
  };
  // Lower convex hull of (bytes, error) points, from 0 bytes at the first point's error.
  auto hullOf = [](const std::vector<std::pair<double, double>>& pts) {
    std::vector<std::pair<double, double>> hull{{0.0, pts.front().second}};
    for (const auto& q : pts) {
      if (q.first <= hull.back().first) {
        if (q.second < hull.back().second && hull.size() > 1) hull.back().second = q.second;
        continue;
      }
      while (hull.size() >= 2) {
        const auto& a = hull[hull.size() - 2];
        const auto& b = hull.back();
        // Drop b if it lies on or above the chord a-q.
        if ((b.second - a.second) * (q.first - a.first) >= (q.second - a.second) * (b.first - a.first)) hull.pop_back();
        else break;
      }
      hull.push_back(q);
    }
    return hull;
  };
  std::vector<Segment> segments;
  for (uint32_t s = 0; s < points.size(); ++s) {
    const auto& pts = points[s];
    if (pts.empty()) continue;
    // Tables hold few points (about one per doubling of the stream), so whole segments
    // would hand out bytes coarsely. Each hull segment gets kSubsteps - 1 points between
    // its ends, the error falling geometrically (convex, like a bit-plane coder's), and the
    // hull is taken again: streams interleave at an eighth of a segment.
    const std::vector<std::pair<double, double>> coarse = hullOf(pts);
    std::vector<std::pair<double, double>> fine{coarse.front()};
    for (size_t i = 1; i < coarse.size(); ++i) {
      const auto& a = coarse[i - 1];
      const auto& b = coarse[i];
      const double span = b.first - a.first;
      for (int k = 1; k < kSubsteps && span >= 2.0 * kSubsteps; ++k) {
        const double t = double(k) / kSubsteps;
        const double error = a.second > 0 && b.second > 0 ? a.second * std::pow(b.second / a.second, t)
                                                           : a.second + (b.second - a.second) * t;
        fine.push_back({std::floor(a.first + span * t), error});
      }
      fine.push_back(b);
    }
    const std::vector<std::pair<double, double>> hull = hullOf(fine);
    for (size_t i = 1; i < hull.size(); ++i)
      segments.push_back({s, uint32_t(hull[i].first),
                          (hull[i].second - hull[i - 1].second) / (hull[i].first - hull[i - 1].first)});
  }
  std::stable_sort(segments.begin(), segments.end(),
                   [](const Segment& a, const Segment& b) { return a.slope < b.slope; });
  std::vector<FetchStep> out;
  for (const Segment& g : segments) {
    if (!out.empty() && out.back().stream == g.stream) out.back().bytes = std::max(out.back().bytes, g.bytes);
    else out.push_back({g.stream, g.bytes});
  }
  return out;
}

std::vector<FetchStep> derivedFetchOrder(const BundleIndex& index) {
  std::vector<std::vector<std::pair<double, double>>> points(index.streamCount());
  for (uint32_t s = 0; s < index.streamCount(); ++s)
    for (const TruncationRecord& t : index.stream(s).truncation)
      points[s].push_back({double(t.bytes), double(t.rmsError) * double(t.rmsError)});
  return fetchOrderOf(points);
}

}  // namespace patchwave
