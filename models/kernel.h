/* The element kernel, private to the library: the mechanical form laid out as contiguous
 * arrays (B by rows, the masses, every element's guards, and its law decoded once per state
 * of those guards into an effective law of plain coefficients), and the one set of functions that
 * evaluates it: the deflections, the element forces, the accelerations, the tangents dF/dU and
 * dF/dV, their assembly into stiffness and damping matrices, the energy and the dissipated power.
 * The simulator's flow and Jacobian (models/mech.c), linear modes, both NNM methods, the skeleton
 * and the ROM (analysis/) all evaluate elements through it, so that an element law is written
 * once: in the law table (models/laws.c), which decodes it into the effective form here. */
#ifndef JOUNCE_MODELS_KERNEL_H
#define JOUNCE_MODELS_KERNEL_H

#include <math.h>
#include <stddef.h>

#include "jounce/mech.h"

/* The law of one element in one state of its guards (a damper side, a valve stage, in or off
 * a stop, lifted), as the kernel evaluates it:
 *     F = f0 + sum_{p=1..deg} k[p] U^p + d0 + V (c1 + c3 V^2),
 * f0 the constant of the spring side (a stop's expansion, a lifted contact's preload: stored
 * energy) and d0 that of the damper side (a valve stage's intercept: dissipated with V). A
 * lifted contact is the law with only f0 = preload. */
typedef struct {
  double k[JN_SPRING_MAX_DEGREE + 1]; /* k[0] is 0 */
  double c1, c3, f0, d0;
  int deg; /* the highest non-zero spring degree (0: no spring) */
  /* A semi-active law's force on its reference velocity: F += cw W, W = the element's auxiliary
   * row 1 times x' (models/law_clipped.c); 0 for every other law. The kernel evaluates it in a
   * pass of its own over the elements that have one (jn_mech.ref_el). */
  double cw;
} jn_elaw;

/* sum_{p=1..deg} c[p - 1] U^p by Horner in U, unrolled (the same operations as the loop from
 * deg): the potentials' polynomial (jn_epot_spring), in the kernel and the specialised flow. */
static inline double jn_spring_horner(const double *c, int deg, double U) {
  double s = 0.0;
  switch (deg) {
  case 9: s = (s + c[8]) * U; /* fallthrough */
  case 8: s = (s + c[7]) * U; /* fallthrough */
  case 7: s = (s + c[6]) * U; /* fallthrough */
  case 6: s = (s + c[5]) * U; /* fallthrough */
  case 5: s = (s + c[4]) * U; /* fallthrough */
  case 4: s = (s + c[3]) * U; /* fallthrough */
  case 3: s = (s + c[2]) * U; /* fallthrough */
  case 2: s = (s + c[1]) * U; /* fallthrough */
  case 1: s = (s + c[0]) * U; /* fallthrough */
  default: break;
  }
  return s;
}

/* sum_{p=1..deg} k[p] U^p (k[0] is not read) as its odd and even halves, U (k1 + U2 (k3 + ...)) +
 * U2 (k2 + U2 (k4 + ...)), each by Horner in U2 = U^2: the spring evaluation of the kernel and of
 * the specialised flow (models/mech_fast.c). The presets' springs are odd (k1 U + k3 U^3 + ... + k7
 * U^7), so a half is zero and the other takes half of Horner's multiplications in U; the
 * specialised flow drops a half that is zero in every state of a run (here it adds U2 * 0 = +0,
 * so the numbers are the same up to the sign of a zero). */
static inline double jn_spring_eval(const double *k, int deg, double U) {
  double U2 = U * U, o = 0.0, e = 0.0;
  for (int p = deg - !(deg & 1); p >= 1; p -= 2)
    o = o * U2 + k[p];
  for (int p = deg - (deg & 1); p >= 2; p -= 2)
    e = e * U2 + k[p];
  return U * o + U2 * e;
}
static inline double jn_elaw_spring(const jn_elaw *l, double U) {
  return jn_spring_eval(l->k, l->deg, U);
}

/* The effective law's force, dF/dU and dF/dV: the only place these are written. */
static inline double jn_elaw_force(const jn_elaw *l, double U, double V) {
  return l->f0 + (jn_elaw_spring(l, U) + (l->d0 + V * (l->c1 + l->c3 * V * V)));
}
static inline double jn_elaw_dU(const jn_elaw *l, double U) {
  double s = 0.0;
  for (int p = l->deg; p >= 2; p--)
    s = (s + (double)p * l->k[p]) * U;
  return s + l->k[1];
}
static inline double jn_elaw_dV(const jn_elaw *l, double V) { return l->c1 + 3.0 * l->c3 * V * V; }
/* The damper part alone, d0 + V (c1 + c3 V^2). */
static inline double jn_elaw_damper(const jn_elaw *l, double V) {
  return l->d0 + V * (l->c1 + l->c3 * V * V);
}

