/* Periodic orbits of any hybrid automaton by shooting. The automaton is wrapped in a second
 * one whose state is [y, S] (S the n x n sensitivity d y / d y0, column-major): its flow is
 * the model's flow and S' = J S with the model's own Jacobian, its guards, directions and
 * transition rule are the model's (the sign rule rebuilt where the model leaves the switch to
 * it), and its reset applies the model's reset to y and the saltation matrix to S; a model
 * with wide branches (bit vectors, no reset) gives a wide augmented system on the simulator's
 * sign rule, its saltation the identity, checked at every switch (wide_event). So the
 * simulator locates every switch of the augmented motion exactly as it does the model's, and
 * the monodromy is integrated with its own error controlled. Newton on the period map, the
 * Floquet multipliers (LAPACK's dgeev) and the log of the saltation matrices live here too. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "analysis/shoot.h"
#include "core/lapack.h"

typedef struct {
  jn_ctx *ctx;
  const jn_system *inner;
  int N, ng, sign; /* sign: the model leaves its switches to the sign rule */
  int saltation;
  double *jv; /* the model's Jacobian values (nnz) */
  double *ym, *fm, *fp, *Ry, *S, *grad, *g0, *g1, *tmp, *Phi2; /* reset scratch */
  int *fired;                                                  /* the last transition's roots */
  /* the saltation log of the current run */
  int nsw, capsw;
  double *sw_t, *sw_S;
  int *sw_g;
  int failed; /* out of memory inside a callback */
  /* wide systems: the simulator of the current map, the bits before a switch, and where the
   * flow was found to jump (jump > 0: the map stopped there) */
  int wide;
  jn_sim *sim;
  jn_bits *bm;
  double jump, jump_t;
  int jump_guard;
} aug;

struct jn_shooter {
  jn_ctx *ctx;
  const jn_system *inner;
  jn_system *sys; /* the augmented automaton */
  aug *a;
  jn_shoot_opts o;
  int *colptr, *rowind;
};

static const jn_system_desc *idesc(const aug *a) { return jn_system_get_desc(a->inner); }

/* The model's flow and Jacobian in a branch given as an int or, for wide systems, as bits. */
static int inner_flow(const aug *a, double t, const double *y, double *ydot, int branch,
                      const jn_bits *bits) {
  const jn_system_desc *d = idesc(a);
  return bits ? d->flow_bits(t, y, ydot, bits, d->user_data)
              : d->flow(t, y, ydot, branch, d->user_data);
}

static int inner_jac(const aug *a, double t, const double *y, int branch, const jn_bits *bits) {
  const jn_system_desc *d = idesc(a);
  return bits ? d->jac_bits(t, y, a->jv, bits, d->user_data)
              : d->jac(t, y, a->jv, branch, d->user_data);
}

/* S' = J S, the Jacobian read from the model's CSC values. */
static int flow_core(aug *a, double t, const double *y, double *ydot, int branch,
                     const jn_bits *bits) {
  const jn_system_desc *d = idesc(a);
  int N = a->N;
  if (inner_flow(a, t, y, ydot, branch, bits) != 0) return 1;
  if (inner_jac(a, t, y, branch, bits) != 0) return 1;
  const double *S = y + N;
  double *dS = ydot + N;
  memset(dS, 0, (size_t)N * (size_t)N * sizeof *dS);
  for (int k = 0; k < N; k++)
    for (int c = 0; c < N; c++) {
      double s = S[k * N + c];
      if (s == 0.0) continue;
      for (int p = d->colptr[c]; p < d->colptr[c + 1]; p++)
        dS[k * N + d->rowind[p]] += a->jv[p] * s;
    }
  return 0;
}

static int aug_flow(double t, const double *y, double *ydot, int branch, void *ud) {
  return flow_core(ud, t, y, ydot, branch, NULL);
}

static int aug_flow_bits(double t, const double *y, double *ydot, const jn_bits *bits, void *ud) {
  return flow_core(ud, t, y, ydot, -1, bits);
}

/* The model's Jacobian on every diagonal block: d(S')/dS exactly, d(S')/dy (second
 * derivatives) left out -- enough for an implicit integrator's Newton iteration. */
