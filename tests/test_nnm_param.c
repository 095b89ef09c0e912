/* The parametrisation method against independent truths: for a linear model W is the LAPACK
 * eigenvector plane of the state matrix (typed in here) and R the linear eigenvalue, with
 * every higher term exactly zero; for the Duffing oscillator x'' + c x' + w0^2 x + k3 x^3 = 0
 * the normal-form coefficient of z^2 conj(z) is 3 i k3 / (8 w_d) (derived below, and in
 * docs/theory.md) and the backbone approaches the exact elliptic-integral one as the order
 * grows; the symmetric chain's in-phase mode x2 = x1 is exact at any order; the residual falls
 * with the order at fixed amplitude and scales with the amplitude at fixed order; the
 * manifold is the graph method's at equal master values (both are the same invariant
 * manifold), in both styles and in a piecewise branch; the full car's check; bad input. */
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
#include "jounce/nnm_param.h"
#include "nnm_models.h"
#include "testutil.h"

#define PI 3.14159265358979323846

static jn_nnm_param *make(jn_ctx *ctx, const jn_mech *m, int branch, int j, int master, int order,
                          jn_param_style style) {
  jn_nnm_param *p = NULL;
  int st = jn_nnm_param_create(ctx, m, branch, j, master, order, style, &p);
  if (st != JN_OK) print_error("jn_nnm_param_create: %s\n", jn_ctx_errmsg(ctx));
  assert_int_equal(st, JN_OK);
  return p;
}

static double complex wcoef(const jn_nnm_param *p, int c, int pe, int qe) {
  for (int t = 0; t < jn_nnm_param_n_terms(p); t++) {
    int e[2];
    double re, im;
    jn_nnm_param_term_exps(p, t, e);
    jn_nnm_param_w_coef(p, c, t, &re, &im);
    if (e[0] == pe && e[1] == qe) return re + I * im;
  }
  return NAN;
}

static double complex rcoef(const jn_nnm_param *p, int pe, int qe) {
  for (int t = 0; t < jn_nnm_param_n_terms(p); t++) {
    int e[2];
    double re, im;
    jn_nnm_param_term_exps(p, t, e);
    jn_nnm_param_r_coef(p, t, &re, &im);
    if (e[0] == pe && e[1] == qe) return re + I * im;
  }
  return NAN;
}

/* One unit mass on a spring w0^2 U + k2 U^2 + k3 U^3 and a damper c V. */
static jn_mech *duffing2(jn_ctx *ctx, double w0, double k2, double k3, double c) {
  jn_law L = {0};
  L.k[1] = w0 * w0, L.k[2] = k2, L.k[3] = k3;
  L.damper = c > 0 ? JN_DAMPER_LINEAR : JN_DAMPER_NONE;
  L.c1[0] = L.c1[1] = c;
  const int c0[1] = {0};
  const double one[1] = {1};
  jn_mech *m = NULL;
  if (jn_mech_create(ctx, 1, &m) || jn_mech_set_coord(m, 0, "x", 1.0) ||
      jn_mech_add_element(m, "spring", 1, c0, one, &L)) {
    jn_mech_free(m);
    return NULL;
  }
  return m;
}

static jn_mech *duffing(jn_ctx *ctx, double w0, double k3, double c) {
  return duffing2(ctx, w0, 0.0, k3, c);
}

/* Two unit masses with quadratic and cubic springs (even laws: every degree has terms):
 * ground spring U + 0.4 U^2 + 0.5 U^3 and damper 0.05 V on mass 1, coupling U + 0.3 U^2,
 * ground spring 2 U and damper 0.05 V on mass 2. */
