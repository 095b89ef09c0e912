/* Where a shooting curve starts (jn_frc_create_start): from the linear response, from the
 * attractor a long run from rest reaches (a subharmonic one too), or from the first period
 * doubling of the curve of half the period, onto the branch that leaves it. `jounce frc
 * --start` and jounce.frc(start=) both start here, so they follow the same branch. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "jounce/frc.h"

int jn_frc_create_start(jn_ctx *ctx, const jn_mech *m, const jn_forcing *f, const jn_frc_opts *o,
                        jn_frc_start start, int periods, jn_frc **out, double *pd_at) {
  int status, N = 2 * jn_mech_ndof(m);
  *out = NULL;
  if (pd_at) *pd_at = NAN;
  if (periods <= 0) periods = JN_FRC_SEED_PERIODS;
  if (start == JN_FRC_START_LINEAR) return jn_frc_create(ctx, m, f, o, out);
  if (start == JN_FRC_START_PD && (o->period < 2 || o->period % 2))
    return jn_fail(ctx, JN_ERR_INPUT,
                   "start pd: needs an even period K (the period-K/2 curve doubles onto it)");
  double *y = calloc(2 * (size_t)N, sizeof *y), *dir = y + N;
  jn_frc *base = NULL;
  if (!y) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  if (start == JN_FRC_START_LONG) { /* f holds the start of the range */
    status = jn_frc_seed_long(ctx, m, f, periods, &o->shoot, y);
    if (status == JN_OK) status = jn_frc_create_from(ctx, m, f, o, y, NULL, out);
    goto cleanup;
  }
  jn_frc_opts ob = *o;
  ob.period = o->period / 2;
  int b = -1;
  /* the period-K/2 curve from the linear response, else from the attractor a long run from
   * rest reaches (where the linear response leads to another orbit) */
  for (int from_seed = 0; b < 0 && from_seed < 2; from_seed++) {
    jn_frc_free(base);
    base = NULL;
    if (from_seed && (status = jn_frc_seed_long(ctx, m, f, periods, &o->shoot, y)) != JN_OK)
      goto cleanup;
    status = from_seed ? jn_frc_create_from(ctx, m, f, &ob, y, NULL, &base)
                       : jn_frc_create(ctx, m, f, &ob, &base);
    if (status != JN_OK) goto cleanup;
    for (int k = 0; b < 0 && k < jn_frc_n_bifurcations(base); k++) {
      jn_bif_kind kind;
      jn_frc_bifurcation(base, k, &kind, NULL, NULL, NULL, NULL);
      if (kind == JN_BIF_PERIOD_DOUBLING) b = k;
    }
  }
  if (b < 0) {
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "start pd: the period-%d curve has no period doubling over %g .. %g%s",
                     ob.period, o->from, o->to,
                     jn_frc_stop(base)[0] ? " (it stopped early: see start linear)" : "");
    goto cleanup;
  }
  double p;
  if ((status = jn_frc_period_doubling(ctx, m, f, &ob, base, b, &p, y, dir)) != JN_OK) goto cleanup;
  jn_frc_opts o2 = *o;
  o2.from = p;
  jn_forcing f2 = *f;
  if (o->param == JN_FRC_FREQUENCY)
    f2.frequency = p;
  else
    f2.amplitude = p;
  if ((status = jn_frc_create_from(ctx, m, &f2, &o2, y, dir, out)) != JN_OK) goto cleanup;
  if (jn_frc_n_points(*out) <= 2 && strstr(jn_frc_stop(*out), "turned back")) {
    /* the branch leaves towards the start of the range */
    jn_frc_free(*out);
    *out = NULL;
    o2.to = o->from;
    status = jn_frc_create_from(ctx, m, &f2, &o2, y, dir, out);
  }
  if (status == JN_OK && pd_at) *pd_at = p;

cleanup:
  if (status != JN_OK) {
    jn_frc_free(*out);
    *out = NULL;
  }
  jn_frc_free(base);
  free(y);
  return status;
}
