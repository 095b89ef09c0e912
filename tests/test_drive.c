/* Base motion through the API: models on a road (jn_mech_set_road) integrated with the stop
 * times of jn_mech_stop_times and a maximum step. Checked against what does not come from the
 * simulator: the quarter car over the 70 mm half-sine bump responds under every
 * integrator, and a step ends exactly at each stop time (a spy on the flow sees it evaluated
 * there, which a step across it would not do); after a step of height H the whole car settles
 * H higher (deflections are measured from static equilibrium, so the static answer is x = H
 * for every mass); the full car's rear wheels meet a feature (l1 + l2) / v after the front
 * ones and only on their track; the unilateral full-car tyres lift off over a deep pothole and
 * touch down again; h_max and bad stop times are checked. The peer tests (tests/peer/road_*.py)
 * compare the trajectories with an independent SciPy integration. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "sim_run.h"
#include "testutil.h"

/* A model preset cloned onto a road: spec profiles at speed v from s0 = 0. */
typedef struct {
  jn_ctx *ctx;
  jn_model *model;
  jn_mech *mech;
  jn_road *road;
  jn_system *sys;
} rig;

static void rig_open(rig *r, const char *preset, const char *const *sets, int n_sets,
                     const char *const *specs, int n_specs, double v) {
  memset(r, 0, sizeof *r);
  r->ctx = jn_ctx_create(NULL);
  assert_int_equal(jn_model_load(r->ctx, preset, sets, n_sets, 0, &r->model), JN_OK);
  assert_int_equal(jn_mech_clone(r->ctx, jn_model_mech(r->model), &r->mech), JN_OK);
  assert_int_equal(jn_road_create(r->ctx, &r->road), JN_OK);
  for (int i = 0; i < n_specs; i++)
    assert_int_equal(jn_road_add(r->road, specs[i]), JN_OK);
  assert_int_equal(jn_road_set_motion(r->road, v, 0.0), JN_OK);
  jn_mech_set_road(r->mech, r->road);
  assert_int_equal(jn_mech_system(r->ctx, r->mech, 0, &r->sys), JN_OK);
}

static void rig_close(rig *r) {
  jn_system_free(r->sys);
  jn_mech_free(r->mech);
  jn_road_free(r->road);
  jn_model_free(r->model);
  jn_ctx_free(r->ctx);
}

/* The options of a run of r's model from 0 to t_end, the defaults otherwise, with the road's
 * stop times over that span in *stops (the test frees them with jn_dealloc once the simulator
 * has its copy): their number. */
static long rig_opts(rig *r, double t_end, jn_sim_opts *o, double **stops) {
  long n = 0;
  *stops = NULL;
  assert_int_equal(jn_mech_stop_times(r->mech, 0.0, t_end, stops, &n), JN_OK);
  jn_sim_opts_default(o);
  o->t_end = t_end;
  o->stop_times = *stops, o->n_stop_times = n;
  return n;
}

/* A spy system: the same callbacks, and every time the flow is evaluated at a stop time. */
typedef struct {
  const jn_system_desc *d;
  const double *stops;
  long n_stops;
  int hit[512];
} spy;

static int spy_flow(double t, const double *y, double *yd, int b, void *ud) {
  spy *s = ud;
  for (long i = 0; i < s->n_stops; i++)
    if (t == s->stops[i]) s->hit[i] = 1;
  return s->d->flow(t, y, yd, b, s->d->user_data);
}
static int spy_jac(double t, const double *y, double *v, int b, void *ud) {
  spy *s = ud;
  return s->d->jac(t, y, v, b, s->d->user_data);
}
static int spy_guards(double t, const double *y, double *g, int b, void *ud) {
  spy *s = ud;
  return s->d->guards(t, y, g, b, s->d->user_data);
}
static int spy_dirs(int b, int *dir, void *ud) {
  spy *s = ud;
  return s->d->guard_dirs(b, dir, s->d->user_data);
}
static int spy_transition(double t, const double *y, const int *fired, int b, int *next, void *ud) {
  spy *s = ud;
  return s->d->transition(t, y, fired, b, next, s->d->user_data);
}
static long spy_stops(double t0, double t1, double *times, long cap, void *ud) {
  spy *s = ud;
  return s->d->stop_times(t0, t1, times, cap, s->d->user_data);
}
static int spy_initial(double t, const double *y, int *b, void *ud) {
  spy *s = ud;
  return s->d->initial_branch(t, y, b, s->d->user_data);
}

