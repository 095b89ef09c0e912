/* Ride comfort and road-holding figures on sampled series (jounce/ride.h). The Wk weighting
 * is applied in the frequency domain, not by a bilinear-transformed recursive filter: the
 * product with the analog H at every frequency of the transform has the standard's gain and
 * phase exactly (a bilinear filter matches it only at its pre-warped frequencies, and its
 * 100 Hz band limit folds onto the Nyquist frequency at ordinary sampling rates), and the
 * zero padding makes the circular product the causal analog filter started from rest. */
#include "jounce/ride.h"

#include <complex.h>
#include <math.h>
#include <string.h>

#include "core/fft.h"
#include "jounce/limits.h"

/* ISO 2631-1 Annex A, Wk: band limits f1, f2 (Q1 = Q2 = 1/sqrt 2), a-v transition f3, f4,
 * Q4, upward step f5, Q5, f6, Q6 (design notes, "ISO 2631-1 Wk"); gain K = 1. */
#define WK_F1 0.4
#define WK_F2 100.0
#define WK_Q1 0.70710678118654752440
#define WK_F3 12.5
#define WK_F4 12.5
#define WK_Q4 0.63
#define WK_F5 2.37
#define WK_Q5 0.91
#define WK_F6 3.35
#define WK_Q6 0.91

static double complex wk(double f) {
  double complex s = I * 2.0 * JN_PI * f;
  double w1 = 2 * JN_PI * WK_F1, w2 = 2 * JN_PI * WK_F2, w3 = 2 * JN_PI * WK_F3;
  double w4 = 2 * JN_PI * WK_F4, w5 = 2 * JN_PI * WK_F5, w6 = 2 * JN_PI * WK_F6;
  double complex hh = s * s / (s * s + w1 / WK_Q1 * s + w1 * w1);
  double complex hl = w2 * w2 / (s * s + w2 / WK_Q1 * s + w2 * w2);
  double complex ht = (1.0 + s / w3) / (1.0 + s / (WK_Q4 * w4) + s * s / (w4 * w4));
  double complex hs = (s * s + w5 / WK_Q5 * s + w5 * w5) / (s * s + w6 / WK_Q6 * s + w6 * w6);
  return hh * hl * ht * hs;
}

void jn_ride_wk_response(double f, double *re, double *im) {
  double complex h = wk(f);
  *re = creal(h);
  *im = cimag(h);
}

/* The checks every series function makes: a length, a step, finite samples. */
static int check_series(jn_ctx *ctx, const char *what, const double *x, long n, double dt) {
  if (!x || n < 1) return jn_fail(ctx, JN_ERR_INPUT, "%s: no samples", what);
  if (!(dt > 0) || !isfinite(dt))
    return jn_fail(ctx, JN_ERR_INPUT, "%s: the sampling step dt = %g must be positive", what, dt);
  for (long i = 0; i < n; i++)
    if (!isfinite(x[i])) return jn_fail(ctx, JN_ERR_INPUT, "%s: sample %ld is not finite", what, i);
  return JN_OK;
}

int jn_ride_weight_wk(jn_ctx *ctx, const double *a, long n, double dt, double *aw) {
  int status = check_series(ctx, "Wk weighting", a, n, dt);
  if (status != JN_OK) return status;
  double pad = ceil(JN_RIDE_WK_SETTLE_S / dt);
  if (!((double)n + pad <= (double)JN_RIDE_MAX_FFT))
    return jn_fail(ctx, JN_ERR_INPUT,
                   "Wk weighting: %ld samples and %.0f of padding exceed the transform's %ld", n,
                   pad, (long)JN_RIDE_MAX_FFT);
  size_t m = jn_fft_size((size_t)n + (size_t)pad);
  double complex *x = jn_calloc(ctx, m, sizeof *x);
  if (!x) return JN_ERR_NOMEM;
  for (long i = 0; i < n; i++)
    x[i] = a[i];
  jn_fft(x, m, -1);
  double df = 1.0 / ((double)m * dt);
  x[0] *= creal(wk(0.0)); /* 0: the high-pass removes the mean */
  for (size_t k = 1; k < m / 2; k++) {
    double complex h = wk((double)k * df);
    x[k] *= h;
    x[m - k] *= conj(h);
  }
  x[m / 2] *= creal(wk(0.5 / dt)); /* the Nyquist bin is its own mirror: keep it real */
  jn_fft(x, m, +1);
  for (long i = 0; i < n; i++)
    aw[i] = creal(x[i]) / (double)m;
  jn_dealloc(ctx, x);
  return JN_OK;
}

