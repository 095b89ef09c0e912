/* Guard crossings that a step's end points do not show: a guard that leaves its side of zero
 * and comes back within one step. (1) A harmonic oscillator x'' = -x from x = 0, x' = 1 with
 * the guard x - a, a = 0.99: x passes a at asin(a) and comes back at pi - asin(a), 0.28 s
 * apart, inside one explicit step at these tolerances (without the excursion search DOP853
 * sees none of the six crossings at rtol 1e-4); the switch times are known in
 * closed form. (2) The benchmark's chain with a piecewise damper at every mass (family b, 10
 * and 31 masses, the latter with wide branches): neighbouring masses turn within one long
 * step. The events per guard must equal those of BDF + KLU at rtol 1e-12 (whose steps are
 * two orders shorter than the guards' excursions). Every integrator that locates roots, at
 * rtol 1e-4 and 1e-6 (1e-6 only on the wide chain, below; and 1e-8 for the oscillator), and the
 * explicit ones with both restart policies (a step kept across a switch can span a whole
 * excursion). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "bench/bench.h"
#include "jounce/jounce.h"

static const double LEVEL = 0.99, PI = 3.14159265358979323846;

static int osc_flow(double t, const double *y, double *yd, int b, void *ud) {
  (void)t, (void)b, (void)ud;
  yd[0] = y[1];
  yd[1] = -y[0];
  return 0;
}
static int osc_jac(double t, const double *y, double *v, int b, void *ud) {
  (void)t, (void)y, (void)b, (void)ud;
  v[0] = 0.0, v[1] = -1.0, v[2] = 1.0, v[3] = 0.0; /* columns: d/dx, d/dv */
  return 0;
}
static int osc_guard(double t, const double *y, double *g, int b, void *ud) {
  (void)t, (void)b, (void)ud;
  g[0] = y[0] - LEVEL;
  return 0;
}

typedef struct {
  int n;
  double t[64];
  int guard[64];
} event_log;

static int log_event(const jn_event *ev, void *ud) {
  event_log *lg = ud;
  for (int i = 0; i < ev->n_fired && lg->n < 64; i++)
    lg->t[lg->n] = ev->t, lg->guard[lg->n++] = ev->guard[i];
  return 0;
}

static const jn_integrator locating[] = {
    JN_INT_AUTO,        JN_INT_DOP853,      JN_INT_ARKODE_ERK,    JN_INT_ARKODE_ERK8,
    JN_INT_ARKODE_DIRK, JN_INT_CVODE_ADAMS, JN_INT_CVODE_BDF_KLU, JN_INT_CVODE_BDF_DENSE};
#define N_LOCATING ((int)(sizeof locating / sizeof *locating))

static void test_oscillator_excursion(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_system *sys = NULL;
  const char *names[2] = {"x", "x_dot"};
  int colptr[3] = {0, 2, 4}, rowind[4] = {0, 1, 0, 1};
  jn_system_desc d = {0};
  d.n = 2, d.names = names, d.n_branches = 2, d.n_guards = 1, d.sign_branches = 1;
  d.nnz = 4, d.colptr = colptr, d.rowind = rowind, d.min_period = 2 * PI;
  d.flow = osc_flow, d.jac = osc_jac, d.guards = osc_guard;
  assert_int_equal(jn_system_create(ctx, &d, &sys), JN_OK);
  /* three periods: up through the level at asin(a) + 2 pi k, back at pi - asin(a) + 2 pi k */
  double t_in = asin(LEVEL), exact[6];
  for (int k = 0; k < 3; k++)
    exact[2 * k] = t_in + 2 * PI * k, exact[2 * k + 1] = PI - t_in + 2 * PI * k;
  /* the guard's rate at the level, sqrt(1 - a^2): a state error e moves a switch by e / rate */
  double rate = sqrt(1 - LEVEL * LEVEL);
  const double rtols[3] = {1e-4, 1e-6, 1e-8};
  const jn_restart policies[2] = {JN_RESTART_REINIT, JN_RESTART_KEEP_STEP};
  for (int i = 0; i < N_LOCATING; i++)
    for (int r = 0; r < 3; r++)
      for (int p = 0; p < 2; p++) {
        jn_sim_opts o;
        jn_sim_opts_default(&o);
        o.integrator = locating[i], o.rtol = rtols[r], o.atol = 1e-3 * rtols[r];
        o.restart = policies[p], o.t_end = 6 * PI, o.dt_out = 0.0, o.initial_branch = 0;
        jn_sim *sim = NULL;
        event_log lg = {0};
        assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_OK);
        jn_sim_set_event_handler(sim, log_event, &lg);
        double y0[2] = {0.0, 1.0};
        assert_int_equal(jn_sim_run(sim, y0, NULL, NULL), JN_OK);
        double worst = 0.0;
        for (int k = 0; k < lg.n && k < 6; k++)
          worst = fmax(worst, fabs(lg.t[k] - exact[k]));
        print_message("%-16s rtol %g %-9s: %d events, worst |t - t_exact| %.2e s\n",
                      jn_integrator_name(locating[i]), rtols[r], jn_restart_name(policies[p]), lg.n,
                      worst);
        assert_int_equal(lg.n, 6);
        /* each event is its crossing: within a sixth of the 0.28 s between the two; and the
         * native DOP853, which re-steps to a switch at full order, within a modest multiple of
         * rtol (ARKODE's SDIRK loses amplitude at 1e-3 of it per period at rtol 1e-6, and
         * locates on a degree-5 interpolant, as does Fehlberg 8(7)) */
        assert_true(worst < 0.05);
        if (locating[i] == JN_INT_DOP853 || locating[i] == JN_INT_AUTO)
          assert_true(worst < 100 * rtols[r] / rate);
        jn_sim_free(sim);
      }
  jn_system_free(sys);
  jn_ctx_free(ctx);
}