/* The spy around r's system: every rule the model has forwarded (the mechanical form leaves
 * the guards of its dampers to switching/'s sign rule: no guard_dirs, no transition). */
static jn_system *spy_system(rig *r, spy *sp) {
  sp->d = jn_system_get_desc(r->sys);
  jn_system_desc d = *sp->d;
  d.flow = spy_flow, d.jac = spy_jac, d.guards = spy_guards;
  d.guard_dirs = sp->d->guard_dirs ? spy_dirs : NULL;
  d.transition = sp->d->transition ? spy_transition : NULL;
  d.initial_branch = sp->d->initial_branch ? spy_initial : NULL;
  d.stop_times = sp->d->stop_times ? spy_stops : NULL;
  d.user_data = sp, d.free_user_data = NULL;
  jn_system *sys = NULL;
  assert_int_equal(jn_system_create(r->ctx, &d, &sys), JN_OK);
  return sys;
}

static double peak(const jn_traj *tr, int i) {
  double p = 0.0;
  for (long k = 0; k < jn_traj_len(tr); k++)
    p = fmax(p, fabs(jn_traj_y(tr, k)[i]));
  return p;
}

/* The case: the piecewise quarter car, a 70 mm half-sine bump 0.5 m long 1 m ahead at
 * 10 km/h (it starts at t = 0.36 s), 4 s. Every integrator ends a step at both stop times and
 * the body and the wheel move; without a road element the old behaviour (x1 = 0) came out. */
static void test_bump_not_stepped_over(void **state) {
  (void)state;
  const char *spec[1] = {"half-sine:height=70mm,length=0.5,at=1"};
  const jn_integrator integ[] = {JN_INT_AUTO,       JN_INT_CVODE_BDF_KLU, JN_INT_CVODE_ADAMS,
                                 JN_INT_ARKODE_ERK, JN_INT_ARKODE_DIRK,   JN_INT_DOP853};
  for (size_t k = 0; k < sizeof integ / sizeof *integ; k++) {
    rig r;
    rig_open(&r, "quarter-car-pwc", NULL, 0, spec, 1, 10 / 3.6);
    jn_sim_opts o;
    double *stops;
    assert_int_equal(rig_opts(&r, 4.0, &o, &stops), 2);
    assert_close(stops[0], 1.0 / (10 / 3.6), 1e-15);
    assert_close(stops[1], 1.5 / (10 / 3.6), 1e-15);
    const double kept[2] = {1.0 / (10 / 3.6), 1.5 / (10 / 3.6)};
    spy sp = {NULL, kept, 2, {0}};
    jn_system *sys = spy_system(&r, &sp);
    assert_int_equal(jn_system_get_desc(sys)->passive, 0); /* the road feeds energy in */
    o.dt_out = 1e-3;
    o.integrator = integ[k];
    o.rtol = 1e-8, o.atol = 1e-10;
    jn_sim *sim = NULL;
    jn_traj *tr = NULL;
    assert_int_equal(jn_sim_create(r.ctx, sys, &o, &sim), JN_OK);
    jn_dealloc(r.ctx, stops); /* the simulator keeps its own copy */
    assert_int_equal(jn_traj_create(r.ctx, 4, &tr), JN_OK);
    jn_traj_attach(tr, sim);
    const double y0[4] = {0, 0, 0, 0};
    if (jn_sim_run(sim, y0, NULL, NULL) != JN_OK) {
      print_error("%s: %s\n", jn_integrator_name(integ[k]), jn_ctx_errmsg(r.ctx));
      fail();
    }
    assert_true(sp.hit[0] && sp.hit[1]);
    /* before the bump nothing moves; over it the wheel follows a good part of the 70 mm */
    for (long i = 0; i < jn_traj_len(tr) && jn_traj_t(tr, i) < kept[0]; i++)
      assert_true(jn_traj_y(tr, i)[1] == 0.0 && jn_traj_y(tr, i)[0] == 0.0);
    assert_true(peak(tr, 1) > 0.02);
    assert_true(peak(tr, 0) > 0.005);
    jn_traj_free(tr);
    jn_sim_free(sim);
    jn_system_free(sys);
    rig_close(&r);
  }
}

