/* Sliding of on-off semi-active dampers on their switching surface (models/slide.h). An
 * on-off law (models/law_onoff.c) switches its damping where its reference velocity W = R x'
 * changes sign; its force jumps there, and where the flows on both sides point into W = 0 the
 * motion neither crosses nor stays on one side: it slides on W = 0 (Filippov), the damper
 * giving the force lambda between c_min V and c_max V that keeps W' = 0. With the sliding
 * dampers' forces as unknowns, W_i' = R_i a = 0 for every sliding i is the small linear system
 * D lambda = R a0, D_ij = R_i M^-1 B_j^T, a0 the accelerations with those dampers removed
 * (their elements' springs stay): solved here, added to the accelerations, and watched by the
 * sliding guard, -(lambda - c_min V)(lambda - c_max V), which is >= 0 while lambda lies
 * between the two forces and falls through zero where it reaches one of them: there the
 * motion leaves W = 0 to the side whose force that is. Everything else (bits, transitions,
 * the guard directions) is in models/mech.c's automaton, which calls in here. */
#include "models/slide.h"

#include "models/hybrid.h"

#include <math.h>
#include <string.h>

/* R M^-1 B^T for a reference row (rc, rv, nr) and element row (bc, bv, nb). */
static double coupling_rows(const jn_mech *m, const int *rc, const double *rv, int nr,
                            const int *bc, const double *bv, int nb) {
  double d = 0.0;
  for (int a = 0; a < nr; a++)
    for (int k = 0; k < nb; k++)
      if (bc[k] == rc[a]) d += rv[a] * bv[k] / m->mass[rc[a]];
  return d;
}

int jn_semiactive_check(jn_mech *m, const char *name, int nrows, const int *nterms,
                        const int *const *coord, const double *const *coef, const jn_guard *gs,
                        int ngl) {
  int refs = 0, slides = 0;
  for (int i = 0; i < ngl; i++) {
    refs |= gs[i].row >= 1;
    slides += gs[i].on == JN_GUARD_ON_SLIDE;
  }
  if (!refs && !slides) return JN_OK;
  if (nrows < 2)
    return jn_fail(m->ctx, JN_ERR_INPUT, "element %s: a semi-active law needs a reference velocity",
                   name);
  for (int a = 0; a < nterms[1]; a++) {
    int on = 0;
    for (int k = 0; k < nterms[0]; k++)
      on |= coord[0][k] == coord[1][a];
    if (!on)
      return jn_fail(m->ctx, JN_ERR_INPUT,
                     "element %s: its reference velocity may only combine the element's own "
                     "coordinates (%s is not one of them)",
                     name, m->names[coord[1][a]] ? m->names[coord[1][a]] : "a coordinate");
  }
  if (slides) {
    if (m->nslide + slides > JN_SLIDE_MAX)
      return jn_fail(m->ctx, JN_ERR_INPUT,
                     "element %s: at most %d on-off semi-active dampers in one model", name,
                     JN_SLIDE_MAX);
    if (!(fabs(coupling_rows(m, coord[1], coef[1], nterms[1], coord[0], coef[0], nterms[0])) > 0))
      return jn_fail(m->ctx, JN_ERR_INPUT,
                     "element %s: its reference velocity does not move with the damper's force "
                     "(R M^-1 B^T = 0)",
                     name);
  }
  if (m->nref + 1 > m->capref) {
    int cap = m->capref ? 2 * m->capref : 8;
    int *p = jn_realloc(m->ctx, m->ref_el, (size_t)cap * sizeof *p);
    if (!p) return JN_ERR_NOMEM;
    m->ref_el = p;
    m->capref = cap;
  }
  return JN_OK;
}

void jn_semiactive_add(jn_mech *m, int e) {
  int first = m->gfirst[e], ng = m->gcount[e], cw = 0;
  for (int st = 0; st < 1 << ng; st++)
    cw |= m->eff[m->eoff[e] + st].cw != 0.0;
  if (cw) m->ref_el[m->nref++] = e;
  for (int i = 0; i < ng; i++) {
    if (m->gspec[first + i].on != JN_GUARD_ON_SLIDE) continue;
    jn_slide_el *s = &m->slide[m->nslide++];
    s->e = e;
    s->gv = first;     /* the on-off law's guard 0: V */
    s->gw = first + 1; /* its guard 1: W */
    s->gs = first + i; /* the sliding guard */
  }
}

int jn_slide_mask(const jn_mech *m, const jn_bits *bits) {
  int mask = 0;
  for (int i = 0; i < m->nslide; i++)
    if (JN_BITS_GET(bits, m->slide[i].gs)) mask |= 1 << i;
  return mask;
}

int jn_slide_cons(const jn_mech *m, int mask, jn_cons *c, int *idx) {
  int k = 0;
  for (int i = 0; i < m->nslide; i++)
    if (mask >> i & 1) {
      if (idx) idx[k] = i;
      c[k++] = (jn_cons){m->slide[i].e, JN_CONS_REF};
    }
  return k;
}

