/* The body of the truncated-series arithmetic, included by analysis/series.c once per
 * coefficient type: SR_T is the type (double or double complex), SR(name) the function name.
 * No include guard: it is meant to be included twice. Products, derivatives, polynomials,
 * monomial values, an effective element law applied to deflection series, and the flow of the
 * mechanical form on a state series, all with the same operations in the same order for both
 * types. */

void SR(muladd)(const jn_series_space *s, SR_T alpha, const SR_T *a, const SR_T *b, SR_T *out,
                int d) {
  if (d > s->order) d = s->order;
  const int *pr = s->pair;
  int end = s->pair_off[d + 1];
  for (int k = 0; k < end; k++, pr += 3) {
    SR_T x = a[pr[0]];
    if (x != 0.0) out[pr[2]] += alpha * x * b[pr[1]];
  }
}

void SR(mul)(const jn_series_space *s, const SR_T *a, const SR_T *b, SR_T *out, int d) {
  memset(out, 0, (size_t)s->nmono * sizeof *out);
  SR(muladd)(s, 1.0, a, b, out, d);
}

void SR(deriv)(const jn_series_space *s, const SR_T *a, int var, SR_T *out) {
  memset(out, 0, (size_t)s->nmono * sizeof *out);
  for (int i = 0; i < s->nmono; i++) {
    int lo = s->down[i * s->nvar + var];
    if (lo >= 0) out[lo] = (double)s->ex[i * s->nvar + var] * a[i];
  }
}

void SR(poly)(const jn_series_space *s, const double *c, int deg, const SR_T *a, SR_T *out,
              SR_T *tmp, int d) {
  int nm = s->nmono;
  memset(out, 0, (size_t)nm * sizeof *out);
  while (deg > 0 && c[deg] == 0.0)
    deg--;
  if (deg == 0) return;
  /* Horner: q = c[deg]; q = q a + c[p] for p = deg-1 .. 1; out = q a */
  memset(tmp, 0, (size_t)nm * sizeof *tmp);
  tmp[0] = c[deg];
  for (int p = deg - 1; p >= 1; p--) {
    SR(mul)(s, tmp, a, out, d);
    out[0] += c[p];
    memcpy(tmp, out, (size_t)nm * sizeof *tmp);
  }
  SR(mul)(s, tmp, a, out, d);
}

void SR(monomials)(const jn_series_space *s, const SR_T *w, SR_T *mono) {
  mono[0] = 1.0;
  for (int i = 1; i < s->nmono; i++)
    mono[i] = mono[s->parent[i]] * w[s->pvar[i]];
}

void SR(law)(const jn_series_space *s, const jn_elaw *l, const SR_T *U, const SR_T *V, SR_T *out,
             SR_T *tmp, int d) {
  SR(poly)(s, l->k, JN_SPRING_MAX_DEGREE, U, out, tmp, d);
  out[0] += l->f0;
  out[0] += l->d0;
  for (int i = 0; i < s->nmono; i++)
    out[i] += l->c1 * V[i];
  if (l->c3 != 0.0) {
    SR(mul)(s, V, V, tmp, d);
    SR(muladd)(s, l->c3, tmp, V, out, d);
  }
}

void SR(flow)(const jn_series_space *s, const jn_mech *m, const jn_elaw *laws, const SR_T *S,
              SR_T *F, SR_T *work, int d) {
  int n = jn_mech_ndof(m), nm = s->nmono, top = s->deg_off[d + 1];
  size_t bytes = (size_t)nm * sizeof *F;
  SR_T *U = work, *V = work + nm, *f = work + 2 * nm, *tmp = work + 3 * nm;
  memcpy(F, S + (size_t)n * (size_t)nm, (size_t)n * bytes);
  memset(F + (size_t)n * (size_t)nm, 0, (size_t)n * bytes);
  for (int e = 0; e < jn_mech_n_elements(m); e++) {
    const int *coord;
    const double *coef;
    int nt = jn_mech_element_row(m, e, &coord, &coef);
    memset(U, 0, bytes);
    memset(V, 0, bytes);
    for (int k = 0; k < nt; k++)
      for (int i = 0; i < top; i++) {
        U[i] += coef[k] * S[(size_t)coord[k] * (size_t)nm + (size_t)i];
        V[i] += coef[k] * S[(size_t)(n + coord[k]) * (size_t)nm + (size_t)i];
      }
    SR(law)(s, &laws[e], U, V, f, tmp, d);
    if (laws[e].cw != 0.0) { /* a clipped law between its clips: plus cw W, W = R x' */
      const int *rc;
      const double *rv;
      int nr = jn_mech_element_aux_row(m, e, 1, &rc, &rv);
      for (int k = 0; k < nr; k++)
        for (int i = 0; i < top; i++)
          f[i] += laws[e].cw * rv[k] * S[(size_t)(n + rc[k]) * (size_t)nm + (size_t)i];
    }
    for (int k = 0; k < nt; k++) {
      double w = -coef[k] / jn_mech_mass(m, coord[k]);
      SR_T *Fi = F + (size_t)(n + coord[k]) * (size_t)nm;
      for (int i = 0; i < nm; i++)
        Fi[i] += w * f[i];
    }
  }
}
