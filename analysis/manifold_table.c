/* The per-branch manifold table: NNM j of every branch of a piecewise model over one master
 * coordinate, held in an array indexed by the branch mask (O(1) lookup during a run) and
 * computed on first use, since a run visits only some of the 2^guards branches. It also owns
 * the projection of a state onto a branch's manifold and the start rule on the manifold (which
 * branches are self-consistent at a given amplitude). A failed branch keeps its status and
 * message, so the lookup in a simulator callback never repeats an expensive failure. */
#include "jounce/limits.h"
#include "jounce/settle.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "analysis/internal.h"
#include "jounce/modes.h"

struct jn_nnm_table {
  jn_ctx *ctx;
  jn_mech *mech; /* own copy */
  int nnm, order, master, n_branches, n_computed;
  jn_nnm **nn;  /* n_branches slots, NULL until computed */
  int *status;  /* per branch: 0 not tried, 1 computed, < 0 the failure */
  char **error; /* per branch: the failure's message */
};

int jn_nnm_table_create(jn_ctx *ctx, const jn_mech *m, int nnm, int master, int order,
                        jn_nnm_table **out) {
  int ng = jn_mech_n_guards(m), n = jn_mech_ndof(m), status = JN_OK;
  jn_modes *md = NULL;
  jn_nnm_table *t = NULL;
  *out = NULL;
  if ((status = jn_an_smooth_check(ctx, m, "NNM settling")) != JN_OK) return status;
  if (ng > JN_TABLE_MAX_GUARDS)
    return jn_fail(ctx, JN_ERR_INPUT, "manifold table: %d guards, at most %d", ng,
                   JN_TABLE_MAX_GUARDS);
  if (order < 1 || order > JN_NNM_MAX_ORDER)
    return jn_fail(ctx, JN_ERR_INPUT, "order %d: out of range, allowed 1 .. %d", order,
                   JN_NNM_MAX_ORDER);
  if (master < -1 || master >= n)
    return jn_fail(ctx, JN_ERR_INPUT, "master coordinate %d: out of range, 0 .. %d", master, n - 1);
  if (master < 0) {
    if ((status = jn_modes_damped(ctx, m, 0, &md)) != JN_OK) return status;
    if (nnm < 1 || nnm > jn_modes_count(md)) {
      status = jn_fail(ctx, JN_ERR_INPUT, "NNM %d: out of range, branch 0 has modes 1 .. %d", nnm,
                       jn_modes_count(md));
      goto cleanup;
    }
    master = jn_modes_dominant(md, nnm - 1);
  } else if (nnm < 1) {
    return jn_fail(ctx, JN_ERR_INPUT, "NNM %d: the modes are numbered from 1", nnm);
  }
  if (!(t = jn_calloc(ctx, 1, sizeof *t))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  t->ctx = ctx;
  t->nnm = nnm;
  t->order = order;
  t->master = master;
  t->n_branches = 1 << ng;
  if ((status = jn_mech_clone(ctx, m, &t->mech)) != JN_OK) goto cleanup;
  t->nn = jn_calloc(ctx, (size_t)t->n_branches, sizeof *t->nn);
  t->status = jn_calloc(ctx, (size_t)t->n_branches, sizeof *t->status);
  t->error = jn_calloc(ctx, (size_t)t->n_branches, sizeof *t->error);
  if (!t->nn || !t->status || !t->error) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  *out = t;
  t = NULL;

cleanup:
  if (status == JN_ERR_NOMEM) jn_fail(ctx, JN_ERR_NOMEM, "out of memory creating a manifold table");
  jn_nnm_table_free(t);
  jn_modes_free(md);
  return status;
}

void jn_nnm_table_free(jn_nnm_table *t) {
  if (!t) return;
  jn_ctx *ctx = t->ctx;
  for (int b = 0; t->nn && b < t->n_branches; b++)
    jn_nnm_free(t->nn[b]);
  for (int b = 0; t->error && b < t->n_branches; b++)
    jn_dealloc(ctx, t->error[b]);
  jn_dealloc(ctx, t->nn);
  jn_dealloc(ctx, t->status);
  jn_dealloc(ctx, t->error);
  jn_mech_free(t->mech);
  jn_dealloc(ctx, t);
}

const jn_mech *jn_nnm_table_mech(const jn_nnm_table *t) { return t->mech; }
int jn_nnm_table_n_branches(const jn_nnm_table *t) { return t->n_branches; }
int jn_nnm_table_nnm(const jn_nnm_table *t) { return t->nnm; }
int jn_nnm_table_order(const jn_nnm_table *t) { return t->order; }
int jn_nnm_table_master(const jn_nnm_table *t) { return t->master; }
int jn_nnm_table_n_computed(const jn_nnm_table *t) { return t->n_computed; }

const jn_nnm *jn_nnm_table_peek(const jn_nnm_table *t, int branch) {
  return branch >= 0 && branch < t->n_branches ? t->nn[branch] : NULL;
}

int jn_nnm_table_get(jn_nnm_table *t, int branch, const jn_nnm **out) {
  *out = NULL;
  if (branch < 0 || branch >= t->n_branches)
    return jn_fail(t->ctx, JN_ERR_INPUT, "branch %d: out of range, the model has branches 0 .. %d",
                   branch, t->n_branches - 1);
  if (t->status[branch] == 1) {
    *out = t->nn[branch];
    return JN_OK;
  }
  if (t->status[branch] < 0)
    return jn_fail(t->ctx, t->status[branch], "%s",
                   t->error[branch] ? t->error[branch] : "out of memory");
  jn_nnm *nn = NULL;
  int status = jn_nnm_create(t->ctx, t->mech, branch, t->nnm, t->master, t->order, &nn);
  if (status != JN_OK) {
    /* out of memory is not a property of the branch: do not remember it */
    if (status == JN_ERR_NOMEM) return status;
    char msg[512];
    snprintf(msg, sizeof msg, "branch %d: %s", branch, jn_ctx_errmsg(t->ctx));
    t->status[branch] = status;
    t->error[branch] = jn_strdup(t->ctx, msg);
    return jn_fail(t->ctx, status, "%s", msg);
  }
  t->nn[branch] = nn;
  t->status[branch] = 1;
  t->n_computed++;
  *out = nn;
  return JN_OK;
}

int jn_nnm_table_fill(jn_nnm_table *t) {
  int first = JN_OK;
  char msg[512] = "";
  for (int b = 0; b < t->n_branches; b++) {
    const jn_nnm *nn;
    int status = jn_nnm_table_get(t, b, &nn);
    if (status != JN_OK && first == JN_OK) {
      first = status;
      snprintf(msg, sizeof msg, "%s", jn_ctx_errmsg(t->ctx));
    }
  }
  return first == JN_OK ? JN_OK : jn_fail(t->ctx, first, "%s", msg);
}

int jn_nnm_table_project(jn_nnm_table *t, int branch, const double *y, double *w,
                         double *y_manifold, double *delta) {
  const jn_nnm *nn;
  int status = jn_nnm_table_get(t, branch, &nn);
  if (status != JN_OK) return status;
  double wl[4], ym[JN_NNM_MAX_STATES];
  jn_nnm_masters(nn, y, wl);
  if (w) memcpy(w, wl, 2 * sizeof *w);
  if (y_manifold) {
    jn_nnm_eval(nn, wl, ym);
    memcpy(y_manifold, ym, (size_t)(2 * jn_nnm_ndof(nn)) * sizeof *ym);
  }
  if (delta) *delta = jn_nnm_deviation(nn, y, NULL);
  return JN_OK;
}

int jn_nnm_table_consistent(jn_nnm_table *t, double amp, int *branches, int *n, int *entered) {
  *n = 0;
  if (!isfinite(amp) || amp == 0.0)
    return jn_fail(t->ctx, JN_ERR_INPUT, "start amplitude %g: must be finite and non-zero", amp);
  for (int b = 0; b < t->n_branches; b++) {
    const jn_nnm *nn;
    int status = jn_nnm_table_get(t, b, &nn);
    if (entered) entered[b] = -1;
    if (status == JN_ERR_NOMEM) return status;
    if (status != JN_OK) continue; /* no NNM j in this branch: it cannot be the start */
    double w[4] = {amp, 0.0, 0.0, 0.0}, y[JN_NNM_MAX_STATES];
    jn_nnm_eval(nn, w, y);
    int e = jn_mech_initial_branch(t->mech, y);
    if (entered) entered[b] = e;
    if (e == b) branches[(*n)++] = b;
  }
  jn_ctx_clear(t->ctx); /* the failures of branches without the NNM were expected */
  return JN_OK;
}
