/* Bump and rebound stops (models/law_stop.c): each check stands on something outside jounce's
 * own output. The force in every state against the law written out here, k U + sign(e)
 * sum stop_k |e|^p; the potential's derivative against that force by central differences,
 * across both gaps; the flow's Jacobian against central differences of the flow on both
 * sides of each stop; and, with no damper, conservation of energy along a run that enters
 * both stops many times. */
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

static const double MB = 300.0, MW = 40.0, KS = 20000.0, KT = 180000.0;
static const double G0 = 0.02, G1 = 0.03, SK1 = 1e5, SK2 = 4e6, SK3 = 1e9;

static jn_law stop_law(void) {
  jn_law l = {0};
  l.k[1] = KS;
  l.k[3] = 1e6;
  l.damper = JN_DAMPER_NONE;
  l.gap[0] = G0;
  l.gap[1] = G1;
  l.stop_k[1] = SK1;
  l.stop_k[2] = SK2; /* an even power: the stop still pushes back on both sides */
  l.stop_k[3] = SK3;
  return l;
}

/* The element force by hand. */
static double force(double U) {
  double F = KS * U + 1e6 * U * U * U;
  double ec = -(U + G0), er = U - G1; /* the excess, > 0 in the stop */
  if (ec > 0) F -= SK1 * ec + SK2 * ec * ec + SK3 * ec * ec * ec;
  if (er > 0) F += SK1 * er + SK2 * er * er + SK3 * er * er * er;
  return F;
}

/* The quarter car: body x1 on the suspension with stops over wheel x2 on a linear tyre. */
static jn_mech *quarter(jn_ctx *ctx) {
  jn_mech *m = NULL;
  jn_law susp = stop_law(), tyre = {0};
  tyre.k[1] = KT;
  int cs[2] = {0, 1}, ct[1] = {1};
  double bs[2] = {1.0, -1.0}, bt[1] = {1.0};
  assert_int_equal(jn_mech_create(ctx, 2, &m), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 0, "x1", MB), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 1, "x2", MW), JN_OK);
  assert_int_equal(jn_mech_add_element(m, "susp", 2, cs, bs, &susp), JN_OK);
  assert_int_equal(jn_mech_add_element(m, "tyre", 1, ct, bt, &tyre), JN_OK);
  return m;
}

/* The branch of deflection U: bit 0 in the compression stop, bit 1 in the rebound stop. */
static int branch_of(double U) { return (U <= -G0) | (U >= G1) << 1; }

static void test_guards_and_force(void **state) {
  jn_test_fix *fx = *state;
  jn_ctx *ctx = fx->ctx;
  jn_mech *m = fx->m = quarter(ctx);
  assert_int_equal(jn_mech_n_guards(m), 2);
  assert_int_equal(jn_mech_guard_kind(m, 0), JN_GUARD_STOP);
  assert_int_equal(jn_mech_guard_kind(m, 1), JN_GUARD_STOP);
  assert_string_equal(jn_mech_guard_label(m, 0), "in the compression stop");
  assert_string_equal(jn_mech_guard_label(m, 1), "in the rebound stop");
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_system(ctx, m, 0, &sys), JN_OK);
  assert_string_equal(jn_system_get_desc(sys)->guard_names[0], "susp");
  assert_string_equal(jn_system_get_desc(sys)->guard_names[1], "susp_stop_rebound");
  jn_system_free(sys);
  const double Us[] = {-0.07, -0.0201, -0.01, 0.0, 0.02, 0.0301, 0.09};
  for (size_t i = 0; i < sizeof Us / sizeof *Us; i++) {
    double U = Us[i], y[4] = {U, 0.0, 0.0, 0.0}, f[4];
    /* guard values: -U - gap0 and U - gap1 */
    assert_close(jn_mech_guard_value(m, 0, 0.0, y), -U - G0, 1e-15);
    assert_close(jn_mech_guard_value(m, 1, 0.0, y), U - G1, 1e-15);
    assert_int_equal(jn_mech_initial_branch(m, y), branch_of(U));
    jn_mech_flow(m, y, branch_of(U), f);
    double F = force(U);
    assert_close(f[2], -F / MB, 1e-9 * (1 + fabs(F)) / MB);
    assert_close(f[3], F / MW, 1e-9 * (1 + fabs(F)) / MW);
    /* the potential's derivative is the force, and the energy of a state at rest is it */
    double h = 1e-7;
    double yp[4] = {U + h, 0, 0, 0}, ym[4] = {U - h, 0, 0, 0};
    double dP = (jn_mech_energy(m, yp) - jn_mech_energy(m, ym)) / (2 * h);
    assert_close(dP, F, 1e-5 * (1 + fabs(F)));
  }
  /* the stops are continuous at their gaps: both branches give the same force there */
  double f0[4], f1[4], yc[4] = {-G0, 0, 0, 0}, yr[4] = {G1, 0, 0, 0};
  jn_mech_flow(m, yc, 0, f0);
  jn_mech_flow(m, yc, 1, f1);
  assert_close(f0[2], f1[2], 1e-12);
  jn_mech_flow(m, yr, 0, f0);
  jn_mech_flow(m, yr, 2, f1);
  assert_close(f0[2], f1[2], 1e-12);
}

