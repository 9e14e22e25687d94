#include <algorithm>
#include <cmath>
#include <string>

#include "core/byte_io.h"
#include "core/crc32.h"
#include "patchwave/bundle.h"

namespace patchwave {
namespace {

constexpr size_t kChunkRecordSize = 24;
constexpr size_t kMinPatchRecordSize = 4 + 4 + 8 + 24 + 16 + 4;
constexpr size_t kMinSeamRecordSize = kMinPatchRecordSize + 8;
constexpr size_t kFetchStepSize = 8;
constexpr size_t kTruncationPointSize = 8;

template <class T, size_t N>
void putArray(ByteWriter& w, const std::array<T, N>& a) {
  for (T x : a) w.put(x);
}
template <class T, size_t N>
void getArray(ByteReader& r, std::array<T, N>* a) {
  for (T& x : *a) x = r.get<T>();
}

// Bits of a patch id: ceil(log2(patchCount)), 0 when there is one patch.
uint8_t patchIdBits(uint32_t patchCount) {
  uint8_t bits = 0;
  while (bits < 32 && (uint64_t(1) << bits) < patchCount) ++bits;
  return bits;
}

Status indexError(size_t at, const std::string& what) {
  return FormatError("bundle index: byte " + std::to_string(kBundleHeaderSize + at) + ": " + what);
}

void putStream(ByteWriter& w, const StreamRecord& p, bool seam) {
  w.put(p.chunk);
  w.put(p.cluster);
  w.put(p.filter);
  w.put(p.normalShift);
  w.put(p.flags);
  w.put(p.step);
  putArray(w, p.boxMin);
  putArray(w, p.boxMax);
  putArray(w, p.coneAxis);
  w.put(p.coneCos);
  if (seam) putArray(w, p.patches);
  w.put(uint32_t(p.truncation.size()));
  for (const TruncationRecord& t : p.truncation) {
    w.put(t.bytes);
    w.put(t.rmsError);
  }
}

Status getStream(ByteReader& r, const BundleIndex& index, bool seam, StreamRecord* p) {
  const char* what = seam ? "seam" : "patch";
  const ChunkKind kind = seam ? ChunkKind::kSeamStream : ChunkKind::kPatchStream;
  const size_t at = r.offset();
  p->chunk = r.get<uint32_t>();
  p->cluster = r.get<uint8_t>();
  p->filter = r.get<uint8_t>();
  p->normalShift = r.get<uint8_t>();
  p->flags = r.get<uint8_t>();
  p->step = r.get<double>();
  getArray(r, &p->boxMin);
  getArray(r, &p->boxMax);
  getArray(r, &p->coneAxis);
  p->coneCos = r.get<float>();
  if (seam) getArray(r, &p->patches);
  const uint32_t points = r.get<uint32_t>();
  if (r.failed()) return indexError(at, std::string("truncated ") + what + " record");
  if (p->chunk >= index.chunks.size() || index.chunks[p->chunk].kind != kind)
    return indexError(at, std::string(what) + " names chunk " + std::to_string(p->chunk) + ", not a " + what +
                              " stream");
  if (!(p->step > 0) || !std::isfinite(p->step)) return indexError(at + 8, "quantisation step is not positive");
  if (p->normalShift > 16) return indexError(at + 6, "normal shift " + std::to_string(p->normalShift));
  if (p->filter > 1) return indexError(at + 5, "unknown filter " + std::to_string(p->filter));
  if (seam && (p->patches[0] >= p->patches[1] || p->patches[1] >= index.patches.size()))
    return indexError(at + 56, "seam joins patches " + std::to_string(p->patches[0]) + " and " +
                                   std::to_string(p->patches[1]) + " of " + std::to_string(index.patches.size()));
  if (uint64_t(points) * kTruncationPointSize > r.remaining())
    return indexError(r.offset() - 4, std::to_string(points) + " truncation points do not fit in the index");
  p->truncation.resize(points);
  const uint64_t length = index.chunks[p->chunk].length;
  uint32_t previous = 0;
  for (TruncationRecord& t : p->truncation) {
    t.bytes = r.get<uint32_t>();
    t.rmsError = r.get<float>();
    if (t.bytes > length || t.bytes < previous || !(t.rmsError >= 0) || !std::isfinite(t.rmsError))
      return indexError(r.offset() - 8, std::string(what) + " truncation point of " + std::to_string(t.bytes) +
                                            " bytes is out of order or past its stream");
    previous = t.bytes;
  }
  return Status::Ok();
}

}  // namespace

std::vector<uint8_t> writeBundleHeaderAndIndex(const BundleIndex& index) {
  ByteWriter w;
  // Mesh description.
  w.put(index.inputVertices);
  w.put(index.inputFaces);
  w.put(index.baseVertices);
  w.put(index.baseFaces);
  w.put(index.levels);
  w.putZeros(7);
  putArray(w, index.boxMin);
  putArray(w, index.boxMax);
  w.put(index.remeshRms);
  w.put(index.remeshHausdorff);
  // Chunks.
  w.put(uint32_t(index.chunks.size()));
  for (const ChunkRecord& c : index.chunks) {
    w.put(uint8_t(c.kind));
    w.putZeros(3);
    w.put(c.crc32);
    w.put(c.offset);
    w.put(c.length);
  }
  // Partition, patches, seams, fetch order.
  w.put(uint32_t(index.patches.size()));
  w.put(uint32_t(index.seams.size()));
  // Patch ids packed in the fewest bits that hold them: none for one patch, 4 bits a base
  // face for 9-16 patches. The index is the client's first fetch, so every byte counts.
  const uint8_t bits = patchIdBits(uint32_t(index.patches.size()));
  w.put(bits);
  w.putZeros(3);
  uint64_t pending = 0;
  int pendingBits = 0;
  for (const uint32_t p : index.patchOfBaseFace) {
    pending |= uint64_t(p) << pendingBits;
    for (pendingBits += bits; pendingBits >= 8; pendingBits -= 8, pending >>= 8) w.put(uint8_t(pending));
  }
  if (pendingBits > 0) w.put(uint8_t(pending));
  for (const StreamRecord& p : index.patches) putStream(w, p, false);
  for (const StreamRecord& p : index.seams) putStream(w, p, true);
  // Steps only when they are not the order a reader derives from the tables anyway.
  const bool derived = index.fetchOrder.empty() || index.fetchOrder == derivedFetchOrder(index);
  w.put(uint32_t(derived ? 0 : index.fetchOrder.size()));
  for (const FetchStep& f : derived ? std::vector<FetchStep>{} : index.fetchOrder) {
    w.put(f.stream);
    w.put(f.bytes);
  }
  // Extension sections: readers skip (and keep) tags they do not know.
  uint32_t others = 0;
  for (const ExtensionSection& x : index.extensions) others += x.tag != kRemeshSectionTag;
  w.put(uint32_t(index.hasRemesh ? 1 : 0) + others);
  if (index.hasRemesh) {
    const RemeshRecord& m = index.remesh;
    w.put(kRemeshSectionTag);
    w.put(kRemeshSectionSize);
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
    w.put(uint32_t(x.bytes.size()));
    w.putBytes(x.bytes.data(), x.bytes.size());
  }

  std::vector<uint8_t>& body = w.bytes();
  ByteWriter h;
  h.putBytes(kBundleMagic, 4);
  h.put(index.versionMajor);
  h.put(index.versionMinor);
  h.put(index.flags);
  h.put(uint32_t(body.size()));
  h.put(crc32(body.data(), body.size()));
  h.put(index.fileSize);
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
    return Unsupported("bundle version " + std::to_string(major) + " (this decoder reads " +
                       std::to_string(kBundleVersionMajor) + ")");
  if (indexSize > kMaxIndexSize) return FormatError("bundle header: index of " + std::to_string(indexSize) + " bytes");
  return kBundleHeaderSize + size_t(indexSize);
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
  index.inputVertices = r.get<uint32_t>();
  index.inputFaces = r.get<uint32_t>();
  index.baseVertices = r.get<uint32_t>();
  index.baseFaces = r.get<uint32_t>();
  index.levels = r.get<uint8_t>();
  r.skip(7);
  getArray(r, &index.boxMin);
  getArray(r, &index.boxMax);
  index.remeshRms = r.get<double>();
  index.remeshHausdorff = r.get<double>();
  if (r.failed()) return indexError(r.offset(), "truncated mesh description");
  if (index.levels > 12) return indexError(16, std::to_string(index.levels) + " levels (at most 12)");
  if (index.baseFaces == 0 || index.baseVertices < 3) return indexError(8, "empty base mesh");

  const uint32_t chunkCount = r.get<uint32_t>();
  // Counts are checked against the bytes present before anything is allocated.
  if (r.failed() || uint64_t(chunkCount) * kChunkRecordSize > r.remaining())
    return indexError(r.offset(), std::to_string(chunkCount) + " chunks do not fit in the index");
  index.chunks.resize(chunkCount);
  for (ChunkRecord& c : index.chunks) {
    const uint8_t kind = r.get<uint8_t>();
    if (kind > uint8_t(ChunkKind::kSeamStream)) return indexError(r.offset() - 1, "unknown chunk kind " + std::to_string(kind));
    c.kind = ChunkKind(kind);
    r.skip(3);
    c.crc32 = r.get<uint32_t>();
    c.offset = r.get<uint64_t>();
    c.length = r.get<uint64_t>();
    if (c.offset < *total || c.offset > index.fileSize || c.length > index.fileSize - c.offset)
      return indexError(r.offset() - 16, "chunk range [" + std::to_string(c.offset) + ", +" +
                                             std::to_string(c.length) + ") outside the file of " +
                                             std::to_string(index.fileSize) + " bytes");
  }
  if (chunkCount == 0 || index.chunks[0].kind != ChunkKind::kBase)
    return indexError(r.offset(), "the first chunk must be the base mesh");

  const uint32_t patchCount = r.get<uint32_t>();
  const uint32_t seamCount = r.get<uint32_t>();
  const uint8_t bits = r.get<uint8_t>();
  r.skip(3);
  if (!r.failed() && patchCount != 0 && bits != patchIdBits(patchCount))
    return indexError(r.offset() - 4, "patch ids of " + std::to_string(bits) + " bits for " +
                                          std::to_string(patchCount) + " patches (expected " +
                                          std::to_string(patchIdBits(patchCount)) + ")");
  const uint64_t idBytes = (uint64_t(index.baseFaces) * bits + 7) / 8;
  if (r.failed() || patchCount == 0 || idBytes > r.remaining() ||
      uint64_t(patchCount) * kMinPatchRecordSize + uint64_t(seamCount) * kMinSeamRecordSize > r.remaining() - idBytes)
    return indexError(r.offset(), std::to_string(patchCount) + " patches and " + std::to_string(seamCount) +
                                      " seams do not fit in the index");
  const size_t idsAt = r.offset();
  const uint8_t* ids = r.take(idBytes);
  index.patchOfBaseFace.resize(index.baseFaces);
  uint64_t bit = 0;
  for (uint32_t& p : index.patchOfBaseFace) {
    p = 0;
    for (int k = 0; k < bits; ++k, ++bit) p |= uint32_t((ids[bit >> 3] >> (bit & 7)) & 1u) << k;
    if (p >= patchCount)
      return indexError(idsAt + size_t((bit - 1) >> 3), "base face names patch " + std::to_string(p) + " of " +
                                                          std::to_string(patchCount));
  }
  index.patches.resize(patchCount);
  for (StreamRecord& p : index.patches) PW_RETURN_IF_ERROR(getStream(r, index, false, &p));
  index.seams.resize(seamCount);
  for (StreamRecord& p : index.seams) PW_RETURN_IF_ERROR(getStream(r, index, true, &p));
  const uint32_t steps = r.get<uint32_t>();
  const bool derive = steps == 0;
  if (r.failed() || uint64_t(steps) * kFetchStepSize > r.remaining())
    return indexError(r.offset(), std::to_string(steps) + " fetch steps do not fit in the index");
  index.fetchOrder.resize(steps);
  for (FetchStep& f : index.fetchOrder) {
    f.stream = r.get<uint32_t>();
    f.bytes = r.get<uint32_t>();
    if (f.stream >= index.streamCount() || f.bytes > index.chunks[index.stream(f.stream).chunk].length)
      return indexError(r.offset() - 8, "fetch step names " + std::to_string(f.bytes) + " bytes of stream " +
                                            std::to_string(f.stream));
  }
  const uint32_t sections = r.get<uint32_t>();
  if (r.failed() || uint64_t(sections) * 8 > r.remaining())
    return indexError(r.offset(), std::to_string(sections) + " extension sections do not fit in the index");
  for (uint32_t s = 0; s < sections && !r.failed(); ++s) {
    const size_t at = r.offset();
    const uint32_t tag = r.get<uint32_t>();
    const uint32_t length = r.get<uint32_t>();
    if (r.failed() || length > r.remaining()) return indexError(at, "extension section longer than the index");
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
  std::vector<uint64_t> grant(index.streamCount(), 0);
  for (const FetchStep& f : index.fetchOrder) {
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

std::vector<FetchStep> fetchOrderOf(const std::vector<std::vector<std::pair<double, double>>>& points) {
  struct Segment {
    uint32_t stream, bytes;
    double slope;
  };
  std::vector<Segment> segments;
  for (uint32_t s = 0; s < points.size(); ++s) {
    const auto& pts = points[s];
    if (pts.empty()) continue;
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
