/* The forced single-mode reduced-order model on the branch manifolds. In branch b the master
 * pair w = (u, v) moves by the free reduced dynamics of b's manifold (jn_nnm_master_rate, the
 * full model's forces at the manifold point) plus the forcing projected onto the mode: what the
 * forcing adds to the full flow at the manifold point, b(t, y) = f_forced(t, y) - f(y), mapped
 * by P_b, the projection onto b's linear modal plane along every other mode (its rows span the
 * left eigenvectors of the mode; P_b Y1 = I on the plane Y1 the manifold is tangent to). That
 * is the leading order of the forced invariant manifold (the autonomous manifold, the forcing
 * taken along it as the linear modal decomposition takes it), so at small amplitude the ROM's
 * response is exactly the mode's share of the linear response. The guards and the switching
 * from manifold to manifold are jounce rom's (the master pair kept), so the two-state automaton
 * is shot and continued like the full model. */
#include <math.h>
#include <string.h>

#include "analysis/frc_rom.h"
#include "analysis/internal.h"
#include "core/lapack.h"
#include "jounce/limits.h"

typedef struct {
  int branch;
  double *P; /* 2 x N, row-major */
} proj;

struct jn_from {
  jn_ctx *ctx;
  const jn_mech *m;
  const jn_system *forced;
  jn_rom *rom;
  jn_system *sys;
  int N, np, cap;
  proj *ps;
  int failed; /* a projection could not be made inside a callback: the message is in ctx */
};

/* P_b of `nn` (branch b) into P (2 x N). */
static int make_projection(jn_ctx *ctx, const jn_nnm *nn, int N, double *P) {
  int status = JN_ERR_NOMEM;
  size_t NN = (size_t)N * (size_t)N;
  double *A = jn_calloc(ctx, 2 * NN + 5 * (size_t)N, sizeof *A);
  if (!A) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory (rom projection)");
  double *VL = A + NN, *re = VL + NN, *im = re + N, *y = im + N, *dy = y + N;
  double w0[2] = {0.0, 0.0}, lre, lim;
  jn_nnm_flow_jacobian(nn, y, A); /* at the origin (y is zeroed by the calloc) */
  lapack_int info = LAPACKE_dgeev(LAPACK_COL_MAJOR, 'V', 'N', N, A, N, re, im, VL, N, NULL, 1);
  if (info != 0) {
    status = jn_fail(ctx, JN_ERR_SOLVER, "rom forcing: the modes of branch %d (dgeev info %d)",
                     jn_nnm_branch(nn), (int)info);
    goto cleanup;
  }
  jn_nnm_lambda(nn, 0, &lre, &lim);
  int j = -1;
  for (int k = 0; k < N; k++)
    if (im[k] > 0 && (j < 0 || hypot(re[k] - lre, im[k] - lim) < hypot(re[j] - lre, im[j] - lim)))
      j = k;
  if (j < 0 || j + 1 >= N) {
    status = jn_fail(ctx, JN_ERR_SOLVER, "rom forcing: branch %d has no oscillating mode",
                     jn_nnm_branch(nn));
    goto cleanup;
  }
  /* the left eigenvector VL_j + i VL_{j+1}: its real and imaginary parts annihilate every
   * other mode; G = R Y1 turns them into coordinates on the plane */
  jn_nnm_eval_tangent(nn, w0, y, dy);
  const double *R[2] = {VL + (size_t)j * N, VL + (size_t)(j + 1) * N};
  double G[2][2];
  for (int a = 0; a < 2; a++)
    for (int b = 0; b < 2; b++) {
      G[a][b] = 0.0;
      for (int c = 0; c < N; c++)
        G[a][b] += R[a][c] * dy[(size_t)b * N + c];
    }
  double det = G[0][0] * G[1][1] - G[0][1] * G[1][0];
  if (!(fabs(det) > 0)) {
    status = jn_fail(ctx, JN_ERR_SOLVER, "rom forcing: branch %d's modal plane is degenerate",
                     jn_nnm_branch(nn));
    goto cleanup;
  }
  for (int c = 0; c < N; c++) {
    P[c] = (G[1][1] * R[0][c] - G[0][1] * R[1][c]) / det;
    P[N + c] = (-G[1][0] * R[0][c] + G[0][0] * R[1][c]) / det;
  }
  status = JN_OK;

cleanup:
  jn_dealloc(ctx, A);
  return status;
}

