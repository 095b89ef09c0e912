/* Serial vector kernels for the simulator's N_Vectors. Debian's SUNDIALS is built without
 * optimisation, and its serial vector operations (every linear combination, norm and scaling
 * CVODE and ARKODE do per step) took 40-50% of a run's instructions. These are the same
 * operations compiled with the library's flags, installed in the ops table of the simulator's
 * state vector, which every vector the integrators clone from it inherits. Each one does the
 * arithmetic of SUNDIALS' serial version in the same order, with the same special cases, and
 * the fused operations (linear combination, scale-add-multi, multiple dot products) give what
 * SUNDIALS' fallback sequence of single operations gives, so results are bit for bit those of
 * the stock vectors. jn_sim_opts.stock_kernels leaves the stock ops in place (the benchmark's
 * baseline for measuring jounce's own overhead against a hand-written CVODE loop). The same holds
 * for the three sparse-matrix operations of every Newton set-up, and KLU keeps its symbolic
 * analysis across the restarts at the switches instead of redoing it. */
#include <math.h>
#include <string.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "core/sim_internal.h"

#define DATA(v) NV_DATA_S(v)
#define LEN(v) ((long)NV_LENGTH_S(v))

static void k_linear_sum(double a, N_Vector xv, double b, N_Vector yv, N_Vector zv) {
  long n = LEN(xv);
  double *x = DATA(xv), *y = DATA(yv), *z = DATA(zv);
  /* the cases in the order of N_VLinearSum_Serial: some change the rounding (a (x + y)) */
  if (b == 1.0 && zv == yv) {
    if (a == 1.0)
      for (long i = 0; i < n; i++)
        y[i] += x[i];
    else if (a == -1.0)
      for (long i = 0; i < n; i++)
        y[i] -= x[i];
    else
      for (long i = 0; i < n; i++)
        y[i] += a * x[i];
    return;
  }
  if (a == 1.0 && zv == xv) {
    if (b == 1.0)
      for (long i = 0; i < n; i++)
        x[i] += y[i];
    else if (b == -1.0)
      for (long i = 0; i < n; i++)
        x[i] -= y[i];
    else
      for (long i = 0; i < n; i++)
        x[i] += b * y[i];
    return;
  }
  if (a == 1.0 && b == 1.0) {
    for (long i = 0; i < n; i++)
      z[i] = x[i] + y[i];
    return;
  }
  if ((a == 1.0 && b == -1.0) || (a == -1.0 && b == 1.0)) {
    const double *p = a == 1.0 ? x : y, *q = a == 1.0 ? y : x; /* z = p - q */
    for (long i = 0; i < n; i++)
      z[i] = p[i] - q[i];
    return;
  }
  if (a == 1.0 || b == 1.0) { /* z = c v1 + v2 */
    double c = a == 1.0 ? b : a;
    const double *v1 = a == 1.0 ? y : x, *v2 = a == 1.0 ? x : y;
    for (long i = 0; i < n; i++)
      z[i] = (c * v1[i]) + v2[i];
    return;
  }
  if (a == -1.0 || b == -1.0) { /* z = c v1 - v2 */
    double c = a == -1.0 ? b : a;
    const double *v1 = a == -1.0 ? y : x, *v2 = a == -1.0 ? x : y;
    for (long i = 0; i < n; i++)
      z[i] = (c * v1[i]) - v2[i];
    return;
  }
  if (a == b) {
    for (long i = 0; i < n; i++)
      z[i] = a * (x[i] + y[i]);
    return;
  }
  if (a == -b) {
    for (long i = 0; i < n; i++)
      z[i] = a * (x[i] - y[i]);
    return;
  }
  for (long i = 0; i < n; i++)
    z[i] = (a * x[i]) + (b * y[i]);
}

static void k_const(double c, N_Vector zv) {
  long n = LEN(zv);
  double *z = DATA(zv);
  for (long i = 0; i < n; i++)
    z[i] = c;
}

static void k_prod(N_Vector xv, N_Vector yv, N_Vector zv) {
  long n = LEN(xv);
  const double *x = DATA(xv), *y = DATA(yv);
  double *z = DATA(zv);
  for (long i = 0; i < n; i++)
    z[i] = x[i] * y[i];
}

static void k_div(N_Vector xv, N_Vector yv, N_Vector zv) {
  long n = LEN(xv);
  const double *x = DATA(xv), *y = DATA(yv);
  double *z = DATA(zv);
  for (long i = 0; i < n; i++)
    z[i] = x[i] / y[i];
}

static void k_scale(double c, N_Vector xv, N_Vector zv) {
  long n = LEN(xv);
  double *x = DATA(xv), *z = DATA(zv);
  if (zv == xv)
    for (long i = 0; i < n; i++)
      x[i] *= c;
  else if (c == 1.0)
    for (long i = 0; i < n; i++)
      z[i] = x[i];
  else if (c == -1.0)
    for (long i = 0; i < n; i++)
      z[i] = -x[i];
  else
    for (long i = 0; i < n; i++)
      z[i] = c * x[i];
}

