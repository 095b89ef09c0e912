/* The switching logic of the automaton: which guard crossings count in the current branch,
 * how the transition rule and the reset map are applied when several guards fire at one
 * instant (one event, one restart), and the window that tells chattering from a fast but
 * legitimate sequence of switches. */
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

int jn_zeno_init(jn_ctx *ctx, jn_zeno *z, int limit, double window) {
  z->limit = limit > 0 ? limit : 1;
  z->window = window;
  z->times = jn_calloc(ctx, (size_t)z->limit + 1, sizeof *z->times);
  jn_zeno_reset(z);
  return z->times ? JN_OK : JN_ERR_NOMEM;
}

void jn_zeno_reset(jn_zeno *z) {
  z->count = 0;
  z->head = 0;
}

void jn_zeno_free(jn_ctx *ctx, jn_zeno *z) {
  jn_dealloc(ctx, z->times);
  z->times = NULL;
}

int jn_zeno_push(jn_zeno *z, double t) {
  int cap = z->limit + 1;
  z->times[z->head] = t;
  z->head = (z->head + 1) % cap;
  if (z->count < cap) z->count++;
  if (z->count < cap) return 0;
  double oldest = z->times[z->head]; /* the slot after the newest is the oldest */
  return t - oldest < z->window;
}
