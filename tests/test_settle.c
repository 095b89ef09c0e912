/* The switching analysis against independent truths: the piecewise-linear quarter car's branch
 * manifolds are the LAPACK eigenplanes of its branch state matrices (typed in here from Table
 * 2); its switch times and the delta just after each switch follow from the closed form
 * y(t) = sum c_k v_k exp(lambda_k t) (LAPACK zgeev) and those planes, to 1e-9; a linear model
 * started off its NNM has a closed-form delta(t), so its time-to-settle is known; with equal
 * compression and rebound coefficients one branch is in effect and a run started on the NNM
 * stays on it (check (a)); delta after every switch equals the direct evaluation on the event
 * state with a separately computed NNM (check (b)); taus converge as the output grid is
 * refined (check (c)); the table is lazy and remembers failures; the start rule, the
 * reliability check (the residual equals jn_nnm_check's), and bad input. */
#include <complex.h>
#include <lapacke.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "jounce/settle.h"
#include "nnm_models.h"
#include "sim_run.h"
#include "testutil.h"

#define PI 3.14159265358979323846

static jn_model *load(jn_ctx *ctx, const char *name, const char *const *sets, int n_sets) {
  jn_model *model = NULL;
  int st = jn_model_load(ctx, name, sets, n_sets, 0, &model);
  if (st != JN_OK) print_error("%s: %s\n", name, jn_ctx_errmsg(ctx));
  assert_int_equal(st, JN_OK);
  return model;
}

static jn_settle *run_tols(jn_ctx *ctx, const jn_mech *m, int nnm, double amp, int order,
                           double tol, double dt, double t_end, double rtol, double atol) {
  jn_settle_opts o;
  jn_settle_opts_default(&o);
  o.sim.rtol = rtol;
  o.sim.atol = atol;
  o.nnm = nnm;
  o.amp = amp;
  o.order = order;
  o.tol = tol;
  o.sim.dt_out = dt;
  o.sim.t_end = t_end;
  jn_settle *s = NULL;
  int st = jn_settle_run(ctx, m, &o, NULL, NULL, NULL, &s);
  if (st != JN_OK) print_error("jn_settle_run: %s\n", jn_ctx_errmsg(ctx));
  assert_int_equal(st, JN_OK);
  return s;
}

static jn_settle *run(jn_ctx *ctx, const jn_mech *m, int nnm, double amp, int order, double tol,
                      double dt, double t_end) {
  return run_tols(ctx, m, nnm, amp, order, tol, dt, t_end, 1e-10, 1e-12);
}

/* ---- closed forms of the linear quarter car (Table 2, typed in) ------------------------ */

typedef struct {
  double complex lam[4], V[16]; /* eigenvalues, eigenvectors column-major */
  double S[8];                  /* the plane of the lowest mode over (x1, x1'), 4 x 2 */
  double w;                     /* its |lambda| */
} linsys;

static void quarter_matrix(double c, double *A) {
  const double M1 = 592.25, M2 = 108.5, k = 55000, ct = 258000;
  memset(A, 0, 16 * sizeof *A);
  A[2 * 4 + 0] = 1, A[3 * 4 + 1] = 1;
  A[0 * 4 + 2] = -k / M1, A[1 * 4 + 2] = k / M1, A[2 * 4 + 2] = -c / M1, A[3 * 4 + 2] = c / M1;
  A[0 * 4 + 3] = k / M2, A[1 * 4 + 3] = -(k + ct) / M2, A[2 * 4 + 3] = c / M2;
  A[3 * 4 + 3] = -c / M2;
}

