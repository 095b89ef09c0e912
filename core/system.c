/* jn_system: validates a model author's automaton description and keeps a private copy of
 * everything in it except the parameter block, so that the caller's arrays may go away. */
#include "core/internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static int check_pattern(jn_ctx *ctx, const jn_system_desc *d) {
  if (d->nnz < d->n || !d->colptr || !d->rowind)
    return jn_fail(ctx, JN_ERR_INPUT, "system: the Jacobian pattern must hold the diagonal");
  if (d->colptr[0] != 0 || d->colptr[d->n] != d->nnz)
    return jn_fail(ctx, JN_ERR_INPUT, "system: colptr must run from 0 to nnz");
  for (int c = 0; c < d->n; c++) {
    int has_diag = 0;
    if (d->colptr[c + 1] < d->colptr[c])
      return jn_fail(ctx, JN_ERR_INPUT, "system: colptr decreases at column %d", c);
    for (int k = d->colptr[c]; k < d->colptr[c + 1]; k++) {
      int r = d->rowind[k];
      if (r < 0 || r >= d->n || (k > d->colptr[c] && r <= d->rowind[k - 1]))
        return jn_fail(ctx, JN_ERR_INPUT,
                       "system: row indices of column %d must be ascending and in range", c);
      if (r == c) has_diag = 1;
    }
    if (!has_diag)
      return jn_fail(ctx, JN_ERR_INPUT, "system: the pattern lacks diagonal entry %d", c);
  }
  return JN_OK;
}

static char **copy_names(jn_ctx *ctx, int n, const char *const *src, const char *prefix) {
  char **names = jn_calloc(ctx, (size_t)(n > 0 ? n : 1), sizeof *names);
  if (!names) return NULL;
  for (int i = 0; i < n; i++) {
    char buf[32];
    const char *s = src ? src[i] : NULL;
    if (!s) {
      snprintf(buf, sizeof buf, "%s%d", prefix, i);
      s = buf;
    }
    names[i] = jn_strdup(ctx, s);
    if (!names[i]) {
      for (int k = 0; k < i; k++)
        jn_dealloc(ctx, names[k]);
      jn_dealloc(ctx, names);
      return NULL;
    }
  }
  return names;
}

/* An int system seen over bits: its branch is word 0 (at most 30 guards, or the int slot of
 * its own transition rule), ud the system's description. */
static int int_flow(double t, const double *y, double *ydot, const jn_bits *bits, void *ud) {
  const jn_system_desc *d = ud;
  return d->flow(t, y, ydot, (int)bits[0], d->user_data);
}
static int int_jac(double t, const double *y, double *values, const jn_bits *bits, void *ud) {
  const jn_system_desc *d = ud;
  return d->jac(t, y, values, (int)bits[0], d->user_data);
}

static void free_names(jn_ctx *ctx, char **names, int n) {
  if (!names) return;
  for (int i = 0; i < n; i++)
    jn_dealloc(ctx, names[i]);
  jn_dealloc(ctx, names);
}