/* P_b, made on first use. */
static const double *projection(jn_from *r, int branch, const jn_nnm *nn) {
  for (int k = 0; k < r->np; k++)
    if (r->ps[k].branch == branch) return r->ps[k].P;
  void *items = r->ps;
  int room = jn_an_room(r->ctx, &items, &r->cap, r->np, sizeof *r->ps, 8);
  r->ps = items;
  if (room != JN_OK) return NULL;
  double *P = jn_calloc(r->ctx, 2 * (size_t)r->N, sizeof *P);
  if (!P) return NULL;
  if (make_projection(r->ctx, nn, r->N, P) != JN_OK) {
    jn_dealloc(r->ctx, P);
    r->failed = 1;
    return NULL;
  }
  r->ps[r->np++] = (proj){branch, P};
  return P;
}

static int rate(jn_from *r, double t, const double *w, int branch, double *wdot) {
  const jn_nnm *nn = jn_rom_manifold(r->rom, branch);
  const jn_system_desc *fd = jn_system_get_desc(r->forced);
  double y[JN_NNM_MAX_STATES], f[JN_NNM_MAX_STATES], f0[JN_NNM_MAX_STATES];
  const double *P = nn ? projection(r, branch, nn) : NULL;
  if (!P) return 1;
  jn_nnm_eval(nn, w, y);
  jn_nnm_master_rate(nn, w, wdot);
  if (fd->flow(t, y, f, branch, fd->user_data) != 0) return 1;
  jn_nnm_flow(nn, y, f0);
  for (int c = 0; c < r->N; c++) {
    double b = f[c] - f0[c];
    wdot[0] += P[c] * b;
    wdot[1] += P[r->N + c] * b;
  }
  return 0;
}

static int from_flow(double t, const double *w, double *wdot, int branch, void *ud) {
  return rate(ud, t, w, branch, wdot);
}

/* Central differences, as the free ROM's: it steers Newton and the variational equations of
 * a two-state system, where O(h^2) is far below the integration's tolerance. */
static int from_jac(double t, const double *w, double *val, int branch, void *ud) {
  jn_from *r = ud;
  const jn_nnm *nn = jn_rom_manifold(r->rom, branch);
  if (!nn) return 1;
  for (int b = 0; b < 2; b++) {
    double wp[2] = {w[0], w[1]}, wm[2] = {w[0], w[1]}, fp[2], fm[2];
    double h = 1e-7 * fmax(fabs(w[b]), b ? 1e-2 * jn_nnm_omega(nn, 0) : 1e-2);
    wp[b] += h;
    wm[b] -= h;
    if (rate(r, t, wp, branch, fp) != 0 || rate(r, t, wm, branch, fm) != 0) return 1;
    val[2 * b] = (fp[0] - fm[0]) / (2 * h);
    val[2 * b + 1] = (fp[1] - fm[1]) / (2 * h);
  }
  return 0;
}

static const jn_system_desc *rom_desc(const jn_from *r) {
  return jn_system_get_desc(jn_rom_system(r->rom));
}

static int from_guards(double t, const double *w, double *g, int branch, void *ud) {
  const jn_system_desc *d = rom_desc(ud);
  return d->guards(t, w, g, branch, d->user_data);
}

static int from_initial(double t, const double *w, int *branch, void *ud) {
  const jn_system_desc *d = rom_desc(ud);
  return d->initial_branch(t, w, branch, d->user_data);
}

void jn_from_free(jn_from *r) {
  if (!r) return;
  for (int k = 0; k < r->np; k++)
    jn_dealloc(r->ctx, r->ps[k].P);
  jn_dealloc(r->ctx, r->ps);
  jn_system_free(r->sys);
  jn_rom_free(r->rom);
  jn_dealloc(r->ctx, r);
}

