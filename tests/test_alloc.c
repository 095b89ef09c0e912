/* Allocation failure: an injected allocator fails every allocation from the k-th on, for k =
 * 1, 2, ... until the whole scenario (load a model, build its system, create a simulator and a
 * trajectory, run, compute an NNM) succeeds. Every failing path must return a negative status
 * with a message and, once everything created is freed, leave no allocation behind (the
 * allocator counts the live blocks). SUNDIALS' own allocations are outside the context and
 * are covered by the sanitizer and valgrind runs instead. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "testutil.h"

typedef jn_test_counter counter;

/* The scenario; returns 1 when it ran to the end, 0 when an allocation failure stopped it. */
static int scenario(counter *c, const char *preset, int ndof) {
  jn_allocator a = {jn_test_malloc, jn_test_realloc, jn_test_free, c};
  jn_ctx *ctx = jn_ctx_create(&a);
  if (!ctx) return 0;
  jn_model *model = NULL;
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  jn_traj *tr = NULL;
  jn_nnm *nnm = NULL;
  int status = jn_model_load(ctx, preset, NULL, 0, 0, &model), done = 0;
  if (!status) status = jn_mech_system(ctx, jn_model_mech(model), JN_MECH_DISSIPATION, &sys);
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 0.2;
  o.dt_out = 0.01;
  if (!status) status = jn_sim_create(ctx, sys, &o, &sim);
  if (!status) status = jn_traj_create(ctx, 2 * ndof + 1, &tr);
  if (!status) {
    double y0[15] = {0.05};
    jn_traj_attach(tr, sim);
    status = jn_sim_run(sim, y0, NULL, NULL);
  }
  if (!status) status = jn_nnm_create(ctx, jn_model_mech(model), 0, 1, -1, 5, &nnm);
  if (status) {
    assert_true(status < 0);
    assert_true(strlen(jn_ctx_errmsg(ctx)) > 0);
  } else {
    done = 1;
  }
  jn_nnm_free(nnm);
  jn_traj_free(tr);
  jn_sim_free(sim);
  jn_system_free(sys);
  jn_model_free(model);
  jn_ctx_free(ctx);
  assert_int_equal(c->live, 0);
  return done;
}

static void run_all(const char *preset, int ndof) {
  long k;
  for (k = 1; k < 100000; k++) {
    counter c = {0, k, 0};
    if (scenario(&c, preset, ndof)) break;
  }
  print_message("%s: the scenario makes %ld allocations; every one failed once, cleanly\n", preset,
                k - 1);
  assert_true(k > 10 && k < 100000);
}

static void test_quarter_car(void **state) {
  (void)state;
  run_all("quarter-car-pwc", 2);
}

static void test_full_car(void **state) {
  (void)state;
  run_all("full-car-pwl", 7);
}

JN_TEST_MAIN(cmocka_unit_test(test_quarter_car), cmocka_unit_test(test_full_car))
