/* Truncated multivariate power series, private to analysis/: a monomial table for nvar
 * variables up to total degree `order` (graded: all monomials of degree d are contiguous), the
 * index maps for multiplying or dividing a monomial by one variable, and the list of monomial
 * pairs whose product stays within the order, sorted by the product's degree so that a
 * product truncated at any degree d <= order is one pass over a prefix of the list. A series
 * is a plain array of nmono coefficients over this table. */
#ifndef JOUNCE_ANALYSIS_SERIES_H
#define JOUNCE_ANALYSIS_SERIES_H

#include <complex.h>

#include "models/kernel.h"

typedef struct {
  jn_ctx *ctx;
  int nvar, order, nmono;
  int *deg_off;       /* order + 2: monomials of degree d are [deg_off[d], deg_off[d + 1]) */
  unsigned char *ex;  /* nmono * nvar exponents */
  int *up, *down;     /* nmono * nvar: index of mono * w_a, mono / w_a, or -1 */
  int *parent, *pvar; /* mono = mono[parent] * w[pvar] (parent -1 for the constant) */
  int *pair_off;      /* order + 2: pairs whose product has degree <= d are [0, pair_off[d+1]) */
  int *pair;          /* 3 per pair: i, j, i*j */
} jn_series_space;

int jn_series_space_init(jn_ctx *ctx, int nvar, int order, jn_series_space *s);
void jn_series_space_free(jn_series_space *s);

/* Exponent of variable a in monomial i; total degree of monomial i. */
int jn_series_exp(const jn_series_space *s, int i, int a);
int jn_series_degree(const jn_series_space *s, int i);
/* Index of the monomial with the given exponents (nvar values), or -1 beyond the order. */
int jn_series_index(const jn_series_space *s, const int *exps);

/* Every operation comes twice, jn_series_* on real and jn_cseries_* on complex coefficients
 * (one body, analysis/series_ops.h). */
#define JN_SERIES_DECLARE(T, SR)                                                                   \
  /* out = a * b truncated at total degree d (out must not alias a or b). */                       \
  void SR(mul)(const jn_series_space *s, const T *a, const T *b, T *out, int d);                   \
  /* out += alpha * a * b, truncated at degree d. */                                               \
  void SR(muladd)(const jn_series_space *s, T alpha, const T *a, const T *b, T *out, int d);       \
  /* out = d a / d w_var (the top degree of out is then zero). */                                  \
  void SR(deriv)(const jn_series_space *s, const T *a, int var, T *out);                           \
  /* out = sum_p c[p] a^p for p = 1 .. deg (a without constant term), truncated at degree d;       \
   * tmp has room for nmono values. */                                                             \
  void SR(poly)(const jn_series_space *s, const double *c, int deg, const T *a, T *out, T *tmp,    \
                int d);                                                                            \
  /* All monomial values at point w (nvar values) into mono (nmono values). */                     \
  void SR(monomials)(const jn_series_space *s, const T *w, T *mono);                               \
  /* The effective law l applied to deflection series U and V: out = F(U, V) truncated at d;       \
   * tmp has room for nmono values. */                                                             \
  void SR(law)(const jn_series_space *s, const jn_elaw *l, const T *U, const T *V, T *out, T *tmp, \
               int d);                                                                             \
  /* The flow of the mechanical form m on the state series S (2 ndof x nmono, row by row):         \
   * F's position rows are S's velocity rows, its velocity rows -M^-1 B^T F_e(B S) with element    \
   * e's law laws[e], truncated at degree d; work has room for 4 nmono values. */                  \
  void SR(flow)(const jn_series_space *s, const jn_mech *m, const jn_elaw *laws, const T *S, T *F, \
                T *work, int d);                                                                   \
  /* The invariance residual of a manifold series S with flow series F (both 2 ndof x nmono):      \
   * for the nc components comps[k] (NULL: 0 .. nc - 1), R_k = sum_{b < nrate} dS_c/dw_b rate[b]   \
   * - F_c truncated at degree d, rate[b] the series of variable b's rate (both NNM methods'       \
   * error); tmp has room for nmono values. */                                                     \
  void SR(invariance)(const jn_series_space *s, const T *S, const T *F, int nc, const int *comps,  \
                      int nrate, const T *const *rate, T *R, T *tmp, int d);

#define JN_SERIES_REAL(name) jn_series_##name
#define JN_SERIES_COMPLEX(name) jn_cseries_##name
JN_SERIES_DECLARE(double, JN_SERIES_REAL)
JN_SERIES_DECLARE(double complex, JN_SERIES_COMPLEX)
#undef JN_SERIES_REAL
#undef JN_SERIES_COMPLEX

#endif
