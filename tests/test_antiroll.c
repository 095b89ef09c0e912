/* Anti-roll bars on the full car, elements on linear combinations in networks, and the quarter
 * car's unilateral tyre, each against what does not come from jounce: the static roll angle
 * under a roll moment against its closed form (per axle the corner rate k1 + bar in series
 * with the tyre, on the half tracks); the heave and pitch modes unchanged by the bars
 * (symmetry: the bars' stiffness annihilates every left-right symmetric displacement, and the
 * symmetric modes keep their frequencies); a two-mass network with a combination element
 * against its characteristic polynomial; the quarter car tyre's static load (M + m) g and lift
 * deflection. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "testutil.h"

enum { N = 7, Z = 0, ALPHA = 1, BETA = 2 };
static const double BARF = 20000.0, BARR = 12000.0;

static jn_model *load(jn_ctx *ctx, const char *name, const char *const *sets, int n) {
  jn_model *model = NULL;
  int status = jn_model_load(ctx, name, sets, n, 0, &model);
  if (status != JN_OK) print_error("%s\n", jn_ctx_errmsg(ctx));
  assert_int_equal(status, JN_OK);
  return model;
}

/* Solves A x = b (n x n column-major, overwritten) by Gaussian elimination with pivoting. */
static void solve(int n, double *A, double *b) {
  for (int c = 0; c < n; c++) {
    int p = c;
    for (int r = c + 1; r < n; r++)
      if (fabs(A[c * n + r]) > fabs(A[c * n + p])) p = r;
    for (int k = 0; k < n; k++) {
      double t = A[k * n + c];
      A[k * n + c] = A[k * n + p];
      A[k * n + p] = t;
    }
    double t = b[c];
    b[c] = b[p];
    b[p] = t;
    for (int r = c + 1; r < n; r++) {
      double f = A[c * n + r] / A[c * n + c];
      for (int k = c; k < n; k++)
        A[k * n + r] -= f * A[k * n + c];
      b[r] -= f * b[c];
    }
  }
  for (int r = n - 1; r >= 0; r--) {
    for (int k = r + 1; k < n; k++)
      b[r] -= A[k * n + r] * b[k];
    b[r] /= A[r * n + r];
  }
}

