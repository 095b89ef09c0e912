/* Events and the integrator: switch times of a 1-DOF oscillator with piecewise-linear damping
 * against the closed form (each half-cycle between velocity zeros is a damped linear
 * oscillator started from rest, so it lasts exactly pi / omega_d of its branch); the energy
 * balance E(0) - E(T) = dissipated energy; no double events after a restart; simultaneous
 * guards handled as one event; the start rule at t0; the chattering stop; all integrators;
 * the rules of wide branches (bit vectors) against the closed form of bouncing balls. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "sim_run.h"
#include "testutil.h"

static const double PI = 3.14159265358979323846;
static const double MASS = 1.0, K = 100.0, C_COMP = 1.0, C_REB = 4.0;

/* mass on a spring k and a piecewise-linear damper to ground, n copies side by side */
static jn_mech *oscillators(jn_ctx *ctx, int copies) {
  jn_mech *m = NULL;
  assert_int_equal(jn_mech_create(ctx, copies, &m), JN_OK);
  for (int i = 0; i < copies; i++) {
    char name[24];
    snprintf(name, sizeof name, "x%d", i + 1);
    assert_int_equal(jn_mech_set_coord(m, i, name, MASS), JN_OK);
    jn_law law = {0};
    law.k[1] = K;
    law.damper = JN_DAMPER_PIECEWISE_LINEAR;
    law.c1[0] = C_COMP, law.c1[1] = C_REB;
    int c[1] = {i};
    double one[1] = {1.0};
    snprintf(name, sizeof name, "damper%d", i + 1);
    assert_int_equal(jn_mech_add_element(m, name, 1, c, one, &law), JN_OK);
  }
  return m;
}

static double half_period(double c) {
  double w = sqrt(K / MASS), zeta = c / (2 * sqrt(K * MASS));
  return PI / (w * sqrt(1 - zeta * zeta));
}

static void run_oscillator(jn_integrator integ, double rtol, double t_end, double tol) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *m = oscillators(ctx, 1);
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = t_end, o.rtol = rtol, o.atol = 1e-14, o.integrator = integ;
  jn_test_run r = jn_test_run_mech(ctx, m, 0, &o, 1);
  const jn_traj *tr = r.tr;
  double y0[2] = {0.1, 0.0};
  assert_int_equal(jn_sim_run(r.sim, y0, NULL, NULL), JN_OK);
  /* from rest at x > 0 the mass moves down: compression (V < 0), no event at t0 */
  assert_int_equal(jn_sim_initial_branch(r.sim), 0);
  double t_expect = 0.0, worst = 0.0;
  int branch = 0;
  long n = jn_traj_n_events(tr), expected = 0;
  for (double t = half_period(C_COMP); t < o.t_end; expected++) {
    t += half_period(expected % 2 == 0 ? C_REB : C_COMP);
  }
  assert_int_equal(n, expected);
  for (long i = 0; i < n; i++) {
    double t;
    int guard, dir, from, to;
    jn_traj_event(tr, i, &t, &guard, &dir, &from, &to);
    t_expect += half_period(branch ? C_REB : C_COMP);
    assert_int_equal(from, branch);
    assert_int_equal(to, 1 - branch);
    assert_int_equal(dir, branch ? JN_DIR_FALLING : JN_DIR_RISING);
    worst = fmax(worst, fabs(t - t_expect));
    branch = 1 - branch;
  }
  print_message("%s rtol %.0e, %g s: %ld switches, largest error against the closed form %.2e s\n",
                jn_integrator_name(integ), rtol, t_end, n, worst);
  assert_true(worst < tol);
  /* the output grid is dense output: points on the grid, plus the event rows */
  long grid = 0;
  for (long i = 0; i < jn_traj_len(tr); i++)
    grid += jn_traj_kind(tr, i) == JN_OUT_GRID;
  assert_int_equal(grid, (long)floor(t_end / o.dt_out + 0.5) + 1);
  assert_int_equal(jn_traj_len(tr) - grid, n);
  jn_test_run_free(&r);
  jn_mech_free(m);
  jn_ctx_free(ctx);
}

