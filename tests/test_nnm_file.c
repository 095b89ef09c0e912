/* Reading NNM files back: the JSON that `jounce nnm` wrote (argv[1], for model argv[2] at
 * order argv[3]) evaluates, entry by entry, to the manifold the library computes directly
 * (jn_nnm_eval) and gives the same deviation (jn_nnm_deviation) at random states; and
 * malformed tables are refused with a message naming the field. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "jounce/nnm_file.h"

static const char *g_path, *g_model;
static int g_order;

static double rnd(unsigned *s) {
  *s = *s * 1103515245u + 12345u;
  return ((*s >> 8) & 0xffffff) / (double)0xffffff * 2.0 - 1.0;
}

static void test_written_table(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_nnm_file *t = NULL;
  jn_model *model = NULL;
  assert_int_equal(jn_nnm_file_read(ctx, g_path, &t), JN_OK);
  assert_int_equal(jn_model_load(ctx, g_model, NULL, 0, 0, &model), JN_OK);
  const jn_mech *m = jn_model_mech(model);
  int n = jn_mech_ndof(m);
  unsigned seed = 3;
  double worst = 0.0, worst_dev = 0.0;
  for (int i = 0; i < jn_nnm_file_count(t); i++) {
    int master = -1;
    for (int c = 0; c < n; c++)
      if (strcmp(jn_mech_coord_name(m, c), jn_nnm_file_master(t, i)) == 0) master = c;
    assert_true(master >= 0);
    assert_int_equal(jn_nnm_file_order(t, i), g_order);
    jn_nnm *nnm = NULL;
    assert_int_equal(jn_nnm_create(ctx, m, jn_nnm_file_branch(t, i), jn_nnm_file_nnm(t, i), master,
                                   g_order, &nnm),
                     JN_OK);
    for (int trial = 0; trial < 20; trial++) {
      double w[2] = {0.05 * rnd(&seed), 0.05 * jn_nnm_omega(nnm, 0) * rnd(&seed)}, y[14], ys[14];
      jn_nnm_eval(nnm, w, y);
      for (int c = 0; c < n; c++) {
        if (c == master) continue;
        double x, v;
        assert_int_equal(jn_nnm_file_slave(t, i, jn_mech_coord_name(m, c), w[0], w[1], &x, &v),
                         JN_OK);
        worst = fmax(worst, fabs(x - y[c]) / (fabs(y[c]) + 1e-3));
        worst = fmax(worst, fabs(v - y[n + c]) / (fabs(y[n + c]) + 1e-3));
      }
      for (int c = 0; c < 2 * n; c++)
        ys[c] = y[c] * (1.0 + 0.05 * rnd(&seed));
      double d1 = jn_nnm_file_deviation(t, i, m, ys), d2 = jn_nnm_deviation(nnm, ys, NULL);
      worst_dev = fmax(worst_dev, fabs(d1 - d2) / (d2 + 1e-300));
    }
    jn_nnm_free(nnm);
  }
  print_message("%s order %d: %d entries; largest relative difference of the slaves %.2e, of "
                "delta %.2e\n",
                g_model, g_order, jn_nnm_file_count(t), worst, worst_dev);
  assert_true(worst < 1e-12);
  assert_true(worst_dev < 1e-9);
  jn_model_free(model);
  jn_nnm_file_free(t);
  jn_ctx_free(ctx);
}

static void refused(const char *json, const char *message) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_nnm_file *t = NULL;
  assert_int_equal(jn_nnm_file_parse(ctx, json, strlen(json), "bad.json", &t), JN_ERR_INPUT);
  assert_null(t);
  if (!strstr(jn_ctx_errmsg(ctx), message)) {
    print_error("message '%s' lacks '%s'\n", jn_ctx_errmsg(ctx), message);
    fail();
  }
  jn_ctx_free(ctx);
}

#define HEAD "{\"branch\":0,\"nnm\":1,\"master\":\"x1\",\"order\":3,\"frequency_hz\":1.4,"

static void test_malformed(void **state) {
  (void)state;
  refused("{", "not valid JSON");
  refused("[1,2]", "needs one NNM object");
  refused("{\"nnms\":[]}", "needs one NNM object");
  refused(HEAD "\"slaves\":[{\"name\":\"x2\",\"X\":[[4,0,1]],\"Y\":[]}]}", "slaves[0].X[0]");
  refused(HEAD "\"slaves\":[{\"name\":\"x2\",\"X\":[[0,0,1]],\"Y\":[]}]}", "1 <= p + q");
  refused(HEAD "\"slaves\":[{\"name\":\"x2\",\"X\":[[1.5,0,1]],\"Y\":[]}]}", "integers");
  refused(HEAD "\"slaves\":[{\"name\":\"x2\",\"X\":[[1,0]],\"Y\":[]}]}", "[p, q, a]");
  refused(HEAD
          "\"slaves\":[{\"name\":\"x2\",\"X\":[],\"Y\":[]},{\"name\":\"x2\",\"X\":[],\"Y\":[]}]}",
          "given twice");
  refused(HEAD "\"slaves\":[{\"name\":\"x1\",\"X\":[],\"Y\":[]}]}", "master cannot be a slave");
  refused(HEAD "\"slaves\":{}}", "slaves: needs an array");
  refused("{\"branch\":-1,\"nnm\":1}", "branch: needs an integer");
  refused("{\"branch\":0,\"nnm\":1,\"master\":\"x1\",\"order\":99}",
          "order: needs an integer 1 .. 40");
  refused("{\"branch\":0,\"nnm\":1,\"master\":\"x1\",\"order\":3,\"frequency_hz\":-1}",
          "frequency_hz");
  refused("{\"nnms\":[" HEAD "\"slaves\":[]}," HEAD "\"slaves\":[]}]}", "given twice");
}

int main(int argc, char **argv) {
  /* without a table (as valgrind runs every test program) only the malformed cases */
  const struct CMUnitTest all[] = {cmocka_unit_test(test_malformed),
                                   cmocka_unit_test(test_written_table)};
  if (argc != 4) return _cmocka_run_group_tests("malformed", all, 1, NULL, NULL);
  g_path = argv[1], g_model = argv[2], g_order = atoi(argv[3]);
  return cmocka_run_group_tests(all, NULL, NULL);
}