static jn_mech *quadratic_chain(jn_ctx *ctx) {
  jn_law g1 = {0}, g2 = {0}, cp = {0};
  g1.k[1] = 1, g1.k[2] = 0.4, g1.k[3] = 0.5, cp.k[1] = 1, cp.k[2] = 0.3, g2.k[1] = 2;
  g1.damper = g2.damper = JN_DAMPER_LINEAR;
  g1.c1[0] = g1.c1[1] = g2.c1[0] = g2.c1[1] = 0.05;
  const int c0[1] = {0}, c1[1] = {1}, c01[2] = {0, 1};
  const double one[1] = {1}, pm[2] = {1, -1};
  jn_mech *m = NULL;
  if (jn_mech_create(ctx, 2, &m) || jn_mech_set_coord(m, 0, "x1", 1.0) ||
      jn_mech_set_coord(m, 1, "x2", 1.0) || jn_mech_add_element(m, "g1", 1, c0, one, &g1) ||
      jn_mech_add_element(m, "g2", 1, c1, one, &g2) ||
      jn_mech_add_element(m, "coupling", 2, c01, pm, &cp)) {
    jn_mech_free(m);
    return NULL;
  }
  return m;
}

/* max over the master circle |(u, v / w)| = A of the scaled |(r_x / w, r_y / w^2)| of the
 * residual of the manifold as a set (graph = 1) or with R (graph = 0). */
typedef struct {
  const jn_nnm_param *p;
  int graph;
} param_case;

static void param_residual(const double *uv, double *r, void *user_data) {
  const param_case *c = user_data;
  double xi[2];
  assert_int_equal(jn_nnm_param_from_masters(c->p, uv, NULL, xi), JN_OK);
  if (c->graph)
    jn_nnm_param_residual_graph(c->p, xi, r);
  else
    jn_nnm_param_residual(c->p, xi, r);
}

static double residual_on_circle(const jn_nnm_param *p, double A, int graph) {
  param_case c = {p, graph};
  return tm_residual_on_circle(A, jn_nnm_param_omega(p), jn_nnm_param_ndof(p), param_residual, &c);
}

static void test_linear_is_eigenplane(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *m = tm_quarter_car(ctx, 0, JN_DAMPER_LINEAR, 2000, 2000, 0, 0);
  double A[16], Ac[16], wr[4], wi[4], VR[16];
  tm_quarter_state_matrix(2000, A);
  memcpy(Ac, A, sizeof A);
  assert_int_equal(LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'V', 4, Ac, 4, wr, wi, NULL, 1, VR, 4), 0);
  for (int style = 0; style < 2; style++)
    for (int j = 1; j <= 2; j++)
      for (int master = 0; master < 2; master++) {
        jn_nnm_param *p = make(ctx, m, 0, j, master, 7, style);
        double lr, li;
        jn_nnm_param_lambda(p, &lr, &li);
        double complex lam = lr + I * li;
        int col = tm_eig_column(wr, wi, 4, lr, li);
        assert_true(col >= 0);
        /* W's degree-1 coefficient is LAPACK's eigenvector, scaled to 1/2 on the master */
        double complex psi[4], phi[4];
        for (int i = 0; i < 4; i++) {
          psi[i] = VR[col * 4 + i] + I * VR[(col + 1) * 4 + i];
          phi[i] = wcoef(p, i, 1, 0);
        }
        assert_close(creal(phi[master]), 0.5, 1e-14);
        assert_close(cimag(phi[master]), 0.0, 1e-14);
        for (int i = 0; i < 4; i++) {
          double complex want = psi[i] / (2 * psi[master]);
          assert_true(cabs(phi[i] - want) < 1e-10 * (i >= 2 ? cabs(lam) : 1.0));
          assert_true(cabs(wcoef(p, i, 0, 1) - conj(phi[i])) == 0.0);
        }
        /* R = lambda z, everything beyond degree 1 exactly zero */
        assert_true(cabs(rcoef(p, 1, 0) - lam) < 1e-12 * cabs(lam));
        for (int t = 0; t < jn_nnm_param_n_terms(p); t++) {
          int e[2];
          double re, im;
          jn_nnm_param_term_exps(p, t, e);
          jn_nnm_param_r_coef(p, t, &re, &im);
          if (e[0] + e[1] >= 2 || e[1] == 1) assert_true(re == 0.0 && im == 0.0);
          for (int cc = 0; cc < 4 && e[0] + e[1] >= 2; cc++) {
            jn_nnm_param_w_coef(p, cc, t, &re, &im);
            assert_true(re == 0.0 && im == 0.0);
          }
        }
        /* the plane is invariant and R its flow: no residual even far out */
        assert_true(residual_on_circle(p, 0.5, 0) < 1e-9);
        jn_nnm_param_free(p);
      }
  jn_mech_free(m);
}