static void k_abs(N_Vector xv, N_Vector zv) {
  long n = LEN(xv);
  const double *x = DATA(xv);
  double *z = DATA(zv);
  for (long i = 0; i < n; i++)
    z[i] = fabs(x[i]);
}

static void k_inv(N_Vector xv, N_Vector zv) {
  long n = LEN(xv);
  const double *x = DATA(xv);
  double *z = DATA(zv);
  for (long i = 0; i < n; i++)
    z[i] = 1.0 / x[i];
}

static void k_add_const(N_Vector xv, double b, N_Vector zv) {
  long n = LEN(xv);
  const double *x = DATA(xv);
  double *z = DATA(zv);
  for (long i = 0; i < n; i++)
    z[i] = x[i] + b;
}

static double k_dot(N_Vector xv, N_Vector yv) {
  long n = LEN(xv);
  const double *x = DATA(xv), *y = DATA(yv);
  double s = 0.0;
  for (long i = 0; i < n; i++)
    s += x[i] * y[i];
  return s;
}

static double k_max_norm(N_Vector xv) {
  long n = LEN(xv);
  const double *x = DATA(xv);
  double m = 0.0;
  for (long i = 0; i < n; i++)
    if (fabs(x[i]) > m) m = fabs(x[i]);
  return m;
}

static double k_wsqrsum(N_Vector xv, N_Vector wv) {
  long n = LEN(xv);
  const double *x = DATA(xv), *w = DATA(wv);
  double s = 0.0;
  for (long i = 0; i < n; i++) {
    double p = x[i] * w[i];
    s += p * p;
  }
  return s;
}

static double k_wrms_norm(N_Vector xv, N_Vector wv) {
  double q = k_wsqrsum(xv, wv) / (double)LEN(xv);
  return q <= 0.0 ? 0.0 : sqrt(q);
}

static double k_min(N_Vector xv) {
  long n = LEN(xv);
  const double *x = DATA(xv);
  double m = x[0];
  for (long i = 1; i < n; i++)
    if (x[i] < m) m = x[i];
  return m;
}

static void k_compare(double c, N_Vector xv, N_Vector zv) {
  long n = LEN(xv);
  const double *x = DATA(xv);
  double *z = DATA(zv);
  for (long i = 0; i < n; i++)
    z[i] = fabs(x[i]) >= c ? 1.0 : 0.0;
}

static sunbooleantype k_inv_test(N_Vector xv, N_Vector zv) {
  long n = LEN(xv);
  const double *x = DATA(xv);
  double *z = DATA(zv);
  sunbooleantype ok = SUNTRUE;
  for (long i = 0; i < n; i++) {
    if (x[i] == 0.0)
      ok = SUNFALSE;
    else
      z[i] = 1.0 / x[i];
  }
  return ok;
}

/* z = sum c_i X_i, element by element in the order of the fallback (z = c_0 X_0, then
 * z += c_i X_i), which reads every X_i[j] before z[j] is written; only an X_i (i > 0) that
 * is z itself needs the fallback's order of whole-vector passes. */
static int k_linear_combination(int nvec, double *c, N_Vector *X, N_Vector zv) {
  for (int k = 1; k < nvec; k++)
    if (X[k] == zv) {
      k_scale(c[0], X[0], zv);
      for (int i = 1; i < nvec; i++)
        k_linear_sum(c[i], X[i], 1.0, zv, zv);
      return 0;
    }
  long n = LEN(zv);
  double *z = DATA(zv);
  const double *x0 = DATA(X[0]);
  for (long j = 0; j < n; j++) {
    double s = c[0] * x0[j];
    for (int i = 1; i < nvec; i++)
      s += c[i] * DATA(X[i])[j];
    z[j] = s;
  }
  return 0;
}

/* Z_i = a_i x + Y_i, which is what every case of the fallback's N_VLinearSum(a_i, x, 1, Y_i,
 * Z_i) computes; a Z_i that is x changes x for the next i, so that takes the fallback. */
static int k_scale_add_multi(int nvec, double *a, N_Vector xv, N_Vector *Y, N_Vector *Z) {
  for (int i = 0; i < nvec; i++)
    if (Z[i] == xv) {
      for (int k = 0; k < nvec; k++)
        k_linear_sum(a[k], xv, 1.0, Y[k], Z[k]);
      return 0;
    }
  long n = LEN(xv);
  const double *x = DATA(xv);
  for (int i = 0; i < nvec; i++) {
    const double *y = DATA(Y[i]);
    double *z = DATA(Z[i]), ai = a[i];
    for (long j = 0; j < n; j++)
      z[j] = ai * x[j] + y[j];
  }
  return 0;
}

static int k_dot_prod_multi(int nvec, N_Vector xv, N_Vector *Y, double *d) {
  for (int i = 0; i < nvec; i++)
    d[i] = k_dot(xv, Y[i]);
  return 0;
}

