/* Models: the presets carry the design notes' parameter tables; every preset written by
 * jn_model_write_ini loads back to the same mechanical form; --set overrides; the linearised
 * twin keeps linear terms and mean damping; numbers with unit suffixes. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "testutil.h"

static void same_mech(const jn_mech *a, const jn_mech *b) {
  assert_int_equal(jn_mech_ndof(a), jn_mech_ndof(b));
  assert_int_equal(jn_mech_n_elements(a), jn_mech_n_elements(b));
  for (int i = 0; i < jn_mech_ndof(a); i++) {
    assert_string_equal(jn_mech_coord_name(a, i), jn_mech_coord_name(b, i));
    assert_true(jn_mech_mass(a, i) == jn_mech_mass(b, i));
  }
  for (int e = 0; e < jn_mech_n_elements(a); e++)
    assert_memory_equal(jn_mech_element_law(a, e), jn_mech_element_law(b, e), sizeof(jn_law));
}

static void test_round_trip(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  for (int i = 0; i < jn_model_n_presets(); i++) {
    jn_model *a = NULL, *b = NULL;
    const char *name = jn_model_preset_name(i);
    assert_int_equal(jn_model_load(ctx, name, NULL, 0, 0, &a), JN_OK);
    char path[] = "/tmp/jn_model_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    assert_int_equal(jn_model_write_ini(a, f), JN_OK);
    fclose(f);
    assert_int_equal(jn_model_load(ctx, path, NULL, 0, 0, &b), JN_OK);
    same_mech(jn_model_mech(a), jn_model_mech(b));
    remove(path);
    jn_model_free(a);
    jn_model_free(b);
  }
  jn_ctx_free(ctx);
}

static void test_quarter_car_tables(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  assert_int_equal(jn_model_load(ctx, "quarter-car-pwc", NULL, 0, 0, &model), JN_OK);
  const jn_mech *m = jn_model_mech(model);
  assert_true(jn_mech_mass(m, 0) == 592.25 && jn_mech_mass(m, 1) == 108.5);
  const jn_law *s = jn_mech_element_law(m, 0), *t = jn_mech_element_law(m, 1);
  assert_true(s->k[1] == 55000 && s->k[3] == 5.5e6 && t->k[1] == 258000);
  assert_true(s->c1[0] == 1000 && s->c3[0] == 4000 && s->c1[1] == 3000 && s->c3[1] == 12000);
  assert_int_equal(jn_mech_n_guards(m), 1);
  /* B rows: suspension U = x1 - x2, tyre U = x2 */
  const int *coord;
  const double *coef;
  assert_int_equal(jn_mech_element_row(m, 0, &coord, &coef), 2);
  assert_true(coord[0] == 0 && coef[0] == 1 && coord[1] == 1 && coef[1] == -1);
  jn_model_free(model);

  const char *sets[2] = {"damper.c1_rebound=3500", "body.mass=600"};
  assert_int_equal(jn_model_load(ctx, "quarter-car-pwl", sets, 2, JN_MODEL_LINEARIZED, &model),
                   JN_OK);
  m = jn_model_mech(model);
  assert_true(jn_mech_mass(m, 0) == 600);
  s = jn_mech_element_law(m, 0);
  assert_int_equal(s->damper, JN_DAMPER_LINEAR);
  assert_close(s->c1[0], 0.5 * (1000 + 3500), 0);
  assert_int_equal(jn_mech_n_guards(m), 0);
  jn_model_free(model);
  assert_int_equal(jn_model_load(ctx, "quarter-car-pwc", NULL, 0, JN_MODEL_LINEARIZED, &model),
                   JN_OK);
  s = jn_mech_element_law(jn_model_mech(model), 0);
  assert_true(s->k[3] == 0 && s->c3[0] == 0 && s->c3[1] == 0 && s->c1[0] == 2000);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

static void test_numbers(void **state) {
  (void)state;
  double v;
  assert_int_equal(jn_parse_quantity("100mm", &v), JN_OK);
  assert_close(v, 0.1, 1e-15);
  assert_int_equal(jn_parse_quantity("6deg", &v), JN_OK);
  assert_close(v, 6 * 3.14159265358979323846 / 180, 1e-15);
  assert_int_equal(jn_parse_quantity("-2.5cm", &v), JN_OK);
  assert_close(v, -0.025, 1e-15);
  const char *bad[] = {"",     "abc",   "1e999",  "nan", "inf", "-infinity",
                       "0x10", "1.0.0", "5 mm m", "mm",  "1e5x"};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
    assert_int_equal(jn_parse_quantity(bad[i], &v), JN_ERR_INPUT);
  assert_int_equal(jn_parse_number("100mm", &v), JN_ERR_INPUT);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_round_trip),
      cmocka_unit_test(test_quarter_car_tables),
      cmocka_unit_test(test_numbers),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
