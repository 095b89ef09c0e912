/* LAPACK on demand: the analyses include this instead of <lapacke.h>. The LAPACKE functions
 * they call are routed through core/lapack.c, which loads liblapacke (and with it LAPACK and
 * the BLAS the system selects) on first use, holds that BLAS to one thread, and refuses to load
 * it where it would hang. So a program that only simulates never loads or initialises
 * LAPACK/OpenBLAS. Private to the library. */
#ifndef JOUNCE_CORE_LAPACK_H
#define JOUNCE_CORE_LAPACK_H

#include <complex.h>
#include <lapacke.h>

/* Each function: return type, name, parameters, arguments, the value returned when LAPACK
 * could not be loaded (LAPACKE's own "out of memory" info, NaN for a norm). */
#define JN_LAPACK_FUNCS(X)                                                                         \
  X(lapack_int, dsygv,                                                                             \
    (int l, lapack_int it, char jz, char up, lapack_int n, double *a, lapack_int lda, double *b,   \
     lapack_int ldb, double *w),                                                                   \
    (l, it, jz, up, n, a, lda, b, ldb, w), LAPACK_WORK_MEMORY_ERROR)                               \
  X(lapack_int, dgeev,                                                                             \
    (int l, char jl, char jr, lapack_int n, double *a, lapack_int lda, double *wr, double *wi,     \
     double *vl, lapack_int ldvl, double *vr, lapack_int ldvr),                                    \
    (l, jl, jr, n, a, lda, wr, wi, vl, ldvl, vr, ldvr), LAPACK_WORK_MEMORY_ERROR)                  \
  X(double, dlange, (int l, char nm, lapack_int m, lapack_int n, const double *a, lapack_int lda), \
    (l, nm, m, n, a, lda), NAN)                                                                    \
  X(lapack_int, dgetrf,                                                                            \
    (int l, lapack_int m, lapack_int n, double *a, lapack_int lda, lapack_int *ipiv),              \
    (l, m, n, a, lda, ipiv), LAPACK_WORK_MEMORY_ERROR)                                             \
  X(lapack_int, dgecon,                                                                            \
    (int l, char nm, lapack_int n, const double *a, lapack_int lda, double an, double *rc),        \
    (l, nm, n, a, lda, an, rc), LAPACK_WORK_MEMORY_ERROR)                                          \
  X(lapack_int, dgetrs,                                                                            \
    (int l, char tr, lapack_int n, lapack_int nrhs, const double *a, lapack_int lda,               \
     const lapack_int *ipiv, double *b, lapack_int ldb),                                           \
    (l, tr, n, nrhs, a, lda, ipiv, b, ldb), LAPACK_WORK_MEMORY_ERROR)                              \
  X(lapack_int, dgesv,                                                                             \
    (int l, lapack_int n, lapack_int nrhs, double *a, lapack_int lda, lapack_int *ipiv, double *b, \
     lapack_int ldb),                                                                              \
    (l, n, nrhs, a, lda, ipiv, b, ldb), LAPACK_WORK_MEMORY_ERROR)                                  \
  X(double, zlange,                                                                                \
    (int l, char nm, lapack_int m, lapack_int n, const lapack_complex_double *a, lapack_int lda),  \
    (l, nm, m, n, a, lda), NAN)                                                                    \
  X(lapack_int, zgetrf,                                                                            \
    (int l, lapack_int m, lapack_int n, lapack_complex_double *a, lapack_int lda,                  \
     lapack_int *ipiv),                                                                            \
    (l, m, n, a, lda, ipiv), LAPACK_WORK_MEMORY_ERROR)                                             \
  X(lapack_int, zgecon,                                                                            \
    (int l, char nm, lapack_int n, const lapack_complex_double *a, lapack_int lda, double an,      \
     double *rc),                                                                                  \
    (l, nm, n, a, lda, an, rc), LAPACK_WORK_MEMORY_ERROR)                                          \
  X(lapack_int, zgetrs,                                                                            \
    (int l, char tr, lapack_int n, lapack_int nrhs, const lapack_complex_double *a,                \
     lapack_int lda, const lapack_int *ipiv, lapack_complex_double *b, lapack_int ldb),            \
    (l, tr, n, nrhs, a, lda, ipiv, b, ldb), LAPACK_WORK_MEMORY_ERROR)

#define JN_LAPACK_DECLARE(ret, name, params, args, fail) ret jn_lapacke_##name params;
JN_LAPACK_FUNCS(JN_LAPACK_DECLARE)
#undef JN_LAPACK_DECLARE

#define LAPACKE_dsygv jn_lapacke_dsygv
#define LAPACKE_dgeev jn_lapacke_dgeev
#define LAPACKE_dlange jn_lapacke_dlange
#define LAPACKE_dgetrf jn_lapacke_dgetrf
#define LAPACKE_dgecon jn_lapacke_dgecon
#define LAPACKE_dgetrs jn_lapacke_dgetrs
#define LAPACKE_dgesv jn_lapacke_dgesv
#define LAPACKE_zlange jn_lapacke_zlange
#define LAPACKE_zgetrf jn_lapacke_zgetrf
#define LAPACKE_zgecon jn_lapacke_zgecon
#define LAPACKE_zgetrs jn_lapacke_zgetrs

#endif
