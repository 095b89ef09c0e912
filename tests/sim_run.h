/* The set-up the event, numerics, output and element tests make around what they check: the
 * one-mass model (one coordinate on one element to ground), and one simulator run with its
 * freeing: a model's system (a preset loaded here, or a model the test built), the simulator
 * on the test's options and, where asked, a trajectory attached to it. Every step asserts its
 * status, so a test fails where its set-up fails; what a model or a run should give stays in
 * each test. Include after cmocka.h. */
#ifndef JOUNCE_TESTS_SIM_RUN_H
#define JOUNCE_TESTS_SIM_RUN_H

#include <stdlib.h>

#include "jounce/jounce.h"

/* One coordinate "x" of `mass` on one element `name` of law l to ground (B = 1) in *out: the
 * status of jn_mech_add_element; *out is NULL (and freed here) when the element is refused. */
static inline int jn_test_one_mass_add(jn_ctx *ctx, double mass, const char *name, const jn_law *l,
                                       jn_mech **out) {
  jn_mech *m = NULL;
  int c = 0;
  double one = 1.0;
  assert_int_equal(jn_mech_create(ctx, 1, &m), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 0, "x", mass), JN_OK);
  int status = jn_mech_add_element(m, name, 1, &c, &one, l);
  if (status != JN_OK) jn_mech_free(m), m = NULL;
  *out = m;
  return status;
}

/* That model, which must be accepted. */
static inline jn_mech *jn_test_one_mass(jn_ctx *ctx, double mass, const char *name,
                                        const jn_law *l) {
  jn_mech *m = NULL;
  assert_int_equal(jn_test_one_mass_add(ctx, mass, name, l, &m), JN_OK);
  return m;
}

/* The status of law l on one unit mass (a law the test expects refused: the model is freed). */
static inline int jn_test_one_mass_status(jn_ctx *ctx, const jn_law *l) {
  jn_mech *m = NULL;
  int status = jn_test_one_mass_add(ctx, 1.0, "e", l, &m);
  jn_mech_free(m);
  return status;
}

typedef struct {
  jn_model *model; /* the preset loaded by jn_test_run_preset, else NULL */
  jn_system *sys;
  jn_sim *sim;
  jn_traj *tr; /* the trajectory of every state, or NULL when not asked for */
} jn_test_run;

/* The system of m (jn_mech_system with flags) and its simulator on options o, in ctx; with
 * traj, a trajectory attached. With o NULL, the system alone. */
static inline jn_test_run jn_test_run_mech(jn_ctx *ctx, const jn_mech *m, unsigned flags,
                                           const jn_sim_opts *o, int traj) {
  jn_test_run r = {NULL, NULL, NULL, NULL};
  assert_int_equal(jn_mech_system(ctx, m, flags, &r.sys), JN_OK);
  if (!o) return r;
  assert_int_equal(jn_sim_create(ctx, r.sys, o, &r.sim), JN_OK);
  if (traj) {
    assert_int_equal(jn_traj_create(ctx, jn_system_get_desc(r.sys)->n, &r.tr), JN_OK);
    jn_traj_attach(r.tr, r.sim);
  }
  return r;
}

/* The same for the preset named `preset`, loaded as it is. */
static inline jn_test_run jn_test_run_preset(jn_ctx *ctx, const char *preset, unsigned flags,
                                             const jn_sim_opts *o, int traj) {
  jn_model *model = NULL;
  assert_int_equal(jn_model_load(ctx, preset, NULL, 0, 0, &model), JN_OK);
  jn_test_run r = jn_test_run_mech(ctx, jn_model_mech(model), flags, o, traj);
  r.model = model;
  return r;
}

/* Frees all that r holds (not the context, nor a model the test built). */
static inline void jn_test_run_free(jn_test_run *r) {
  jn_traj_free(r->tr);
  jn_sim_free(r->sim);
  jn_system_free(r->sys);
  jn_model_free(r->model);
  *r = (jn_test_run){NULL, NULL, NULL, NULL};
}

/* What one test of a model owns, as cmocka's state: jn_test_setup makes the context, and
 * jn_test_teardown frees the model and the run the test left here, then the context (also
 * when the test failed half-way). Register a test with JN_TEST(name). */
typedef struct {
  jn_ctx *ctx;
  jn_mech *m;
  jn_test_run run;
} jn_test_fix;

static inline int jn_test_setup(void **state) {
  jn_test_fix *f = calloc(1, sizeof *f);
  if (!f || !(f->ctx = jn_ctx_create(NULL))) return free(f), -1;
  *state = f;
  return 0;
}

static inline int jn_test_teardown(void **state) {
  jn_test_fix *f = *state;
  jn_test_run_free(&f->run);
  jn_mech_free(f->m);
  jn_ctx_free(f->ctx);
  free(f);
  return 0;
}

#define JN_TEST(name) cmocka_unit_test_setup_teardown(name, jn_test_setup, jn_test_teardown)

#endif