static int jac_core(aug *a, double t, const double *y, double *val, int branch,
                    const jn_bits *bits) {
  const jn_system_desc *d = idesc(a);
  if (inner_jac(a, t, y, branch, bits) != 0) return 1;
  for (int b = 0; b <= a->N; b++)
    memcpy(val + (size_t)b * (size_t)d->nnz, a->jv, (size_t)d->nnz * sizeof *val);
  return 0;
}

static int aug_jac(double t, const double *y, double *val, int branch, void *ud) {
  return jac_core(ud, t, y, val, branch, NULL);
}

static int aug_jac_bits(double t, const double *y, double *val, const jn_bits *bits, void *ud) {
  return jac_core(ud, t, y, val, -1, bits);
}

static int aug_initial_bits(double t, const double *y, jn_bits *bits, void *ud) {
  aug *a = ud;
  const jn_system_desc *d = idesc(a);
  return d->initial_bits(t, y, bits, d->user_data);
}

static int aug_guards(double t, const double *y, double *g, int branch, void *ud) {
  aug *a = ud;
  const jn_system_desc *d = idesc(a);
  return d->guards(t, y, g, branch, d->user_data);
}

static int aug_dirs(int branch, int *dir, void *ud) {
  aug *a = ud;
  const jn_system_desc *d = idesc(a);
  if (a->sign && !d->guard_dirs) {
    for (int j = 0; j < a->ng; j++)
      dir[j] = (branch >> j) & 1 ? JN_DIR_FALLING : JN_DIR_RISING;
    return 0;
  }
  memcpy(dir, d->guard_dir, (size_t)a->ng * sizeof *dir);
  return d->guard_dirs ? d->guard_dirs(branch, dir, d->user_data) : 0;
}

static int aug_transition(double t, const double *y, const int *fired, int branch, int *next,
                          void *ud) {
  aug *a = ud;
  const jn_system_desc *d = idesc(a);
  memcpy(a->fired, fired, (size_t)a->ng * sizeof *fired);
  if (!a->sign) return d->transition(t, y, fired, branch, next, d->user_data);
  *next = branch;
  for (int j = 0; j < a->ng; j++)
    if (fired[j] > 0)
      *next |= 1 << j;
    else if (fired[j] < 0)
      *next &= ~(1 << j);
  return 0;
}

static int aug_initial(double t, const double *y, int *branch, void *ud) {
  aug *a = ud;
  const jn_system_desc *d = idesc(a);
  return d->initial_branch(t, y, branch, d->user_data);
}

/* Guard j's gradient n = dg_j/dy and rate dg_j/dt at (t, y) in `branch`, by central
 * differences (exact for the linear guards of dampers, O(h^2) otherwise). */
static int guard_gradient(aug *a, double t, double *y, int branch, int j, double *gt) {
  const jn_system_desc *d = idesc(a);
  for (int i = 0; i < a->N; i++) {
    double yi = y[i], h = 1e-7 * fmax(1e-3, fabs(yi));
    y[i] = yi + h;
    int st = d->guards(t, y, a->g0, branch, d->user_data);
    y[i] = yi - h;
    st |= d->guards(t, y, a->g1, branch, d->user_data);
    y[i] = yi;
    if (st) return 1;
    a->grad[i] = (a->g0[j] - a->g1[j]) / (2 * h);
  }
  double h = 1e-7 * fmax(1.0, fabs(t));
  int st = d->guards(t + h, y, a->g0, branch, d->user_data);
  st |= d->guards(t - h, y, a->g1, branch, d->user_data);
  *gt = (a->g0[j] - a->g1[j]) / (2 * h);
  return st;
}

