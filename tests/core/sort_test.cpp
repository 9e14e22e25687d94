#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "core/sort.h"

using namespace patchwave;

TEST_CASE("sortNumbers sorts as std::sort does", "[core]") {
  std::mt19937 random(7);
  for (const size_t n : {0, 1, 2, 17, 1000, 100000}) {
    std::vector<uint32_t> v(n);
    for (uint32_t& x : v) x = n > 1000 ? uint32_t(random()) : uint32_t(random() % 50);
    std::vector<uint32_t> expected = v;
    std::sort(expected.begin(), expected.end());
    sortNumbers(&v);
    CHECK(v == expected);
  }
  std::vector<uint32_t> extremes{UINT32_MAX, 0, 0x80000000u, 255, 256, UINT32_MAX, 1};
  sortNumbers(&extremes);
  CHECK(extremes == std::vector<uint32_t>{0, 1, 255, 256, 0x80000000u, UINT32_MAX, UINT32_MAX});
}