/* The exact conservative Duffing backbone (tm_duffing_omega, by the AGM). */
static double duffing_omega(double w0, double k3, double a) {
  return tm_duffing_omega(w0 * w0, k3, a);
}

/* x'' + c x' + w0^2 x + k3 x^3 = 0 with y = (x, x'), phi = (1, lambda) / 2 (so x = Re z),
 * left eigenvector l = (lambda + c, 1) b with l phi = 1: b = 2 / (2 lambda + c) = 1 / (i w_d).
 * The cubic force's z^2 conj(z) coefficient is -k3 3/8 in the velocity row; the normal form
 * keeps it in R: r_21 = l h = -3 k3 / (8 i w_d) = 3 i k3 / (8 w_d). Undamped, w_d = w0 and the
 * backbone is w(a) = w0 + 3 k3 a^2 / (8 w0) + O(a^4). */
static void test_duffing_normal_form(void **state) {
  jn_ctx *ctx = *state;
  const double w0 = 2.0, k3 = 0.7;
  for (int damped = 0; damped < 2; damped++) {
    double c = damped ? 0.3 : 0.0, wd = sqrt(w0 * w0 - c * c / 4);
    jn_mech *m = duffing(ctx, w0, k3, c);
    jn_nnm_param *p = make(ctx, m, 0, 1, -1, 9, JN_PARAM_NORMAL_FORM);
    double complex r21 = rcoef(p, 2, 1);
    assert_close(creal(r21), 0.0, 1e-14);
    assert_close(cimag(r21), 3 * k3 / (8 * wd), 1e-14);
    assert_close(creal(rcoef(p, 1, 0)), -c / 2, 1e-14);
    assert_close(cimag(rcoef(p, 1, 0)), wd, 1e-13);
    /* only z^(q+1) conj(z)^q in R */
    for (int t = 0; t < jn_nnm_param_n_terms(p); t++) {
      int e[2];
      double re, im;
      jn_nnm_param_term_exps(p, t, e);
      jn_nnm_param_r_coef(p, t, &re, &im);
      if (e[0] != e[1] + 1) assert_true(re == 0.0 && im == 0.0);
    }
    jn_nnm_param_free(p);
    jn_mech_free(m);
  }
  /* with a quadratic term the degree-2 terms of W feed the cubic one: Lindstedt's
   * w = w0 + (3 k3 / (8 w0) - 5 k2^2 / (12 w0^3)) a^2 (Nayfeh, Nonlinear Oscillations 4.2) */
  {
    const double k2 = 0.9;
    jn_mech *m = duffing2(ctx, w0, k2, k3, 0.0);
    jn_nnm_param *p = make(ctx, m, 0, 1, -1, 7, JN_PARAM_NORMAL_FORM);
    assert_close(cimag(rcoef(p, 2, 1)), 3 * k3 / (8 * w0) - 5 * k2 * k2 / (12 * pow(w0, 3)), 1e-14);
    assert_close(creal(rcoef(p, 2, 1)), 0.0, 1e-14);
    jn_nnm_param_free(p);
    jn_mech_free(m);
  }
  /* the backbone's leading coefficient, and convergence to the exact backbone with order */
  jn_mech *m = duffing(ctx, w0, k3, 0.0);
  jn_nnm_param_backbone_point b;
  const int orders[3] = {5, 9, 15};
  double err[3];
  for (int o = 0; o < 3; o++) {
    jn_nnm_param *p = make(ctx, m, 0, 1, -1, orders[o], JN_PARAM_NORMAL_FORM);
    if (o == 0) {
      const double a = 1e-3;
      assert_int_equal(jn_nnm_param_backbone_at(ctx, p, a, &b), JN_OK);
      assert_close(b.amp, a, 1e-15);
      assert_close((b.omega - w0) / (a * a), 3 * k3 / (8 * w0), 1e-5);
      assert_close(b.damping, 0.0, 1e-15);
    }
    const double a = 0.8; /* k3 a^2 / w0^2 = 0.11 */
    assert_int_equal(jn_nnm_param_backbone_at(ctx, p, a, &b), JN_OK);
    err[o] = fabs(b.omega - duffing_omega(w0, k3, a)) / w0;
    jn_nnm_param_free(p);
  }
  print_message("duffing backbone at k3 a^2 / w0^2 = 0.11 against the elliptic integral: orders 5, "
                "9, 15: %.1e %.1e %.1e\n",
                err[0], err[1], err[2]);
  assert_true(err[0] < 1e-3);
  assert_true(err[1] < err[0] / 10);
  assert_true(err[2] < err[1] / 10);
  assert_true(err[2] < 1e-7);
  jn_mech_free(m);
}

