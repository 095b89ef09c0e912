/* Scalar figures of one analysis (jounce/figures.h): the transmissibility peaks of the
 * linearised twin, the backbone's shift at an amplitude, an NNM's frequency and accuracy at an
 * amplitude, and one frequency-response curve's amplitude error against another. They are the
 * result columns of `jounce sweep`'s jobs and of jounce.sweep, and the ROM error of `jounce frc
 * --method rom` and jounce.frc(method="rom"), kept here so that the command line and the
 * binding compute them once. */
#include "jounce/figures.h"

#include <math.h>
#include <stdlib.h>

#include "jounce/limits.h"
#include "jounce/modes.h"
#include "jounce/nnm.h"
#include "jounce/skeleton.h"

/* |X_i / R| of coordinate i at frequency f (Hz) from a unit sine road; re holds 2 * 2 ndof. */
static int tr_at(jn_ctx *ctx, const jn_mech *m, double f, int i, double *re, double *h) {
  int n = jn_mech_ndof(m);
  jn_forcing fo = {JN_FORCING_ROAD, 1.0, f, 0, 0.0};
  int status = jn_frc_linear(ctx, m, &fo, re, re + 2 * n);
  *h = hypot(re[i], re[2 * n + i]);
  return status;
}

int jn_fig_transmissibility(jn_ctx *ctx, const jn_mech *m, double *peak, double *peak_hz) {
  int n = jn_mech_ndof(m), status = JN_OK;
  const double f0 = JN_FIG_TR_F0, f1 = JN_FIG_TR_F1;
  if (jn_mech_n_road_elements(m) == 0)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "the model has no element on the road (a network says between = MASS road)");
  double *H = calloc((size_t)JN_FIG_TR_POINTS * (size_t)n, sizeof *H);
  double *re = calloc(4 * (size_t)n, sizeof *re);
  if (!H || !re) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  /* every coordinate's response comes from one complex solve per frequency */
  jn_forcing fo = {JN_FORCING_ROAD, 1.0, f0, 0, 0.0};
  for (int k = 0; k < JN_FIG_TR_POINTS && status == JN_OK; k++) {
    fo.frequency = f0 * pow(f1 / f0, (double)k / (JN_FIG_TR_POINTS - 1));
    if ((status = jn_frc_linear(ctx, m, &fo, re, re + 2 * n)) != JN_OK) goto cleanup;
    for (int i = 0; i < n; i++)
      H[(size_t)k * n + i] = hypot(re[i], re[2 * n + i]);
  }
  double dl = log(f1 / f0) / (JN_FIG_TR_POINTS - 1), g = 0.5 * (sqrt(5.0) - 1);
  for (int i = 0; i < n && status == JN_OK; i++) {
    int b = 0;
    for (int k = 1; k < JN_FIG_TR_POINTS; k++)
      if (H[(size_t)k * n + i] > H[(size_t)b * n + i]) b = k;
    /* golden-section search of the exact |X_i| on the grid cells around the best point */
    double lo = log(f0) + (b > 0 ? b - 1 : 0) * dl;
    double hi = log(f0) + (b < JN_FIG_TR_POINTS - 1 ? b + 1 : b) * dl;
    double best = H[(size_t)b * n + i], fbest = f0 * exp(b * dl);
    for (int it = 0; it < 80 && hi - lo > 1e-13 && status == JN_OK; it++) {
      double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo), h1, h2 = 0.0;
      status = tr_at(ctx, m, exp(x1), i, re, &h1);
      if (status == JN_OK) status = tr_at(ctx, m, exp(x2), i, re, &h2);
      if (h1 > h2)
        hi = x2;
      else
        lo = x1;
      if (fmax(h1, h2) > best) best = fmax(h1, h2), fbest = h1 > h2 ? exp(x1) : exp(x2);
    }
    peak[i] = best, peak_hz[i] = fbest;
  }

cleanup:
  free(H);
  free(re);
  return status;
}