int jn_slide_correct(const jn_mech *m, int mask, double *a, double *lam) {
  int idx[JN_SLIDE_MAX];
  jn_cons c[JN_SLIDE_MAX] = {{0, 0}};
  double f[JN_SLIDE_MAX], A[JN_SLIDE_MAX * JN_SLIDE_MAX];
  int k = jn_slide_cons(m, mask, c, idx);
  jn_cons_correct(m, c, k, a, NULL, f, A);
  for (int p = 0; lam && p < k; p++)
    lam[idx[p]] = f[p];
  return 0;
}

double jn_slide_margin(const jn_mech *m, int i, double lam, double V) {
  const jn_law *law = &m->law[m->slide[i].e];
  return -(lam - law->p[0] * V) * (lam - law->p[1] * V);
}

int jn_slide_leaves_to_max(const jn_mech *m, int i, double lam, double V) {
  const jn_law *law = &m->law[m->slide[i].e];
  return fabs(lam - law->p[1] * V) < fabs(lam - law->p[0] * V);
}

double jn_slide_ref_rate(const jn_mech *m, int i, const double *a) {
  return m->gspec[m->slide[i].gw].sign * jn_kernel_ref_dot(m, m->slide[i].e, a);
}

int jn_slide_transition(const jn_mech *m, double t, const double *y, const int *fired,
                        const jn_bits *from, jn_bits *to, jn_slide_flow_fn flow, const void *ud) {
  int old = jn_slide_mask(m, from), rc = 0, n = m->n;
  for (int j = 0; j < m->ng; j++)
    if (fired[j] && m->gspec[j].on != JN_GUARD_ON_SLIDE) jn_bits_put(to, j, fired[j] > 0);
  double lam[JN_SLIDE_MAX];
  if (old && (rc = flow(ud, t, y, from, NULL, lam)) == 0)
    for (int i = 0; i < m->nslide; i++) {
      const jn_slide_el *d = &m->slide[i];
      if (!(old >> i & 1) || !fired[d->gs]) continue;
      double V = jn_mech_rate_at(m, d->e, t, y + n);
      int v = JN_BITS_GET(to, d->gv), to_max = jn_slide_leaves_to_max(m, i, lam[i], V);
      jn_bits_put(to, d->gw, to_max ? v : !v);
      jn_bits_put(to, d->gs, 0);
    }
  int entering = 0;
  for (int i = 0; i < m->nslide; i++)
    entering |= !(old >> i & 1) && fired[m->slide[i].gw];
  if (rc == 0 && entering) {
    double *a = jn_alloc(m->ctx, (size_t)n * sizeof *a);
    if (!a || (rc = flow(ud, t, y, to, a, NULL)) != 0) rc = -1;
    /* (the sliding bits set here are no W bits, which the loop reads) */
    for (int i = 0; rc == 0 && i < m->nslide; i++) {
      const jn_slide_el *d = &m->slide[i];
      if ((old >> i & 1) || !fired[d->gw]) continue;
      double rate = jn_slide_ref_rate(m, i, a);
      if (JN_BITS_GET(to, d->gw) ? rate < 0 : rate > 0) jn_bits_put(to, d->gs, 1);
    }
    jn_dealloc(m->ctx, a);
  }
  return rc;
}

double jn_element_force_total(const jn_mech *m, int e, const jn_bits *bits, double U, double V,
                              const double *y, const double *slide, const double *item) {
  const jn_elaw *l = jn_kernel_law(m, e, bits);
  double F = jn_elaw_force(l, U, V);
  if (l->cw != 0.0) F += l->cw * jn_kernel_ref_dot(m, e, y + m->n);
  for (int i = 0; slide && i < m->nslide; i++)
    if (m->slide[i].e == e) F += slide[i];
  for (int i = 0; item && i < jn_mech_n_hybrid(m); i++)
    if (m->hy->it[i].e == e) F += item[i];
  return F;
}

jn_guard jn_semiactive_guard(int on, double sign, double mix, const char *suffix,
                             const char *label) {
  return (jn_guard){.on = on,
                    .row = 1,
                    .sign = sign,
                    .kind = JN_GUARD_OTHER,
                    .suffix = suffix,
                    .label = label,
                    .mix = mix};
}

const char *jn_semiactive_check_law(const jn_law *law, int nparams, const char *only) {
  if (law->c1[0] != 0 || law->c1[1] != 0 || law->c3[0] != 0 || law->c3[1] != 0) return only;
  if (!(law->p[0] >= 0) || !(law->p[1] >= law->p[0])) return "0 <= c_min <= c_max";
  for (int i = nparams; i < JN_LAW_MAX_PARAMS; i++)
    if (law->p[i] != 0) return only;
  return NULL;
}

void jn_semiactive_linearize(jn_law *law) {
  double mean = 0.5 * (law->p[0] + law->p[1]);
  law->damper = JN_DAMPER_LINEAR;
  law->c1[0] = law->c1[1] = mean;
  for (int i = 0; i < JN_LAW_MAX_PARAMS; i++)
    law->p[i] = 0.0;
}
