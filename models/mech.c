/* The mechanical form M x'' = -B^T F(Bx, Bx') as it is built (coordinates, elements added
 * into the kernel's arrays with their laws decoded once, models/kernel.h) and the automaton
 * made from it: the flow specialised at creation (a table of every element's effective law per
 * int branch), the sparse Jacobian assembled from precomputed slots (each element adds
 * coef_a coef_b dF/dU and dF/dV to fixed positions of the CSC value array, so the pattern of
 * B^T B is never formed dense), the guards each element's law declares (V_e = 0 of a
 * piecewise damper, the load of a unilateral contact, any affine guard on a row of x or x')
 * under switching/'s sign rule, the start rule, the energy and the dissipated power. The branch is
 * a bit vector inside (one int word for up to 30 guards, wide branches beyond), so a chain with a
 * piecewise damper at every mass works. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "jounce/limits.h"
#include "jounce/road.h"
#include "models/hybrid.h"
#include "models/kernel.h"
#include "models/mech_fast.h"
#include "models/slide.h"

int jn_mech_create(jn_ctx *ctx, int ndof, jn_mech **out) {
  *out = NULL;
  if (ndof <= 0)
    return jn_fail(ctx, JN_ERR_INPUT, "a mechanical model needs at least one coordinate");
  jn_mech *m = jn_calloc(ctx, 1, sizeof *m);
  if (!m) return JN_ERR_NOMEM;
  m->ctx = ctx;
  m->n = ndof;
  m->names = jn_calloc(ctx, (size_t)ndof, sizeof *m->names);
  m->mass = jn_calloc(ctx, 2 * (size_t)ndof, sizeof *m->mass); /* the masses, their inverses */
  m->row = jn_calloc(ctx, 1, sizeof *m->row);
  if (m->mass) m->imass = m->mass + ndof;
  if (!m->names || !m->mass || !m->row) {
    jn_mech_free(m);
    return JN_ERR_NOMEM;
  }
  *out = m;
  return JN_OK;
}

void jn_mech_free(jn_mech *m) {
  if (!m) return;
  jn_ctx *ctx = m->ctx;
  if (m->names)
    for (int i = 0; i < m->n; i++)
      jn_dealloc(ctx, m->names[i]);
  for (int e = 0; e < m->ne; e++)
    jn_dealloc(ctx, m->ename[e]);
  void *arrays[] = {m->pot,    m->names,  m->mass,   m->ename,  m->law,      m->eff,    m->eoff,
                    m->row,    m->col,    m->val,    m->gfirst, m->gcount,   m->cbit,   m->xfirst,
                    m->xcount, m->xptr,   m->xcol,   m->xval,   m->guard_el, m->gspec,  m->rcoef,
                    m->roff,   m->rtrack, m->fcoord, m->famp,   m->ffreq,    m->fphase, m->ref_el};
  for (size_t i = 0; i < sizeof arrays / sizeof *arrays; i++)
    jn_dealloc(ctx, arrays[i]);
  jn_hybrid_free(ctx, m->hy);
  jn_dealloc(ctx, m);
}

int jn_mech_set_coord(jn_mech *m, int i, const char *name, double mass) {
  if (i < 0 || i >= m->n) return jn_fail(m->ctx, JN_ERR_INPUT, "coordinate %d out of range", i);
  if (!(mass > 0) || !isfinite(mass) || !isfinite(1.0 / mass))
    return jn_fail(m->ctx, JN_ERR_INPUT,
                   "mass of %s must be positive and finite, with a finite inverse (got %g)", name,
                   mass);
  char *copy = jn_strdup(m->ctx, name);
  if (!copy) return JN_ERR_NOMEM;
  jn_dealloc(m->ctx, m->names[i]);
  m->names[i] = copy;
  m->mass[i] = mass;
  m->imass[i] = 1.0 / mass;
  return JN_OK;
}

static int check_law(jn_ctx *ctx, const char *name, const jn_law *law) {
  for (int p = 0; p <= JN_SPRING_MAX_DEGREE; p++)
    if (!isfinite(law->k[p]))
      return jn_fail(ctx, JN_ERR_INPUT, "element %s: spring coefficient k%d is not finite", name,
                     p);
  if (law->k[0] != 0.0)
    return jn_fail(ctx, JN_ERR_INPUT, "element %s: k0 must be 0 (equilibrium at U = 0)", name);
  for (int b = 0; b < 2; b++)
    if (!isfinite(law->c1[b]) || !isfinite(law->c3[b]))
      return jn_fail(ctx, JN_ERR_INPUT, "element %s: damper coefficients must be finite", name);
  for (int i = 0; i < JN_LAW_MAX_PARAMS; i++)
    if (!isfinite(law->p[i]))
      return jn_fail(ctx, JN_ERR_INPUT, "element %s: law coefficient p%d is not finite", name, i);
  const char *stop = jn_law_stop_check(law);
  if (stop) return jn_fail(ctx, JN_ERR_INPUT, "element %s: %s", name, stop);
  const jn_law_kind *kind = jn_law_kind_get(law->damper);
  const char *why = kind ? kind->check(law) : "no such law";
  if (why)
    return jn_fail(ctx, JN_ERR_INPUT, "element %s: damper coefficients do not fit law %s (%s)",
                   name, jn_damper_law_name(law->damper), why);
  if (law->contact != 0 && law->contact != 1)
    return jn_fail(ctx, JN_ERR_INPUT, "element %s: contact must be 0 or 1", name);
  if (!law->contact && law->preload != 0.0)
    return jn_fail(ctx, JN_ERR_INPUT, "element %s: a preload needs a unilateral contact", name);
  if (law->contact && (!isfinite(law->preload) || law->preload < 0 || !(law->k[1] > 0)))
    return jn_fail(ctx, JN_ERR_INPUT,
                   "element %s: a unilateral contact needs a finite preload >= 0 and k1 > 0", name);
  return JN_OK;
}

/* One growable array: where its pointer is, its element size, and how many entries it has
 * beyond the capacity (row: one more). */
typedef struct {
  void **p;
  size_t size;
  int extra;
} grow_arr;
#define GROW(ptr, extra)                                                                           \
  { (void **)&(ptr), sizeof *(ptr), (extra) }

/* The arrays `a` grown together to room for `need` entries, the capacity doubling from
 * `first`. */
static int grow_to(jn_ctx *ctx, int *cap, int need, int first, const grow_arr *a, int na) {
  if (need <= *cap) return JN_OK;
  int c = *cap ? 2 * *cap : first;
  while (c < need)
    c *= 2;
  for (int i = 0; i < na; i++) {
    void *q = jn_realloc(ctx, *a[i].p, ((size_t)c + (size_t)a[i].extra) * a[i].size);
    if (!q) return JN_ERR_NOMEM;
    *a[i].p = q;
  }
  *cap = c;
  return JN_OK;
}

/* Room for `ne` elements, `nnzb` terms of B, `ng` guards, `neff` effective laws, `nx`
 * auxiliary rows and `nnzx` of their terms. */
static int reserve(jn_mech *m, int ne, int nnzb, int ng, int neff, int nx, int nnzx) {
  const grow_arr el[] = {GROW(m->pot, 0),    GROW(m->ename, 0), GROW(m->law, 0),
                         GROW(m->eoff, 0),   GROW(m->row, 1),   GROW(m->gfirst, 0),
                         GROW(m->gcount, 0), GROW(m->cbit, 0),  GROW(m->xfirst, 0),
                         GROW(m->xcount, 0), GROW(m->rcoef, 0), GROW(m->roff, 0),
                         GROW(m->rtrack, 0)};
  const grow_arr b[] = {GROW(m->col, 0), GROW(m->val, 0)};
  const grow_arr g[] = {GROW(m->guard_el, 0), GROW(m->gspec, 0)};
  const grow_arr eff[] = {GROW(m->eff, 0)};
  const grow_arr xp[] = {GROW(m->xptr, 0)};
  const grow_arr xb[] = {GROW(m->xcol, 0), GROW(m->xval, 0)};
  jn_ctx *ctx = m->ctx;
  int had_x = m->capx > 0;
  if (grow_to(ctx, &m->cap, ne, 8, el, (int)(sizeof el / sizeof *el)) ||
      grow_to(ctx, &m->capb, nnzb, 32, b, 2) || grow_to(ctx, &m->capg, ng, 8, g, 2) ||
      grow_to(ctx, &m->capeff, neff, 16, eff, 1) || grow_to(ctx, &m->capx, nx + 1, 4, xp, 1) ||
      grow_to(ctx, &m->capxb, nnzx, 8, xb, 2))
    return JN_ERR_NOMEM;
  if (!had_x) m->xptr[0] = 0;
  return JN_OK;
}

