/* The shooter, private to the library: a hybrid automaton wrapped with its variational
 * equations (the state and the n x n sensitivity matrix integrated together, the saltation
 * matrix applied at every switch), its period map and Newton on it. analysis/shoot.c owns it,
 * analysis/frc.c continues its orbits. */
#ifndef JOUNCE_ANALYSIS_SHOOT_H
#define JOUNCE_ANALYSIS_SHOOT_H

#include "jounce/frc.h"

typedef struct jn_shooter jn_shooter;

/* The system is referenced: it (and what its flow reads, such as a mechanical form's road)
 * may change between calls as long as its size, pattern and guards stay. */
int jn_shooter_create(jn_ctx *ctx, const jn_system *sys, const jn_shoot_opts *o, jn_shooter **out);
void jn_shooter_free(jn_shooter *s);
/* y(t0 + T) from y0 and, with Phi not NULL, the monodromy (with the saltations); without Phi
 * the plain system is integrated. */
int jn_shooter_map(jn_shooter *s, double t0, double T, const double *y0, double *yT, double *Phi);
/* Newton on y(t0 + T) = y at fixed forcing: y in = guess, out = orbit, Phi its monodromy. */
int jn_shooter_newton(jn_shooter *s, double t0, double T, double *y, double *Phi, int *iters);
/* Solves A x = b in place (n x n column-major A, overwritten); JN_ERR_SOLVER when singular. */
int jn_shoot_solve(jn_ctx *ctx, int n, double *A, double *b);
/* The switches of the last map with Phi: count, and the log arrays (valid until the next). */
int jn_shooter_n_switches(const jn_shooter *s);
const double *jn_shooter_switch_t(const jn_shooter *s);
const int *jn_shooter_switch_guard(const jn_shooter *s);
const double *jn_shooter_switch_S(const jn_shooter *s);

#endif