static void linsys_init(double c, linsys *L) {
  double A[16];
  double complex Ac[16], vl[1];
  quarter_matrix(c, A);
  for (int i = 0; i < 16; i++)
    Ac[i] = A[i];
  assert_int_equal(LAPACKE_zgeev(LAPACK_COL_MAJOR, 'N', 'V', 4, Ac, 4, L->lam, vl, 1, L->V, 4), 0);
  int lo = -1;
  for (int i = 0; i < 4; i++)
    if (cimag(L->lam[i]) > 0 && (lo < 0 || cabs(L->lam[i]) < cabs(L->lam[lo]))) lo = i;
  L->w = cabs(L->lam[lo]);
  /* the real plane [Re v, Im v] written over the master rows 0 (x1) and 2 (x1') */
  double W[8], R[4], det;
  for (int i = 0; i < 4; i++)
    W[i] = creal(L->V[lo * 4 + i]), W[4 + i] = cimag(L->V[lo * 4 + i]);
  R[0] = W[0], R[1] = W[2], R[2] = W[4], R[3] = W[6]; /* R = [[W00 W01], [W20 W21]] col-major */
  det = R[0] * R[3] - R[2] * R[1];
  double Ri[4] = {R[3] / det, -R[1] / det, -R[2] / det, R[0] / det};
  for (int i = 0; i < 4; i++)
    for (int b = 0; b < 2; b++)
      L->S[b * 4 + i] = W[i] * Ri[b * 2 + 0] + W[4 + i] * Ri[b * 2 + 1];
}

/* y(t) from y0 at t = 0 */
static void linsys_state(const linsys *L, const double *y0, double t, double *y) {
  double complex V[16], c[4];
  lapack_int piv[4];
  memcpy(V, L->V, sizeof V);
  for (int i = 0; i < 4; i++)
    c[i] = y0[i];
  assert_int_equal(LAPACKE_zgesv(LAPACK_COL_MAJOR, 4, 1, V, 4, piv, c, 4), 0);
  for (int i = 0; i < 4; i++) {
    double complex s = 0;
    for (int k = 0; k < 4; k++)
      s += c[k] * L->V[k * 4 + i] * cexp(L->lam[k] * t);
    y[i] = creal(s);
  }
}

/* delta of the design notes on the plane */
static double linsys_delta(const linsys *L, const double *y) {
  double rr = 0, ss = 0;
  for (int i = 0; i < 4; i++) {
    double ym = L->S[i] * y[0] + L->S[4 + i] * y[2], sc = i >= 2 ? 1.0 / L->w : 1.0;
    rr += (y[i] - ym) * (y[i] - ym) * sc * sc;
    ss += y[i] * y[i] * sc * sc;
  }
  return sqrt(rr / ss);
}

/* ---- deliverable 4: the pwl branch manifolds are the eigenplanes ------------------------ */

static void test_pwl_eigenplanes(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_model *model = load(ctx, "quarter-car-pwl", NULL, 0);
  jn_nnm_table *t = NULL;
  assert_int_equal(jn_nnm_table_create(ctx, jn_model_mech(model), 1, -1, 7, &t), JN_OK);
  assert_int_equal(jn_nnm_table_n_branches(t), 2);
  assert_int_equal(jn_nnm_table_master(t), 0); /* the body dominates the first mode */
  const double c[2] = {1000, 3000};
  for (int b = 0; b < 2; b++) {
    linsys L;
    linsys_init(c[b], &L);
    const jn_nnm *nn;
    assert_int_equal(jn_nnm_table_get(t, b, &nn), JN_OK);
    assert_close(jn_nnm_omega(nn, 0), L.w, 1e-10 * L.w);
    for (int k = 0; k < jn_nnm_n_terms(nn); k++) {
      int e[2];
      jn_nnm_term_exps(nn, k, e);
      for (int cc = 0; cc < 4; cc++) {
        double want = 0.0;
        if (e[0] == 1 && e[1] == 0) want = L.S[cc];
        if (e[0] == 0 && e[1] == 1) want = L.S[4 + cc];
        double scale = (cc >= 2 ? L.w : 1.0) * (e[1] ? 1.0 / L.w : 1.0);
        assert_close(jn_nnm_coef(nn, cc, k), want, 1e-11 * scale);
      }
    }
  }
  jn_nnm_table_free(t);
  jn_model_free(model);
}

/* ---- check (b) against the closed form ------------------------------------------------- */

static double V_of(const double *y) { return y[2] - y[3]; }