/* A measured road, knots every 0.1 m over 30 m, at 10 m/s: 249 knots in 2.5 s, each a kink
 * of the road. Under every integrator a step ends exactly at every knot: the spy sees the
 * flow evaluated at each knot's time, which a step across it would not do (its stages fall at
 * t + c_i h, a knot among them only by a coincidence of measure zero). The trajectories are
 * checked against SciPy in tests/peer/road_file.py. */
static void test_file_knots(void **state) {
  (void)state;
  char path[] = "/tmp/jn_knotsXXXXXX";
  int fd = mkstemp(path);
  assert_true(fd >= 0);
  FILE *f = fdopen(fd, "w");
  assert_non_null(f);
  fprintf(f, "s,height\n");
  for (int k = 0; k <= 300; k++)
    fprintf(f, "%.1f,%.6f\n", 0.1 * k, k == 0 ? 0.0 : 0.01 * sin(0.37 * k * k));
  assert_int_equal(fclose(f), 0);
  char spec[64];
  snprintf(spec, sizeof spec, "file:path=%s", path);
  const char *specs[1] = {spec};
  const jn_integrator integ[] = {JN_INT_AUTO,       JN_INT_CVODE_BDF_KLU, JN_INT_CVODE_ADAMS,
                                 JN_INT_ARKODE_ERK, JN_INT_ARKODE_DIRK,   JN_INT_DOP853};
  for (size_t k = 0; k < sizeof integ / sizeof *integ; k++) {
    rig r;
    rig_open(&r, "quarter-car-pwl", NULL, 0, specs, 1, 10.0);
    jn_sim_opts o;
    double *stops;
    long n = rig_opts(&r, 2.5, &o, &stops);
    assert_int_equal(n, 249); /* s = 0.1 .. 24.9 m */
    static spy sp;
    memset(&sp, 0, sizeof sp);
    sp.stops = stops, sp.n_stops = n;
    jn_system *sys = spy_system(&r, &sp);
    o.dt_out = 1e-2, o.rtol = 1e-8, o.atol = 1e-10;
    o.integrator = integ[k];
    jn_sim *sim = NULL;
    assert_int_equal(jn_sim_create(r.ctx, sys, &o, &sim), JN_OK);
    const double y0[4] = {0, 0, 0, 0};
    if (jn_sim_run(sim, y0, NULL, NULL) != JN_OK) {
      print_error("%s: %s\n", jn_integrator_name(integ[k]), jn_ctx_errmsg(r.ctx));
      fail();
    }
    for (long i = 0; i < n; i++)
      if (!sp.hit[i]) {
        print_error("%s: no step ends at knot %ld (t = %.17g)\n", jn_integrator_name(integ[k]), i,
                    stops[i]);
        fail();
      }
    assert_true(jn_sim_get_stats(sim)->restarts >= n);
    jn_sim_free(sim);
    jn_system_free(sys);
    jn_dealloc(r.ctx, stops);
    rig_close(&r);
  }
  unlink(path);
}

/* A model on a road stops at the road's features without being told: the mechanical form's
 * system carries its stop times (jn_system_desc.stop_times), so a run with no stop times in
 * its options, as any command that simulates a model with a [road] section makes, still ends
 * a step exactly at the bump's start and end under every integrator. */
