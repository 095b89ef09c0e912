/* The event core's numerics (issue 11 items 10, 11, 16): a guard that stays at zero by
 * symmetry (two undamped Duffing oscillators: energy conserved, the coordinates equal, no
 * switch, for every integrator); the guard band against the element rows it comes from; the
 * chattering watch on sequences whose verdict is known (geometric, steady, alternating, one
 * step per switch) and on a bouncing ball whose accumulation time is a closed form; and the
 * run warnings against RK4's stability function and the documented tolerance range. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "sim_run.h"
#include "switching/switching.h"
#include "testutil.h"

/* Two unit masses, each to ground by k1 1000, k3 1e6, joined by k1 10 and a piecewise-linear
 * damper 1 / 50 (the network). Started with equal displacements (or velocities) the
 * coupling never deflects: V = a' - b' = 0 for ever, and each mass is the undamped Duffing
 * oscillator x'' = -1000 x - 1e6 x^3. */
static jn_mech *symmetric_pair(jn_ctx *ctx) {
  jn_mech *m = NULL;
  assert_int_equal(jn_mech_create(ctx, 2, &m), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 0, "a", 1.0), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 1, "b", 1.0), JN_OK);
  jn_law ground = {0}, joint = {0};
  ground.k[1] = 1000.0, ground.k[3] = 1e6;
  joint.k[1] = 10.0;
  joint.damper = JN_DAMPER_PIECEWISE_LINEAR;
  joint.c1[0] = 1.0, joint.c1[1] = 50.0;
  int ca[1] = {0}, cb[1] = {1}, cab[2] = {0, 1};
  double one[1] = {1.0}, diff[2] = {1.0, -1.0};
  assert_int_equal(jn_mech_add_element(m, "ga", 1, ca, one, &ground), JN_OK);
  assert_int_equal(jn_mech_add_element(m, "gb", 1, cb, one, &ground), JN_OK);
  assert_int_equal(jn_mech_add_element(m, "ab", 2, cab, diff, &joint), JN_OK);
  return m;
}

static double duffing_energy(double x, double v) {
  return 0.5 * v * v + 500.0 * x * x + 250000.0 * x * x * x * x;
}

static void run_symmetric(jn_integrator integ, double t_end, const double *y0) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *m = symmetric_pair(ctx);
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = t_end, o.integrator = integ;
  o.max_steps = 1000000; /* one segment: arkode-dirk needs 2e4 steps a second here */
  jn_test_run r = jn_test_run_mech(ctx, m, 0, &o, 1);
  const jn_sim *sim = r.sim;
  const jn_traj *tr = r.tr;
  int status = jn_sim_run(r.sim, y0, NULL, NULL);
  if (status != JN_OK) print_error("%s: %s\n", jn_integrator_name(integ), jn_ctx_errmsg(ctx));
  assert_int_equal(status, JN_OK);
  assert_int_equal(jn_sim_get_stats(sim)->events, 0);
  assert_int_equal(jn_sim_n_warnings(sim), 0);
  double e0 = duffing_energy(y0[0], y0[2]), worst_sym = 0.0, worst_e = 0.0;
  assert_true(jn_traj_len(tr) > 1); /* an empty output would check nothing */
  for (long i = 0; i < jn_traj_len(tr); i++) {
    const double *y = jn_traj_y(tr, i);
    worst_sym = fmax(worst_sym, fmax(fabs(y[0] - y[1]), fabs(y[2] - y[3])));
    worst_e = fmax(worst_e, fabs(duffing_energy(y[0], y[2]) - e0) / e0);
  }
  print_message("%-16s %g s: 0 switches, |a - b| and |a' - b'| <= %.2e, energy drift %.2e\n",
                jn_integrator_name(integ), t_end, worst_sym, worst_e);
  /* the two coordinates to round-off (of a 0.1 m, 8 m/s motion), the energy to the
   * integration error (2.7e-6 measured for BDF and the 8th-order pair over 10 s) */
  assert_true(worst_sym < 1e-13);
  assert_true(worst_e < 1e-5);
  jn_test_run_free(&r);
  jn_mech_free(m);
  jn_ctx_free(ctx);
}

