/* How good a computed NNM is: the smooth flow of its branch as a one-branch automaton for the
 * simulator, the invariance residual of eq. (3.3) sampled over a disc of amplitudes, and the
 * drift off the manifold of a trajectory started on it. Both are what `jounce nnm --check`
 * prints and what the tests and docs compare across orders. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "jounce/limits.h"
#include "jounce/nnm.h"
#include "jounce/sim.h"

typedef struct {
  const jn_nnm *nnm;
  int N;
  int *colptr, *rowind;
  jn_ctx *ctx;
} branch_sys;

static int bs_flow(double t, const double *y, double *ydot, int branch, void *ud) {
  (void)t, (void)branch;
  jn_nnm_flow(((const branch_sys *)ud)->nnm, y, ydot);
  return 0;
}

/* The pattern is dense (column-major, rows ascending), so the values are the dense Jacobian. */
static int bs_jac(double t, const double *y, double *values, int branch, void *ud) {
  (void)t, (void)branch;
  jn_nnm_flow_jacobian(((const branch_sys *)ud)->nnm, y, values);
  return 0;
}

static void bs_free(void *ud) {
  branch_sys *b = ud;
  jn_dealloc(b->ctx, b->colptr);
  jn_dealloc(b->ctx, b->rowind);
  jn_dealloc(b->ctx, b);
}

int jn_nnm_branch_system(jn_ctx *ctx, const jn_nnm *nnm, jn_system **out) {
  int n = jn_nnm_ndof(nnm), N = 2 * n, status = JN_ERR_NOMEM;
  char *names[JN_NNM_MAX_STATES], buf[JN_NNM_MAX_STATES][16];
  *out = NULL;
  branch_sys *b = jn_calloc(ctx, 1, sizeof *b);
  if (!b) return JN_ERR_NOMEM;
  b->nnm = nnm;
  b->N = N;
  b->ctx = ctx;
  b->colptr = jn_calloc(ctx, (size_t)N + 1, sizeof *b->colptr);
  b->rowind = jn_calloc(ctx, (size_t)(N * N), sizeof *b->rowind);
  if (!b->colptr || !b->rowind) goto cleanup;
  for (int c = 0; c <= N; c++)
    b->colptr[c] = c * N;
  for (int k = 0; k < N * N; k++)
    b->rowind[k] = k % N;
  for (int i = 0; i < N; i++) {
    snprintf(buf[i], sizeof buf[i], "s%d", i);
    names[i] = buf[i];
  }
  double wmax = 0.0;
  for (int a = 0; a < jn_nnm_dim(nnm); a++)
    wmax = fmax(wmax, jn_nnm_omega(nnm, a));
  jn_system_desc d;
  memset(&d, 0, sizeof d);
  d.n = N;
  d.names = (const char *const *)names;
  d.n_branches = 1;
  d.nnz = N * N;
  d.colptr = b->colptr;
  d.rowind = b->rowind;
  d.min_period = 2 * JN_PI / (10 * wmax);
  d.flow = bs_flow;
  d.jac = bs_jac;
  d.user_data = b;
  d.free_user_data = bs_free;
  status = jn_system_create(ctx, &d, out);

cleanup:
  if (status != JN_OK) bs_free(b);
  return status;
}

typedef struct {
  const jn_nnm *nnm;
  double drift, max_delta, floor;
} drift_acc;

static int on_out(double t, const double *y, int branch, int kind, void *ud) {
  (void)t, (void)branch, (void)kind;
  drift_acc *a = ud;
  double r[JN_NNM_MAX_STATES], rr = 0.0, ss = 0.0, w = jn_nnm_omega(a->nnm, 0);
  int n = jn_nnm_ndof(a->nnm);
  double delta = jn_nnm_deviation(a->nnm, y, r);
  for (int c = 0; c < 2 * n; c++) {
    rr += r[c] * r[c];
    ss += (c < n ? y[c] : y[c] / w) * (c < n ? y[c] : y[c] / w);
  }
  a->drift = fmax(a->drift, sqrt(rr));
  if (sqrt(ss) >= a->floor) a->max_delta = fmax(a->max_delta, delta);
  return 0;
}

