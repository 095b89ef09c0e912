/* The element kernel (models/kernel.h): every evaluation of elements acting through B, on the
 * contiguous arrays of the mechanical form and the effective laws decoded when an element is
 * added. The loops take the branch as a bit vector and read each element's side and lift
 * through precomputed word/mask pairs, so no call branches on what kind of law an element
 * has; the arithmetic is the laws' own, in a fixed order, so every caller gets the same bits. */
#include <string.h>

#include "models/kernel.h"

void jn_kernel_uv(const jn_mech *m, const double *y, double *U, double *V) {
  for (int e = 0; e < m->ne; e++)
    jn_kernel_uv_of(m, e, y, &U[e], &V[e]);
}

double jn_kernel_force(const jn_mech *m, int e, double U, double V, const jn_bits *bits) {
  return jn_elaw_force(jn_kernel_law(m, e, bits), U, V);
}

void jn_kernel_resolve(const jn_mech *m, const jn_bits *bits, const jn_elaw **laws) {
  for (int e = 0; e < m->ne; e++)
    laws[e] = jn_kernel_law(m, e, bits);
}

/* One body for both ways of naming the branch: resolved laws (tab) or bits. Inlined into
 * each caller, so the test on tab is decided at compile time. */
static inline __attribute__((always_inline)) void accel(const jn_mech *m, const double *y,
                                                        const jn_bits *bits,
                                                        const jn_elaw *const *tab,
                                                        double *restrict a) {
  const double *restrict x = y, *restrict v = y + m->n;
  const int *restrict row = m->row, *restrict col = m->col;
  const double *restrict val = m->val;
  int n = m->n, ne = m->ne;
  for (int i = 0; i < n; i++)
    a[i] = 0.0;
  for (int e = 0; e < ne; e++) {
    int k0 = row[e], k1 = row[e + 1];
    double U = 0.0, V = 0.0;
    for (int k = k0; k < k1; k++) {
      double c = val[k];
      int j = col[k];
      U += c * x[j];
      V += c * v[j];
    }
    double F = jn_elaw_force(tab ? tab[e] : jn_kernel_law(m, e, bits), U, V);
    for (int k = k0; k < k1; k++)
      a[col[k]] -= val[k] * F;
  }
  const double *restrict mass = m->mass;
  for (int i = 0; i < n; i++)
    a[i] /= mass[i];
}

void jn_kernel_accel(const jn_mech *m, const double *y, const jn_bits *bits, double *a) {
  accel(m, y, bits, NULL, a);
}

void jn_kernel_accel_laws(const jn_mech *m, const double *y, const jn_elaw *const *laws,
                          double *a) {
  accel(m, y, NULL, laws, a);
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
  }
}

double jn_kernel_dissipation(const jn_mech *m, const double *y, const jn_bits *bits) {
  double P = 0.0;
  for (int e = 0; e < m->ne; e++) {
    double V = jn_kernel_row_dot(m, e, y + m->n);
    P += V * jn_elaw_damper(jn_kernel_law(m, e, bits), V);
  }
  return P;
}
