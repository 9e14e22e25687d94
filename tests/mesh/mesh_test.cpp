#include <catch2/catch.hpp>

#include "patchwave/mesh.h"
#include "support/test_meshes.h"

using namespace patchwave;

TEST_CASE("bounding box of a cube and of nothing", "[mesh]") {
  const Box3 box = boundingBox(test::cube(2.0).positions);
  CHECK(box.min == Vec3(0, 0, 0));
  CHECK(box.max == Vec3(2, 2, 2));
  CHECK(box.diagonal() == Approx(std::sqrt(12.0)));
  CHECK(boundingBox({}).empty());
  CHECK(boundingBox({}).diagonal() == 0.0);
}

TEST_CASE("sameFaces ignores order and rotation, not orientation", "[mesh]") {
  const std::vector<Triangle> a = {{0, 1, 2}, {2, 1, 3}};
  CHECK(sameFaces(a, {}, {{1, 3, 2}, {1, 2, 0}}));
  CHECK_FALSE(sameFaces(a, {}, {{0, 2, 1}, {2, 1, 3}}));  // one face flipped
  CHECK_FALSE(sameFaces(a, {}, {{0, 1, 2}}));
  CHECK(sameFaces(a, {3, 2, 1, 0}, {{3, 2, 1}, {1, 2, 0}}));
  CHECK_FALSE(sameFaces(a, {0, 1}, a));  // map too short
}