static void test_symmetric_guard_stays_zero(void **state) {
  (void)state;
  const double apart[4] = {0.1, 0.1, 0.0, 0.0}, moving[4] = {0.0, 0.0, 1.0, 1.0};
  /* the case: CV_ILL_INPUT (close roots) at t = 0.0439 of 10 s before */
  for (int i = 0; i < JN_INT_COUNT; i++)
    run_symmetric((jn_integrator)i, i == JN_INT_ARKODE_DIRK ? 2.0 : 10.0, apart);
  /* the same class: equal velocities at rest position (V, V', V'' all zero at t0) */
  run_symmetric(JN_INT_CVODE_BDF_KLU, 10.0, moving);
  run_symmetric(JN_INT_ARKODE_ERK, 10.0, moving);
}

/* tau_j = atol * sum |dg_j/dy| is, for a damper, atol times the sum of the absolute
 * coefficients of its element's row (V_e = B_e x'): compare with the rows themselves. */
static void test_guard_band_from_rows(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  jn_system *sys = NULL;
  assert_int_equal(jn_model_load(ctx, "full-car-pwl", NULL, 0, 0, &model), JN_OK);
  const jn_mech *m = jn_model_mech(model);
  assert_int_equal(jn_mech_system(ctx, m, 0, &sys), JN_OK);
  const jn_system_desc *d = jn_system_get_desc(sys);
  double y[14] = {0.1, 0.02, -0.01, 0.01, 0.0, 0.0, 0.02, 0.3, -0.1, 0.05, 0.1, 0.2, -0.3, 0.4};
  double tau[4], scratch[8], atol = 1e-9;
  jn_bits branch = 0;
  assert_int_equal(d->n_guards, 4);
  assert_int_equal(jn_switching_band(ctx, sys, 0.0, y, &branch, atol, tau, scratch), JN_OK);
  for (int j = 0; j < 4; j++) {
    const int *coord;
    const double *coef;
    int nt = jn_mech_element_row(m, jn_mech_guard_element(m, j), &coord, &coef);
    double sum = 0.0;
    for (int k = 0; k < nt; k++)
      sum += fabs(coef[k]);
    assert_close(tau[j], atol * sum, 1e-6 * atol * sum);
  }
  /* the shift: falling crossings at -tau, rising at +tau, either way beyond the present side */
  int dir[4] = {JN_DIR_FALLING, JN_DIR_RISING, JN_DIR_EITHER, JN_DIR_EITHER};
  double g[4] = {0.0, 0.0, -3.0, 2.0}, shift[4];
  jn_switching_band_shift(4, tau, dir, g, shift);
  assert_true(shift[0] == tau[0] && shift[1] == -tau[1]);
  assert_true(shift[2] == -tau[2] && shift[3] == tau[3]);
  jn_system_free(sys);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

/* Feeds n events with spacing(k) and steps(k); the verdict of the last push, and the first
 * non-NONE one (in *first, with its index in *at). */
static jn_zeno_verdict feed(jn_zeno *z, int n, double (*spacing)(int), long steps, int *at) {
  double t = 0.0;
  jn_zeno_verdict v = JN_ZENO_NONE;
  *at = -1;
  jn_zeno_reset(z);
  for (int k = 0; k < n; k++) {
    t += spacing(k);
    v = jn_zeno_push(z, t, steps);
    if (v != JN_ZENO_NONE) {
      *at = k;
      return v;
    }
  }
  return v;
}

static double geometric(int k) { return pow(0.7, k); }
static double steady(int k) {
  (void)k;
  return 3e-6;
}
/* the full car at z = 5 m: two guards a few 1e-7 s apart, then a 3e-6 s half-cycle */
static double alternating(int k) { return k % 2 ? 2.9e-6 : 1e-7 * (1.0 + 0.5 * sin(k)); }

static void test_zeno_verdicts(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_zeno z;
  int at;
  assert_int_equal(jn_zeno_init(ctx, &z, 50, 1e3), JN_OK);
  /* geometric with ratio 0.7, resolved segments: accumulation, detected on the 51st event,
   * and the series' end 1 / (1 - 0.7) is where the watch says it ends */
  assert_int_equal(feed(&z, 500, geometric, 20, &at), JN_ZENO_ACCUMULATING);
  assert_int_equal(at, 50);
  assert_close(z.t_limit, 1.0 / 0.3, 1e-9);
  /* a steady or alternating fast oscillation resolved by many steps runs on */
  assert_int_equal(feed(&z, 5000, steady, 200, &at), JN_ZENO_NONE);
  assert_int_equal(feed(&z, 5000, alternating, 100, &at), JN_ZENO_NONE);
  assert_int_equal(feed(&z, 5000, steady, 3, &at), JN_ZENO_NONE);
  /* the same spacing with a restart and one or two steps per switch: nothing is resolved */
  assert_int_equal(feed(&z, 5000, steady, 2, &at), JN_ZENO_UNRESOLVED);
  assert_int_equal(at, 50);
  assert_int_equal(feed(&z, 5000, steady, 1, &at), JN_ZENO_UNRESOLVED);
  jn_zeno_free(ctx, &z);
  /* a window shorter than the 51 events: the watch is not triggered at all */
  assert_int_equal(jn_zeno_init(ctx, &z, 50, 1e-5), JN_OK);
  assert_int_equal(feed(&z, 5000, steady, 1, &at), JN_ZENO_NONE);
  jn_zeno_free(ctx, &z);
  jn_ctx_free(ctx);
}

/* A ball dropped from height H bounces with restitution E: x'' = -G, the guard x falling, the
 * reset v -> -E v. Flights last 2 v_k / G with v_k = v_1 E^k, so the bounces accumulate at
 * t_inf = t_1 + 2 v_1 E / ((1 - E) G), t_1 = sqrt(2 H / G), v_1 = G t_1. */
static const double G = 9.81, H = 1.0, E = 0.9;
static int ball_flow(double t, const double *y, double *yd, int b, void *ud) {
  (void)t, (void)b, (void)ud;
  yd[0] = y[1];
  yd[1] = -G;
  return 0;
}
static int ball_jac(double t, const double *y, double *v, int b, void *ud) {
  (void)t, (void)y, (void)b, (void)ud;
  v[0] = 0.0, v[1] = 1.0, v[2] = 0.0; /* CSC: (0,0), (0,1), (1,1) */
  return 0;
}
static int ball_guard(double t, const double *y, double *g, int b, void *ud) {
  (void)t, (void)b, (void)ud;
  g[0] = y[0];
  return 0;
}
static int ball_next(double t, const double *y, const int *fired, int b, int *next, void *ud) {
  (void)t, (void)y, (void)ud;
  *next = fired[0] ? 1 - b : b; /* two labels of one flow, so that every bounce is an event */
  return 0;
}
static int ball_reset(double t, double *y, int from, int to, void *ud) {
  (void)t, (void)from, (void)to, (void)ud;
  y[1] = -E * y[1];
  return 0;
}

static void test_bouncing_ball_accumulates(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  const char *names[2] = {"x", "v"};
  int colptr[3] = {0, 1, 3}, rowind[3] = {0, 0, 1}, dir[1] = {JN_DIR_FALLING};
  jn_system_desc d = {0};
  d.n = 2, d.names = names, d.n_branches = 2, d.n_guards = 1, d.guard_dir = dir;
  d.nnz = 3, d.colptr = colptr, d.rowind = rowind, d.min_period = 1.0;
  d.flow = ball_flow, d.jac = ball_jac, d.guards = ball_guard, d.transition = ball_next;
  d.reset = ball_reset;
  assert_int_equal(jn_system_create(ctx, &d, &sys), JN_OK);
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 20.0;
  o.zeno_window = 10.0; /* 51 bounces fit in it from the start */
  /* CVODE, which restarts every bounce with a fresh step: the one-step methods keep the last
   * step across a switch, and a step longer than the next flight ends below the floor, as it
   * started, so that flight's crossing is never seen (a limit of sign-change detection) */
  o.integrator = JN_INT_CVODE_BDF_KLU;
  assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_OK);
  double y0[2] = {H, 0.0};
  int status = jn_sim_run(sim, y0, NULL, NULL);
  double t1 = sqrt(2 * H / G), v1 = G * t1, t_inf = t1 + 2 * v1 * E / ((1 - E) * G), t_est = 0;
  const char *msg = jn_ctx_errmsg(ctx), *p = strstr(msg, "accumulation point at t = ");
  print_message("ball: %s\nclosed form t_inf = %.9g\n", msg, t_inf);
  assert_int_equal(status, JN_ERR_ZENO);
  assert_non_null(p);
  assert_int_equal(sscanf(p, "accumulation point at t = %lf", &t_est), 1);
  assert_int_equal(jn_sim_get_stats(sim)->events, 51);
  assert_true(jn_sim_get_stats(sim)->t_final < t_inf);
  assert_close(t_est, t_inf, 1e-6);
  jn_sim_free(sim);
  jn_system_free(sys);
  jn_ctx_free(ctx);
}