static void test_symmetric_chain(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *m = tm_sym_chain(ctx, 1.0, 0.5, 0.3, 0.2, 0.05);
  for (int j = 1; j <= 2; j++) {
    double sign = j == 1 ? 1.0 : -1.0;
    jn_nnm_param *p = make(ctx, m, 0, j, 0, 11, JN_PARAM_NORMAL_FORM);
    for (int t = 0; t < jn_nnm_param_n_terms(p); t++)
      for (int c = 0; c < 2; c++) {
        double r0, i0, r1, i1;
        jn_nnm_param_w_coef(p, 2 * c, t, &r0, &i0);
        jn_nnm_param_w_coef(p, 2 * c + 1, t, &r1, &i1);
        assert_close(r1, sign * r0, 1e-11 * (1 + fabs(r0)));
        assert_close(i1, sign * i0, 1e-11 * (1 + fabs(i0)));
      }
    assert_true(residual_on_circle(p, 0.3, 1) < 1e-12);
    jn_nnm_param_free(p);
  }
  jn_mech_free(m);
}

/* Quarter car with a cubic spring, each NNM over its dominant coordinate (the body's share
 * of the wheel hop is small): at 0.05 m the residual falls order by order (odd laws:
 * K = 1, 3, 5, 7, 9), with and without R; at K = 5 halving the amplitude divides it by at
 * least 2^(K+1) (the first neglected degree is K + 2). */
static void test_residual_falls(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *m = tm_quarter_car(ctx, 5.5e6, JN_DAMPER_LINEAR, 2000, 2000, 0, 0);
  for (int j = 1; j <= 2; j++) {
    double prev = HUGE_VAL, prev_r = HUGE_VAL;
    for (int K = 1; K <= 9; K += 2) {
      jn_nnm_param *p = make(ctx, m, 0, j, -1, K, JN_PARAM_NORMAL_FORM);
      double r = residual_on_circle(p, 0.05, 1), rr = residual_on_circle(p, 0.05, 0);
      assert_true(r < prev / 3);
      assert_true(rr < prev_r / 3);
      prev = r, prev_r = rr;
      if (K == 5) {
        double r2 = residual_on_circle(p, 0.025, 1);
        assert_true(r2 < r / 64);
      }
      jn_nnm_param_free(p);
    }
  }
  jn_mech_free(m);
}

/* Largest scaled difference between the parametrised manifold and the graph NNM at equal
 * master values on the circle |(u, v / w)| = A. */
static double graph_gap(const jn_nnm_param *p, const jn_nnm *g, double A) {
  int n = jn_nnm_param_ndof(p);
  double w = jn_nnm_param_omega(p), mx = 0.0;
  for (int k = 0; k < 32; k++) {
    double th = 2 * PI * k / 32, wv[2] = {A * cos(th), A * w * sin(th)}, xi[2], y1[64], y2[64];
    assert_int_equal(jn_nnm_param_from_masters(p, wv, NULL, xi), JN_OK);
    jn_nnm_param_eval(p, xi, y1);
    jn_nnm_eval(g, wv, y2);
    for (int c = 0; c < 2 * n; c++)
      mx = fmax(mx, fabs(y1[c] - y2[c]) / (c < n ? 1.0 : w));
  }
  return mx;
}

