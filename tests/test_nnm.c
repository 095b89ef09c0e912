/* Shaw-Pierre NNMs against independent truths: for a linear model the manifold is the LAPACK
 * eigenplane of the state matrix (typed in here) and every higher term vanishes; for a
 * symmetric two-mass chain with cubic springs the in-phase and anti-phase modes are exactly
 * x2 = x1 and x2 = -x1 at any order; for a two-mass oscillator with a cubic spring the cubic
 * coefficients equal the ones derived by hand in docs/theory.md; the invariance residual of
 * eq. (3.3) at fixed K scales like |(u, v)|^(K+1) or better and falls as K grows; a trajectory
 * of the full model started on the manifold (jn_sim) stays on it, the closer the higher the
 * order; the full car's NNM 1 to order 9 at 0.05 m; the two-mode manifold; a clipped skyhook
 * branch between its clips (the force c_sky x1' on another row than V): its eigenvalue a root
 * of the characteristic polynomial written out, its order-1 manifold exactly invariant with a
 * linear spring, the residual scaling with a cubic one; bad input. */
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
#include "jounce/nnm.h"
#include "nnm_models.h"
#include "sim_run.h"
#include "testutil.h"

#define PI 3.14159265358979323846

static jn_nnm *make(jn_ctx *ctx, const jn_mech *m, int branch, int j, int master, int order) {
  jn_nnm *nn = NULL;
  int st = jn_nnm_create(ctx, m, branch, j, master, order, &nn);
  if (st != JN_OK) print_error("jn_nnm_create: %s\n", jn_ctx_errmsg(ctx));
  assert_int_equal(st, JN_OK);
  return nn;
}

/* The coefficient of state component c on u^p v^q. */
static double coef_pq(const jn_nnm *nn, int c, int p, int q) {
  for (int t = 0; t < jn_nnm_n_terms(nn); t++) {
    int e[2];
    jn_nnm_term_exps(nn, t, e);
    if (e[0] == p && e[1] == q) return jn_nnm_coef(nn, c, t);
  }
  return NAN;
}

static void nnm_residual(const double *uv, double *r, void *nn) { jn_nnm_residual(nn, uv, r); }

/* max over the circle |(u, v / w)| = A of the scaled residual |(r_x / w, r_y / w^2)|. */
static double residual_on_circle(const jn_nnm *nn, double A) {
  return tm_residual_on_circle(A, jn_nnm_omega(nn, 0), jn_nnm_ndof(nn), nnm_residual, (void *)nn);
}

static void test_linear_is_eigenplane(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *m = tm_quarter_car(ctx, 0, JN_DAMPER_LINEAR, 2000, 2000, 0, 0);
  /* state matrix of M x'' + C x' + K x = 0, typed in from Table 2 */
  double A[16], wr[4], wi[4], VR[16];
  tm_quarter_state_matrix(2000, A);
  assert_int_equal(LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'V', 4, A, 4, wr, wi, NULL, 1, VR, 4), 0);
  for (int j = 1; j <= 2; j++)
    for (int master = 0; master < 2; master++) {
      jn_nnm *nn = make(ctx, m, 0, j, master, 7);
      double lr, li;
      jn_nnm_lambda(nn, 0, &lr, &li);
      int col = tm_eig_column(wr, wi, 4, lr, li);
      assert_true(col >= 0);
      double complex psi[4];
      for (int i = 0; i < 4; i++)
        psi[i] = VR[col * 4 + i] + I * VR[(col + 1) * 4 + i];
      /* every component is the NNM's linear map of the master pair, on the eigenvector */
      for (int cc = 0; cc < 4; cc++) {
        double complex lin =
            coef_pq(nn, cc, 1, 0) * psi[master] + coef_pq(nn, cc, 0, 1) * psi[2 + master];
        assert_true(cabs(lin - psi[cc]) <
                    1e-10 * cabs(psi[master]) * (cc >= 2 ? cabs(lr + I * li) : 1));
        for (int t = 0; t < jn_nnm_n_terms(nn); t++) {
          int e[2];
          jn_nnm_term_exps(nn, t, e);
          if (e[0] + e[1] >= 2) assert_true(jn_nnm_coef(nn, cc, t) == 0.0);
        }
      }
      jn_nnm_free(nn);
    }
  jn_mech_free(m);
}