/* A guard of an element, as its law declares it: g = sign (row . x + road) - c (on = ON_X,
 * a position guard such as a stop's U = gap) or the same on x' and the road's rate (ON_V, a
 * damper's V = 0, a valve's knee), or minus the load of a unilateral contact (ON_LOAD, the one
 * guard that is not affine). `row` 0 is the element's own deflection row, r >= 1 its
 * auxiliary row r (jn_mech_add_element_rows: a skyhook's body-corner velocity); `road` adds
 * the road under the element (own row only). Bit j of the branch is set exactly where g_j >= 0
 * (switching/'s sign rule). */
typedef enum { JN_GUARD_ON_X = 0, JN_GUARD_ON_V, JN_GUARD_ON_LOAD, JN_GUARD_ON_SLIDE } jn_guard_on;
/* ON_SLIDE: the sliding guard of an on-off semi-active damper (models/slide.c), which is no
 * sign of the state: its bit is set while the damper slides on its switching surface, and the
 * automaton's transition rule (models/mech.c) sets and clears it. */

typedef struct {
  int on, row, road;
  double sign, c;
  jn_guard_kind kind;
  const char *suffix; /* guard name = element name, or "<element>_<suffix>" after the first */
  const char *label;  /* what a set bit means: "rebound", "lifted", "in the rebound stop" */
  /* ON_V on an auxiliary row: plus mix times the element's own V_e (with the road's rate), so
   * that a guard may be a plane such as W - (c_min / c_ref) V = 0 (models/law_clipped.c) */
  double mix;
} jn_guard;

/* An on-off semi-active damper that can slide on its switching surface W = 0: its element,
 * the guards of W, of V and the sliding guard (models/slide.c). */
typedef struct {
  int e, gw, gv, gs;
} jn_slide_el;
#define JN_SLIDE_MAX 16

/* Most guards one element may have; its laws are indexed by their states (2^count). */
#define JN_ELEMENT_MAX_GUARDS 8

/* One key a law reads from its element's section of a model file (models/registry.c reads
 * every law's keys through this declaration, and the builders' lists of allowed keys and
 * docs/models.md's table come from it): what users see (jounce/mech.h), and the double of
 * jn_law it sets, at byte offset `off` (JN_LAW_AT), with the next double as well where `both`
 * (a linear damper's c sets c1[0] and c1[1]). */
typedef struct {
  jn_law_key k;
  size_t off;
  int both;
} jn_law_keydef;
#define JN_LAW_AT(member) offsetof(jn_law, member)
/* A key of range 0 .. HUGE_VAL (the laws' keys so far) setting `member` of jn_law, with flags
 * (JN_LK_*), read only after key `after` and at least (JN_LK_STRICT: beyond) key `above`
 * (either NULL); JN_LAW_KEY without those; JN_LAW_KEYS_END ends a law's list. */
enum { JN_LK_REQUIRED = 1, JN_LK_POSITIVE = 2, JN_LK_STRICT = 4, JN_LK_BOTH = 8 };
#define JN_LAW_KEY_AFTER(name, unit, doc, member, flags, after, above)                             \
  {                                                                                                \
    {name,                                                                                         \
     unit,                                                                                         \
     doc,                                                                                          \
     0.0,                                                                                          \
     HUGE_VAL,                                                                                     \
     ((flags)&JN_LK_POSITIVE) != 0,                                                                \
     ((flags)&JN_LK_REQUIRED) != 0,                                                                \
     0.0,                                                                                          \
     after,                                                                                        \
     above,                                                                                        \
     ((flags)&JN_LK_STRICT) != 0},                                                                 \
        JN_LAW_AT(member), ((flags)&JN_LK_BOTH) != 0                                               \
  }
#define JN_LAW_KEY(name, unit, doc, member, flags)                                                 \
  JN_LAW_KEY_AFTER(name, unit, doc, member, flags, NULL, NULL)
#define JN_LAW_KEYS_END                                                                            \
  { {NULL, NULL, NULL, 0.0, 0.0, 0, 0, 0.0, NULL, NULL, 0}, 0, 0 }
