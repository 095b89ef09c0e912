/* The arithmetic of truncated multivariate power series used by the Shaw-Pierre recursion:
 * the graded monomial table, products truncated at a degree, derivatives, and polynomial
 * composition by Horner's rule, so that every element law applied to a series is expanded
 * exactly (no finite differences). The tables are built once per solver; a product is one
 * pass over a precomputed list of index triples. */
#include "analysis/series.h"
#include "jounce/limits.h"

#include <string.h>

void jn_series_space_free(jn_series_space *s) {
  if (!s || !s->ctx) return;
  jn_dealloc(s->ctx, s->deg_off);
  jn_dealloc(s->ctx, s->ex);
  jn_dealloc(s->ctx, s->up);
  jn_dealloc(s->ctx, s->down);
  jn_dealloc(s->ctx, s->parent);
  jn_dealloc(s->ctx, s->pvar);
  jn_dealloc(s->ctx, s->pair_off);
  jn_dealloc(s->ctx, s->pair);
  memset(s, 0, sizeof *s);
}

static long binom(int n, int k) {
  long r = 1;
  for (int i = 1; i <= k; i++)
    r = r * (n - k + i) / i;
  return r;
}

int jn_series_exp(const jn_series_space *s, int i, int a) { return s->ex[i * s->nvar + a]; }

int jn_series_degree(const jn_series_space *s, int i) {
  int d = 0;
  for (int a = 0; a < s->nvar; a++)
    d += s->ex[i * s->nvar + a];
  return d;
}

int jn_series_index(const jn_series_space *s, const int *e) {
  int d = 0;
  for (int a = 0; a < s->nvar; a++) {
    if (e[a] < 0) return -1;
    d += e[a];
  }
  if (d > s->order) return -1;
  for (int i = s->deg_off[d]; i < s->deg_off[d + 1]; i++) {
    int same = 1;
    for (int a = 0; a < s->nvar && same; a++)
      same = s->ex[i * s->nvar + a] == e[a];
    if (same) return i;
  }
  return -1;
}

/* Monomials of degree d in reverse lexicographic order of the exponents: for two variables
 * (u, v) that is u^d, u^(d-1) v, ..., v^d. */
static void enumerate(unsigned char *ex, int nvar, int d, int *count) {
  int e[JN_SERIES_MAX_VARS] = {0};
  e[0] = d;
  for (;;) {
    for (int a = 0; a < nvar; a++)
      ex[(*count) * nvar + a] = (unsigned char)e[a];
    (*count)++;
    /* next composition: move one unit from the last non-zero entry before the end */
    int k = nvar - 2;
    while (k >= 0 && e[k] == 0)
      k--;
    if (k < 0) return;
    e[k]--;
    int rest = e[nvar - 1] + 1;
    e[nvar - 1] = 0;
    e[k + 1] = rest;
  }
}

int jn_series_space_init(jn_ctx *ctx, int nvar, int order, jn_series_space *s) {
  memset(s, 0, sizeof *s);
  if (nvar < 1 || nvar > JN_SERIES_MAX_VARS || order < 0 || order > JN_SERIES_MAX_ORDER)
    return jn_fail(ctx, JN_ERR_INPUT, "series: %d variables to order %d is out of range", nvar,
                   order);
  s->ctx = ctx;
  s->nvar = nvar;
  s->order = order;
  s->nmono = (int)binom(order + nvar, nvar);
  long npairs = binom(order + 2 * nvar, 2 * nvar);
  if (npairs > JN_SERIES_MAX_PAIRS)
    return jn_fail(ctx, JN_ERR_INPUT, "series: %d variables to order %d is too large", nvar, order);
  int nm = s->nmono;
  s->deg_off = jn_calloc(ctx, (size_t)order + 2, sizeof *s->deg_off);
  s->ex = jn_calloc(ctx, (size_t)nm * (size_t)nvar, 1);
  s->up = jn_calloc(ctx, (size_t)nm * (size_t)nvar, sizeof *s->up);
  s->down = jn_calloc(ctx, (size_t)nm * (size_t)nvar, sizeof *s->down);
  s->parent = jn_calloc(ctx, (size_t)nm, sizeof *s->parent);
  s->pvar = jn_calloc(ctx, (size_t)nm, sizeof *s->pvar);
  s->pair_off = jn_calloc(ctx, (size_t)order + 2, sizeof *s->pair_off);
  s->pair = jn_calloc(ctx, (size_t)npairs * 3, sizeof *s->pair);
  if (!s->deg_off || !s->ex || !s->up || !s->down || !s->parent || !s->pvar || !s->pair_off ||
      !s->pair) {
    jn_series_space_free(s);
    return JN_ERR_NOMEM;
  }
  int count = 0;
  for (int d = 0; d <= order; d++) {
    s->deg_off[d] = count;
    enumerate(s->ex, nvar, d, &count);
  }
  s->deg_off[order + 1] = count;
  int e[JN_SERIES_MAX_VARS];
  for (int i = 0; i < nm; i++) {
    s->parent[i] = -1;
    s->pvar[i] = 0;
    for (int a = 0; a < nvar; a++) {
      for (int b = 0; b < nvar; b++)
        e[b] = s->ex[i * nvar + b];
      e[a]++;
      s->up[i * nvar + a] = jn_series_index(s, e);
      e[a] -= 2;
      s->down[i * nvar + a] = jn_series_index(s, e);
      if (s->parent[i] < 0 && s->down[i * nvar + a] >= 0) {
        s->parent[i] = s->down[i * nvar + a];
        s->pvar[i] = a;
      }
    }
  }
  /* product pairs by result degree: (i, j) with deg i + deg j = r, the product's index found
   * by walking the up table deg j steps (once per solver) */
  long p = 0;
  for (int r = 0; r <= order; r++) {
    s->pair_off[r] = (int)p;
    for (int di = 0; di <= r; di++)
      for (int i = s->deg_off[di]; i < s->deg_off[di + 1]; i++)
        for (int j = s->deg_off[r - di]; j < s->deg_off[r - di + 1]; j++) {
          int k = i;
          for (int a = 0; a < nvar; a++)
            for (int t = 0; t < s->ex[j * nvar + a]; t++)
              k = s->up[k * nvar + a];
          s->pair[3 * p] = i;
          s->pair[3 * p + 1] = j;
          s->pair[3 * p + 2] = k;
          p++;
        }
  }
  s->pair_off[order + 1] = (int)p;
  return JN_OK;
}

/* The arithmetic, once for real and once for complex coefficients (analysis/series_ops.h is
 * the one body of both). */
#define SR_T double
#define SR(name) jn_series_##name
#include "analysis/series_ops.h"
#undef SR_T
#undef SR
#define SR_T double complex
#define SR(name) jn_cseries_##name
#include "analysis/series_ops.h"
#undef SR_T
#undef SR
