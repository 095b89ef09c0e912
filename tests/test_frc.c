/* Forced response checked against what does not come from the shooting: the linear quarter
 * car's curve against its closed-form transmissibility (written out here from the two
 * equations of motion), a harmonic force on a one-mass network against x = F / (k - m w^2 +
 * i c w), the variational monodromy (and its Floquet multipliers) against a central-difference
 * monodromy of plain period maps on the piecewise-cubic quarter car, the saltation matrix equal
 * to the identity at every damper switch there (the flow is continuous across V = 0), and a
 * forced impact oscillator (a reset v -> -e v at a wall) where the saltation matrix is not the
 * identity: with it the multipliers match the finite-difference ones, without it they do not;
 * a wide oscillator (31 guards, beyond an int branch) whose flow is continuous at every guard
 * (multipliers against the finite-difference monodromy, the saltation the identity)
 * and its twin with a step at every guard, where the saltation matrix is not the identity:
 * with it the multipliers match the finite-difference ones, with the identity they do not;
 * and the continuation's budget (points, no progress) stops a curve with the points kept. */
#include <complex.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "testutil.h"

#define PI 3.14159265358979323846

static jn_model *load(jn_ctx *ctx, const char *name) {
  jn_model *model = NULL;
  int st = jn_model_load(ctx, name, NULL, 0, 0, &model);
  if (st) print_error("%s\n", jn_ctx_errmsg(ctx));
  assert_int_equal(st, JN_OK);
  return model;
}

/* |X1 / R| of the quarter car: M x1'' = -k (x1 - x2) - c (x1' - x2'), m x2'' = k (x1 - x2)
 * + c (x1' - x2') - kt (x2 - r). */
static double quarter_car_transmissibility(double M, double m, double k, double c, double kt,
                                           double f) {
  double w = 2 * PI * f;
  double complex s = k + I * w * c;
  double complex den = (-w * w * M + s) * (-w * w * m + s + kt) - s * s;
  return cabs(kt * s / den);
}