/* The damper keys every law with c1 per side shares (piecewise-linear, -cubic, stiffening) */
#define JN_LAW_KEYS_C1_SIDES                                                                       \
  JN_LAW_KEY("c1_compression", "N s/m", "damping in compression (V < 0)", c1[0], JN_LK_REQUIRED),  \
      JN_LAW_KEY("c1_rebound", "N s/m", "damping in rebound (V >= 0)", c1[1], JN_LK_REQUIRED)
/* Most keys one law may declare. */
#define JN_LAW_MAX_KEYS 16

/* Which velocity a semi-active law refers to (its element's auxiliary row 1, built by the
 * model): none, the body's where the damper is attached (skyhook), the wheel's (groundhook). */
enum { JN_REF_NONE = 0, JN_REF_BODY, JN_REF_WHEEL };

/* One registered element law: its name (as in model files), the check of its coefficients,
 * its guards (written to out, the count returned; with the element's own after them at most
 * JN_ELEMENT_MAX_GUARDS), its decoding into the effective law for the states of those guards
 * (bit i of `state` set where its guard i is >= 0), and its linearised twin (a smooth law).
 * models/laws.c holds the table; the contact is the element's, its guard after the law's. */
typedef struct {
  const char *name;
  /* NULL when the coefficients fit; otherwise a short phrase saying what does not */
  const char *(*check)(const jn_law *law);
  int (*guards)(const jn_law *law, jn_guard *out);
  void (*decode)(const jn_law *law, unsigned state, jn_elaw *out);
  void (*linearize)(jn_law *law);
  /* its keys in model files, in the order they are read, ended by one with key NULL (NULL: a
   * law without keys), and the reference velocity it needs (JN_REF_*) */
  const jn_law_keydef *keys;
  int ref;
} jn_law_kind;

/* The kind of a law id, or NULL for an id that is not registered. */
const jn_law_kind *jn_law_kind_get(jn_damper_law id);
/* The guards of a two-sided damper (compression / rebound): one, g = V_e. */
int jn_law_damper_guard(const jn_law *law, jn_guard *out);
/* The stops of a law (models/law_stop.c): how many (0 .. 2), their guards (compression
 * first), the check of their coefficients (NULL when they fit), the stop springs of the
 * engaged ones (bit i of `state` for stop i) added to out, and their potential at U. */
int jn_law_n_stops(const jn_law *law);
int jn_law_stop_guards(const jn_law *law, jn_guard *out);
const char *jn_law_stop_check(const jn_law *law);
void jn_law_stop_decode(const jn_law *law, unsigned state, jn_elaw *out);

/* An element's potential decoded once: its spring's k_p / (p + 1), its stops' stop_k_p /
 * (p + 1) on the excess beyond each gap, a contact's lift deflection and the potential there.
 * The energy (jn_mech_energy, at every output point of a run) evaluates it without decoding
 * the law; jn_law_element_potential is jn_law_epot then jn_epot_eval. */
typedef struct {
  double k[JN_SPRING_MAX_DEGREE + 1];
  int deg; /* the spring's degree (0: none) */
  double stop[2][JN_SPRING_MAX_DEGREE + 1];
  int sdeg[2]; /* each stop's highest non-zero degree, 0 without that stop */
  double gap[2];
  int contact;
  double lift, at_lift, preload; /* a contact's lift deflection, potential there, preload */
} jn_epot;
void jn_law_epot(const jn_law *law, jn_epot *out);
/* The stops' part of both (models/law_stop.c). */
void jn_law_stop_epot(const jn_law *law, jn_epot *out);
double jn_epot_stops(const jn_epot *p, double U);
/* The spring's potential, sum_p k_p U^(p+1) / (p + 1) by Horner from its degree (the spring's
 * Horner, unrolled, times U). */
static inline double jn_epot_spring(const jn_epot *p, double U) {
  return jn_spring_horner(p->k + 1, p->deg, U) * U;
}
/* The element's potential at U: the spring's and the stops', or across a contact's lift-off
 * the potential at the lift plus the preload's work beyond it. */
static inline double jn_epot_eval(const jn_epot *p, double U) {
  if (p->contact)
    return U <= p->lift ? jn_epot_spring(p, U) : p->at_lift + p->preload * (U - p->lift);
  double P = jn_epot_spring(p, U);
  return p->sdeg[0] || p->sdeg[1] ? P + jn_epot_stops(p, U) : P + 0.0;
}
/* Every guard of an element with `law`, in order: its law's, its stops', then the contact's
 * (at most JN_ELEMENT_MAX_GUARDS); returns the count. */
int jn_law_guards(const jn_law *law, jn_guard *out);
/* The effective law of `law` with its guards (jn_law_guards) in `state`, spring trimmed to its
 * degree. A lifted contact is the law with only f0 = preload, whatever the other guards say. */