/* The events per guard of one run of the chain. */
static int count_event(const jn_event *ev, void *ud) {
  long *per_guard = ud;
  for (int i = 0; i < ev->n_fired; i++)
    per_guard[ev->guard[i]]++;
  return 0;
}

static void chain_counts(jn_ctx *ctx, const bench_case *c, jn_integrator integ, double rtol,
                         jn_restart policy, long *per_guard) {
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.integrator = integ, o.rtol = rtol, o.atol = c->atol_scale * rtol, o.restart = policy;
  o.t_end = c->t_end, o.dt_out = 0.0, o.zeno_events = 2 * c->n_guards;
  jn_sim *sim = NULL;
  memset(per_guard, 0, (size_t)c->n_guards * sizeof *per_guard);
  assert_int_equal(jn_sim_create(ctx, c->sys, &o, &sim), JN_OK);
  jn_sim_set_event_handler(sim, count_event, per_guard);
  int status = jn_sim_run(sim, c->y0, NULL, NULL);
  if (status != JN_OK) print_message("%s: %s\n", jn_integrator_name(integ), jn_ctx_errmsg(ctx));
  assert_int_equal(status, JN_OK);
  jn_sim_free(sim);
}

static void test_chain_every_mass(void **state) {
  const char *name = *(const char *const *)*state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  bench_case c;
  assert_int_equal(bench_case_open(ctx, name, &c), JN_OK);
  long *ref = calloc((size_t)c.n_guards, sizeof *ref),
       *got = calloc((size_t)c.n_guards, sizeof *got);
  assert_non_null(ref);
  assert_non_null(got);
  chain_counts(ctx, &c, JN_INT_CVODE_BDF_KLU, 1e-12, JN_RESTART_AUTO, ref);
  long total = 0;
  for (int j = 0; j < c.n_guards; j++)
    total += ref[j];
  /* rtol 1e-4 only on the narrow chain: on chain-b-31 BDF's solution at 1e-4 itself never
   * brings one shallow excursion of guard 15 (near t = 0.414 s) to zero (its V peaks at
   * -2.7e-4 m/s where the reference reaches +4.0e-4), which no root-finding can see */
  const double rtols[2] = {1e-6, 1e-4};
  int n_rtols = c.n_guards > 10 ? 1 : 2;
  for (int i = 0; i < N_LOCATING; i++) {
    /* the dense LU is slow on the wide chain and adds nothing there */
    if (locating[i] == JN_INT_CVODE_BDF_DENSE && c.n_guards > 10) continue;
    int explicit = locating[i] == JN_INT_DOP853 || locating[i] == JN_INT_ARKODE_ERK ||
                   locating[i] == JN_INT_ARKODE_ERK8 || locating[i] == JN_INT_AUTO;
    for (int r = 0; r < n_rtols; r++)
      for (int p = 0; p < (explicit ? 2 : 1); p++) {
        jn_restart policy = p ? JN_RESTART_KEEP_STEP : JN_RESTART_REINIT;
        chain_counts(ctx, &c, locating[i], rtols[r], policy, got);
        long n = 0, off = 0;
        for (int j = 0; j < c.n_guards; j++)
          n += got[j], off += labs(got[j] - ref[j]);
        print_message("%s %-16s rtol %g %-9s: %ld events (reference %ld), %ld off per guard\n",
                      name, jn_integrator_name(locating[i]), rtols[r], jn_restart_name(policy), n,
                      total, off);
        assert_int_equal(off, 0);
      }
  }
  free(ref);
  free(got);
  bench_case_close(&c);
  jn_ctx_free(ctx);
}

int main(void) {
  static const char *chain10 = "chain-b-10", *chain31 = "chain-b-31";
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_oscillator_excursion),
      cmocka_unit_test_prestate(test_chain_every_mass, (void *)&chain10),
      cmocka_unit_test_prestate(test_chain_every_mass, (void *)&chain31),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
