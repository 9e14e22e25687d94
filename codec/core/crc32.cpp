#include "core/crc32.h"

#include <array>

namespace patchwave {
namespace {

// The polynomial, read at run time so that compilers make the table at the first call
// rather than store it: 1 KB less of the WebAssembly module, whose download counts every
// byte (8 steps a byte value, once).
const volatile uint32_t kPolynomial = 0xEDB88320u;

const std::array<uint32_t, 256>& table() {
  static const std::array<uint32_t, 256> t = [] {
    const uint32_t polynomial = kPolynomial;
    std::array<uint32_t, 256> made{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? polynomial ^ (c >> 1) : c >> 1;
      made[i] = c;
    }
    return made;
  }();
  return t;
}

}  // namespace

uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc) {
  const std::array<uint32_t, 256>& t = table();
  crc = ~crc;
  for (size_t i = 0; i < size; ++i) crc = t[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

}  // namespace patchwave