/* R_y of the model's reset by central differences (identity without a reset). */
static int reset_jacobian(aug *a, double t, int from, int to) {
  const jn_system_desc *d = idesc(a);
  int N = a->N;
  memset(a->Ry, 0, (size_t)N * (size_t)N * sizeof *a->Ry);
  if (!d->reset) {
    for (int i = 0; i < N; i++)
      a->Ry[i * N + i] = 1.0;
    return 0;
  }
  for (int i = 0; i < N; i++) {
    double h = 1e-7 * fmax(1e-3, fabs(a->ym[i]));
    memcpy(a->tmp, a->ym, (size_t)N * sizeof *a->tmp);
    a->tmp[i] += h;
    if (d->reset(t, a->tmp, from, to, d->user_data) != 0) return 1;
    memcpy(a->Phi2, a->tmp, (size_t)N * sizeof *a->tmp);
    memcpy(a->tmp, a->ym, (size_t)N * sizeof *a->tmp);
    a->tmp[i] -= h;
    if (d->reset(t, a->tmp, from, to, d->user_data) != 0) return 1;
    for (int r = 0; r < N; r++)
      a->Ry[i * N + r] = (a->Phi2[r] - a->tmp[r]) / (2 * h);
  }
  return 0;
}

static int log_switch(aug *a, double t, int guard) {
  int N = a->N;
  if (a->nsw == a->capsw) {
    int cap = a->capsw ? 2 * a->capsw : 16;
    double *st = jn_realloc(a->ctx, a->sw_t, (size_t)cap * sizeof *st);
    if (st) a->sw_t = st;
    int *sg = jn_realloc(a->ctx, a->sw_g, (size_t)cap * sizeof *sg);
    if (sg) a->sw_g = sg;
    double *sS = jn_realloc(a->ctx, a->sw_S, (size_t)cap * (size_t)N * (size_t)N * sizeof *sS);
    if (sS) a->sw_S = sS;
    if (!st || !sg || !sS) return 1;
    a->capsw = cap;
  }
  a->sw_t[a->nsw] = t;
  a->sw_g[a->nsw] = guard;
  memcpy(a->sw_S + (size_t)a->nsw * (size_t)N * (size_t)N, a->S,
         (size_t)N * (size_t)N * sizeof *a->S);
  a->nsw++;
  return 0;
}

/* At a switch from `from` to `to`: y+ = R(y-), and S+ = Sal S- with the saltation matrix
 * Sal = R_y + (f+ - R_y f-) n^T / (n . f- + g_t) of the first guard that fired (where several
 * fire at one instant, their flows' jumps are taken as the one that guard sees). */
static int aug_reset(double t, double *y, int from, int to, void *ud) {
  aug *a = ud;
  const jn_system_desc *d = idesc(a);
  int N = a->N, j = -1;
  memcpy(a->ym, y, (size_t)N * sizeof *a->ym);
  if (d->flow(t, a->ym, a->fm, from, d->user_data) != 0) return 1;
  if (reset_jacobian(a, t, from, to) != 0) return 1;
  if (d->reset && d->reset(t, y, from, to, d->user_data) != 0) return 1;
  if (d->flow(t, y, a->fp, to, d->user_data) != 0) return 1;
  memcpy(a->S, a->Ry, (size_t)N * (size_t)N * sizeof *a->S);
  for (int k = 0; k < a->ng && j < 0; k++)
    if (a->fired[k]) j = k;
  if (a->saltation && j >= 0) {
    double gt, den = 0.0;
    if (guard_gradient(a, t, a->ym, from, j, &gt) != 0) return 1;
    for (int i = 0; i < N; i++)
      den += a->grad[i] * a->fm[i];
    den += gt;
    for (int r = 0; r < N; r++) {
      double jump = a->fp[r];
      for (int c = 0; c < N; c++)
        jump -= a->Ry[c * N + r] * a->fm[c];
      if (den != 0.0)
        for (int c = 0; c < N; c++)
          a->S[c * N + r] += jump * a->grad[c] / den;
    }
  }
  double *Phi = y + N;
  for (int k = 0; k < N; k++)
    for (int r = 0; r < N; r++) {
      double s = 0.0;
      for (int c = 0; c < N; c++)
        s += a->S[c * N + r] * Phi[k * N + c];
      a->Phi2[k * N + r] = s;
    }
  memcpy(Phi, a->Phi2, (size_t)N * (size_t)N * sizeof *Phi);
  if (log_switch(a, t, j) != 0) {
    a->failed = 1;
    return 1;
  }
  return 0;
}

/* Beyond roundoff: the relative size of a flow jump at a wide switch that refuses the map.
 * A damper's force vanishes at V = 0 from both sides, so what remains is its slope jump times
 * the guard's value at the located root (1e-12 of the flow measured at the peer networks);
 * a flow that really jumps (a stop, friction, an on-off damper) does so by a finite part. */
