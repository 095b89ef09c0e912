/* The discrete Fourier transform that the road synthesis (models/road.c) and the ride
 * weighting (analysis/ride.c) share: an in-place radix-2 transform on complex doubles. Private
 * to the library. It allocates nothing and keeps no tables, so it is safe on any thread, and
 * its result depends only on IEEE arithmetic and the C library's cos and sin: a seeded road is
 * the same on every machine and at every thread count. */
#ifndef JOUNCE_CORE_FFT_H
#define JOUNCE_CORE_FFT_H

#include <complex.h>
#include <stddef.h>

/* x[k] = sum_j x[j] exp(sign 2 pi i j k / n) for n a power of two (sign -1 forward, +1
 * inverse, unscaled). Returns 0, or -1 when n is not a power of two. */
int jn_fft(double complex *x, size_t n, int sign);
/* The smallest power of two >= n (n >= 1), or 0 when that does not fit a size_t. */
size_t jn_fft_size(size_t n);

#endif
