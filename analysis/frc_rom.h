/* The forced reduced-order model, private to the library: the single-mode dynamics on the
 * branch manifolds of jounce rom (analysis/rom.c) with a periodic forcing projected onto the
 * mode, as a two-state hybrid automaton that analysis/frc.c shoots and continues like the full
 * model. analysis/frc_rom.c owns it. */
#ifndef JOUNCE_ANALYSIS_FRC_ROM_H
#define JOUNCE_ANALYSIS_FRC_ROM_H

#include "jounce/frc.h"
#include "jounce/nnm.h"

typedef struct jn_from jn_from;

/* The ROM of NNM `nnm` (master, order as jn_rom_create) of m, forced by what `forced` (the
 * automaton of a copy of m that carries the forcing, its branches m's) adds to m's own flow.
 * `forced` is referenced: its forcing may change between calls. At most JN_BRANCH_MAX_BITS
 * guards (beyond: JN_ERR_INPUT, not yet). */
int jn_from_create(jn_ctx *ctx, const jn_mech *m, const jn_system *forced, int nnm, int master,
                   int order, jn_from **out);
void jn_from_free(jn_from *r);
/* The automaton over w = (u, v): what analysis/frc.c shoots. */
const jn_system *jn_from_system(const jn_from *r);
/* The full state on branch `branch`'s manifold at (t, w) and, when ydot is not NULL, its rate
 * along the forced reduced motion (the manifold's tangent times w'). Non-zero on failure. */
int jn_from_lift(const jn_from *r, double t, const double *w, int branch, double *y, double *ydot);
/* How far branch `branch`'s manifold is from invariant at w: the invariance residual
 * (jn_nnm_residual: the manifold's tangent times the reduced rate minus the full flow),
 * relative to the state there, both in metres (rates over omega, omega^2 as jn_nnm_check).
 * A few 1e-3 where the series holds; of order 1 where it has stopped describing the flow. */
double jn_from_defect(const jn_from *r, const double *w, int branch);
/* The mode's part of a full state y: w = P y with P the projection onto the linear mode's plane
 * of the branch the start rule gives y, along the other modes (P's rows span its left
 * eigenvectors; P Y1 = I on the plane Y1). */
int jn_from_project(const jn_from *r, const double *y, double *w);

#endif