static void test_symmetric_chain(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *m = tm_sym_chain(ctx, 1.0, 0.5, 0.3, 0.2, 0.05);
  const int orders[3] = {3, 7, 15};
  for (int o = 0; o < 3; o++)
    for (int j = 1; j <= 2; j++) {
      double sign = j == 1 ? 1.0 : -1.0; /* in phase is the lower mode */
      jn_nnm *nn = make(ctx, m, 0, j, 0, orders[o]);
      for (int t = 0; t < jn_nnm_n_terms(nn); t++) {
        int e[2];
        jn_nnm_term_exps(nn, t, e);
        double wantX = (e[0] == 1 && e[1] == 0) ? sign : 0.0;
        double wantY = (e[0] == 0 && e[1] == 1) ? sign : 0.0;
        assert_close(jn_nnm_coef(nn, 1, t), wantX, 1e-11);
        assert_close(jn_nnm_coef(nn, 3, t), wantY, 1e-11);
      }
      /* the manifold is exact: no residual even at a large amplitude */
      assert_true(residual_on_circle(nn, 0.5) < 1e-12);
      jn_nnm_free(nn);
    }
  jn_mech_free(m);
}

/* x1'' = -2 x1 + x2 - g x1^3, x2'' = x1 - 3 x2, master u = x1: docs/theory.md derives
 * X = a1 u + a3 u^3 + a4 u v^2, Y = a1 v + b3 u^2 v + b4 v^3 with w^2 = (5 - sqrt 5) / 2,
 * a1 = 1 / (3 - w^2), beta = 3 + a1, a4 = -6 a3 / (beta - 7 w^2),
 * a3 = a1 g / (beta - 3 w^2 - 12 w^4 / (beta - 7 w^2)), b3 = 3 a3 - 2 w^2 a4, b4 = a4. */
static void test_hand_cubic(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *m = NULL;
  jn_law g1 = {0}, cp = {0}, g2 = {0};
  const double gam = 0.5;
  g1.k[1] = 1, g1.k[3] = gam, cp.k[1] = 1, g2.k[1] = 2;
  const int c0[1] = {0}, c1[1] = {1}, c01[2] = {0, 1};
  const double one[1] = {1}, pm[2] = {1, -1};
  assert_int_equal(jn_mech_create(ctx, 2, &m), JN_OK);
  jn_mech_set_coord(m, 0, "x1", 1);
  jn_mech_set_coord(m, 1, "x2", 1);
  jn_mech_add_element(m, "g1", 1, c0, one, &g1);
  jn_mech_add_element(m, "c", 2, c01, pm, &cp);
  jn_mech_add_element(m, "g2", 1, c1, one, &g2);
  double w2 = (5 - sqrt(5)) / 2, a1 = 1 / (3 - w2), beta = a1 + 3;
  double a3 = a1 * gam / ((beta - 3 * w2) - 12 * w2 * w2 / (beta - 7 * w2));
  double a4 = -6 * a3 / (beta - 7 * w2), b3 = 3 * a3 - 2 * w2 * a4, b4 = a4;
  for (int K = 3; K <= 9; K += 6) {
    jn_nnm *nn = make(ctx, m, 0, 1, 0, K);
    assert_close(jn_nnm_omega(nn, 0), sqrt(w2), 1e-13);
    assert_close(coef_pq(nn, 1, 1, 0), a1, 1e-13);
    assert_close(coef_pq(nn, 1, 0, 1), 0.0, 1e-13);
    assert_close(coef_pq(nn, 3, 0, 1), a1, 1e-13);
    assert_close(coef_pq(nn, 1, 3, 0), a3, 1e-13);
    assert_close(coef_pq(nn, 1, 1, 2), a4, 1e-13);
    assert_close(coef_pq(nn, 1, 2, 1), 0.0, 1e-13);
    assert_close(coef_pq(nn, 1, 0, 3), 0.0, 1e-13);
    assert_close(coef_pq(nn, 3, 2, 1), b3, 1e-13);
    assert_close(coef_pq(nn, 3, 0, 3), b4, 1e-13);
    assert_close(coef_pq(nn, 3, 3, 0), 0.0, 1e-13);
    assert_close(coef_pq(nn, 3, 1, 2), 0.0, 1e-13);
    jn_nnm_free(nn);
  }
  jn_mech_free(m);
}

