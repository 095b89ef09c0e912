/* Private helpers shared by the analysis/ modules: what a branch mask means for each element
 * of the mechanical form. */
#ifndef JOUNCE_ANALYSIS_INTERNAL_H
#define JOUNCE_ANALYSIS_INTERNAL_H

#include "jounce/mech.h"

/* Per element: rebound[e] = the damper's branch bit (0 for a smooth damper), lifted[e] = 1
 * where the element's unilateral contact is lifted in `branch` (either array may be NULL).
 * Returns the number of lifted elements: the origin is no equilibrium of such a branch. */
static inline int jn_an_branch_bits(const jn_mech *m, int branch, int *rebound, int *lifted) {
  int ne = jn_mech_n_elements(m), nl = 0;
  for (int e = 0; e < ne; e++) {
    if (rebound) rebound[e] = 0;
    if (lifted) lifted[e] = 0;
  }
  for (int j = 0; j < jn_mech_n_guards(m); j++) {
    int e = jn_mech_guard_element(m, j), bit = (branch >> j) & 1;
    if (jn_mech_guard_is_contact(m, j)) {
      if (lifted) lifted[e] = bit;
      nl += bit;
    } else if (rebound) {
      rebound[e] = bit;
    }
  }
  return nl;
}

/* The element laws in time scaled by 1/w, F(U, w Vh) / w^2, 12 values per element in kh (the
 * spring k0..k9, then c1 and c3 of the element's branch), and the scaled linear state matrix
 * they give, added into A (2 ndof square, row-major, zeroed by the caller). Both NNM methods
 * solve their recursions in this scaling, so that the conditioning they report means
 * something. */
static inline void jn_an_scaled_laws(const jn_mech *m, const int *rebound, double w, double *kh,
                                     double *A) {
  int n = jn_mech_ndof(m), N = 2 * n, ne = jn_mech_n_elements(m);
  for (int e = 0; e < ne; e++) {
    const jn_law *law = jn_mech_element_law(m, e);
    double *k = kh + 12 * e;
    for (int p = 0; p <= JN_SPRING_MAX_DEGREE; p++)
      k[p] = law->k[p] / (w * w);
    k[10] = law->c1[rebound[e]] / w;
    k[11] = law->c3[rebound[e]] * w;
  }
  for (int i = 0; i < n; i++)
    A[(n + i) * N + i] = 1.0;
  for (int e = 0; e < ne; e++) {
    const int *coord;
    const double *coef;
    int nt = jn_mech_element_row(m, e, &coord, &coef);
    const double *k = kh + 12 * e;
    for (int a = 0; a < nt; a++)
      for (int b = 0; b < nt; b++) {
        double wab = -coef[a] * coef[b] / jn_mech_mass(m, coord[a]);
        A[coord[b] * N + n + coord[a]] += wab * k[1];
        A[(n + coord[b]) * N + n + coord[a]] += wab * k[10];
      }
  }
}

#endif
