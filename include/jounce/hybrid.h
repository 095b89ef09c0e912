/* Non-smooth elements of the mechanical form that are not a force law of U and V: rigid stops
 * (a deflection the element cannot pass, an impact with Newton's restitution at contact, a
 * Zeno accumulation of bounces ended in finite time, and the element then held on the stop by
 * a constraint force), and dry friction (a force F opposing the relative velocity while the
 * element slides, and, where the velocity reaches zero and the other forces cannot overcome
 * the static limit F_s, the element stuck: the Filippov sliding flow V = 0, the friction
 * force the multiplier that keeps it). Both are attached to an element of a jn_mech, whose own
 * spring and damper act as before; the automaton (jn_mech_system) then holds, after the
 * mechanical guards, two guards and two branch bits per attached stop or friction.
 *
 * Branch bits: guard/bit pair i of the hybrid part sits at bits ng + 2 i and ng + 2 i + 1
 * (ng = jn_mech_n_guards), in the order the stops and frictions were attached; the pair holds
 * a code (value 0..3): a stop is 0 or 1 free (the code toggles at each bounce, so that every
 * impact is a switch), 2 free in its Zeno tail (the last flight, whose landing ends the
 * accumulation), 3 held on the stop; a friction element is 0 sliding with V < 0, 1 sliding
 * with V > 0, 2 stuck (V = 0). */
#ifndef JOUNCE_HYBRID_H
#define JOUNCE_HYBRID_H

#include "jounce/mech.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A rigid stop on element e: U_e >= -gap_compression and U_e <= gap_rebound (HUGE_VAL: no stop
 * on that side; at least one finite, gap_compression + gap_rebound > 0). At contact the relative
 * velocity is reset by V+ = -restitution V- (0 <= restitution < 1), by an impulse along
 * M^-1 B_e^T, so that momentum is exchanged only between the masses of the element. `preload`
 * (>= 0, N) is the load the compression stop carries at rest, which then needs
 * gap_compression = 0: while off the stop the element pulls with the constant force preload
 * (as a lifted tyre does), so that bounces shrink toward the stop and accumulate. */
typedef struct {
  double gap_compression, gap_rebound;
  double restitution;
  double preload;
} jn_stop;

/* Codes of a branch bit pair (see above). */
enum {
  JN_STOP_FREE = 0,
  JN_STOP_FREE_ODD = 1,
  JN_STOP_TAIL = 2,
  JN_STOP_HELD = 3,
  JN_FRICTION_SLIDE_NEG = 0,
  JN_FRICTION_SLIDE_POS = 1,
  JN_FRICTION_STUCK = 2
};

/* Attaches a rigid stop to element e (one per element). An element on a road, or one with a
 * unilateral contact, cannot take one (not yet). */
JN_API int jn_mech_set_element_stop(jn_mech *m, int e, const jn_stop *stop);
/* Attaches dry friction to element e: kinetic force F > 0, static limit F_s >= F (N). */
JN_API int jn_mech_set_element_friction(jn_mech *m, int e, double F, double F_s);

/* The attached stops and frictions, in order: their count, and item i's element, its kind
 * (1 stop, 2 friction) and its parameters (either pointer may be NULL). */
enum { JN_HYBRID_STOP = 1, JN_HYBRID_FRICTION = 2 };
JN_API int jn_mech_n_hybrid(const jn_mech *m);
JN_API int jn_mech_hybrid_item(const jn_mech *m, int i, int *element, jn_stop *stop, double *F,
                               double *F_s);
/* The branch bits of the automaton: the model's ng guards (jn_mech_n_guards), then two per
 * attached stop or friction. A branch of the held-branch functions below is a bit vector of
 * JN_BITS_WORDS(jn_mech_hybrid_n_bits(m)) words (at least one; jounce/system.h), for any
 * number of them; each has an int form, the same code for a branch that fits an int (up to
 * JN_BRANCH_MAX_BITS branch bits: every bit beyond the int's is clear). */
JN_API int jn_mech_hybrid_n_bits(const jn_mech *m);
/* The code of item i in `branch` (0..3, above): bits ng + 2 i (low) and ng + 2 i + 1; -1 for
 * i out of range. */
JN_API int jn_mech_hybrid_code_bits(const jn_mech *m, const jn_bits *branch, int i);
JN_API int jn_mech_hybrid_code(const jn_mech *m, int branch, int i);

/* JN_ERR_INPUT (the message in ctx naming the element) where the state y = [x, x'] puts an
 * element beyond one of its rigid stops: no motion starts there. */
JN_API int jn_mech_hybrid_check_state(jn_ctx *ctx, const jn_mech *m, const double *y);

/* For analyses around a branch: non-zero when the branch holds constraints (a stop held or a
 * friction element stuck). The constrained linear system of that branch is M x'' = -P^T B^T
 * (K U + C V) with P the projection onto the motions that keep every held element's
 * deflection fixed; jn_mech_hybrid_projector writes I - M^-1 B_S^T (B_S M^-1 B_S^T)^-1 B_S
 * (n x n, column-major) for the held set S of `branch` (JN_ERR_NOMEM, else JN_OK). */
JN_API int jn_mech_hybrid_constrained_bits(const jn_mech *m, const jn_bits *branch);
JN_API int jn_mech_hybrid_constrained(const jn_mech *m, int branch);
JN_API int jn_mech_hybrid_projector_bits(const jn_mech *m, const jn_bits *branch, double *P);
JN_API int jn_mech_hybrid_projector(const jn_mech *m, int branch, double *P);

/* The linear modes of a held branch: those of the constrained system, on the free motions
 * (the null space of B_S), undamped (K phi = w^2 M phi there) or, with `damped`, of the
 * state matrix there, in the smooth part's damper branch (the guards' bits of `branch`); the
 * shapes are in the model's coordinates (every held element's U stays fixed along them). A
 * branch that holds nothing gives the usual modes of its damper branch. JN_ERR_INPUT for a
 * bit set beyond the branch bits. jn_modes_branch of the result is the int form of `branch`,
 * -1 where it has a bit beyond 30. */
typedef struct jn_modes jn_modes;
JN_API int jn_modes_held_bits(jn_ctx *ctx, const jn_mech *m, const jn_bits *branch, int damped,
                              jn_modes **out);
JN_API int jn_modes_held(jn_ctx *ctx, const jn_mech *m, int branch, int damped, jn_modes **out);

#ifdef __cplusplus
}
#endif
#endif