static double scaled_norm(const jn_nnm *nnm, const double *r) {
  return jn_nnm_residual_scaled(jn_nnm_ndof(nnm), jn_nnm_omega(nnm, 0), r);
}

double jn_nnm_residual_scaled(int ndof, double omega, const double *r) {
  double s = 0.0;
  for (int c = 0; c < 2 * ndof; c++) {
    double q = c < ndof ? r[c] / omega : r[c] / (omega * omega);
    s += q * q;
  }
  return sqrt(s);
}

double jn_nnm_disc_residual(const jn_nnm *nnm, double amp) {
  double w = jn_nnm_omega(nnm, 0), r[JN_NNM_MAX_STATES], res = 0.0;
  for (int k = 1; k <= 8; k++)
    for (int a = 0; a < 48; a++) {
      double th = 2 * JN_PI * a / 48, rho = amp * k / 8;
      double wv[2] = {rho * cos(th), rho * w * sin(th)};
      jn_nnm_residual(nnm, wv, r);
      res = fmax(res, scaled_norm(nnm, r));
    }
  return res;
}

int jn_nnm_check(jn_ctx *ctx, const jn_nnm *nnm, double amp, double periods,
                 jn_nnm_check_result *out) {
  int status, dim = jn_nnm_dim(nnm);
  double w = jn_nnm_omega(nnm, 0), r[JN_NNM_MAX_STATES], re, im;
  memset(out, 0, sizeof *out);
  if (!(amp > 0) || !isfinite(amp) || !(periods > 0))
    return jn_fail(ctx, JN_ERR_INPUT, "check: amplitude and periods must be positive");
  out->amp = amp;
  /* (a) the residual: rings of radius amp k / 8, 48 angles (the disc's edge dominates) */
  if (dim == 1) {
    out->residual = jn_nnm_disc_residual(nnm, amp);
    out->residual_points = 8 * 48;
  } else {
    unsigned s = 2463534242u;
    for (int k = 0; k < 400; k++) {
      double p[4], nrm = 0.0;
      for (int i = 0; i < 4; i++) {
        s ^= s << 13, s ^= s >> 17, s ^= s << 5; /* xorshift32: deterministic samples */
        p[i] = (double)s / 4294967296.0 * 2 - 1;
        nrm += p[i] * p[i];
      }
      double rho = amp * (k % 2 ? 1.0 : 0.5) / sqrt(nrm);
      double wv[4] = {rho * p[0], rho * w * p[1], rho * p[2], rho * w * p[3]};
      jn_nnm_residual(nnm, wv, r);
      out->residual = fmax(out->residual, scaled_norm(nnm, r));
      out->residual_points++;
    }
  }
  /* (b) the drift */
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  if ((status = jn_nnm_branch_system(ctx, nnm, &sys)) != JN_OK) return status;
  jn_nnm_lambda(nnm, 0, &re, &im);
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = periods * 2 * JN_PI / im;
  o.dt_out = o.t_end / (200 * periods);
  o.rtol = 1e-11;
  o.atol = 1e-14;
  out->t_end = o.t_end;
  if ((status = jn_sim_create(ctx, sys, &o, &sim)) == JN_OK) {
    drift_acc acc = {nnm, 0.0, 0.0, amp / 100};
    double wv[4] = {amp, 0, 0, 0}, y0[JN_NNM_MAX_STATES];
    jn_nnm_eval(nnm, wv, y0);
    jn_sim_set_output(sim, on_out, &acc);
    status = jn_sim_run(sim, y0, NULL, NULL);
    out->drift = acc.drift;
    out->max_delta = acc.max_delta;
  }
  jn_sim_free(sim);
  jn_system_free(sys);
  return status;
}