static void test_system_stop_times(void **state) {
  (void)state;
  const char *spec[1] = {"half-sine:height=70mm,length=0.5,at=1"};
  const jn_integrator integ[] = {JN_INT_AUTO, JN_INT_CVODE_BDF_KLU, JN_INT_ARKODE_ERK,
                                 JN_INT_DOP853};
  for (size_t k = 0; k < sizeof integ / sizeof *integ; k++) {
    rig r;
    rig_open(&r, "quarter-car-pwl", NULL, 0, spec, 1, 10 / 3.6);
    const double kept[2] = {1.0 / (10 / 3.6), 1.5 / (10 / 3.6)};
    assert_non_null(jn_system_get_desc(r.sys)->stop_times);
    double got[4];
    assert_int_equal(
        jn_system_get_desc(r.sys)->stop_times(0, 4, got, 4, jn_system_get_desc(r.sys)->user_data),
        2);
    spy sp = {NULL, kept, 2, {0}};
    jn_system *sys = spy_system(&r, &sp);
    jn_sim_opts o;
    jn_sim_opts_default(&o);
    o.t_end = 4.0, o.dt_out = 1e-2, o.rtol = 1e-8, o.atol = 1e-10;
    o.integrator = integ[k]; /* no stop times given */
    jn_sim *sim = NULL;
    assert_int_equal(jn_sim_create(r.ctx, sys, &o, &sim), JN_OK);
    const double y0[4] = {0, 0, 0, 0};
    assert_int_equal(jn_sim_run(sim, y0, NULL, NULL), JN_OK);
    if (!sp.hit[0] || !sp.hit[1]) {
      print_error("%s: the bump's ends are not step ends\n", jn_integrator_name(integ[k]));
      fail();
    }
    assert_true(jn_sim_get_stats(sim)->restarts >= 2);
    jn_sim_free(sim);
    jn_system_free(sys);
    rig_close(&r);
  }
}

/* A step of H lifts the static equilibrium by H for every mass: x1, x2 -> H. */
static void test_step_settles_higher(void **state) {
  (void)state;
  const char *spec[1] = {"step:height=30mm,at=0.5"};
  rig r;
  rig_open(&r, "quarter-car-pwc", NULL, 0, spec, 1, 1.0);
  jn_sim_opts o;
  double *stops;
  rig_opts(&r, 20.0, &o, &stops);
  o.dt_out = 0.0;
  o.h_max = 0.05;
  jn_sim *sim = NULL;
  assert_int_equal(jn_sim_create(r.ctx, r.sys, &o, &sim), JN_OK);
  jn_dealloc(r.ctx, stops);
  const double y0[4] = {0, 0, 0, 0};
  double y[4];
  assert_int_equal(jn_sim_run(sim, y0, y, NULL), JN_OK);
  assert_close(y[0], 0.03, 1e-6);
  assert_close(y[1], 0.03, 1e-6);
  jn_sim_free(sim);
  rig_close(&r);
}

/* The full car: front wheels at s = v t, rear wheels (l1 + l2) behind; a step on the left
 * track is a stop time of corners 1 and 3 only, the rear one (l1 + l2) / v later, and the
 * right wheels see a flat road. */
static void test_full_car_wheels(void **state) {
  (void)state;
  const char *spec[1] = {"step:height=20mm,at=3,track=left"};
  const double v = 8.0;
  rig r;
  rig_open(&r, "full-car-pwc", NULL, 0, spec, 1, v);
  double l = 0.0;
  for (int e = 0; e < jn_mech_n_elements(r.mech); e++) {
    double coef, off;
    int track;
    if (!jn_mech_element_road(r.mech, e, &coef, &track, &off)) continue;
    assert_close(coef, -1.0, 0);
    const char *name = jn_mech_element_name(r.mech, e);
    int corner = name[strlen(name) - 1] - '0';
    assert_int_equal(track, corner % 2 ? JN_TRACK_LEFT : JN_TRACK_RIGHT);
    if (corner >= 3) l = off;
  }
  assert_int_equal(jn_mech_n_road_elements(r.mech), 4);
  assert_true(l > 0);
  double *stops = NULL;
  long n = 0;
  assert_int_equal(jn_mech_stop_times(r.mech, 0.0, 10.0, &stops, &n), JN_OK);
  assert_int_equal(n, 2);
  double a = fmin(stops[0], stops[1]), b = fmax(stops[0], stops[1]);
  assert_close(a, 3.0 / v, 1e-15);
  assert_close(b - a, l / v, 1e-12);
  /* the road shift: left wheels see the step after their time, right wheels never */
  int ne = jn_mech_n_elements(r.mech);
  double *sh = calloc(2 * (size_t)ne, sizeof *sh);
  assert_non_null(sh);
  jn_mech_road_shift(r.mech, 0.5 * (a + b), sh);
  assert_close(sh[4], -0.02, 0);
  assert_close(sh[5], 0.0, 0);
  assert_close(sh[6], 0.0, 0);
  assert_close(sh[7], 0.0, 0);
  jn_mech_road_shift(r.mech, b + 1e-9, sh);
  assert_close(sh[6], -0.02, 0);
  assert_close(sh[7], 0.0, 0);
  free(sh);
  jn_dealloc(r.ctx, stops);
  rig_close(&r);
}

