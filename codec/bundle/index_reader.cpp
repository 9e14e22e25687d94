// The reader of a bundle's header and index, version 6 (FORMAT.md). It trusts no
// length: every varint is bounded, every count checked against the bytes left before
// anything is allocated.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>

#include "bundle/index_format.h"
#include "coding/range_coder.h"
#include "core/byte_io.h"
#include "core/crc32.h"
#include "core/message.h"

namespace patchwave {
namespace {

using namespace index_format;

// Reads a varint of at most `max`; refuses a truncated one, an overlong one (a last byte
// of 0 after the first: every value has one encoding) and one above `max`.
Status getVarint(ByteReader& r, uint64_t max, std::initializer_list<MessagePiece> what, uint64_t* out) {
  const size_t at = r.offset();
  uint64_t value = 0;
  for (int shift = 0;; shift += 7) {
    const uint8_t b = r.get<uint8_t>();
    if (r.failed()) return indexError(at, {"truncated varint (", joinMessage(what), ")"});
    if (shift == 63 && b > 1) return indexError(at, {"varint above 2^64 (", joinMessage(what), ")"});
    value |= uint64_t(b & 0x7f) << shift;
    if (!(b & 0x80)) {
      if (b == 0 && shift > 0) return indexError(at, {"overlong varint (", joinMessage(what), ")"});
      break;
    }
  }
  if (value > max) return indexError(at, {joinMessage(what), " ", value, " above ", max});
  *out = value;
  return Status::Ok();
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

Status getStream(ByteReader& r, BundleIndex* index, uint32_t s, double step, uint8_t normalShift, uint64_t* chunkEnd) {
  StreamRecord& p = index->stream(s);
  ChunkRecord& chunk = index->chunks[1 + s];
  const std::string what = index->streamName(s);
  const size_t at = r.offset();
  const uint8_t flags = r.get<uint8_t>();
  chunk.kind = s < index->patches.size() ? ChunkKind::kPatchStream : ChunkKind::kSeamStream;
  chunk.crc32 = r.get<uint32_t>();
  if (r.failed()) return indexError(at, {"truncated ", what, " record"});
  const bool seam = s >= index->patches.size();
  if ((flags & kUnionBoxAndCone) && !seam) return indexError(at, {what, ": unknown flags ", flags});
  if ((flags & kClusterMask) == 2) return indexError(at, {what, ": cluster code 2"});
  p.chunk = 1 + s;
  p.cluster = (flags & kClusterMask) == kUnclassified ? 255 : flags & kClusterMask;
  p.filter = (flags & kFilterLinear) ? 1 : 0;
  p.flags = (flags & kComplete) ? kStreamComplete : 0;
  uint64_t length = 0;
  PW_RETURN_IF_ERROR(getVarint(r, std::min<uint64_t>(index->fileSize - *chunkEnd, UINT32_MAX),
                               {what, " stream length past the file"}, &length));
  chunk.offset = *chunkEnd;
  chunk.length = length;
  *chunkEnd += length;
  p.step = step;
  p.normalShift = normalShift;
  if (flags & kOwnStep) {
    p.step = r.get<double>();
    if (!r.failed() && (!(p.step > 0) || !std::isfinite(p.step)))
      return indexError(r.offset() - 8, {what, ": quantisation step is not positive"});
  }
  if (flags & kOwnNormalShift) {
    p.normalShift = r.get<uint8_t>();
    if (!r.failed() && p.normalShift > kMaxNormalShift)
      return indexError(r.offset() - 1, {what, ": normal shift ", p.normalShift});
  }
  const size_t boxAt = r.offset();
  if (flags & kUnionBoxAndCone) {
    // The seam's two patches' (read before it; the partition checked their ids).
    setUnionBox(index->patches[p.patches[0]], index->patches[p.patches[1]], &p);
    setUnionCone(index->patches[p.patches[0]], index->patches[p.patches[1]], &p);
  } else {
    const uint8_t* box = r.take(6);
    const uint8_t* cone = r.take(3);
    if (r.failed()) return indexError(at, {"truncated ", what, " record"});
    for (int a = 0; a < 3; ++a) {
      if (box[a] > box[3 + a]) return indexError(boxAt + a, {what, ": box codes ", box[a], " > ", box[3 + a]});
      p.boxMin[a] = boxLow(index->boxMin[a], index->boxMax[a], box[a]);
      p.boxMax[a] = boxHigh(index->boxMin[a], index->boxMax[a], box[3 + a]);
    }
    decodedCone({cone[0], cone[1], cone[2]}, &p.coneAxis, &p.coneCos);
  }

  uint64_t points = 0;
  if (flags & kDoublingTable) {
    const std::vector<uint32_t> doubling = doublingTruncationBytes(length);
    points = doubling.size();
    p.truncation = std::vector<TruncationRecord>(size_t(points));
    for (size_t i = 0; i < doubling.size(); ++i) p.truncation[i].bytes = doubling[i];
  } else {
    PW_RETURN_IF_ERROR(getVarint(r, UINT32_MAX, {what, " truncation points"}, &points));
    // Each point but the last costs at least one byte (its increment) besides the count.
    if (points == 0 || points - 1 > r.remaining())
      return indexError(r.offset() - 1, {what, ": ", points, " truncation points"});
    p.truncation = std::vector<TruncationRecord>(size_t(points));
    uint64_t bytes = 0;
    for (size_t i = 0; i + 1 < points; ++i) {
      const size_t pointAt = r.offset();
      uint64_t increment = 0;
      PW_RETURN_IF_ERROR(getVarint(r, uint64_t(kMaxIndexSize) << 8, {what, " truncation point bytes"}, &increment));
      // Strictly increasing, and before the last point (the stream's length).
      if ((i > 0 && increment == 0) || increment >= length - bytes)
        return indexError(pointAt, {what, ": truncation point at ", bytes + increment,
                                    " bytes is out of order or past its stream of ", length});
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
  PW_RETURN_IF_ERROR(getVarint(r, UINT32_MAX, {"stream fields length"}, &size));
  const size_t at = r.offset();
  if (size > r.remaining())
    return indexError(at, {"stream fields of ", size, " bytes, ", r.remaining(), " left in the index"});
  RangeDecoder rd;
  rd.setInput(r.take(size_t(size)), size_t(size));
  rd.finish();  // past its bytes it reads zeros
  StreamFieldModels m;
  int64_t first[2] = {0, 0};
  int64_t boundFirst = 0, bound = 0;  // the stream before's first bound, the point before's
  std::array<uint8_t, 4> header{};
  for (uint32_t s = 0; s < index->streamCount(); ++s) {
    const bool seam = s >= index->patches.size();
    StreamRecord& p = index->stream(s);
    const std::string what = index->streamName(s);
    auto bad = [&](std::initializer_list<MessagePiece> why) {
      return indexError(at, {"stream fields: ", what, ": ", joinMessage(why)});
    };
    if (!(s > 0 && rd.ready() && rd.decode(m.sameFormat))) {
      header[0] = 0;
      for (int k = 0; k < 8; ++k) header[0] |= uint8_t((rd.ready() ? rd.decodeBypass() : 0) << k);
    }
    for (int c = 0; c < 3; ++c) {
      uint32_t change = 0;
      if (!getExpGolomb(rd, m.planes[c], &change)) return bad({"corrupt code"});
      const int64_t planes = int64_t(header[1 + c]) + unzigzag(change);
      if (planes < 0 || planes > 255) return bad({"bit-planes ", planes, " outside 0..255"});
      header[1 + c] = uint8_t(planes);
    }
    p.streamHeader = header;
    uint32_t change = 0;
    if (!getExpGolomb(rd, m.first[seam], &change)) return bad({"corrupt code"});
    const int64_t code0 = first[seam] + unzigzag(change);
    if (code0 < 0 || code0 > int64_t(kMaxRmsCode)) return bad({"error code ", code0, " outside 0..", kMaxRmsCode});
    first[seam] = code0;
    uint32_t code = uint32_t(code0);
    p.truncation[0].rmsError = rmsOfCode(code);
    std::vector<uint32_t> codes{code};
    for (size_t i = 1; i < p.truncation.size(); ++i) {
      uint32_t drop = 0;
      if (!getExpGolomb(rd, m.drop[seam], &drop)) return bad({"corrupt code"});
      if (drop > code) return bad({"error decrement ", drop, " above the code ", code});
      code -= drop;
      p.truncation[i].rmsError = rmsOfCode(code);
      codes.push_back(code);
    }
    for (size_t i = 0; i + 1 < p.truncation.size(); ++i) {
      uint32_t stepChange = 0;
      if (!getExpGolomb(rd, i == 0 ? m.boundFirst : m.boundStep, &stepChange)) return bad({"corrupt code"});
      const int64_t steps = (i == 0 ? boundFirst : bound) + unzigzag(stepChange);
      if (steps < 0 || uint64_t(codes[i]) + uint64_t(steps) * kBoundStep > kMaxRmsCode)
        return bad({"bound of ", steps, " steps above code ", codes[i], " past ", kMaxRmsCode});
      // Each point's bound is rounded up on its own code's grid: one a little above the
      // point's before is no tighter than that one, which holds from it on.
      p.truncation[i].maxError = boundOfSteps(codes[i], uint32_t(steps));
      if (i > 0) p.truncation[i].maxError = std::min(p.truncation[i].maxError, p.truncation[i - 1].maxError);
      bound = steps;
      if (i == 0) boundFirst = steps;
    }
    p.truncation.back().maxError = 0;
  }
  if (rd.corrupt()) return indexError(at, {"stream fields: corrupt range code"});
  return Status::Ok();
}

// The mesh description (fixed size) and the base chunk's range, with the bundle-wide
// step and normal shift.
struct MeshDescription {
  uint32_t baseLength = 0, baseCrc = 0;
  uint8_t normalShift = 0;
  double step = 0;
};

Status getMeshDescription(ByteReader& r, BundleIndex* index, MeshDescription* d) {
  if (r.remaining() < kMeshDescriptionSize) return indexError(0, {"truncated mesh description"});
  index->inputVertices = r.get<uint32_t>();
  index->inputFaces = r.get<uint32_t>();
  index->baseVertices = r.get<uint32_t>();
  index->baseFaces = r.get<uint32_t>();
  d->baseLength = r.get<uint32_t>();
  d->baseCrc = r.get<uint32_t>();
  index->levels = r.get<uint8_t>();
  d->normalShift = r.get<uint8_t>();
  const uint8_t exact = r.get<uint8_t>();
  const uint8_t reserved = r.get<uint8_t>();
  d->step = r.get<double>();
  for (double& x : index->boxMin) x = r.get<double>();
  for (double& x : index->boxMax) x = r.get<double>();
  index->remeshRms = r.get<double>();
  index->remeshHausdorff = r.get<double>();
  if (index->levels > kMaxLevels) return indexError(24, {index->levels, " levels (at most ", kMaxLevels, ")"});
  if (d->normalShift > kMaxNormalShift) return indexError(25, {"normal shift ", d->normalShift});
  if (exact > uint8_t(ExactKind::kBase)) return indexError(26, {"unknown exact mesh kind ", exact});
  index->exact.kind = ExactKind(exact);
  if (reserved != 0) return indexError(27, {"reserved byte is not 0"});
  if (!(d->step > 0) || !std::isfinite(d->step)) return indexError(28, {"quantisation step is not positive"});
  if (index->baseFaces == 0 || index->baseVertices < 3) return indexError(8, {"empty base mesh"});
  if (index->baseFaces > kMaxBaseFaces)
    return indexError(12, {index->baseFaces, " base faces (at most ", kMaxBaseFaces, ")"});
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(index->boxMin[a]) || !std::isfinite(index->boxMax[a]) ||
        !(index->boxMin[a] <= index->boxMax[a]) || !std::isfinite(index->boxMax[a] - index->boxMin[a]))
      return indexError(36, {"the mesh bounding box is not a box"});
  return Status::Ok();
}

// The exact mesh's record (the mesh description says whether there is one): an exact
// tail's chunk follows the streams'; an exact-only bundle's base is the exact mesh.
Status getExactRecord(ByteReader& r, BundleIndex* index, uint64_t* chunkEnd) {
  ExactRecord& x = index->exact;
  if (x.kind == ExactKind::kAbsent) return Status::Ok();
  const size_t at = r.offset();
  x.positionBits = r.get<uint8_t>();
  x.rms = r.get<float>();
  if (r.failed()) return indexError(at, {"truncated exact mesh record"});
  if (x.positionBits < kMinExactBits || x.positionBits > kMaxExactBits)
    return indexError(at, {"exact mesh of ", x.positionBits, "-bit positions"});
  if (!(x.rms >= 0) || !std::isfinite(x.rms)) return indexError(at + 1, {"exact mesh error is not a distance"});
  if (x.kind == ExactKind::kBase) {
    // The base is the exact mesh: nothing refines it.
    if (index->levels != 0 || index->patches.size() != 1 || index->chunks[1].length != 0)
      return indexError(
          at, {"an exact base with ", index->levels, " levels, ", index->patches.size(), " patches and stream bytes"});
    x.vertices = index->baseVertices;
    x.faces = index->baseFaces;
    return Status::Ok();
  }
  const uint32_t crc = r.get<uint32_t>();
  if (r.failed()) return indexError(at, {"truncated exact mesh record"});
  uint64_t length = 0, vertices = 0, faces = 0;
  PW_RETURN_IF_ERROR(getVarint(r, std::min<uint64_t>(index->fileSize - *chunkEnd, UINT32_MAX),
                               {"exact tail length past the file"}, &length));
  if (length == 0) return indexError(r.offset() - 1, {"empty exact tail"});
  // Draco spends more than a bit on 64 faces or vertices: the counts are bounded by the bytes.
  const uint64_t most = 64 * length + 64;
  PW_RETURN_IF_ERROR(getVarint(r, most, {"exact mesh vertices"}, &vertices));
  PW_RETURN_IF_ERROR(getVarint(r, most, {"exact mesh faces"}, &faces));
  if (vertices < 3 || faces == 0) return indexError(r.offset() - 1, {"empty exact mesh"});
  x.vertices = uint32_t(vertices);
  x.faces = uint32_t(faces);
  index->chunks.push_back({ChunkKind::kExactMesh, crc, *chunkEnd, length});
  *chunkEnd += length;
  return Status::Ok();
}

// The partition's range-coded ids and seam pairs (index_writer.cpp's encodePartition).
Status getPartition(ByteReader& r, uint32_t P, int bits, BundleIndex* index) {
  const uint64_t S = index->seams.size();
  uint64_t size = 0;
  PW_RETURN_IF_ERROR(getVarint(r, r.remaining() - (P + S) * kMinStreamRecordSize, {"partition length"}, &size));
  const size_t idsAt = r.offset();
  if (size > r.remaining()) return indexError(idsAt, {"partition of ", size, " bytes past the index"});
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
  auto idError = [&](std::initializer_list<MessagePiece> what) {
    return indexError(idsAt, {"partition: ", joinMessage(what)});
  };
  uint32_t current = get(), before = UINT32_MAX;
  int changed = 0;
  if (current >= P) return idError({"base face 0 names patch ", current, " of ", P});
  index->patchOfBaseFace[0] = current;
  for (size_t f = 1; f < index->patchOfBaseFace.size(); ++f) {
    changed = bitOf(m.change[changed]);
    if (changed) {
      const bool back = before != UINT32_MAX && bitOf(m.back);
      const uint32_t p = back ? before : get();
      if (p >= P) return idError({"base face ", f, " names patch ", p, " of ", P});
      if (p == current) return idError({"base face ", f, ": a patch change to the same patch ", p});
      before = current;
      current = p;
    }
    index->patchOfBaseFace[f] = current;
  }
  for (StreamRecord& seam : index->seams) {
    seam.patches[0] = get();
    seam.patches[1] = get();
    if (seam.patches[0] >= seam.patches[1] || seam.patches[1] >= P)
      return idError({"seam joins patches ", seam.patches[0], " and ", seam.patches[1], " of ", P});
  }
  if (rd.corrupt()) return idError({"corrupt range code"});
  return Status::Ok();
}

// Patch and seam counts, then the partition (with more than one patch).
Status getCountsAndPartition(ByteReader& r, uint32_t baseLength, BundleIndex* index) {
  uint64_t P = 0, S = 0;
  PW_RETURN_IF_ERROR(getVarint(r, r.remaining() / kMinStreamRecordSize, {"patch count"}, &P));
  PW_RETURN_IF_ERROR(getVarint(r, r.remaining() / kMinStreamRecordSize, {"seam count"}, &S));
  if (P == 0) return indexError(r.offset() - 1, {"0 patches"});
  // Counts are checked against the bytes present before anything is allocated: the
  // records, and the base faces against the base chunk (Draco spends more than a bit on
  // 64 faces; a coded partition may spend less).
  if ((P + S) * kMinStreamRecordSize > r.remaining())
    return indexError(r.offset(), {P, " patches and ", S, " seams do not fit in the index"});
  if (index->baseFaces > 64 * uint64_t(baseLength) + 64)
    return indexError(12, {index->baseFaces, " base faces in a base chunk of ", baseLength, " bytes"});
  const int bits = patchIdBits(uint32_t(P));
  if (P == 1 && S > 0) return indexError(r.offset() - 1, {"one patch with ", S, " seams"});
  index->patchOfBaseFace = std::vector<uint32_t>(index->baseFaces);
  index->patches = std::vector<StreamRecord>(size_t(P));
  index->seams = std::vector<StreamRecord>(size_t(S));
  return bits > 0 ? getPartition(r, uint32_t(P), bits, index) : Status::Ok();
}

// Crease edges: a count, then increasing base edge numbers as increments. A base of F0
// faces has at most 3 F0 edges; whether each is one is checked when the base arrives.
Status getCreases(ByteReader& r, BundleIndex* index) {
  uint64_t count = 0;
  const uint64_t maxEdges = 3 * uint64_t(index->baseFaces);
  PW_RETURN_IF_ERROR(getVarint(r, std::min<uint64_t>(maxEdges, r.remaining()), {"crease count"}, &count));
  index->creaseEdges = std::vector<uint32_t>(size_t(count));
  uint64_t next = 0;
  for (uint32_t& e : index->creaseEdges) {
    uint64_t step = 0;
    PW_RETURN_IF_ERROR(getVarint(r, maxEdges, {"crease edge"}, &step));
    if (next + step >= maxEdges)
      return indexError(r.offset(), {"crease edge ", next + step, " of a base with at most ", maxEdges, " edges"});
    e = uint32_t(next + step);
    next = e + 1;
  }
  return Status::Ok();
}

// Stored fetch steps, if any (0: readers derive the order from the tables).
Status getFetchOrder(ByteReader& r, BundleIndex* index, bool* derive) {
  uint64_t steps = 0;
  PW_RETURN_IF_ERROR(getVarint(r, r.remaining() / 2, {"fetch step count"}, &steps));
  *derive = steps == 0;
  index->fetchOrder = std::vector<FetchStep>(size_t(steps));
  for (FetchStep& f : index->fetchOrder) {
    uint64_t stream = 0, bytes = 0;
    PW_RETURN_IF_ERROR(getVarint(r, index->streamCount() - 1, {"fetch step stream"}, &stream));
    const uint64_t length = index->chunks[1 + stream].length;
    PW_RETURN_IF_ERROR(getVarint(r, length, {"fetch step bytes of stream ", stream}, &bytes));
    f = {uint32_t(stream), uint32_t(bytes)};
  }
  return Status::Ok();
}

void getRemeshRecord(ByteReader& r, RemeshRecord* m) {
  m->psnr = r.get<double>();
  m->inputDiagonal = r.get<double>();
  m->normalShare = r.get<float>();
  m->minAngleDegrees = r.get<float>();
  m->flippedFaces = r.get<uint32_t>();
  m->repairs = r.get<uint32_t>();
  m->targetVertices = r.get<uint32_t>();
  m->reserved = r.get<uint32_t>();
}

Status getExtensions(ByteReader& r, BundleIndex* index) {
  uint64_t sections = 0;
  PW_RETURN_IF_ERROR(getVarint(r, r.remaining() / 5, {"extension section count"}, &sections));
  for (uint64_t s = 0; s < sections; ++s) {
    const size_t at = r.offset();
    const uint32_t tag = r.get<uint32_t>();
    if (r.failed()) return indexError(at, {"truncated extension section"});
    uint64_t length = 0;
    PW_RETURN_IF_ERROR(getVarint(r, UINT32_MAX, {"extension section length"}, &length));
    if (length > r.remaining())
      return indexError(at, {"extension section of ", length, " bytes, ", r.remaining(), " left in the index"});
    if (tag == kRemeshSectionTag && length >= kRemeshSectionSize) {
      // Longer sections are a later minor version's: read what this one knows.
      getRemeshRecord(r, &index->remesh);
      index->hasRemesh = true;
      r.skip(length - kRemeshSectionSize);
    } else {
      // Kept, so that a rewrite (info, tools) does not lose what a newer writer added.
      const uint8_t* bytes = r.take(length);
      index->extensions.push_back({tag, std::vector<uint8_t>(bytes, bytes + length)});
    }
  }
  return Status::Ok();
}

}  // namespace

StatusOr<size_t> bundleHeaderAndIndexSize(const uint8_t* data, size_t size) {
  if (size < kBundleHeaderSize) return FormatError(str("bundle header: ", size, " bytes, needs ", kBundleHeaderSize));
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
    return Unsupported(str("bundle version ", major, ".x: this decoder reads version ", kBundleVersionMajor, " only",
                           (major < kBundleVersionMajor ? " (re-encode the mesh with this Patchwave)" : "")));
  if (indexSize > kMaxIndexSize) return FormatError(str("bundle header: index of ", indexSize, " bytes"));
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
  if (size < *total) return FormatError(str("bundle index: ", size, " bytes given, header and index need ", *total));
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
  MeshDescription mesh;
  PW_RETURN_IF_ERROR(getMeshDescription(r, &index, &mesh));
  // Chunks follow the index back to back: base, patch streams, seam streams.
  uint64_t chunkEnd = *total;
  if (chunkEnd > index.fileSize || mesh.baseLength > index.fileSize - chunkEnd)
    return indexError(16, {"base chunk of ", mesh.baseLength, " bytes past the file of ", index.fileSize, " bytes"});
  index.chunks.push_back({ChunkKind::kBase, mesh.baseCrc, chunkEnd, mesh.baseLength});
  chunkEnd += mesh.baseLength;

  PW_RETURN_IF_ERROR(getCountsAndPartition(r, mesh.baseLength, &index));
  PW_RETURN_IF_ERROR(getCreases(r, &index));
  index.chunks.resize(1 + size_t(index.streamCount()));
  for (uint32_t s = 0; s < index.streamCount(); ++s)
    PW_RETURN_IF_ERROR(getStream(r, &index, s, mesh.step, mesh.normalShift, &chunkEnd));
  PW_RETURN_IF_ERROR(getStreamFields(r, &index));
  PW_RETURN_IF_ERROR(getExactRecord(r, &index, &chunkEnd));
  if (chunkEnd != index.fileSize)
    return indexError(r.offset(), {"the chunks end at byte ", chunkEnd, ", the file at ", index.fileSize});
  bool derive = false;
  PW_RETURN_IF_ERROR(getFetchOrder(r, &index, &derive));
  PW_RETURN_IF_ERROR(getExtensions(r, &index));
  if (r.remaining() != 0) return indexError(r.offset(), {r.remaining(), " bytes after the last section"});
  if (derive) index.fetchOrder = derivedFetchOrder(index);
  return index;
}

}  // namespace patchwave