/* Cubic spring and piecewise-cubic damper, both branches, both NNMs: the residual left by the
 * order-K series has degree >= K + 1 (here K + 2: odd laws), so halving the amplitude divides
 * it by at least 2^(K+1); and at fixed amplitude it falls with K. */
static void test_residual_scaling(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *m = tm_quarter_car(ctx, 5.5e6, JN_DAMPER_PIECEWISE_CUBIC, 1000, 3000, 4000, 12000);
  for (int b = 0; b < 2; b++)
    for (int j = 1; j <= 2; j++) {
      double A = j == 1 ? 0.02 : 0.005, prev = HUGE_VAL;
      for (int K = 1; K <= 9; K += 2) {
        jn_nnm *nn = make(ctx, m, b, j, -1, K);
        double r1 = residual_on_circle(nn, A), r2 = residual_on_circle(nn, A / 2);
        assert_true(r1 / r2 > 0.9 * (double)(1 << (K + 1)));
        assert_true(r1 < 0.5 * prev);
        prev = r1;
        jn_nnm_free(nn);
      }
    }
  jn_mech_free(m);
}

typedef struct {
  const jn_nnm *nn;
  double max_r;
} drift_acc;

static int on_out(double t, const double *y, int branch, int kind, void *ud) {
  (void)t, (void)branch, (void)kind;
  drift_acc *a = ud;
  double r[64], s = 0;
  jn_nnm_deviation(a->nn, y, r);
  for (int c = 0; c < 2 * jn_nnm_ndof(a->nn); c++)
    s += r[c] * r[c];
  a->max_r = fmax(a->max_r, sqrt(s));
  return 0;
}

/* max over ten periods of |r| (m, velocities divided by w) of the full model's trajectory
 * started on the order-K manifold at u = A, v = 0. */
static double drift(jn_ctx *ctx, const jn_mech *m, int j, int K, double A) {
  jn_nnm *nn = make(ctx, m, 0, j, -1, K);
  double li, lr;
  jn_nnm_lambda(nn, 0, &lr, &li);
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 10 * 2 * PI / li, o.rtol = 1e-12, o.atol = 1e-15;
  o.dt_out = o.t_end / 2000;
  jn_test_run r = jn_test_run_mech(ctx, m, 0, &o, 0);
  drift_acc acc = {nn, 0.0};
  jn_sim_set_output(r.sim, on_out, &acc);
  double w[2] = {A, 0}, y0[64];
  jn_nnm_eval(nn, w, y0);
  assert_int_equal(jn_sim_run(r.sim, y0, NULL, NULL), JN_OK);
  jn_test_run_free(&r);
  jn_nnm_free(nn);
  return acc.max_r;
}

static void test_trajectory_stays_on(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *m = tm_quarter_car(ctx, 5.5e6, JN_DAMPER_LINEAR, 2000, 2000, 0, 0);
  const double A = 0.05;
  double d1 = drift(ctx, m, 1, 1, A), d3 = drift(ctx, m, 1, 3, A), d5 = drift(ctx, m, 1, 5, A),
         d7 = drift(ctx, m, 1, 7, A);
  print_message("drift at %g m: K=1 %.3e K=3 %.3e K=5 %.3e K=7 %.3e\n", A, d1, d3, d5, d7);
  assert_true(d3 < 0.3 * d1 && d5 < 0.3 * d3 && d7 < 0.5 * d5);
  assert_true(d7 < 1e-3 * A);
  /* at fixed K the drift scales like A^(K+1) or better */
  double h3 = drift(ctx, m, 1, 3, A / 2);
  assert_true(d3 / h3 > 0.8 * 16);
  jn_mech_free(m);
}