/* The element's effective laws, one per state of its guards: done when the element is added,
 * never per call. */
static void decode_element(jn_mech *m, int e) {
  unsigned ns = 1u << m->gcount[e];
  for (unsigned st = 0; st < ns; st++)
    jn_law_decode(&m->law[e], st, &m->eff[m->eoff[e] + (int)st]);
}

static int check_row(jn_ctx *ctx, const jn_mech *m, const char *name, int nterms, const int *coord,
                     const double *coef) {
  if (nterms <= 0) return jn_fail(ctx, JN_ERR_INPUT, "element %s has no coordinates", name);
  for (int k = 0; k < nterms; k++) {
    if (coord[k] < 0 || coord[k] >= m->n)
      return jn_fail(ctx, JN_ERR_INPUT, "element %s: coordinate %d out of range", name, coord[k]);
    if (!isfinite(coef[k]))
      return jn_fail(ctx, JN_ERR_INPUT, "element %s: coefficient is not finite", name);
    for (int l = 0; l < k; l++)
      if (coord[l] == coord[k])
        return jn_fail(ctx, JN_ERR_INPUT, "element %s names a coordinate twice", name);
  }
  return JN_OK;
}

int jn_mech_add_element_rows(jn_mech *m, const char *name, int nrows, const int *nterms,
                             const int *const *coord, const double *const *coef,
                             const jn_law *law) {
  jn_ctx *ctx = m->ctx;
  int status;
  if (nrows < 1) return jn_fail(ctx, JN_ERR_INPUT, "element %s has no rows", name);
  for (int r = 0; r < nrows; r++)
    if ((status = check_row(ctx, m, name, nterms[r], coord[r], coef[r])) != JN_OK) return status;
  if ((status = check_law(ctx, name, law)) != JN_OK) return status;
  jn_guard gs[JN_ELEMENT_MAX_GUARDS];
  int ngl = jn_law_guards(law, gs), e = m->ne;
  for (int i = 0; i < ngl; i++)
    if (gs[i].row >= nrows)
      return jn_fail(ctx, JN_ERR_INPUT,
                     "element %s: its law has a guard on auxiliary row %d, the element has %d "
                     "rows",
                     name, gs[i].row, nrows);
  if ((status = jn_semiactive_check(m, name, nrows, nterms, coord, coef, gs, ngl)) != JN_OK)
    return status;
  int nb = m->row[e], nxt = 0, nx = m->nx;
  for (int r = 1; r < nrows; r++)
    nxt += nterms[r];
  int nnzx = m->nx ? m->xptr[m->nx] : 0;
  char *copy = jn_strdup(ctx, name);
  if (!copy || reserve(m, e + 1, nb + nterms[0], m->ng + ngl, m->neff + (1 << ngl), nx + nrows - 1,
                       nnzx + nxt) != JN_OK) {
    jn_dealloc(ctx, copy);
    return JN_ERR_NOMEM;
  }
  m->ename[e] = copy;
  m->law[e] = *law;
  jn_law_epot(law, &m->pot[e]);
  memcpy(m->col + nb, coord[0], (size_t)nterms[0] * sizeof *coord[0]);
  memcpy(m->val + nb, coef[0], (size_t)nterms[0] * sizeof *coef[0]);
  m->row[e + 1] = nb + nterms[0];
  m->xfirst[e] = nx;
  m->xcount[e] = nrows - 1;
  for (int r = 1; r < nrows; r++) {
    int at = m->xptr[m->nx];
    memcpy(m->xcol + at, coord[r], (size_t)nterms[r] * sizeof *coord[r]);
    memcpy(m->xval + at, coef[r], (size_t)nterms[r] * sizeof *coef[r]);
    m->xptr[m->nx + 1] = at + nterms[r];
    m->nx++;
  }
  m->rcoef[e] = m->roff[e] = 0.0;
  m->rtrack[e] = JN_TRACK_LEFT;
  m->gfirst[e] = ngl ? m->ng : 0;
  m->gcount[e] = ngl;
  m->cbit[e] = -1;
  for (int i = 0; i < ngl; i++) {
    if (gs[i].on == JN_GUARD_ON_LOAD) m->cbit[e] = i;
    m->gspec[m->ng] = gs[i];
    m->guard_el[m->ng++] = e;
  }
  m->eoff[e] = m->neff;
  m->neff += 1 << ngl;
  decode_element(m, e);
  jn_semiactive_add(m, e);
  m->ne++;
  return JN_OK;
}

int jn_mech_add_element(jn_mech *m, const char *name, int nterms, const int *coord,
                        const double *coef, const jn_law *law) {
  return jn_mech_add_element_rows(m, name, 1, &nterms, &coord, &coef, law);
}

/* A copy of m with every law passed through `lin` (NULL: as it is). */
static int copy_mech(jn_ctx *ctx, const jn_mech *m, void (*lin)(jn_law *), jn_mech **out) {
  jn_mech *c = NULL;
  int status = jn_mech_create(ctx, m->n, &c);
  for (int i = 0; status == JN_OK && i < m->n; i++)
    status = jn_mech_set_coord(c, i, m->names[i] ? m->names[i] : "", m->mass[i]);
  for (int e = 0; status == JN_OK && e < m->ne; e++) {
    int nr = 1 + m->xcount[e], nt[1 + JN_ELEMENT_MAX_GUARDS];
    const int *co[1 + JN_ELEMENT_MAX_GUARDS];
    const double *cf[1 + JN_ELEMENT_MAX_GUARDS];
    for (int r = 0; r < nr; r++)
      nt[r] = r ? jn_mech_element_aux_row(m, e, r, &co[r], &cf[r])
                : jn_mech_element_row(m, e, &co[r], &cf[r]);
    jn_law law = m->law[e];
    if (lin) lin(&law);
    status = jn_mech_add_element_rows(c, m->ename[e], nr, nt, co, cf, &law);
  }
  for (int e = 0; status == JN_OK && e < m->ne; e++)
    if (m->rcoef[e] != 0)
      status = jn_mech_set_element_road(c, e, m->rcoef[e], m->rtrack[e], m->roff[e]);
  if (status == JN_OK) jn_mech_set_road(c, m->road);
  for (int k = 0; status == JN_OK && k < m->nforce; k++)
    status = jn_mech_add_force(c, m->fcoord[k], m->famp[k], m->ffreq[k], m->fphase[k]);
  /* stops and friction have no linear twin: the twin goes without them */
  if (status == JN_OK && !lin) status = jn_hybrid_copy(ctx, m->hy, &c->hy);
  if (status != JN_OK) {
    jn_mech_free(c);
    c = NULL;
  }
  *out = c;
  return status;
}

int jn_mech_clone(jn_ctx *ctx, const jn_mech *m, jn_mech **out) {
  return copy_mech(ctx, m, NULL, out);
}

/* The linear twin of one law: linear spring, the law's linearised damper, no contact. */
static void linearize_law(jn_law *law) {
  for (int p = 2; p <= JN_SPRING_MAX_DEGREE; p++)
    law->k[p] = 0.0;
  memset(law->gap, 0, sizeof law->gap); /* about equilibrium, clear of every stop */
  memset(law->stop_k, 0, sizeof law->stop_k);
  jn_law_kind_get(law->damper)->linearize(law);
  law->contact = 0;
  law->preload = 0.0;
}

int jn_mech_linearize(jn_ctx *ctx, const jn_mech *m, jn_mech **out) {
  return copy_mech(ctx, m, linearize_law, out);
}

int jn_mech_ndof(const jn_mech *m) { return m->n; }
const char *jn_mech_coord_name(const jn_mech *m, int i) { return m->names[i]; }
double jn_mech_mass(const jn_mech *m, int i) { return m->mass[i]; }
int jn_mech_n_elements(const jn_mech *m) { return m->ne; }
const char *jn_mech_element_name(const jn_mech *m, int e) { return m->ename[e]; }
const jn_law *jn_mech_element_law(const jn_mech *m, int e) { return &m->law[e]; }
int jn_mech_n_guards(const jn_mech *m) { return m->ng; }
int jn_mech_guard_element(const jn_mech *m, int j) { return m->guard_el[j]; }
int jn_mech_guard_is_contact(const jn_mech *m, int j) {
  return m->gspec[j].kind == JN_GUARD_CONTACT;
}
jn_guard_kind jn_mech_guard_kind(const jn_mech *m, int j) { return m->gspec[j].kind; }
const char *jn_mech_guard_label(const jn_mech *m, int j) { return m->gspec[j].label; }
int jn_mech_element_guards(const jn_mech *m, int e, int *first) {
  *first = m->gfirst[e];
  return m->gcount[e];
}

