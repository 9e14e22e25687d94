#include <catch2/catch.hpp>

#include <vector>

#include "segment/segment_stages.h"
#include "segment_test_util.h"

using namespace patchwave;
using namespace patchwave::segment_test;

TEST_CASE("3-of-4 rule with two clusters: three children win, a 2-2 tie goes rough", "[segment][project]") {
  CHECK(coarseCluster({0, 0, 0, 0}) == 0);
  CHECK(coarseCluster({1, 1, 1, 1}) == 1);
  CHECK(coarseCluster({1, 1, 1, 0}) == 1);
  CHECK(coarseCluster({0, 1, 1, 1}) == 1);
  CHECK(coarseCluster({0, 0, 1, 0}) == 0);
  CHECK(coarseCluster({1, 0, 0, 0}) == 0);
  // Which children tie (corners or the centre) does not matter.
  CHECK(coarseCluster({0, 0, 1, 1}) == 1);
  CHECK(coarseCluster({1, 1, 0, 0}) == 1);
  CHECK(coarseCluster({0, 1, 0, 1}) == 1);
  CHECK(coarseCluster({1, 0, 0, 1}) == 1);
}

TEST_CASE("3-of-4 rule with more clusters: the largest share, ties to the roughest", "[segment][project]") {
  CHECK(coarseCluster({2, 2, 2, 0}) == 2);
  CHECK(coarseCluster({0, 0, 2, 1}) == 0);  // 2-1-1: the pair wins
  CHECK(coarseCluster({1, 2, 1, 0}) == 1);
  CHECK(coarseCluster({0, 2, 0, 2}) == 2);  // 2-2
  CHECK(coarseCluster({3, 0, 1, 2}) == 3);  // 1-1-1-1
  CHECK(coarseCluster({0, 1, 2, 1}) == 1);
}

TEST_CASE("projection two levels down, as in the paper's Fig. 6", "[segment][project]") {
  // Level 2: 16 faces, children 4f..4f+3 of level-1 face f.
  const std::vector<uint8_t> level2 = {1, 1, 1, 0,   // 3 rough   -> rough
                                       0, 0, 1, 0,   // 1 rough   -> smooth
                                       0, 1, 1, 0,   // 2-2 tie   -> rough
                                       0, 0, 0, 0};  // smooth    -> smooth
  const std::vector<uint8_t> level1 = projectToCoarser(level2);
  CHECK(level1 == std::vector<uint8_t>{1, 0, 1, 0});
  CHECK(projectToCoarser(level1) == std::vector<uint8_t>{1});  // 2-2 again: rough
  const std::vector<uint8_t> mostlySmooth = {1, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 0};
  CHECK(projectToCoarser(mostlySmooth) == std::vector<uint8_t>{0, 0, 1, 0});
  CHECK(projectToCoarser(projectToCoarser(mostlySmooth)) == std::vector<uint8_t>{0});
}

TEST_CASE("projection follows the hierarchy's face numbering", "[segment][project]") {
  // Mark rough every level-2 face whose base ancestor is 3 or 7 and whose child index
  // within its level-1 parent is not 3 (so every level-1 parent has three rough children).
  const Hierarchy h = buildOf(test::icosahedron(), 2);
  std::vector<uint8_t> fine(h.faceCount(2), 0);
  for (uint32_t f = 0; f < fine.size(); ++f) {
    const uint32_t b = Hierarchy::baseAncestor(2, f);
    fine[f] = (b == 3 || b == 7) && f % 4 != 3;
  }
  const std::vector<uint8_t> level1 = projectToCoarser(fine);
  REQUIRE(level1.size() == h.faceCount(1));
  for (uint32_t f = 0; f < level1.size(); ++f) CHECK(level1[f] == ((f >> 2) == 3 || (f >> 2) == 7));
  const std::vector<uint8_t> level0 = projectToCoarser(level1);
  REQUIRE(level0.size() == h.faceCount(0));
  for (uint32_t f = 0; f < level0.size(); ++f) CHECK(level0[f] == (f == 3 || f == 7));
}