/* The analytic Jacobian against central differences of the flow, on both sides of each stop. */
static void test_jacobian(void **state) {
  jn_test_fix *fx = *state;
  jn_ctx *ctx = fx->ctx;
  jn_mech *m = fx->m = quarter(ctx);
  fx->run = jn_test_run_mech(ctx, m, 0, NULL, 0);
  const jn_system_desc *d = jn_system_get_desc(fx->run.sys);
  const double Us[] = {-0.05, -0.0199, -0.0201, 0.0, 0.0299, 0.0301, 0.06};
  for (size_t i = 0; i < sizeof Us / sizeof *Us; i++) {
    double y[4] = {Us[i] + 0.004, 0.004, 0.3, -0.5};
    jn_test_jacobian_fd(d, y, branch_of(Us[i]), 1e-7, 1e-6);
  }
}

/* The range of the suspension's deflection U = x1 - x2 over a run, u[0] .. u[1]. */
static void u_range(const double *y, void *user_data) {
  double *u = user_data;
  u[0] = fmin(u[0], y[0] - y[1]);
  u[1] = fmax(u[1], y[0] - y[1]);
}

/* No damper: the energy is conserved through every entry into and exit from both stops. */
static void test_energy(void **state) {
  jn_test_fix *fx = *state;
  jn_ctx *ctx = fx->ctx;
  jn_mech *m = fx->m = quarter(ctx);
  double y0[4] = {0.07, 0.0, 0.0, 0.0}, U[2] = {0, 0}; /* min, max */
  jn_energy_result r = jn_test_energy_run(ctx, m, y0,
                                          (jn_energy_opts){.t_end = 3.0,
                                                           .dt_out = 0.002,
                                                           .rtol = 1e-12,
                                                           .atol = 1e-14,
                                                           .visit = u_range,
                                                           .user_data = U});
  long events = r.events;
  double E0 = r.E0, worst = r.worst, Umin = U[0], Umax = U[1];
  /* the stops carry most of the energy at this amplitude */
  assert_true(jn_mech_energy(m, y0) > 3 * 0.5 * KS * 0.07 * 0.07);
  print_message("stops: %ld switches, U in [%.4f, %.4f], energy off by %.2e J of %.3g J\n", events,
                Umin, Umax, worst, E0);
  assert_true(events >= 8);
  assert_true(Umin < -G0 && Umax > G1);
  assert_true(worst < 1e-8 * E0);
}

/* Stops are refused where they do not fit: a gap without a spring, a negative gap, a stop on a
 * unilateral contact. */
static void test_refused(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_law l = stop_law();
  memset(l.stop_k, 0, sizeof l.stop_k);
  assert_int_equal(jn_test_one_mass_status(ctx, &l), JN_ERR_INPUT);
  l = stop_law();
  l.gap[1] = -0.01;
  assert_int_equal(jn_test_one_mass_status(ctx, &l), JN_ERR_INPUT);
  l = stop_law();
  l.contact = 1;
  l.preload = 10;
  assert_int_equal(jn_test_one_mass_status(ctx, &l), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "not supported yet"));
}

JN_TEST_MAIN(JN_TEST(test_guards_and_force), JN_TEST(test_jacobian), JN_TEST(test_energy),
             JN_TEST(test_refused))