int jn_mech_element_aux_row(const jn_mech *m, int e, int r, const int **coord,
                            const double **coef) {
  if (r < 1 || r > m->xcount[e]) return 0;
  int x = m->xfirst[e] + r - 1;
  *coord = m->xcol + m->xptr[x];
  *coef = m->xval + m->xptr[x];
  return m->xptr[x + 1] - m->xptr[x];
}

int jn_mech_element_row(const jn_mech *m, int e, const int **coord, const double **coef) {
  *coord = m->col + m->row[e];
  *coef = m->val + m->row[e];
  return m->row[e + 1] - m->row[e];
}

void jn_mech_deflections(const jn_mech *m, const double *y, double *U, double *V) {
  jn_kernel_uv(m, y, U, V);
}

/* ---- base motion ------------------------------------------------------------------------ */

int jn_mech_set_element_road(jn_mech *m, int e, double coef, int track, double offset) {
  if (e < 0 || e >= m->ne) return jn_fail(m->ctx, JN_ERR_INPUT, "element %d out of range", e);
  if (!isfinite(coef) || !isfinite(offset) || offset < 0)
    return jn_fail(m->ctx, JN_ERR_INPUT,
                   "element %s: the road coefficient and the offset must be finite, the offset "
                   "not negative",
                   m->ename[e]);
  if (track != JN_TRACK_LEFT && track != JN_TRACK_RIGHT)
    return jn_fail(m->ctx, JN_ERR_INPUT, "element %s: unknown track %d", m->ename[e], track);
  m->nroad += (coef != 0) - (m->rcoef[e] != 0);
  m->rcoef[e] = coef;
  m->rtrack[e] = track;
  m->roff[e] = offset;
  return JN_OK;
}

void jn_mech_set_road(jn_mech *m, const jn_road *road) { m->road = road; }
const jn_road *jn_mech_road(const jn_mech *m) { return m->road; }
int jn_mech_n_road_elements(const jn_mech *m) { return m->nroad; }
int jn_mech_element_road(const jn_mech *m, int e, double *coef, int *track, double *offset) {
  if (coef) *coef = m->rcoef[e];
  if (track) *track = m->rtrack[e];
  if (offset) *offset = m->roff[e];
  return m->rcoef[e] != 0;
}

/* ---- harmonic forces ------------------------------------------------------------------- */

static int check_force(const jn_mech *m, int coord, double amplitude, double frequency,
                       double phase) {
  if (coord < 0 || coord >= m->n)
    return jn_fail(m->ctx, JN_ERR_INPUT, "force: coordinate %d out of range", coord);
  if (!isfinite(amplitude) || !isfinite(frequency) || frequency < 0 || !isfinite(phase))
    return jn_fail(m->ctx, JN_ERR_INPUT,
                   "force on %s: amplitude and phase must be finite, the frequency finite and "
                   "not negative",
                   m->names[coord] ? m->names[coord] : "?");
  return JN_OK;
}

int jn_mech_add_force(jn_mech *m, int coord, double amplitude, double frequency, double phase) {
  int status = check_force(m, coord, amplitude, frequency, phase);
  if (status != JN_OK) return status;
  const grow_arr f[] = {GROW(m->fcoord, 0), GROW(m->famp, 0), GROW(m->ffreq, 0),
                        GROW(m->fphase, 0)};
  if ((status = grow_to(m->ctx, &m->capf, m->nforce + 1, 4, f, 4)) != JN_OK) return status;
  m->fcoord[m->nforce] = coord;
  m->nforce++;
  return jn_mech_set_force(m, m->nforce - 1, amplitude, frequency, phase);
}

int jn_mech_set_force(jn_mech *m, int k, double amplitude, double frequency, double phase) {
  if (k < 0 || k >= m->nforce) return jn_fail(m->ctx, JN_ERR_INPUT, "force %d out of range", k);
  int status = check_force(m, m->fcoord[k], amplitude, frequency, phase);
  if (status != JN_OK) return status;
  m->famp[k] = amplitude;
  m->ffreq[k] = frequency;
  m->fphase[k] = phase;
  return JN_OK;
}

int jn_mech_n_forces(const jn_mech *m) { return m->nforce; }

int jn_mech_force(const jn_mech *m, int k, int *coord, double *amplitude, double *frequency,
                  double *phase) {
  if (k < 0 || k >= m->nforce) return jn_fail(m->ctx, JN_ERR_INPUT, "force %d out of range", k);
  if (coord) *coord = m->fcoord[k];
  if (amplitude) *amplitude = m->famp[k];
  if (frequency) *frequency = m->ffreq[k];
  if (phase) *phase = m->fphase[k];
  return JN_OK;
}

/* Adds every harmonic force at t, divided by its coordinate's mass, to the accelerations a. */
static void add_forces(const jn_mech *m, double t, double *a) {
  for (int k = 0; k < m->nforce; k++)
    a[m->fcoord[k]] +=
        m->famp[k] * sin(2.0 * JN_PI * m->ffreq[k] * t + m->fphase[k]) / m->mass[m->fcoord[k]];
}

void jn_mech_accel_at(const jn_mech *m, double t, const double *y, const jn_bits *bits, double *sh,
                      double *a) {
  jn_mech_road_shift(m, t, sh);
  jn_kernel_accel_shift(m, y, bits, sh, a);
  add_forces(m, t, a);
}

void jn_mech_force_at(const jn_mech *m, double t, double *f) {
  for (int i = 0; i < m->n; i++)
    f[i] = 0.0;
  for (int k = 0; k < m->nforce; k++)
    f[m->fcoord[k]] += m->famp[k] * sin(2.0 * JN_PI * m->ffreq[k] * t + m->fphase[k]);
}

/* Non-zero when some element is on a road that is set. */
static int on_road(const jn_mech *m) { return m->nroad > 0 && m->road != NULL; }
/* Non-zero when the flow depends on time: on a road, or under a harmonic force. */
static int driven(const jn_mech *m) { return on_road(m) || m->nforce > 0; }

void jn_mech_road_shift(const jn_mech *m, double t, double *sh) {
  int ne = m->ne;
  for (int e = 0; e < ne; e++) {
    sh[e] = sh[ne + e] = 0.0;
    if (m->rcoef[e] == 0 || !m->road) continue;
    double r, rdot;
    jn_road_at(m->road, m->rtrack[e], m->roff[e], t, &r, &rdot);
    sh[e] = m->rcoef[e] * r;
    sh[ne + e] = m->rcoef[e] * rdot;
  }
}

int jn_mech_stop_times(const jn_mech *m, double t0, double t1, double **times, long *n) {
  *times = NULL;
  *n = 0;
  if (!on_road(m)) return JN_OK;
  long total = 0, got;
  int status;
  for (int e = 0; e < m->ne; e++) {
    if (m->rcoef[e] == 0) continue;
    if ((status = jn_road_stop_times(m->road, m->rtrack[e], m->roff[e], t0, t1, NULL, 0, &got)) !=
        JN_OK)
      return status;
    total += got;
  }
  if (total == 0) return JN_OK;
  double *buf = jn_calloc(m->ctx, (size_t)total, sizeof *buf);
  if (!buf) return JN_ERR_NOMEM;
  long k = 0;
  for (int e = 0; e < m->ne; e++) {
    if (m->rcoef[e] == 0) continue;
    if ((status = jn_road_stop_times(m->road, m->rtrack[e], m->roff[e], t0, t1, buf + k, total - k,
                                     &got)) != JN_OK) {
      jn_dealloc(m->ctx, buf);
      return status;
    }
    k += got;
  }
  *times = buf;
  *n = k; /* the simulator sorts them and drops repeats */
  return JN_OK;
}

static double element_u(const jn_mech *m, int e, const double *x) {
  return jn_kernel_row_dot(m, e, x);
}

double jn_mech_energy(const jn_mech *m, const double *y) {
  double E = 0.0;
  for (int i = 0; i < m->n; i++)
    E += 0.5 * m->mass[i] * y[m->n + i] * y[m->n + i];
  for (int e = 0; e < m->ne; e++)
    E += jn_epot_eval(&m->pot[e], element_u(m, e, y));
  return E;
}

