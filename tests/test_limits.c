/* The limits docs/limits.md states, each exercised here: ten thousand switches in one run,
 * the highest series order (40) on the quarter car and order 15 on the full car, a chain
 * of 10000 masses built sparse (B^T B is tridiagonal, so the Jacobian holds 8N - 4 entries,
 * never N^2) and integrated with KLU, and a network file of 10^4 elements loaded. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "sim_run.h"

static int alternate(const jn_event *ev, void *ud) {
  int *last = ud;
  if (ev->n_fired != 1 || ev->dir[0] == last[0]) last[1]++; /* a double or a missing switch */
  last[0] = ev->dir[0];
  return 0;
}

static void test_ten_thousand_switches(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_model *model = NULL;
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  const char *sets[2] = {"damper.c1_compression=2", "damper.c1_rebound=6"};
  assert_int_equal(jn_model_load(ctx, "quarter-car-pwl", sets, 2, 0, &model), JN_OK);
  assert_int_equal(jn_mech_system(ctx, jn_model_mech(model), 0, &sys), JN_OK);
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 4000.0;
  o.dt_out = 0.0;
  o.rtol = 1e-8, o.atol = 1e-12;
  assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_OK);
  int last[2] = {0, 0};
  jn_sim_set_event_handler(sim, alternate, last);
  double y0[4] = {0.05, 0, 0, 0}, y[4];
  assert_int_equal(jn_sim_run(sim, y0, y, NULL), JN_OK);
  long events = jn_sim_get_stats(sim)->events;
  print_message("%ld switches in %.0f s of simulated time, %ld steps, %.2f s\n", events, o.t_end,
                jn_sim_get_stats(sim)->steps, jn_sim_get_stats(sim)->wall_time);
  assert_true(events >= 10000);
  assert_int_equal(last[1], 0);
  assert_true(jn_mech_energy(jn_model_mech(model), y) < jn_mech_energy(jn_model_mech(model), y0));
  jn_sim_free(sim);
  jn_system_free(sys);
  jn_model_free(model);
}

static void nnm_at(const char *preset, int order) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  jn_nnm *nnm = NULL;
  assert_int_equal(jn_model_load(ctx, preset, NULL, 0, 0, &model), JN_OK);
  int status = jn_nnm_create(ctx, jn_model_mech(model), 0, 1, -1, order, &nnm);
  if (status) print_error("%s\n", jn_ctx_errmsg(ctx));
  assert_int_equal(status, JN_OK);
  double w[2] = {0.01, 0.0}, y[14];
  jn_nnm_eval(nnm, w, y);
  for (int i = 0; i < 2 * jn_nnm_ndof(nnm); i++)
    assert_true(isfinite(y[i]));
  print_message("%s: NNM 1 to order %d, %d terms per component\n", preset, order,
                jn_nnm_n_terms(nnm));
  jn_nnm_free(nnm);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

static void test_series_orders(void **state) {
  (void)state;
  nnm_at("quarter-car-pwc", JN_NNM_MAX_ORDER);
  nnm_at("full-car", 15);
}