#define WIDE_JUMP_TOL 1e-6

/* A wide system takes no reset (jounce/system.h): the simulator flips the bits of the guards
 * that fired and the sensitivity runs on unchanged, S+ = S-. That is the saltation matrix
 * exactly where the flow is continuous across the guard (f+ = f-, the piecewise dampers), so
 * each switch compares the flows before and after from its state, logs the identity where
 * they agree, and stops the run where they do not: the wide saltation reset is not there. */
static int wide_event(const jn_event *ev, void *ud) {
  aug *a = ud;
  int N = a->N, nw = JN_BITS_WORDS(a->ng);
  const jn_bits *after = jn_sim_branch_bits(a->sim);
  memcpy(a->bm, after, (size_t)nw * sizeof *a->bm);
  for (int k = 0; k < ev->n_fired; k++)
    a->bm[ev->guard[k] >> 6] ^= (jn_bits)1 << (ev->guard[k] & 63);
  if (inner_flow(a, ev->t, ev->y, a->fm, -1, a->bm) != 0 ||
      inner_flow(a, ev->t, ev->y, a->fp, -1, after) != 0)
    return 1;
  double jump = 0.0, scale = 0.0;
  for (int i = 0; i < N; i++) {
    jump = fmax(jump, fabs(a->fp[i] - a->fm[i]));
    scale = fmax(scale, fmax(fabs(a->fm[i]), fabs(a->fp[i])));
  }
  int guard = ev->n_fired > 0 ? ev->guard[0] : -1;
  if (jump > WIDE_JUMP_TOL * scale) {
    a->jump = jump / scale;
    a->jump_t = ev->t;
    a->jump_guard = guard;
    return 1;
  }
  memset(a->S, 0, (size_t)N * (size_t)N * sizeof *a->S);
  for (int i = 0; i < N; i++)
    a->S[i * N + i] = 1.0;
  if (log_switch(a, ev->t, guard) != 0) {
    a->failed = 1;
    return 1;
  }
  return 0;
}

static void aug_free(jn_ctx *ctx, aug *a) {
  if (!a) return;
  void *p[] = {a->jv, a->ym, a->fired, a->sw_t, a->sw_S, a->sw_g, a->bm};
  for (size_t i = 0; i < sizeof p / sizeof *p; i++)
    jn_dealloc(ctx, p[i]);
  jn_dealloc(ctx, a);
}

void jn_shooter_free(jn_shooter *s) {
  if (!s) return;
  jn_system_free(s->sys);
  aug_free(s->ctx, s->a);
  jn_dealloc(s->ctx, s->colptr);
  jn_dealloc(s->ctx, s->rowind);
  jn_dealloc(s->ctx, s);
}