double jn_mech_dissipation(const jn_mech *m, const double *y, int branch) {
  jn_bits w = (jn_bits)(unsigned)branch;
  return jn_kernel_dissipation(m, y, &w);
}

void jn_mech_flow_bits(const jn_mech *m, const double *y, const jn_bits *bits, double *ydot) {
  memcpy(ydot, y + m->n, (size_t)m->n * sizeof *ydot);
  jn_kernel_accel(m, y, bits, ydot + m->n);
  int nh = jn_mech_n_hybrid(m), mask = m->nslide ? jn_slide_mask(m, bits) : 0;
  /* the constraints of the branch (models/hybrid.c): the automaton's flow, without a road */
  if (nh)
    jn_hybrid_constrain(m, 0.0, y, bits, ydot + m->n, NULL, NULL, NULL);
  else if (mask)
    jn_slide_correct(m, mask, ydot + m->n, NULL);
}

void jn_mech_flow(const jn_mech *m, const double *y, int branch, double *ydot) {
  jn_bits bits = (jn_bits)(unsigned)branch;
  jn_mech_flow_bits(m, y, &bits, ydot);
}

double jn_mech_rate_at(const jn_mech *m, int e, double t, const double *v) {
  double V = element_u(m, e, v), r, rdot;
  if (m->rcoef[e] != 0 && m->road) {
    jn_road_at(m->road, m->rtrack[e], m->roff[e], t, &r, &rdot);
    V += m->rcoef[e] * rdot;
  }
  return V;
}

/* Row `r` of element e (0 its deflection row, r >= 1 an auxiliary row) times x. */
static double guard_row_dot(const jn_mech *m, int e, int r, const double *x) {
  if (r == 0) return element_u(m, e, x);
  const int *col;
  const double *val;
  int nt = jn_mech_element_aux_row(m, e, r, &col, &val);
  double u = 0.0;
  for (int k = 0; k < nt; k++)
    u += val[k] * x[col[k]];
  return u;
}

/* Guard j at state y and time t: sign (row . x or x' + the road under the element) - c, or
 * minus the load of a contact, its deflection measured from the road. */
double jn_mech_guard_value(const jn_mech *m, int j, double t, const double *y) {
  const jn_guard *g = &m->gspec[j];
  int e = m->guard_el[j];
  double r = 0.0, rdot = 0.0;
  if (g->road && m->rcoef[e] != 0 && m->road) {
    jn_road_at(m->road, m->rtrack[e], m->roff[e], t, &r, &rdot);
    r *= m->rcoef[e], rdot *= m->rcoef[e];
  }
  switch (g->on) {
  case JN_GUARD_ON_LOAD:
    return -(m->law[e].preload - jn_elaw_spring(&m->eff[m->eoff[e]], element_u(m, e, y) + r));
  case JN_GUARD_ON_X: return g->sign * (guard_row_dot(m, e, g->row, y) + r) - g->c;
  case JN_GUARD_ON_SLIDE: return -1.0; /* not a sign: clear unless the automaton slides */
  default: break;
  }
  double val = g->sign * (guard_row_dot(m, e, g->row, y + m->n) + rdot) - g->c;
  if (g->mix != 0.0) val += g->mix * jn_mech_rate_at(m, e, t, y + m->n);
  return val;
}

static void set_bit(jn_bits *bits, int j) { bits[j >> 6] |= (jn_bits)1 << (j & 63); }

int jn_mech_initial_bits(const jn_mech *m, const double *y, jn_bits *bits) {
  return jn_mech_initial_bits_at(m, 0.0, y, bits);
}

/* At an undecided guard the rates below leave out the road's own terms in V_e' and V_e''
 * (coef r'' and coef r''', unknown), though the accelerations see the road: a road that
 * starts flat, as every profile's does, leaves them exact. */
int jn_mech_initial_bits_at(const jn_mech *m, double t, const double *y, jn_bits *bits) {
  int n = m->n, undecided = 0;
  memset(bits, 0, (size_t)JN_BITS_WORDS(m->ng) * sizeof *bits);
  for (int j = 0; j < m->ng; j++) {
    double g = jn_mech_guard_value(m, j, t, y);
    if (g > 0)
      set_bit(bits, j);
    else if (g == 0)
      undecided++;
  }
  if (!undecided) return JN_OK;
  /* At V_e = 0 the damper force vanishes in both branches, at zero load a contact's force is
   * the same lifted or not, and a law continuous across its guards (a knee, a stop) is the
   * same on both sides, so the accelerations do not depend on the undecided bits; V_e'' is
   * taken by a forward difference along the flow. */
  double *a = jn_calloc(m->ctx, (size_t)(4 * n + 2 * m->ne), sizeof *a);
  if (!a) return JN_ERR_NOMEM;
  double *a2 = a + n, *y2 = a + 2 * n, *sh = a + 4 * n;
  /* with the road and the forces at t, then at t + h: the difference sees what they drive
   * from t on (a stop time's right side: a bump that starts at t pushes the wheel after it) */
  jn_mech_accel_at(m, t, y, bits, sh, a);
  double h = 1e-7;
  for (int i = 0; i < n; i++) {
    y2[i] = y[i] + h * y[n + i];
    y2[n + i] = y[n + i] + h * a[i];
  }
  jn_mech_accel_at(m, t + h, y2, bits, sh, a2);
  for (int j = 0; j < m->ng; j++) {
    if (jn_mech_guard_value(m, j, t, y) != 0) continue;
    const jn_guard *gs = &m->gspec[j];
    int e = m->guard_el[j];
    if (gs->on == JN_GUARD_ON_LOAD) {
      /* load' = -k'(U) V_e and, where V_e = 0, load'' = -k'(U) V_e' */
      double k = jn_elaw_dU(&m->eff[m->eoff[e]], element_u(m, e, y));
      double r1 = -k * element_u(m, e, y + n), r2 = -k * element_u(m, e, a);
      if (r1 < 0 || (r1 == 0 && r2 < 0)) set_bit(bits, j);
      continue;
    }
    /* g' and g'': of a velocity guard from the accelerations (the second by a difference), of
     * a position guard from the velocities and the accelerations */
    double r1, r2;
    if (gs->on == JN_GUARD_ON_SLIDE) continue;
    if (gs->on == JN_GUARD_ON_V) {
      r1 = gs->sign * guard_row_dot(m, e, gs->row, a) + gs->mix * element_u(m, e, a);
      r2 = (gs->sign * guard_row_dot(m, e, gs->row, a2) + gs->mix * element_u(m, e, a2) - r1) / h;
    } else {
      r1 = gs->sign * guard_row_dot(m, e, gs->row, y + n);
      r2 = gs->sign * guard_row_dot(m, e, gs->row, a);
    }
    if (r1 > 0 || (r1 == 0 && r2 >= 0)) set_bit(bits, j);
  }
  jn_dealloc(m->ctx, a);
  return JN_OK;
}

int jn_mech_initial_branch(const jn_mech *m, const double *y) {
  if (m->ng > JN_BRANCH_MAX_BITS)
    return jn_fail(m->ctx, JN_ERR_INPUT,
                   "%d guards: the branch does not fit an int (jn_mech_initial_bits)", m->ng);
  jn_bits w = 0;
  int status = jn_mech_initial_bits(m, y, &w);
  return status != JN_OK ? status : (int)w;
}

/* ---- the automaton ---------------------------------------------------------------------- */

typedef struct {
  const jn_mech *m;
  int n, ns, diss;
  int nnz;
  int *colptr, *rowind;
  int *pair_x, *pair_v; /* per element term pair (a, b): slot of (row n+coord_a, col coord_b) */
  double *pair_w;       /* -coef_a coef_b / mass_a */
  int *pair_off;        /* ne + 1 offsets into the pair arrays */
  int *ident;           /* n slots of the identity block d x / d v */
  int *diss_slot;       /* per coordinate: slot in the dissipation row, or -1 */
  char **names;
  /* The flow specialised at creation (models/mech_fast.h): what the flow calls, driven or
   * not, for int and wide branches alike. */
  jn_mech_fast *fast;
  int *dguard_row; /* per guard of a damper: its element (V_e is the guard), else -1 */
  int slide_ext;   /* JN_MECH_SLIDE_EXTERNAL: the sliding forces are the caller's */
} mech_sys;

