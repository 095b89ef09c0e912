/* A run's own diagnostics of its answer: the warnings a run that came out may still deserve.
 * Tolerances looser than the range the results are documented for; a fixed step beyond the
 * stability limit of a branch's Jacobian (rk4-fixed, from the spectral radius at the start
 * state); energy that rises in a passive system (one whose elements only store or dissipate
 * it). They are kept in the simulator for jn_sim_warning, never printed. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "core/sim_internal.h"

/* The range the docs state results for (docs/theory.md, "When a run warns"): measured on the
 * piecewise-linear quarter car against its closed form, rtol 1e-3 keeps every switch (times to
 * 4e-4 s over 3 s), rtol 0.03 adds two, and atol 1e-2 loses one. */
#define RTOL_DOCUMENTED 1e-3
#define ATOL_DOCUMENTED 1e-6
/* RK4's stability region reaches 2 sqrt(2) along the imaginary axis, where the eigenvalues of
 * a lightly damped suspension lie (2.785 along the negative real axis). */
#define RK4_LIMIT 2.8284271247461903
/* A rise of the energy above this fraction of its start is more than the integration error
 * of a run inside the documented range. */
#define ENERGY_RISE 1e-3

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void
warn(jn_diag *g, const char *fmt, ...) {
  if (g->n >= JN_DIAG_MAX) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(g->text[g->n++], sizeof g->text[0], fmt, ap);
  va_end(ap);
}

/* The spectral radius of the CSC matrix (colptr, rowind, val), estimated by power iteration:
 * the mean growth per product over the second half of 200 products, so that the start
 * vector's share of the dominant eigenvector cancels and a complex pair (equal moduli, a
 * rotating iterate) averages out. v and w hold n values each. */
static double spectral_radius(int n, const int *colptr, const int *rowind, const double *val,
                              double *v, double *w) {
  unsigned seed = 12345u;
  double norm = 0.0, log_growth = 0.0;
  for (int i = 0; i < n; i++) {
    seed = seed * 1103515245u + 12345u;
    v[i] = 0.5 + (double)(seed >> 8) / (double)(1u << 24);
    norm += v[i] * v[i];
  }
  norm = sqrt(norm);
  for (int it = 0; it < 200; it++) {
    double wn = 0.0;
    memset(w, 0, (size_t)n * sizeof *w);
    for (int c = 0; c < n; c++)
      for (int k = colptr[c]; k < colptr[c + 1]; k++)
        w[rowind[k]] += val[k] * v[c];
    for (int i = 0; i < n; i++)
      wn += w[i] * w[i];
    wn = sqrt(wn);
    if (!(wn > 0) || !isfinite(wn)) return wn > 0 ? INFINITY : 0.0;
    if (it >= 100) log_growth += log(wn / norm);
    for (int i = 0; i < n; i++)
      v[i] = w[i] / wn;
    norm = 1.0;
  }
  return exp(log_growth / 100.0);
}

/* rk4-fixed: h rho(J_b) for every branch (the start branch only when there are more than 64,
 * or wide ones), at the start state; the worst one is reported. */
static int check_fixed_step(jn_sim *s, double t0, const double *y0) {
  const jn_system_desc *d = &s->sys->d;
  int n = d->n, worst_b = -1, all = !s->wide && d->n_branches <= 64;
  double worst = 0.0, *v = s->rk, *w = s->rk + n, h = s->opts.h_fixed;
  char text[JN_SIM_BRANCH_TEXT] = "";
  for (int b = 0; b < (all ? d->n_branches : 1); b++) {
    /* every int branch in word 0 (the int adapter reads no other), or the start branch */
    jn_bits one = (jn_bits)(unsigned)b;
    const jn_bits *bits = all ? &one : s->bits;
    if (s->jac(t0, y0, s->jac_values, bits, s->flow_ud) != 0) {
      jn_bits_format(bits, d->n_guards, text, sizeof text);
      return jn_fail(s->ctx, JN_ERR_CALLBACK, "the model's Jacobian failed at t0 in branch %s",
                     text);
    }
    double rho = spectral_radius(n, d->colptr, d->rowind, s->jac_values, v, w);
    if (rho > worst) worst = rho, worst_b = b;
  }
  if (h * worst > RK4_LIMIT) {
    jn_bits one = (jn_bits)(unsigned)worst_b;
    jn_bits_format(all ? &one : s->bits, d->n_guards, text, sizeof text);
    warn(&s->diag,
         "rk4-fixed: the step %g s is beyond RK4's stability limit: h times the spectral "
         "radius of the Jacobian (%.4g 1/s in branch %s at the start) is %.3g > 2.83, so the "
         "numerical solution grows without bound; take --h-fixed below %.3g s",
         h, worst, text, h * worst, RK4_LIMIT / worst);
  }
  return JN_OK;
}

int jn_diag_start(jn_sim *s, double t0, const double *y0) {
  const jn_system_desc *d = &s->sys->d;
  const jn_sim_opts *o = &s->opts;
  jn_diag *g = &s->diag;
  memset(g, 0, sizeof *g);
  if (o->no_warnings) return JN_OK; /* nothing watched: jn_diag_observe returns at once */
  if (o->integrator != JN_INT_RK4_FIXED && (o->rtol > RTOL_DOCUMENTED || o->atol > ATOL_DOCUMENTED))
    warn(g,
         "the tolerances (rtol %g, atol %g) are looser than the range results are documented "
         "for (rtol <= %g, atol <= %g): switches may be missed or spurious and the states far "
         "off",
         o->rtol, o->atol, RTOL_DOCUMENTED, ATOL_DOCUMENTED);
  if (o->integrator == JN_INT_RK4_FIXED) {
    int status = check_fixed_step(s, t0, y0);
    if (status != JN_OK) return status;
  }
  if (d->energy && d->passive) {
    g->energy_on = 1;
    g->e0 = g->e_max = d->energy(y0, d->user_data);
    g->t_max = t0;
  }
  return JN_OK;
}

void jn_diag_observe(jn_sim *s, double t, const double *y) {
  jn_diag *g = &s->diag;
  if (!g->energy_on) return;
  double e = s->sys->d.energy(y, s->sys->d.user_data);
  if (!isfinite(e)) e = INFINITY;
  if (e > g->e_max) g->e_max = e, g->t_max = t;
}

void jn_diag_finish(jn_sim *s) {
  jn_diag *g = &s->diag;
  if (!g->energy_on || !isfinite(g->e0)) return;
  if (g->e_max > g->e0 + ENERGY_RISE * fabs(g->e0))
    warn(g,
         "the energy rose from %.6g to %.6g J (%.3g times its start) by t = %.9g in a model "
         "whose elements only store or dissipate it: the integration is wrong (a step beyond "
         "the stability limit, or tolerances too loose)",
         g->e0, g->e_max, g->e0 != 0 ? g->e_max / g->e0 : INFINITY, g->t_max);
}

int jn_sim_n_warnings(const jn_sim *s) { return s->diag.n; }

const char *jn_sim_warning(const jn_sim *s, int i) {
  return i >= 0 && i < s->diag.n ? s->diag.text[i] : NULL;
}