int jn_shooter_create(jn_ctx *ctx, const jn_system *sys, const jn_shoot_opts *o, jn_shooter **out) {
  const jn_system_desc *d = jn_system_get_desc(sys);
  int status = JN_ERR_NOMEM, N = d->n, ng = d->n_guards;
  char **names = NULL;
  *out = NULL;
  if (ng > 0 && d->sign_branches && !d->transition && d->reset)
    return jn_fail(ctx, JN_ERR_INTERNAL, "shooting: a sign automaton with a reset");
  jn_shooter *s = jn_calloc(ctx, 1, sizeof *s);
  if (!s) return JN_ERR_NOMEM;
  s->ctx = ctx;
  s->inner = sys;
  s->o = *o;
  aug *a = s->a = jn_calloc(ctx, 1, sizeof *a);
  if (!a) goto cleanup;
  a->ctx = ctx;
  a->inner = sys;
  a->N = N;
  a->ng = ng;
  a->sign = ng > 0 && d->sign_branches && !d->transition;
  a->wide = d->wide;
  a->saltation = o->saltation;
  size_t NN = (size_t)N * (size_t)N;
  a->jv = jn_calloc(ctx, (size_t)d->nnz, sizeof *a->jv);
  a->ym = jn_calloc(ctx, 6 * (size_t)N + 3 * NN + 2 * (size_t)(ng + 1), sizeof *a->ym);
  a->fired = jn_calloc(ctx, (size_t)(ng + 1), sizeof *a->fired);
  if (a->wide && !(a->bm = jn_calloc(ctx, (size_t)JN_BITS_WORDS(ng), sizeof *a->bm))) goto cleanup;
  if (!a->jv || !a->ym || !a->fired) goto cleanup;
  a->fm = a->ym + N;
  a->fp = a->fm + N;
  a->grad = a->fp + N;
  a->tmp = a->grad + N;
  a->Ry = a->tmp + N;
  a->S = a->Ry + NN;
  a->Phi2 = a->S + NN; /* NN, and N more as a reset's scratch */
  a->g0 = a->Phi2 + NN + N;
  a->g1 = a->g0 + ng + 1;
  /* the pattern: the model's on every diagonal block */
  int n_aug = N + (int)NN;
  long nnz = (long)d->nnz * (N + 1);
  s->colptr = jn_calloc(ctx, (size_t)n_aug + 1, sizeof *s->colptr);
  s->rowind = jn_calloc(ctx, (size_t)nnz, sizeof *s->rowind);
  names = jn_calloc(ctx, (size_t)n_aug, sizeof *names);
  if (!s->colptr || !s->rowind || !names) goto cleanup;
  for (int b = 0, k = 0; b <= N; b++)
    for (int c = 0; c < N; c++) {
      s->colptr[b * N + c] = k;
      for (int p = d->colptr[c]; p < d->colptr[c + 1]; p++)
        s->rowind[k++] = b * N + d->rowind[p];
      s->colptr[b * N + c + 1] = k;
    }
  for (int i = 0; i < n_aug; i++) {
    char buf[64];
    if (i < N)
      snprintf(buf, sizeof buf, "%s", d->names[i]);
    else
      snprintf(buf, sizeof buf, "S_%d_%d", (i - N) % N, (i - N) / N);
    if (!(names[i] = jn_strdup(ctx, buf))) goto cleanup;
  }
  jn_system_desc ad = {0};
  ad.n = n_aug;
  ad.names = (const char *const *)names;
  ad.n_branches = d->n_branches;
  ad.n_guards = ng;
  ad.guard_dir = d->guard_dir;
  ad.guard_names = d->guard_names;
  ad.nnz = (int)nnz;
  ad.colptr = s->colptr;
  ad.rowind = s->rowind;
  ad.min_period = d->min_period;
  ad.flow = aug_flow;
  ad.jac = aug_jac;
  if (a->wide) {
    /* the simulator's sign rule on the bits; no reset (wide_event watches the switches) */
    ad.wide = 1;
    ad.sign_branches = 1;
    ad.flow = NULL;
    ad.jac = NULL;
    ad.flow_bits = aug_flow_bits;
    ad.jac_bits = aug_jac_bits;
    ad.initial_bits = d->initial_bits ? aug_initial_bits : NULL;
    ad.guards = aug_guards;
  } else if (ng > 0) {
    ad.guards = aug_guards;
    ad.guard_dirs = aug_dirs;
    ad.transition = aug_transition;
    ad.reset = aug_reset;
  }
  if (!a->wide) ad.initial_branch = d->initial_branch ? aug_initial : NULL;
  ad.user_data = a;
  status = jn_system_create(ctx, &ad, &s->sys);

cleanup:
  for (int i = 0; names && i < N + N * N; i++)
    jn_dealloc(ctx, names[i]);
  jn_dealloc(ctx, names);
  if (status != JN_OK) {
    jn_shooter_free(s);
    return status == JN_ERR_NOMEM ? jn_fail(ctx, JN_ERR_NOMEM, "shooting: out of memory") : status;
  }
  *out = s;
  return JN_OK;
}

