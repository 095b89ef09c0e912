/* The switching logic of the automaton: which guard crossings count in the current branch,
 * how the transition rule and the reset map are applied when several guards fire at one
 * instant (one event, one restart), the band of guard values below what the tolerances
 * resolve (a crossing inside it is no switch), and the watch that tells chattering and Zeno
 * accumulation from a fast but resolved sequence of switches. None of it depends on the
 * integrator. */
#include "switching/switching.h"

#include <math.h>
#include <string.h>

void jn_switching_sign_dirs(int n_guards, const jn_bits *bits, int *dir) {
  for (int j = 0; j < n_guards; j++)
    dir[j] = JN_BITS_GET(bits, j) ? JN_DIR_FALLING : JN_DIR_RISING;
}

void jn_switching_sign_flip(int n_guards, const int *roots, jn_bits *bits, int *fired_guard,
                            int *fired_dir, int *n_fired) {
  *n_fired = 0;
  for (int j = 0; j < n_guards; j++) {
    if (roots[j] == 0) continue;
    jn_bits mask = (jn_bits)1 << (j & 63);
    if (roots[j] > 0)
      bits[j >> 6] |= mask;
    else
      bits[j >> 6] &= ~mask;
    fired_guard[*n_fired] = j;
    fired_dir[(*n_fired)++] = roots[j] > 0 ? JN_DIR_RISING : JN_DIR_FALLING;
  }
}

/* A system that leaves what happens at a guard to the sign rule. */
static int sign_rule(const jn_system_desc *d) {
  return d->wide ? !d->transition_bits : d->sign_branches && !d->transition;
}

static size_t words(const jn_system_desc *d) {
  return (size_t)(d->n_guards > 0 ? JN_BITS_WORDS(d->n_guards) : 1);
}

int jn_switching_guards(const jn_system *sys, double t, const double *y, const jn_bits *bits,
                        double *g) {
  const jn_system_desc *d = jn_system_get_desc(sys);
  if (!d->wide) return d->guards(t, y, g, (int)bits[0], d->user_data);
  return d->guards_bits ? d->guards_bits(t, y, g, bits, d->user_data)
                        : d->guards(t, y, g, -1, d->user_data);
}

/* The branch as text for a message: the int, or the hexadecimal mask of a wide one. */
static const char *branch_text(const jn_system_desc *d, const jn_bits *bits, char *buf,
                               size_t len) {
  jn_bits_format(bits, d->n_guards > 0 ? d->n_guards : 1, buf, len);
  return buf;
}

int jn_switching_directions(jn_ctx *ctx, const jn_system *sys, const jn_bits *bits, int *dir) {
  const jn_system_desc *d = jn_system_get_desc(sys);
  if (d->n_guards == 0) return JN_OK;
  int own = d->wide ? d->guard_dirs_bits != NULL : d->guard_dirs != NULL;
  if (sign_rule(d) && !own) {
    jn_switching_sign_dirs(d->n_guards, bits, dir);
    return JN_OK;
  }
  memcpy(dir, d->guard_dir, (size_t)d->n_guards * sizeof *dir);
  if (!own) return JN_OK;
  int failed = d->wide ? d->guard_dirs_bits(bits, dir, d->user_data)
                       : d->guard_dirs((int)bits[0], dir, d->user_data);
  if (failed != 0) {
    char b[96];
    return jn_fail(ctx, JN_ERR_CALLBACK, "guard-direction rule failed in branch %s",
                   branch_text(d, bits, b, sizeof b));
  }
  return JN_OK;
}

