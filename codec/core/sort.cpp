#include "core/sort.h"

#include <cstddef>

namespace patchwave {

void sortNumbers(std::vector<uint32_t>* values) {
  std::vector<uint32_t> other(values->size());
  for (int shift = 0; shift < 32; shift += 8) {
    size_t start[257] = {};
    for (const uint32_t v : *values) ++start[((v >> shift) & 0xff) + 1];
    for (int d = 0; d < 256; ++d) start[d + 1] += start[d];
    for (const uint32_t v : *values) other[start[(v >> shift) & 0xff]++] = v;
    values->swap(other);
  }
}

}  // namespace patchwave