static void test_agrees_with_graph(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *fc = tm_full_car(ctx);
  double prev = HUGE_VAL;
  for (int K = 3; K <= 11; K += 4) {
    jn_nnm *g = NULL;
    assert_int_equal(jn_nnm_create(ctx, fc, 0, 1, -1, K, &g), JN_OK);
    for (int style = 0; style < 2; style++) {
      jn_nnm_param *p = make(ctx, fc, 0, 1, -1, K, style);
      assert_int_equal(jn_nnm_param_master(p), jn_nnm_master(g, 0));
      double gap = graph_gap(p, g, 0.01);
      print_message("full car NNM 1, order %d, %s style: %.1e m from the graph method at 0.01 m\n",
                    K, style ? "graph" : "normal-form", gap);
      /* both are order-K truncations of one manifold: they differ at degree K + 2 */
      assert_true(gap < 1e-5 * pow(0.01 / 0.05, K - 1));
      if (style == 0) {
        assert_true(gap < prev / 10);
        prev = gap;
        /* the gap is of degree K + 2: at five times the amplitude, 5^(K+1) times larger */
        assert_true(graph_gap(p, g, 0.05) > gap * pow(5, K + 1));
      }
      jn_nnm_param_free(p);
    }
    jn_nnm_free(g);
  }
  jn_mech_free(fc);
  /* a piecewise branch: quarter car with piecewise-cubic damper, rebound (branch 1) */
  jn_mech *qc = tm_quarter_car(ctx, 5.5e6, JN_DAMPER_PIECEWISE_CUBIC, 1000, 3000, 4000, 12000);
  for (int branch = 0; branch < 2; branch++) {
    jn_nnm *g = NULL;
    assert_int_equal(jn_nnm_create(ctx, qc, branch, 1, 0, 9, &g), JN_OK);
    jn_nnm_param *p = make(ctx, qc, branch, 1, 0, 9, JN_PARAM_NORMAL_FORM);
    /* the cubic rebound damper shortens the range of both series (both diverge near 0.05 m
     * in branch 1), so the degree-11 gap at 0.01 m is larger there */
    assert_true(graph_gap(p, g, 0.01) < (branch ? 1e-9 : 1e-12));
    jn_nnm_param_free(p);
    jn_nnm_free(g);
  }
  jn_mech_free(qc);
  /* even laws: every degree has terms, in both styles, for both modes */
  jn_mech *qd = quadratic_chain(ctx);
  for (int j = 1; j <= 2; j++) {
    jn_nnm *g = NULL;
    assert_int_equal(jn_nnm_create(ctx, qd, 0, j, -1, 8, &g), JN_OK);
    for (int style = 0; style < 2; style++) {
      jn_nnm_param *p = make(ctx, qd, 0, j, -1, 8, style);
      /* the first degree the two truncations differ in is 9: doubling the amplitude
       * multiplies the gap by 2^9 */
      double gap = graph_gap(p, g, 0.1);
      assert_true(gap < 1e-9);
      assert_true(graph_gap(p, g, 0.2) > gap * pow(2, 8.5));
      jn_nnm_param_free(p);
    }
    jn_nnm_free(g);
  }
  jn_mech_free(qd);
}

/* The full car's NNM 1 at 0.05 m, the test for the graph method: order 9 is more than
 * 100 times better than the linear mode in residual and drift, and within a factor 3 of the
 * graph method measured the same way. */