/* One mass on a spring k (omega = sqrt(k)) and a piecewise damper c0 / c1: the eigenvalues of
 * each branch are the roots of s^2 + c s + k, so the spectral radius is sqrt(k) when c < 2
 * sqrt(k) and (c + sqrt(c^2 - 4k)) / 2 otherwise. RK4 is stable on the imaginary axis up to
 * h |lambda| = 2 sqrt(2). */
static int count_warnings(jn_integrator integ, double h, double c0, double c1, double rtol,
                          double atol, const char *want) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_law law = {0};
  law.k[1] = 100.0;
  law.damper = JN_DAMPER_PIECEWISE_LINEAR;
  law.c1[0] = c0, law.c1[1] = c1;
  jn_mech *m = jn_test_one_mass(ctx, 1.0, "e", &law);
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 100.0, o.integrator = integ, o.h_fixed = h;
  o.rtol = rtol, o.atol = atol;
  o.dt_out = 0.01;
  jn_test_run r = jn_test_run_mech(ctx, m, 0, &o, 0);
  jn_sim *sim = r.sim;
  double y0[2] = {0.1, 0.0};
  int status = jn_sim_run(sim, y0, NULL, NULL), n = jn_sim_n_warnings(sim), found = !want;
  for (int i = 0; i < n; i++) {
    print_message("  h %g, c %g / %g, rtol %g: %s\n", h, c0, c1, rtol, jn_sim_warning(sim, i));
    if (want && strstr(jn_sim_warning(sim, i), want)) found = 1;
  }
  assert_null(jn_sim_warning(sim, n));
  assert_true(status == JN_OK || status == JN_ERR_CALLBACK); /* blown up to inf: fine too */
  assert_true(found);
  jn_test_run_free(&r);
  jn_mech_free(m);
  jn_ctx_free(ctx);
  return n;
}