double jn_ride_rms(const double *x, long n) {
  double s = 0.0;
  for (long i = 0; i < n; i++)
    s += x[i] * x[i];
  return n > 0 ? sqrt(s / (double)n) : NAN;
}

double jn_ride_vdv(const double *x, long n, double dt) {
  double s = 0.0;
  for (long i = 0; i < n; i++)
    s += (x[i] * x[i]) * (x[i] * x[i]);
  return n > 0 ? pow(s * dt, 0.25) : NAN;
}

double jn_ride_crest(const double *x, long n) {
  double peak = 0.0;
  for (long i = 0; i < n; i++)
    peak = fmax(peak, fabs(x[i]));
  return peak / jn_ride_rms(x, n);
}

int jn_ride_comfort_of(jn_ctx *ctx, const double *a, long n, double dt, jn_ride_comfort *out) {
  memset(out, 0, sizeof *out);
  int status = check_series(ctx, "ride comfort", a, n, dt);
  if (status != JN_OK) return status;
  double *aw = jn_calloc(ctx, (size_t)n, sizeof *aw);
  if (!aw) return JN_ERR_NOMEM;
  if ((status = jn_ride_weight_wk(ctx, a, n, dt, aw)) == JN_OK) {
    out->rms = jn_ride_rms(a, n);
    out->aw = jn_ride_rms(aw, n);
    out->vdv = jn_ride_vdv(aw, n, dt);
    out->crest = jn_ride_crest(aw, n);
    out->peak = out->crest * out->aw;
    out->duration = (double)n * dt;
  }
  jn_dealloc(ctx, aw);
  return status;
}

int jn_ride_travel_of(jn_ctx *ctx, const double *U, long n, jn_ride_travel *out) {
  memset(out, 0, sizeof *out);
  int status = check_series(ctx, "working space", U, n, 1.0);
  if (status != JN_OK) return status;
  out->min = out->max = U[0];
  for (long i = 1; i < n; i++) {
    out->min = fmin(out->min, U[i]);
    out->max = fmax(out->max, U[i]);
  }
  out->max_abs = fmax(fabs(out->min), fabs(out->max));
  return JN_OK;
}

int jn_ride_wheel_of(jn_ctx *ctx, const double *dyn_load, long n, double static_load,
                     jn_ride_wheel *out) {
  memset(out, 0, sizeof *out);
  int status = check_series(ctx, "tyre load", dyn_load, n, 1.0);
  if (status != JN_OK) return status;
  if (!(static_load > 0) || !isfinite(static_load))
    return jn_fail(ctx, JN_ERR_INPUT, "tyre load: the static load %g N must be positive",
                   static_load);
  long off = 0;
  out->min_load = static_load + dyn_load[0];
  for (long i = 0; i < n; i++) {
    double total = static_load + dyn_load[i];
    out->min_load = fmin(out->min_load, total);
    off += total <= 0.0;
  }
  out->rms_ratio = jn_ride_rms(dyn_load, n) / static_load;
  out->off_fraction = (double)off / (double)n;
  return JN_OK;
}

int jn_ride_psd(jn_ctx *ctx, const double *x, long n, double dt, long seg, double *psd,
                long *n_seg) {
  int status = check_series(ctx, "PSD", x, n, dt);
  if (status != JN_OK) return status;
  if (seg < 2 || seg > n || jn_fft_size((size_t)seg) != (size_t)seg)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "PSD: a segment of %ld samples must be a power of two >= 2 "
                   "and at most the record's %ld",
                   seg, n);
  double complex *w = jn_calloc(ctx, (size_t)seg, sizeof *w);
  if (!w) return JN_ERR_NOMEM;
  double u = 0.0; /* the window's power, sum of w^2 */
  for (long j = 0; j < seg; j++) {
    double h = 0.5 - 0.5 * cos(2.0 * JN_PI * (double)j / (double)seg);
    u += h * h;
  }
  long half = seg / 2, count = 0;
  for (long k = 0; k <= half; k++)
    psd[k] = 0.0;
  for (long start = 0; start + seg <= n; start += half, count++) {
    for (long j = 0; j < seg; j++)
      w[j] = x[start + j] * (0.5 - 0.5 * cos(2.0 * JN_PI * (double)j / (double)seg));
    jn_fft(w, (size_t)seg, -1);
    for (long k = 0; k <= half; k++) {
      double p = creal(w[k]) * creal(w[k]) + cimag(w[k]) * cimag(w[k]);
      psd[k] += (k == 0 || k == half ? 1.0 : 2.0) * p * dt / u;
    }
  }
  for (long k = 0; k <= half; k++)
    psd[k] /= (double)count;
  if (n_seg) *n_seg = count;
  jn_dealloc(ctx, w);
  return JN_OK;
}