int jn_shooter_map(jn_shooter *s, double t0, double T, const double *y0, double *yT, double *Phi) {
  const jn_system_desc *d = jn_system_get_desc(s->inner);
  int N = d->n, status;
  size_t NN = (size_t)N * (size_t)N;
  jn_sim_opts so;
  jn_sim_opts_default(&so);
  so.t0 = t0;
  so.t_end = t0 + T;
  so.dt_out = 0.0;
  so.rtol = s->o.rtol;
  so.atol = s->o.atol;
  so.integrator = s->o.integrator;
  so.max_steps = s->o.max_steps;
  jn_sim *sim = NULL;
  double *y = NULL;
  if (!Phi) {
    if ((status = jn_sim_create(s->ctx, s->inner, &so, &sim)) == JN_OK)
      status = jn_sim_run(sim, y0, yT, NULL);
    jn_sim_free(sim);
    return status;
  }
  s->a->nsw = 0;
  s->a->failed = 0;
  s->a->saltation = s->o.saltation;
  s->a->jump = 0.0;
  if (!(y = jn_calloc(s->ctx, (size_t)N + NN, sizeof *y))) return JN_ERR_NOMEM;
  memcpy(y, y0, (size_t)N * sizeof *y);
  for (int i = 0; i < N; i++)
    y[N + (size_t)i * (size_t)N + (size_t)i] = 1.0;
  if ((status = jn_sim_create(s->ctx, s->sys, &so, &sim)) == JN_OK) {
    s->a->sim = sim;
    if (s->a->wide) jn_sim_set_event_handler(sim, wide_event, s->a);
    status = jn_sim_run(sim, y, y, NULL);
  }
  jn_sim_free(sim);
  s->a->sim = NULL;
  if (s->a->failed)
    status = jn_fail(s->ctx, JN_ERR_NOMEM, "shooting: out of memory at a switch");
  else if (s->a->jump > 0.0)
    status =
        jn_fail(s->ctx, JN_ERR_INPUT,
                "shooting: the flow jumps across guard %s at t = %.9g (by %.3g of its "
                "size): the saltation matrix of a system with more than %d guards is there "
                "only where the flow is continuous (dampers), not yet where it jumps",
                d->guard_names[s->a->jump_guard], s->a->jump_t, s->a->jump, JN_BRANCH_MAX_BITS);
  if (status == JN_OK) {
    memcpy(yT, y, (size_t)N * sizeof *yT);
    memcpy(Phi, y + N, NN * sizeof *Phi);
  }
  jn_dealloc(s->ctx, y);
  return status;
}

int jn_shoot_solve(jn_ctx *ctx, int n, double *A, double *b) {
  lapack_int *ipiv = jn_calloc(ctx, (size_t)n, sizeof *ipiv);
  if (!ipiv) return JN_ERR_NOMEM;
  lapack_int info = LAPACKE_dgesv(LAPACK_COL_MAJOR, n, 1, A, n, ipiv, b, n);
  jn_dealloc(ctx, ipiv);
  if (info == LAPACK_WORK_MEMORY_ERROR)
    return jn_fail(ctx, JN_ERR_INTERNAL,
                   "shooting: LAPACK could not be loaded or ran out of memory");
  if (info != 0) return jn_fail(ctx, JN_ERR_SOLVER, "shooting: a singular Newton matrix");
  return JN_OK;
}

static double inf_norm(int n, const double *v) {
  double m = 0.0;
  for (int i = 0; i < n; i++)
    m = fmax(m, fabs(v[i]));
  return m;
}

int jn_shooter_newton(jn_shooter *s, double t0, double T, double *y, double *Phi, int *iters) {
  const jn_system_desc *d = jn_system_get_desc(s->inner);
  int N = d->n, status = JN_OK;
  size_t NN = (size_t)N * (size_t)N;
  double *w = jn_calloc(s->ctx, 2 * (size_t)N + NN, sizeof *w), last = NAN;
  if (!w) return JN_ERR_NOMEM;
  double *r = w, *yT = w + N, *A = w + 2 * N;
  *iters = 0;
  for (int it = 0; it < s->o.max_iter; it++) {
    if ((status = jn_shooter_map(s, t0, T, y, yT, Phi)) != JN_OK) goto cleanup;
    for (int i = 0; i < N; i++)
      r[i] = y[i] - yT[i];
    memcpy(A, Phi, NN * sizeof *A);
    for (int i = 0; i < N; i++)
      A[(size_t)i * N + i] -= 1.0;
    if ((status = jn_shoot_solve(s->ctx, N, A, r)) != JN_OK) goto cleanup;
    /* (Phi - I) dy = y - y(T) */
    for (int i = 0; i < N; i++)
      y[i] += r[i];
    *iters = it + 1;
    last = inf_norm(N, r);
    double scale = fmax(inf_norm(N, y), 1e3 * s->o.atol);
    if (last <= s->o.tol * scale) {
      /* the monodromy at the converged orbit itself */
      status = jn_shooter_map(s, t0, T, y, yT, Phi);
      goto cleanup;
    }
  }
  status = jn_fail(s->ctx, JN_ERR_SOLVER,
                   "shooting: no periodic orbit of period %.9g s after %d Newton iterations (last "
                   "step %.3g)",
                   T, s->o.max_iter, last);

cleanup:
  jn_dealloc(s->ctx, w);
  return status;
}

