// Header and index parsing on arbitrary bytes: never a crash, never an allocation the
// bytes cannot justify (the sanitizers' RSS limit catches one); what parses is consistent,
// and written back reads back the same. Each input is parsed as given and resealed.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/crc32.h"
#include "patchwave/bundle.h"

namespace {

void check(const uint8_t* data, size_t size) {
  auto needed = patchwave::bundleHeaderAndIndexSize(data, size);
  auto index = patchwave::readBundleIndex(data, size);
  if (index.ok()) {
    // Chunks lie back to back after the index, up to the file's end.
    uint64_t at = *needed;
    for (const auto& c : index->chunks) {
      if (c.offset != at || c.length > index->fileSize - at) __builtin_trap();
      at += c.length;
    }
    // ... the exact tail, if there is one, last; an exact base refines nothing.
    const bool tail = index->exact.kind == patchwave::ExactKind::kTail;
    if (at != index->fileSize || index->chunks.size() != 1 + index->streamCount() + tail) __builtin_trap();
    if (tail != (index->exactTail() != nullptr)) __builtin_trap();
    if (tail && (index->exactTail()->kind != patchwave::ChunkKind::kExactMesh || index->exactTail()->length == 0))
      __builtin_trap();
    if (index->exact.kind == patchwave::ExactKind::kBase &&
        (index->levels != 0 || index->patches.size() != 1 || index->chunks[1].length != 0))
      __builtin_trap();
    if (index->exact.kind != patchwave::ExactKind::kAbsent &&
        (index->exact.positionBits < patchwave::kMinExactBits || index->exact.positionBits > patchwave::kMaxExactBits ||
         !(index->exact.rms >= 0)))
      __builtin_trap();
    for (uint32_t s = 0; s < index->streamCount(); ++s) {
      const auto& p = index->stream(s);
      if (p.chunk != s + 1) __builtin_trap();
      // Tables: strictly increasing bytes ending at the stream's length, errors non-increasing.
      if (p.truncation.empty() || p.truncation.back().bytes != index->chunks[p.chunk].length) __builtin_trap();
      for (size_t i = 1; i < p.truncation.size(); ++i)
        if (p.truncation[i].bytes <= p.truncation[i - 1].bytes ||
            !(p.truncation[i].rmsError <= p.truncation[i - 1].rmsError))
          __builtin_trap();
      for (int a = 0; a < 3; ++a)
        if (!(p.boxMin[a] <= p.boxMax[a])) __builtin_trap();
      if (!(p.step > 0) || !(p.coneCos >= -1 && p.coneCos <= 1)) __builtin_trap();
    }
    // Seams name real patches, fetch steps real prefixes.
    for (const auto& seam : index->seams)
      if (seam.patches[0] >= seam.patches[1] || seam.patches[1] >= index->patches.size()) __builtin_trap();
    for (const auto& f : index->fetchOrder)
      if (f.stream >= index->streamCount() || f.bytes > index->chunks[index->stream(f.stream).chunk].length)
        __builtin_trap();
    for (const uint32_t p : index->patchOfBaseFace)
      if (p >= index->patches.size()) __builtin_trap();
    // Re-serialised, it parses to the same chunks, partition, tables and order.
    const auto again = patchwave::writeBundleHeaderAndIndex(*index);
    auto back = patchwave::readBundleIndex(again.data(), again.size());
    if (!back.ok() || back->streamCount() != index->streamCount() || back->patchOfBaseFace != index->patchOfBaseFace ||
        !(back->fetchOrder == index->fetchOrder))
      __builtin_trap();
    if (back->chunks.size() != index->chunks.size()) __builtin_trap();
    for (size_t c = 0; c < index->chunks.size(); ++c)
      if (back->chunks[c].length != index->chunks[c].length || back->chunks[c].crc32 != index->chunks[c].crc32)
        __builtin_trap();
    const auto &x = index->exact, &y = back->exact;
    if (x.kind != y.kind || x.positionBits != y.positionBits || x.vertices != y.vertices || x.faces != y.faces ||
        x.rms != y.rms)
      __builtin_trap();
    for (uint32_t s = 0; s < index->streamCount(); ++s) {
      const auto &p = index->stream(s), &q = back->stream(s);
      if (p.truncation.size() != q.truncation.size() || p.step != q.step || p.normalShift != q.normalShift ||
          p.patches != q.patches || p.streamHeader != q.streamHeader)
        __builtin_trap();
      for (size_t i = 0; i < p.truncation.size(); ++i)
        if (p.truncation[i].bytes != q.truncation[i].bytes || p.truncation[i].rmsError != q.truncation[i].rmsError)
          __builtin_trap();
      for (int a = 0; a < 3; ++a)  // boxes are stored outward: never smaller
        if (q.boxMin[a] > p.boxMin[a] || q.boxMax[a] < p.boxMax[a]) __builtin_trap();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  check(data, size);
  // And resealed: the index size cut to the bytes given and both CRCs made to hold, so
  // that mutations inside the index reach the parser behind the checksums.
  if (size >= patchwave::kBundleHeaderSize) {
    std::vector<uint8_t> b(data, data + size);
    uint32_t indexSize = 0;
    std::memcpy(&indexSize, b.data() + 12, 4);
    if (indexSize > size - patchwave::kBundleHeaderSize) indexSize = uint32_t(size - patchwave::kBundleHeaderSize);
    std::memcpy(b.data() + 12, &indexSize, 4);
    const uint32_t indexCrc = patchwave::crc32(b.data() + patchwave::kBundleHeaderSize, indexSize);
    std::memcpy(b.data() + 16, &indexCrc, 4);
    const uint32_t headerCrc = patchwave::crc32(b.data(), patchwave::kBundleHeaderSize - 4);
    std::memcpy(b.data() + 28, &headerCrc, 4);
    check(b.data(), b.size());
  }
  return 0;
}