static void test_closed_form_switch_times(void **state) {
  (void)state;
  /* each integrator's runs: rtol, the run's length [s], the largest switch-time error [s] */
  static const struct {
    jn_integrator integ;
    double run[2][3];
  } runs[] = {
      /* BDF's phase error accumulates (about 3e-10 s per period at rtol 1e-10): a few periods
       * at rtol 1e-10, the long run at rtol 1e-12 */
      {JN_INT_CVODE_BDF_KLU, {{1e-10, 2.5, 1e-9}, {1e-12, 6.0, 1e-9}}},
      {JN_INT_CVODE_BDF_DENSE, {{1e-10, 2.5, 1e-9}}},
      {JN_INT_CVODE_ADAMS, {{1e-10, 2.5, 1e-9}, {1e-12, 6.0, 1e-9}}},
      /* ARKODE: the explicit pair locates to 1e-11; the 8th-order pair takes long steps and its
       * degree-5 interpolant bounds the location (6e-8 s measured); SDIRK 4(3) is itself less
       * accurate at a given rtol (6e-8 m on a linear run) */
      {JN_INT_ARKODE_ERK, {{1e-10, 6.0, 1e-9}}},
      {JN_INT_ARKODE_ERK8, {{1e-10, 6.0, 2e-7}}},
      {JN_INT_ARKODE_DIRK, {{1e-10, 6.0, 1e-5}}},
      /* the naive baselines see a switch only at the end of the step that made it */
      {JN_INT_CVODE_BDF_NOROOT, {{1e-10, 6.0, 1e-4}}},
      {JN_INT_RK4_FIXED, {{1e-10, 6.0, 1.01e-4}}},
      /* the native DOP853 locates on its order-7 interpolant and steps to the crossing */
      {JN_INT_DOP853, {{1e-10, 6.0, 1e-9}, {1e-12, 6.0, 1e-10}}},
      {JN_INT_AUTO, {{1e-10, 6.0, 1e-9}}},
  };
  for (size_t i = 0; i < sizeof runs / sizeof *runs; i++)
    for (int k = 0; k < 2 && runs[i].run[k][0] > 0; k++) /* an absent second run is zeros */
      run_oscillator(runs[i].integ, runs[i].run[k][0], runs[i].run[k][1], runs[i].run[k][2]);
}

/* auto on a stiff model: a piecewise-damped mass (k 100, dampers 1 / 4) carrying a second mass
 * on a stiff Kelvin-Voigt link (k 1e4, c 1e4: an eigenvalue near -2e4, a thousand times the
 * oscillation's 10 rad/s). DOP853's steps are held by stability, so auto must hand the run to
 * BDF + KLU, and the result (switch times, final state) must agree with BDF + KLU run alone at
 * a tight tolerance; the output grid must be complete across the hand-over. */
