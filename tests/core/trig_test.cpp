#include <catch2/catch.hpp>

#include <cmath>

#include "core/trig.h"

using namespace patchwave;

TEST_CASE("deterministic cos agrees with std::cos", "[core][trig]") {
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

TEST_CASE("cosine and sine agree with long double over the angles of a few turns", "[core][trig]") {
  const long double pi = 3.141592653589793238462643383279503L;
  double worstCos = 0, worstSin = 0;
  for (int i = -20000; i <= 20000; ++i) {
    const double x = double(i) * 1e-3 * 1.0000001;  // -20 .. 20 rad, off the grid of pi/4
    worstCos = std::max(worstCos, double(std::abs((long double)cosine(x) - std::cos((long double)x))));
    worstSin = std::max(worstSin, double(std::abs((long double)sine(x) - std::sin((long double)x))));
  }
  CHECK(worstCos <= 3e-16);
  CHECK(worstSin <= 3e-16);
  // Near the multiples of pi/2, where the reduction cancels most: still within an ulp of
  // the value's own size.
  for (int k = -8; k <= 8; ++k) {
    const double x = double(k * pi / 2);
    const long double exactSin = std::sin((long double)x), exactCos = std::cos((long double)x);
    CHECK(std::abs((long double)sine(x) - exactSin) <= 1e-16L + 1e-15L * std::abs(exactSin));
    CHECK(std::abs((long double)cosine(x) - exactCos) <= 1e-16L + 1e-15L * std::abs(exactCos));
  }
  CHECK(cosine(0) == 1.0);
  CHECK(sine(0) == 0.0);
  CHECK(sine(-0.5) == -sine(0.5));
  CHECK(cosine(-0.5) == cosine(0.5));
  // Out of range and NaN give NaN, not a wrong value.
  CHECK(std::isnan(cosine(1e6)));
  CHECK(std::isnan(sine(-1e6)));
  CHECK(std::isnan(cosine(std::nan(""))));
}
