/* The switching logic of the automaton: which guard crossings count in the current branch,
 * how the transition rule and the reset map are applied when several guards fire at one
 * instant (one event, one restart), the band of guard values below what the tolerances
 * resolve (a crossing inside it is no switch), and the watch that tells chattering and Zeno
 * accumulation from a fast but resolved sequence of switches. None of it depends on the
 * integrator. */
#include "switching/switching.h"

#include <math.h>
#include <string.h>

int jn_switching_directions(jn_ctx *ctx, const jn_system *sys, int branch, int *dir) {
  const jn_system_desc *d = jn_system_get_desc(sys);
  if (d->n_guards == 0) return JN_OK;
  memcpy(dir, d->guard_dir, (size_t)d->n_guards * sizeof *dir);
  if (d->guard_dirs && d->guard_dirs(branch, dir, d->user_data) != 0)
    return jn_fail(ctx, JN_ERR_CALLBACK, "guard-direction rule failed in branch %d", branch);
  return JN_OK;
}

int jn_switching_apply(jn_ctx *ctx, const jn_system *sys, double t, double *y, int branch,
                       const int *roots, int *next, int *fired_guard, int *fired_dir,
                       int *n_fired) {
  const jn_system_desc *d = jn_system_get_desc(sys);
  *n_fired = 0;
  *next = branch;
  for (int j = 0; j < d->n_guards; j++) {
    if (roots[j] == 0) continue;
    fired_guard[*n_fired] = j;
    fired_dir[*n_fired] = roots[j] > 0 ? JN_DIR_RISING : JN_DIR_FALLING;
    (*n_fired)++;
  }
  if (*n_fired == 0) return JN_OK;
  if (d->transition(t, y, roots, branch, next, d->user_data) != 0)
    return jn_fail(ctx, JN_ERR_CALLBACK, "transition rule failed at t = %.9g", t);
  if (*next < 0 || *next >= d->n_branches)
    return jn_fail(ctx, JN_ERR_CALLBACK, "transition rule gave branch %d (of %d) at t = %.9g",
                   *next, d->n_branches, t);
  if (*next != branch && d->reset) {
    if (d->reset(t, y, branch, *next, d->user_data) != 0)
      return jn_fail(ctx, JN_ERR_CALLBACK, "reset map failed at t = %.9g", t);
    for (int i = 0; i < d->n; i++)
      if (!isfinite(y[i]))
        return jn_fail(ctx, JN_ERR_CALLBACK, "reset map made %s non-finite at t = %.9g",
                       d->names[i], t);
  }
  return JN_OK;
}

int jn_switching_band(jn_ctx *ctx, const jn_system *sys, double t, double *y, int branch,
                      double atol, double *tau, double *scratch) {
  const jn_system_desc *d = jn_system_get_desc(sys);
  int ng = d->n_guards;
  double *g0 = scratch, *g1 = scratch + ng;
  if (ng == 0) return JN_OK;
  if (d->guards(t, y, g0, branch, d->user_data) != 0)
    return jn_fail(ctx, JN_ERR_CALLBACK, "the model's guards failed at t = %.9g", t);
  for (int j = 0; j < ng; j++)
    tau[j] = 0.0;
  for (int i = 0; i < d->n; i++) {
    double yi = y[i];
    y[i] = yi + 1e-7 * fmax(1.0, fabs(yi));
    double h = y[i] - yi; /* the step actually taken, after rounding */
    int failed = d->guards(t, y, g1, branch, d->user_data);
    y[i] = yi;
    if (failed != 0)
      return jn_fail(ctx, JN_ERR_CALLBACK, "the model's guards failed at t = %.9g", t);
    for (int j = 0; j < ng; j++) {
      double slope = fabs(g1[j] - g0[j]) / h;
      if (isfinite(slope)) tau[j] += slope;
    }
  }
  for (int j = 0; j < ng; j++)
    tau[j] *= atol;
  return JN_OK;
}

void jn_switching_band_shift(int n_guards, const double *tau, const int *dir, const double *g,
                             double *shift) {
  for (int j = 0; j < n_guards; j++) {
    int side = dir[j] == JN_DIR_FALLING  ? 1
               : dir[j] == JN_DIR_RISING ? -1
                                         : (g[j] > 0) - (g[j] < 0);
    shift[j] = side * tau[j];
  }
}

int jn_zeno_init(jn_ctx *ctx, jn_zeno *z, int limit, double window) {
  z->limit = limit > 0 ? limit : 1;
  z->window = window;
  z->times = jn_calloc(ctx, (size_t)z->limit + 1, sizeof *z->times);
  z->steps = jn_calloc(ctx, (size_t)z->limit + 1, sizeof *z->steps);
  jn_zeno_reset(z);
  return z->times && z->steps ? JN_OK : JN_ERR_NOMEM;
}

void jn_zeno_reset(jn_zeno *z) {
  z->count = 0;
  z->head = 0;
  z->t_limit = 0.0;
}

void jn_zeno_free(jn_ctx *ctx, jn_zeno *z) {
  jn_dealloc(ctx, z->times);
  jn_dealloc(ctx, z->steps);
  z->times = NULL;
  z->steps = NULL;
}

jn_zeno_verdict jn_zeno_push(jn_zeno *z, double t, long steps) {
  int cap = z->limit + 1, n = z->limit;
  z->times[z->head] = t;
  z->steps[z->head] = steps;
  z->head = (z->head + 1) % cap;
  if (z->count < cap) z->count++;
  if (z->count < cap) return JN_ZENO_NONE;
  /* entry k (0 the oldest .. n the newest) sits at (head + k) % cap */
  const double *tk = z->times;
  int h = z->head;
  if (!(t - tk[h] < z->window)) return JN_ZENO_NONE;
  /* Whole cycles of alternating spacings (compression and rebound differ) cancel in an even
   * number of them, so the two halves compared hold m spacings each, m even. */
  int m = (n / 4) * 2;
  if (m >= 2) {
    double s_old = tk[(h + m) % cap] - tk[h], s_new = t - tk[(h + n - m) % cap];
    if (s_new < 0.5 * s_old) {
      /* the newer half starts n - m spacings after the older one; spacings shrinking by q
       * per event end after last * q / (1 - q) more seconds */
      double q = pow(s_new / s_old, 1.0 / (n - m)), last = t - tk[(h + n - 1) % cap];
      z->t_limit = t + last * q / (1.0 - q);
      return JN_ZENO_ACCUMULATING;
    }
  }
  long total = 0;
  for (int k = 1; k <= n; k++)
    total += z->steps[(h + k) % cap];
  return total <= 2L * n ? JN_ZENO_UNRESOLVED : JN_ZENO_NONE;
}