/* The done-when of the issue, on the library: full car NNM 1, order 9, amplitude 0.05. */
static void test_full_car(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *m = tm_full_car(ctx);
  jn_nnm *n1 = make(ctx, m, 0, 1, -1, 1), *n9 = make(ctx, m, 0, 1, -1, 9);
  assert_int_equal(jn_nnm_master(n9, 0), 0); /* heave z dominates NNM 1 */
  double r1 = residual_on_circle(n1, 0.05), r9 = residual_on_circle(n9, 0.05);
  print_message("full car NNM 1 residual at 0.05: K=1 %.3e, K=9 %.3e\n", r1, r9);
  assert_true(r9 < r1 / 100);
  for (int d = 2; d <= 9; d++) {
    const jn_nnm_order_info *in = jn_nnm_info(n9, d);
    assert_int_equal(in->degree, d);
    assert_true(in->rcond > 0 && in->rcond <= 1);
    assert_int_equal(in->n_unknowns, 12 * (d + 1));
  }
  /* the drift of the full model started on the manifold, through jn_nnm_check */
  jn_nnm_check_result c1, c9;
  assert_int_equal(jn_nnm_check(ctx, n1, 0.05, 10, &c1), JN_OK);
  assert_int_equal(jn_nnm_check(ctx, n9, 0.05, 10, &c9), JN_OK);
  print_message("full car NNM 1 drift at 0.05: K=1 %.3e, K=9 %.3e\n", c1.drift, c9.drift);
  assert_close(c9.residual, r9, 0.05 * r9); /* the check's disc includes the circle */
  assert_true(c9.drift < c1.drift / 100);
  jn_nnm *n3 = make(ctx, m, 0, 1, -1, 3);
  jn_nnm_check_result c3;
  assert_int_equal(jn_nnm_check(ctx, n3, 0.05, 10, &c3), JN_OK);
  assert_true(c9.drift < c3.drift && c3.drift < c1.drift);
  jn_nnm_free(n3);
  jn_nnm_free(n1);
  jn_nnm_free(n9);
  /* order 15 works for every NNM */
  for (int j = 1; j <= 7; j++) {
    jn_nnm *nn = make(ctx, m, 0, j, -1, 15);
    double w[2] = {1e-3, 0}, y[14], y1[14];
    jn_nnm_eval(nn, w, y);
    jn_nnm *lin = make(ctx, m, 0, j, jn_nnm_master(nn, 0), 1);
    jn_nnm_eval(lin, w, y1);
    for (int c = 0; c < 14; c++)
      assert_close(y[c], y1[c], 1e-3 * 1e-3 * (c < 7 ? 1 : jn_nnm_omega(nn, 0)));
    jn_nnm_free(lin);
    jn_nnm_free(nn);
  }
  jn_mech_free(m);
}

static double residual_4d(const jn_nnm *nn, double A) {
  double w = jn_nnm_omega(nn, 0), mx = 0;
  unsigned s = 12345;
  for (int k = 0; k < 200; k++) {
    double p[4], nrm = 0, r[64], sum = 0;
    for (int i = 0; i < 4; i++) {
      s = s * 1103515245u + 12345u;
      p[i] = ((s >> 8) & 0xffffff) / (double)0xffffff * 2 - 1;
      nrm += p[i] * p[i];
    }
    double ww[4] = {A * p[0] / sqrt(nrm), A * w * p[1] / sqrt(nrm), A * p[2] / sqrt(nrm),
                    A * w * p[3] / sqrt(nrm)};
    jn_nnm_residual(nn, ww, r);
    for (int c = 0; c < 14; c++) {
      double q = c < 7 ? r[c] / w : r[c] / (w * w);
      sum += q * q;
    }
    mx = fmax(mx, sqrt(sum));
  }
  return mx;
}

/* The front wheel-hop pair (NNMs 6 and 7, 1:1) as one four-dimensional manifold over x1, x2. */
static void test_pair_manifold(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *m = tm_full_car(ctx);
  const int nums[2] = {6, 7}, masters[2] = {3, 4};
  double prev = HUGE_VAL;
  for (int K = 1; K <= 7; K += 2) {
    jn_nnm *nn = NULL;
    assert_int_equal(jn_nnm_create_pair(ctx, m, 0, nums, masters, K, &nn), JN_OK);
    assert_int_equal(jn_nnm_dim(nn), 2);
    double r = residual_4d(nn, 0.01), h = residual_4d(nn, 0.005);
    print_message("pair manifold K=%d residual at 0.01: %.3e, at 0.005: %.3e\n", K, r, h);
    assert_true(r < prev && r / h > 0.6 * (double)(1 << (K + 1)));
    prev = r;
    jn_nnm_free(nn);
  }
  jn_mech_free(m);
}

