/* The check every law's tests make of the simulator's Jacobian: the analytic sparse Jacobian of
 * a system in one branch against central differences of its flow, as the largest error over
 * its entries (jn_test_jacobian_worst) or as an assertion (jn_test_jacobian_fd). Include after
 * cmocka.h. */
#ifndef JOUNCE_TESTS_JACOBIAN_FD_H
#define JOUNCE_TESTS_JACOBIAN_FD_H

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "jounce/jounce.h"
#include "testutil.h"

/* How a difference is weighed: against the central difference (|J - FD| / (|FD| + 1)) or
 * against the analytic entry (|J - FD| / (|J| + 1)). */
typedef enum { JN_FD_SCALE_FD, JN_FD_SCALE_JAC } jn_fd_scale;

/* The largest weighed difference between d's Jacobian in `branch` at y and the central
 * difference of its flow in each state c, with step h (floor 0) or h (|y_c| + floor) (floor
 * > 0, a step relative to the state); a NaN anywhere is the result. y is perturbed and
 * restored. Fails the test when the Jacobian cannot be evaluated. */
static inline double jn_test_jacobian_worst(const jn_system_desc *d, double *y, int branch,
                                            double h, double floor, jn_fd_scale scale) {
  int n = d->n;
  double *f1 = calloc((size_t)n, sizeof *f1), *f2 = calloc((size_t)n, sizeof *f2);
  double *val = calloc((size_t)d->nnz + 1, sizeof *val);
  double *J = calloc((size_t)n * (size_t)n, sizeof *J), worst = 0.0;
  assert_true(f1 && f2 && val && J);
  assert_int_equal(d->jac(0.0, y, val, branch, d->user_data), 0);
  for (int c = 0; c < n; c++)
    for (int k = d->colptr[c]; k < d->colptr[c + 1]; k++)
      J[d->rowind[k] + c * n] = val[k];
  for (int c = 0; c < n; c++) {
    double keep = y[c], step = floor > 0 ? h * (fabs(keep) + floor) : h;
    y[c] = keep + step;
    d->flow(0.0, y, f1, branch, d->user_data);
    y[c] = keep - step;
    d->flow(0.0, y, f2, branch, d->user_data);
    y[c] = keep;
    for (int r = 0; r < n; r++) {
      double fd = (f1[r] - f2[r]) / (2 * step), an = J[r + c * n];
      double err = fabs(an - fd) / (fabs(scale == JN_FD_SCALE_FD ? fd : an) + 1.0);
      if (!(err <= worst) && !isnan(worst)) worst = err;
    }
  }
  free(f1), free(f2), free(val), free(J);
  return worst;
}

/* Every entry of d's Jacobian in `branch` at y within tol (|fd| + 1) of the central difference
 * with step h. */
static inline void jn_test_jacobian_fd(const jn_system_desc *d, double *y, int branch, double h,
                                       double tol) {
  double worst = jn_test_jacobian_worst(d, y, branch, h, 0.0, JN_FD_SCALE_FD);
  if (!(worst <= tol)) {
    print_error("branch %d: |J - FD| / (|FD| + 1) = %.3g > %.3g\n", branch, worst, tol);
    fail();
  }
}

#endif