int jn_system_create(jn_ctx *ctx, const jn_system_desc *desc, jn_system **out) {
  int status = JN_OK;
  jn_system *sys = NULL;
  *out = NULL;
  if (desc && desc->wide) {
    /* the branch is a bit vector: the rules are the bit forms (the sign rule without one) */
    if (desc->n <= 0 || desc->n_guards <= 0 || (!desc->guards && !desc->guards_bits) ||
        !desc->flow_bits || !desc->jac_bits)
      return jn_fail(ctx, JN_ERR_INPUT,
                     "system: wide branches need n > 0, guards, flow_bits and jac_bits");
    if (desc->transition || desc->guard_dirs || desc->reset)
      return jn_fail(ctx, JN_ERR_INPUT,
                     "system: wide branches take the bit forms of the rules (transition_bits, "
                     "guard_dirs_bits, reset_bits), not the int ones");
    if (!desc->transition_bits && (!desc->sign_branches || desc->reset_bits))
      return jn_fail(ctx, JN_ERR_INPUT,
                     "system: wide branches without transition_bits follow the sign rule: they "
                     "need sign_branches and take no reset map");
  } else {
    if (!desc || desc->n <= 0 || !desc->flow || !desc->jac || desc->n_branches <= 0 ||
        desc->n_guards < 0)
      return jn_fail(ctx, JN_ERR_INPUT, "system: need n > 0, a flow, a Jacobian and branches");
    if (desc->n_guards > 0 && (!desc->guards || (!desc->transition && !desc->sign_branches)))
      return jn_fail(ctx, JN_ERR_INPUT,
                     "system: guards need a guard function and a transition (or sign_branches)");
    if (desc->n_guards > JN_BRANCH_MAX_BITS && !desc->transition)
      return jn_fail(ctx, JN_ERR_INPUT, "system: more than %d sign guards need wide branches",
                     JN_BRANCH_MAX_BITS);
    if (!desc->transition && desc->reset)
      return jn_fail(ctx, JN_ERR_INPUT, "system: the sign rule takes no reset map");
    if (desc->guards_bits || desc->guard_dirs_bits || desc->transition_bits || desc->reset_bits)
      return jn_fail(ctx, JN_ERR_INPUT, "system: the bit forms of the rules need wide = 1");
  }
  if (!(desc->min_period > 0) || !isfinite(desc->min_period))
    return jn_fail(ctx, JN_ERR_INPUT, "system: min_period must be positive and finite");
  if ((status = check_pattern(ctx, desc)) != JN_OK) return status;

  sys = jn_calloc(ctx, 1, sizeof *sys);
  if (!sys) return JN_ERR_NOMEM;
  sys->ctx = ctx;
  sys->d = *desc;
  sys->names = copy_names(ctx, desc->n, desc->names, "y");
  sys->guard_names = copy_names(ctx, desc->n_guards, desc->guard_names, "g");
  sys->colptr = jn_calloc(ctx, (size_t)desc->n + 1, sizeof(int));
  sys->rowind = jn_calloc(ctx, (size_t)desc->nnz, sizeof(int));
  sys->guard_dir = jn_calloc(ctx, (size_t)(desc->n_guards > 0 ? desc->n_guards : 1), sizeof(int));
  if (!sys->names || !sys->guard_names || !sys->colptr || !sys->rowind || !sys->guard_dir) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  memcpy(sys->colptr, desc->colptr, ((size_t)desc->n + 1) * sizeof(int));
  memcpy(sys->rowind, desc->rowind, (size_t)desc->nnz * sizeof(int));
  for (int j = 0; j < desc->n_guards; j++) {
    int dir = desc->guard_dir ? desc->guard_dir[j] : JN_DIR_EITHER;
    if (dir < -1 || dir > 1) {
      status = jn_fail(ctx, JN_ERR_INPUT, "system: guard %d has direction %d", j, dir);
      goto cleanup;
    }
    sys->guard_dir[j] = dir;
  }
  sys->d.names = (const char *const *)sys->names;
  sys->d.guard_names = (const char *const *)sys->guard_names;
  sys->d.colptr = sys->colptr;
  sys->d.rowind = sys->rowind;
  sys->d.guard_dir = sys->guard_dir;
  /* an int system's own flow_bits and jac_bits, if any, are not called: a copy of its
   * description with flow and jac replaced (a wrapper) must run the replacements */
  sys->flow = desc->wide ? desc->flow_bits : int_flow;
  sys->jac = desc->wide ? desc->jac_bits : int_jac;
  sys->flow_ud = desc->wide ? desc->user_data : &sys->d;
  *out = sys;
  return JN_OK;

cleanup:
  sys->d.free_user_data = NULL; /* the caller keeps its block on failure */
  jn_system_free(sys);
  return status;
}

void jn_system_free(jn_system *sys) {
  if (!sys) return;
  jn_ctx *ctx = sys->ctx;
  if (sys->d.free_user_data) sys->d.free_user_data(sys->d.user_data);
  free_names(ctx, sys->names, sys->d.n);
  free_names(ctx, sys->guard_names, sys->d.n_guards);
  jn_dealloc(ctx, sys->colptr);
  jn_dealloc(ctx, sys->rowind);
  jn_dealloc(ctx, sys->guard_dir);
  jn_dealloc(ctx, sys);
}

const jn_system_desc *jn_system_get_desc(const jn_system *sys) { return &sys->d; }

int jn_system_state_index(const jn_system *sys, const char *name) {
  for (int i = 0; i < sys->d.n; i++)
    if (strcmp(sys->names[i], name) == 0) return i;
  return -1;
}