static void mech_sys_free(void *ud) {
  mech_sys *s = ud;
  if (!s) return;
  jn_ctx *ctx = s->m->ctx;
  if (s->names)
    for (int i = 0; i < s->ns; i++)
      jn_dealloc(ctx, s->names[i]);
  jn_dealloc(ctx, s->names);
  jn_dealloc(ctx, s->colptr);
  jn_dealloc(ctx, s->rowind);
  jn_dealloc(ctx, s->pair_x);
  jn_dealloc(ctx, s->pair_v);
  jn_dealloc(ctx, s->pair_w);
  jn_dealloc(ctx, s->pair_off);
  jn_dealloc(ctx, s->ident);
  jn_dealloc(ctx, s->diss_slot);
  jn_mech_fast_free(s->fast);
  jn_dealloc(ctx, s->dguard_row);
  jn_dealloc(ctx, s);
}

/* Shifts of up to this many elements live on the stack; a bigger driven model allocates them
 * per call (the flow must not write to the system, which threads may share). */
#define SHIFT_STACK 64

/* The flow of a model on a road or under harmonic forces in branch `bits`: every deflection
 * and rate measured from the road at t, the forces at t added to the accelerations. */
static int driven_flow(const mech_sys *s, double t, const double *y, double *ydot,
                       const jn_bits *bits) {
  const jn_mech *m = s->m;
  int n = s->n, ne = m->ne;
  double stack[2 * SHIFT_STACK], *sh = stack;
  if (ne > SHIFT_STACK && !(sh = jn_alloc(m->ctx, 2 * (size_t)ne * sizeof *sh))) return -1;
  memcpy(ydot, y + n, (size_t)n * sizeof *ydot);
  jn_mech_road_shift(m, t, sh);
  jn_mech_fast_accel_shift(s->fast, y, bits, sh, ydot + n);
  add_forces(m, t, ydot + n);
  if (s->diss) {
    double p = 0.0;
    for (int e = 0; e < ne; e++) {
      double V = jn_kernel_row_dot(m, e, y + n) + sh[ne + e];
      p += V * jn_kernel_damper_force(m, e, jn_kernel_law(m, e, bits), V, y + n);
    }
    ydot[2 * n] = p;
  }
  if (sh != stack) jn_dealloc(m->ctx, sh);
  return 0;
}

/* Element e's deflection and rate at (t, y), from the road under it. */
static void element_uv_at(const jn_mech *m, int e, double t, const double *y, double *U,
                          double *V) {
  jn_kernel_uv_of(m, e, y, U, V);
  if (m->rcoef[e] == 0 || !m->road) return;
  double r, rdot;
  jn_road_at(m->road, m->rtrack[e], m->roff[e], t, &r, &rdot);
  *U += m->rcoef[e] * r;
  *V += m->rcoef[e] * rdot;
}

/* The on-off dampers that slide in branch `bits` (models/slide.c): their forces lambda, which
 * keep every sliding W' = 0, added to the accelerations of ydot (decoded without them), and
 * lambda V to the dissipated power; lam (may be NULL) receives them. */
static int slide_flow(const mech_sys *s, double t, const double *y, const jn_bits *bits,
                      double *ydot, double *lam) {
  const jn_mech *m = s->m;
  int mask = m->nslide && !s->slide_ext ? jn_slide_mask(m, bits) : 0;
  if (!mask) return 0;
  double l[JN_SLIDE_MAX];
  jn_slide_correct(m, mask, ydot + s->n, l);
  for (int i = 0; i < m->nslide; i++) {
    if (!(mask >> i & 1)) continue;
    if (s->diss) ydot[2 * s->n] += l[i] * jn_mech_rate_at(m, m->slide[i].e, t, y + s->n);
    if (lam) lam[i] = l[i];
  }
  return 0;
}

/* The undriven flow, [x', a]: the specialised accelerations (models/mech_fast.h). */
static inline void plain_flow(const mech_sys *s, const double *y, const jn_bits *bits,
                              double *ydot) {
  memcpy(ydot, y + s->n, (size_t)s->n * sizeof *ydot);
  jn_mech_fast_accel(s->fast, y, bits, ydot + s->n);
}

/* The flow of branch `bits`, and the sliding dampers' forces into lam (may be NULL). */
static int __attribute__((noinline)) flow_bits_lam(const mech_sys *s, double t, const double *y,
                                                   double *ydot, const jn_bits *bits, double *lam) {
  if (driven(s->m)) {
    if (driven_flow(s, t, y, ydot, bits) != 0) return -1;
    return slide_flow(s, t, y, bits, ydot, lam);
  }
  plain_flow(s, y, bits, ydot);
  if (s->diss) ydot[2 * s->n] = jn_kernel_dissipation(s->m, y, bits);
  return s->m->nslide ? slide_flow(s, t, y, bits, ydot, lam) : 0;
}

static int mech_flow_bits(double t, const double *y, double *ydot, const jn_bits *bits, void *ud) {
  return flow_bits_lam(ud, t, y, ydot, bits, NULL);
}

/* The flow of an int branch, and the sliding dampers' forces into lam (may be NULL). */
static int flow_branch(const mech_sys *s, double t, const double *y, double *ydot, int branch,
                       double *lam) {
  jn_bits w = (jn_bits)(unsigned)branch;
  return flow_bits_lam(s, t, y, ydot, &w, lam);
}

/* An undriven model without a dissipation state or sliding dampers, the simulator's common
 * case, takes the specialised flow without flow_bits_lam's other paths. */
static int mech_flow(double t, const double *y, double *ydot, int branch, void *ud) {
  const mech_sys *s = ud;
  if (driven(s->m) || s->diss || s->m->nslide) return flow_branch(s, t, y, ydot, branch, NULL);
  jn_bits w = (jn_bits)(unsigned)branch;
  plain_flow(s, y, &w, ydot);
  return 0;
}

static int find_slot(const mech_sys *s, int row, int col);

/* The semi-active terms of the Jacobian: a force cw W along element e's row adds cw B_e^T R_e
 * to the damping block (R_e's coordinates are the element's, so the slots exist) and, with
 * the dissipated power, d(V cw W)/dx' = cw (W B_e + V R_e) to its row. */
static void ref_jac(const mech_sys *s, const double *y, const jn_bits *bits, double *val) {
  const jn_mech *m = s->m;
  int n = s->n;
  for (int i = 0; i < m->nref; i++) {
    int e = m->ref_el[i], r = m->xfirst[e];
    const jn_elaw *l = jn_kernel_law(m, e, bits);
    if (l->cw == 0.0) continue;
    for (int a = m->row[e]; a < m->row[e + 1]; a++)
      for (int k = m->xptr[r]; k < m->xptr[r + 1]; k++) {
        int slot = find_slot(s, n + m->col[a], n + m->xcol[k]);
        if (slot >= 0) val[slot] -= l->cw * m->val[a] * m->xval[k] / m->mass[m->col[a]];
      }
    if (!s->diss) continue;
    double W = jn_kernel_ref_dot(m, e, y + n), V = jn_kernel_row_dot(m, e, y + n);
    for (int a = m->row[e]; a < m->row[e + 1]; a++)
      val[s->diss_slot[m->col[a]]] += l->cw * W * m->val[a];
    for (int k = m->xptr[r]; k < m->xptr[r + 1]; k++)
      val[s->diss_slot[m->xcol[k]]] += l->cw * V * m->xval[k];
  }
}

/* Sliding dampers: the accelerations are a0 - M^-1 Bs^T D^-1 R a0 (models/slide.c), so their
 * Jacobian is P J0 (models/constraint.c) on the acceleration rows of the sliding elements'
 * coordinates, within the pattern (entries it would add outside B^T B's pattern, the coupling
 * of a corner to the others through the body, are left out: the Newton matrix is then
 * approximate, the flow exact). */