static void test_pwl_closed_form(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_model *model = load(ctx, "quarter-car-pwl", NULL, 0);
  /* at rtol 1e-10 the integration error alone moves delta by a few 1e-9 over a segment */
  jn_settle_opts o;
  jn_settle_opts_default(&o);
  o.sim.t_end = 2.0;
  o.sim.rtol = 1e-12;
  o.sim.atol = 1e-15;
  jn_settle *s = NULL;
  assert_int_equal(jn_settle_run(ctx, jn_model_mech(model), &o, NULL, NULL, NULL, &s), JN_OK);
  linsys L[2];
  linsys_init(1000, &L[0]);
  linsys_init(3000, &L[1]);
  /* the start: self-consistent is the branch whose plane point at (A, 0) has the sign of its
   * own V = -x2' */
  int cons = 0;
  for (int b = 0; b < 2; b++) {
    double y[4] = {0.05, L[b].S[1] * 0.05, 0, L[b].S[3] * 0.05};
    if ((V_of(y) >= 0) == b) cons |= 1 << b;
  }
  assert_int_equal(jn_settle_n_consistent(s), (cons & 1) + (cons >> 1));
  int b = jn_settle_initial_branch(s);
  assert_true((cons >> b) & 1);
  double ys[4] = {0.05, L[b].S[1] * 0.05, 0, L[b].S[3] * 0.05}, ts = 0.0;
  int n = jn_settle_n_segments(s);
  assert_true(n >= 5);
  for (int i = 1; i < n; i++) {
    /* the next zero of V along the closed form of branch b, bracketed on a 1e-3 s scan */
    double lo = 1e-6, y[4];
    linsys_state(&L[b], ys, lo, y);
    double g0 = V_of(y), hi = lo;
    for (;;) {
      hi = lo + 1e-3;
      linsys_state(&L[b], ys, hi, y);
      if ((V_of(y) > 0) != (g0 > 0)) break;
      lo = hi;
    }
    for (int it = 0; it < 100; it++) {
      double mid = 0.5 * (lo + hi);
      linsys_state(&L[b], ys, mid, y);
      if ((V_of(y) > 0) == (g0 > 0))
        lo = mid;
      else
        hi = mid;
    }
    const jn_settle_segment *g = jn_settle_segment_at(s, i);
    assert_close(g->t, ts + hi, 1e-8);
    assert_int_equal(g->from, b);
    assert_int_equal(g->to, 1 - b);
    /* delta just before (old plane) and just after (new plane), at jounce's switch time: an
     * error of the switch time would otherwise enter through delta's rate */
    double yj[4];
    linsys_state(&L[b], ys, g->t - ts, yj);
    assert_close(jn_settle_segment_at(s, i - 1)->delta_before_next, linsys_delta(&L[b], yj), 1e-9);
    assert_close(g->delta_after, linsys_delta(&L[1 - b], yj), 1e-9);
    b = 1 - b;
    linsys_state(&L[1 - b], ys, hi, y);
    memcpy(ys, y, sizeof ys);
    ts += hi;
  }
  jn_settle_free(s);
  jn_model_free(model);
}

/* ---- the time-to-settle of a linear run against its closed form ------------------------ */

