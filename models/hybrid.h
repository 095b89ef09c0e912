/* The hybrid part of the mechanical form, private to the library: the rigid stops and dry
 * friction attached to elements (jounce/hybrid.h), kept beside the kernel's arrays in one
 * block that jn_mech points to, and the automaton that wraps the smooth mechanical system with
 * them (models/hybrid.c: constraint forces, impacts, stick-slip). What each law does at its
 * guards is written once, in models/impact.c and models/friction.c, as plain functions of the
 * element's deflection, rate and multiplier; hybrid.c does the linear algebra that couples
 * them through the masses. */
#ifndef JOUNCE_MODELS_HYBRID_H
#define JOUNCE_MODELS_HYBRID_H

#include "jounce/hybrid.h"

typedef struct {
  int kind; /* JN_HYBRID_STOP or JN_HYBRID_FRICTION */
  int e;    /* the element */
  jn_stop stop;
  double F, Fs;
} jn_hybrid_item;

typedef struct jn_hybrid {
  int n, cap;
  jn_hybrid_item *it;
} jn_hybrid;

void jn_hybrid_free(jn_ctx *ctx, jn_hybrid *h);
int jn_hybrid_copy(jn_ctx *ctx, const jn_hybrid *h, jn_hybrid **out);
/* The automaton of a mechanical form with stops or friction (jn_mech_system calls it). */
int jn_hybrid_system(jn_ctx *ctx, const jn_mech *m, unsigned flags, jn_system **out);
/* The automaton of the smooth part alone (models/mech.c): what the hybrid one wraps. */
int jn_mech_system_smooth(jn_ctx *ctx, const jn_mech *m, unsigned flags, jn_system **out);

/* The constrained accelerations of the branch `bits` (the mechanical guards' bits, then the
 * items' two-bit codes; any number of them): a holds the smooth part's accelerations at (t, y)
 * (a sliding damper's damping decoded as 0) and gets the free items' constant forces (sliding
 * friction, a stop's preload) and the forces of every active constraint (held stops, stuck
 * friction, sliding on-off dampers) solved together (models/constraint.c). power (may be
 * NULL) gets the dissipated power of friction and sliding dampers added; lam (may be NULL,
 * nh + m->nslide values): item i's multiplier, the force toward increasing U or V (0 when not
 * held), then sliding damper i's force (0 when not sliding); force (may be NULL, nh values):
 * the force each item adds to its element (tension positive, as the element's own). The
 * mechanical form's own layer, for the automaton and the output quantities alike. */
int jn_hybrid_constrain(const jn_mech *m, double t, const double *y, const jn_bits *bits, double *a,
                        double *power, double *lam, double *force);

/* An M-orthonormal basis Z (n x r, column-major, Z^T M Z = I) of the motions that keep every
 * element held in `branch` (JN_BITS_WORDS(jn_mech_hybrid_n_bits(m)) words) fixed (B_S Z = 0);
 * r = n when nothing is held. */
int jn_hybrid_basis(jn_ctx *ctx, const jn_mech *m, const jn_bits *branch, double *Z, int *r);

/* Zeno tail: a bounce sequence whose remaining flight time (the geometric series) is below
 * this fraction of the system's shortest period ends in one last flight (models/impact.c). */
#define JN_ZENO_TAIL_FRACTION 1e-4

/* ---- rigid stops (models/impact.c) ---- */
/* NULL when the stop's parameters fit, else what does not. */
const char *jn_stop_check(const jn_stop *s);
/* The constant force of the element while off the stop and on it (the preload). */
double jn_stop_force(const jn_stop *s);
/* -1 where U is nearer the compression stop, +1 the rebound one; the stop's position. */
int jn_stop_side(const jn_stop *s, double U);
double jn_stop_position(const jn_stop *s, int side);
/* The two guards in `code` at deflection U and multiplier lam (the constraint force, only
 * meaningful when held); both count when falling. */
void jn_stop_guards(const jn_stop *s, int code, double U, double lam, double *g);
/* Non-zero when a held stop's force lam still pushes the element away from it. */
int jn_stop_holds(const jn_stop *s, int side, double lam);
/* After an impact in free code `code` with the relative velocity Vin (into the stop, > 0) and
 * the acceleration A (into the stop, measured after a bounce with restitution; > 0 pushes
 * back onto it), the next code and the relative speed away from the stop the reset gives
 * (*vout >= 0): a bounce (code toggled), the Zeno tail (one flight as long as the rest of the
 * geometric series), or held. `tail_time` is the flight time below which the tail starts;
 * `depth` how far past the stop the crossing was found (the tail also starts where the flight
 * would rise less than 100 times that). */
int jn_stop_after_impact(const jn_stop *s, int code, double Vin, double A, double tail_time,
                         double depth, double *vout);
/* The relative speed away from the stop that the reset from `from` to `to` gives, for an
 * impact at speed Vin (> 0) into it. */
double jn_stop_rebound_speed(const jn_stop *s, int from, int to, double Vin);

/* ---- dry friction (models/friction.c) ---- */
const char *jn_friction_check(double F, double Fs);
/* The friction force on the element in `code` (+F sliding with V > 0, -F with V < 0, 0 stuck:
 * there the multiplier is the force). */
double jn_friction_force(double F, int code);
void jn_friction_guards(double Fs, int code, double V, double lam, double *g);
/* Stuck with the multiplier lam: the same code while |lam| <= Fs, else the sliding code the
 * unbalanced force drives. */
int jn_friction_settle(double Fs, double lam);
/* The code after guard `which` (0 or 1) fired in `code`. */
int jn_friction_after_guard(int code, int which);

#endif
