/* The mechanical form behind every model: coordinates x with a diagonal mass matrix M, a
 * constant sparse map B from x to element deflections (U = B x, V = B x'), and one scalar law
 * per element, F_e(U_e, V_e) = spring(U_e) + damper(V_e), so that M x'' = -B^T F(Bx, Bx').
 * From it come the automaton (a flow and a sparse Jacobian per branch, the guards of each
 * element's law, such as V_e = 0 of a piecewise damper, and one guard on U_e per unilateral
 * contact), the energy, the dissipated power and the linearised twin. */
#ifndef JOUNCE_MECH_H
#define JOUNCE_MECH_H

#include "jounce/system.h"

#ifdef __cplusplus
extern "C" {
#endif

#define JN_SPRING_MAX_DEGREE 9
#define JN_LAW_MAX_PARAMS 4

typedef enum {
  JN_DAMPER_NONE = 0,
  JN_DAMPER_LINEAR,           /* c1 V */
  JN_DAMPER_PIECEWISE_LINEAR, /* c1[b] V, b = 0 compression (V < 0), 1 rebound (V >= 0) */
  JN_DAMPER_PIECEWISE_CUBIC   /* c1[b] V + c3[b] V^3 */
} jn_damper_law;

/* "none", "linear", "piecewise-linear", "piecewise-cubic", and the laws registered after
 * them in the law table (models/laws.c), whose ids follow. */
JN_API const char *jn_damper_law_name(jn_damper_law law);
JN_API int jn_damper_law_from_name(const char *name, jn_damper_law *out);
/* How many laws are registered: their ids are 0 .. count - 1. */
JN_API int jn_damper_law_count(void);

/* A key a law reads from its element's section of a model file (docs/models.md lists them). */
typedef struct {
  const char *name; /* as in model files */
  const char *unit; /* "N s/m", "m/s", ... */
  const char *doc;  /* what it sets */
  double lo, hi;    /* the allowed range lo .. hi (HUGE_VAL: no bound) */
  int lo_open;      /* lo itself is not allowed (> lo) */
  int required;     /* required; with `after`, required once that key is given */
  double dflt;      /* the value when absent and not required */
  /* NULL, or a key of the same law this one follows: where that one is not given, this one is
   * no key of the law (a valve's second knee after its first) */
  const char *after;
  /* NULL, or a key of the same law whose value this one must reach, or exceed if strictly */
  const char *above;
  int strictly;
} jn_law_key;
/* The keys of `law` in the order it reads them: their count (0 for an unknown id), and key i
 * (NULL out of range). */
JN_API int jn_damper_law_n_keys(jn_damper_law law);
JN_API const jn_law_key *jn_damper_law_key(jn_damper_law law, int i);

typedef struct {
  /* spring force sum_{p=1..9} k[p] U^p; k[0] must be 0 (deflections are measured from
   * static equilibrium). */
  double k[JN_SPRING_MAX_DEGREE + 1];
  jn_damper_law damper;
  double c1[2], c3[2]; /* [0] compression, [1] rebound; LINEAR uses c1[0] == c1[1] */
  /* Unilateral contact (a tyre that can leave the road). The element carries the static load
   * `preload` (>= 0) at U = 0, so its total load is preload - spring(U); while that is >= 0 the
   * element is in contact and F = spring(U) + damper(V) as usual. Where it would turn tensile
   * the element is lifted: it carries nothing, which about static equilibrium is the constant
   * F = preload (no spring, no damper). contact = 0 is the ordinary bilateral element and
   * requires preload == 0. A contact law needs k[1] > 0. */
  int contact;
  double preload;
  /* Coefficients of a law registered beyond the four above (found by name with
   * jn_damper_law_from_name); their meaning is that law's (docs/models.md). Zero otherwise. */
  double p[JN_LAW_MAX_PARAMS];
  /* Bump (compression) and rebound stops: beyond the clearance gap[0] > 0 in compression
   * (U < -gap[0]) and gap[1] > 0 in rebound (U > gap[1]) a stop spring acts on the excess
   * deflection e (U + gap[0] or U - gap[1]), adding sign(e) sum_{p=1..9} stop_k[p] |e|^p to
   * the element's force; gap[b] = 0 is no stop on that side. Each stop is a position guard. */
  double gap[2];
  double stop_k[JN_SPRING_MAX_DEGREE + 1];
  /* The "valve" damper law (multi-stage, piecewise linear in V): on side b (0 compression,
   * 1 rebound) slope c1[b] up to the knee |V| = knee[b][0], then slope[b][0] up to
   * |V| = knee[b][1], then slope[b][1]; continuous at the knees, odd in V per side. A knee of
   * 0 is no knee (0 < knee[b][0] < knee[b][1] where both are given). Zero for other laws. */
  double knee[2][2], slope[2][2];
} jn_law;

/* The element force at (U, V) in the state its guards are in there (each bit set where its
 * guard is >= 0: the valve's stage, a stop, a lifted contact), for a law whose guards read
 * only its own U and V. */
JN_API double jn_law_force_at(const jn_law *law, double U, double V);
/* The element force and its partial derivatives, in damper branch `rebound` (0 or 1). */
JN_API double jn_law_force(const jn_law *law, double U, double V, int rebound);
JN_API double jn_law_dF_dU(const jn_law *law, double U);
JN_API double jn_law_dF_dV(const jn_law *law, double V, int rebound);
/* Potential energy of the spring, integral of the spring force from 0 to U. */
JN_API double jn_law_potential(const jn_law *law, double U);
JN_API int jn_law_is_piecewise(const jn_law *law);
/* The total load of a contact element, preload - spring(U): >= 0 in contact, < 0 where the
 * element would have to pull. Its zero is the contact guard (which is minus the load). */
JN_API double jn_law_contact_load(const jn_law *law, double U);
/* The force of a lifted contact element (preload); its derivatives vanish. */
JN_API double jn_law_lifted_force(const jn_law *law);
/* The deflection at which a contact element lifts (spring(U) = preload), for energies. */
JN_API double jn_law_lift_deflection(const jn_law *law);
/* Potential of the element force along U, its stops' included. For a contact law this follows
 * the lifted branch beyond the lift deflection (F = preload there), so the energy is a
 * function of the state. */
JN_API double jn_law_element_potential(const jn_law *law, double U);

typedef struct jn_mech jn_mech;
typedef struct jn_road jn_road; /* jounce/road.h */

JN_API int jn_mech_create(jn_ctx *ctx, int ndof, jn_mech **out);
JN_API void jn_mech_free(jn_mech *m);
/* A deep copy (names, rows, laws), made in the copy's own context use `ctx`. */
JN_API int jn_mech_clone(jn_ctx *ctx, const jn_mech *m, jn_mech **out);

/* Coordinate i: its name (a C identifier) and mass (> 0, finite). */
JN_API int jn_mech_set_coord(jn_mech *m, int i, const char *name, double mass);
/* An element whose deflection is U = sum_k coef[k] x[coord[k]]. */
JN_API int jn_mech_add_element(jn_mech *m, const char *name, int nterms, const int *coord,
                               const double *coef, const jn_law *law);

/* Base motion: element e rides on a road. Its deflection becomes U_e = B_e x + coef r(t) and
 * its rate V_e = B_e x' + coef r'(t), with r read at a wheel on `track` (JN_TRACK_LEFT or
 * JN_TRACK_RIGHT) `offset` m (>= 0) behind the front axle (jounce/road.h). An element between
 * mass A (coefficient +1) and the road has coef -1 (U = x_A - r); coef 0 takes it off the road.
 * The flow becomes time-dependent, the Jacobian's pattern does not change, and a unilateral
 * element lifts off and touches down against the moving road. */
JN_API int jn_mech_set_element_road(jn_mech *m, int e, double coef, int track, double offset);
/* The road under the road elements (not owned: it must outlive m and every system made from
 * it); NULL, the default, is a flat road r = 0. Set it before jn_mech_system: a model with
 * road elements on a road is not passive (no energy check). */
JN_API void jn_mech_set_road(jn_mech *m, const jn_road *road);
JN_API const jn_road *jn_mech_road(const jn_mech *m);
JN_API int jn_mech_n_road_elements(const jn_mech *m);
/* Non-zero when element e rides on the road; its coefficient, track and offset (any may be
 * NULL). */
JN_API int jn_mech_element_road(const jn_mech *m, int e, double *coef, int *track, double *offset);
/* What the road adds at time t to every element's deflection (sh[0 .. ne-1]) and rate
 * (sh[ne .. 2 ne-1]): coef r and coef r', zero off the road. */
JN_API void jn_mech_road_shift(const jn_mech *m, double t, double *sh);
/* Every stop time in (t0, t1) of every road element's wheel (jn_road_stop_times), in an array
 * from jn_alloc in m's context (free it with jn_dealloc; NULL when there are none), unsorted
 * and possibly repeated: what jn_sim_opts.stop_times takes. */
JN_API int jn_mech_stop_times(const jn_mech *m, double t0, double t1, double **times, long *n);

/* Harmonic forcing: a force amplitude sin(2 pi frequency t + phase) (N; phase in rad) on
 * coordinate `coord`, positive along it, added to that coordinate's equation. Forces add up;
 * the flow becomes time-dependent and the model is not passive (no energy check). The
 * Jacobian and the guards do not change. jn_mech_set_force changes force k (0-based, in the
 * order added); jn_mech_force reads it (any pointer may be NULL). A coordinate out of range,
 * a non-finite value or a negative frequency is JN_ERR_INPUT. */
JN_API int jn_mech_add_force(jn_mech *m, int coord, double amplitude, double frequency,
                             double phase);
JN_API int jn_mech_set_force(jn_mech *m, int k, double amplitude, double frequency, double phase);
JN_API int jn_mech_n_forces(const jn_mech *m);
JN_API int jn_mech_force(const jn_mech *m, int k, int *coord, double *amplitude, double *frequency,
                         double *phase);
/* A force spec "mass=NAME,amplitude=F[,frequency=f][,phase=P]" (the command line's --force,
 * the binding's force=) against the coordinates of m: the coordinate's index, the amplitude
 * (N), the frequency (Hz; NAN when not given, which is JN_ERR_INPUT unless frequency_optional)
 * and the phase (rad, default 0). Bad input is JN_ERR_INPUT naming the option as `opt` "force
 * SPEC" ("--" for the command line, "" for the binding) and the key. */
JN_API int jn_mech_parse_force(jn_ctx *ctx, const jn_mech *m, const char *opt, const char *spec,
                               int frequency_optional, int *coord, double *amplitude,
                               double *frequency, double *phase);
/* The harmonic forces at time t, summed per coordinate (ndof values). */
JN_API void jn_mech_force_at(const jn_mech *m, double t, double *f);

JN_API int jn_mech_ndof(const jn_mech *m);
JN_API const char *jn_mech_coord_name(const jn_mech *m, int i);
JN_API double jn_mech_mass(const jn_mech *m, int i);
JN_API int jn_mech_n_elements(const jn_mech *m);
JN_API const char *jn_mech_element_name(const jn_mech *m, int e);
JN_API const jn_law *jn_mech_element_law(const jn_mech *m, int e);
/* Row e of B: its length, and pointers to its coordinate indices and coefficients. */
JN_API int jn_mech_element_row(const jn_mech *m, int e, const int **coord, const double **coef);
/* Guards in element order; per element first its law's (a piecewise damper's g = V_e, bit set
 * = rebound, V_e >= 0), then its contact's (g = spring(U_e) - preload, minus the load; bit set =
 * lifted). For every guard the bit is set exactly where g >= 0. Guard j (and branch bit j)
 * belongs to element jn_mech_guard_element(m, j); an element's guards are consecutive, and its
 * law in a branch is the one of the states of its own guards (docs/conventions.md). */
JN_API int jn_mech_n_guards(const jn_mech *m);
JN_API int jn_mech_guard_element(const jn_mech *m, int j);
JN_API int jn_mech_guard_is_contact(const jn_mech *m, int j);

/* What a guard is, for analyses that treat them differently. */
typedef enum {
  JN_GUARD_DAMPER = 0, /* g = V_e: the damper's compression / rebound switch */
  JN_GUARD_CONTACT,    /* minus the load of a unilateral contact */
  JN_GUARD_STOP,       /* a position guard U_e = gap */
  JN_GUARD_KNEE,       /* a velocity guard V_e = knee of a multi-stage law */
  JN_GUARD_OTHER       /* any other affine guard (a semi-active law's velocity sign) */
} jn_guard_kind;
JN_API jn_guard_kind jn_mech_guard_kind(const jn_mech *m, int j);
/* What a set bit of guard j means, a short phrase ("rebound", "lifted", ...). */
JN_API const char *jn_mech_guard_label(const jn_mech *m, int j);
/* The value of guard j at time t and state y = [x, x'], against the road at t. */
JN_API double jn_mech_guard_value(const jn_mech *m, int j, double t, const double *y);
/* Element e's guards: their count, and the index of the first in *first (0 if none). */
JN_API int jn_mech_element_guards(const jn_mech *m, int e, int *first);

/* An element with auxiliary rows that guards of its law may read besides its deflection row
 * (row 0): rows r = 0 .. nrows - 1 with nterms[r] terms each. jn_mech_add_element is this with
 * one row. */
JN_API int jn_mech_add_element_rows(jn_mech *m, const char *name, int nrows, const int *nterms,
                                    const int *const *coord, const double *const *coef,
                                    const jn_law *law);
/* Auxiliary row r (>= 1) of element e: its length, or 0 for a row it does not have. */
JN_API int jn_mech_element_aux_row(const jn_mech *m, int e, int r, const int **coord,
                                   const double **coef);

/* The linearised twin: each spring keeps its linear term, each damper becomes linear with
 * the mean of its branches' linear coefficients (cubic terms dropped), and every contact
 * becomes bilateral (no preload, no guard): one branch, a linear ODE. */
JN_API int jn_mech_linearize(jn_ctx *ctx, const jn_mech *m, jn_mech **out);

/* State y = [x, x'] (2 ndof values). Energy: kinetic plus element potentials
 * (jn_law_element_potential). */
JN_API double jn_mech_energy(const jn_mech *m, const double *y);
/* Power dissipated by the dampers, sum_e V_e * damper_e(V_e), in `branch` (a lifted element
 * dissipates nothing). */
JN_API double jn_mech_dissipation(const jn_mech *m, const double *y, int branch);
/* The flow y' = [x', -M^{-1} B^T F(Bx, Bx')] in `branch` (2 ndof values), with the forces of
 * the constraints the branch holds (sliding on-off dampers, held stops, stuck friction) and
 * the constant forces of sliding friction and stop preloads, as the automaton's flow
 * (jn_mech_system) without a road or harmonic forces. */
JN_API void jn_mech_flow(const jn_mech *m, const double *y, int branch, double *ydot);
/* The same in the branch `bits` (any number of guards, jounce/system.h). */
JN_API void jn_mech_flow_bits(const jn_mech *m, const double *y, const jn_bits *bits, double *ydot);
/* Deflections U = B x and relative velocities V = B x' of every element. */
JN_API void jn_mech_deflections(const jn_mech *m, const double *y, double *U, double *V);

/* The start rule: each piecewise damper starts in the branch of sign(V); where V == 0 that of
 * sign(V'), then of sign(V''); where all vanish, rebound (V >= 0). Each contact starts lifted
 * where its load is negative; where the load is exactly zero, lifted when the load's first
 * (then second) rate is negative, otherwise in contact. */
JN_API int jn_mech_initial_branch(const jn_mech *m, const double *y);
/* The same as a bit vector of JN_BITS_WORDS(jn_mech_n_guards(m)) words, for any number of
 * guards (jn_mech_initial_branch needs at most JN_BRANCH_MAX_BITS). Returns a status. */
JN_API int jn_mech_initial_bits(const jn_mech *m, const double *y, jn_bits *bits);
/* The same at time t, against the road at t (jn_mech_initial_bits is this at t = 0). */
JN_API int jn_mech_initial_bits_at(const jn_mech *m, double t, const double *y, jn_bits *bits);

enum {
  JN_MECH_DISSIPATION = 1 /* append a state "dissipated" with d/dt = dissipated power */
};
/* The automaton of the mechanical form. The system keeps a pointer to `m`, which must not be
 * changed or freed while the system lives. With more than JN_BRANCH_MAX_BITS guards it has
 * wide branches (a bit vector, jounce/system.h): the same automaton, without an int branch. */
JN_API int jn_mech_system(jn_ctx *ctx, const jn_mech *m, unsigned flags, jn_system **out);

#ifdef __cplusplus
}
#endif
#endif