static void test_auto_hands_over(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *m = NULL;
  assert_int_equal(jn_mech_create(ctx, 2, &m), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 0, "a", 1.0), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 1, "b", 1.0), JN_OK);
  jn_law ground = {0}, link = {0};
  ground.k[1] = K, ground.damper = JN_DAMPER_PIECEWISE_LINEAR;
  ground.c1[0] = C_COMP, ground.c1[1] = C_REB;
  link.k[1] = 1e4, link.damper = JN_DAMPER_LINEAR, link.c1[0] = link.c1[1] = 1e4;
  int ca[1] = {0}, cab[2] = {0, 1};
  double one[1] = {1.0}, diff[2] = {1.0, -1.0};
  assert_int_equal(jn_mech_add_element(m, "ground", 1, ca, one, &ground), JN_OK);
  assert_int_equal(jn_mech_add_element(m, "link", 2, cab, diff, &link), JN_OK);
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_system(ctx, m, 0, &sys), JN_OK);
  double y0[4] = {0.1, 0.1, 0.0, 0.0}, ya[4], yb[4];
  long ev[2], grid[2];
  for (int k = 0; k < 2; k++) {
    jn_sim_opts o;
    jn_sim_opts_default(&o);
    o.t_end = 3.0, o.dt_out = 1e-4; /* finer than the steps: a grid point in every step */
    o.integrator = k == 0 ? JN_INT_AUTO : JN_INT_CVODE_BDF_KLU;
    if (k == 1) o.rtol = 1e-12, o.atol = 1e-14;
    jn_sim *sim = NULL;
    jn_traj *tr = NULL;
    assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_OK);
    assert_int_equal(jn_traj_create(ctx, 4, &tr), JN_OK);
    jn_traj_attach(tr, sim);
    int status = jn_sim_run(sim, y0, k == 0 ? ya : yb, NULL);
    if (status != JN_OK) print_error("%s\n", jn_ctx_errmsg(ctx));
    assert_int_equal(status, JN_OK);
    const jn_sim_stats *st = jn_sim_get_stats(sim);
    ev[k] = jn_traj_n_events(tr);
    grid[k] = 0;
    for (long i = 0; i < jn_traj_len(tr); i++)
      grid[k] += jn_traj_kind(tr, i) == JN_OUT_GRID;
    if (k == 0) {
      print_message("auto: %s from t = %g, %ld steps, %ld events\n",
                    jn_integrator_name(st->integrator), st->t_stiff, st->steps, ev[k]);
      assert_int_equal(st->integrator, JN_INT_CVODE_BDF_KLU);
      assert_true(st->t_stiff > 0 && st->t_stiff < 0.1);
    } else {
      assert_int_equal(st->integrator, JN_INT_CVODE_BDF_KLU);
      assert_true(isnan(st->t_stiff));
    }
    jn_traj_free(tr);
    jn_sim_free(sim);
  }
  assert_int_equal(ev[0], ev[1]);
  assert_true(ev[0] >= 4);
  assert_int_equal(grid[0], 30001);
  assert_int_equal(grid[1], 30001);
  for (int i = 0; i < 4; i++)
    assert_close(ya[i], yb[i], 1e-8 * 0.1 + 1e-6 * fabs(yb[i]));
  jn_system_free(sys);
  jn_mech_free(m);
  jn_ctx_free(ctx);
}

/* The tests below run on the CVODE path, the explicit path and the default (cmocka's state):
 * the default options on that integrator, to t_end. */
static jn_sim_opts opts_of(void **state, double t_end) {
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.integrator = *(const jn_integrator *)*state;
  o.t_end = t_end;
  return o;
}

/* Two identical oscillators started identically: their guards vanish at the same instant and
 * must make one event with both bits flipped, not two. */
static int count_events(const jn_event *ev, void *ud) {
  int *c = ud;
  assert_int_equal(ev->n_fired, 2);
  assert_int_equal(ev->from ^ ev->to, 3);
  c[0]++;
  return 0;
}

static void test_simultaneous_guards(void **state) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *m = oscillators(ctx, 2);
  jn_sim_opts o = opts_of(state, 3.0);
  jn_test_run r = jn_test_run_mech(ctx, m, 0, &o, 0);
  int count[1] = {0};
  jn_sim_set_event_handler(r.sim, count_events, count);
  double y0[4] = {0.1, 0.1, 0.0, 0.0};
  assert_int_equal(jn_sim_run(r.sim, y0, NULL, NULL), JN_OK);
  assert_true(count[0] >= 8);
  assert_int_equal(jn_sim_get_stats(r.sim)->events, count[0]);
  assert_int_equal(jn_sim_get_stats(r.sim)->restarts, count[0]);
  jn_test_run_free(&r);
  jn_mech_free(m);
  jn_ctx_free(ctx);
}

/* Energy balance with nonlinear springs and piecewise-cubic dampers: the dissipated energy is
 * a state of the system (JN_MECH_DISSIPATION), integrated with the motion. */
static void test_energy_balance(void **state) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_sim_opts o = opts_of(state, 3.0);
  jn_test_run r = jn_test_run_preset(ctx, "quarter-car-pwc", JN_MECH_DISSIPATION, &o, 0);
  const jn_mech *m = jn_model_mech(r.model);
  jn_sim *sim = r.sim;
  double y0[5] = {0.08, -0.01, 0.3, 0.0, 0.0}, y[5];
  assert_int_equal(jn_sim_run(sim, y0, y, NULL), JN_OK);
  double e0 = jn_mech_energy(m, y0), e1 = jn_mech_energy(m, y), lost = e0 - e1;
  double rel = fabs(lost - y[4]) / y[4];
  print_message("energy: E0 %.9g J, E(T) %.9g J, dissipated %.9g J, relative mismatch %.2e, "
                "%ld switches\n",
                e0, e1, y[4], rel, jn_sim_get_stats(sim)->events);
  assert_true(jn_sim_get_stats(sim)->events >= 4);
  assert_true(lost > 0.5 * e0);
  assert_true(rel < 1e-6);
  jn_test_run_free(&r);
  jn_ctx_free(ctx);
}

