/* The reduced-order model on an NNM: one manifold per branch and the hybrid automaton of the
 * master pair that moves from manifold to manifold at each damper switch, for the simulator.
 * Its guards are the dampers' relative velocities evaluated on the current manifold, so the
 * switch times come from the same root-finding as the full model's. */
#include <math.h>
#include <string.h>

#include "analysis/internal.h"
#include "jounce/limits.h"
#include "jounce/nnm.h"
#include "models/kernel.h"

struct jn_rom {
  jn_ctx *ctx;
  const jn_mech *m;
  int nb, ng;
  jn_nnm **nnm; /* nb manifolds */
  jn_system *sys;
};

static double guard_value(const jn_rom *r, const double *y, int j) {
  return jn_kernel_row_dot(r->m, jn_mech_guard_element(r->m, j), y + jn_mech_ndof(r->m));
}

static int rom_flow(double t, const double *w, double *wdot, int branch, void *ud) {
  (void)t;
  jn_nnm_master_rate(((const jn_rom *)ud)->nnm[branch], w, wdot);
  return 0;
}

void jn_an_master_jacobian(const jn_nnm *nn, const double *w, double *val) {
  for (int b = 0; b < 2; b++) {
    double wp[2] = {w[0], w[1]}, wm[2] = {w[0], w[1]}, fp[2], fm[2];
    double h = 1e-7 * fmax(fabs(w[b]), b ? 1e-2 * jn_nnm_omega(nn, 0) : 1e-2);
    wp[b] += h;
    wm[b] -= h;
    jn_nnm_master_rate(nn, wp, fp);
    jn_nnm_master_rate(nn, wm, fm);
    val[2 * b] = (fp[0] - fm[0]) / (2 * h);
    val[2 * b + 1] = (fp[1] - fm[1]) / (2 * h);
  }
}

static int rom_jac(double t, const double *w, double *val, int branch, void *ud) {
  (void)t;
  jn_an_master_jacobian(((const jn_rom *)ud)->nnm[branch], w, val);
  return 0;
}

static int rom_guards(double t, const double *w, double *g, int branch, void *ud) {
  (void)t;
  const jn_rom *r = ud;
  double y[JN_NNM_MAX_STATES];
  jn_nnm_eval(r->nnm[branch], w, y);
  for (int j = 0; j < r->ng; j++)
    g[j] = guard_value(r, y, j);
  return 0;
}

void jn_rom_rebuild(const jn_rom *r, const double *w, int branch, double *y) {
  jn_nnm_eval(r->nnm[branch], w, y);
}

void jn_rom_start(const jn_rom *r, const double *w0, double *y0, int *branch) {
  /* the start rule depends on the state, the state on the branch's manifold: the start is
   * the lowest branch whose manifold point enters that branch itself (as jounce settle
   * chooses), or none (-1, the state on branch 0's manifold) */
  for (int b = 0; b < r->nb; b++) {
    jn_nnm_eval(r->nnm[b], w0, y0);
    if (jn_mech_initial_branch(r->m, y0) == b) {
      *branch = b;
      return;
    }
  }
  jn_nnm_eval(r->nnm[0], w0, y0);
  *branch = -1;
}

static int rom_initial(double t, const double *w, int *branch, void *ud) {
  (void)t;
  double y[JN_NNM_MAX_STATES];
  jn_rom_start(ud, w, y, branch);
  if (*branch < 0) *branch = jn_mech_initial_branch(((const jn_rom *)ud)->m, y);
  return 0;
}

void jn_rom_free(jn_rom *r) {
  if (!r) return;
  jn_system_free(r->sys);
  if (r->nnm)
    for (int b = 0; b < r->nb; b++)
      jn_nnm_free(r->nnm[b]);
  jn_dealloc(r->ctx, r->nnm);
  jn_dealloc(r->ctx, r);
}

int jn_rom_create(jn_ctx *ctx, const jn_mech *m, int nnm, int master, int order, jn_rom **out) {
  int status = JN_OK, ng = jn_mech_n_guards(m);
  *out = NULL;
  for (int j = 0; j < ng; j++)
    if (jn_mech_guard_is_contact(m, j))
      return jn_fail(ctx, JN_ERR_INPUT,
                     "rom: the model has unilateral contacts; a lifted branch has no NNM "
                     "(use bilateral tyres)");
  if (ng > 10) return jn_fail(ctx, JN_ERR_INPUT, "rom: %d piecewise dampers, at most 10", ng);
  jn_rom *r = jn_calloc(ctx, 1, sizeof *r);
  if (!r) return JN_ERR_NOMEM;
  r->ctx = ctx;
  r->m = m;
  r->ng = ng;
  r->nb = 1 << ng;
  if (!(r->nnm = jn_calloc(ctx, (size_t)r->nb, sizeof *r->nnm))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  for (int b = 0; b < r->nb; b++) {
    if ((status = jn_nnm_create(ctx, m, b, nnm, master, order, &r->nnm[b])) != JN_OK) goto cleanup;
    master = jn_nnm_master(r->nnm[0], 0);
  }
  static const int colptr[3] = {0, 2, 4}, rowind[4] = {0, 1, 0, 1};
  static const char *const names[2] = {"u", "v"};
  jn_system_desc d;
  memset(&d, 0, sizeof d);
  d.n = 2;
  d.names = names;
  d.n_branches = r->nb;
  d.n_guards = ng;
  d.nnz = 4;
  d.colptr = colptr;
  d.rowind = rowind;
  d.min_period = 2 * JN_PI / jn_nnm_omega(r->nnm[0], 0);
  d.flow = rom_flow;
  d.jac = rom_jac;
  d.guards = ng ? rom_guards : NULL;
  d.sign_branches = 1; /* bit j set exactly where V_j >= 0 on the manifold: switching/'s rule */
  d.initial_branch = ng ? rom_initial : NULL;
  d.user_data = r;
  status = jn_system_create(ctx, &d, &r->sys);

cleanup:
  if (status != JN_OK) {
    jn_rom_free(r);
    r = NULL;
  }
  *out = r;
  return status;
}

const jn_system *jn_rom_system(const jn_rom *r) { return r->sys; }
const jn_nnm *jn_rom_manifold(const jn_rom *r, int branch) { return r->nnm[branch]; }
