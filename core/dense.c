/* LU with partial pivoting for small dense systems (core/dense.h), in place, for either storage
 * order and several right-hand sides, with a stated test for a negligible pivot and the two
 * answers the library needs to it: stop (a singular statics problem is the user's to fix) or
 * drop the unknown (a redundant constraint carries no force of its own). */
#include "core/dense.h"

#include <math.h>

double jn_dense_amax(const double *A, int n) {
  double amax = 0.0;
  for (long i = 0; i < (long)n * n; i++)
    amax = fmax(amax, fabs(A[i]));
  return amax;
}

int jn_dense_solve(double *A, int layout, int n, double *B, int nrhs, double tol, int policy) {
  double small = (tol > 0 ? tol : JN_DENSE_TOL) * jn_dense_amax(A, n);
  return jn_dense_solve_at(A, layout, n, B, nrhs, small, policy);
}

int jn_dense_solve_at(double *A, int layout, int n, double *B, int nrhs, double small, int policy) {
  /* (i, j) at A[i * si + j * sj] */
  int si = layout == JN_DENSE_COL_MAJOR ? 1 : n, sj = layout == JN_DENSE_COL_MAJOR ? n : 1;
#define AT(i, j) A[(long)(i)*si + (long)(j)*sj]
  for (int k = 0; k < n; k++) {
    int p = k;
    for (int i = k + 1; i < n; i++)
      if (fabs(AT(i, k)) > fabs(AT(p, k))) p = i;
    if (p != k) {
      for (int j = 0; j < n; j++) {
        double t = AT(k, j);
        AT(k, j) = AT(p, j), AT(p, j) = t;
      }
      for (int c = 0; c < nrhs; c++) {
        double t = B[(long)k * nrhs + c];
        B[(long)k * nrhs + c] = B[(long)p * nrhs + c], B[(long)p * nrhs + c] = t;
      }
    }
    if (!(fabs(AT(k, k)) > small)) {
      if (policy == JN_DENSE_STRICT) return k + 1;
      /* dropped: its pivot is marked 0 for the back substitution, and no row is eliminated
       * with it (every entry below is negligible as well: the pivot was the largest) */
      AT(k, k) = 0.0;
      continue;
    }
    for (int i = k + 1; i < n; i++) {
      double f = AT(i, k) / AT(k, k);
      if (f == 0.0) continue;
      for (int j = k; j < n; j++)
        AT(i, j) -= f * AT(k, j);
      for (int c = 0; c < nrhs; c++)
        B[(long)i * nrhs + c] -= f * B[(long)k * nrhs + c];
    }
  }
  for (int k = n - 1; k >= 0; k--)
    for (int c = 0; c < nrhs; c++) {
      if (AT(k, k) == 0.0) {
        B[(long)k * nrhs + c] = 0.0;
        continue;
      }
      double s = B[(long)k * nrhs + c];
      for (int j = k + 1; j < n; j++)
        s -= AT(k, j) * B[(long)j * nrhs + c];
      B[(long)k * nrhs + c] = s / AT(k, k);
    }
#undef AT
  return 0;
}