int jn_shooter_n_switches(const jn_shooter *s) { return s->a->nsw; }
const double *jn_shooter_switch_t(const jn_shooter *s) { return s->a->sw_t; }
const int *jn_shooter_switch_guard(const jn_shooter *s) { return s->a->sw_g; }
const double *jn_shooter_switch_S(const jn_shooter *s) { return s->a->sw_S; }

/* ---- the public face ------------------------------------------------------------------- */

void jn_shoot_opts_default(jn_shoot_opts *o) {
  memset(o, 0, sizeof *o);
  o->rtol = 1e-10;
  o->atol = 1e-12;
  o->integrator = JN_INT_DOP853;
  o->max_steps = 100000;
  o->max_iter = 30;
  o->tol = 1e-10;
  o->saltation = 1;
}

static int check_span(jn_ctx *ctx, double t0, double T) {
  if (!isfinite(t0) || !(T > 0) || !isfinite(T))
    return jn_fail(ctx, JN_ERR_INPUT, "shooting: the period must be positive and finite (got %g)",
                   T);
  return JN_OK;
}

int jn_period_map(jn_ctx *ctx, const jn_system *sys, double t0, double T, const double *y0,
                  const jn_shoot_opts *o, double *yT, double *monodromy) {
  jn_shooter *s = NULL;
  int status = check_span(ctx, t0, T);
  if (status == JN_OK && (status = jn_shooter_create(ctx, sys, o, &s)) == JN_OK)
    status = jn_shooter_map(s, t0, T, y0, yT, monodromy);
  jn_shooter_free(s);
  return status;
}

int jn_floquet_multipliers(jn_ctx *ctx, int n, const double *monodromy, double *re, double *im) {
  double *A = jn_calloc(ctx, (size_t)n * (size_t)n, sizeof *A);
  if (!A) return JN_ERR_NOMEM;
  memcpy(A, monodromy, (size_t)n * (size_t)n * sizeof *A);
  lapack_int info = LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'N', n, A, n, re, im, NULL, 1, NULL, 1);
  jn_dealloc(ctx, A);
  if (info != 0)
    return jn_fail(ctx, info == LAPACK_WORK_MEMORY_ERROR ? JN_ERR_INTERNAL : JN_ERR_SOLVER,
                   "Floquet multipliers: dgeev failed (info %d)", (int)info);
  for (int i = 1; i < n; i++) /* insertion sort by decreasing modulus */
    for (int k = i; k > 0 && hypot(re[k], im[k]) > hypot(re[k - 1], im[k - 1]); k--) {
      double tr = re[k], ti = im[k];
      re[k] = re[k - 1], im[k] = im[k - 1];
      re[k - 1] = tr, im[k - 1] = ti;
    }
  return JN_OK;
}

struct jn_orbit {
  jn_ctx *ctx;
  int n, iters, nsw;
  double *y0, *Phi, *re, *im, *sw_t, *sw_S;
  int *sw_g;
};

void jn_orbit_free(jn_orbit *orb) {
  if (!orb) return;
  void *p[] = {orb->y0, orb->sw_t, orb->sw_S, orb->sw_g};
  for (size_t i = 0; i < sizeof p / sizeof *p; i++)
    jn_dealloc(orb->ctx, p[i]);
  jn_dealloc(orb->ctx, orb);
}

