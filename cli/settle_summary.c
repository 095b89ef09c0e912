/* One settle analysis in numbers: the summary of its switches (count, first switch, first and
 * mean time-to-settle, delta after the first switch), which jounce settle prints, and the
 * same as one row of scalars, which the `settle` job of a sweep writes (cli/sweep_jobs.c).
 * Kept apart from the command so that the sweep engine and the command do not call each
 * other. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/settle_cli.h"

void settle_summarise(const jn_settle *s, settle_summary *o) {
  int ns = jn_settle_n_segments(s);
  double sum = 0.0;
  memset(o, 0, sizeof *o);
  o->n_switches = ns > 0 ? ns - 1 : 0;
  o->first_t = o->first_tau = o->delta_after_first = o->mean_tau = NAN;
  for (int i = 1; i < ns; i++) {
    const jn_settle_segment *g = jn_settle_segment_at(s, i);
    if (i == 1) {
      o->first_t = g->t;
      o->first_tau = g->tau;
      o->delta_after_first = g->delta_after;
    }
    if (!isnan(g->tau)) {
      sum += g->tau;
      o->n_settled++;
    }
  }
  if (o->n_settled) o->mean_tau = sum / o->n_settled;
}

static double max_relative(const jn_settle_residual *r, int n) {
  double mx = 0.0;
  for (int i = 0; i < n; i++)
    mx = fmax(mx, r[i].relative);
  return mx;
}

/* An empty field for a null, else the number. */
static void put_opt(char *buf, size_t cap, double v) {
  if (isnan(v))
    buf[0] = '\0';
  else
    snprintf(buf, cap, "%.12g", v);
}

int settle_row(jn_ctx *ctx, const jn_mech *m, const jn_settle_opts *o, char *row, size_t cap) {
  jn_settle *s = NULL;
  jn_settle_residual *res = NULL;
  int status = jn_settle_run(ctx, m, o, NULL, NULL, NULL, &s), nres = 0;
  if (status != JN_OK) return status;
  int nb = jn_nnm_table_n_branches(jn_settle_table(s));
  if (!(res = calloc((size_t)nb, sizeof *res))) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  if ((status = jn_settle_residuals(s, res, nb, &nres)) != JN_OK) goto cleanup;
  settle_summary su;
  settle_summarise(s, &su);
  char ft[32], tau[32], mt[32], da[32];
  put_opt(ft, sizeof ft, su.first_t);
  put_opt(tau, sizeof tau, su.first_tau);
  put_opt(mt, sizeof mt, su.mean_tau);
  put_opt(da, sizeof da, su.delta_after_first);
  snprintf(row, cap, "%d,%d,%d,%s,%s,%s,%d,%s,%.6g,%d,%d", jn_settle_initial_branch(s),
           jn_settle_n_consistent(s), su.n_switches, ft, tau, mt, su.n_settled, da,
           max_relative(res, nres), jn_settle_reliable(res, nres, o->tol),
           jn_sim_n_warnings(jn_settle_sim(s)));

cleanup:
  free(res);
  jn_settle_free(s);
  return status;
}
