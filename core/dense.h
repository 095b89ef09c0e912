/* The one small dense linear solver of the library (core/dense.c): LU with partial pivoting
 * for the handful of unknowns the models solve for on every call of a flow (the multipliers of
 * held and sliding constraints, models/constraint.c) and once per model (the linear statics of
 * the output quantities, models/outputs.c). No allocation, no LAPACK: it runs inside the
 * right-hand side, where loading LAPACK or allocating per call would cost more than the solve.
 * Private to the library. */
#ifndef JOUNCE_CORE_DENSE_H
#define JOUNCE_CORE_DENSE_H

/* Storage of A: element (i, j) at A[i * n + j] (row-major) or A[j * n + i] (column-major). */
enum { JN_DENSE_ROW_MAJOR = 0, JN_DENSE_COL_MAJOR = 1 };

/* A pivot |u_kk| <= JN_DENSE_TOL * max |a_ij| is negligible: the matrix is singular to working
 * precision (the default tolerance of every caller; a multiplier matrix is a Gram matrix whose
 * largest entry is its largest diagonal entry, so this is relative to the stiffest constraint). */
#define JN_DENSE_TOL 1e-13

/* What to do at a negligible pivot. JN_DENSE_STRICT: stop and return its column + 1 (> 0).
 * JN_DENSE_DROP: the unknown of that column is set to 0 and the others solved without it (for
 * a redundant constraint, two held elements on the same motion: a consistent system keeps an
 * exact solution, the force carried by the others); the return is then 0. */
enum { JN_DENSE_STRICT = 0, JN_DENSE_DROP = 1 };

/* Solves A X = B in place for nrhs right-hand sides, B row-major n x nrhs (B[i * nrhs + c]),
 * A (n x n, in `layout`) destroyed; tol <= 0 takes JN_DENSE_TOL. Returns 0, or under
 * JN_DENSE_STRICT the 1-based column of the first negligible pivot (X is then not written
 * meaningfully). n = 0 is a no-op. */
int jn_dense_solve(double *A, int layout, int n, double *B, int nrhs, double tol, int policy);
/* The same with the negligible pivot given outright (jn_dense_solve's is tol times the
 * largest |A_ij|, jn_dense_amax): for a block of a block-diagonal system solved on its own,
 * with the whole system's threshold, which gives the whole system's solve bit for bit. */
int jn_dense_solve_at(double *A, int layout, int n, double *B, int nrhs, double small, int policy);
double jn_dense_amax(const double *A, int n);

#endif