static int slide_jac(const mech_sys *s, const jn_bits *bits, double *val) {
  const jn_mech *m = s->m;
  int mask = jn_slide_mask(m, bits), n = s->n, ns = s->ns, nt = 0;
  if (!mask) return 0;
  jn_cons c[JN_SLIDE_MAX] = {{0, 0}};
  double A[JN_SLIDE_MAX * JN_SLIDE_MAX];
  int k = jn_slide_cons(m, mask, c, NULL);
  int *tpos = jn_alloc(m->ctx, (size_t)n * sizeof *tpos);
  if (!tpos) return 1;
  for (int i = 0; i < n; i++)
    tpos[i] = -1;
  for (int a = 0; a < k; a++)
    for (int p = m->row[c[a].e]; p < m->row[c[a].e + 1]; p++)
      if (tpos[m->col[p]] < 0) tpos[m->col[p]] = nt++;
  double *R = jn_calloc(m->ctx, (size_t)(nt + k) * (size_t)ns, sizeof *R);
  if (!R) {
    jn_dealloc(m->ctx, tpos);
    return 1;
  }
  for (int pass = 0; pass < 2; pass++) { /* gather the rows, project, scatter them back */
    if (pass) jn_cons_project_rows(m, c, k, tpos, ns, R, R + (size_t)nt * ns, A);
    for (int col = 0; col < ns; col++)
      for (int q = s->colptr[col]; q < s->colptr[col + 1]; q++) {
        int row = s->rowind[q] - n;
        if (row < 0 || row >= n || tpos[row] < 0) continue;
        if (pass)
          val[q] = R[(size_t)tpos[row] * ns + col];
        else
          R[(size_t)tpos[row] * ns + col] = val[q];
      }
  }
  jn_dealloc(m->ctx, R);
  jn_dealloc(m->ctx, tpos);
  return 0;
}

static int mech_jac_bits(double t, const double *y, double *val, const jn_bits *bits, void *ud) {
  const mech_sys *s = ud;
  const jn_mech *m = s->m;
  int n = s->n;
  memset(val, 0, (size_t)s->nnz * sizeof *val);
  for (int i = 0; i < n; i++)
    val[s->ident[i]] = 1.0;
  for (int e = 0; e < m->ne; e++) {
    if (jn_kernel_lifted(m, e, bits)) continue; /* a constant force: no derivatives */
    double U, V;
    element_uv_at(m, e, t, y, &U, &V); /* the road moves the tangents, not the pattern */
    const jn_elaw *l = jn_kernel_law(m, e, bits);
    double dU = jn_elaw_dU(l, U), dV = jn_elaw_dV(l, V);
    for (int p = s->pair_off[e]; p < s->pair_off[e + 1]; p++) {
      val[s->pair_x[p]] += s->pair_w[p] * dU;
      val[s->pair_v[p]] += s->pair_w[p] * dV;
    }
    if (s->diss && m->law[e].damper != JN_DAMPER_NONE) {
      /* d(V d(V))/dV = d(V) + V d'(V) */
      double g = jn_elaw_damper(l, V) + V * dV;
      for (int k = m->row[e]; k < m->row[e + 1]; k++)
        val[s->diss_slot[m->col[k]]] += g * m->val[k];
    }
  }
  if (m->nref) ref_jac(s, y, bits, val);
  return m->nslide && !s->slide_ext ? slide_jac(s, bits, val) : 0;
}

static int mech_jac(double t, const double *y, double *val, int branch, void *ud) {
  jn_bits w = (jn_bits)(unsigned)branch;
  return mech_jac_bits(t, y, val, &w, ud);
}

static int slide_guards(const mech_sys *s, double t, const double *y, const jn_bits *bits,
                        double *g);

/* jn_kernel_row_dot's sum over NT terms (0: nt at run time), unrolled at compile time. */
static inline __attribute__((always_inline)) double row_dot_n(int NT, const int *restrict col,
                                                              const double *restrict val, int nt,
                                                              const double *restrict v) {
  double u = 0.0;
  for (int k = 0; k < (NT ? NT : nt); k++)
    u += val[k] * v[col[k]];
  return u;
}

/* V_e of a damper's element, jn_kernel_row_dot's numbers with the common row lengths (a
 * corner's 4, a link's 2, a grounded element's 1) unrolled: guards are evaluated at every
 * step and at every iteration of an event's location. */
static inline double damper_v(const jn_mech *m, int e, const double *v) {
  int k0 = m->row[e], nt = m->row[e + 1] - k0;
  const int *col = m->col + k0;
  const double *val = m->val + k0;
  switch (nt) {
  case 1: return row_dot_n(1, col, val, nt, v);
  case 2: return row_dot_n(2, col, val, nt, v);
  case 4: return row_dot_n(4, col, val, nt, v);
  default: return row_dot_n(0, col, val, nt, v);
  }
}

/* A damper's guard is V_e; a contact's is the tension it would have to carry, spring(U_e) -
 * preload (minus its load), a function of the position only, evaluated with the contact
 * spring in both branches so that it is smooth. For both, bit j is set exactly where g_j >= 0.
 * Only the sliding dampers' guards depend on the branch (bits: NULL where there are none). */
static int mech_guards_bits(double t, const double *y, double *g, const jn_bits *bits, void *ud) {
  const mech_sys *s = ud;
  const jn_mech *m = s->m;
  const double *v = y + m->n;
  int road = on_road(m);
  for (int j = 0; j < m->ng; j++) {
    int e = s->dguard_row[j];
    if (e < 0 || (road && m->rcoef[e] != 0)) { /* not V_e alone, or V_e from the road */
      g[j] = jn_mech_guard_value(m, j, t, y);
      continue;
    }
    g[j] = damper_v(m, e, v); /* a damper's guard, V_e, inline */
  }
  return m->nslide ? slide_guards(s, t, y, bits, g) : 0;
}

static int mech_guards(double t, const double *y, double *g, int branch, void *ud) {
  jn_bits w = (jn_bits)(unsigned)branch;
  return mech_guards_bits(t, y, g, &w, ud);
}

/* ---- sliding on-off dampers: guards, directions and the transition rule ---------------- */

/* The flow of the branch `bits` at (t, y) with the sliding forces in lam, into a scratch
 * block of 2n + 1 values (*a, from jn_alloc: the caller frees it). */
static int flow_lam(const mech_sys *s, double t, const double *y, const jn_bits *bits, double *lam,
                    double **a) {
  if (!(*a = jn_alloc(s->m->ctx, ((size_t)s->ns + 1) * sizeof **a))) return -1;
  return flow_bits_lam(s, t, y, *a, bits, lam);
}

/* While damper i slides, its W guard is held on its side (W stays 0 along the sliding flow:
 * no crossing may be seen in the rounding) and its sliding guard is the margin of lambda; off
 * the surface the sliding guard is a constant 1 that never falls. */
static int slide_guards(const mech_sys *s, double t, const double *y, const jn_bits *bits,
                        double *g) {
  const jn_mech *m = s->m;
  int mask = jn_slide_mask(m, bits);
  for (int i = 0; i < m->nslide; i++) {
    const jn_slide_el *d = &m->slide[i];
    g[d->gs] = 1.0;
    if (mask >> i & 1) g[d->gw] = JN_BITS_GET(bits, d->gw) ? 1.0 : -1.0;
  }
  if (!mask || s->slide_ext) return 0; /* external: the caller writes the margins */
  double lam[JN_SLIDE_MAX], *a = NULL;
  int rc = flow_lam(s, t, y, bits, lam, &a);
  for (int i = 0; rc == 0 && i < m->nslide; i++)
    if (mask >> i & 1)
      g[m->slide[i].gs] =
          jn_slide_margin(m, i, lam[i], jn_mech_rate_at(m, m->slide[i].e, t, y + s->n));
  jn_dealloc(m->ctx, a);
  return rc;
}

/* The transition rule of the sliding dampers (models/slide.c) on this system's own flow. */
static int slide_flow_cb(const void *ud, double t, const double *y, const jn_bits *bits,
                         double *acc, double *lam) {
  const mech_sys *s = ud;
  double *a = NULL;
  int rc = flow_lam(s, t, y, bits, lam, &a);
  if (rc == 0 && acc) memcpy(acc, a + s->n, (size_t)s->n * sizeof *acc);
  jn_dealloc(s->m->ctx, a);
  return rc;
}

static int mech_transition_bits(double t, const double *y, const int *fired, const jn_bits *from,
                                jn_bits *to, void *ud) {
  const mech_sys *s = ud;
  return jn_slide_transition(s->m, t, y, fired, from, to, slide_flow_cb, s);
}

/* The sign rule's directions, and the sliding guards only ever fall. */
static int mech_guard_dirs_bits(const jn_bits *bits, int *dir, void *ud) {
  const jn_mech *m = ((const mech_sys *)ud)->m;
  for (int j = 0; j < m->ng; j++)
    dir[j] = JN_BITS_GET(bits, j) ? JN_DIR_FALLING : JN_DIR_RISING;
  for (int i = 0; i < m->nslide; i++)
    dir[m->slide[i].gs] = JN_DIR_FALLING;
  return 0;
}