static void test_tau_closed_form(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_model *model = load(ctx, "quarter-car-linear", NULL, 0);
  const jn_mech *m = jn_model_mech(model);
  linsys L;
  linsys_init(2000, &L);
  /* on the first mode's plane plus a part of the second mode: delta decays as the second
   * mode dies out */
  int hi2 = -1;
  for (int i = 0; i < 4; i++)
    if (cimag(L.lam[i]) > 0 && cabs(L.lam[i]) > L.w * 1.5) hi2 = i;
  assert_true(hi2 >= 0);
  double y0[4];
  for (int i = 0; i < 4; i++)
    y0[i] = L.S[i] * 0.05 + 0.01 * creal(L.V[hi2 * 4 + i]) / cabs(L.V[hi2 * 4 + 1]);
  const double tol = 1e-3, t_end = 1.5;
  /* the last crossing of tol by the closed-form delta: a 1e-5 s scan, then bisection */
  double last = -1, y[4];
  for (int k = 0; k <= 150000; k++) {
    linsys_state(&L, y0, k * 1e-5, y);
    if (linsys_delta(&L, y) > tol) last = k * 1e-5;
  }
  assert_true(last > 0.2 && last < 1.3);
  double lo = last, hi = last + 1e-5;
  for (int it = 0; it < 80; it++) {
    double mid = 0.5 * (lo + hi);
    linsys_state(&L, y0, mid, y);
    if (linsys_delta(&L, y) > tol)
      lo = mid;
    else
      hi = mid;
  }
  /* jounce: the observer on a plain run from y0 */
  jn_nnm_table *t = NULL;
  jn_settle *s = NULL;
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = t_end;
  o.dt_out = 2e-3;
  assert_int_equal(jn_nnm_table_create(ctx, m, 1, -1, 5, &t), JN_OK);
  assert_int_equal(jn_settle_create(ctx, t, tol, &s), JN_OK);
  assert_int_equal(jn_mech_system(ctx, m, 0, &sys), JN_OK);
  assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_OK);
  for (int refine = 1; refine >= 0; refine--) {
    jn_settle_set_refine(s, refine);
    jn_settle_attach(s, sim);
    assert_int_equal(jn_sim_run(sim, y0, NULL, NULL), JN_OK);
    assert_int_equal(jn_settle_finish(s), JN_OK);
    assert_int_equal(jn_settle_n_segments(s), 1); /* a linear damper: no guard, no switch */
    const jn_settle_segment *g = jn_settle_segment_at(s, 0);
    assert_close(g->delta_after, linsys_delta(&L, y0), 1e-12);
    if (refine)
      assert_close(g->tau, hi, 1e-7); /* located between grid points */
    else
      assert_true(g->tau >= hi && g->tau <= hi + o.dt_out + 1e-12); /* the grid's resolution */
  }
  jn_sim_free(sim);
  jn_system_free(sys);
  jn_settle_free(s);
  jn_nnm_table_free(t);
  jn_model_free(model);
}

/* ---- check (a): one branch in effect ---------------------------------------------------- */

/* A preset whose sets give every branch the same laws, settled from NNM 1 at amp to order
 * (tol 1e-3, grid 1e-3 s) over t_end at rtol / atol: the guard still fires (at least
 * `segments` segments), but the motion stays on the one manifold (delta_max < 1e-8 on each),
 * and with zero_tau each segment's tau is 0. */
static void one_manifold(jn_ctx *ctx, const char *preset, const char *const *sets, int n_sets,
                         double amp, int order, double t_end, double rtol, double atol,
                         int segments, int zero_tau) {
  jn_model *model = load(ctx, preset, sets, n_sets);
  jn_settle *s = run_tols(ctx, jn_model_mech(model), 1, amp, order, 1e-3, 1e-3, t_end, rtol, atol);
  assert_true(jn_settle_n_segments(s) >= segments);
  for (int i = 0; i < jn_settle_n_segments(s); i++) {
    const jn_settle_segment *g = jn_settle_segment_at(s, i);
    assert_true(g->delta_max < 1e-8);
    if (zero_tau) assert_true(g->tau == 0.0);
  }
  jn_settle_free(s);
  jn_model_free(model);
}

static void test_equal_coefficients(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  const char *sets[1] = {"damper.c1_rebound=1000"};
  one_manifold(ctx, "quarter-car-pwl", sets, 1, 0.05, 7, 3.0, 1e-10, 1e-12, 6, 1);
  /* the same for the cubic quarter car with equal laws, at an amplitude its series resolves;
   * here and for the full car the tolerances are tighter than the default, so that the
   * integration error on the grid (DOP853's order-7 interpolant: about 100 rtol on it) stays
   * below the bound for every integrator */
  const char *sets3[2] = {"damper.c1_rebound=1000", "damper.c3_rebound=4000"};
  one_manifold(ctx, "quarter-car-pwc", sets3, 2, 0.002, 9, 2.0, 1e-10, 1e-14, 4, 0);
  /* and the full car: four dampers switching, every branch the same flow */
  const char *setsf[2] = {"front.c1_rebound=700", "rear.c1_rebound=900"};
  one_manifold(ctx, "full-car-pwl", setsf, 2, 0.005, 9, 2.0, 1e-12, 1e-14, 8, 0);
}

