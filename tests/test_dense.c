/* The small dense solver of core/dense.c (the one LU with partial pivoting behind the
 * multipliers of held and sliding constraints and the statics of the outputs): random systems
 * in both storage orders and several right-hand sides against LAPACK's dgesv; a 2 x 2 against
 * Cramer's rule; an exactly singular and a near-singular matrix on both sides of the stated
 * tolerance; the drop policy on a redundant (consistent) Gram system, whose answer must still
 * solve it with the dropped unknown 0. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <lapacke.h>

#include "core/dense.h"
#include "testutil.h"

/* A reproducible uniform number in [-1, 1). */
static double uniform(unsigned long *state) {
  *state = *state * 6364136223846793005ul + 1442695040888963407ul;
  return (double)(*state >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

static void test_random_against_lapack(void **st) {
  (void)st;
  unsigned long seed = 12345;
  enum { NMAX = 12, RMAX = 3 };
  for (int n = 1; n <= NMAX; n++)
    for (int nrhs = 1; nrhs <= RMAX; nrhs++)
      for (int layout = 0; layout < 2; layout++) {
        double A[NMAX * NMAX], Acm[NMAX * NMAX], B[NMAX * RMAX], Bcm[NMAX * RMAX];
        lapack_int ipiv[NMAX];
        for (int i = 0; i < n; i++)
          for (int j = 0; j < n; j++) {
            /* rows scaled over 1e-3 .. 1e3: pivoting matters, conditioning stays moderate */
            double a = uniform(&seed) * pow(10.0, 3.0 * ((double)i / NMAX * 2.0 - 1.0));
            A[layout == JN_DENSE_ROW_MAJOR ? i * n + j : j * n + i] = a;
            Acm[j * n + i] = a;
          }
        for (int i = 0; i < n; i++)
          for (int c = 0; c < nrhs; c++)
            B[i * nrhs + c] = Bcm[c * n + i] = uniform(&seed);
        assert_int_equal(LAPACKE_dgesv(LAPACK_COL_MAJOR, n, nrhs, Acm, n, ipiv, Bcm, n), 0);
        assert_int_equal(jn_dense_solve(A, layout, n, B, nrhs, 0.0, JN_DENSE_STRICT), 0);
        for (int c = 0; c < nrhs; c++) {
          double norm = 0.0, diff = 0.0;
          for (int i = 0; i < n; i++) {
            norm = fmax(norm, fabs(Bcm[c * n + i]));
            diff = fmax(diff, fabs(B[i * nrhs + c] - Bcm[c * n + i]));
          }
          if (!(diff <= 1e-10 * norm)) {
            print_error("n %d nrhs %d layout %d: |x - x_lapack| = %.3g, |x| = %.3g\n", n, nrhs,
                        layout, diff, norm);
            fail();
          }
        }
      }
}

static void test_cramer(void **st) {
  (void)st;
  double a = 0.3, b = -2.0, c = 5.0, d = 0.7, r1 = 1.5, r2 = -0.25;
  double det = a * d - b * c;
  for (int layout = 0; layout < 2; layout++) {
    double A[4] = {a, b, c, d}, x[2] = {r1, r2};
    if (layout == JN_DENSE_COL_MAJOR) A[1] = c, A[2] = b;
    assert_int_equal(jn_dense_solve(A, layout, 2, x, 1, 0.0, JN_DENSE_STRICT), 0);
    assert_close(x[0], (r1 * d - b * r2) / det, 1e-15);
    assert_close(x[1], (a * r2 - c * r1) / det, 1e-15);
  }
}

static void test_singular(void **st) {
  (void)st;
  /* exactly singular: the second row twice the first; the third column the sum of the others */
  double A[4] = {1, 2, 2, 4}, b[2] = {1, 1};
  assert_int_equal(jn_dense_solve(A, JN_DENSE_ROW_MAJOR, 2, b, 1, 0.0, JN_DENSE_STRICT), 2);
  double C[9] = {1, 0, 1, 0, 1, 1, 2, 3, 5}, r[3] = {1, 2, 3};
  assert_int_equal(jn_dense_solve(C, JN_DENSE_ROW_MAJOR, 3, r, 1, 0.0, JN_DENSE_STRICT), 3);
  /* a zero matrix: every pivot negligible */
  double Z[4] = {0, 0, 0, 0}, z[2] = {1, 1};
  assert_int_equal(jn_dense_solve(Z, JN_DENSE_COL_MAJOR, 2, z, 1, 0.0, JN_DENSE_STRICT), 1);
  assert_int_equal(jn_dense_solve(NULL, JN_DENSE_ROW_MAJOR, 0, NULL, 1, 0.0, JN_DENSE_STRICT), 0);
}

static void test_near_singular(void **st) {
  (void)st;
  /* diag(1, p): a pivot p is negligible exactly where p <= JN_DENSE_TOL (max entry 1) */
  double A[4] = {1, 0, 0, 0.5 * JN_DENSE_TOL}, b[2] = {1, 1};
  assert_int_equal(jn_dense_solve(A, JN_DENSE_ROW_MAJOR, 2, b, 1, 0.0, JN_DENSE_STRICT), 2);
  double A2[4] = {1, 0, 0, 2 * JN_DENSE_TOL}, b2[2] = {1, 1};
  assert_int_equal(jn_dense_solve(A2, JN_DENSE_ROW_MAJOR, 2, b2, 1, 0.0, JN_DENSE_STRICT), 0);
  assert_close(b2[1], 1.0 / (2 * JN_DENSE_TOL), 1e-3);
  /* a looser tolerance of the caller's own */
  double A3[4] = {1, 0, 0, 1e-9}, b3[2] = {1, 1};
  assert_int_equal(jn_dense_solve(A3, JN_DENSE_ROW_MAJOR, 2, b3, 1, 1e-8, JN_DENSE_STRICT), 2);
  /* [[1, 1], [1, 1 + h]] x = [2, 2 + h] has x = (1, 1) for every h; condition ~ 4 / h, so
   * with h = 1e-10 the error may be ~ 4e10 * 1.1e-16 */
  double h = 1e-10, N[4] = {1, 1, 1, 1 + h}, x[2] = {2, 2 + h};
  assert_int_equal(jn_dense_solve(N, JN_DENSE_ROW_MAJOR, 2, x, 1, 0.0, JN_DENSE_STRICT), 0);
  assert_close(x[0], 1.0, 1e-5);
  assert_close(x[1], 1.0, 1e-5);
  /* h = 1e-15 is below the tolerance: singular to working precision */
  double S[4] = {1, 1, 1, 1 + 1e-15}, s[2] = {2, 2};
  assert_int_equal(jn_dense_solve(S, JN_DENSE_ROW_MAJOR, 2, s, 1, 0.0, JN_DENSE_STRICT), 2);
}

static void test_drop_redundant(void **st) {
  (void)st;
  /* G = B M^-1 B^T for three held rows on two masses (m = 1, 2): rows (1, 0), (1, -1) and
   * (2, 0), the last the first twice over (the same motion held twice). A consistent right-hand
   * side r = G f0 for f0 = (1, 2, 0). */
  double rows[3][2] = {{1, 0}, {1, -1}, {2, 0}}, mass[2] = {1, 2}, G[9], G0[9];
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++)
      G[a * 3 + b] = G0[a * 3 + b] =
          rows[a][0] * rows[b][0] / mass[0] + rows[a][1] * rows[b][1] / mass[1];
  double f0[3] = {1, 2, 0}, r[6];
  for (int a = 0; a < 3; a++) {
    r[2 * a] = 0.0;
    for (int b = 0; b < 3; b++)
      r[2 * a] += G0[a * 3 + b] * f0[b];
    r[2 * a + 1] = -3.0 * r[2 * a]; /* a second right-hand side */
  }
  double r0[6];
  memcpy(r0, r, sizeof r);
  assert_int_equal(jn_dense_solve(G, JN_DENSE_ROW_MAJOR, 3, r, 2, 0.0, JN_DENSE_DROP), 0);
  for (int c = 0; c < 2; c++) {
    /* one unknown dropped (exactly 0), and the others still solve every equation */
    int zeros = 0;
    for (int a = 0; a < 3; a++)
      zeros += r[2 * a + c] == 0.0;
    assert_int_equal(zeros, 1);
    for (int a = 0; a < 3; a++) {
      double lhs = 0.0;
      for (int b = 0; b < 3; b++)
        lhs += G0[a * 3 + b] * r[2 * b + c];
      assert_close(lhs, r0[2 * a + c], 1e-13 * (1 + fabs(r0[2 * a + c])));
    }
    /* the force along the doubled motion is the same: f_1 + 2 f_3 as in f0 */
    assert_close(r[c] + 2 * r[4 + c], (c ? -3.0 : 1.0) * (f0[0] + 2 * f0[2]), 1e-13);
  }
  /* the strict policy refuses the same system, naming the dependent column */
  memcpy(G, G0, sizeof G);
  memcpy(r, r0, sizeof r);
  assert_int_equal(jn_dense_solve(G, JN_DENSE_ROW_MAJOR, 3, r, 2, 0.0, JN_DENSE_STRICT), 3);
}

JN_TEST_MAIN(cmocka_unit_test(test_random_against_lapack), cmocka_unit_test(test_cramer),
             cmocka_unit_test(test_singular), cmocka_unit_test(test_near_singular),
             cmocka_unit_test(test_drop_redundant))
