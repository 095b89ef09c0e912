/* How good a parametrised NNM is, measured with the graph method's yardsticks
 * (analysis/nnm_check.c) so that the two methods can be compared number for number: the same
 * disc of master values, the same scaled norm, the same branch flow (the system of
 * jn_nnm_branch_system, built from an order-1 graph NNM of the same mode, which costs nothing
 * and guarantees that both methods integrate one ODE), the same start (u = amp, v = 0), the
 * same integrator settings and output grid. What differs is only how a master value is turned
 * into a manifold point: here z is found by Newton (jn_nnm_param_from_masters), continued from
 * the neighbouring point. */
#include <math.h>
#include <string.h>

#include "jounce/limits.h"
#include "jounce/nnm.h"
#include "jounce/nnm_param.h"
#include "jounce/sim.h"

typedef struct {
  const jn_nnm_param *p;
  double drift, max_delta, floor, xi[2];
  int unreached;
} drift_acc;

static int on_out(double t, const double *y, int branch, int kind, void *ud) {
  (void)t, (void)branch, (void)kind;
  drift_acc *a = ud;
  double r[JN_NNM_MAX_STATES], rr = 0.0, ss = 0.0, w = jn_nnm_param_omega(a->p);
  int n = jn_nnm_param_ndof(a->p);
  /* a->xi is the previous point's z: the guess, and on success the new z */
  double delta = jn_nnm_param_deviation(a->p, y, a->xi, r);
  if (delta < 0) {
    a->unreached++;
    return 0;
  }
  for (int c = 0; c < 2 * n; c++) {
    double sc = c < n ? y[c] : y[c] / w;
    rr += r[c] * r[c];
    ss += sc * sc;
  }
  a->drift = fmax(a->drift, sqrt(rr));
  if (sqrt(ss) >= a->floor) a->max_delta = fmax(a->max_delta, delta);
  return 0;
}

int jn_nnm_param_check(jn_ctx *ctx, const jn_nnm_param *p, double amp, double periods,
                       jn_nnm_param_check_result *out) {
  int n = jn_nnm_param_ndof(p), status = JN_OK;
  double w = jn_nnm_param_omega(p), r[JN_NNM_MAX_STATES], re, im;
  memset(out, 0, sizeof *out);
  if (!(amp > 0) || !isfinite(amp) || !(periods > 0))
    return jn_fail(ctx, JN_ERR_INPUT, "check: amplitude and periods must be positive");
  out->amp = amp;
  /* (a) the residual: rings of radius amp k / 8, 48 angles, as the graph check; along each
   * angle z is continued outward from the previous ring */
  for (int a = 0; a < 48; a++) {
    double th = 2 * JN_PI * a / 48, g[2] = {0, 0}, rho_g = 0.0, xi[2];
    for (int k = 1; k <= 8; k++) {
      double rho = amp * k / 8, wv[2] = {rho * cos(th), rho * w * sin(th)};
      double guess[2] = {g[0] * rho / rho_g, g[1] * rho / rho_g};
      out->residual_points++;
      if (jn_nnm_param_from_masters(p, wv, rho_g > 0 ? guess : NULL, xi) != JN_OK &&
          jn_nnm_param_from_masters(p, wv, NULL, xi) != JN_OK) {
        out->unreached++;
        continue;
      }
      jn_nnm_param_residual_graph(p, xi, r);
      out->residual = fmax(out->residual, jn_nnm_residual_scaled(n, w, r));
      jn_nnm_param_residual(p, xi, r);
      out->residual_r = fmax(out->residual_r, jn_nnm_residual_scaled(n, w, r));
      out->rho_max = fmax(out->rho_max, hypot(xi[0], xi[1]));
      g[0] = xi[0], g[1] = xi[1], rho_g = rho;
    }
  }
  /* (b) the drift */
  jn_nnm_param_lambda(p, &re, &im);
  out->t_end = periods * 2 * JN_PI / im;
  if (n < 2) return JN_OK; /* no slaves: nothing can drift */
  double w0[2] = {amp, 0.0}, xi0[2], y0[JN_NNM_MAX_STATES];
  if (jn_nnm_param_from_masters(p, w0, NULL, xi0) != JN_OK) {
    /* past the series' range the manifold may fold back before u = amp: no start point */
    out->drift = out->max_delta = NAN;
    out->unreached++;
    return JN_OK;
  }
  jn_nnm_param_eval(p, xi0, y0);
  jn_nnm *g = NULL;
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  if ((status = jn_nnm_create(ctx, jn_nnm_param_mech(p), jn_nnm_param_branch(p),
                              jn_nnm_param_number(p), jn_nnm_param_master(p), 1, &g)) != JN_OK ||
      (status = jn_nnm_branch_system(ctx, g, &sys)) != JN_OK)
    goto cleanup;
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = out->t_end;
  o.dt_out = o.t_end / (200 * periods);
  o.rtol = 1e-11;
  o.atol = 1e-14;
  if ((status = jn_sim_create(ctx, sys, &o, &sim)) != JN_OK) goto cleanup;
  drift_acc acc = {p, 0.0, 0.0, amp / 100, {xi0[0], xi0[1]}, 0};
  jn_sim_set_output(sim, on_out, &acc);
  status = jn_sim_run(sim, y0, NULL, NULL);
  out->drift = acc.drift;
  out->max_delta = acc.max_delta;
  out->unreached += acc.unreached;

cleanup:
  jn_sim_free(sim);
  jn_system_free(sys);
  jn_nnm_free(g);
  return status;
}
