/* The native explicit integrator (core/erk.c): DOP853 on plain arrays with guard location on
 * its dense output. Private to the library; core/integrators.c drives it behind the same
 * interface as CVODE and ARKODE. */
#ifndef JOUNCE_CORE_ERK_H
#define JOUNCE_CORE_ERK_H

#include "jounce/ctx.h"

typedef struct jn_erk jn_erk;

/* The right-hand side and the guards; negative stops the integrator (the caller keeps the
 * message). The right-hand side returns a positive value where it cannot be evaluated at a
 * trial state (not finite): the step is rejected and tried shorter, and where even the
 * shortest step does not help the integrator stops with the caller's message. */
typedef int (*jn_erk_rhs_fn)(double t, const double *y, double *f, void *ud);
typedef int (*jn_erk_guard_fn)(double t, const double *y, double *g, void *ud);

/* What one step ended with, beyond core/sim_internal.h's STEP_* codes. */
enum { JN_ERK_STIFF = 3 };

typedef struct {
  long steps, rhs, guard_evals, rejected;
} jn_erk_stats;

int jn_erk_create(jn_ctx *ctx, int n, int n_guards, jn_erk_rhs_fn f, jn_erk_guard_fn g, void *ud,
                  double rtol, double atol, jn_erk **out);
void jn_erk_free(jn_erk *e);

/* (Re)starts at (t, y) with the crossing directions dirs (JN_DIR_*, n_guards values). h0 > 0
 * is the first step to try (the step kept across a switch); h0 <= 0 estimates it. */
int jn_erk_restart(jn_erk *e, double t, const double *y, double h0, const int *dirs);
/* One accepted step, never beyond t_stop. Returns STEP_OK, STEP_ROOT (the state is moved back
 * to the first guard crossing, located on the dense output), STEP_TSTOP (t_stop reached),
 * JN_ERK_STIFF (with detect_stiff set: the step size has been at the stability limit for 15
 * steps; the step is accepted) or a negative JN_ERR_* status. */
int jn_erk_step(jn_erk *e, double t_stop, int detect_stiff);
/* The state after the last step (or the located crossing), its time, the proposed next step. */
const double *jn_erk_y(const jn_erk *e);
double jn_erk_t(const jn_erk *e);
double jn_erk_h_next(const jn_erk *e);
/* No step longer than h_max (s); h_max <= 0 lifts the limit (the default). */
void jn_erk_set_max_step(jn_erk *e, double h_max);
/* Dense output of the last step at t (inside it), n values. */
int jn_erk_dense(jn_erk *e, double t, double *out);
/* The end of the interval the dense output covers. */
double jn_erk_dense_end(const jn_erk *e);
/* The guards that fired at the last STEP_ROOT: +1 rising, -1 falling, 0 not. */
const int *jn_erk_roots(const jn_erk *e);
/* Adds the counters since the last call into *st and clears them. */
void jn_erk_harvest(jn_erk *e, jn_erk_stats *st);

#endif