int jn_orbit_shoot(jn_ctx *ctx, const jn_system *sys, double t0, double T, const double *guess,
                   const jn_shoot_opts *o, jn_orbit **out) {
  jn_shooter *s = NULL;
  jn_orbit *orb = NULL;
  int status = check_span(ctx, t0, T), n = jn_system_get_desc(sys)->n;
  size_t NN = (size_t)n * (size_t)n;
  *out = NULL;
  if (status != JN_OK || (status = jn_shooter_create(ctx, sys, o, &s)) != JN_OK) goto cleanup;
  status = JN_ERR_NOMEM;
  if (!(orb = jn_calloc(ctx, 1, sizeof *orb))) goto cleanup;
  orb->ctx = ctx;
  orb->n = n;
  if (!(orb->y0 = jn_calloc(ctx, 3 * (size_t)n + NN, sizeof *orb->y0))) goto cleanup;
  orb->Phi = orb->y0 + n;
  orb->re = orb->Phi + NN;
  orb->im = orb->re + n;
  memcpy(orb->y0, guess, (size_t)n * sizeof *guess);
  if ((status = jn_shooter_newton(s, t0, T, orb->y0, orb->Phi, &orb->iters)) != JN_OK ||
      (status = jn_floquet_multipliers(ctx, n, orb->Phi, orb->re, orb->im)) != JN_OK)
    goto cleanup;
  status = JN_ERR_NOMEM;
  int nsw = jn_shooter_n_switches(s);
  if (nsw > 0) {
    orb->sw_t = jn_calloc(ctx, (size_t)nsw, sizeof *orb->sw_t);
    orb->sw_g = jn_calloc(ctx, (size_t)nsw, sizeof *orb->sw_g);
    orb->sw_S = jn_calloc(ctx, (size_t)nsw * NN, sizeof *orb->sw_S);
    if (!orb->sw_t || !orb->sw_g || !orb->sw_S) goto cleanup;
    memcpy(orb->sw_t, jn_shooter_switch_t(s), (size_t)nsw * sizeof *orb->sw_t);
    memcpy(orb->sw_g, jn_shooter_switch_guard(s), (size_t)nsw * sizeof *orb->sw_g);
    memcpy(orb->sw_S, jn_shooter_switch_S(s), (size_t)nsw * NN * sizeof *orb->sw_S);
  }
  orb->nsw = nsw;
  status = JN_OK;

cleanup:
  jn_shooter_free(s);
  if (status != JN_OK) {
    jn_orbit_free(orb);
    return status;
  }
  *out = orb;
  return JN_OK;
}

int jn_orbit_dim(const jn_orbit *orb) { return orb ? orb->n : 0; }
const double *jn_orbit_y0(const jn_orbit *orb) { return orb ? orb->y0 : NULL; }
const double *jn_orbit_monodromy(const jn_orbit *orb) { return orb ? orb->Phi : NULL; }
int jn_orbit_iterations(const jn_orbit *orb) { return orb ? orb->iters : -1; }
void jn_orbit_multiplier(const jn_orbit *orb, int i, double *re, double *im) {
  int ok = orb && i >= 0 && i < orb->n;
  *re = ok ? orb->re[i] : NAN;
  *im = ok ? orb->im[i] : NAN;
}
double jn_orbit_floquet_max(const jn_orbit *orb) {
  return orb ? hypot(orb->re[0], orb->im[0]) : NAN;
}
int jn_orbit_stable(const jn_orbit *orb) {
  return orb ? jn_orbit_floquet_max(orb) < 1.0 - JN_FRC_FLOQUET_TOL : -1;
}
int jn_orbit_n_switches(const jn_orbit *orb) { return orb ? orb->nsw : 0; }
static int sw_ok(const jn_orbit *orb, int i) { return orb && i >= 0 && i < orb->nsw; }
double jn_orbit_switch_time(const jn_orbit *orb, int i) {
  return sw_ok(orb, i) ? orb->sw_t[i] : NAN;
}
int jn_orbit_switch_guard(const jn_orbit *orb, int i) { return sw_ok(orb, i) ? orb->sw_g[i] : -1; }
const double *jn_orbit_saltation(const jn_orbit *orb, int i) {
  return sw_ok(orb, i) ? orb->sw_S + (size_t)i * (size_t)orb->n * (size_t)orb->n : NULL;
}
