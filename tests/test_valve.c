/* The multi-stage valve damper (models/law_valve.c), checked against what does not come from
 * jounce: the law's closed form written here stage by stage (a bleed slope, then blow-off
 * slopes beyond each knee, the force continuous), its continuity at every knee, the guards'
 * definitions (V = 0, V = -knee, V = +knee), the flow's Jacobian against central differences
 * in every stage, and the energy balance E(t) + dissipated(t) = E(0) through knee switches. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "energy_check.h"
#include "jacobian_fd.h"
#include "jounce/jounce.h"
#include "sim_run.h"
#include "testutil.h"

/* compression: 3 stages, knees 0.05 and 0.2 m/s; rebound: 2 stages, knee 0.1 m/s */
static const double C0 = 4000, KC1 = 0.05, SC2 = 1500, KC2 = 0.2, SC3 = 500;
static const double R0 = 9000, KR1 = 0.1, SR2 = 2500;
static const double KS = 2e5, MASS = 500.0; /* 3.2 Hz, damping ratio 0.2 in the bleed */

static jn_law valve(void) {
  jn_law l = {0};
  l.k[1] = KS;
  assert_int_equal(jn_damper_law_from_name("valve", &l.damper), JN_OK);
  l.c1[0] = C0, l.knee[0][0] = KC1, l.slope[0][0] = SC2, l.knee[0][1] = KC2, l.slope[0][1] = SC3;
  l.c1[1] = R0, l.knee[1][0] = KR1, l.slope[1][0] = SR2;
  return l;
}

/* The damper force by hand. */
static double damper(double V) {
  if (V >= 0) return V < KR1 ? R0 * V : R0 * KR1 + SR2 * (V - KR1);
  double a = -V;
  double F = a < KC1   ? C0 * a
             : a < KC2 ? C0 * KC1 + SC2 * (a - KC1)
                       : C0 * KC1 + SC2 * (KC2 - KC1) + SC3 * (a - KC2);
  return -F;
}

static void test_closed_form(void **state) {
  (void)state;
  jn_law l = valve();
  for (int i = -400; i <= 400; i++) {
    double V = 0.001 * i, U = 0.01;
    assert_close(jn_law_force_at(&l, U, V), KS * U + damper(V), 1e-9);
  }
  /* continuous at each knee: the two sides' limits agree */
  const double knees[] = {-KC2, -KC1, 0.0, KR1};
  for (size_t k = 0; k < sizeof knees / sizeof *knees; k++) {
    double v = knees[k], h = 1e-9;
    assert_close(jn_law_force_at(&l, 0, v - h), jn_law_force_at(&l, 0, v + h), 1e-4);
  }
}

/* One mass on the valve element: its guards, their values and the stage the start rule picks. */
static jn_mech *single(jn_ctx *ctx) {
  jn_law l = valve();
  return jn_test_one_mass(ctx, MASS, "valve", &l);
}

static void test_guards(void **state) {
  jn_test_fix *fx = *state;
  jn_ctx *ctx = fx->ctx;
  jn_mech *m = fx->m = single(ctx);
  assert_int_equal(jn_mech_n_guards(m), 4); /* V = 0, two compression knees, one rebound */
  assert_int_equal(jn_mech_guard_kind(m, 0), JN_GUARD_DAMPER);
  for (int j = 1; j < 4; j++)
    assert_int_equal(jn_mech_guard_kind(m, j), JN_GUARD_KNEE);
  fx->run = jn_test_run_mech(ctx, m, 0, NULL, 0);
  const jn_system_desc *d = jn_system_get_desc(fx->run.sys);
  assert_string_equal(d->guard_names[1], "valve_knee1_compression");
  assert_string_equal(d->guard_names[3], "valve_knee1_rebound");
  for (int i = -30; i <= 30; i++) {
    double V = 0.01 * i + 0.003, y[2] = {0.01, V}, f[2];
    assert_close(jn_mech_guard_value(m, 0, 0, y), V, 0);
    assert_close(jn_mech_guard_value(m, 1, 0, y), -V - KC1, 1e-15);
    assert_close(jn_mech_guard_value(m, 2, 0, y), -V - KC2, 1e-15);
    assert_close(jn_mech_guard_value(m, 3, 0, y), V - KR1, 1e-15);
    int b = jn_mech_initial_branch(m, y);
    jn_mech_flow(m, y, b, f);
    assert_close(f[1], -(KS * 0.01 + damper(V)) / MASS, 1e-9);
    /* the Jacobian in this stage against central differences */
    jn_test_jacobian_fd(d, y, b, 1e-7, 1e-5);
  }
}

/* E(t) + dissipated(t) = E(0) through the knee switches of a decaying oscillation. */
static void test_energy_balance(void **state) {
  jn_test_fix *fx = *state;
  jn_ctx *ctx = fx->ctx;
  jn_mech *m = fx->m = single(ctx);
  double y0[3] = {0.0, -0.6, 0.0};
  jn_energy_result r = jn_test_energy_run(
      ctx, m, y0,
      (jn_energy_opts){
          .dissipation = 1, .t_end = 2.0, .dt_out = 0.002, .rtol = 1e-12, .atol = 1e-14});
  long events = r.events;
  double E0 = r.E0, worst = r.worst;
  print_message("valve: %ld switches, energy balance off by %.2e J of %.3g J\n", events, worst, E0);
  assert_true(events >= 5); /* both compression knees on the way in and out, V = 0, ... */
  assert_true(worst < 1e-9 * E0);
}

static void test_refused(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_law l = valve();
  l.knee[0][1] = 0.01; /* below the first knee */
  assert_int_equal(jn_test_one_mass_status(ctx, &l), JN_ERR_INPUT);
  l = valve();
  l.slope[1][1] = 100; /* a third rebound stage without its knee */
  assert_int_equal(jn_test_one_mass_status(ctx, &l), JN_ERR_INPUT);
  l = valve();
  l.c3[0] = 1;
  assert_int_equal(jn_test_one_mass_status(ctx, &l), JN_ERR_INPUT);
}

JN_TEST_MAIN(JN_TEST(test_closed_form), JN_TEST(test_guards), JN_TEST(test_energy_balance),
             JN_TEST(test_refused))