/* ---- check (b): delta after each switch, directly --------------------------------------- */

typedef struct {
  double t[256], y[256][14];
  int to[256], n, ndof;
} events;

static int keep_events(double t, const double *y, int branch, const jn_bits *bits, int kind,
                       const double *w, const double *ym, double delta, void *ud) {
  (void)w, (void)ym, (void)delta;
  assert_true(bits[0] == (jn_bits)branch); /* the int form of a narrow model's bits */
  events *e = ud;
  if (kind != JN_OUT_EVENT || e->n >= 256) return 0;
  e->t[e->n] = t;
  e->to[e->n] = branch;
  memcpy(e->y[e->n], y, (size_t)(2 * e->ndof) * sizeof *y);
  e->n++;
  return 0;
}

static void check_direct(const char *model_name, double amp, int order, double tol) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = load(ctx, model_name, NULL, 0);
  const jn_mech *m = jn_model_mech(model);
  events *ev = calloc(1, sizeof *ev);
  ev->ndof = jn_mech_ndof(m);
  jn_settle_opts o;
  jn_settle_opts_default(&o);
  o.amp = amp;
  o.order = order;
  o.tol = tol;
  jn_settle *s = NULL;
  assert_int_equal(jn_settle_run(ctx, m, &o, NULL, keep_events, ev, &s), JN_OK);
  int master = jn_nnm_table_master(jn_settle_table(s)), n = jn_settle_n_segments(s), k = 0;
  assert_true(n >= 3);
  for (int i = 1; i < n; i++) {
    const jn_settle_segment *g = jn_settle_segment_at(s, i);
    /* the last event sample at this switch is the state after it, in the final branch */
    while (k + 1 < ev->n && ev->t[k + 1] - g->t <= 1e-9)
      k++;
    assert_close(ev->t[k], g->t, 1e-9);
    assert_int_equal(ev->to[k], g->to);
    jn_nnm *nn = NULL;
    assert_int_equal(jn_nnm_create(ctx, m, g->to, 1, master, order, &nn), JN_OK);
    assert_close(g->delta_after, jn_nnm_deviation(nn, ev->y[k], NULL), 1e-9);
    jn_nnm_free(nn);
    k++;
  }
  free(ev);
  jn_settle_free(s);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

static void test_delta_after_direct(void **state) {
  (void)state;
  check_direct("quarter-car-pwc", 0.02, 7, 1e-3);
  check_direct("full-car-pwl", 0.05, 7, 1e-3);
}

/* ---- check (c): taus converge as the grid is refined ------------------------------------ */

static void check_grid(const char *model_name, double amp, int order, double tol) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = load(ctx, model_name, NULL, 0);
  jn_settle *a = run(ctx, jn_model_mech(model), 1, amp, order, tol, 4e-3, 2.5);
  jn_settle *b = run(ctx, jn_model_mech(model), 1, amp, order, tol, 1e-3, 2.5);
  jn_settle *c = run(ctx, jn_model_mech(model), 1, amp, order, tol, 2.5e-4, 2.5);
  assert_int_equal(jn_settle_n_segments(a), jn_settle_n_segments(c));
  assert_int_equal(jn_settle_n_segments(b), jn_settle_n_segments(c));
  int n_settled = 0;
  for (int i = 1; i < jn_settle_n_segments(c); i++) {
    double ta = jn_settle_segment_at(a, i)->tau, tb = jn_settle_segment_at(b, i)->tau,
           tc = jn_settle_segment_at(c, i)->tau;
    assert_int_equal(isnan(ta), isnan(tc));
    assert_int_equal(isnan(tb), isnan(tc));
    if (isnan(tc)) continue;
    n_settled++;
    assert_true(fabs(tb - tc) <= 0.01 * tc); /* dt to dt / 4 */
    assert_true(fabs(ta - tb) <= 0.01 * tb);
  }
  assert_true(n_settled >= 2);
  jn_settle_free(a);
  jn_settle_free(b);
  jn_settle_free(c);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