static void test_bad_input(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *m = tm_quarter_car(ctx, 0, JN_DAMPER_PIECEWISE_LINEAR, 1000, 3000, 0, 0);
  jn_nnm *nn = NULL;
  assert_int_equal(jn_nnm_create(ctx, m, 2, 1, -1, 5, &nn), JN_ERR_INPUT);
  assert_int_equal(jn_nnm_create(ctx, m, 0, 3, -1, 5, &nn), JN_ERR_INPUT);
  assert_int_equal(jn_nnm_create(ctx, m, 0, 1, 2, 5, &nn), JN_ERR_INPUT);
  assert_int_equal(jn_nnm_create(ctx, m, 0, 1, -1, 0, &nn), JN_ERR_INPUT);
  assert_int_equal(jn_nnm_create(ctx, m, 0, 1, -1, JN_NNM_MAX_ORDER + 1, &nn), JN_ERR_INPUT);
  assert_null(nn);
  const int nums[2] = {1, 2}, ms[2] = {-1, -1};
  assert_int_equal(jn_nnm_create_pair(ctx, m, 0, nums, ms, 3, &nn), JN_ERR_INPUT); /* no slave */
  jn_mech_free(m);
  /* a locked suspension: body and wheel bounce together on the tyre (NNM 2), the relative
   * motion is two real eigenvalues, the slow one NNM 1 */
  m = tm_quarter_car(ctx, 0, JN_DAMPER_LINEAR, 2e6, 2e6, 0, 0);
  assert_int_equal(jn_nnm_create(ctx, m, 0, 2, -1, 3, &nn), JN_OK);
  assert_close(jn_nnm_omega(nn, 0), sqrt(258000 / (592.25 + 108.5)), 0.05);
  jn_nnm_free(nn);
  nn = NULL;
  assert_int_equal(jn_nnm_create(ctx, m, 0, 1, -1, 3, &nn), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "overdamped"));
  jn_mech_free(m);
}

/* Between the clips (branch 3: rebound, above c_min, below c_max; branch 4 the same in
 * compression) the damper gives c_sky x1': M x1'' = -k U - c x1', m x2'' = k U + c x1' - kt x2,
 * so lambda solves det [[M l^2 + c l + k, -k], [-(c l + k), m l^2 + k + kt]] = 0. */
static void test_clipped_between_clips(void **state) {
  jn_ctx *ctx = *state;
  const double M = 592.25, m2 = 108.5, k = 55000, kt = 258000, c = 2500;
  jn_mech *lin = tm_semiactive_quarter(ctx, "clipped-skyhook", 0, 0.0);
  jn_mech *cub = tm_semiactive_quarter(ctx, "clipped-skyhook", 0, 5.5e6);
  assert_non_null(lin);
  assert_non_null(cub);
  for (int b = 3; b <= 4; b++)
    for (int j = 1; j <= 2; j++) {
      jn_nnm *n1 = make(ctx, lin, b, j, -1, 1), *n5 = make(ctx, lin, b, j, -1, 5);
      double re, im;
      jn_nnm_lambda(n1, 0, &re, &im);
      double complex l = re + I * im;
      double complex det = (M * l * l + c * l + k) * (m2 * l * l + k + kt) - k * (c * l + k);
      double scale = (M * cabs(l * l) + c * cabs(l) + k) * (m2 * cabs(l * l) + k + kt);
      assert_true(cabs(det) < 1e-12 * scale);
      double A = j == 1 ? 0.02 : 0.005;
      /* a linear flow: the eigenplane is invariant, and no higher term appears */
      assert_true(residual_on_circle(n1, A) < 1e-12 * A);
      assert_true(residual_on_circle(n5, A) < 1e-12 * A);
      jn_nnm_free(n1);
      jn_nnm_free(n5);
      double prev = HUGE_VAL;
      for (int K = 1; K <= 7; K += 2) {
        jn_nnm *nn = make(ctx, cub, b, j, -1, K);
        double r1 = residual_on_circle(nn, A), r2 = residual_on_circle(nn, A / 2);
        /* down to rounding (1e-16 of A at A / 2) */
        if (r2 > 1e-14 * A) assert_true(r1 / r2 > 0.9 * (double)(1 << (K + 1)));
        assert_true(r1 < 0.5 * prev);
        prev = r1;
        jn_nnm_free(nn);
      }
    }
  jn_mech_free(lin);
  jn_mech_free(cub);
}

JN_TEST_MAIN(TM_TEST(test_linear_is_eigenplane), TM_TEST(test_symmetric_chain),
             TM_TEST(test_hand_cubic), TM_TEST(test_residual_scaling),
             TM_TEST(test_trajectory_stays_on), TM_TEST(test_full_car), TM_TEST(test_pair_manifold),
             TM_TEST(test_clipped_between_clips), TM_TEST(test_bad_input))