int jn_fig_skeleton_at(jn_ctx *ctx, const jn_mech *m, int nnm, double amp, jn_integrator integrator,
                       double rtol, double atol, jn_fig_skeleton *out) {
  jn_skeleton *sk = NULL;
  jn_modes *md = NULL;
  jn_skel_opts o;
  jn_skel_opts_default(&o);
  o.nnm = nnm;
  o.amp_max = amp;
  o.n_points = JN_FIG_SKEL_POINTS;
  o.integrator = integrator;
  o.rtol = rtol;
  o.atol = atol;
  int status;
  if ((status = jn_skeleton_create(ctx, m, JN_SKEL_SHOOTING, &o, &sk)) != JN_OK ||
      (status = jn_modes_undamped(ctx, m, &md)) != JN_OK)
    goto cleanup;
  int last = jn_skeleton_n_points(sk) - 1;
  if (last < 0 || !(fabs(jn_skeleton_amp(sk, last) - amp) <= 1e-12 * amp)) {
    status = jn_fail(ctx, JN_ERR_SOLVER, "the backbone stops short of amp %g: %s", amp,
                     jn_skeleton_stop(sk)[0] ? jn_skeleton_stop(sk) : "no orbit");
    goto cleanup;
  }
  out->f_linear_hz = jn_modes_frequency_hz(md, nnm - 1);
  out->f_hz = jn_skeleton_freq_hz(sk, last);
  out->relative_shift = out->f_hz / out->f_linear_hz - 1;
  out->floquet_max = 0.0;
  out->n_unstable = 0;
  for (int i = 0; i <= last; i++) {
    out->floquet_max = fmax(out->floquet_max, jn_skeleton_floquet_max(sk, i));
    out->n_unstable += jn_skeleton_stable(sk, i) == 0;
  }

cleanup:
  jn_modes_free(md);
  jn_skeleton_free(sk);
  return status;
}

/* The figures of nn, which the caller created with status `status` (freed here either way). */
static int fig_nnm(jn_ctx *ctx, int status, jn_nnm *nn, double amp, jn_fig_nnm *out) {
  jn_nnm_check_result chk;
  double re, im;
  if (status != JN_OK || (status = jn_nnm_check(ctx, nn, amp, JN_FIG_NNM_PERIODS, &chk)) != JN_OK)
    goto cleanup;
  jn_nnm_lambda(nn, 0, &re, &im);
  double w = hypot(re, im);
  out->frequency_hz = w / (2 * JN_PI);
  out->zeta = w > 0 ? -re / w : 0.0;
  out->master = jn_nnm_master(nn, 0);
  out->residual = chk.residual;
  out->drift = chk.drift;
  out->max_delta = chk.max_delta;

cleanup:
  jn_nnm_free(nn);
  return status;
}

int jn_fig_nnm_at(jn_ctx *ctx, const jn_mech *m, int branch, int nnm, int order, double amp,
                  jn_fig_nnm *out) {
  jn_nnm *nn = NULL;
  int status = jn_nnm_create(ctx, m, branch, nnm, -1, order, &nn);
  return fig_nnm(ctx, status, nn, amp, out);
}

int jn_fig_nnm_at_bits(jn_ctx *ctx, const jn_mech *m, const jn_bits *branch, int nnm, int order,
                       double amp, jn_fig_nnm *out) {
  jn_nnm *nn = NULL;
  int status = jn_nnm_create_bits(ctx, m, branch, nnm, -1, order, &nn);
  return fig_nnm(ctx, status, nn, amp, out);
}

static int peak_of(const jn_frc *c) {
  int k = 0;
  for (int i = 1; i < jn_frc_n_points(c); i++)
    if (jn_frc_amplitude(c, i) > jn_frc_amplitude(c, k)) k = i;
  return k;
}

static double param_at(const jn_frc *c, jn_frc_param param, int i) {
  return param == JN_FRC_FREQUENCY ? jn_frc_frequency(c, i) : jn_frc_forcing_amplitude(c, i);
}

void jn_fig_curve_compare(const jn_frc *ref, const jn_frc *c, jn_frc_param param,
                          jn_fig_curve_error *e) {
  int ns = jn_frc_n_points(ref), nc = jn_frc_n_points(c);
  *e = (jn_fig_curve_error){0.0, NAN, 0.0, NAN, 0, 0, NAN, NAN, NAN, NAN};
  double band = ns > 0 ? jn_frc_amplitude(ref, peak_of(ref)) / sqrt(2.0) : INFINITY;
  for (int i = 0; i < nc; i++) {
    double best = INFINITY, As = NAN, x = param_at(c, param, i), y = jn_frc_amplitude(c, i);
    for (int j = 0; j + 1 < ns; j++) {
      double a = param_at(ref, param, j), b = param_at(ref, param, j + 1);
      if (!((x - a) * (x - b) <= 0) || a == b) continue;
      double s = (x - a) / (b - a), ya = jn_frc_amplitude(ref, j);
      double A = ya + s * (jn_frc_amplitude(ref, j + 1) - ya), rel = fabs(y - A) / fabs(A);
      if (rel < best) best = rel, As = A;
    }
    if (!isfinite(best)) continue;
    e->compared++;
    if (best > e->worst) e->worst = best, e->at = x;
    if (!(As >= band)) continue;
    e->compared_near++;
    if (best > e->near) e->near = best, e->at_near = x;
  }
  if (ns > 0 && nc > 0) {
    int ps = peak_of(ref), pc = peak_of(c);
    e->peak_ref = jn_frc_amplitude(ref, ps), e->at_peak_ref = param_at(ref, param, ps);
    e->peak = jn_frc_amplitude(c, pc), e->at_peak = param_at(c, param, pc);
  }
}