static void test_full_car_check(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *fc = tm_full_car(ctx);
  jn_nnm_param_check_result r1, r9;
  jn_nnm_check_result g9;
  jn_nnm_param *p1 = make(ctx, fc, 0, 1, -1, 1, JN_PARAM_NORMAL_FORM);
  jn_nnm_param *p9 = make(ctx, fc, 0, 1, -1, 9, JN_PARAM_NORMAL_FORM);
  jn_nnm *g = NULL;
  assert_int_equal(jn_nnm_create(ctx, fc, 0, 1, -1, 9, &g), JN_OK);
  assert_int_equal(jn_nnm_param_check(ctx, p1, 0.05, 10, &r1), JN_OK);
  assert_int_equal(jn_nnm_param_check(ctx, p9, 0.05, 10, &r9), JN_OK);
  assert_int_equal(jn_nnm_check(ctx, g, 0.05, 10, &g9), JN_OK);
  assert_int_equal(r9.unreached, 0);
  assert_int_equal(r9.residual_points, 384);
  assert_true(r9.residual < r1.residual / 100);
  assert_true(r9.drift < r1.drift / 100);
  assert_true(r9.residual < 3 * g9.residual && g9.residual < 3 * r9.residual);
  assert_true(r9.drift < 3 * g9.drift && g9.drift < 3 * r9.drift);
  /* the linear manifolds are the same plane: the order-1 measures agree */
  jn_nnm *g1 = NULL;
  jn_nnm_check_result gr1;
  assert_int_equal(jn_nnm_create(ctx, fc, 0, 1, -1, 1, &g1), JN_OK);
  assert_int_equal(jn_nnm_check(ctx, g1, 0.05, 10, &gr1), JN_OK);
  assert_close(r1.residual, gr1.residual, 1e-9 * gr1.residual);
  assert_close(r1.drift, gr1.drift, 1e-6 * gr1.drift);
  jn_nnm_free(g1);
  jn_nnm_free(g);
  jn_nnm_param_free(p1);
  jn_nnm_param_free(p9);
  jn_mech_free(fc);
}

static void test_bad_input(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *fc = tm_full_car(ctx);
  jn_nnm_param *p = NULL;
  assert_int_equal(jn_nnm_param_create(ctx, fc, 0, 8, -1, 5, 0, &p), JN_ERR_INPUT);
  assert_int_equal(jn_nnm_param_create(ctx, fc, 0, 1, -1, 0, 0, &p), JN_ERR_INPUT);
  assert_int_equal(jn_nnm_param_create(ctx, fc, 0, 1, -1, JN_NNM_MAX_ORDER + 1, 0, &p),
                   JN_ERR_INPUT);
  assert_int_equal(jn_nnm_param_create(ctx, fc, 1, 1, -1, 5, 0, &p), JN_ERR_INPUT);
  assert_int_equal(jn_nnm_param_create(ctx, fc, 0, 1, -1, 5, (jn_param_style)7, &p), JN_ERR_INPUT);
  /* heave does not roll: beta cannot normalise z */
  assert_int_equal(jn_nnm_param_create(ctx, fc, 0, 1, 2, 5, 0, &p), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "master"));
  assert_null(p);
  p = make(ctx, fc, 0, 1, -1, 5, JN_PARAM_GRAPH_STYLE);
  jn_nnm_param_backbone_point b;
  assert_int_equal(jn_nnm_param_backbone(ctx, p, 0.01, &b), JN_ERR_INPUT);
  jn_nnm_param_check_result r;
  assert_int_equal(jn_nnm_param_check(ctx, p, -1, 10, &r), JN_ERR_INPUT);
  jn_nnm_param_free(p);
  jn_nnm_param_free(NULL);
  jn_param_style s;
  assert_int_equal(jn_param_style_from_name("graph", &s), JN_OK);
  assert_int_equal(s, JN_PARAM_GRAPH_STYLE);
  assert_int_equal(jn_param_style_from_name("normal", &s), JN_ERR_INPUT);
  /* an overdamped mode has no oscillating plane */
  jn_mech *od = duffing(ctx, 1.0, 0.0, 3.0);
  assert_int_equal(jn_nnm_param_create(ctx, od, 0, 1, -1, 3, 0, &p), JN_ERR_INPUT);
  jn_mech_free(od);
  jn_mech_free(fc);
}

JN_TEST_MAIN(TM_TEST(test_linear_is_eigenplane), TM_TEST(test_duffing_normal_form),
             TM_TEST(test_symmetric_chain), TM_TEST(test_residual_falls),
             TM_TEST(test_agrees_with_graph), TM_TEST(test_full_car_check), TM_TEST(test_bad_input))
