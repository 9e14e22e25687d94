// Reduction to [-pi/4, pi/4], then Taylor polynomials in Horner form. In the WebAssembly
// module these also replace musl's cos and sin (with their argument reduction, 2.5 KB of
// code).
#include "core/trig.h"

#include <cassert>
#include <cmath>
#include <limits>

namespace patchwave {
namespace {

constexpr double kQuarterPi = 0x1.921fb54442d18p-1;  // pi / 4, correctly rounded
constexpr int kTerms = 11;                           // x^20/20! < 1e-21 on [0, pi/4]

// Taylor coefficients 1/(2i)! (cosine) and 1/(2i+1)! (sine) with alternating signs, by
// division, so that no decimal literal has to be trusted.
struct Taylor {
  double cosine[kTerms], sine[kTerms];
  Taylor() {
    double c = 1.0, s = 1.0;
    for (int i = 0; i < kTerms; ++i) {
      cosine[i] = c;
      sine[i] = s;
      c = -c / double((2 * i + 1) * (2 * i + 2));
      s = -s / double((2 * i + 2) * (2 * i + 3));
    }
  }
};

const Taylor& taylor() {
  static const Taylor t;
  return t;
}

// c[0] + c[1] x2 + ... + c[kTerms - 1] x2^(kTerms - 1), in Horner form.
double horner(const double (&c)[kTerms], double x2) {
  double r = c[kTerms - 1];
  for (int i = kTerms - 2; i >= 0; --i) r = c[i] + x2 * r;
  return r;
}

// cos x and sin x for |x| <= pi/4 (even and odd polynomials).
double cosSmall(double x) { return horner(taylor().cosine, x * x); }
double sinSmall(double x) { return x * horner(taylor().sine, x * x); }

// pi/2 in three parts (fdlibm's): the first two have 33 significant bits, so k times
// either is exact for |k| < 2^20, and x - k pi/2 loses nothing to cancellation.
constexpr double kHalfPi1 = 0x1.921fb544p+0;
constexpr double kHalfPi2 = 0x1.0b4611a6p-34;
constexpr double kHalfPi3 = 0x1.3198a2e037073p-69;
constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;

// x = k pi/2 + r with |r| <= pi/4 (a little more at a rounding boundary); false out of range.
bool reduce(double x, int64_t* k, double* r) {
  if (!(std::abs(x) < 0x1p19)) return false;
  const double q = x * kTwoOverPi;
  *k = int64_t(q < 0 ? q - 0.5 : q + 0.5);
  const double kd = double(*k);
  *r = ((x - kd * kHalfPi1) - kd * kHalfPi2) - kd * kHalfPi3;
  return true;
}

// cos(k pi/2 + r) for |r| <= pi/4, k taken mod 4 (two's complement: k & 3 is that for
// negative k too).
double cosOfQuadrant(int64_t k, double r) {
  switch (k & 3) {
    case 0:
      return cosSmall(r);
    case 1:
      return -sinSmall(r);
    case 2:
      return -cosSmall(r);
    default:
      return sinSmall(r);
  }
}

}  // namespace

double cosTwoPiFraction(int64_t numerator, int64_t denominator) {
  assert(denominator > 0 && denominator <= (int64_t(1) << 40));
  int64_t n = numerator % denominator;
  if (n < 0) n += denominator;
  // The angle is (pi/4) * q / d with q = 8n in [0, 8d): fold it by the symmetries of cos
  // into [0, d] while keeping q an exact integer.
  const int64_t d = denominator;
  int64_t q = 8 * n;
  if (q > 4 * d) q = 8 * d - q;  // cos(2 pi - x) = cos x
  double sign = 1.0;
  if (q > 2 * d) {  // cos(pi - x) = -cos x
    q = 4 * d - q;
    sign = -1.0;
  }
  if (q > d) {  // cos(pi/2 - x) = sin x
    const double x = kQuarterPi * (double(2 * d - q) / double(d));
    return sign * sinSmall(x);
  }
  const double x = kQuarterPi * (double(q) / double(d));
  return sign * cosSmall(x);
}

double cosine(double x) {
  int64_t k = 0;
  double r = 0;
  if (!reduce(x, &k, &r)) return std::numeric_limits<double>::quiet_NaN();
  return cosOfQuadrant(k, r);
}

double sine(double x) {
  int64_t k = 0;
  double r = 0;
  if (!reduce(x, &k, &r)) return std::numeric_limits<double>::quiet_NaN();
  return cosOfQuadrant(k + 3, r);  // sin x = cos(x - pi/2)
}

}  // namespace patchwave
