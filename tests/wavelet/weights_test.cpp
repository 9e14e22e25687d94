#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "wavelet/transform.h"

using namespace patchwave;

TEST_CASE("deterministic cos agrees with std::cos", "[wavelet][weights]") {
  double worst = 0, worstLong = 0;
  for (int64_t d = 1; d <= 97; ++d)
    for (int64_t n = 0; n < d; ++n) {
      const double mine = cosTwoPiFraction(n, d);
      // std::cos gets the angle folded into [0, pi]: a rounded argument near 2 pi would
      // cost it an ulp of 2 pi, more than the tolerance.
      const int64_t folded = 2 * n > d ? d - n : n;
      worst = std::max(worst, std::abs(mine - std::cos(2 * M_PI * double(folded) / double(d))));
      const long double exact = std::cos(2.0L * 3.141592653589793238462643383279503L * n / d);
      worstLong = std::max(worstLong, double(std::abs((long double)mine - exact)));
    }
  CHECK(worst <= 1e-15);
  CHECK(worstLong <= 1e-15);
  CHECK(worstLong <= 3e-16);  // about an ulp of 1

  // Quarter turns are exact; the reduction is exact, so equal angles give equal bits.
  CHECK(cosTwoPiFraction(0, 7) == 1.0);
  CHECK(cosTwoPiFraction(1, 4) == 0.0);
  CHECK(cosTwoPiFraction(2, 4) == -1.0);
  CHECK(cosTwoPiFraction(3, 4) == 0.0);
  CHECK(std::abs(cosTwoPiFraction(1, 6) - 0.5) <= 1e-16);
  CHECK(std::abs(cosTwoPiFraction(1, 8) - std::sqrt(0.5)) <= 2e-16);
  for (int64_t d = 1; d <= 40; ++d)
    for (int64_t n = 0; n < d; ++n) {
      CHECK(cosTwoPiFraction(-n, d) == cosTwoPiFraction(n, d));
      CHECK(cosTwoPiFraction(n + 3 * d, d) == cosTwoPiFraction(n, d));
      CHECK(cosTwoPiFraction(d - n, d) == cosTwoPiFraction(n, d));
      CHECK(cosTwoPiFraction(2 * n, 2 * d) == cosTwoPiFraction(n, d));
    }
}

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
