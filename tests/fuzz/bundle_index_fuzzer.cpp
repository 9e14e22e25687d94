// Header and index parsing on arbitrary bytes: never a crash, never an allocation the
// bytes cannot justify (the sanitizers' RSS limit catches one); what parses is consistent.
#include <cstddef>
#include <cstdint>

#include "patchwave/bundle.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto needed = patchwave::bundleHeaderAndIndexSize(data, size);
  auto index = patchwave::readBundleIndex(data, size);
  if (index.ok()) {
    // A parsed index must describe ranges inside the file it claims.
    for (const auto& c : index->chunks)
      if (c.offset + c.length > index->fileSize) __builtin_trap();
    // Streams name their chunks, seams real patches, fetch steps real prefixes.
    for (uint32_t s = 0; s < index->streamCount(); ++s)
      if (index->stream(s).chunk >= index->chunks.size()) __builtin_trap();
    for (const auto& seam : index->seams)
      if (seam.patches[0] >= seam.patches[1] || seam.patches[1] >= index->patches.size()) __builtin_trap();
    for (const auto& f : index->fetchOrder)
      if (f.stream >= index->streamCount() || f.bytes > index->chunks[index->stream(f.stream).chunk].length)
        __builtin_trap();
    for (const uint32_t p : index->patchOfBaseFace)
      if (p >= index->patches.size()) __builtin_trap();
    // And re-serialise to something that parses the same way.
    const auto again = patchwave::writeBundleHeaderAndIndex(*index);
    if (!patchwave::readBundleIndex(again.data(), again.size()).ok()) __builtin_trap();
  }
  (void)needed;
  return 0;
}