static void test_roll_static(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  static const char *const sets[] = {"front.antiroll=20000", "rear.antiroll=12000"};
  jn_model *model = load(ctx, "full-car", sets, 2);
  const jn_mech *m = jn_model_mech(model);
  assert_int_equal(jn_mech_n_elements(m), 10); /* 4 suspensions, 4 tyres, 2 bars */
  assert_string_equal(jn_mech_element_name(m, 8), "antiroll_front");
  /* the preset's parameters, as jounce show prints them */
  const jn_law *front = jn_mech_element_law(m, 0), *rear = jn_mech_element_law(m, 2);
  const jn_law *tyre = jn_mech_element_law(m, 4);
  const int *coord;
  const double *coef;
  jn_mech_element_row(m, 0, &coord, &coef);
  double d1 = coef[2];
  jn_mech_element_row(m, 2, &coord, &coef);
  double d2 = coef[2];
  double K[N * N], b[N] = {0};
  jn_mech_linear_matrices(m, 0, K, NULL);
  double Mr = 1000.0; /* N m of roll moment on the body */
  b[BETA] = Mr;
  solve(N, K, b);
  /* per axle: corner rate k1 + bar in roll, in series with the tyre */
  double kt = tyre->k[1];
  double kf = 1.0 / (1.0 / (front->k[1] + BARF) + 1.0 / kt);
  double kr = 1.0 / (1.0 / (rear->k[1] + BARR) + 1.0 / kt);
  double beta = Mr / (2.0 * (d1 * d1 * kf + d2 * d2 * kr));
  print_message("roll: %.12g rad under %g N m (closed form %.12g)\n", b[BETA], Mr, beta);
  assert_close(b[BETA], beta, 1e-10 * beta);
  assert_close(b[Z], 0.0, 1e-12 * beta);
  assert_close(b[ALPHA], 0.0, 1e-12 * beta);
  /* the wheels: x1 = F1 / kt = d1 beta kf / kt, opposite on the right */
  assert_close(b[3], d1 * beta * kf / kt, 1e-10 * beta);
  assert_close(b[4], -b[3], 1e-12 * beta);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

/* The bars add stiffness only against the roll: K_bar - K_plain kills every symmetric vector,
 * and the symmetric modes keep their frequencies while the roll mode stiffens. */
static void test_heave_unchanged(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  static const char *const sets[] = {"front.antiroll=20000", "rear.antiroll=12000"};
  jn_model *bar = load(ctx, "full-car", sets, 2), *plain = load(ctx, "full-car", NULL, 0);
  double Kb[N * N], Kp[N * N];
  jn_mech_linear_matrices(jn_model_mech(bar), 0, Kb, NULL);
  jn_mech_linear_matrices(jn_model_mech(plain), 0, Kp, NULL);
  const double sym[4][N] = {
      {1, 0, 0, 0, 0, 0, 0}, {0, 1, 0, 0, 0, 0, 0}, {0, 0, 0, 1, 1, 0, 0}, {0, 0, 0, 0, 0, 1, 1}};
  for (int v = 0; v < 4; v++)
    for (int r = 0; r < N; r++) {
      double s = 0.0;
      for (int c = 0; c < N; c++)
        s += (Kb[c * N + r] - Kp[c * N + r]) * sym[v][c];
      assert_close(s, 0.0, 1e-9);
    }
  jn_modes *mb = NULL, *mp = NULL;
  assert_int_equal(jn_modes_undamped(ctx, jn_model_mech(bar), &mb), JN_OK);
  assert_int_equal(jn_modes_undamped(ctx, jn_model_mech(plain), &mp), JN_OK);
  int n_sym = 0, n_roll = 0;
  for (int j = 0; j < jn_modes_count(mp); j++) {
    const double *phi = jn_modes_shape_re(mp, j);
    int symmetric = fabs(phi[BETA]) < 1e-9 && fabs(phi[3] - phi[4]) < 1e-9;
    double w = jn_modes_omega(mp, j), best = HUGE_VAL;
    for (int k = 0; k < jn_modes_count(mb); k++)
      best = fmin(best, fabs(jn_modes_omega(mb, k) - w));
    if (symmetric) {
      n_sym++;
      assert_true(best < 1e-9 * w);
    } else if (best > 1e-3 * w) {
      n_roll++;
    }
  }
  assert_int_equal(n_sym, 4); /* heave, pitch and the wheels' two in-phase hops */
  assert_true(n_roll >= 1);   /* the body's roll mode moves */
  jn_modes_free(mb);
  jn_modes_free(mp);
  jn_model_free(bar);
  jn_model_free(plain);
  jn_ctx_free(ctx);
}

/* A combination element: masses 2 and 1 kg on 100 N/m to ground each, and 50 N/m on
 * x_a - x_b: det(K - w^2 M) = 0 gives w^2 = (450 -+ sqrt(42500)) / 4. */
static void test_combination(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  const char *text = "[model]\ntype = network\n[mass.a]\nmass = 2\n[mass.b]\nmass = 1\n"
                     "[element.ga]\nbetween = a ground\nk1 = 100\n"
                     "[element.gb]\nbetween = b ground\nk1 = 100\n"
                     "[element.bar]\ncombination = 1 a -1 b\nk1 = 50\n";
  assert_int_equal(jn_model_load_text(ctx, text, "net", NULL, 0, 0, &model), JN_OK);
  jn_modes *md = NULL;
  assert_int_equal(jn_modes_undamped(ctx, jn_model_mech(model), &md), JN_OK);
  assert_close(jn_modes_omega(md, 0), sqrt((450 - sqrt(42500.0)) / 4), 1e-12);
  assert_close(jn_modes_omega(md, 1), sqrt((450 + sqrt(42500.0)) / 4), 1e-12);
  jn_modes_free(md);
  jn_model_free(model);
  /* a combination with three terms, fractional coefficients */
  const char *three = "[model]\ntype = network\n[mass.a]\nmass = 1\n[mass.b]\nmass = 1\n"
                      "[mass.c]\nmass = 1\n[element.lever]\ncombination = 0.5 a 0.25 b -2 c\n"
                      "k1 = 10\n";
  assert_int_equal(jn_model_load_text(ctx, three, "net3", NULL, 0, 0, &model), JN_OK);
  const int *coord;
  const double *coef;
  assert_int_equal(jn_mech_element_row(jn_model_mech(model), 0, &coord, &coef), 3);
  assert_close(coef[0], 0.5, 0);
  assert_close(coef[1], 0.25, 0);
  assert_close(coef[2], -2, 0);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

/* The quarter car's unilateral tyre carries (M + m) g at rest and lifts at x2 = (M + m) g / kt. */
static void test_quarter_tyre(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  static const char *const sets[] = {"tyre.contact=unilateral", "tyre.gravity=9.8"};
  jn_model *model = load(ctx, "quarter-car-pwl", sets, 2);
  const jn_mech *m = jn_model_mech(model);
  assert_int_equal(jn_mech_n_guards(m), 2);
  assert_true(jn_mech_guard_is_contact(m, 1));
  double P = (jn_mech_mass(m, 0) + jn_mech_mass(m, 1)) * 9.8;
  const jn_law *tyre = jn_mech_element_law(m, 1);
  assert_close(tyre->preload, P, 1e-9);
  double y[4] = {0, 0, 0, 0};
  assert_close(jn_mech_guard_value(m, 1, 0.0, y), -P, 1e-9);
  assert_close(jn_law_lift_deflection(tyre), P / tyre->k[1], 1e-12);
  /* lifted (x2 above the lift deflection) the wheel feels the preload: a2 = -P / m at U = 0 */
  double yl[4] = {0.05, 0.05, 0, 0}, f[4];
  int b = jn_mech_initial_branch(m, yl);
  assert_true(b & 2);
  jn_mech_flow(m, yl, b, f);
  assert_close(f[2], 0.0, 1e-12);
  assert_close(f[3], -P / jn_mech_mass(m, 1), 1e-9);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

JN_TEST_MAIN(cmocka_unit_test(test_roll_static), cmocka_unit_test(test_heave_unchanged),
             cmocka_unit_test(test_combination), cmocka_unit_test(test_quarter_tyre))
