/* Sliding of on-off semi-active dampers on their switching surface W = 0 (models/slide.c),
 * and the bookkeeping of the semi-active laws in the mechanical form: which elements carry a
 * force on their reference velocity (models/law_clipped.c) and which can slide. Private to
 * the library; models/mech.c's automaton calls in here. */
#ifndef JOUNCE_MODELS_SLIDE_H
#define JOUNCE_MODELS_SLIDE_H

#include "models/constraint.h"
#include "models/kernel.h"

/* Before element `name` is added with these rows and guards: its reference row (auxiliary row
 * 1) must lie on the element's own coordinates (so that the Jacobian keeps B^T B's pattern)
 * and, for a law that slides, move with the damper's force; and there is room to register
 * it. JN_ERR_INPUT with a message naming the element otherwise. */
int jn_semiactive_check(jn_mech *m, const char *name, int nrows, const int *nterms,
                        const int *const *coord, const double *const *coef, const jn_guard *gs,
                        int ngl);
/* Registers element e (added, its laws decoded) after jn_semiactive_check passed. */
void jn_semiactive_add(jn_mech *m, int e);

/* The mask of the sliding dampers in branch `bits` (bit i: m->slide[i]). */
int jn_slide_mask(const jn_mech *m, const jn_bits *bits);
/* The sliding dampers of mask as constraints of the layer (models/constraint.h: each keeps
 * its reference row, W' = 0, by its element's force), into c, and their indices into idx (may
 * be NULL); their count. */
int jn_slide_cons(const jn_mech *m, int mask, jn_cons *c, int *idx);
/* The sliding dampers' forces lambda for accelerations a computed in a branch where they
 * slide (their damping decoded as 0): solves D lambda = R a, D = R M^-1 B^T, then
 * a -= M^-1 B^T lambda, so that every sliding W' is 0; lam[i] (for i in mask; may be NULL).
 * A redundant damper (the same motion as another) carries no force, so that this never fails:
 * it returns 0 (an int for the callers that tested it when a singular D was an error). */
int jn_slide_correct(const jn_mech *m, int mask, double *a, double *lam);
/* -(lambda - c_min V)(lambda - c_max V): >= 0 while lambda lies between the two forces. */
double jn_slide_margin(const jn_mech *m, int i, double lam, double V);
/* Where the margin vanished: non-zero when lambda reached c_max V (not c_min V). */
int jn_slide_leaves_to_max(const jn_mech *m, int i, double lam, double V);
/* W' of damper i (its guard's sign times R a) for accelerations a. */
double jn_slide_ref_rate(const jn_mech *m, int i, const double *a);

/* The flow of the branch `bits` as the transition rule needs it: the accelerations (n values,
 * may be NULL) and the sliding dampers' forces (m->nslide values, may be NULL); 0 on success. */
typedef int (*jn_slide_flow_fn)(const void *ud, double t, const double *y, const jn_bits *bits,
                                double *acc, double *lam);
/* The transition rule of a branch with sliding dampers, from the branch `from` into `to` (a
 * copy of it on entry, any number of words: its first m->ng bits are the mechanical guards',
 * the bits above are kept): a crossing of a sign guard flips its bit; a
 * damper whose W guard fired and whose new side's flow pushes it back onto W = 0 (the old
 * side's did, or it would not have crossed) slides from here; a sliding damper whose margin
 * fell leaves W = 0 to the side whose force lambda reached (c_max where the W and V bits
 * agree). `flow` is the automaton's own (the smooth one's, or the hybrid one's, whose held
 * elements' forces are solved together with the sliding ones). */
int jn_slide_transition(const jn_mech *m, double t, const double *y, const int *fired,
                        const jn_bits *from, jn_bits *to, jn_slide_flow_fn flow, const void *ud);

/* V_e at time t from the velocities v, with the road's rate under the element (models/mech.c). */
double jn_mech_rate_at(const jn_mech *m, int e, double t, const double *v);

/* The flag of jn_mech_system_smooth for an automaton that wraps it (models/hybrid.c): the
 * sliding dampers' forces, their Jacobian terms and their margins are the wrapper's; the flow
 * leaves them out (their damping decoded as 0) and the margins read 1. */
#define JN_MECH_SLIDE_EXTERNAL (1u << 30)

/* Element e's whole force in branch `bits` at deflection U and rate V (state y): its law's,
 * plus a clipped law's cw W, plus the force of a damper that slides (slide: m->nslide forces,
 * 0 for those that do not; may be NULL) and what a stop or dry friction adds to it (item: one
 * force per item, jn_hybrid_constrain's `force`; may be NULL). */
double jn_element_force_total(const jn_mech *m, int e, const jn_bits *bits, double U, double V,
                              const double *y, const double *slide, const double *item);

/* What the semi-active laws share (models/law_onoff.c, models/law_clipped.c): a guard on the
 * reference row (auxiliary row 1), the check of their coefficients (no damper coefficients,
 * 0 <= c_min = p0 <= c_max = p1, then p[nparams ..] zero; `only` names the coefficients in
 * the message), and their linear twin (linear, the mean of c_min and c_max). */
jn_guard jn_semiactive_guard(int on, double sign, double mix, const char *suffix,
                             const char *label);
const char *jn_semiactive_check_law(const jn_law *law, int nparams, const char *only);
void jn_semiactive_linearize(jn_law *law);
/* Their keys c_min and c_max (p0, p1; c_max at least c_min). */
#define JN_LAW_KEYS_SEMIACTIVE                                                                     \
  JN_LAW_KEY("c_min", "N s/m", "the least damping it gives", p[0], JN_LK_REQUIRED),                \
      JN_LAW_KEY_AFTER("c_max", "N s/m", "the most damping it gives", p[1], JN_LK_REQUIRED, NULL,  \
                       "c_min")

#endif