/* Their int forms: the same on a one-word branch. */
static int mech_transition(double t, const double *y, const int *fired, int branch, int *next,
                           void *ud) {
  jn_bits from = (jn_bits)(unsigned)branch, to = from;
  int rc = mech_transition_bits(t, y, fired, &from, &to, ud);
  *next = (int)to;
  return rc;
}
static int mech_guard_dirs(int branch, int *dir, void *ud) {
  jn_bits w = (jn_bits)(unsigned)branch;
  return mech_guard_dirs_bits(&w, dir, ud);
}

static int mech_initial(double t, const double *y, int *branch, void *ud) {
  jn_bits w = 0;
  if (jn_mech_initial_bits_at(((const mech_sys *)ud)->m, t, y, &w) != JN_OK)
    return 1; /* out of memory */
  *branch = (int)w;
  return 0;
}

/* The energy watch reads it at every output point: through the specialised runs, the same
 * numbers as jn_mech_energy. */
static double mech_energy_of(const double *y, void *ud) {
  return jn_mech_fast_energy(((const mech_sys *)ud)->fast, y);
}

static int mech_initial_bits(double t, const double *y, jn_bits *bits, void *ud) {
  return jn_mech_initial_bits_at(((const mech_sys *)ud)->m, t, y, bits) != JN_OK;
}

static int find_slot(const mech_sys *s, int row, int col) {
  return jn_csc_slot(s->colptr, s->rowind, row, col);
}

/* Shortest period estimate (Gershgorin bounds on M^{-1}K and M^{-1}C at rest), for the
 * chattering window only. */
static int min_period(const jn_mech *m, double *out) {
  double kmax = 0.0, cmax = 0.0;
  double *ks = jn_calloc(m->ctx, (size_t)(2 * m->n), sizeof *ks);
  if (!ks) return JN_ERR_NOMEM;
  double *cs = ks + m->n;
  for (int e = 0; e < m->ne; e++) {
    double sum = 0.0;
    for (int k = m->row[e]; k < m->row[e + 1]; k++)
      sum += fabs(m->val[k]);
    /* the stiffest and most damped state of the element's guards (a lifted one has neither) */
    const jn_elaw *l = m->eff + m->eoff[e];
    double c = l[0].c1, kl = fabs(l[0].k[1]);
    for (int st = 1; st < 1 << m->gcount[e]; st++) {
      if (m->cbit[e] >= 0 && ((st >> m->cbit[e]) & 1)) continue;
      c = fmax(c, l[st].c1);
      kl = fmax(kl, fabs(l[st].k[1]));
    }
    for (int k = m->row[e]; k < m->row[e + 1]; k++) {
      ks[m->col[k]] += fabs(m->val[k]) * sum * kl;
      cs[m->col[k]] += fabs(m->val[k]) * sum * fabs(c);
    }
  }
  for (int i = 0; i < m->n; i++) {
    kmax = fmax(kmax, ks[i] / m->mass[i]);
    cmax = fmax(cmax, cs[i] / m->mass[i]);
  }
  jn_dealloc(m->ctx, ks);
  double p = 1.0;
  if (kmax > 0) p = fmin(p, 2 * JN_PI / sqrt(kmax));
  if (cmax > 0) p = fmin(p, 2 * JN_PI / cmax);
  *out = p;
  return JN_OK;
}

/* The CSC pattern: column c < n holds its diagonal and rows n + P(:, c); column n + c holds
 * row c (identity), rows n + P(:, c) and, with dissipation, row 2n; P is the pattern of
 * B^T B plus the diagonal. */
static int build_pattern(jn_ctx *ctx, mech_sys *s) {
  const jn_mech *m = s->m;
  int n = s->n, ns = s->ns, status = JN_ERR_NOMEM;
  int *cnt = NULL, *mark = NULL, *adj_off = NULL, *adj = NULL, *prow = NULL, *poff = NULL;
  int *touch = NULL;
  long npairs = 0, nadj = 0;
  for (int e = 0; e < m->ne; e++) {
    long nt = m->row[e + 1] - m->row[e];
    npairs += nt * nt;
    nadj += nt;
  }
  adj_off = jn_calloc(ctx, (size_t)n + 1, sizeof *adj_off);
  adj = jn_calloc(ctx, (size_t)nadj + 1, sizeof *adj);
  mark = jn_calloc(ctx, (size_t)n, sizeof *mark);
  cnt = jn_calloc(ctx, (size_t)n + 1, sizeof *cnt);
  touch = jn_calloc(ctx, (size_t)n, sizeof *touch);
  if (!adj_off || !adj || !mark || !cnt || !touch) goto cleanup;
  /* elements touching each coordinate (the columns of B) */
  for (int e = 0; e < m->ne; e++)
    for (int k = m->row[e]; k < m->row[e + 1]; k++)
      adj_off[m->col[k] + 1]++;
  for (int i = 0; i < n; i++)
    adj_off[i + 1] += adj_off[i];
  memcpy(cnt, adj_off, (size_t)n * sizeof *cnt);
  for (int e = 0; e < m->ne; e++)
    for (int k = m->row[e]; k < m->row[e + 1]; k++) {
      adj[cnt[m->col[k]]++] = e;
      if (m->law[e].damper != JN_DAMPER_NONE) touch[m->col[k]] = 1;
    }
  /* P column by column, with a marker array: O(nnz) */
  poff = jn_calloc(ctx, (size_t)n + 1, sizeof *poff);
  prow = jn_calloc(ctx, (size_t)(npairs + n), sizeof *prow);
  if (!poff || !prow) goto cleanup;
  for (int i = 0; i < n; i++)
    mark[i] = -1;
  for (int c = 0; c < n; c++) {
    int len = 0, *col = prow + poff[c];
    col[len++] = c;
    mark[c] = c;
    for (int a = adj_off[c]; a < adj_off[c + 1]; a++) {
      int el = adj[a];
      for (int k = m->row[el]; k < m->row[el + 1]; k++)
        if (mark[m->col[k]] != c) {
          mark[m->col[k]] = c;
          col[len++] = m->col[k];
        }
    }
    qsort(col, (size_t)len, sizeof *col, jn_csc_cmp_int);
    poff[c + 1] = poff[c] + len;
  }
  int pnnz = poff[n];
  s->nnz = n /* diag of x columns */ + pnnz /* dv/dx */ + n /* identity */ + pnnz /* dv/dv */;
  if (s->diss) {
    for (int i = 0; i < n; i++)
      s->nnz += touch[i];
    s->nnz += 1;
  }
  s->colptr = jn_calloc(ctx, (size_t)ns + 1, sizeof *s->colptr);
  s->rowind = jn_calloc(ctx, (size_t)s->nnz, sizeof *s->rowind);
  s->ident = jn_calloc(ctx, (size_t)n, sizeof *s->ident);
  s->diss_slot = jn_calloc(ctx, (size_t)n, sizeof *s->diss_slot);
  if (!s->colptr || !s->rowind || !s->ident || !s->diss_slot) goto cleanup;
  int k = 0;
  for (int c = 0; c < n; c++) {
    s->colptr[c] = k;
    s->rowind[k++] = c;
    for (int p = poff[c]; p < poff[c + 1]; p++)
      s->rowind[k++] = n + prow[p];
  }
  for (int c = 0; c < n; c++) {
    s->colptr[n + c] = k;
    s->ident[c] = k;
    s->rowind[k++] = c;
    for (int p = poff[c]; p < poff[c + 1]; p++)
      s->rowind[k++] = n + prow[p];
    s->diss_slot[c] = -1;
    if (s->diss && touch[c]) {
      s->diss_slot[c] = k;
      s->rowind[k++] = 2 * n;
    }
  }
  if (s->diss) {
    s->colptr[2 * n] = k;
    s->rowind[k++] = 2 * n;
  }
  s->colptr[ns] = k;
  /* slots of each element's term pairs */
  s->pair_off = jn_calloc(ctx, (size_t)m->ne + 1, sizeof *s->pair_off);
  s->pair_x = jn_calloc(ctx, (size_t)npairs + 1, sizeof *s->pair_x);
  s->pair_v = jn_calloc(ctx, (size_t)npairs + 1, sizeof *s->pair_v);
  s->pair_w = jn_calloc(ctx, (size_t)npairs + 1, sizeof *s->pair_w);
  if (!s->pair_off || !s->pair_x || !s->pair_v || !s->pair_w) goto cleanup;
  int p = 0;
  for (int e = 0; e < m->ne; e++) {
    s->pair_off[e] = p;
    for (int a = m->row[e]; a < m->row[e + 1]; a++)
      for (int b = m->row[e]; b < m->row[e + 1]; b++, p++) {
        int r = m->col[a], c = m->col[b];
        s->pair_x[p] = find_slot(s, n + r, c);
        s->pair_v[p] = find_slot(s, n + r, n + c);
        s->pair_w[p] = -m->val[a] * m->val[b] / m->mass[r];
      }
  }
  s->pair_off[m->ne] = p;
  status = JN_OK;

cleanup:
  if (status == JN_ERR_NOMEM)
    jn_fail(ctx, JN_ERR_NOMEM, "out of memory building the Jacobian pattern");
  jn_dealloc(ctx, cnt);
  jn_dealloc(ctx, mark);
  jn_dealloc(ctx, adj_off);
  jn_dealloc(ctx, adj);
  jn_dealloc(ctx, prow);
  jn_dealloc(ctx, poff);
  jn_dealloc(ctx, touch);
  return status;
}

