/* A radix-2 decimation-in-time FFT: bit-reversal permutation, then log2(n) butterfly stages.
 * The twiddle factors of each stage come from cos and sin directly (n calls in all), not from
 * a recurrence, so their error does not grow with n and no table needs to be allocated. */
#include "core/fft.h"

#include <math.h>

#include "jounce/limits.h"

size_t jn_fft_size(size_t n) {
  size_t m = 1;
  while (m < n) {
    if (m > ((size_t)-1) / 2) return 0;
    m <<= 1;
  }
  return m;
}

int jn_fft(double complex *x, size_t n, int sign) {
  if (n == 0 || (n & (n - 1)) != 0) return -1;
  for (size_t i = 1, j = 0; i < n; i++) {
    size_t bit = n >> 1;
    for (; j & bit; bit >>= 1)
      j ^= bit;
    j |= bit;
    if (i < j) {
      double complex t = x[i];
      x[i] = x[j];
      x[j] = t;
    }
  }
  for (size_t len = 2; len <= n; len <<= 1) {
    size_t half = len >> 1;
    double step = (sign < 0 ? -2.0 : 2.0) * JN_PI / (double)len;
    for (size_t k = 0; k < half; k++) {
      double wr = cos(step * (double)k), wi = sin(step * (double)k);
      for (size_t b = k; b < n; b += len) {
        /* the product written out: C's complex multiply checks for inf and nan (__muldc3) */
        double xr = creal(x[b + half]), xi = cimag(x[b + half]);
        double complex u = x[b], v = CMPLX(xr * wr - xi * wi, xr * wi + xi * wr);
        x[b] = u + v;
        x[b + half] = u - v;
      }
    }
  }
  return 0;
}
