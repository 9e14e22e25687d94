#include <catch2/catch.hpp>

#include <algorithm>

#include "coding/draco_base.h"
#include "support/test_meshes.h"

using namespace patchwave;

TEST_CASE("Draco base: decoded order mapped back, error within the quantisation step", "[coding][draco]") {
  const TriMesh base = test::uvSphere(12, 17);
  for (int bits : {10, 16, 24}) {
    auto encoded = encodeBaseMesh(base, {bits, 0});
    REQUIRE(encoded.ok());
    REQUIRE(encoded->decoded.positions.size() == base.positions.size());
    // The map is a permutation.
    std::vector<uint32_t> sorted = encoded->originalVertex;
    std::sort(sorted.begin(), sorted.end());
    for (uint32_t i = 0; i < sorted.size(); ++i) CHECK(sorted[i] == i);
    const double step = 2.0 / double((1u << bits) - 1);  // extent 2 of the unit sphere
    for (size_t d = 0; d < base.positions.size(); ++d)
      CHECK((encoded->decoded.positions[d] - base.positions[encoded->originalVertex[d]]).lpNorm<Eigen::Infinity>() <=
            0.5 * step + 3e-7);  // plus float32 rounding on the way in and out
    auto again = decodeBaseMesh(encoded->bytes.data(), encoded->bytes.size());
    REQUIRE(again.ok());
    CHECK(again->positions == encoded->decoded.positions);
    CHECK(again->triangles == encoded->decoded.triangles);
  }
}

TEST_CASE("Draco base: bad input and bad bytes", "[coding][draco]") {
  CHECK_FALSE(encodeBaseMesh(test::icosahedron(), {4, 0}).ok());
  const uint8_t junk[16] = {'D', 'R', 'A', 'C', 'O', 9, 9, 9};
  auto bad = decodeBaseMesh(junk, sizeof junk);
  REQUIRE_FALSE(bad.ok());
  CHECK_THAT(bad.status().message(), Catch::Contains("Draco"));
  CHECK_FALSE(decodeBaseMesh(junk, 0).ok());
}

namespace {

void checkPermutation(const EncodedBaseMesh& encoded, const TriMesh& base) {
  std::vector<uint32_t> sorted = encoded.originalVertex;
  std::sort(sorted.begin(), sorted.end());
  for (uint32_t i = 0; i < sorted.size(); ++i) CHECK(sorted[i] == i);
  CHECK(sameFaces(encoded.decoded.triangles, encoded.originalVertex, base.triangles));
}

}  // namespace

TEST_CASE("Draco base: copies of a place are told apart by their faces", "[coding][draco]") {
  const TriMesh base = test::touchingIcosahedra(0.0);
  REQUIRE(base.positions[12] == base.positions[3]);
  auto encoded = encodeBaseMesh(base, {12, 0});
  REQUIRE(encoded.ok());
  checkPermutation(*encoded, base);
  CHECK(encoded->mergedVertices == 0);  // they were at one place before
}

TEST_CASE("Draco base: vertices closer than a step are matched, and counted as merged", "[coding][draco]") {
  const TriMesh base = test::touchingIcosahedra(1e-5);
  auto coarse = encodeBaseMesh(base, {12, 0});
  REQUIRE(coarse.ok());
  checkPermutation(*coarse, base);
  CHECK(coarse->mergedVertices == 1);
  auto fine = encodeBaseMesh(base, {24, 0});
  REQUIRE(fine.ok());
  checkPermutation(*fine, base);
  CHECK(fine->mergedVertices == 0);
}