/* The road's stop times for the system (jn_system_desc.stop_times), so that every run of a
 * model on a road stops at them, whether or not its caller passes jn_mech_stop_times. */
static long mech_stop_times(double t0, double t1, double *times, long cap, void *ud) {
  const mech_sys *s = ud;
  double *buf = NULL;
  long n = 0;
  if (jn_mech_stop_times(s->m, t0, t1, &buf, &n) != JN_OK) return -1;
  for (long i = 0; i < n && i < cap; i++)
    times[i] = buf[i];
  jn_dealloc(s->m->ctx, buf);
  return n;
}

/* Stops and dry friction wrap the smooth automaton (models/hybrid.c), which then solves for
 * the sliding dampers' forces together with its held elements'. */
int jn_mech_system(jn_ctx *ctx, const jn_mech *m, unsigned flags, jn_system **out) {
  if (jn_mech_n_hybrid(m) > 0) return jn_hybrid_system(ctx, m, flags, out);
  return jn_mech_system_smooth(ctx, m, flags, out);
}

int jn_mech_system_smooth(jn_ctx *ctx, const jn_mech *m, unsigned flags, jn_system **out) {
  int status = JN_ERR_NOMEM;
  *out = NULL;
  for (int i = 0; i < m->n; i++)
    if (!m->names[i]) return jn_fail(ctx, JN_ERR_INPUT, "coordinate %d has no name", i);
  mech_sys *s = jn_calloc(ctx, 1, sizeof *s);
  if (!s) return JN_ERR_NOMEM;
  s->m = m;
  s->n = m->n;
  s->diss = (flags & JN_MECH_DISSIPATION) != 0;
  s->slide_ext = (flags & JN_MECH_SLIDE_EXTERNAL) != 0;
  s->ns = 2 * m->n + s->diss;
  s->names = jn_calloc(ctx, (size_t)s->ns, sizeof *s->names);
  if (!s->names) goto cleanup;
  for (int i = 0; i < m->n; i++) {
    size_t len = strlen(m->names[i]);
    s->names[i] = jn_strdup(ctx, m->names[i]);
    s->names[m->n + i] = jn_alloc(ctx, len + 5);
    if (!s->names[i] || !s->names[m->n + i]) goto cleanup;
    memcpy(s->names[m->n + i], m->names[i], len);
    memcpy(s->names[m->n + i] + len, "_dot", 5);
  }
  if (s->diss && !(s->names[2 * m->n] = jn_strdup(ctx, "dissipated"))) goto cleanup;
  double period;
  if ((status = build_pattern(ctx, s)) != JN_OK || (status = min_period(m, &period)) != JN_OK)
    goto cleanup;
  if ((status = jn_mech_fast_create(m, &s->fast)) != JN_OK) goto cleanup;
  status = JN_ERR_NOMEM;
  if (m->ng && !(s->dguard_row = jn_calloc(ctx, (size_t)m->ng, sizeof *s->dguard_row)))
    goto cleanup;
  for (int j = 0; j < m->ng; j++) {
    const jn_guard *gs = &m->gspec[j];
    int plain = gs->on == JN_GUARD_ON_V && gs->row == 0 && gs->sign == 1.0 && gs->c == 0.0;
    s->dguard_row[j] = plain ? m->guard_el[j] : -1;
  }
  status = JN_OK;

  /* A guard is named after its element; an element's guards after its first are
   * "<element>_<suffix>" (the contact of an element with a piecewise damper
   * "<element>_contact"), so that names stay unique. */
  const char **gnames = NULL;
  char **owned = NULL;
  if (m->ng > 0 && (!(gnames = jn_calloc(ctx, (size_t)m->ng, sizeof *gnames)) ||
                    !(owned = jn_calloc(ctx, (size_t)m->ng, sizeof *owned)))) {
    jn_dealloc(ctx, (void *)gnames);
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  for (int j = 0; j < m->ng; j++) {
    int el = m->guard_el[j];
    const char *ename = m->ename[el];
    gnames[j] = ename;
    if (j > m->gfirst[el]) {
      const char *suffix = m->gspec[j].suffix;
      size_t len = strlen(ename), ls = strlen(suffix);
      if (!(owned[j] = jn_alloc(ctx, len + ls + 2))) {
        status = JN_ERR_NOMEM;
        break;
      }
      memcpy(owned[j], ename, len);
      owned[j][len] = '_';
      memcpy(owned[j] + len + 1, suffix, ls + 1);
      gnames[j] = owned[j];
    }
  }
  jn_system_desc d = {0};
  d.n = s->ns;
  d.names = (const char *const *)s->names;
  d.stop_times = m->nroad > 0 ? mech_stop_times : NULL; /* the road's, whoever runs it */
  /* beyond 30 guards the branch is a bit vector (wide); the rule is the same sign rule */
  int wide = m->ng > JN_BRANCH_MAX_BITS;
  d.n_branches = wide ? 0 : 1 << m->ng;
  d.n_guards = m->ng;
  d.guard_names = gnames;
  d.nnz = s->nnz;
  d.colptr = s->colptr;
  d.rowind = s->rowind;
  d.min_period = period;
  /* bit j is set exactly where guard j is >= 0: what happens at a guard is switching/'s sign
   * rule (with the bit set, rebound or lifted, only a falling crossing can come next, with it
   * clear only a rising one, so a guard that sits at zero after a restart cannot fire twice) */
  d.sign_branches = 1;
  d.flow = mech_flow;
  d.jac = mech_jac;
  d.guards = m->ng ? mech_guards : NULL;
  d.initial_branch = m->ng ? mech_initial : NULL;
  /* springs and lifted contacts store energy, dampers with c >= 0 only take it out, and
   * nothing but a road or a harmonic force drives the mechanical form: passive without them */
  d.energy = mech_energy_of;
  d.passive = !driven(m);
  for (int e = 0; e < m->ne; e++)
    for (int r = 0; r < 2; r++)
      if (m->law[e].c1[r] < 0 || m->law[e].c3[r] < 0) d.passive = 0;
  if (wide) {
    d.wide = 1;
    d.flow = NULL, d.jac = NULL;
    d.initial_branch = NULL;
    d.flow_bits = mech_flow_bits;
    d.jac_bits = mech_jac_bits;
    d.initial_bits = mech_initial_bits;
  }
  /* on-off semi-active dampers slide on their switching surfaces: the sign rule plus the
   * sliding guards, which are no signs (models/slide.c), in either form of the branch */
  if (m->nslide) {
    d.sign_branches = 0;
    d.transition = wide ? NULL : mech_transition;
    d.guard_dirs = wide ? NULL : mech_guard_dirs;
    d.transition_bits = wide ? mech_transition_bits : NULL;
    d.guard_dirs_bits = wide ? mech_guard_dirs_bits : NULL;
    if (wide) d.guards = NULL, d.guards_bits = mech_guards_bits;
  }
  d.user_data = s;
  d.free_user_data = mech_sys_free;
  if (status == JN_ERR_NOMEM) /* a guard name could not be made */
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory naming the guards");
  else
    status = jn_system_create(ctx, &d, out);
  for (int j = 0; owned && j < m->ng; j++)
    jn_dealloc(ctx, owned[j]);
  jn_dealloc(ctx, owned);
  jn_dealloc(ctx, (void *)gnames);

cleanup:
  if (status != JN_OK) mech_sys_free(s);
  return status;
}
