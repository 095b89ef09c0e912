/* The reduced-order model on an NNM: one manifold per branch and the hybrid automaton of the
 * master pair that moves from manifold to manifold at each damper switch, for the simulator.
 * Its guards are the dampers' relative velocities evaluated on the current manifold, so the
 * switch times come from the same root-finding as the full model's. The manifolds live in a
 * manifold table (jounce/settle.h): every branch's computed up front where there are few
 * (JN_TABLE_MAX_ENUM_GUARDS), else each when the motion first enters it. Up to
 * JN_BRANCH_MAX_BITS guards the automaton's branch is the mask and switching/'s sign rule
 * moves it; beyond, it is the table's number of the visited branch (in the order of first
 * visit), and the transition rule applies the same sign rule to that branch's bits. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "analysis/internal.h"
#include "jounce/limits.h"
#include "jounce/nnm.h"
#include "models/kernel.h"
#include "switching/switching.h"

struct jn_rom {
  jn_ctx *ctx;
  const jn_mech *m;
  int ng, wide;
  jn_nnm_table *table;
  jn_system *sys;
  jn_bits *bits;                /* a branch being built (words of the model) */
  int *fired_guard, *fired_dir; /* ng each: what jn_switching_sign_flip lists */
};

/* The table slot of automaton branch `branch`: itself where the automaton is wide, else the
 * slot of the mask. */
static int slot_of(const jn_rom *r, int branch, int *slot) {
  if (r->wide) {
    *slot = branch;
    return JN_OK;
  }
  memset(r->bits, 0, (size_t)jn_an_branch_words(r->m) * sizeof *r->bits);
  r->bits[0] = (jn_bits)(unsigned)branch;
  return jn_an_table_slot(r->table, r->bits, slot);
}

/* The manifold of automaton branch `branch`, computed when first asked for. */
static const jn_nnm *manifold(const jn_rom *r, int branch) {
  const jn_nnm *nn = NULL;
  int slot;
  if (slot_of(r, branch, &slot) == JN_OK) jn_an_table_slot_get(r->table, slot, &nn);
  return nn;
}

static double guard_value(const jn_rom *r, const double *y, int j) {
  return jn_kernel_row_dot(r->m, jn_mech_guard_element(r->m, j), y + jn_mech_ndof(r->m));
}

static int rom_flow(double t, const double *w, double *wdot, int branch, void *ud) {
  (void)t;
  const jn_nnm *nn = manifold(ud, branch);
  if (!nn) return 1; /* the branch has no such NNM: the message is in the context */
  jn_nnm_master_rate(nn, w, wdot);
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
  const jn_nnm *nn = manifold(ud, branch);
  if (!nn) return 1;
  jn_an_master_jacobian(nn, w, val);
  return 0;
}

static int rom_guards(double t, const double *w, double *g, int branch, void *ud) {
  (void)t;
  const jn_rom *r = ud;
  const jn_nnm *nn = manifold(r, branch);
  double y[JN_NNM_MAX_STATES];
  if (!nn) return 1;
  jn_nnm_eval(nn, w, y);
  for (int j = 0; j < r->ng; j++)
    g[j] = guard_value(r, y, j);
  return 0;
}

/* Wide automaton: the sign rule on the visited branch's bits. */
static int rom_dirs(int branch, int *dir, void *ud) {
  const jn_rom *r = ud;
  jn_switching_sign_dirs(r->ng, jn_an_table_slot_bits(r->table, branch), dir);
  return 0;
}

static int rom_transition(double t, const double *w, const int *fired, int branch, int *next,
                          void *ud) {
  (void)t, (void)w;
  const jn_rom *r = ud;
  int n_fired;
  memcpy(r->bits, jn_an_table_slot_bits(r->table, branch),
         (size_t)jn_an_branch_words(r->m) * sizeof *r->bits);
  jn_switching_sign_flip(r->ng, fired, r->bits, r->fired_guard, r->fired_dir, &n_fired);
  return jn_an_table_slot(r->table, r->bits, next) != JN_OK || !manifold(r, *next);
}

void jn_rom_rebuild(const jn_rom *r, const double *w, int branch, double *y) {
  const jn_nnm *nn = manifold(r, branch);
  if (nn)
    jn_nnm_eval(nn, w, y);
  else
    for (int i = 0; i < 2 * jn_mech_ndof(r->m); i++)
      y[i] = NAN;
}

/* The automaton branch of table slot `slot`. */
static int branch_of(const jn_rom *r, int slot) {
  return r->wide ? slot : (int)jn_an_table_slot_bits(r->table, slot)[0];
}

void jn_rom_start(const jn_rom *r, const double *w0, double *y0, int *branch) {
  int slot = -1;
  double amp = w0[0];
  *branch = -1;
  if (r->ng <= JN_TABLE_MAX_ENUM_GUARDS) {
    /* the start rule depends on the state, the state on the branch's manifold: the start is
     * the lowest branch whose manifold point enters that branch itself (as jounce settle
     * chooses), or none (-1, the state on branch 0's manifold) */
    for (int b = 0; b < 1 << r->ng; b++) {
      jn_rom_rebuild(r, w0, b, y0);
      if (jn_mech_initial_branch(r->m, y0) == b) {
        *branch = b;
        return;
      }
    }
  } else if (w0[1] == 0.0 && isfinite(amp) && amp != 0.0) {
    /* too many to try: the start rule followed from branch 0 (settle does the same) */
    char path[256];
    if (jn_an_table_start(r->table, amp, &slot, path, sizeof path) != JN_OK) slot = -1;
  }
  if (slot >= 0) *branch = branch_of(r, slot);
  jn_rom_rebuild(r, w0, *branch >= 0 ? *branch : 0, y0);
}

