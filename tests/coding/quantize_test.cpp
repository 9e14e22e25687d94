#include <catch2/catch.hpp>

#include <cmath>

#include "coding/coding.h"
#include "coding_test_data.h"
#include "support/test_meshes.h"

using namespace patchwave;

TEST_CASE("quantize: dead zone, level weights and normal shift", "[coding][quantize]") {
  const Hierarchy h = test::hierarchyOf(test::icosahedron(), 3);
  const uint32_t n = coefficientCount(h);
  REQUIRE(n == h.vertexCount(3) - 12);
  std::vector<Vec3> d(n, Vec3::Zero());
  const uint32_t k0 = 0, k1 = h.vertexCount(1) - 12, k2 = h.vertexCount(2) - 12;
  CHECK(coefficientLevel(h, k0) == 0);
  CHECK(coefficientLevel(h, k1 - 1) == 0);
  CHECK(coefficientLevel(h, k1) == 1);
  CHECK(coefficientLevel(h, k2) == 2);
  CHECK(coefficientLevel(h, n - 1) == 2);
  d[k0] = Vec3(0.9, -0.99, 2.5);
  d[k1] = Vec3(-3.0, 3.0, -7.9);
  d[k2] = Vec3(1.0, 4.1, -8.5);
  QuantizerParams p;
  p.step = 0.5;
  p.normalShift = 2;
  auto q = quantize(h, d, p);
  REQUIRE(q.ok());
  // Level 0: w = 1; normal x4.  0.9*4/0.5 = 7.2 -> 7; -0.99/0.5 -> -1 (trunc); 5.
  CHECK(q->q[0][k0] == 7);
  CHECK(q->q[1][k0] == -1);
  CHECK(q->q[2][k0] == 5);
  // Level 1: w = 1/2.  -3*4/2/0.5 = -12; 3/2/0.5 = 3; -7.9 -> -7.9 -> -7.
  CHECK(q->q[0][k1] == -12);
  CHECK(q->q[1][k1] == 3);
  CHECK(q->q[2][k1] == -7);
  // Level 2: w = 1/4.  1*4/4/0.5 = 2; 4.1/4/0.5 = 2.05 -> 2; -8.5/2 = -4.25 -> -4.
  CHECK(q->q[0][k2] == 2);
  CHECK(q->q[1][k2] == 2);
  CHECK(q->q[2][k2] == -4);
  CHECK(q->scaled[2][k2] == Approx(-4.25));
  // The dead zone: |x| < 1 step maps to 0.
  d[k0] = Vec3(0.124, 0.49, -0.49);
  q = quantize(h, d, p);
  REQUIRE(q.ok());
  CHECK(q->q[0][k0] == 0);
  CHECK(q->q[1][k0] == 0);
  CHECK(q->q[2][k0] == 0);
}

TEST_CASE("dequantize inverts the scaling exactly", "[coding][quantize]") {
  QuantizerParams p;
  p.step = 0.001;
  p.normalShift = 3;
  // Midpoint of [q, q+1): the centre of the quantisation cell in world units.
  CHECK(dequantize(7.5, 0, 0, p) == 7.5 * 0.001 / 8);
  CHECK(dequantize(7.5, 1, 0, p) == 7.5 * 0.001);
  CHECK(dequantize(-2.5, 2, 3, p) == -2.5 * 0.001 * 8);
  CHECK(dequantize(0.0, 0, 5, p) == 0.0);
}

TEST_CASE("quantize rejects what it cannot represent", "[coding][quantize]") {
  const Hierarchy h = test::hierarchyOf(test::grid(2), 2);
  std::vector<Vec3> d(coefficientCount(h), Vec3::Zero());
  QuantizerParams p;
  CHECK_FALSE(quantize(h, std::vector<Vec3>(3), p).ok());
  p.step = 0;
  CHECK_FALSE(quantize(h, d, p).ok());
  p.step = std::nan("");
  CHECK_FALSE(quantize(h, d, p).ok());
  p.step = 1e-3;
  p.normalShift = 17;
  CHECK_FALSE(quantize(h, d, p).ok());
  p.normalShift = 2;
  d[0] = Vec3(1e6, 0, 0);
  auto q = quantize(h, d, p);
  REQUIRE_FALSE(q.ok());
  CHECK(q.status().message().find("step too small") != std::string::npos);
  d[0] = Vec3(std::nan(""), 0, 0);
  CHECK_FALSE(quantize(h, d, p).ok());
  d[0] = Vec3(1, 0, 0);
  CHECK(quantize(h, d, p).ok());
}
