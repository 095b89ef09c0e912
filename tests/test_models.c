/* Models: the presets carry the design notes' parameter tables; every preset written by
 * jn_model_write_ini loads back to the same mechanical form; --set overrides; the linearised
 * twin keeps linear terms and mean damping; numbers with unit suffixes, checked against the
 * quantity; inputs that are not regular files. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "sim_run.h"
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
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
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
}

static void test_quarter_car_tables(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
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

/* Issue 11 item 17: a suffix must be a unit of the quantity; the scales are the SI
 * definitions (1 deg = pi/180 rad, 1 mm = 1e-3 m). */
#define PI 3.14159265358979323846

static void test_units(void **state) {
  (void)state;
  double v;
  struct {
    const char *text;
    jn_unit unit;
    double si;
  } good[] = {
      {"0.05", JN_UNIT_LENGTH, 0.05},          {"5cm", JN_UNIT_LENGTH, 0.05},
      {"50mm", JN_UNIT_LENGTH, 0.05},          {"0.05m", JN_UNIT_LENGTH, 0.05},
      {"3deg", JN_UNIT_ANGLE, 3 * PI / 180},   {"0.1rad", JN_UNIT_ANGLE, 0.1},
      {"100mm/s", JN_UNIT_VELOCITY, 0.1},      {"2cm/s", JN_UNIT_VELOCITY, 0.02},
      {"1m/s", JN_UNIT_VELOCITY, 1},           {"90deg/s", JN_UNIT_ANGULAR_VELOCITY, PI / 2},
      {"2rad/s", JN_UNIT_ANGULAR_VELOCITY, 2}, {"-7", JN_UNIT_NONE, -7}};
  for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
    assert_int_equal(jn_parse_quantity_as(good[i].text, good[i].unit, &v), JN_OK);
    assert_close(v, good[i].si, 1e-15);
  }
  struct {
    const char *text;
    jn_unit unit;
  } bad[] = {{"3deg", JN_UNIT_LENGTH},    {"50mm", JN_UNIT_ANGLE},
             {"100mm", JN_UNIT_VELOCITY}, {"1mm/s", JN_UNIT_ANGULAR_VELOCITY},
             {"1rad/s", JN_UNIT_ANGLE},   {"5kg", JN_UNIT_LENGTH},
             {"5mm", JN_UNIT_NONE},       {"m", JN_UNIT_LENGTH},
             {"1e308mm/s", JN_UNIT_NONE}, {"deg/s", JN_UNIT_ANGULAR_VELOCITY}};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
    assert_int_equal(jn_parse_quantity_as(bad[i].text, bad[i].unit, &v), JN_ERR_INPUT);
  /* the full car's pitch and roll are angles, everything else a length */
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  assert_int_equal(jn_model_load(ctx, "full-car-pwl", NULL, 0, 0, &model), JN_OK);
  const jn_mech *m = jn_model_mech(model);
  for (int i = 0; i < jn_mech_ndof(m); i++) {
    const char *name = jn_mech_coord_name(m, i);
    int angle = strcmp(name, "alpha") == 0 || strcmp(name, "beta") == 0;
    assert_int_equal(jn_model_coord_unit(model, i), angle ? JN_UNIT_ANGLE : JN_UNIT_LENGTH);
  }
  assert_int_equal(jn_unit_rate(JN_UNIT_ANGLE), JN_UNIT_ANGULAR_VELOCITY);
  assert_int_equal(jn_unit_rate(JN_UNIT_LENGTH), JN_UNIT_VELOCITY);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

/* Issue 11, low: inputs that are not regular files are refused by what they are, for model
 * files and NNM files alike; a FIFO without a writer does not block. */
static void test_input_kinds(void **state) {
  (void)state;
  char dir[] = "/tmp/jn_inputs_XXXXXX", fifo[64], empty[64];
  assert_non_null(mkdtemp(dir));
  snprintf(fifo, sizeof fifo, "%s/f.ini", dir);
  snprintf(empty, sizeof empty, "%s/e.ini", dir);
  assert_int_equal(mkfifo(fifo, 0600), 0);
  FILE *f = fopen(empty, "w");
  assert_non_null(f);
  fclose(f);
  struct {
    const char *path, *says;
  } cases[] = {{dir, "is a directory"},
               {"/dev/zero", "is a character device"},
               {fifo, "is a FIFO (pipe)"},
               {empty, "is empty"}};
  jn_ctx *ctx = jn_ctx_create(NULL);
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    jn_model *model = NULL;
    jn_nnm_file *nf = NULL;
    assert_int_equal(jn_model_load(ctx, cases[i].path, NULL, 0, 0, &model), JN_ERR_INPUT);
    assert_non_null(strstr(jn_ctx_errmsg(ctx), cases[i].says));
    assert_int_equal(jn_nnm_file_read(ctx, cases[i].path, &nf), JN_ERR_INPUT);
    assert_non_null(strstr(jn_ctx_errmsg(ctx), cases[i].says));
    assert_null(model);
    assert_null(nf);
  }
  jn_ctx_free(ctx);
  unlink(fifo);
  unlink(empty);
  rmdir(dir);
}

JN_TEST_MAIN(JN_TEST(test_round_trip), JN_TEST(test_quarter_car_tables),
             cmocka_unit_test(test_numbers), cmocka_unit_test(test_units),
             cmocka_unit_test(test_input_kinds))