void jn_law_decode(const jn_law *law, unsigned state, jn_elaw *out);

/* The mechanical form, kernel view. Element e has the terms row[e] .. row[e + 1] - 1 of col
 * and val, the guards gfirst[e] .. gfirst[e] + gcount[e] - 1 (gfirst 0 without guards) and the
 * effective laws eff[eoff[e] + s], s the states of its guards as bits (jn_kernel_law), decoded
 * once when the element is added, so that no call branches on what the element is. */
struct jn_mech {
  jn_ctx *ctx;
  int n;
  char **names;
  double *mass;
  double *imass; /* 1 / mass, the accelerations' factor (the second half of mass's block) */
  int ne, cap, nnzb, capb;
  char **ename;
  jn_law *law;  /* ne: as given */
  jn_epot *pot; /* ne: each element's potential, decoded when it is added */
  jn_elaw *eff; /* neff: element e's 2^gcount[e] laws from eoff[e] */
  int neff, capeff;
  int *eoff;   /* ne */
  int *row;    /* ne + 1 */
  int *col;    /* nnzb */
  double *val; /* nnzb */
  int *gfirst, *gcount;
  int *cbit; /* ne: the contact's guard among the element's (0-based), or -1 */
  /* Auxiliary rows of element e, its rows 1 .. xcount[e]: rows xfirst[e] .. of xptr/xcol/xval */
  int *xfirst, *xcount;
  int nx, capx, capxb;
  int *xptr, *xcol;
  double *xval;
  int ng, capg;
  int *guard_el;
  jn_guard *gspec; /* ng */
  /* Base motion: element e's deflection is B_e x + rcoef[e] r(t) and its rate B_e x' +
   * rcoef[e] r'(t), r read from `road` on track rtrack[e] at roff[e] behind the front axle
   * (rcoef 0: not on the road). The road is not owned; NULL is a flat road. */
  double *rcoef, *roff;
  int *rtrack;
  int nroad; /* elements with rcoef != 0 */
  const jn_road *road;
  /* Semi-active laws: the elements whose force has a term on their reference velocity (cw of
   * some state), and the on-off dampers that can slide (models/slide.c). */
  int nref, capref;
  int *ref_el;
  int nslide;
  jn_slide_el slide[JN_SLIDE_MAX];
  /* Harmonic forces: force k is famp[k] sin(2 pi ffreq[k] t + fphase[k]) on coordinate
   * fcoord[k]. */
  int nforce, capf;
  int *fcoord;
  double *famp, *ffreq, *fphase;
  /* Rigid stops and dry friction attached to elements (models/hybrid.h), or NULL. */
  struct jn_hybrid *hy;
};

/* Bits first .. first + count - 1 of a bit vector, as an unsigned (count <= 32). */
static inline unsigned jn_bits_field(const jn_bits *bits, int first, int count) {
  int w = first >> 6, s = first & 63;
  jn_bits v = bits[w] >> s;
  if (s + count > 64) v |= bits[w + 1] << (64 - s);
  return (unsigned)(v & (((jn_bits)1 << count) - 1));
}

/* Sets (on != 0) or clears bit j of a bit vector. */
static inline void jn_bits_put(jn_bits *bits, int j, int on) {
  jn_bits mask = (jn_bits)1 << (j & 63);
  bits[j >> 6] = on ? bits[j >> 6] | mask : bits[j >> 6] & ~mask;
}

/* Row e of B times x: U_e for x the positions, V_e for the velocities, its rate for the
 * accelerations. */
static inline double jn_kernel_row_dot(const jn_mech *m, int e, const double *x) {
  double u = 0.0;
  for (int k = m->row[e]; k < m->row[e + 1]; k++)
    u += m->val[k] * x[m->col[k]];
  return u;
}
/* U_e and V_e of element e at y = [x, x'], in one pass. */
static inline void jn_kernel_uv_of(const jn_mech *m, int e, const double *y, double *U, double *V) {
  const double *v = y + m->n;
  double u = 0.0, w = 0.0;
  for (int k = m->row[e]; k < m->row[e + 1]; k++) {
    u += m->val[k] * y[m->col[k]];
    w += m->val[k] * v[m->col[k]];
  }
  *U = u;
  *V = w;
}

/* Auxiliary row 1 of element e times x: a semi-active law's reference velocity W for x the
 * velocities (times its guard's sign), its rate for the accelerations; 0 without the row. */
static inline double jn_kernel_ref_dot(const jn_mech *m, int e, const double *x) {
  if (m->xcount[e] < 1) return 0.0;
  int r = m->xfirst[e];
  double w = 0.0;
  for (int k = m->xptr[r]; k < m->xptr[r + 1]; k++)
    w += m->xval[k] * x[m->xcol[k]];
  return w;
}

