/* Truncated multivariate power series, private to analysis/: a monomial table for nvar
 * variables up to total degree `order` (graded: all monomials of degree d are contiguous), the
 * index maps for multiplying or dividing a monomial by one variable, and the list of monomial
 * pairs whose product stays within the order, sorted by the product's degree so that a
 * product truncated at any degree d <= order is one pass over a prefix of the list. A series
 * is a plain array of nmono coefficients over this table. */
#ifndef JOUNCE_ANALYSIS_SERIES_H
#define JOUNCE_ANALYSIS_SERIES_H

#include "jounce/ctx.h"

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

/* out = a * b truncated at total degree d (out must not alias a or b). */
void jn_series_mul(const jn_series_space *s, const double *a, const double *b, double *out, int d);
/* out += alpha * a * b, truncated at degree d. */
void jn_series_muladd(const jn_series_space *s, double alpha, const double *a, const double *b,
                      double *out, int d);
/* out = d a / d w_var (the top degree of out is then zero). */
void jn_series_deriv(const jn_series_space *s, const double *a, int var, double *out);
/* out = sum_p c[p] a^p for p = 1 .. deg (a without constant term), truncated at degree d;
 * tmp has room for nmono values. */
void jn_series_poly(const jn_series_space *s, const double *c, int deg, const double *a,
                    double *out, double *tmp, int d);
/* All monomial values at point w (nvar values) into mono (nmono values). */
void jn_series_monomials(const jn_series_space *s, const double *w, double *mono);

#endif
