/* The excursion watch of the SUNDIALS integrators: CVODE and ARKODE find a root only where a
 * guard's sign differs at the two ends of a step, so a guard that leaves its side of zero
 * and comes back within one step (a long explicit step across a quick reversal) is not seen.
 * After every step that found no root, the guards' values and slopes at the step's ends (the
 * slope from the interpolant's derivative) feed the Hermite test of core/excursion.c; on the
 * rare step it flags, the guard is searched on the interpolant, and a crossing found becomes
 * the step's root: the run goes back to it and restarts there. The native DOP853 does the
 * same inside core/erk.c, where it can re-step to the crossing at full order. */
#include <math.h>
#include <string.h>

#include "core/excursion.h"
#include "core/sim_internal.h"

/* The guards on the last step's interpolant (into s->ytmp). */
static int guards_on_dense(double t, double *g, void *ud) {
  jn_sim *s = ud;
  s->stats.root_evals++;
  if (jn_integ_dky(s, t, s->ytmp) != JN_OK) return -1;
  return jn_sim_guards(s, t, N_VGetArrayPointer(s->ytmp), g) != JN_OK ? -1 : 0;
}

/* The guard values g at (t, y) and their slopes dg/dt there, from the interpolant's
 * derivative: a difference over h (negative: forward) along it, exact for guards affine in y
 * and t. */
static int values_and_slopes(jn_sim *s, double t, const double *y, double h, double *g,
                             double *slope) {
  const jn_system_desc *d = &s->sys->d;
  s->stats.root_evals += 2;
  if (jn_sim_guards(s, t, y, g) != JN_OK) return JN_ERR_CALLBACK;
  if (jn_integ_deriv(s, t, s->ytmp) != JN_OK)
    return jn_fail(s->ctx, JN_ERR_INTERNAL, "dense output failed at t = %.9g", t);
  const double *yd = N_VGetArrayPointer(s->ytmp);
  for (int i = 0; i < d->n; i++)
    s->xy[i] = y[i] - h * yd[i];
  if (jn_sim_guards(s, t - h, s->xy, slope) != JN_OK) return JN_ERR_CALLBACK;
  for (int j = 0; j < d->n_guards; j++)
    slope[j] = (g[j] - slope[j]) / h;
  return JN_OK;
}

int jn_sim_excursions(jn_sim *s, double t0, double *t, int *found) {
  const jn_system_desc *d = &s->sys->d;
  int ng = d->n_guards, status;
  double *g0 = s->xg, *g1 = g0 + ng, *s0 = g1 + ng, *s1 = s0 + ng, *gm = s1 + ng;
  double t1 = *t, h = t1 - t0;
  *found = 0;
  if (!(h > 0)) return JN_OK;
  if (!s->x_ready) {
    if (jn_integ_dky(s, t0, s->ytmp) != JN_OK)
      return jn_fail(s->ctx, JN_ERR_INTERNAL, "dense output failed at t = %.9g", t0);
    memcpy(s->xy0, N_VGetArrayPointer(s->ytmp), (size_t)d->n * sizeof *s->xy0);
    if ((status = values_and_slopes(s, t0, s->xy0, -h, g0, s0)) != JN_OK) return status;
  }
  if ((status = values_and_slopes(s, t1, N_VGetArrayPointer(s->y), h, g1, s1)) != JN_OK)
    return status;
  double t_first = t1;
  for (int j = 0; j < ng; j++) {
    s->roots[j] = 0;
    s->xlo[j] = s->xhi[j] = t1;
    if (!(g0[j] * g1[j] > 0) || !jn_excursion_suspect(g0[j], g1[j], h * s0[j], h * s1[j])) continue;
    double tx, gx, lo, glo, hi, ghi;
    int hit = jn_excursion_search(guards_on_dense, s, j, t0, t1, g0[j], g1[j], h * s0[j], h * s1[j],
                                  gm, &tx, &gx);
    if (hit < 0) return JN_ERR_CALLBACK;
    if (!hit) continue;
    int out_rising = g0[j]<0, back_rising = g1[j]> 0;
    if (s->dirs[j] != (out_rising ? JN_DIR_FALLING : JN_DIR_RISING))
      lo = t0, glo = g0[j], hi = tx, ghi = gx, s->roots[j] = out_rising ? 1 : -1;
    else if (s->dirs[j] != (back_rising ? JN_DIR_FALLING : JN_DIR_RISING))
      lo = tx, glo = gx, hi = t1, ghi = g1[j], s->roots[j] = back_rising ? 1 : -1;
    else
      continue;
    double ttol = 100 * DBL_EPSILON * (fabs(hi) + h);
    if (jn_excursion_locate(guards_on_dense, s, j, lo, glo, hi, ghi, ttol, gm, &s->xlo[j],
                            &s->xhi[j]) != 0)
      return JN_ERR_CALLBACK;
    if (s->xhi[j] < t_first) t_first = s->xhi[j];
  }
  if (t_first >= t1) { /* nothing: the end of this step is the start of the next */
    memcpy(g0, g1, (size_t)ng * sizeof *g0);
    memcpy(s0, s1, (size_t)ng * sizeof *s0);
    s->x_ready = 1;
    return JN_OK;
  }
  /* crossings within JN_SIMULTANEOUS of the first are one event, at the latest of them */
  double window = t_first + JN_SIMULTANEOUS * (fabs(t_first) + h), t_ev = t_first;
  for (int j = 0; j < ng; j++) {
    if (!s->roots[j]) continue;
    if (s->xlo[j] > window)
      s->roots[j] = 0;
    else if (s->xhi[j] > t_ev)
      t_ev = s->xhi[j];
  }
  if (jn_integ_dky(s, t_ev, s->y) != JN_OK)
    return jn_fail(s->ctx, JN_ERR_INTERNAL, "dense output failed at t = %.9g", t_ev);
  *t = t_ev;
  *found = 1;
  s->x_ready = 0;
  return JN_OK;
}