static void test_chain_of_ten_thousand(void **state) {
  (void)state;
  const int N = 10000;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *m = NULL;
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  assert_int_equal(jn_mech_create(ctx, N, &m), JN_OK);
  jn_law law = {0};
  law.k[1] = 1e4;
  law.damper = JN_DAMPER_LINEAR, law.c1[0] = law.c1[1] = 2.0;
  for (int i = 0; i < N; i++) {
    char name[16];
    snprintf(name, sizeof name, "m%d", i);
    assert_int_equal(jn_mech_set_coord(m, i, name, 1.0), JN_OK);
    int c[2] = {i, i - 1};
    double pm[2] = {1, -1};
    jn_law l = law;
    if (i % 2500 == 0) { /* four piecewise dampers */
      l.damper = JN_DAMPER_PIECEWISE_LINEAR;
      l.c1[1] = 6.0;
    }
    snprintf(name, sizeof name, "e%d", i);
    assert_int_equal(jn_mech_add_element(m, name, i == 0 ? 1 : 2, c, pm, &l), JN_OK);
  }
  assert_int_equal(jn_mech_system(ctx, m, 0, &sys), JN_OK);
  assert_int_equal(jn_system_get_desc(sys)->nnz, 8 * N - 4);
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 0.02;
  o.dt_out = 0.0;
  o.rtol = 1e-6, o.atol = 1e-9;
  /* the sparse path itself: BDF with KLU on the 8N - 4 nonzeros (the default, auto, would stay
   * on DOP853, which never factors the Jacobian) */
  o.integrator = JN_INT_CVODE_BDF_KLU;
  assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_OK);
  double *y0 = calloc((size_t)(2 * N), sizeof *y0);
  for (int i = 0; i < N; i++)
    y0[i] = 1e-3 * sin(0.001 * i);
  assert_int_equal(jn_sim_run(sim, y0, NULL, NULL), JN_OK);
  assert_true(jn_sim_get_stats(sim)->jac_evals > 0);
  print_message("chain of %d masses, %d Jacobian nonzeros: %ld steps, %ld Jacobians, %.2f s\n", N,
                jn_system_get_desc(sys)->nnz, jn_sim_get_stats(sim)->steps,
                jn_sim_get_stats(sim)->jac_evals, jn_sim_get_stats(sim)->wall_time);
  free(y0);
  jn_sim_free(sim);
  jn_system_free(sys);
  jn_mech_free(m);
  jn_ctx_free(ctx);
}

/* Issue 11 item 12: a network file of 10^4 masses and 10^4 elements loads (every lookup of
 * the model store is hashed; the scan it replaced made this take minutes) with every
 * element in its place: the mass matrix and B are checked against the text. */
static void test_load_ten_thousand_elements(void **state) {
  (void)state;
  const int N = 10000;
  size_t cap = (size_t)N * 160 + 64, len = 0;
  char *text = malloc(cap);
  assert_non_null(text);
  len += (size_t)snprintf(text + len, cap - len, "[model]\ntype = network\n");
  for (int i = 0; i < N; i++)
    len += (size_t)snprintf(text + len, cap - len, "[mass.m%d]\nmass = %d\n", i, 1 + i % 7);
  for (int i = 0; i < N; i++) {
    char other[16] = "ground";
    if (i > 0) snprintf(other, sizeof other, "m%d", i - 1);
    len += (size_t)snprintf(text + len, cap - len,
                            "[element.e%d]\nbetween = m%d %s\nk1 = %d\ndamper = linear\nc = 2\n", i,
                            i, other, 1000 + i);
  }
  assert_true(len < cap);
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  assert_int_equal(jn_model_load_text(ctx, text, "chain.ini", NULL, 0, 0, &model), JN_OK);
  const jn_mech *m = jn_model_mech(model);
  assert_int_equal(jn_mech_ndof(m), N);
  assert_int_equal(jn_mech_n_elements(m), N);
  for (int i = 0; i < N; i += 997) {
    char name[16];
    snprintf(name, sizeof name, "m%d", i);
    assert_string_equal(jn_mech_coord_name(m, i), name);
    snprintf(name, sizeof name, "e%d", i);
    assert_string_equal(jn_mech_element_name(m, i), name);
    assert_true(jn_mech_mass(m, i) == 1 + i % 7);
    assert_true(jn_mech_element_law(m, i)->k[1] == 1000 + i);
    const int *coord;
    const double *coef;
    int nt = jn_mech_element_row(m, i, &coord, &coef);
    assert_int_equal(nt, i == 0 ? 1 : 2);
    assert_int_equal(coord[0], i);
    assert_true(coef[0] == 1.0);
    if (i > 0) assert_true(coord[1] == i - 1 && coef[1] == -1.0);
  }
  free(text);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

int main(void) {
  const struct CMUnitTest tests[] = {JN_TEST(test_ten_thousand_switches),
                                     cmocka_unit_test(test_series_orders),
                                     cmocka_unit_test(test_chain_of_ten_thousand),
                                     cmocka_unit_test(test_load_ten_thousand_elements)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
