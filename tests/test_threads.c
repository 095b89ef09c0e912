/* Threads: eight simulations and eight NNM computations run at once in eight threads, each
 * with its own context, and every result equals, bit for bit, the same computation run
 * alone. Run under ThreadSanitizer in CI, this is what shows the library has no shared
 * mutable state. */
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"

#define N_JOBS 8

typedef struct {
  int index;
  double y[14]; /* the final state of the simulation */
  long events;
  double coef[8]; /* a few NNM coefficients and the frequency */
  int status;
} job;

static const char *const presets[N_JOBS] = {"quarter-car-pwl", "quarter-car-pwc",    "full-car-pwl",
                                            "full-car-pwc",    "quarter-car-linear", "full-car",
                                            "quarter-car-pwl", "full-car-pwl"};

static void *run(void *arg) {
  job *j = arg;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  jn_nnm *nnm = NULL;
  int s = jn_model_load(ctx, presets[j->index], NULL, 0, 0, &model);
  if (!s) s = jn_mech_system(ctx, jn_model_mech(model), 0, &sys);
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 1.0;
  if (!s) s = jn_sim_create(ctx, sys, &o, &sim);
  double y0[14] = {0};
  y0[0] = 0.02 + 0.005 * j->index;
  if (!s) s = jn_sim_run(sim, y0, j->y, NULL);
  if (!s) j->events = jn_sim_get_stats(sim)->events;
  int n_branches = 1 << jn_mech_n_guards(jn_model_mech(model));
  if (!s) s = jn_nnm_create(ctx, jn_model_mech(model), j->index % n_branches, 1, -1, 7, &nnm);
  if (!s) {
    j->coef[0] = jn_nnm_omega(nnm, 0);
    int terms = jn_nnm_n_terms(nnm);
    for (int k = 1; k < 8; k++)
      j->coef[k] = jn_nnm_coef(nnm, 2 * jn_nnm_ndof(nnm) - 1, (k * 37) % terms);
  }
  j->status = s;
  jn_nnm_free(nnm);
  jn_sim_free(sim);
  jn_system_free(sys);
  jn_model_free(model);
  jn_ctx_free(ctx);
  return NULL;
}

static void test_parallel_equals_serial(void **state) {
  (void)state;
  job serial[N_JOBS], parallel[N_JOBS];
  pthread_t th[N_JOBS];
  memset(serial, 0, sizeof serial);
  memset(parallel, 0, sizeof parallel);
  for (int i = 0; i < N_JOBS; i++) {
    serial[i].index = parallel[i].index = i;
    run(&serial[i]);
    assert_int_equal(serial[i].status, JN_OK);
  }
  for (int i = 0; i < N_JOBS; i++)
    assert_int_equal(pthread_create(&th[i], NULL, run, &parallel[i]), 0);
  for (int i = 0; i < N_JOBS; i++)
    pthread_join(th[i], NULL);
  for (int i = 0; i < N_JOBS; i++) {
    assert_int_equal(parallel[i].status, JN_OK);
    assert_int_equal(parallel[i].events, serial[i].events);
    assert_memory_equal(parallel[i].y, serial[i].y, sizeof serial[i].y);
    assert_memory_equal(parallel[i].coef, serial[i].coef, sizeof serial[i].coef);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_parallel_equals_serial)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