static void test_fixed_step_stability(void **state) {
  (void)state;
  /* undamped, |lambda| = 10: h 0.29 is beyond 2.83 (and the energy grows: |R(2.9i)| > 1),
   * h 0.27 is inside (|R(2.7i)| < 1: the energy decays) */
  assert_int_equal(count_warnings(JN_INT_RK4_FIXED, 0.29, 0, 0, 1e-10, 1e-12, "stability"), 2);
  assert_int_equal(count_warnings(JN_INT_RK4_FIXED, 0.29, 0, 0, 1e-10, 1e-12, "energy rose"), 2);
  assert_int_equal(count_warnings(JN_INT_RK4_FIXED, 0.27, 0, 0, 1e-10, 1e-12, NULL), 0);
  /* branch 1 (rebound, c 400) is overdamped: rho = 200 + sqrt(39900) = 399.75; the run starts
   * in compression (rho 10), so only a check of every branch sees it */
  assert_true(count_warnings(JN_INT_RK4_FIXED, 0.0075, 1, 400, 1e-10, 1e-12, "branch 1") >= 1);
  assert_int_equal(count_warnings(JN_INT_RK4_FIXED, 0.006, 1, 400, 1e-10, 1e-12, NULL), 0);
}

static void test_tolerance_warning(void **state) {
  (void)state;
  /* the documented range is rtol <= 1e-3, atol <= 1e-6; its edge warns nothing */
  assert_int_equal(count_warnings(JN_INT_CVODE_BDF_KLU, 0, 1, 4, 1e-3, 1e-6, NULL), 0);
  assert_true(count_warnings(JN_INT_CVODE_BDF_KLU, 0, 1, 4, 2e-3, 1e-6, "looser") >= 1);
  assert_true(count_warnings(JN_INT_ARKODE_ERK, 0, 1, 4, 1e-10, 1e-5, "looser") >= 1);
}