/* No double events: along a long run every switch of the guard alternates direction and the
 * gap between switches never collapses. */
static void test_no_double_events(void **state) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_sim_opts o = opts_of(state, 10.0);
  o.rtol = 1e-6, o.atol = 1e-9; /* coarse: the guard sits well off zero at restarts */
  jn_test_run r = jn_test_run_preset(ctx, "quarter-car-pwl", 0, &o, 1);
  double y0[4] = {0.05, 0.0, 0.0, 0.0};
  assert_int_equal(jn_sim_run(r.sim, y0, NULL, NULL), JN_OK);
  const jn_traj *tr = r.tr;
  long n = jn_traj_n_events(tr);
  assert_true(n >= 10);
  double t_prev = -1.0;
  int dir_prev = 0;
  for (long i = 0; i < n; i++) {
    double t;
    int dir, from, to;
    jn_traj_event(tr, i, &t, NULL, &dir, &from, &to);
    assert_true(dir != dir_prev);
    assert_true(from != to);
    assert_true(t - t_prev > 1e-3);
    t_prev = t;
    dir_prev = dir;
  }
  jn_test_run_free(&r);
  jn_ctx_free(ctx);
}

/* A relay x' = -sign(x): at x = 0 each branch pushes the state back across the guard, so the
 * switches accumulate; the run must stop with a chattering error, not hang. */
static int relay_flow(double t, const double *y, double *yd, int b, void *ud) {
  (void)t, (void)y, (void)ud;
  yd[0] = b ? -1.0 : 1.0;
  return 0;
}
static int relay_jac(double t, const double *y, double *v, int b, void *ud) {
  (void)t, (void)y, (void)b, (void)ud;
  v[0] = 0.0;
  return 0;
}
static int relay_guard(double t, const double *y, double *g, int b, void *ud) {
  (void)t, (void)b, (void)ud;
  g[0] = y[0];
  return 0;
}
static int relay_next(double t, const double *y, const int *fired, int b, int *next, void *ud) {
  (void)t, (void)y, (void)b, (void)ud;
  *next = fired[0] > 0 ? 1 : 0;
  return 0;
}

static void test_chattering_stops(void **state) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  const char *names[1] = {"x"};
  int colptr[2] = {0, 1}, rowind[1] = {0};
  jn_system_desc d = {0};
  d.n = 1, d.names = names, d.n_branches = 2, d.n_guards = 1;
  d.nnz = 1, d.colptr = colptr, d.rowind = rowind, d.min_period = 1.0;
  d.flow = relay_flow, d.jac = relay_jac, d.guards = relay_guard, d.transition = relay_next;
  assert_int_equal(jn_system_create(ctx, &d, &sys), JN_OK);
  jn_sim_opts o = opts_of(state, 5.0);
  o.initial_branch = 1;
  assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_OK);
  double y0[1] = {1.0};
  int status = jn_sim_run(sim, y0, NULL, NULL);
  print_message("relay: status %d after %ld switches: %s\n", status, jn_sim_get_stats(sim)->events,
                jn_ctx_errmsg(ctx));
  assert_int_equal(status, JN_ERR_ZENO);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "chattering"));
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "guard g0"));
  assert_true(fabs(jn_sim_get_stats(sim)->t_final - 1.0) < 1e-3);
  jn_sim_free(sim);
  jn_system_free(sys);
  jn_ctx_free(ctx);
}

/* The start rule: at rest V = 0; the branch is the sign of V' (here from the displacement),
 * and with V' = 0 too, the sign of V''. */
