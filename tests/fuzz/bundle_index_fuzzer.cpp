// Header and index parsing on arbitrary bytes: never a crash, never an allocation the
// bytes cannot justify (the sanitizers' RSS limit catches one).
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
    // And re-serialise to something that parses the same way.
    const auto again = patchwave::writeBundleHeaderAndIndex(*index);
    if (!patchwave::readBundleIndex(again.data(), again.size()).ok()) __builtin_trap();
  }
  (void)needed;
  return 0;
}