/* The damper part of element e's force with law l at rate V, velocities v: V (c1 + c3 V^2)
 * plus a semi-active law's cw W. */
static inline double jn_kernel_damper_force(const jn_mech *m, int e, const jn_elaw *l, double V,
                                            const double *v) {
  double F = jn_elaw_damper(l, V);
  return l->cw != 0.0 ? F + l->cw * jn_kernel_ref_dot(m, e, v) : F;
}

/* U = B x and V = B x' of every element (y = [x, x']). */
void jn_kernel_uv(const jn_mech *m, const double *y, double *U, double *V);
/* The force of element e at (U, V) in branch `bits`. */
double jn_kernel_force(const jn_mech *m, int e, double U, double V, const jn_bits *bits);
/* Accelerations a = -M^-1 B^T F(Bx, Bx') in branch `bits`. */
void jn_kernel_accel(const jn_mech *m, const double *y, const jn_bits *bits, double *a);
/* Per element dF/dU and dF/dV at y in branch `bits` (zero for a lifted contact). */
void jn_kernel_tangents(const jn_mech *m, const double *y, const jn_bits *bits, double *dU,
                        double *dV);
/* K = B^T diag(dU) B and C = B^T diag(dV) B, n x n column-major, overwritten (either may be
 * NULL; dU or dV NULL when its matrix is). */
void jn_kernel_dense(const jn_mech *m, const double *dU, const double *dV, double *K, double *C);
/* The Jacobian of the flow y' = [x', a(y)] at y in branch `bits`, 2n x 2n column-major,
 * overwritten: [[0, I], [-M^-1 B^T dU B, -M^-1 B^T dV B]]. */
void jn_kernel_jacobian(const jn_mech *m, const double *y, const jn_bits *bits, double *J);
/* The linear stiffness and damping of branch `bits` at rest, n x n column-major. */
void jn_kernel_linear(const jn_mech *m, const jn_bits *bits, double *K, double *C);
/* Power dissipated by the dampers in branch `bits`. */
double jn_kernel_dissipation(const jn_mech *m, const double *y, const jn_bits *bits);
/* The states of element e's guards in branch `bits`, bit i for its guard i. */
static inline unsigned jn_kernel_state(const jn_mech *m, int e, const jn_bits *bits) {
  return jn_bits_field(bits, m->gfirst[e], m->gcount[e]);
}
/* Non-zero when element e is a lifted contact in branch `bits`. */
static inline int jn_kernel_lifted(const jn_mech *m, int e, const jn_bits *bits) {
  return m->cbit[e] >= 0 && ((jn_kernel_state(m, e, bits) >> m->cbit[e]) & 1u);
}
/* The effective law of element e in branch `bits`. */
static inline const jn_elaw *jn_kernel_law(const jn_mech *m, int e, const jn_bits *bits) {
  return &m->eff[m->eoff[e] + jn_kernel_state(m, e, bits)];
}
/* Accelerations with every element's deflection and rate shifted by the road (sh: dU for the
 * ne elements, then dV; jn_mech_road_shift) in branch `bits`: the general flow of a model
 * driven by a road (the simulator's is models/mech_fast.h's, the same numbers). */
void jn_kernel_accel_shift(const jn_mech *m, const double *y, const jn_bits *bits, const double *sh,
                           double *a);
/* The accelerations of the mechanical form's flow at time t in branch `bits`, the road's shift
 * (left in sh, 2 ne values of scratch) and the harmonic forces included: what the flow of
 * jn_mech_system computes, for the start rule and the output quantities. */
void jn_mech_accel_at(const jn_mech *m, double t, const double *y, const jn_bits *bits, double *sh,
                      double *a);
/* The semi-active forces cw W of branch `bits` along their elements' rows, subtracted from a
 * (not yet divided by the masses), v the velocities: the pass jn_kernel_accel makes after the
 * elements' own forces. */
void jn_kernel_ref_forces(const jn_mech *m, const jn_bits *bits, const double *v, double *a);

/* The CSC patterns the tangents are assembled into (the simulator's Jacobian, models/mech.c, and
 * the hybrid system's, models/hybrid.c): the qsort order of row indices, and the slot of entry
 * (row, col) in a pattern whose row indices are sorted within each column; -1 when the pattern
 * does not hold it. */
int jn_csc_cmp_int(const void *a, const void *b);
int jn_csc_slot(const int *colptr, const int *rowind, int row, int col);

#endif
