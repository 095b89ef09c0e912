/* What happens at a guard crossing: which guards count in a branch, the next branch and the
 * reset, and the chattering (Zeno) watch. This is switching/'s interface inside the library
 * (core/sim.c drives it); switching/ sees a system only through the public jounce/system.h,
 * never core's private layout, so the two folders depend on each other in one direction. */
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

/* The chattering watch: more than `limit` events within `window` seconds is chattering. */
typedef struct {
  int limit;
  double window;
  double *times; /* ring of the last limit + 1 event times */
  int count, head;
} jn_zeno;

int jn_zeno_init(jn_ctx *ctx, jn_zeno *z, int limit, double window);
void jn_zeno_reset(jn_zeno *z);
void jn_zeno_free(jn_ctx *ctx, jn_zeno *z);
/* Records an event at t; returns 1 when the last limit + 1 events fit inside the window. */
int jn_zeno_push(jn_zeno *z, double t);

#endif