static void count_events(const jn_traj *tr, const jn_mech *m, const char *el, int *lift,
                         int *touch) {
  *lift = *touch = 0;
  for (long i = 0; i < jn_traj_n_events(tr); i++) {
    double t;
    int g, dir, from, to;
    jn_traj_event(tr, i, &t, &g, &dir, &from, &to);
    if (!jn_mech_guard_is_contact(m, g)) continue;
    if (strcmp(jn_mech_element_name(m, jn_mech_guard_element(m, g)), el) != 0) continue;
    if (dir == JN_DIR_RISING) (*lift)++;
    if (dir == JN_DIR_FALLING) (*touch)++;
  }
}

/* Unilateral tyres against the moving road: a pothole 15 cm deep and 1 m long on the left at
 * 15 m/s drops away faster than the wheel can follow (its free fall under the static load
 * takes longer than the pothole's 67 ms), so tyres 1 and 3 lift off and land again, and the
 * right tyres, on a flat road, stay down. */
static void test_unilateral_lift_off(void **state) {
  (void)state;
  const char *sets[1] = {"tyre.contact=unilateral"};
  const char *spec[1] = {"pothole:depth=15cm,length=1,at=2,track=left"};
  rig r;
  rig_open(&r, "full-car-pwc", sets, 1, spec, 1, 15.0);
  jn_sim_opts o;
  double *stops;
  assert_int_equal(rig_opts(&r, 2.0, &o, &stops), 4);
  o.dt_out = 1e-2;
  o.rtol = 1e-8, o.atol = 1e-10;
  jn_sim *sim = NULL;
  jn_traj *tr = NULL;
  assert_int_equal(jn_sim_create(r.ctx, r.sys, &o, &sim), JN_OK);
  jn_dealloc(r.ctx, stops);
  assert_int_equal(jn_traj_create(r.ctx, 14, &tr), JN_OK);
  jn_traj_attach(tr, sim);
  double y0[14] = {0};
  if (jn_sim_run(sim, y0, NULL, NULL) != JN_OK) {
    print_error("%s\n", jn_ctx_errmsg(r.ctx));
    fail();
  }
  int lift, touch;
  count_events(tr, r.mech, "tyre1", &lift, &touch);
  assert_true(lift >= 1 && touch >= 1);
  count_events(tr, r.mech, "tyre3", &lift, &touch);
  assert_true(lift >= 1 && touch >= 1);
  count_events(tr, r.mech, "tyre2", &lift, &touch);
  assert_int_equal(lift, 0);
  jn_traj_free(tr);
  jn_sim_free(sim);
  rig_close(&r);
}

static void test_bad_options(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_test_run r = jn_test_run_preset(ctx, "quarter-car-pwc", 0, NULL, 0);
  jn_system *sys = r.sys;
  jn_sim *sim = NULL;
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.h_max = -1;
  assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_ERR_INPUT);
  o.h_max = 0;
  double bad[1] = {NAN};
  o.stop_times = bad, o.n_stop_times = 1;
  assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_ERR_INPUT);
  o.stop_times = NULL;
  assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_ERR_INPUT);
  jn_test_run_free(&r);
  jn_ctx_free(ctx);
}

JN_TEST_MAIN(cmocka_unit_test(test_bump_not_stepped_over),
             cmocka_unit_test(test_step_settles_higher), cmocka_unit_test(test_full_car_wheels),
             cmocka_unit_test(test_unilateral_lift_off), cmocka_unit_test(test_bad_options),
             cmocka_unit_test(test_file_knots), cmocka_unit_test(test_system_stop_times))