static void test_linear_quarter_car(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = load(ctx, "quarter-car-linear");
  const jn_mech *m = jn_model_mech(model);
  const double A = 0.01;
  jn_forcing f = {JN_FORCING_ROAD, A, 1.0, 0, 0.0};
  jn_frc_opts o;
  jn_frc_opts_default(&o);
  o.from = 0.5;
  o.to = 12.0; /* both resonances: body near 1.4 Hz, wheel near 8 Hz */
  jn_frc *c = NULL;
  assert_int_equal(jn_frc_create(ctx, m, &f, &o, &c), JN_OK);
  assert_string_equal(jn_frc_stop(c), "");
  int np = jn_frc_n_points(c);
  assert_true(np > 20);
  assert_close(jn_frc_frequency(c, np - 1), 12.0, 1e-12);
  double worst = 0.0, worst_wheel = 0.0;
  for (int i = 0; i < np; i++) {
    double fr = jn_frc_frequency(c, i);
    double H = quarter_car_transmissibility(592.25, 108.5, 55000, 2000, 258000, fr);
    worst = fmax(worst, fabs(jn_frc_amplitude(c, i) / (2 * A * H) - 1));
    assert_int_equal(jn_frc_stable(c, i), 1);
    /* the wheel: X2 = X1 (-w^2 M + s) / s */
    double w = 2 * PI * fr;
    double complex s = 55000 + I * w * 2000;
    double H2 = H * cabs((-w * w * 592.25 + s) / s);
    worst_wheel = fmax(worst_wheel, fabs(jn_frc_peak_to_peak(c, i)[1] / (2 * A * H2) - 1));
  }
  print_message("linear quarter car: %d points, worst relative error body %.2e wheel %.2e\n", np,
                worst, worst_wheel);
  assert_true(worst < 1e-8);
  assert_true(worst_wheel < 1e-8);
  assert_int_equal(jn_frc_n_bifurcations(c), 0);
  jn_frc_free(c);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

static const char one_mass[] = "[model]\ntype = network\n[mass.a]\nmass = 2\n[element.s]\n"
                               "between = a ground\nk1 = 800\ndamper = linear\nc = 6\n";

/* The one-mass network under 3 sin(2 pi f t) N, continued over 1-6 Hz; and its closed-form
 * amplitude |X| = 3 / |k - m w^2 + i c w|. */
static const jn_mech *one_mass_case(jn_ctx *ctx, jn_model **model, jn_forcing *f, jn_frc_opts *o) {
  assert_int_equal(jn_model_load_text(ctx, one_mass, "one_mass", NULL, 0, 0, model), JN_OK);
  *f = (jn_forcing){JN_FORCING_MASS, 3.0, 1.0, 0, 0.0};
  jn_frc_opts_default(o);
  o->from = 1.0;
  o->to = 6.0;
  return jn_model_mech(*model);
}

static double one_mass_x(double freq) {
  double w = 2 * PI * freq;
  return 3.0 / cabs(800 - 2 * w * w + I * 6 * w);
}

/* The continuation's budget (issue 16): a curve stops at its point budget, or where it makes
 * no progress, with the points so far kept and right (the closed form of test_force_on_mass),
 * a message saying why, and the progress callback called at every point. */
static void count_progress(const jn_frc *c, void *user) {
  int *calls = user;
  calls[0]++;
  calls[1] = jn_frc_n_points(c);
}

static void check_budget(jn_ctx *ctx, const jn_mech *m, const jn_forcing *fp, jn_frc_opts o) {
  jn_forcing f = *fp;
  int calls[2] = {0, 0};
  o.progress = count_progress;
  o.progress_user = calls;
  o.max_points = 5;
  jn_frc *c = NULL;
  assert_int_equal(jn_frc_create(ctx, m, &f, &o, &c), JN_OK);
  assert_int_equal(jn_frc_n_points(c), 5);
  assert_non_null(strstr(jn_frc_stop(c), "the point budget (5) ran out"));
  assert_int_equal(calls[0], 5);
  assert_int_equal(calls[1], 5);
  for (int i = 0; i < 5; i++)
    assert_close(jn_frc_amplitude(c, i), 2 * one_mass_x(jn_frc_frequency(c, i)), 1e-8);
  jn_frc_free(c);
  /* steps of at most 1e-6 of the range: 100 of them cover less than 1e-3 of arclength */
  o.max_points = 3000;
  o.ds_max = 1e-6;
  o.ds_min = 1e-7;
  calls[0] = 0;
  assert_int_equal(jn_frc_create(ctx, m, &f, &o, &c), JN_OK);
  print_message("budget: %s\n", jn_frc_stop(c));
  assert_int_equal(jn_frc_n_points(c), JN_FRC_STALL_POINTS + 1);
  assert_int_equal(calls[0], JN_FRC_STALL_POINTS + 1);
  assert_non_null(strstr(jn_frc_stop(c), "no progress: the last 100 points"));
  double moved = jn_frc_frequency(c, JN_FRC_STALL_POINTS) - 1.0;
  assert_true(moved > 0 && moved <= JN_FRC_STALL_POINTS * 1e-6 * 5.0 * (1 + 1e-9));
  jn_frc_free(c);
  o.ds_min = 2e-6; /* above ds_max */
  assert_int_equal(jn_frc_create(ctx, m, &f, &o, &c), JN_ERR_INPUT);
  assert_null(c);
}

static void test_force_on_mass(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  jn_forcing f;
  jn_frc_opts o;
  const jn_mech *m = one_mass_case(ctx, &model, &f, &o);
  jn_frc *c = NULL;
  assert_int_equal(jn_frc_create(ctx, m, &f, &o, &c), JN_OK);
  double worst = 0.0;
  for (int i = 0; i < jn_frc_n_points(c); i++)
    worst =
        fmax(worst, fabs(jn_frc_amplitude(c, i) / (2 * one_mass_x(jn_frc_frequency(c, i))) - 1));
  print_message("one mass under a force: worst relative error %.2e\n", worst);
  assert_true(worst < 1e-8);
  /* the same force through the mechanical form, simulated: x(t) from rest tends to
   * Im(X e^{iwt}); after 40 s the transient (decay 1.5 / s) is below 1e-20 of it */
  jn_mech *mf = NULL;
  assert_int_equal(jn_mech_clone(ctx, m, &mf), JN_OK);
  assert_int_equal(jn_mech_add_force(mf, 0, 3.0, 2.5, 0.0), JN_OK);
  assert_int_equal(jn_mech_n_forces(mf), 1);
  assert_int_equal(jn_mech_add_force(mf, 5, 1.0, 1.0, 0.0), JN_ERR_INPUT);
  assert_int_equal(jn_mech_add_force(mf, 0, 1.0, -1.0, 0.0), JN_ERR_INPUT);
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_system(ctx, mf, 0, &sys), JN_OK);
  assert_int_equal(jn_system_get_desc(sys)->passive, 0);
  jn_sim_opts so;
  jn_sim_opts_default(&so);
  so.t_end = 40.0;
  jn_sim *sim = NULL;
  assert_int_equal(jn_sim_create(ctx, sys, &so, &sim), JN_OK);
  double y0[2] = {0, 0}, y1[2];
  assert_int_equal(jn_sim_run(sim, y0, y1, NULL), JN_OK);
  double w = 2 * PI * 2.5;
  double complex X = 3.0 / (800 - 2 * w * w + I * 6 * w);
  assert_close(y1[0], cimag(X * cexp(I * w * 40.0)), 1e-9 * cabs(X));
  jn_sim_free(sim);
  jn_system_free(sys);
  jn_mech_free(mf);
  jn_frc_free(c);
  check_budget(ctx, m, &f, o);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

/* A central-difference monodromy of plain period maps at tight tolerances. */
static void fd_monodromy(jn_ctx *ctx, const jn_system *sys, double T, const double *y0, int n,
                         const double *scale, double *Phi) {
  jn_shoot_opts o;
  jn_shoot_opts_default(&o);
  o.rtol = 1e-12;
  o.atol = 1e-15;
  double yp[16], ym[16], a[16], b[16];
  for (int j = 0; j < n; j++) {
    double h = 1e-5 * scale[j];
    memcpy(yp, y0, (size_t)n * sizeof *yp);
    memcpy(ym, y0, (size_t)n * sizeof *ym);
    yp[j] += h;
    ym[j] -= h;
    assert_int_equal(jn_period_map(ctx, sys, 0.0, T, yp, &o, a, NULL), JN_OK);
    assert_int_equal(jn_period_map(ctx, sys, 0.0, T, ym, &o, b, NULL), JN_OK);
    for (int i = 0; i < n; i++)
      Phi[j * n + i] = (a[i] - b[i]) / (2 * h);
  }
}

/* The largest |difference| of the multipliers, both sorted by decreasing modulus (pairs of one
 * modulus compared by their real parts' order through the same sort). */
static double multiplier_gap(jn_ctx *ctx, int n, const double *P, const double *Q) {
  double ar[16], ai[16], br[16], bi[16], gap = 0.0;
  assert_int_equal(jn_floquet_multipliers(ctx, n, P, ar, ai), JN_OK);
  assert_int_equal(jn_floquet_multipliers(ctx, n, Q, br, bi), JN_OK);
  for (int i = 0; i < n; i++) {
    double best = INFINITY; /* nearest partner: the order within a conjugate pair may differ */
    for (int k = 0; k < n; k++)
      best = fmin(best, hypot(ar[i] - br[k], ai[i] - bi[k]));
    gap = fmax(gap, best);
  }
  return gap;
}

static void test_floquet_vs_fd_and_saltation_identity(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = load(ctx, "quarter-car-pwc");
  jn_mech *m = NULL;
  jn_road *road = NULL;
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_clone(ctx, jn_model_mech(model), &m), JN_OK);
  assert_int_equal(jn_road_create(ctx, &road), JN_OK);
  const double fr = 1.6, T = 1.0 / fr;
  assert_int_equal(jn_road_add(road, "sine:amplitude=0.02,frequency=1.6"), JN_OK);
  jn_mech_set_road(m, road);
  assert_int_equal(jn_mech_system(ctx, m, 0, &sys), JN_OK);
  jn_shoot_opts o;
  jn_shoot_opts_default(&o);
  double y[4] = {0, 0, 0, 0};
  assert_int_equal(jn_period_map(ctx, sys, 0.0, 30 * T, y, &o, y, NULL), JN_OK);
  jn_orbit *orb = NULL;
  int st = jn_orbit_shoot(ctx, sys, 0.0, T, y, &o, &orb);
  if (st) print_error("%s\n", jn_ctx_errmsg(ctx));
  assert_int_equal(st, JN_OK);
  const double *y0 = jn_orbit_y0(orb), *P = jn_orbit_monodromy(orb);
  double scale[4] = {0.02, 0.02, 0.02 * 2 * PI * fr, 0.02 * 2 * PI * fr}, Q[16], big = 0.0,
         diff = 0.0;
  fd_monodromy(ctx, sys, T, y0, 4, scale, Q);
  for (int k = 0; k < 16; k++) {
    big = fmax(big, fabs(Q[k]));
    diff = fmax(diff, fabs(P[k] - Q[k]));
  }
  double gap = multiplier_gap(ctx, 4, P, Q);
  print_message("pwc quarter car at %g Hz: %d switches, monodromy vs FD %.2e (of %.3g), "
                "multipliers %.2e, |mu|max %.6f\n",
                fr, jn_orbit_n_switches(orb), diff, big, gap, jn_orbit_floquet_max(orb));
  assert_true(diff < 1e-6 * big);
  assert_true(gap < 1e-6);
  assert_int_equal(jn_orbit_stable(orb), 1);
  /* the damper switches twice per period, and the flow is continuous across V = 0 */
  assert_true(jn_orbit_n_switches(orb) >= 2);
  for (int s = 0; s < jn_orbit_n_switches(orb); s++) {
    const double *S = jn_orbit_saltation(orb, s);
    for (int r = 0; r < 4; r++)
      for (int c = 0; c < 4; c++)
        assert_close(S[c * 4 + r], r == c ? 1.0 : 0.0, 1e-7);
  }
  /* the orbit is a fixed point of the period map */
  double yT[4];
  assert_int_equal(jn_period_map(ctx, sys, 0.0, T, y0, &o, yT, NULL), JN_OK);
  for (int i = 0; i < 4; i++)
    assert_close(yT[i], y0[i], 1e-10 * scale[i] * 10);
  jn_orbit_free(orb);
  jn_system_free(sys);
  jn_road_free(road);
  jn_mech_free(m);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

/* ---- a forced impact oscillator: x'' + 2 z x' + x = F sin(w t), a wall at x = d, v -> -e v */

typedef struct {
  double z, F, w, d, e;
} impact;

static int imp_flow(double t, const double *y, double *yd, int b, void *ud) {
  (void)b;
  const impact *p = ud;
  yd[0] = y[1];
  yd[1] = -2 * p->z * y[1] - y[0] + p->F * sin(p->w * t);
  return 0;
}
static int imp_jac(double t, const double *y, double *v, int b, void *ud) {
  (void)t, (void)y, (void)b;
  const impact *p = ud;
  v[0] = 0, v[1] = -1, v[2] = 1, v[3] = -2 * p->z; /* CSC of [[0, 1], [-1, -2z]] */
  return 0;
}
static int imp_guard(double t, const double *y, double *g, int b, void *ud) {
  (void)t, (void)b;
  g[0] = y[0] - ((const impact *)ud)->d;
  return 0;
}
static int imp_transition(double t, const double *y, const int *fired, int b, int *next, void *ud) {
  (void)t, (void)y, (void)ud;
  *next = fired[0] > 0 ? 1 - b : b; /* two copies of one flow: every impact is a switch */
  return 0;
}
static int imp_reset(double t, double *y, int from, int to, void *ud) {
  (void)t, (void)from, (void)to;
  y[1] = -((const impact *)ud)->e * y[1];
  return 0;
}

/* A two-state oscillator (x, x_dot) on the dense 2 x 2 pattern from d (its laws filled in by
 * the caller), and in y its state after 60 forcing periods T from rest. */
static jn_system *oscillator(jn_ctx *ctx, jn_system_desc *d, double T, double *y) {
  static const char *const names[] = {"x", "x_dot"};
  static const int colptr[] = {0, 2, 4}, rowind[] = {0, 1, 0, 1};
  d->n = 2;
  d->names = names;
  d->nnz = 4;
  d->colptr = colptr;
  d->rowind = rowind;
  d->min_period = 2 * PI;
  jn_system *sys = NULL;
  assert_int_equal(jn_system_create(ctx, d, &sys), JN_OK);
  jn_shoot_opts o;
  jn_shoot_opts_default(&o);
  y[0] = y[1] = 0.0;
  assert_int_equal(jn_period_map(ctx, sys, 0.0, 60 * T, y, &o, y, NULL), JN_OK);
  return sys;
}

static void test_impact_saltation(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  impact p = {0.05, 1.0, 0.8, 1.0, 0.8};
  static const int dir[] = {JN_DIR_RISING};
  jn_system_desc d = {.n_branches = 2, .n_guards = 1, .guard_dir = dir, .user_data = &p};
  d.flow = imp_flow, d.jac = imp_jac, d.guards = imp_guard;
  d.transition = imp_transition, d.reset = imp_reset;
  double T = 2 * PI / p.w, y[2];
  jn_system *sys = oscillator(ctx, &d, T, y);
  jn_shoot_opts o;
  jn_shoot_opts_default(&o);
  jn_orbit *orb = NULL, *naive = NULL;
  int st = jn_orbit_shoot(ctx, sys, 0.0, T, y, &o, &orb);
  if (st) print_error("%s\n", jn_ctx_errmsg(ctx));
  assert_int_equal(st, JN_OK);
  assert_int_equal(jn_orbit_n_switches(orb), 1); /* one impact per period */
  double scale[2] = {1.0, 1.0}, Q[4];
  fd_monodromy(ctx, sys, T, jn_orbit_y0(orb), 2, scale, Q);
  double gap = multiplier_gap(ctx, 2, jn_orbit_monodromy(orb), Q);
  /* without the saltation (only the reset's Jacobian) the monodromy is wrong */
  o.saltation = 0;
  assert_int_equal(jn_orbit_shoot(ctx, sys, 0.0, T, jn_orbit_y0(orb), &o, &naive), JN_OK);
  double gap_naive = multiplier_gap(ctx, 2, jn_orbit_monodromy(naive), Q);
  const double *S = jn_orbit_saltation(orb, 0);
  double off = fabs(S[0] - 1) + fabs(S[1]) + fabs(S[2]) + fabs(S[3] + p.e);
  print_message("impact oscillator: multipliers vs FD %.2e with saltation, %.2e without; "
                "|S - R_y| = %.3g, |mu|max %.4f\n",
                gap, gap_naive, off, jn_orbit_floquet_max(orb));
  assert_true(gap < 1e-6);
  assert_true(gap_naive > 1e-2);
  assert_true(off > 0.1);
  jn_orbit_free(orb);
  jn_orbit_free(naive);
  jn_system_free(sys);
  jn_ctx_free(ctx);
}

/* ---- a wide oscillator: x'' + 0.1 x' + x = sin(0.8 t) - sum_j F_j(v), 31 guards v = v_j -----
 * kink: F_j = c_j (v - v_j) where v >= v_j, continuous across the guard (a damper's shape);
 * jump: F_j = 0.02 where v >= v_j, a step (friction-like), where the saltation matrix is not
 * the identity. */

#define WIDE_G 31

typedef struct {
  int jump;
} wide_osc;

static double wide_vj(int j) { return -0.3 + 0.6 * j / (WIDE_G - 1); }
static double wide_cj(int j) { return 0.01 + 0.001 * j; }

static int wide_flow(double t, const double *y, double *yd, const jn_bits *bits, void *ud) {
  const wide_osc *p = ud;
  double F = 0.0;
  for (int j = 0; j < WIDE_G; j++)
    if (JN_BITS_GET(bits, j)) F += p->jump ? 0.02 : wide_cj(j) * (y[1] - wide_vj(j));
  yd[0] = y[1];
  yd[1] = -0.1 * y[1] - y[0] + sin(0.8 * t) - F;
  return 0;
}
static int wide_jac(double t, const double *y, double *v, const jn_bits *bits, void *ud) {
  (void)t, (void)y;
  const wide_osc *p = ud;
  double c = 0.1;
  for (int j = 0; j < WIDE_G && !p->jump; j++)
    if (JN_BITS_GET(bits, j)) c += wide_cj(j);
  v[0] = 0, v[1] = -1, v[2] = 1, v[3] = -c;
  return 0;
}
static int wide_guards(double t, const double *y, double *g, int b, void *ud) {
  (void)t, (void)b, (void)ud;
  for (int j = 0; j < WIDE_G; j++)
    g[j] = y[1] - wide_vj(j);
  return 0;
}
static int wide_start(double t, const double *y, jn_bits *bits, void *ud) {
  double g[WIDE_G];
  wide_guards(t, y, g, -1, ud);
  bits[0] = 0;
  for (int j = 0; j < WIDE_G; j++)
    if (g[j] >= 0) bits[0] |= (jn_bits)1 << j;
  return 0;
}

static void test_wide_shooting(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  wide_osc p = {0};
  jn_system_desc d = {.n_guards = WIDE_G,
                      .sign_branches = 1,
                      .wide = 1,
                      .flow_bits = wide_flow,
                      .jac_bits = wide_jac,
                      .initial_bits = wide_start,
                      .guards = wide_guards,
                      .user_data = &p};
  double T = 2 * PI / 0.8, y[2];
  jn_system *sys = oscillator(ctx, &d, T, y);
  jn_shoot_opts o;
  jn_shoot_opts_default(&o);
  jn_orbit *orb = NULL;
  int st = jn_orbit_shoot(ctx, sys, 0.0, T, y, &o, &orb);
  if (st) print_error("%s\n", jn_ctx_errmsg(ctx));
  assert_int_equal(st, JN_OK);
  /* the orbit's |v| reaches past every v_j: each guard is crossed twice a period */
  assert_int_equal(jn_orbit_n_switches(orb), 2 * WIDE_G);
  double scale[2] = {1.0, 1.0}, Q[4], yT[2];
  fd_monodromy(ctx, sys, T, jn_orbit_y0(orb), 2, scale, Q);
  double gap = multiplier_gap(ctx, 2, jn_orbit_monodromy(orb), Q);
  assert_int_equal(jn_period_map(ctx, sys, 0.0, T, jn_orbit_y0(orb), &o, yT, NULL), JN_OK);
  print_message("wide oscillator, %d guards: %d switches, multipliers vs FD %.2e, |mu|max %.4f\n",
                WIDE_G, jn_orbit_n_switches(orb), gap, jn_orbit_floquet_max(orb));
  assert_true(gap < 1e-6);
  for (int i = 0; i < 2; i++)
    assert_close(yT[i], jn_orbit_y0(orb)[i], 1e-9);
  /* continuous across every guard: the saltation matrix is the identity */
  for (int s = 0; s < jn_orbit_n_switches(orb); s++) {
    const double *S = jn_orbit_saltation(orb, s);
    for (int k = 0; k < 4; k++)
      assert_close(S[k], k == 0 || k == 3 ? 1.0 : 0.0, 1e-7);
  }
  /* a step across every guard: the saltation matrix is not the identity, and with it (not
   * without) the multipliers are the finite-difference monodromy's */
  p.jump = 1;
  jn_orbit *step = NULL, *naive = NULL;
  assert_int_equal(jn_period_map(ctx, sys, 0.0, 60 * T, y, &o, y, NULL), JN_OK);
  st = jn_orbit_shoot(ctx, sys, 0.0, T, y, &o, &step);
  if (st) print_error("%s\n", jn_ctx_errmsg(ctx));
  assert_int_equal(st, JN_OK);
  fd_monodromy(ctx, sys, T, jn_orbit_y0(step), 2, scale, Q);
  double gap_step = multiplier_gap(ctx, 2, jn_orbit_monodromy(step), Q), off = 0.0;
  for (int s = 0; s < jn_orbit_n_switches(step); s++) {
    const double *S = jn_orbit_saltation(step, s);
    off = fmax(off, fabs(S[0] - 1) + fabs(S[1]) + fabs(S[2]) + fabs(S[3] - 1));
  }
  o.saltation = 0;
  assert_int_equal(jn_orbit_shoot(ctx, sys, 0.0, T, jn_orbit_y0(step), &o, &naive), JN_OK);
  double gap_naive = multiplier_gap(ctx, 2, jn_orbit_monodromy(naive), Q);
  print_message("the same with a step at every guard: %d switches, multipliers vs FD %.2e with "
                "the saltation, %.2e with the identity; |S - I| up to %.3g\n",
                jn_orbit_n_switches(step), gap_step, gap_naive, off);
  assert_int_equal(jn_orbit_n_switches(step), 2 * WIDE_G);
  assert_true(gap_step < 1e-6);
  assert_true(gap_naive > 1e-2);
  assert_true(off > 5e-3);
  jn_orbit_free(step);
  jn_orbit_free(naive);
  jn_orbit_free(orb);
  jn_system_free(sys);
  jn_ctx_free(ctx);
}

static void test_bad_inputs(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = load(ctx, "quarter-car-pwl");
  const jn_mech *m = jn_model_mech(model);
  jn_forcing f = {JN_FORCING_MASS, 1.0, 1.0, 7, 0.0};
  jn_frc_opts o;
  jn_frc_opts_default(&o);
  o.from = 1, o.to = 2;
  jn_frc *c = NULL;
  assert_int_equal(jn_frc_create(ctx, m, &f, &o, &c), JN_ERR_INPUT); /* no coordinate 7 */
  f.coord = 0;
  o.to = 1;
  assert_int_equal(jn_frc_create(ctx, m, &f, &o, &c), JN_ERR_INPUT); /* empty range */
  o.to = 2, o.coord = 4;
  assert_int_equal(jn_frc_create(ctx, m, &f, &o, &c), JN_ERR_INPUT); /* no state 4 */
  assert_null(c);
  assert_null(jn_frc_y0(NULL, 0));
  assert_true(isnan(jn_frc_amplitude(NULL, 0)));
  assert_string_equal(jn_bif_name(JN_BIF_PERIOD_DOUBLING), "period-doubling");
  jn_model_free(model);
  jn_ctx_free(ctx);
}

JN_TEST_MAIN(cmocka_unit_test(test_linear_quarter_car), cmocka_unit_test(test_force_on_mass),
             cmocka_unit_test(test_floquet_vs_fd_and_saltation_identity),
             cmocka_unit_test(test_impact_saltation), cmocka_unit_test(test_wide_shooting),
             cmocka_unit_test(test_bad_inputs))
