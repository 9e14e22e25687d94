#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "wavelet/transform.h"

using namespace patchwave;

TEST_CASE("modified Butterfly weights", "[wavelet][weights]") {
  std::vector<double> s(32);
  modifiedButterflyWeights(3, s.data());
  CHECK(s[0] == 5.0 / 12);
  CHECK(s[1] == -1.0 / 12);
  CHECK(s[2] == -1.0 / 12);
  modifiedButterflyWeights(4, s.data());
  CHECK(s[0] == 3.0 / 8);
  CHECK(s[1] == 0.0);
  CHECK(s[2] == -1.0 / 8);
  CHECK(s[3] == 0.0);
  modifiedButterflyWeights(5, s.data());
  CHECK(std::abs(s[0] - 0.35) <= 1e-16);  // (1/4 + 1 + 1/2) / 5

  for (size_t k = 3; k <= 20; ++k) {
    INFO("valence " << k);
    modifiedButterflyWeights(k, s.data());
    double sum = kButterflyCenterWeight;
    for (size_t j = 0; j < k; ++j) sum += s[j];
    CHECK(std::abs(sum - 1.0) <= 1e-15);
    for (size_t j = 1; j < k; ++j) CHECK(s[j] == s[k - j]);  // mirror-symmetric ring
    if (k >= 5)
      for (size_t j = 0; j < k; ++j) {
        const double t = 2 * M_PI * double(j) / double(k);
        CHECK(std::abs(s[j] - (0.25 + std::cos(t) + 0.5 * std::cos(2 * t)) / double(k)) <= 1e-15);
      }
    // On a planar regular ring around the origin the stencil gives the edge's midpoint:
    // the linear precision the modified scheme is built for.
    double x = 0, y = 0;
    for (size_t j = 0; j < k; ++j) {
      const double t = 2 * M_PI * double(j) / double(k);
      x += s[j] * std::cos(t);
      y += s[j] * std::sin(t);
    }
    CHECK(std::abs(x - 0.5) <= 1e-15);
    CHECK(std::abs(y) <= 1e-15);
  }
}

TEST_CASE("prediction scratch caches the weights of every valence", "[wavelet][weights]") {
  PredictionScratch scratch;
  std::vector<double> expected(64);
  for (size_t k : {7u, 3u, 20u, 5u, 7u, 12u, 4u, 33u, 3u}) {
    modifiedButterflyWeights(k, expected.data());
    const double* w = scratch.butterflyWeights(k);
    for (size_t j = 0; j < k; ++j) CHECK(w[j] == expected[j]);
  }
  // A smaller request reuses the buffer: no allocation once warm.
  uint32_t* ring = scratch.ring(1, 100);
  CHECK(scratch.ring(1, 10) == ring);
  CHECK(scratch.ring(1, 100) == ring);
}
