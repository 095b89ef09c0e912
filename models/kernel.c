/* The element kernel (models/kernel.h): every evaluation of elements acting through B, on the
 * contiguous arrays of the mechanical form and the effective laws decoded when an element is
 * added. The loops take the branch as a bit vector and read each element's side and lift
 * through precomputed word/mask pairs, so no call branches on what kind of law an element
 * has; the arithmetic is the laws' own, in a fixed order, so every caller gets the same bits.
 * The lookup of an entry in the CSC patterns the tangents are assembled into is here too. */
#include <stdlib.h>
#include <string.h>

#include "models/kernel.h"

void jn_kernel_uv(const jn_mech *m, const double *y, double *U, double *V) {
  for (int e = 0; e < m->ne; e++)
    jn_kernel_uv_of(m, e, y, &U[e], &V[e]);
}

double jn_kernel_force(const jn_mech *m, int e, double U, double V, const jn_bits *bits) {
  return jn_elaw_force(jn_kernel_law(m, e, bits), U, V);
}

/* One element's contribution to a = -B^T F with its row of `nt` terms: written for a fixed
 * nt so that the compiler unrolls the row (a full car's corners have 4 terms, its tyres and a
 * network's links 1 and 2); the same operations in the same order as the general loop. */
static inline __attribute__((always_inline)) void
element_row(int nt, const int *restrict col, const double *restrict val, const double *restrict x,
            const double *restrict v, const jn_elaw *l, const double *sh, int ne,
            double *restrict a) {
  double U = 0.0, V = 0.0;
#pragma GCC unroll 4
  for (int k = 0; k < nt; k++) {
    U += val[k] * x[col[k]];
    V += val[k] * v[col[k]];
  }
  if (sh) U += sh[0], V += sh[ne]; /* the road under the element (NULL: decided at compile time) */
  double F = jn_elaw_force(l, U, V);
#pragma GCC unroll 4
  for (int k = 0; k < nt; k++)
    a[col[k]] -= val[k] * F;
}

/* The semi-active forces on reference velocities, cw W along each such element's row: a pass
 * over those elements only (none in most models), so the loop above stays as it was. */
static inline void ref_forces(const jn_mech *m, const jn_bits *bits, const double *v, double *a) {
  for (int i = 0; i < m->nref; i++) {
    int e = m->ref_el[i];
    const jn_elaw *l = jn_kernel_law(m, e, bits);
    if (l->cw == 0.0) continue;
    double F = l->cw * jn_kernel_ref_dot(m, e, v);
    for (int k = m->row[e]; k < m->row[e + 1]; k++)
      a[m->col[k]] -= m->val[k] * F;
  }
}

/* One body with or without the road's shift of every deflection (sh: dU then dV, 2 ne values).
 * Inlined into each caller, so the test on sh is decided at compile time. */
static inline __attribute__((always_inline)) void accel(const jn_mech *m, const double *y,
                                                        const jn_bits *bits,
                                                        const double *restrict sh,
                                                        double *restrict a) {
  const double *restrict x = y, *restrict v = y + m->n;
  const int *restrict row = m->row, *restrict col = m->col;
  const double *restrict val = m->val;
  int n = m->n, ne = m->ne;
  for (int i = 0; i < n; i++)
    a[i] = 0.0;
  for (int e = 0; e < ne; e++) {
    int k0 = row[e], nt = row[e + 1] - k0;
    const jn_elaw *l = jn_kernel_law(m, e, bits);
    const double *she = sh ? sh + e : NULL;
    switch (nt) { /* the structure of the row, never the law */
    case 1: element_row(1, col + k0, val + k0, x, v, l, she, ne, a); break;
    case 2: element_row(2, col + k0, val + k0, x, v, l, she, ne, a); break;
    case 4: element_row(4, col + k0, val + k0, x, v, l, she, ne, a); break;
    default: element_row(nt, col + k0, val + k0, x, v, l, she, ne, a); break;
    }
  }
  ref_forces(m, bits, v, a);
  /* times the inverse masses: a multiplication costs a fraction of a division */
  const double *restrict imass = m->imass;
  for (int i = 0; i < n; i++)
    a[i] *= imass[i];
}

void jn_kernel_ref_forces(const jn_mech *m, const jn_bits *bits, const double *v, double *a) {
  ref_forces(m, bits, v, a);
}

void jn_kernel_accel(const jn_mech *m, const double *y, const jn_bits *bits, double *a) {
  accel(m, y, bits, NULL, a);
}

void jn_kernel_accel_shift(const jn_mech *m, const double *y, const jn_bits *bits, const double *sh,
                           double *a) {
  accel(m, y, bits, sh, a);
}

