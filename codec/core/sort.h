// Sorting 32-bit numbers in increasing order, as std::sort does, by a least-significant-
// digit radix sort (four passes of a byte): one small function where each std::sort
// instantiation is kilobytes of WebAssembly, and linear time.
#pragma once

#include <cstdint>
#include <vector>

namespace patchwave {

void sortNumbers(std::vector<uint32_t>* values);

}  // namespace patchwave
