/* LAPACK on demand (issues 11 and 13): a simulation leaves LAPACK and the BLAS unloaded (the
 * dynamic loader is asked, with RTLD_NOLOAD); an analysis loads them; the BLAS then runs on one
 * thread even though the environment does not ask for it (OPENBLAS_NUM_THREADS is removed
 * before anything runs), asked of OpenBLAS itself. */
#include <dlfcn.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "sim_run.h"

static int is_loaded(const char *soname) {
  void *h = dlopen(soname, RTLD_NOW | RTLD_NOLOAD);
  if (h) dlclose(h);
  return h != NULL;
}

static void test_simulate_then_analyse(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 1.0;
  jn_test_run r = jn_test_run_preset(ctx, "full-car-pwl", 0, &o, 0);
  const jn_model *model = r.model;
  double y0[14] = {0.1};
  assert_int_equal(jn_sim_run(r.sim, y0, NULL, NULL), JN_OK);
  assert_false(is_loaded("liblapacke.so.3"));
  assert_false(is_loaded("liblapack.so.3"));
  assert_false(is_loaded("libblas.so.3"));
  assert_false(is_loaded("libopenblas.so.0"));

  /* an analysis loads it */
  jn_nnm *nnm = NULL;
  assert_int_equal(jn_nnm_create(ctx, jn_model_mech(model), 0, 1, -1, 5, &nnm), JN_OK);
  assert_true(is_loaded("liblapacke.so.3"));
  assert_int_equal(jn_lapack_load(ctx), JN_OK);

  void *ob = dlopen("libopenblas.so.0", RTLD_NOW | RTLD_NOLOAD);
  if (ob) {
    void *sym = dlsym(ob, "openblas_get_num_threads");
    assert_non_null(sym);
    int (*get)(void);
    *(void **)&get = sym;
    print_message("OpenBLAS threads after the load: %d\n", get());
    assert_int_equal(get(), 1);
    dlclose(ob);
  } else {
    /* another BLAS alternative: stated, not silently passed */
    print_message("the selected BLAS is not OpenBLAS: its thread count was not checked\n");
  }
  jn_nnm_free(nnm);
  jn_test_run_free(&r);
  jn_ctx_free(ctx);
}

int main(void) {
  unsetenv("OPENBLAS_NUM_THREADS");
  unsetenv("OMP_NUM_THREADS");
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_simulate_then_analyse)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
