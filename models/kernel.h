/* The element kernel, private to the library: the mechanical form laid out as contiguous
 * arrays (B by rows, the masses, and every element's law decoded once per damper side into an
 * effective law of plain coefficients), and the one set of functions that evaluates it: the
 * deflections, the element forces, the accelerations, the tangents dF/dU and dF/dV, their
 * assembly into stiffness and damping matrices, the energy and the dissipated power. The
 * simulator's flow and Jacobian (models/mech.c), linear modes, both NNM methods, the skeleton
 * and the ROM (analysis/) all evaluate elements through it, so that an element law is written
 * once: in the law table (models/laws.c), which decodes it into the effective form here. */
#ifndef JOUNCE_MODELS_KERNEL_H
#define JOUNCE_MODELS_KERNEL_H

#include "jounce/mech.h"

/* The law of one element in one state (damper side compression 0 or rebound 1, or lifted), as
 * the kernel evaluates it: F = f0 + sum_{p=1..deg} k[p] U^p + V (c1 + c3 V^2). A lifted
 * contact is the law with only f0 = preload. */
typedef struct {
  double k[JN_SPRING_MAX_DEGREE + 1]; /* k[0] is 0 */
  double c1, c3, f0;
  int deg; /* the highest non-zero spring degree (0: no spring) */
} jn_elaw;

/* sum_{p=1..deg} k[p] U^p by Horner, unrolled (the same operations as the loop from deg). */
static inline double jn_elaw_spring(const jn_elaw *l, double U) {
  const double *k = l->k;
  double s = 0.0;
  switch (l->deg) {
  case 9: s = (s + k[9]) * U; /* fallthrough */
  case 8: s = (s + k[8]) * U; /* fallthrough */
  case 7: s = (s + k[7]) * U; /* fallthrough */
  case 6: s = (s + k[6]) * U; /* fallthrough */
  case 5: s = (s + k[5]) * U; /* fallthrough */
  case 4: s = (s + k[4]) * U; /* fallthrough */
  case 3: s = (s + k[3]) * U; /* fallthrough */
  case 2: s = (s + k[2]) * U; /* fallthrough */
  case 1: s = (s + k[1]) * U; /* fallthrough */
  default: break;
  }
  return s;
}

/* The effective law's force, dF/dU and dF/dV: the only place these are written. */
static inline double jn_elaw_force(const jn_elaw *l, double U, double V) {
  return l->f0 + (jn_elaw_spring(l, U) + V * (l->c1 + l->c3 * V * V));
}
static inline double jn_elaw_dU(const jn_elaw *l, double U) {
  double s = 0.0;
  for (int p = l->deg; p >= 2; p--)
    s = (s + (double)p * l->k[p]) * U;
  return s + l->k[1];
}
static inline double jn_elaw_dV(const jn_elaw *l, double V) { return l->c1 + 3.0 * l->c3 * V * V; }
/* The damper part alone, V (c1 + c3 V^2). */
static inline double jn_elaw_damper(const jn_elaw *l, double V) {
  return V * (l->c1 + l->c3 * V * V);
}

/* One registered element law: its name (as in model files), whether it has a guard on
 * V = 0 (two sides), the check of its coefficients, its decoding into an effective law per
 * side, and its linearised twin (a smooth law). models/laws.c holds the table. */
typedef struct {
  const char *name;
  int piecewise;
  /* NULL when the coefficients fit; otherwise a short phrase saying what does not */
  const char *(*check)(const jn_law *law);
  void (*decode)(const jn_law *law, int side, jn_elaw *out);
  void (*linearize)(jn_law *law);
} jn_law_kind;

/* The kind of a law id, or NULL for an id that is not registered. */
const jn_law_kind *jn_law_kind_get(jn_damper_law id);
/* The effective law of `law` on `side`, its spring trimmed to its degree. */
void jn_law_decode(const jn_law *law, int side, jn_elaw *out);

/* The mechanical form, kernel view. Element e has the terms row[e] .. row[e + 1] - 1 of col
 * and val; its rebound bit is (bits[rw[e]] & rm[e]) != 0 and its lifted bit (bits[lw[e]] &
 * lm[e]) != 0 (mask 0 for an element without that guard), so that no call branches on what
 * the element is. */
struct jn_mech {
  jn_ctx *ctx;
  int n;
  char **names;
  double *mass;
  int ne, cap, nnzb, capb;
  char **ename;
  jn_law *law;  /* ne: as given */
  jn_elaw *eff; /* 3 ne: [3 e + side], [3 e + 2] lifted */
  int *row;     /* ne + 1 */
  int *col;     /* nnzb */
  double *val;  /* nnzb */
  int *guard;   /* ne: guard index of the piecewise damper, or -1 */
  int *cguard;  /* ne: guard index of the contact, or -1 */
  int *rw, *lw; /* ne: bit-vector words */
  jn_bits *rm, *lm;
  int ng;
  int *guard_el;
  int *guard_contact;
  /* Base motion: element e's deflection is B_e x + rcoef[e] r(t) and its rate B_e x' +
   * rcoef[e] r'(t), r read from `road` on track rtrack[e] at roff[e] behind the front axle
   * (rcoef 0: not on the road). The road is not owned; NULL is a flat road. */
  double *rcoef, *roff;
  int *rtrack;
  int nroad; /* elements with rcoef != 0 */
  const jn_road *road;
  /* Rigid stops and dry friction attached to elements (models/hybrid.h), or NULL. */
  struct jn_hybrid *hy;
};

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
/* The rebound side (0 or 1) and the lifted flag of element e in branch `bits`. */
static inline int jn_kernel_side(const jn_mech *m, int e, const jn_bits *bits) {
  return (bits[m->rw[e]] & m->rm[e]) != 0;
}
static inline int jn_kernel_lifted(const jn_mech *m, int e, const jn_bits *bits) {
  return (bits[m->lw[e]] & m->lm[e]) != 0;
}
/* The effective law of element e in branch `bits`: its side's, or the lifted one. */
static inline const jn_elaw *jn_kernel_law(const jn_mech *m, int e, const jn_bits *bits) {
  int s = jn_kernel_side(m, e, bits), l = jn_kernel_lifted(m, e, bits);
  return &m->eff[3 * e + s + 2 * l - (s & l)];
}
/* Accelerations with every element's deflection and rate shifted by the road (sh: dU for the
 * ne elements, then dV; jn_mech_road_shift), in branch `laws` (resolved) or, when laws is
 * NULL, `bits`: the flow of a model driven by a road. */
void jn_kernel_accel_shift(const jn_mech *m, const double *y, const jn_bits *bits,
                           const jn_elaw *const *laws, const double *sh, double *a);
/* The effective law of every element in branch `bits`, into laws (ne pointers). */
void jn_kernel_resolve(const jn_mech *m, const jn_bits *bits, const jn_elaw **laws);
/* Accelerations with the laws already resolved (jn_kernel_resolve): the flow's hot path. */
void jn_kernel_accel_laws(const jn_mech *m, const double *y, const jn_elaw *const *laws, double *a);

#endif
