/* Ride and road-holding figures (jounce/ride.h). The Wk weighting applied to sampled sines,
 * 0.5 to 80 Hz, against the gain and phase of ISO 2631-1 Annex A's transfer function written
 * out here from the standard's parameters (not the library's): |H| to 1e-6; the weighting's
 * linearity and causality; RMS, vibration dose value and crest factor of sines against their
 * closed forms (A / sqrt 2, (3 A^4 T / 8)^1/4, sqrt 2); working space, dynamic load ratio and
 * time off the road on series built with known answers; bad series rejected. */
#include <complex.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "testutil.h"

static const double pi = 3.14159265358979323846;

/* ISO 2631-1 Annex A, eqs. for Hh, Hl, Ht, Hs with Wk's parameters (f1 0.4, f2 100 Hz,
 * Q1 = Q2 = 1/sqrt 2; f3 = f4 = 12.5 Hz, Q4 0.63; f5 2.37, Q5 0.91, f6 3.35, Q6 0.91; K 1),
 * each factor in the standard's normalised form. */
static double complex iso_wk(double f) {
  double complex p = 2 * pi * f * I;
  double q1 = 1 / sqrt(2.0), f1 = 0.4, f2 = 100, f3 = 12.5, f4 = 12.5, q4 = 0.63;
  double f5 = 2.37, q5 = 0.91, f6 = 3.35, q6 = 0.91;
  double complex hh = 1 / (1 + 2 * pi * f1 / (q1 * p) + cpow(2 * pi * f1 / p, 2));
  double complex hl = 1 / (1 + p / (q1 * 2 * pi * f2) + cpow(p / (2 * pi * f2), 2));
  double complex ht =
      (1 + p / (2 * pi * f3)) / (1 + p / (q4 * 2 * pi * f4) + cpow(p / (2 * pi * f4), 2));
  double complex hs = (1 + p / (q5 * 2 * pi * f5) + cpow(p / (2 * pi * f5), 2)) /
                      (1 + p / (q6 * 2 * pi * f6) + cpow(p / (2 * pi * f6), 2)) * (f5 * f5) /
                      (f6 * f6);
  return hh * hl * ht * hs;
}

/* Amplitude and phase of the component at f in x[i0 .. n-1], by least squares on cos, sin. */
static double complex fit(const double *x, long i0, long n, double f, double dt) {
  double cc = 0, ss = 0, cs = 0, xc = 0, xs = 0;
  for (long i = i0; i < n; i++) {
    double c = cos(2 * pi * f * (double)i * dt), s = sin(2 * pi * f * (double)i * dt);
    cc += c * c, ss += s * s, cs += c * s, xc += x[i] * c, xs += x[i] * s;
  }
  double det = cc * ss - cs * cs, a = (xc * ss - xs * cs) / det, b = (xs * cc - xc * cs) / det;
  return a - I * b; /* x = Re((a - i b) e^{i w t}) */
}

static void test_wk_gain(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  const double dt = 1.0 / 1024, T = 40.0;
  const long n = (long)(T / dt);
  double *a = malloc((size_t)n * sizeof *a), *aw = malloc((size_t)n * sizeof *aw);
  /* the one-third-octave centres 0.5 .. 80 Hz, and frequencies between them */
  const double f[] = {0.5,  0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0,  5.0, 6.3, 8.0, 10.0,
                      12.5, 16,   20,  25,  31.5, 40,  50,  63,  80,   0.77, 2.9, 7.3, 55.5};
  double worst = 0.0;
  for (size_t k = 0; k < sizeof f / sizeof f[0]; k++) {
    for (long i = 0; i < n; i++)
      a[i] = 0.7 * cos(2 * pi * f[k] * (double)i * dt);
    assert_int_equal(jn_ride_weight_wk(ctx, a, n, dt, aw), JN_OK);
    /* after 20 s the start transient is below e^-35; fit the steady state */
    double complex g = fit(aw, n / 2, n, f[k], dt) / 0.7, h = iso_wk(f[k]);
    double re, im;
    jn_ride_wk_response(f[k], &re, &im);
    assert_close(re, creal(h), 1e-12);
    assert_close(im, cimag(h), 1e-12);
    worst = fmax(worst, fabs(cabs(g) - cabs(h)) / cabs(h));
    assert_close(cabs(g), cabs(h), 1e-6 * cabs(h));
    assert_close(carg(g / h), 0.0, 1e-6);
  }
  print_message("Wk gain of the sampled weighting vs ISO 2631-1 Annex A: worst relative %.2g\n",
                worst);
  /* causality: an impulse 0.1 s before the end of the record. Without the zero padding the
   * response would wrap around onto the start; with it, what precedes the impulse is only the
   * ringing of the band-limited response (0.14% of its mass at 1024 Hz) */
  memset(a, 0, (size_t)n * sizeof *a);
  long at = n - 102;
  a[at] = 1.0;
  assert_int_equal(jn_ride_weight_wk(ctx, a, n, dt, aw), JN_OK);
  double before = 0.0, after = 0.0, early = 0.0;
  for (long i = 0; i < n; i++) {
    *(i < at ? &before : &after) += fabs(aw[i]);
    if (i < at - 1024) early += fabs(aw[i]); /* more than 1 s before the impulse */
  }
  print_message("impulse response before / after the impulse: %.2g, more than 1 s before: %.2g\n",
                before / after, early / after);
  assert_true(before < 5e-3 * after);
  assert_true(early < 1e-3 * after);
  free(a);
  free(aw);
  jn_ctx_free(ctx);
}

