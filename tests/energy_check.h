/* The energy balance the element tests check along a run across switches: E(t) + D(t) = E(0),
 * E the model's energy (jn_mech_energy) and D the work its dampers dissipated, a state of the
 * system with JN_MECH_DISSIPATION (zero for a conservative run). The run and the largest
 * mismatch over its output are here; each test keeps its own bound and what it prints.
 * Include after cmocka.h. */
#ifndef JOUNCE_TESTS_ENERGY_CHECK_H
#define JOUNCE_TESTS_ENERGY_CHECK_H

#include <math.h>

#include "jounce/jounce.h"
#include "sim_run.h"

typedef struct {
  int dissipation;                                 /* JN_MECH_DISSIPATION: D is the last state */
  double t_end, dt_out, rtol, atol;                /* the run */
  void (*visit)(const double *y, void *user_data); /* each output state; NULL for none */
  void *user_data;
} jn_energy_opts;

typedef struct {
  double E0, worst; /* E(0) and the largest |E(t) + D(t) - E(0)| over the output */
  long events;      /* the switches the run went through */
} jn_energy_result;

/* Runs m from y0 (its 2 n coordinates, then D(0) = 0 with dissipation) with o's options. */
static inline jn_energy_result jn_test_energy_run(jn_ctx *ctx, const jn_mech *m, const double *y0,
                                                  jn_energy_opts o) {
  jn_sim_opts so;
  jn_sim_opts_default(&so);
  so.t_end = o.t_end, so.dt_out = o.dt_out, so.rtol = o.rtol, so.atol = o.atol;
  jn_test_run run = jn_test_run_mech(ctx, m, o.dissipation ? JN_MECH_DISSIPATION : 0u, &so, 1);
  int n = jn_system_get_desc(run.sys)->n;
  assert_int_equal(jn_sim_run(run.sim, y0, NULL, NULL), JN_OK);
  jn_energy_result r = {jn_mech_energy(m, y0), 0.0, jn_sim_get_stats(run.sim)->events};
  assert_true(jn_traj_len(run.tr) > 1); /* an empty output would check nothing */
  for (long i = 0; i < jn_traj_len(run.tr); i++) {
    const double *y = jn_traj_y(run.tr, i);
    double E = jn_mech_energy(m, y);
    r.worst = fmax(r.worst, fabs((o.dissipation ? E + y[n - 1] : E) - r.E0));
    if (o.visit) o.visit(y, o.user_data);
  }
  jn_test_run_free(&run);
  return r;
}

#endif