static void test_grid_convergence(void **state) {
  (void)state;
  check_grid("quarter-car-pwl", 0.05, 7, 1e-3);
  check_grid("quarter-car-pwc", 0.02, 7, 1e-3);
  check_grid("full-car-pwl", 0.05, 7, 0.2);
}

/* ---- the table -------------------------------------------------------------------------- */

typedef struct {
  int seen[256];
} visits;

static int count_branches(double t, const double *y, int branch, const jn_bits *bits, int kind,
                          const double *w, const double *ym, double delta, void *ud) {
  (void)t, (void)y, (void)bits, (void)kind, (void)w, (void)ym, (void)delta;
  ((visits *)ud)->seen[branch] = 1;
  return 0;
}

static void test_table_lazy(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_model *model = load(ctx, "full-car-pwl", NULL, 0);
  const jn_mech *m = jn_model_mech(model);
  jn_nnm_table *t = NULL;
  jn_settle *s = NULL;
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  assert_int_equal(jn_nnm_table_create(ctx, m, 1, -1, 5, &t), JN_OK);
  assert_int_equal(jn_nnm_table_n_branches(t), 16);
  assert_int_equal(jn_nnm_table_n_computed(t), 0);
  assert_null(jn_nnm_table_peek(t, 3));
  /* a plain run from rest at z = 0.05 visits some branches; only those are computed */
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 1.5;
  assert_int_equal(jn_settle_create(ctx, t, 1e-3, &s), JN_OK);
  assert_int_equal(jn_mech_system(ctx, m, 0, &sys), JN_OK);
  assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_OK);
  visits v;
  memset(&v, 0, sizeof v);
  jn_settle_attach(s, sim);
  jn_settle_set_sample_fn(s, count_branches, &v);
  double y0[14] = {0.05};
  assert_int_equal(jn_sim_run(sim, y0, NULL, NULL), JN_OK);
  assert_int_equal(jn_settle_finish(s), JN_OK);
  int nv = 0;
  for (int b = 0; b < 16; b++) {
    nv += v.seen[b];
    assert_int_equal(jn_nnm_table_peek(t, b) != NULL, v.seen[b]);
  }
  assert_true(nv >= 2 && nv < 16);
  assert_int_equal(jn_nnm_table_n_computed(t), nv);
  /* O(1) lookup: the same object every time */
  const jn_nnm *a = NULL, *b = NULL;
  assert_int_equal(jn_nnm_table_get(t, 0, &a), JN_OK);
  assert_int_equal(jn_nnm_table_get(t, 0, &b), JN_OK);
  assert_ptr_equal(a, b);
  assert_int_equal(jn_nnm_table_fill(t), JN_OK);
  assert_int_equal(jn_nnm_table_n_computed(t), 16);
  /* projection: the manifold point projects onto itself with delta 0 */
  double w[2] = {0.03, -0.1}, y[14], wp[2], ym[14], d;
  jn_nnm_eval(jn_nnm_table_peek(t, 9), w, y);
  assert_int_equal(jn_nnm_table_project(t, 9, y, wp, ym, &d), JN_OK);
  assert_close(wp[0], w[0], 0);
  assert_close(wp[1], w[1], 0);
  assert_true(d < 1e-15);
  jn_sim_free(sim);
  jn_system_free(sys);
  jn_settle_free(s);
  jn_nnm_table_free(t);
  jn_model_free(model);
  /* unilateral tyres: 256 branches, the lifted ones have no NNM, and say so every time */
  const char *sets[1] = {"tyre.contact=unilateral"};
  model = load(ctx, "full-car-pwl", sets, 1);
  assert_int_equal(jn_nnm_table_create(ctx, jn_model_mech(model), 1, -1, 3, &t), JN_OK);
  assert_int_equal(jn_nnm_table_n_branches(t), 256);
  const jn_nnm *nn = NULL;
  assert_int_equal(jn_nnm_table_get(t, 16, &nn), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "lifted"));
  jn_ctx_clear(ctx);
  assert_int_equal(jn_nnm_table_get(t, 16, &nn), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "branch 16: "));
  assert_null(nn);
  assert_int_equal(jn_nnm_table_n_computed(t), 0);
  assert_int_equal(jn_nnm_table_get(t, 15, &nn), JN_OK);
  assert_int_equal(jn_nnm_table_n_computed(t), 1);
  assert_int_equal(jn_nnm_table_get(t, 256, &nn), JN_ERR_INPUT);
  jn_nnm_table_free(t);
  jn_model_free(model);
}