static void test_start_rule(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  assert_int_equal(jn_model_load(ctx, "quarter-car-pwl", NULL, 0, 0, &model), JN_OK);
  const jn_mech *m = jn_model_mech(model);
  double up[4] = {0.05, 0, 0, 0}, down[4] = {-0.05, 0, 0, 0};
  double moving_up[4] = {0, 0, 0.1, 0}, wheel_up[4] = {0, 0.01, 0, 0};
  assert_int_equal(jn_mech_initial_branch(m, up), 0);   /* body falls: compression */
  assert_int_equal(jn_mech_initial_branch(m, down), 1); /* body rises: rebound */
  assert_int_equal(jn_mech_initial_branch(m, moving_up), 1);
  /* wheel above equilibrium: tyre and spring push it down and the body up: rebound */
  assert_int_equal(jn_mech_initial_branch(m, wheel_up), 1);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

/* Wide branches with rules of their own (jounce/system.h's bit forms): BALLS balls dropped
 * from different heights onto a floor with restitution E_BALL, one guard (the height) each,
 * so more guards than an int branch holds. The branch bit of a ball toggles at each bounce
 * (transition_bits), only a falling crossing counts (guard_dirs_bits: after a bounce the ball
 * rises through zero) and the bounce reverses the speed (reset_bits). Bounce k of a ball
 * dropped from h comes at sqrt(2h/g) + sum_{i<k} 2 E^i sqrt(2gh)/g: the closed form. */
enum { BALLS = 40 };
static const double G_BALL = 9.81, E_BALL = 0.8;

typedef struct {
  int resets;  /* reset_bits calls */
  int bounced; /* 0: the reset reverses the speed; 1: it is left out (the test must fail) */
} balls_ud;

static int balls_flow(double t, const double *y, double *f, const jn_bits *bits, void *ud) {
  (void)t, (void)bits, (void)ud;
  for (int i = 0; i < BALLS; i++)
    f[i] = y[BALLS + i], f[BALLS + i] = -G_BALL;
  return 0;
}
static int balls_jac(double t, const double *y, double *v, const jn_bits *bits, void *ud) {
  (void)t, (void)y, (void)bits, (void)ud;
  for (int k = 0; k < 3 * BALLS; k++) /* columns x_i: (i, i); columns v_i: (i, 1), (n+i, 0) */
    v[k] = k >= BALLS && (k - BALLS) % 2 == 0 ? 1.0 : 0.0;
  return 0;
}
static int balls_guards(double t, const double *y, double *g, const jn_bits *bits, void *ud) {
  (void)t, (void)bits, (void)ud;
  memcpy(g, y, BALLS * sizeof *g);
  return 0;
}
static int balls_dirs(const jn_bits *bits, int *dir, void *ud) {
  (void)bits, (void)ud;
  for (int i = 0; i < BALLS; i++)
    dir[i] = JN_DIR_FALLING;
  return 0;
}
static int balls_next(double t, const double *y, const int *fired, const jn_bits *from, jn_bits *to,
                      void *ud) {
  (void)t, (void)y, (void)from, (void)ud;
  for (int i = 0; i < BALLS; i++)
    if (fired[i]) to[i >> 6] ^= (jn_bits)1 << (i & 63);
  return 0;
}
static int balls_reset(double t, double *y, const jn_bits *from, const jn_bits *to, void *ud) {
  (void)t;
  balls_ud *b = ud;
  b->resets++;
  for (int i = 0; i < BALLS && !b->bounced; i++)
    if (JN_BITS_GET(from, i) != JN_BITS_GET(to, i)) y[BALLS + i] = -E_BALL * y[BALLS + i];
  return 0;
}

typedef struct {
  int n[BALLS];
  double worst;
  int bad;
  jn_bits last; /* the branch after the previous event (all balls start in flight, bit clear) */
} balls_seen;

static double ball_height(int i) { return 0.3 + 0.02 * i; }

/* The time of bounce k (1, 2, ...) of ball i. */
static double ball_bounce(int i, int k) {
  double h = ball_height(i), v = sqrt(2 * G_BALL * h), t = sqrt(2 * h / G_BALL);
  for (int j = 1; j < k; j++)
    t += 2 * pow(E_BALL, j) * v / G_BALL;
  return t;
}

static int balls_event(const jn_event *ev, void *ud) {
  balls_seen *s = ud;
  int i = ev->guard[0];
  /* the branches as bits (40 guards: one word): the previous event's after, and this ball's
   * bit toggled by its bounce; their int forms only below 2^30, -1 beyond */
  jn_bits from = ev->from_bits[0], to = ev->to_bits[0];
  if (ev->n_fired != 1 || from != s->last || to != (from ^ ((jn_bits)1 << i))) s->bad++;
  if (ev->from != (from >> 30 ? -1 : (int)from) || ev->to != (to >> 30 ? -1 : (int)to)) s->bad++;
  s->last = to;
  s->worst = fmax(s->worst, fabs(ev->t - ball_bounce(i, ++s->n[i])));
  if (ev->dir[0] != JN_DIR_FALLING || fabs(ev->y[i]) > 1e-9 || !(ev->y[BALLS + i] > 0)) s->bad++;
  return 0;
}

static void test_wide_rules(void **state) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  int colptr[2 * BALLS + 1], rowind[3 * BALLS], k = 0;
  for (int c = 0; c < 2 * BALLS; c++) {
    colptr[c] = k;
    if (c >= BALLS) rowind[k++] = c - BALLS;
    rowind[k++] = c;
  }
  colptr[2 * BALLS] = k;
  balls_ud ud = {0, *(const int *)*state};
  jn_system_desc d = {0};
  d.n = 2 * BALLS, d.n_guards = BALLS, d.wide = 1;
  d.nnz = 3 * BALLS, d.colptr = colptr, d.rowind = rowind, d.min_period = 1.0;
  d.flow_bits = balls_flow, d.jac_bits = balls_jac, d.guards_bits = balls_guards;
  d.guard_dirs_bits = balls_dirs, d.transition_bits = balls_next, d.reset_bits = balls_reset;
  d.user_data = &ud;
  /* the int rules do not apply to bits, and the sign rule takes no reset */
  d.transition = relay_next;
  assert_int_equal(jn_system_create(ctx, &d, &sys), JN_ERR_INPUT);
  d.transition = NULL, d.transition_bits = NULL;
  assert_int_equal(jn_system_create(ctx, &d, &sys), JN_ERR_INPUT);
  d.transition_bits = balls_next;
  assert_int_equal(jn_system_create(ctx, &d, &sys), JN_OK);
  { /* and an int system takes no bit forms */
    const char *names[1] = {"x"};
    int cp[2] = {0, 1}, ri[1] = {0};
    jn_system_desc r = {0};
    jn_system *rs = NULL;
    r.n = 1, r.names = names, r.n_branches = 2, r.n_guards = 1;
    r.nnz = 1, r.colptr = cp, r.rowind = ri, r.min_period = 1.0;
    r.flow = relay_flow, r.jac = relay_jac, r.guards = relay_guard, r.transition = relay_next;
    r.reset_bits = balls_reset;
    assert_int_equal(jn_system_create(ctx, &r, &rs), JN_ERR_INPUT);
    assert_non_null(strstr(jn_ctx_errmsg(ctx), "need wide = 1"));
  }
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 1.5; /* before the first ball's bounces accumulate, at 9 sqrt(2 h / g) */
  o.rtol = 1e-12;
  o.atol = 1e-12;
  assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_OK);
  balls_seen seen = {{0}, 0.0, 0, 0};
  jn_sim_set_event_handler(sim, balls_event, &seen);
  double y0[2 * BALLS] = {0}, y1[2 * BALLS];
  for (int i = 0; i < BALLS; i++)
    y0[i] = ball_height(i);
  assert_int_equal(jn_sim_run(sim, y0, y1, NULL), JN_OK);
  const jn_bits *bits = jn_sim_branch_bits(sim);
  int missing = 0;
  for (int i = 0; i < BALLS; i++) {
    int expected = 0;
    while (ball_bounce(i, expected + 1) < o.t_end)
      expected++;
    missing += seen.n[i] != expected;
    missing += JN_BITS_GET(bits, i) != expected % 2;
    /* the flight after the last bounce, from the closed form */
    double v = pow(E_BALL, expected) * sqrt(2 * G_BALL * ball_height(i)), dt;
    dt = o.t_end - (expected ? ball_bounce(i, expected) : 0.0);
    double x = expected ? v * dt - 0.5 * G_BALL * dt * dt : ball_height(i) - 0.5 * G_BALL * dt * dt;
    missing += !(fabs(y1[i] - x) < 1e-8);
  }
  print_message("wide rules: %d resets, worst bounce time error %.3g s, %d misfits\n", ud.resets,
                seen.worst, missing + seen.bad);
  assert_int_equal(missing + seen.bad, 0);
  assert_true(seen.worst < 1e-9);
  assert_true(ud.resets > BALLS);
  /* again into a jn_traj: every row's bits hold each ball's bounces so far mod 2 (the closed
   * form's, on the grid; an event row is its event's after), every event's from and to the
   * previous event's to and that with the ball's bit toggled */
  jn_traj *tr = NULL;
  assert_int_equal(jn_traj_create(ctx, 2 * BALLS, &tr), JN_OK);
  jn_traj_attach(tr, sim);
  assert_int_equal(jn_sim_run(sim, y0, y1, NULL), JN_OK);
  jn_bits last = 0;
  long e = 0, bad = 0;
  for (long r = 0; r < jn_traj_len(tr); r++) {
    double t = jn_traj_t(tr, r);
    jn_bits row = jn_traj_branch_bits(tr, r)[0], want = 0;
    if (jn_traj_kind(tr, r) == JN_OUT_EVENT) {
      const jn_bits *from, *to;
      int guard;
      jn_traj_event(tr, e, NULL, &guard, NULL, NULL, NULL);
      jn_traj_event_bits(tr, e++, &from, &to);
      bad += from[0] != last || to[0] != (last ^ ((jn_bits)1 << guard)) || row != to[0];
      last = to[0];
      continue;
    }
    for (int i = 0; i < BALLS; i++) {
      int bounces = 0;
      while (ball_bounce(i, bounces + 1) < t)
        bounces++;
      want |= (jn_bits)(bounces % 2) << i;
    }
    bad += row != want;
  }
  const jn_bits *none_from = &last;
  jn_traj_event_bits(tr, e, &none_from, NULL);
  print_message("wide rules into a jn_traj: %ld rows, %ld events, %ld misfits\n", jn_traj_len(tr),
                e, bad);
  assert_int_equal(bad, 0);
  assert_int_equal(e, jn_traj_n_events(tr));
  assert_true(e > BALLS && none_from == NULL && jn_traj_branch_bits(tr, -1) == NULL);
  jn_traj_free(tr);
  jn_sim_free(sim);
  jn_system_free(sys);
  jn_ctx_free(ctx);
}

