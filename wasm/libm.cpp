// What the module takes from libm, trimmed. musl's cos and sin reduce an argument of
// 2^20 pi/2 or more with __rem_pio2_large, whose table of 2/pi (690 words of 24 bits,
// enough for long double's largest arguments) and code were 5 KB of the module, 3.5 KB of
// its gzip. Every argument they get here is an angle of a few pi at most (the normal
// cones of index_codes.cpp: acos results and sums of them), so that reduction never runs:
// this definition takes the place of musl's and traps if it ever does. cos and sin
// themselves stay musl's, bit for bit.
extern "C" int __rem_pio2_large(double*, double*, int, int, int) { __builtin_trap(); }