/* ---- the start rule --------------------------------------------------------------------- */

static void test_start_rule(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_model *model = load(ctx, "quarter-car-pwl", NULL, 0);
  const jn_mech *m = jn_model_mech(model);
  jn_nnm_table *t = NULL;
  int br[2], n, entered[2];
  assert_int_equal(jn_nnm_table_create(ctx, m, 1, -1, 7, &t), JN_OK);
  /* each branch's point enters the other one's sign pattern or its own; at -A every V flips */
  assert_int_equal(jn_nnm_table_consistent(t, 0.05, br, &n, entered), JN_OK);
  for (int b = 0; b < 2; b++) {
    double w[2] = {0.05, 0}, y[4];
    jn_nnm_eval(jn_nnm_table_peek(t, b), w, y);
    assert_int_equal(entered[b], V_of(y) >= 0 ? 1 : 0);
  }
  int n_plus = n, plus0 = br[0];
  assert_int_equal(jn_nnm_table_consistent(t, -0.05, br, &n, entered), JN_OK);
  assert_int_equal(n, n_plus);
  assert_int_equal(br[0], 1 - plus0); /* the linear branches are odd: the mirror image */
  /* --branch must be self-consistent; the message lists those that are */
  jn_settle_opts o;
  jn_settle_opts_default(&o);
  o.branch = 1 - plus0;
  jn_settle *s = NULL;
  assert_int_equal(jn_settle_run(ctx, m, &o, t, NULL, NULL, &s), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "not self-consistent"));
  assert_null(s);
  o.branch = plus0;
  o.sim.t_end = 0.2;
  assert_int_equal(jn_settle_run(ctx, m, &o, t, NULL, NULL, &s), JN_OK);
  assert_int_equal(jn_settle_initial_branch(s), plus0);
  assert_true(jn_settle_table(s) == t); /* a given table is used, not copied */
  jn_settle_free(s);
  jn_nnm_table_free(t);
  jn_model_free(model);
  /* none self-consistent: the cubic car's order-7 series at 0.05 m, and the message says the
   * series is unreliable there */
  model = load(ctx, "quarter-car-pwc", NULL, 0);
  jn_settle_opts_default(&o);
  o.amp = 0.05;
  o.order = 7;
  assert_int_equal(jn_settle_run(ctx, jn_model_mech(model), &o, NULL, NULL, NULL, &s),
                   JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "no branch is self-consistent"));
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "unreliable"));
  jn_model_free(model);
}

/* ---- the order / radius check ----------------------------------------------------------- */

static void test_reliability(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_model *model = load(ctx, "quarter-car-pwc", NULL, 0);
  const jn_mech *m = jn_model_mech(model);
  const struct {
    double amp;
    int order, reliable;
  } cases[3] = {{0.05, 3, 0}, {0.05, 5, 0}, {0.02, 7, 1}};
  for (int c = 0; c < 3; c++) {
    jn_settle *s = run(ctx, m, 1, cases[c].amp, cases[c].order, 1e-3, 1e-3, 1.0);
    jn_settle_residual r[2];
    int n = 0;
    assert_int_equal(jn_settle_residuals(s, r, 2, &n), JN_OK);
    assert_int_equal(n, 2);
    assert_int_equal(jn_settle_reliable(r, n, 1e-3), cases[c].reliable);
    for (int i = 0; i < n; i++) {
      /* the amplitude reached is about the start's; the residual is jn_nnm_check's */
      assert_true(r[i].amp > 0.9 * cases[c].amp && r[i].amp < 1.1 * cases[c].amp);
      jn_nnm_check_result chk;
      assert_int_equal(jn_nnm_check(ctx, jn_nnm_table_peek(jn_settle_table(s), r[i].branch),
                                    r[i].amp, 0.1, &chk),
                       JN_OK);
      assert_close(r[i].residual, chk.residual, 1e-12 * chk.residual);
      assert_close(r[i].relative, r[i].residual / r[i].amp, 0);
    }
    jn_settle_free(s);
  }
  jn_model_free(model);
}

