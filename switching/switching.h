/* What happens at a guard crossing: which guards count in a branch, the next branch and the
 * reset, the band of guard values the tolerances cannot resolve (a crossing inside it is not a
 * switch), and the chattering (Zeno) watch, for every integrator alike. This is switching/'s
 * interface inside the library (core/sim.c drives it); switching/ sees a system only through
 * the public jounce/system.h, never core's private layout, so the two folders depend on each
 * other in one direction. */
#ifndef JOUNCE_SWITCHING_H
#define JOUNCE_SWITCHING_H

#include "jounce/system.h"

/* The sign rule, for a system with sign_branches and no transition rule of its own (and for
 * every wide system): bit j is set exactly where g_j >= 0, so with the bit set only a falling
 * crossing can come next and with it clear only a rising one; a crossing of guard j flips bit
 * j. jn_switching_sign_dirs writes the directions of the branch `bits`; jn_switching_sign_flip
 * applies the guards that fired (roots) to bits and lists them. */
void jn_switching_sign_dirs(int n_guards, const jn_bits *bits, int *dir);
void jn_switching_sign_flip(int n_guards, const int *roots, jn_bits *bits, int *fired_guard,
                            int *fired_dir, int *n_fired);

/* switching/ works on the branch as a bit vector, for every system: an int system's branch
 * is word 0 (bits has JN_BITS_WORDS(n_guards) words, at least one), and the functions below
 * hand its int rules (int)bits[0] (the one adapter between the two forms).
 *
 * The guard values in the branch `bits`: guards_bits where a wide system has it, its guards
 * with branch -1 otherwise, an int system's guards in its branch. Non-zero when they fail. */
int jn_switching_guards(const jn_system *sys, double t, const double *y, const jn_bits *bits,
                        double *g);

/* The crossing directions that count in the branch `bits`, in CVODE's convention (+1, -1,
 * 0). */
int jn_switching_directions(jn_ctx *ctx, const jn_system *sys, const jn_bits *bits, int *dir);

/* Guards fired at (t, y) (roots[j] = +1 rising, -1 falling, 0 not) in the branch `from`: asks
 * the transition rule (or the sign rule) for the next branch `to` and, when it changes,
 * applies the reset to y. Fills the fired guards (indices and directions, *n_fired of them).
 * *changed = 0 means nothing happens (no event). */
int jn_switching_apply(jn_ctx *ctx, const jn_system *sys, double t, double *y, const jn_bits *from,
                       const int *roots, jn_bits *to, int *changed, int *fired_guard,
                       int *fired_dir, int *n_fired);

/* The guard band. The integrator resolves each state to about atol, so guard j is resolved to
 *     tau_j = atol * sum_i |dg_j/dy_i|
 * (the gradient by forward differences at (t, y), in the branch `bits`). A guard
 * that stays inside (-tau_j, tau_j) -- one that is identically zero by symmetry, or a motion
 * decayed below atol -- does not switch: the level a crossing must pass is moved tau_j beyond
 * zero, on the side the next crossing goes to (jn_switching_band_shift). scratch holds
 * 2 n_guards doubles; y is perturbed in place and restored. */
int jn_switching_band(jn_ctx *ctx, const jn_system *sys, double t, double *y, const jn_bits *bits,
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
