// The writer of a bundle's header and index, version 6 (FORMAT.md). The index is a
// client's first fetch, so it is packed: varints, chunk ranges implied by their order,
// boxes and cones in a byte or two, seams' boxes and cones implied by their patches',
// truncation errors range-coded. Native only (the encoder's).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>

#include "bundle/index_format.h"
#include "coding/range_coder.h"
#include "core/byte_io.h"
#include "core/crc32.h"

namespace patchwave {
namespace {

using namespace index_format;

// ---- varints (unsigned LEB128) ----

void putVarint(ByteWriter& w, uint64_t v) {
  while (v >= 0x80) {
    w.put(uint8_t(v | 0x80));
    v >>= 7;
  }
  w.put(uint8_t(v));
}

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

// Steps of kBoundStep codes above `rmsCode` that hold `bound` (rounded up; 0 below it).
uint32_t boundSteps(uint32_t rmsCode, double bound) {
  uint32_t steps = 0;
  while (steps * kBoundStep + rmsCode < kMaxRmsCode && double(boundOfSteps(rmsCode, steps)) < bound) ++steps;
  return steps;
}

// A stream's box as codes: low x, y, z, then high x, y, z.
std::array<uint8_t, 6> boxCodesOf(const BundleIndex& index, const StreamRecord& p) {
  std::array<uint8_t, 6> c{};
  for (int a = 0; a < 3; ++a)
    std::tie(c[a], c[3 + a]) = boxCodes(index.boxMin[a], index.boxMax[a], p.boxMin[a], p.boxMax[a]);
  return c;
}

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
  bool unionBoxAndCone =
      s >= index.patches.size() && p.patches[0] < index.patches.size() && p.patches[1] < index.patches.size();
  if (unionBoxAndCone) {
    const StreamRecord &pa = index.patches[p.patches[0]], &pb = index.patches[p.patches[1]];
    const std::array<uint8_t, 6> ca = boxCodesOf(index, pa), cb = boxCodesOf(index, pb);
    for (int k = 0; k < 3; ++k)
      unionBoxAndCone =
          unionBoxAndCone && box[k] == std::min(ca[k], cb[k]) && box[3 + k] == std::max(ca[3 + k], cb[3 + k]);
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

void putExpGolomb(RangeEncoder& rc, ExpGolombModels& m, uint32_t v) {
  const uint64_t x = uint64_t(v) + 1;
  int n = 0;
  while ((x >> (n + 1)) != 0) ++n;
  for (int j = 0; j < n; ++j) rc.encode(m.unary[std::min(j, 23)], 1);
  rc.encode(m.unary[std::min(n, 23)], 0);
  for (int j = n - 1; j >= 0; --j) rc.encodeBypass(int((x >> j) & 1));
}

std::vector<uint8_t> encodeStreamFields(const BundleIndex& index) {
  RangeEncoder rc;
  StreamFieldModels m;
  int64_t first[2] = {0, 0};
  int64_t boundFirst = 0, bound = 0;  // the stream before's first bound, the point before's
  std::array<uint8_t, 4> header{};    // the stream before's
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
    std::vector<uint32_t> codes{code};
    for (size_t i = 1; i < n; ++i) {
      const uint32_t next = std::min(code, rmsCodeOf(p.truncation[i].rmsError));
      putExpGolomb(rc, m.drop[kind], code - next);
      codes.push_back(code = next);
    }
    for (size_t i = 0; i + 1 < n; ++i) {
      const uint32_t steps = boundSteps(codes[i], p.truncation[i].maxError);
      putExpGolomb(rc, i == 0 ? m.boundFirst : m.boundStep, zigzag(int64_t(steps) - (i == 0 ? boundFirst : bound)));
      bound = steps;
      if (i == 0) boundFirst = steps;
    }
  }
  rc.finish();
  return rc.takeBytes();
}

// The exact mesh's record, when there is one: its precision and error, and for a tail
// its chunk's CRC and length and the decoded mesh's size.
void putExactRecord(ByteWriter& w, const BundleIndex& index) {
  const ExactRecord& x = index.exact;
  if (x.kind == ExactKind::kAbsent) return;
  w.put(x.positionBits);
  w.put(x.rms);
  if (x.kind != ExactKind::kTail) return;
  const ChunkRecord* tail = index.exactTail();
  w.put(tail ? tail->crc32 : 0u);
  putVarint(w, tail ? tail->length : 0);
  putVarint(w, x.vertices);
  putVarint(w, x.faces);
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
      t.bytes =
          i + 1 == p.truncation.size() ? uint32_t(length) : std::clamp<uint32_t>(t.bytes, previous, uint32_t(length));
      previous = t.bytes;
    }
  }
  return out;
}

}  // namespace

float storedRmsError(double rms) { return rmsOfCode(rmsCodeOf(rms)); }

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
  w.put(uint8_t(index.exact.kind));
  w.putZeros(1);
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
  // Creases: their count, then each base edge number as its increment from the one before.
  putVarint(w, index.creaseEdges.size());
  for (size_t i = 0; i < index.creaseEdges.size(); ++i)
    putVarint(w, index.creaseEdges[i] - (i > 0 ? index.creaseEdges[i - 1] + 1 : 0));
  // Streams, patches first: each its chunk's CRC and length, then its record.
  for (uint32_t s = 0; s < index.streamCount(); ++s) putStream(w, index, s, step, normalShift);
  const std::vector<uint8_t> fields = encodeStreamFields(index);
  putVarint(w, fields.size());
  w.putBytes(fields.data(), fields.size());
  putExactRecord(w, index);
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
  if (const ChunkRecord* tail = index.exactTail()) fileSize += tail->length;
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

}  // namespace patchwave
