// Cosine and sine computed identically on every platform: libm's may differ in the last
// bit between glibc and the WebAssembly libc, and what the decoder computes from them
// (Butterfly weights, the normal cones of seams) must be the same bits natively and in
// WebAssembly. Only +, -, * and / on doubles, and conversions to integers.
#pragma once

#include <cstdint>

namespace patchwave {

// cos(2 pi numerator / denominator), denominator in 1 .. 2^40. The angle is reduced
// exactly, in integers; within 1e-15 of the exact value, exact at quarter turns.
double cosTwoPiFraction(int64_t numerator, int64_t denominator);

// cos x and sin x for |x| < 2^19 (the callers' angles are a few pi at most), within
// 2e-16 of the exact values; NaN beyond that range or for NaN.
double cosine(double x);
double sine(double x);

}  // namespace patchwave
