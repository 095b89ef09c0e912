/* What happens at a guard crossing: which guards count in a branch, the next branch and the
 * reset, the band of guard values the tolerances cannot resolve (a crossing inside it is not a
 * switch), and the chattering (Zeno) watch, for every integrator alike. This is switching/'s
 * interface inside the library (core/sim.c drives it); switching/ sees a system only through
 * the public jounce/system.h, never core's private layout, so the two folders depend on each
 * other in one direction. */
#ifndef JOUNCE_SWITCHING_H
#define JOUNCE_SWITCHING_H

#include "jounce/system.h"

/* The crossing directions that count in `branch`, in CVODE's convention (+1, -1, 0). */
int jn_switching_directions(jn_ctx *ctx, const jn_system *sys, int branch, int *dir);

/* Guards fired at (t, y) (roots[j] = +1 rising, -1 falling, 0 not): asks the transition rule
 * for the next branch and, when it changes, applies the reset to y. Fills the fired guards
 * (indices and directions, *n_fired of them). *next == branch means nothing happens. */
int jn_switching_apply(jn_ctx *ctx, const jn_system *sys, double t, double *y, int branch,
                       const int *roots, int *next, int *fired_guard, int *fired_dir, int *n_fired);

/* The guard band. The integrator resolves each state to about atol, so guard j is resolved to
 *     tau_j = atol * sum_i |dg_j/dy_i|
 * (the gradient by forward differences at (t, y), in `branch`; -1 for wide systems). A guard
 * that stays inside (-tau_j, tau_j) -- one that is identically zero by symmetry, or a motion
 * decayed below atol -- does not switch: the level a crossing must pass is moved tau_j beyond
 * zero, on the side the next crossing goes to (jn_switching_band_shift). scratch holds
 * 2 n_guards doubles; y is perturbed in place and restored. */
int jn_switching_band(jn_ctx *ctx, const jn_system *sys, double t, double *y, int branch,
                      double atol, double *tau, double *scratch);
/* The shifts added to the guard values so that a crossing is located where g_j passes
 * -tau_j (falling), +tau_j (rising) or, for a guard that counts either way, the far side of
 * zero from g_j now (g the guard values at the (re)start; 0 there: no shift). */
void jn_switching_band_shift(int n_guards, const double *tau, const int *dir, const double *g,
                             double *shift);

/* The chattering watch. More than `limit` events within `window` seconds trigger it; the run
 * stops only when those events are not a resolved motion:
 *  - accumulating: the spacings shrink geometrically toward a finite time (a Zeno point): the
 *    newer half of the spacings sums to less than half of the older half, or
 *  - unresolved: the integrator took at most two steps per switch on average (each segment
 *    is a restart and the step that crosses back: chattering on the switching surface).
 * A steady fast oscillation, with the motion between switches resolved by several steps, is
 * neither and runs on. */
typedef enum { JN_ZENO_NONE = 0, JN_ZENO_ACCUMULATING, JN_ZENO_UNRESOLVED } jn_zeno_verdict;

typedef struct {
  int limit;
  double window;
  double *times; /* ring of the last limit + 1 event times */
  long *steps;   /* and the integrator steps of the segment each of them ended */
  int count, head;
  double t_limit; /* JN_ZENO_ACCUMULATING: where the spacings' geometric series ends */
} jn_zeno;

int jn_zeno_init(jn_ctx *ctx, jn_zeno *z, int limit, double window);
void jn_zeno_reset(jn_zeno *z);
void jn_zeno_free(jn_ctx *ctx, jn_zeno *z);
/* Records an event at t that ended a segment of `steps` integrator steps. */
jn_zeno_verdict jn_zeno_push(jn_zeno *z, double t, long steps);

#endif