void jn_kernel_tangents(const jn_mech *m, const double *y, const jn_bits *bits, double *dU,
                        double *dV) {
  for (int e = 0; e < m->ne; e++) {
    double U, V;
    jn_kernel_uv_of(m, e, y, &U, &V);
    const jn_elaw *l = jn_kernel_law(m, e, bits);
    dU[e] = jn_elaw_dU(l, U);
    dV[e] = jn_elaw_dV(l, V);
  }
}

void jn_kernel_dense(const jn_mech *m, const double *dU, const double *dV, double *K, double *C) {
  int n = m->n;
  if (K) memset(K, 0, (size_t)n * (size_t)n * sizeof *K);
  if (C) memset(C, 0, (size_t)n * (size_t)n * sizeof *C);
  for (int e = 0; e < m->ne; e++)
    for (int a = m->row[e]; a < m->row[e + 1]; a++)
      for (int b = m->row[e]; b < m->row[e + 1]; b++) {
        size_t at = (size_t)m->col[b] * (size_t)n + (size_t)m->col[a];
        if (K) K[at] += dU[e] * m->val[a] * m->val[b];
        if (C) C[at] += dV[e] * m->val[a] * m->val[b];
      }
}

/* cw B_e^T R_e (R_e the element's auxiliary row 1) into the n x n block at `at` (leading
 * dimension ld, column-major), each row a divided by mass a when `per_mass`, negated then: the
 * damping of a force cw W along the element's row. */
static void add_ref_block(const jn_mech *m, int e, double cw, double *at, int ld, int per_mass) {
  int r = m->xfirst[e], n = m->n;
  for (int a = m->row[e]; a < m->row[e + 1]; a++)
    for (int k = m->xptr[r]; k < m->xptr[r + 1]; k++) {
      double w = cw * m->val[a] * m->xval[k];
      if (per_mass) w = -w / m->mass[m->col[a]];
      at[(size_t)(per_mass ? n + m->xcol[k] : m->xcol[k]) * (size_t)ld + (size_t)m->col[a]] += w;
    }
}

void jn_kernel_jacobian(const jn_mech *m, const double *y, const jn_bits *bits, double *J) {
  int n = m->n, N = 2 * n;
  memset(J, 0, (size_t)N * (size_t)N * sizeof *J);
  for (int i = 0; i < n; i++)
    J[(n + i) * N + i] = 1.0;
  for (int e = 0; e < m->ne; e++) {
    double U, V;
    jn_kernel_uv_of(m, e, y, &U, &V);
    const jn_elaw *l = jn_kernel_law(m, e, bits);
    double dU = jn_elaw_dU(l, U), dV = jn_elaw_dV(l, V);
    for (int a = m->row[e]; a < m->row[e + 1]; a++)
      for (int b = m->row[e]; b < m->row[e + 1]; b++) {
        double w = -m->val[a] * m->val[b] / m->mass[m->col[a]];
        J[m->col[b] * N + n + m->col[a]] += w * dU;
        J[(n + m->col[b]) * N + n + m->col[a]] += w * dV;
      }
    if (l->cw != 0.0) add_ref_block(m, e, l->cw, J + n, N, 1);
  }
}

void jn_kernel_linear(const jn_mech *m, const jn_bits *bits, double *K, double *C) {
  int n = m->n;
  if (K) memset(K, 0, (size_t)n * (size_t)n * sizeof *K);
  if (C) memset(C, 0, (size_t)n * (size_t)n * sizeof *C);
  for (int e = 0; e < m->ne; e++) {
    const jn_elaw *l = jn_kernel_law(m, e, bits); /* lifted: a constant load, k = c = 0 */
    double k = l->k[1], c = l->c1;
    for (int a = m->row[e]; a < m->row[e + 1]; a++)
      for (int b = m->row[e]; b < m->row[e + 1]; b++) {
        size_t at = (size_t)m->col[b] * (size_t)n + (size_t)m->col[a];
        if (K) K[at] += k * m->val[a] * m->val[b];
        if (C) C[at] += c * m->val[a] * m->val[b];
      }
    if (C && l->cw != 0.0) add_ref_block(m, e, l->cw, C, n, 0);
  }
}

double jn_kernel_dissipation(const jn_mech *m, const double *y, const jn_bits *bits) {
  double P = 0.0;
  for (int e = 0; e < m->ne; e++) {
    double V = jn_kernel_row_dot(m, e, y + m->n);
    P += V * jn_kernel_damper_force(m, e, jn_kernel_law(m, e, bits), V, y + m->n);
  }
  return P;
}

int jn_csc_cmp_int(const void *a, const void *b) {
  int x = *(const int *)a, y = *(const int *)b;
  return (x > y) - (x < y);
}

int jn_csc_slot(const int *colptr, const int *rowind, int row, int col) {
  const int *lo = rowind + colptr[col];
  const int *hit =
      bsearch(&row, lo, (size_t)(colptr[col + 1] - colptr[col]), sizeof(int), jn_csc_cmp_int);
  return hit ? (int)(hit - rowind) : -1;
}