static int rom_initial(double t, const double *w, int *branch, void *ud) {
  (void)t;
  const jn_rom *r = ud;
  double y[JN_NNM_MAX_STATES];
  int slot;
  jn_rom_start(r, w, y, branch);
  if (*branch >= 0) return 0;
  /* no self-consistent branch: the one the point on branch 0's manifold enters */
  if (jn_mech_initial_bits(r->m, y, r->bits) != JN_OK ||
      jn_an_table_slot(r->table, r->bits, &slot) != JN_OK)
    return 1;
  *branch = branch_of(r, slot);
  return 0;
}

void jn_rom_free(jn_rom *r) {
  if (!r) return;
  jn_system_free(r->sys);
  jn_nnm_table_free(r->table);
  jn_dealloc(r->ctx, r->bits);
  jn_dealloc(r->ctx, r->fired_guard);
  jn_dealloc(r->ctx, r->fired_dir);
  jn_dealloc(r->ctx, r);
}

int jn_rom_create(jn_ctx *ctx, const jn_mech *m, int nnm, int master, int order, jn_rom **out) {
  int status = JN_OK, ng = jn_mech_n_guards(m);
  *out = NULL;
  /* as every NNM says it, before the table says it for settling */
  if ((status = jn_an_smooth_check(ctx, m, "NNM")) != JN_OK) return status;
  for (int j = 0; j < ng; j++)
    if (jn_mech_guard_is_contact(m, j))
      return jn_fail(ctx, JN_ERR_INPUT,
                     "rom: the model has unilateral contacts; a lifted branch has no NNM "
                     "(use bilateral tyres)");
  jn_rom *r = jn_calloc(ctx, 1, sizeof *r);
  if (!r) return JN_ERR_NOMEM;
  r->ctx = ctx;
  r->ng = ng;
  r->wide = ng > JN_BRANCH_MAX_BITS;
  r->bits = jn_calloc(ctx, (size_t)jn_an_branch_words(m), sizeof *r->bits);
  r->fired_guard = jn_calloc(ctx, (size_t)ng + 1, sizeof *r->fired_guard);
  r->fired_dir = jn_calloc(ctx, (size_t)ng + 1, sizeof *r->fired_dir);
  if (!r->bits || !r->fired_guard || !r->fired_dir) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  if ((status = jn_nnm_table_create(ctx, m, nnm, master, order, &r->table)) != JN_OK) goto cleanup;
  r->m = jn_nnm_table_mech(r->table);
  /* few branches: every manifold now, so that a branch without the NNM fails here */
  if (ng <= JN_TABLE_MAX_ENUM_GUARDS && (status = jn_nnm_table_fill(r->table)) != JN_OK)
    goto cleanup;
  /* the all-compression branch: the time scale, and the first slot of a wide automaton */
  const jn_nnm *nn0;
  int slot0;
  if ((status = jn_an_table_slot(r->table, r->bits, &slot0)) != JN_OK ||
      (status = jn_an_table_slot_get(r->table, slot0, &nn0)) != JN_OK)
    goto cleanup;
  static const int colptr[3] = {0, 2, 4}, rowind[4] = {0, 1, 0, 1};
  static const char *const names[2] = {"u", "v"};
  jn_system_desc d;
  memset(&d, 0, sizeof d);
  d.n = 2;
  d.names = names;
  d.n_branches = r->wide ? JN_TABLE_MAX_BRANCHES : 1 << ng;
  d.n_guards = ng;
  d.nnz = 4;
  d.colptr = colptr;
  d.rowind = rowind;
  d.min_period = 2 * JN_PI / jn_nnm_omega(nn0, 0);
  d.flow = rom_flow;
  d.jac = rom_jac;
  d.guards = ng ? rom_guards : NULL;
  /* bit j set exactly where V_j >= 0 on the manifold: switching/'s sign rule, on the mask, or
   * through the transition rule on the visited branch's bits */
  d.sign_branches = !r->wide;
  d.guard_dirs = r->wide ? rom_dirs : NULL;
  d.transition = r->wide ? rom_transition : NULL;
  d.initial_branch = ng ? rom_initial : NULL;
  d.user_data = r;
  status = jn_system_create(ctx, &d, &r->sys);

cleanup:
  if (status == JN_ERR_NOMEM) jn_fail(ctx, JN_ERR_NOMEM, "out of memory creating a rom");
  if (status != JN_OK) {
    jn_rom_free(r);
    r = NULL;
  }
  *out = r;
  return status;
}

const jn_system *jn_rom_system(const jn_rom *r) { return r->sys; }
const jn_nnm *jn_rom_manifold(const jn_rom *r, int branch) { return manifold(r, branch); }

int jn_rom_branch_name(const jn_rom *r, int branch, char *buf, size_t len) {
  if (!r->wide) return snprintf(buf, len, "%d", branch);
  const jn_bits *bits = jn_an_table_slot_bits(r->table, branch);
  return bits ? jn_bits_format(bits, r->ng, buf, len) : snprintf(buf, len, "?");
}