void jn_kernels_install(N_Vector v) {
  if (!v || !v->ops || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL) return;
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = k_linear_sum;
  o->nvconst = k_const;
  o->nvprod = k_prod;
  o->nvdiv = k_div;
  o->nvscale = k_scale;
  o->nvabs = k_abs;
  o->nvinv = k_inv;
  o->nvaddconst = k_add_const;
  o->nvdotprod = k_dot;
  o->nvmaxnorm = k_max_norm;
  o->nvwrmsnorm = k_wrms_norm;
  o->nvmin = k_min;
  o->nvcompare = k_compare;
  o->nvinvtest = k_inv_test;
  o->nvwsqrsumlocal = k_wsqrsum;
  o->nvdotprodlocal = k_dot;
  o->nvmaxnormlocal = k_max_norm;
  o->nvminlocal = k_min;
  o->nvinvtestlocal = k_inv_test;
  o->nvlinearcombination = k_linear_combination;
  o->nvscaleaddmulti = k_scale_add_multi;
  o->nvdotprodmulti = k_dot_prod_multi;
}

/* The sparse matrix operations of every Newton set-up (CVODE: zero, Jacobian, copy to the
 * saved Jacobian, A = I - gamma J), on the simulator's CSC matrices, whose pattern always holds
 * the diagonal. Same results as SUNMatZero/Copy/ScaleAddI_Sparse; anything outside that case
 * (a matrix too small for the copy, a missing diagonal) goes to SUNDIALS' own. */
static int m_zero(SUNMatrix A) {
  sunindextype nnz = SM_NNZ_S(A), np = SM_NP_S(A);
  memset(SM_DATA_S(A), 0, (size_t)nnz * sizeof(double));
  memset(SM_INDEXVALS_S(A), 0, (size_t)nnz * sizeof(sunindextype));
  memset(SM_INDEXPTRS_S(A), 0, ((size_t)np + 1) * sizeof(sunindextype));
  return SUNMAT_SUCCESS;
}

static int m_copy(SUNMatrix A, SUNMatrix B) {
  sunindextype np = SM_NP_S(A), nz = SM_INDEXPTRS_S(A)[np];
  if (SUNMatGetID(B) != SUNMATRIX_SPARSE || SM_SPARSETYPE_S(A) != SM_SPARSETYPE_S(B) ||
      SM_ROWS_S(A) != SM_ROWS_S(B) || SM_COLUMNS_S(A) != SM_COLUMNS_S(B) || SM_NNZ_S(B) < nz)
    return SUNMatCopy_Sparse(A, B);
  m_zero(B);
  memcpy(SM_DATA_S(B), SM_DATA_S(A), (size_t)nz * sizeof(double));
  memcpy(SM_INDEXVALS_S(B), SM_INDEXVALS_S(A), (size_t)nz * sizeof(sunindextype));
  memcpy(SM_INDEXPTRS_S(B), SM_INDEXPTRS_S(A), (size_t)np * sizeof(sunindextype));
  SM_INDEXPTRS_S(B)[np] = nz;
  return SUNMAT_SUCCESS;
}

static int m_scale_add_i(double c, SUNMatrix A) {
  sunindextype np = SM_NP_S(A), *p = SM_INDEXPTRS_S(A), *r = SM_INDEXVALS_S(A);
  double *x = SM_DATA_S(A);
  if (SM_SPARSETYPE_S(A) != CSC_MAT || SM_ROWS_S(A) != SM_COLUMNS_S(A))
    return SUNMatScaleAddI_Sparse(c, A);
  for (sunindextype j = 0; j < np; j++) {
    int diag = 0;
    for (sunindextype k = p[j]; k < p[j + 1]; k++)
      diag |= r[k] == j;
    if (!diag) return SUNMatScaleAddI_Sparse(c, A);
  }
  for (sunindextype j = 0; j < np; j++)
    for (sunindextype k = p[j]; k < p[j + 1]; k++) {
      x[k] *= c;
      if (r[k] == j) x[k] += 1.0;
    }
  return SUNMAT_SUCCESS;
}

void jn_kernels_install_matrix(SUNMatrix A) {
  if (!A || !A->ops || SUNMatGetID(A) != SUNMATRIX_SPARSE) return;
  A->ops->zero = m_zero;
  A->ops->copy = m_copy;
  A->ops->scaleaddi = m_scale_add_i;
}

/* KLU's symbolic analysis depends only on the pattern, which never changes; SUNDIALS'
 * initialize, run by the first step after every CVodeReInit / ARKStepReInit, throws it away
 * and forces a new analysis and a full factorisation at each switch. Kept, the next set-up
 * refactors with the old pivot order (KLU falls back to a full factorisation by itself when
 * that order gives a poor pivot). */
static int klu_initialize_keep(SUNLinearSolver S) {
  SUNLinearSolverContent_KLU c = (SUNLinearSolverContent_KLU)S->content;
  if (!c->symbolic || !c->numeric) return SUNLinSolInitialize_KLU(S);
  c->last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

void jn_kernels_install_klu(SUNLinearSolver S) {
  if (S && S->ops && S->ops->initialize == SUNLinSolInitialize_KLU)
    S->ops->initialize = klu_initialize_keep;
}
