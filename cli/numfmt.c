/* printf("%.15g") without the C library's multi-precision path: a double x = m 2^q is scaled to
 * fifteen digits exactly, as the 128-bit integer m 5^s shifted by s + q (s = 14 - X), truncated
 * to find the decimal exponent X of the exact value and rounded half to even (what printf does
 * with the exact binary value); a carry of the rounding to 10^15 moves X up, the exponent after
 * rounding, as %g defines it. Values this cannot do exactly (beyond 1e15 or below 1e-17,
 * subnormal, infinite, NaN) go to snprintf, so every output is the library's. */
#include "cli/numfmt.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

__extension__ typedef unsigned __int128 u128; /* GCC and Clang on 64-bit targets */

/* 5^0 .. 5^27, the powers that fit in 64 bits. */
/* clang-format off */
static const uint64_t P5[28] = {
    1u, 5u, 25u, 125u, 625u, 3125u, 15625u, 78125u, 390625u, 1953125u, 9765625u, 48828125u,
    244140625u, 1220703125u, 6103515625u, 30517578125u, 152587890625u, 762939453125u,
    3814697265625u, 19073486328125u, 95367431640625u, 476837158203125u, 2384185791015625u,
    11920928955078125u, 59604644775390625u, 298023223876953125u, 1490116119384765625u,
    7450580596923828125u};
/* clang-format on */

/* m 2^q 10^s truncated (*t) and rounded half to even (*d), for s in 0 .. 32 (m 5^s < 2^128
 * for m < 2^53); 0 when it does not fit in 64 bits. */
static int scaled(uint64_t m, int q, int s, uint64_t *t, uint64_t *d) {
  u128 p = (u128)m * P5[s < 27 ? s : 27];
  if (s > 27) p *= P5[s - 27];
  int sh = s + q, up = 0;
  if (sh >= 0) {
    if (sh >= 64 || (p >> (128 - sh - 1)) != 0) return 0;
    p <<= sh;
  } else {
    int r = -sh;
    if (r >= 127) return 0;
    /* the r bits shifted out, moved to the top: compared with one half without a mask */
    const u128 half = (u128)1 << 127;
    u128 rem = p << (128 - r);
    p >>= r;
    up = rem > half || (rem == half && (p & 1));
  }
  if (p >> 63) return 0;
  *t = (uint64_t)p, *d = (uint64_t)p + (uint64_t)up;
  return 1;
}

int cli_fmt_g15(double x, char *out) {
  const uint64_t LO = 100000000000000u, HI = 1000000000000000u; /* 10^14, 10^15 */
  double ax = fabs(x);
  if (x == 0.0) { /* 1 in 7 numbers of a trajectory from rest */
    int neg = signbit(x) != 0;
    memcpy(out, "-0", 3);
    if (!neg) out[0] = '0', out[1] = '\0';
    return 1 + neg;
  }
  if (!(ax >= 1e-17 && ax < 1e15)) return snprintf(out, 32, "%.15g", x);
  uint64_t bits;
  memcpy(&bits, &x, sizeof bits);
  int be = (int)((bits >> 52) & 0x7ff);
  uint64_t m = (bits & ((1ull << 52) - 1)) | (1ull << 52), d = 0;
  /* X from the binary exponent: floor(log10 2^(be - 1023)) is X or X - 1; it is
   * (e 78913) >> 18 for |e| <= 1100 (checked against exact arithmetic), an arithmetic shift
   * for e < 0 as GCC and Clang define it */
  int q = be - 1075, X = ((be - 1023) * 78913) >> 18, ok = 0;
  uint64_t t = 0;
  /* X is the decimal exponent of the exact value (the truncated digits settle it), then the
   * rounding to 15 digits may carry into a 16th: the exponent after rounding, as %g has it */
  for (int tries = 0; tries < 4 && !ok; tries++) {
    int s = 14 - X;
    if (s < 0 || s > 32 || !scaled(m, q, s, &t, &d)) return snprintf(out, 32, "%.15g", x);
    if (t >= HI)
      X++;
    else if (t < LO)
      X--;
    else
      ok = 1;
  }
  if (!ok) return snprintf(out, 32, "%.15g", x);
  if (d == HI) d = LO, X++;
  /* the digits two at a time, in 32-bit halves (d < 10^15): a fraction of the divisions */
  static const char pairs[201] =
      "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
      "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
      "8081828384858687888990919293949596979899";
  char dig[32] = {0}; /* 15 digits, and room to copy 16 bytes from any of them */
  uint32_t lo = (uint32_t)(d % 100000000u), hi = (uint32_t)(d / 100000000u);
  for (int i = 14; i > 7; i -= 2, lo /= 100)
    memcpy(dig + i - 1, pairs + 2 * (lo % 100), 2);
  for (int i = 6; i > 0; i -= 2, hi /= 100)
    memcpy(dig + i - 1, pairs + 2 * (hi % 100), 2);
  dig[0] = (char)('0' + hi);
  int nd = 15; /* significant digits without the trailing zeros */
  while (nd > 1 && dig[nd - 1] == '0')
    nd--;
  int len = 0;
  if (bits >> 63) out[len++] = '-';
  if (X < -4 || X >= 15) {
    out[len++] = dig[0];
    if (nd > 1) {
      out[len++] = '.';
      memcpy(out + len, dig + 1, (size_t)(nd - 1));
      len += nd - 1;
    }
    int ex = X < 0 ? -X : X;
    out[len++] = 'e';
    out[len++] = X < 0 ? '-' : '+';
    if (ex >= 100) out[len++] = (char)('0' + ex / 100);
    out[len++] = (char)('0' + ex / 10 % 10);
    out[len++] = (char)('0' + ex % 10);
  } else if (X >= 0) { /* fixed-size copies (out has 32 bytes): no call for a short memcpy */
    memcpy(out + len, dig, 16);
    len += X + 1;
    if (nd > X + 1) {
      out[len++] = '.';
      memcpy(out + len, dig + X + 1, 16);
      len += nd - X - 1;
    }
  } else { /* X = -1 .. -4: "0." and -X - 1 zeros */
    memcpy(out + len, "0.000", 5);
    len += 1 - X;
    memcpy(out + len, dig, 16);
    len += nd;
  }
  out[len] = '\0';
  return len;
}