/* The system's own transition rule from `from` into `to` (a copy of it on entry). */
static int transition(jn_ctx *ctx, const jn_system_desc *d, double t, const double *y,
                      const int *roots, const jn_bits *from, jn_bits *to) {
  int next = (int)from[0];
  int failed = d->wide ? d->transition_bits(t, y, roots, from, to, d->user_data)
                       : d->transition(t, y, roots, (int)from[0], &next, d->user_data);
  if (failed != 0) return jn_fail(ctx, JN_ERR_CALLBACK, "transition rule failed at t = %.9g", t);
  if (!d->wide) {
    if (next < 0 || next >= d->n_branches)
      return jn_fail(ctx, JN_ERR_CALLBACK, "transition rule gave branch %d (of %d) at t = %.9g",
                     next, d->n_branches, t);
    to[0] = (jn_bits)(unsigned)next;
    return JN_OK;
  }
  int spare = (int)(64 * words(d)) - d->n_guards; /* the last word's bits beyond the guards */
  if (spare > 0 && to[words(d) - 1] >> (64 - spare) != 0)
    return jn_fail(ctx, JN_ERR_CALLBACK,
                   "transition rule set a branch bit beyond the %d guards at t = %.9g", d->n_guards,
                   t);
  return JN_OK;
}

int jn_switching_apply(jn_ctx *ctx, const jn_system *sys, double t, double *y, const jn_bits *from,
                       const int *roots, jn_bits *to, int *changed, int *fired_guard,
                       int *fired_dir, int *n_fired) {
  const jn_system_desc *d = jn_system_get_desc(sys);
  size_t nw = words(d);
  int status;
  *n_fired = 0;
  *changed = 0;
  memcpy(to, from, nw * sizeof *to);
  if (sign_rule(d)) {
    jn_switching_sign_flip(d->n_guards, roots, to, fired_guard, fired_dir, n_fired);
    /* a wide sign automaton's directions let only flipping crossings through: each is one */
    *changed = d->wide ? *n_fired > 0 : to[0] != from[0];
    return JN_OK; /* a sign automaton has no reset map (jn_system_create) */
  }
  for (int j = 0; j < d->n_guards; j++) {
    if (roots[j] == 0) continue;
    fired_guard[*n_fired] = j;
    fired_dir[*n_fired] = roots[j] > 0 ? JN_DIR_RISING : JN_DIR_FALLING;
    (*n_fired)++;
  }
  if (*n_fired == 0) return JN_OK;
  if ((status = transition(ctx, d, t, y, roots, from, to)) != JN_OK) return status;
  *changed = memcmp(to, from, nw * sizeof *to) != 0;
  int has_reset = d->wide ? d->reset_bits != NULL : d->reset != NULL;
  if (!*changed || !has_reset) return JN_OK;
  int failed = d->wide ? d->reset_bits(t, y, from, to, d->user_data)
                       : d->reset(t, y, (int)from[0], (int)to[0], d->user_data);
  if (failed != 0) return jn_fail(ctx, JN_ERR_CALLBACK, "reset map failed at t = %.9g", t);
  for (int i = 0; i < d->n; i++)
    if (!isfinite(y[i]))
      return jn_fail(ctx, JN_ERR_CALLBACK, "reset map made %s non-finite at t = %.9g", d->names[i],
                     t);
  return JN_OK;
}

int jn_switching_band(jn_ctx *ctx, const jn_system *sys, double t, double *y, const jn_bits *bits,
                      double atol, double *tau, double *scratch) {
  const jn_system_desc *d = jn_system_get_desc(sys);
  int ng = d->n_guards;
  double *g0 = scratch, *g1 = scratch + ng;
  if (ng == 0) return JN_OK;
  if (jn_switching_guards(sys, t, y, bits, g0) != 0)
    return jn_fail(ctx, JN_ERR_CALLBACK, "the model's guards failed at t = %.9g", t);
  for (int j = 0; j < ng; j++)
    tau[j] = 0.0;
  for (int i = 0; i < d->n; i++) {
    double yi = y[i];
    y[i] = yi + 1e-7 * fmax(1.0, fabs(yi));
    double h = y[i] - yi; /* the step actually taken, after rounding */
    int failed = jn_switching_guards(sys, t, y, bits, g1);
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
