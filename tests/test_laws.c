/* Element laws and Jacobians: every force law against its closed form and its derivatives
 * against central differences; every branch's analytic sparse Jacobian of the mechanical
 * form against central differences of the flow, for the quarter-car presets and a network
 * with three piecewise dampers and the dissipation state. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>

#include <cmocka.h>

#include "jacobian_fd.h"
#include "jounce/jounce.h"
#include "testutil.h"

static double rnd(unsigned *s) {
  *s = *s * 1103515245u + 12345u;
  return ((*s >> 8) & 0xffffff) / (double)0xffffff * 2.0 - 1.0;
}

static void test_law_values(void **state) {
  (void)state;
  jn_law law = {0};
  law.k[1] = 55000;
  law.k[3] = 5.5e6;
  law.k[7] = 1e10;
  law.damper = JN_DAMPER_PIECEWISE_CUBIC;
  law.c1[0] = 1000, law.c1[1] = 3000, law.c3[0] = 4000, law.c3[1] = 12000;
  double U = 0.03, V = -0.2;
  double spring = 55000 * U + 5.5e6 * pow(U, 3) + 1e10 * pow(U, 7);
  assert_close(jn_law_force(&law, U, V, 0), spring + 1000 * V + 4000 * pow(V, 3), 1e-9);
  assert_close(jn_law_force(&law, U, -V, 1), spring - 3000 * V - 12000 * pow(V, 3), 1e-9);
  double pot = 55000 * U * U / 2 + 5.5e6 * pow(U, 4) / 4 + 1e10 * pow(U, 8) / 8;
  assert_close(jn_law_potential(&law, U), pot, 1e-12);
  assert_true(jn_law_is_piecewise(&law));
}

static void test_law_derivatives(void **state) {
  (void)state;
  unsigned seed = 7;
  for (int trial = 0; trial < 200; trial++) {
    jn_law law = {0};
    for (int p = 1; p <= JN_SPRING_MAX_DEGREE; p++)
      law.k[p] = 1e4 * rnd(&seed) * pow(10.0, p);
    law.damper = JN_DAMPER_PIECEWISE_CUBIC;
    for (int b = 0; b < 2; b++) {
      law.c1[b] = 1000 * (1.5 + rnd(&seed));
      law.c3[b] = 5000 * (1.5 + rnd(&seed));
    }
    double U = 0.05 * rnd(&seed), V = 0.5 * rnd(&seed), h = 1e-6;
    int b = V >= 0;
    double dU = (jn_law_force(&law, U + h, V, b) - jn_law_force(&law, U - h, V, b)) / (2 * h);
    double dV = (jn_law_force(&law, U, V + h, b) - jn_law_force(&law, U, V - h, b)) / (2 * h);
    double scale = fabs(jn_law_dF_dU(&law, U)) + 1.0;
    assert_true(fabs(dU - jn_law_dF_dU(&law, U)) < 1e-6 * scale);
    assert_true(fabs(dV - jn_law_dF_dV(&law, V, b)) < 1e-6 * (fabs(dV) + 1.0));
    /* the potential's derivative is the spring force */
    double dP = (jn_law_potential(&law, U + h) - jn_law_potential(&law, U - h)) / (2 * h);
    double Fs = jn_law_force(&law, U, 0.0, 0);
    assert_true(fabs(dP - Fs) < 1e-6 * (fabs(Fs) + 1.0));
  }
}

/* Max relative difference between the analytic Jacobian and central differences, over all
 * branches at random states. */
static double jacobian_error(const jn_system *sys, unsigned seed, double pos, double vel) {
  const jn_system_desc *d = jn_system_get_desc(sys);
  int n = d->n;
  double *y = calloc((size_t)n, sizeof *y), worst = 0.0;
  assert_non_null(y);
  for (int branch = 0; branch < d->n_branches; branch++)
    for (int trial = 0; trial < 5; trial++) {
      for (int i = 0; i < n; i++)
        y[i] = (i < n / 2 ? pos : vel) * rnd(&seed);
      double err = jn_test_jacobian_worst(d, y, branch, 1e-7, 1e-3, JN_FD_SCALE_JAC);
      if (!(err <= worst) && !isnan(worst)) worst = err;
    }
  free(y);
  return worst;
}

static void check_preset(const char *name) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  jn_system *sys = NULL;
  assert_int_equal(jn_model_load(ctx, name, NULL, 0, 0, &model), JN_OK);
  assert_int_equal(jn_mech_system(ctx, jn_model_mech(model), JN_MECH_DISSIPATION, &sys), JN_OK);
  double err = jacobian_error(sys, 11, 0.05, 0.5);
  print_message("%s: largest relative Jacobian error against central differences %.2e\n", name,
                err);
  assert_true(err < 1e-5);
  jn_system_free(sys);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

static void test_jacobian_quarter_cars(void **state) {
  (void)state;
  check_preset("quarter-car-linear");
  check_preset("quarter-car-pwl");
  check_preset("quarter-car-pwc");
}

/* A chain ground - m0 - m1 - m2 - ground with three piecewise-cubic dampers: 8 branches. */
static void test_jacobian_network(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *m = NULL;
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_create(ctx, 3, &m), JN_OK);
  const char *names[3] = {"a", "b", "c"};
  for (int i = 0; i < 3; i++)
    assert_int_equal(jn_mech_set_coord(m, i, names[i], 1.0 + i), JN_OK);
  jn_law law = {0};
  law.k[1] = 1000, law.k[3] = 2e5, law.k[5] = 1e7;
  law.damper = JN_DAMPER_PIECEWISE_CUBIC;
  law.c1[0] = 10, law.c1[1] = 30, law.c3[0] = 40, law.c3[1] = 120;
  int c01[2] = {0, 1}, c12[2] = {1, 2}, c0[1] = {0}, c2[1] = {2};
  double pm[2] = {1, -1}, p1[1] = {1};
  assert_int_equal(jn_mech_add_element(m, "ground_a", 1, c0, p1, &law), JN_OK);
  assert_int_equal(jn_mech_add_element(m, "a_b", 2, c01, pm, &law), JN_OK);
  law.damper = JN_DAMPER_LINEAR, law.c1[1] = law.c1[0], law.c3[0] = law.c3[1] = 0;
  assert_int_equal(jn_mech_add_element(m, "b_c", 2, c12, pm, &law), JN_OK);
  law.damper = JN_DAMPER_PIECEWISE_LINEAR, law.c1[1] = 25;
  assert_int_equal(jn_mech_add_element(m, "c_ground", 1, c2, p1, &law), JN_OK);
  assert_int_equal(jn_mech_n_guards(m), 3);
  assert_int_equal(jn_mech_system(ctx, m, JN_MECH_DISSIPATION, &sys), JN_OK);
  assert_int_equal(jn_system_get_desc(sys)->n_branches, 8);
  double err = jacobian_error(sys, 5, 0.05, 0.5);
  print_message("network: largest relative Jacobian error %.2e\n", err);
  assert_true(err < 1e-5);
  /* a law whose coefficients do not fit it is refused */
  law.damper = JN_DAMPER_LINEAR, law.c1[0] = 1, law.c1[1] = 2;
  assert_int_equal(jn_mech_add_element(m, "bad", 1, c0, p1, &law), JN_ERR_INPUT);
  jn_system_free(sys);
  jn_mech_free(m);
  jn_ctx_free(ctx);
}

JN_TEST_MAIN(cmocka_unit_test(test_law_values), cmocka_unit_test(test_law_derivatives),
             cmocka_unit_test(test_jacobian_quarter_cars), cmocka_unit_test(test_jacobian_network))