/* The arkode-erk case: rtol 0.1, atol 1 on the quarter car; the energy of a model
 * that only dissipates grows, and the run says so (and says nothing with no_warnings). */
static void test_energy_growth_warning(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.integrator = JN_INT_ARKODE_ERK;
  o.rtol = 0.1, o.atol = 1.0;
  jn_test_run r = jn_test_run_preset(ctx, "quarter-car-pwl", 0, &o, 0);
  jn_system *sys = r.sys;
  jn_sim *sim = r.sim;
  assert_true(jn_system_get_desc(sys)->passive && jn_system_get_desc(sys)->energy);
  double y0[4] = {0.05, 0, 0, 0};
  double y1[4], y2[4];
  assert_int_equal(jn_sim_run(sim, y0, y1, NULL), JN_OK);
  int energy = 0;
  for (int i = 0; i < jn_sim_n_warnings(sim); i++)
    energy += strstr(jn_sim_warning(sim, i), "energy rose") != NULL;
  assert_int_equal(energy, 1);
  /* no_warnings: none kept (neither this nor the tolerances'), the same trajectory */
  jn_sim_free(sim);
  o.no_warnings = 1;
  assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_OK);
  assert_int_equal(jn_sim_run(sim, y0, y2, NULL), JN_OK);
  assert_int_equal(jn_sim_n_warnings(sim), 0);
  for (int i = 0; i < 4; i++)
    assert_true(y1[i] == y2[i]);
  /* the default tolerances: no warning, and a second run clears the first one's */
  jn_sim_free(sim);
  jn_sim_opts_default(&o);
  o.integrator = JN_INT_ARKODE_ERK;
  assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_OK);
  assert_int_equal(jn_sim_run(sim, y0, NULL, NULL), JN_OK);
  assert_int_equal(jn_sim_n_warnings(sim), 0);
  r.sim = sim; /* the second run's, freed with the rest */
  jn_test_run_free(&r);
  jn_ctx_free(ctx);
}

JN_TEST_MAIN(cmocka_unit_test(test_symmetric_guard_stays_zero),
             cmocka_unit_test(test_guard_band_from_rows), cmocka_unit_test(test_zeno_verdicts),
             cmocka_unit_test(test_bouncing_ball_accumulates),
             cmocka_unit_test(test_fixed_step_stability), cmocka_unit_test(test_tolerance_warning),
             cmocka_unit_test(test_energy_growth_warning))
