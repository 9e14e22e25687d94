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
constexpr size_t kTruncationPointSize = 8;

template <class T, size_t N>
void putArray(ByteWriter& w, const std::array<T, N>& a) {
  for (T x : a) w.put(x);
}
template <class T, size_t N>
void getArray(ByteReader& r, std::array<T, N>* a) {
  for (T& x : *a) x = r.get<T>();
}

Status indexError(size_t at, const std::string& what) {
  return FormatError("bundle index: byte " + std::to_string(kBundleHeaderSize + at) + ": " + what);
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
  // Patches.
  w.put(uint32_t(index.patches.size()));
  for (const PatchRecord& p : index.patches) {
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
    w.put(uint32_t(p.truncation.size()));
    for (const TruncationRecord& t : p.truncation) {
      w.put(t.bytes);
      w.put(t.rmsError);
    }
  }
  // Extension sections: readers skip tags they do not know.
  w.put(uint32_t(index.hasRemesh ? 1 : 0));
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
  if (r.failed() || uint64_t(patchCount) * kMinPatchRecordSize > r.remaining())
    return indexError(r.offset(), std::to_string(patchCount) + " patches do not fit in the index");
  index.patches.resize(patchCount);
  for (PatchRecord& p : index.patches) {
    const size_t at = r.offset();
    p.chunk = r.get<uint32_t>();
    p.cluster = r.get<uint8_t>();
    p.filter = r.get<uint8_t>();
    p.normalShift = r.get<uint8_t>();
    p.flags = r.get<uint8_t>();
    p.step = r.get<double>();
    getArray(r, &p.boxMin);
    getArray(r, &p.boxMax);
    getArray(r, &p.coneAxis);
    p.coneCos = r.get<float>();
    const uint32_t points = r.get<uint32_t>();
    if (r.failed()) return indexError(at, "truncated patch record");
    if (p.chunk >= chunkCount || index.chunks[p.chunk].kind != ChunkKind::kPatchStream)
      return indexError(at, "patch names chunk " + std::to_string(p.chunk) + ", not a patch stream");
    if (!(p.step > 0) || !std::isfinite(p.step)) return indexError(at + 8, "quantisation step is not positive");
    if (p.normalShift > 16) return indexError(at + 6, "normal shift " + std::to_string(p.normalShift));
    if (uint64_t(points) * kTruncationPointSize > r.remaining())
      return indexError(r.offset() - 4, std::to_string(points) + " truncation points do not fit in the index");
    p.truncation.resize(points);
    for (TruncationRecord& t : p.truncation) {
      t.bytes = r.get<uint32_t>();
      t.rmsError = r.get<float>();
    }
  }
  const uint32_t sections = r.get<uint32_t>();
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
      r.skip(length);
    }
  }
  if (r.failed()) return indexError(r.offset(), "truncated extension sections");
  return index;
}

}  // namespace patchwave