static jn_integrator int_bdf = JN_INT_CVODE_BDF_KLU, int_erk = JN_INT_ARKODE_ERK,
                     int_dop = JN_INT_DOP853, int_auto = JN_INT_AUTO;
static int wide_reset_on = 0;

JN_TEST_MAIN(cmocka_unit_test(test_closed_form_switch_times),
             cmocka_unit_test_prestate(test_simultaneous_guards, &int_bdf),
             cmocka_unit_test_prestate(test_simultaneous_guards, &int_erk),
             cmocka_unit_test_prestate(test_simultaneous_guards, &int_dop),
             cmocka_unit_test_prestate(test_simultaneous_guards, &int_auto),
             cmocka_unit_test_prestate(test_energy_balance, &int_bdf),
             cmocka_unit_test_prestate(test_energy_balance, &int_dop),
             cmocka_unit_test_prestate(test_energy_balance, &int_auto),
             cmocka_unit_test_prestate(test_no_double_events, &int_bdf),
             cmocka_unit_test_prestate(test_no_double_events, &int_dop),
             cmocka_unit_test_prestate(test_chattering_stops, &int_bdf),
             cmocka_unit_test_prestate(test_chattering_stops, &int_dop),
             cmocka_unit_test_prestate(test_chattering_stops, &int_auto),
             cmocka_unit_test(test_start_rule), cmocka_unit_test(test_auto_hands_over),
             cmocka_unit_test_prestate(test_wide_rules, &wide_reset_on))
