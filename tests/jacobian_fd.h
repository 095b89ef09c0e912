/* The check every law's tests make of the simulator's Jacobian: the analytic sparse Jacobian of
 * a system in one branch against central differences of its flow. Include after cmocka.h. */
#ifndef JOUNCE_TESTS_JACOBIAN_FD_H
#define JOUNCE_TESTS_JACOBIAN_FD_H

#include <math.h>
#include <string.h>

#include "jounce/jounce.h"
#include "testutil.h"

/* Every entry of d's Jacobian in `branch` at y within tol (|fd| + 1) of the central difference
 * with step h; y (at most 8 states) is perturbed and restored. */
static inline void jn_test_jacobian_fd(const jn_system_desc *d, double *y, int branch, double h,
                                       double tol) {
  enum { MAXN = 8 };
  int n = d->n;
  double f1[MAXN], f2[MAXN], val[MAXN * MAXN * 2], J[MAXN * MAXN];
  assert_true(n <= MAXN && d->nnz <= MAXN * MAXN * 2);
  assert_int_equal(d->jac(0.0, y, val, branch, d->user_data), 0);
  memset(J, 0, sizeof J);
  for (int c = 0; c < n; c++)
    for (int k = d->colptr[c]; k < d->colptr[c + 1]; k++)
      J[d->rowind[k] + c * n] = val[k];
  for (int c = 0; c < n; c++) {
    double keep = y[c];
    y[c] = keep + h;
    d->flow(0.0, y, f1, branch, d->user_data);
    y[c] = keep - h;
    d->flow(0.0, y, f2, branch, d->user_data);
    y[c] = keep;
    for (int r = 0; r < n; r++) {
      double fd = (f1[r] - f2[r]) / (2 * h);
      assert_close(J[r + c * n], fd, tol * (fabs(fd) + 1.0));
    }
  }
}

#endif