int jn_from_create(jn_ctx *ctx, const jn_mech *m, const jn_system *forced, int nnm, int master,
                   int order, jn_from **out) {
  int status;
  *out = NULL;
  if (jn_mech_n_guards(m) > JN_BRANCH_MAX_BITS)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "frc --method rom: models with more than %d guards (wide branches): not yet",
                   JN_BRANCH_MAX_BITS);
  jn_from *r = jn_calloc(ctx, 1, sizeof *r);
  if (!r) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  r->ctx = ctx;
  r->m = m;
  r->forced = forced;
  r->N = 2 * jn_mech_ndof(m);
  if ((status = jn_rom_create(ctx, m, nnm, master, order, &r->rom)) != JN_OK) goto cleanup;
  const jn_system_desc *rd = rom_desc(r);
  jn_system_desc d = *rd;
  d.flow = from_flow;
  d.jac = from_jac;
  d.guards = rd->guards ? from_guards : NULL;
  d.initial_branch = rd->initial_branch ? from_initial : NULL;
  d.user_data = r;
  if (rd->guard_dirs || rd->transition || rd->reset) {
    status = jn_fail(ctx, JN_ERR_INTERNAL, "rom forcing: a ROM automaton with its own rule");
    goto cleanup;
  }
  status = jn_system_create(ctx, &d, &r->sys);

cleanup:
  if (status != JN_OK) {
    jn_from_free(r);
    r = NULL;
  }
  *out = r;
  return status;
}

const jn_system *jn_from_system(const jn_from *r) { return r->sys; }

int jn_from_lift(const jn_from *r, double t, const double *w, int branch, double *y, double *ydot) {
  const jn_nnm *nn = jn_rom_manifold(r->rom, branch);
  double dy[4 * JN_NNM_MAX_STATES], wdot[2];
  if (!nn) return 1;
  jn_nnm_eval_tangent(nn, w, y, dy);
  if (!ydot) return 0;
  if (rate((jn_from *)r, t, w, branch, wdot) != 0) return 1;
  for (int c = 0; c < r->N; c++)
    ydot[c] = dy[c] * wdot[0] + dy[r->N + c] * wdot[1];
  return 0;
}

double jn_from_defect(const jn_from *r, const double *w, int branch) {
  const jn_nnm *nn = jn_rom_manifold(r->rom, branch);
  double res[JN_NNM_MAX_STATES], y[JN_NNM_MAX_STATES];
  if (!nn) return INFINITY;
  double om = jn_nnm_omega(nn, 0), rr = 0.0, yy = 0.0;
  jn_nnm_residual(nn, w, res);
  jn_nnm_eval(nn, w, y);
  /* both in metres: the residual's rates over omega and omega^2, the state's velocities over
   * omega (jn_nnm_check's scaling), so the measure is the same at any amplitude and units */
  for (int c = 0, n = r->N / 2; c < r->N; c++) {
    double q = c < n ? res[c] / om : res[c] / (om * om), s = c < n ? y[c] : y[c] / om;
    rr += q * q;
    yy += s * s;
  }
  return yy > 0 ? sqrt(rr / yy) : 0.0;
}

int jn_from_project(const jn_from *r, const double *y, double *w) {
  int branch = jn_mech_n_guards(r->m) ? jn_mech_initial_branch(r->m, y) : 0;
  const jn_nnm *nn = branch >= 0 ? jn_rom_manifold(r->rom, branch) : NULL;
  const double *P = nn ? projection((jn_from *)r, branch, nn) : NULL;
  if (!P) return jn_fail(r->ctx, JN_ERR_SOLVER, "rom forcing: no manifold at the start");
  w[0] = w[1] = 0.0;
  for (int c = 0; c < r->N; c++) {
    w[0] += P[c] * y[c];
    w[1] += P[r->N + c] * y[c];
  }
  return JN_OK;
}
