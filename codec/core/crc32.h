// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320), as zlib and PNG compute it, so
// any tool can check a bundle's chunks. Portable: the decoder uses it in WebAssembly too.
#pragma once

#include <cstddef>
#include <cstdint>

namespace patchwave {

// crc32(data, size) for a whole buffer; pass a previous result as `crc` to continue one.
uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc = 0);

}  // namespace patchwave