static void test_bad_input(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_model *model = load(ctx, "quarter-car-pwl", NULL, 0);
  const jn_mech *m = jn_model_mech(model);
  jn_nnm_table *t = NULL;
  jn_settle *s = NULL;
  assert_int_equal(jn_nnm_table_create(ctx, m, 9, -1, 7, &t), JN_ERR_INPUT);
  assert_int_equal(jn_nnm_table_create(ctx, m, 1, 5, 7, &t), JN_ERR_INPUT);
  assert_int_equal(jn_nnm_table_create(ctx, m, 1, -1, 0, &t), JN_ERR_INPUT);
  assert_null(t);
  assert_int_equal(jn_nnm_table_create(ctx, m, 1, -1, 3, &t), JN_OK);
  assert_int_equal(jn_settle_create(ctx, t, 0.0, &s), JN_ERR_INPUT);
  assert_int_equal(jn_settle_create(ctx, t, NAN, &s), JN_ERR_INPUT);
  int br[2], n;
  assert_int_equal(jn_nnm_table_consistent(t, 0.0, br, &n, NULL), JN_ERR_INPUT);
  jn_settle_opts o;
  jn_settle_opts_default(&o);
  o.amp = INFINITY;
  assert_int_equal(jn_settle_run(ctx, m, &o, NULL, NULL, NULL, &s), JN_ERR_INPUT);
  jn_settle_free(NULL);
  jn_nnm_table_free(NULL);
  jn_nnm_table_free(t);
  jn_model_free(model);
}

/* The analysis keeps its run for the run's warnings: tolerances looser than the documented
 * range (rtol 1e-3) give one, rtol 1e-3 itself none, and the run's statistics are the kept
 * simulator's. An observer attached by hand (jn_settle_create) has no run of its own. */
static void test_run_warnings(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_model *model = load(ctx, "quarter-car-pwl", NULL, 0);
  const jn_mech *m = jn_model_mech(model);
  const double rtol[2] = {2e-3, 1e-3};
  for (int k = 0; k < 2; k++) {
    jn_settle *s = run_tols(ctx, m, 1, 0.05, 3, 1e-3, 1e-3, 1.0, rtol[k], 1e-12);
    const jn_sim *sim = jn_settle_sim(s);
    assert_non_null(sim);
    assert_int_equal(jn_sim_n_warnings(sim), k == 0 ? 1 : 0);
    if (k == 0) assert_non_null(strstr(jn_sim_warning(sim, 0), "rtol 0.002"));
    assert_int_equal(jn_sim_get_stats(sim)->steps, jn_settle_stats(s)->steps);
    jn_settle_free(s);
  }
  jn_nnm_table *t = NULL;
  jn_settle *s = NULL;
  assert_int_equal(jn_nnm_table_create(ctx, m, 1, -1, 3, &t), JN_OK);
  assert_int_equal(jn_settle_create(ctx, t, 1e-3, &s), JN_OK);
  assert_null(jn_settle_sim(s));
  jn_settle_free(s);
  jn_nnm_table_free(t);
  jn_model_free(model);
}

JN_TEST_MAIN(JN_TEST(test_pwl_eigenplanes), JN_TEST(test_pwl_closed_form),
             JN_TEST(test_tau_closed_form), JN_TEST(test_equal_coefficients),
             cmocka_unit_test(test_delta_after_direct), cmocka_unit_test(test_grid_convergence),
             JN_TEST(test_table_lazy), JN_TEST(test_start_rule), JN_TEST(test_reliability),
             JN_TEST(test_bad_input), JN_TEST(test_run_warnings))