static void test_sine_figures(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  const double dt = 1.0 / 500, A = 1.3, f = 5.0, T = 200.0;
  const long n = (long)(T / dt);
  double *a = malloc((size_t)n * sizeof *a);
  for (long i = 0; i < n; i++)
    a[i] = A * sin(2 * pi * f * (double)i * dt);
  assert_close(jn_ride_rms(a, n), A / sqrt(2.0), 1e-12);
  assert_close(jn_ride_vdv(a, n, dt), pow(3 * pow(A, 4) * T / 8, 0.25), 1e-9);
  assert_close(jn_ride_crest(a, n), sqrt(2.0), 1e-12);
  /* the weighted figures of a sine faded in over its first 5 s (so that the filters' start
   * transient, which overshoots, stays small): the gain times the plain figures */
  const double tf = 5.0;
  double e2 = 0.0, e4 = 0.0;
  for (long i = 0; i < n; i++) {
    double t = (double)i * dt, w = t < tf ? 0.5 * (1 - cos(pi * t / tf)) : 1.0;
    a[i] *= w;
    e2 += a[i] * a[i] * dt;
    e4 += pow(a[i], 4) * dt;
  }
  jn_ride_comfort c;
  assert_int_equal(jn_ride_comfort_of(ctx, a, n, dt, &c), JN_OK);
  double g = cabs(iso_wk(f));
  assert_close(c.rms, sqrt(e2 / T), 1e-12);
  assert_close(c.aw, g * sqrt(e2 / T), 1e-3 * c.aw);
  assert_close(c.vdv, g * pow(e4, 0.25), 1e-3 * c.vdv);
  assert_close(c.peak, g * A, 1e-3 * g * A);
  assert_close(c.crest, c.peak / c.aw, 1e-12);
  assert_close(c.duration, T, 1e-9);
  free(a);
  jn_ctx_free(ctx);
}

static void test_travel_and_wheel(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  double U[] = {0.0, 0.02, -0.05, 0.03, 0.01};
  jn_ride_travel tr;
  assert_int_equal(jn_ride_travel_of(ctx, U, 5, &tr), JN_OK);
  assert_close(tr.min, -0.05, 0.0);
  assert_close(tr.max, 0.03, 0.0);
  assert_close(tr.max_abs, 0.05, 0.0);
  /* a dynamic load of +-1.5 x static, alternating: RMS ratio 1.5, half the time off the road */
  const double Fs = 2500.0;
  double F[100];
  for (int i = 0; i < 100; i++)
    F[i] = (i % 2 ? -1.5 : 1.5) * Fs;
  jn_ride_wheel w;
  assert_int_equal(jn_ride_wheel_of(ctx, F, 100, Fs, &w), JN_OK);
  assert_close(w.rms_ratio, 1.5, 1e-15);
  assert_close(w.off_fraction, 0.5, 0.0);
  assert_close(w.min_load, -0.5 * Fs, 1e-12);
  /* exactly zero load counts as off the road; a sine of amplitude 0.5 x static never lifts */
  F[0] = -Fs;
  for (int i = 1; i < 100; i++)
    F[i] = 0.5 * Fs * sin(2 * pi * i / 100.0);
  assert_int_equal(jn_ride_wheel_of(ctx, F, 100, Fs, &w), JN_OK);
  assert_close(w.off_fraction, 0.01, 0.0);
  jn_ctx_free(ctx);
}

static void test_bad_series(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  double x[4] = {0, 1, NAN, 2}, y[4];
  jn_ride_comfort c;
  jn_ride_wheel w;
  jn_ride_travel t;
  assert_int_equal(jn_ride_weight_wk(ctx, x, 4, 0.01, y), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "sample 2"));
  x[2] = 0.5;
  assert_int_equal(jn_ride_comfort_of(ctx, x, 0, 0.01, &c), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "no samples"));
  assert_int_equal(jn_ride_comfort_of(ctx, x, 4, -0.01, &c), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "dt"));
  assert_int_equal(jn_ride_weight_wk(ctx, x, 4, 1e-9, y), JN_ERR_INPUT); /* the padding */
  assert_int_equal(jn_ride_wheel_of(ctx, x, 4, 0.0, &w), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "static load"));
  assert_int_equal(jn_ride_travel_of(ctx, NULL, 4, &t), JN_ERR_INPUT);
  jn_ctx_free(ctx);
}

JN_TEST_MAIN(cmocka_unit_test(test_wk_gain), cmocka_unit_test(test_sine_figures),
             cmocka_unit_test(test_travel_and_wheel), cmocka_unit_test(test_bad_series))
