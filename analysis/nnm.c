/* The Shaw-Pierre recursion and the evaluation of its manifolds. The solve runs in time scaled
 * by 1/|lambda| (velocities divided by |lambda|, each law rescaled to match), so that every
 * degree's linear system has O(1) entries and its rcond means something; the coefficients are
 * turned back into SI at the end. Degree 1 is the real invariant plane of the damped
 * eigenpair(s) written over the masters; at degree d the residual of the invariance equations
 * is computed with the degree-d slave terms still zero, by exact truncated-series arithmetic
 * on each element law, and the degree-d terms are the solution of L_d c = -R_d, L_d the
 * homological operator (the linear flow's Lie derivative along the master dynamics, minus the
 * linear flow, plus the coupling through the master forces). */
#include "jounce/nnm.h"
#include "jounce/limits.h"

#include "core/lapack.h"
#include <complex.h>
#include <math.h>
#include <string.h>

#include "analysis/internal.h"
#include "analysis/series.h"

struct jn_nnm {
  jn_an_nnm_head h; /* context, model, branch, n, order, series space, info */
  int dim;
  int num[2], master[2];
  int mc[4];    /* master state components: x_k1, x_k1', (x_k2, x_k2') */
  double omega; /* |lambda| of the first mode: the time scale */
  double lam_re[2], lam_im[2];
  double *coef; /* 2n x nmono, SI */
  double *rate; /* 2 dim x nmono, SI: the series of the reduced dynamics */
  double lin_res;
};

/* ---- the solver ------------------------------------------------------------------------- */

typedef struct {
  jn_nnm *o;
  int n, ns, nm2;      /* ndof, slave components, 2 dim */
  int *slave;          /* ns state components */
  double *A;           /* scaled linear state matrix, 2n x 2n column-major */
  double *S1;          /* 2n x nm2: the linear manifold */
  double *G;           /* nm2 x nm2: linear master dynamics (row-major [b][b']) */
  double *cpl;         /* nu x nu coupling [s][s'] of the unknowns */
  int nu;              /* unknown components per monomial: ns, or dim V less the masters' */
  double *U;           /* ns x nu [k][j]: their directions in the slaves (NULL: the slaves) */
  const jn_elaw *laws; /* per element, scaled (the front end's) */
  double *S, *F, *R;   /* 2n x nmono series (state, flow), ns x nmono residual */
  double *work, *t3;   /* 4 nmono for the flow series, nmono */
  double complex *eig; /* 2n eigenvalues of the linear flow, scaled, with the mode numbers */
  int *eig_num, n_eig;
} solver;

static void solver_free(jn_ctx *ctx, solver *s) {
  JN_AN_FREE(ctx, s->slave, s->A, s->S1, s->G, s->cpl, s->U, s->S, s->F, s->R, s->work, s->t3,
             s->eig, s->eig_num);
}

/* R_c = sum_b dS_c/dw_b F_mc[b] - F_c for the slave components, truncated at degree d. */
static void residual_series(solver *s, int d) {
  const jn_series_space *sp = &s->o->h.sp;
  const double *rate[4]; /* the masters' rates: their rows of F */
  jn_an_head_flow(&s->o->h, s->laws, s->S, s->F, s->work, d);
  for (int b = 0; b < s->nm2; b++)
    rate[b] = s->F + (size_t)s->o->mc[b] * (size_t)sp->nmono;
  jn_series_invariance(sp, s->S, s->F, s->ns, s->slave, s->nm2, rate, s->R, s->t3, d);
}

static double complex lam_scaled(const jn_nnm *o, int a) {
  return (o->lam_re[a] + I * o->lam_im[a]) / o->omega;
}

/* The nearest internal resonance at degree d: over the degree-d monomials of the complex
 * normal coordinates of the master modes (exponents read off the series table, which has the
 * same number of variables) and every slave eigenvalue mu. */
static void resonance(const solver *s, int d, jn_nnm_order_info *inf) {
  const jn_nnm *o = s->o;
  const jn_series_space *sp = &o->h.sp;
  inf->resonance = HUGE_VAL;
  for (int i = sp->deg_off[d]; i < sp->deg_off[d + 1]; i++) {
    double complex z = 0;
    int p = 0, q = 0;
    for (int a = 0; a < o->dim; a++) {
      int ea = jn_series_exp(sp, i, 2 * a), eb = jn_series_exp(sp, i, 2 * a + 1);
      z += (double)ea * lam_scaled(o, a) + (double)eb * conj(lam_scaled(o, a));
      p += ea;
      q += eb;
    }
    for (int j = 0; j < s->n_eig; j++)
      jn_an_note_resonance(inf, cabs(z - s->eig[j]), s->eig[j], s->eig_num[j], p, q);
  }
}

/* Assembles L_d (column-major), factors it, records rcond, and solves for the degree-d
 * terms of every slave component. */
static int solve_degree(solver *s, int d, jn_nnm_order_info *inf) {
  jn_nnm *o = s->o;
  const jn_series_space *sp = &o->h.sp;
  jn_ctx *ctx = o->h.ctx;
  int nm = sp->nmono, d0 = sp->deg_off[d], nd = sp->deg_off[d + 1] - d0, nv = sp->nvar;
  int N = s->nu * nd, status = JN_OK;
  size_t room = N > 0 ? (size_t)N : 1;
  double *L = jn_calloc(ctx, room * room, sizeof *L);
  double *rhs = jn_calloc(ctx, room, sizeof *rhs);
  lapack_int *piv = jn_calloc(ctx, room, sizeof *piv);
  if (!L || !rhs || !piv) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  residual_series(s, d);
  for (int k = 0; k < s->nu; k++) {
    for (int mu = 0; mu < nd; mu++) {
      int col = k * nd + mu, imu = d0 + mu;
      if (s->U) { /* the residual lies in V: its components along the unknowns' directions */
        double r = 0.0;
        for (int c = 0; c < s->ns; c++)
          r += s->U[c * s->nu + k] * s->R[(size_t)c * (size_t)nm + (size_t)imu];
        rhs[col] = -r;
      } else {
        rhs[col] = -s->R[(size_t)k * (size_t)nm + (size_t)imu];
      }
      /* the Lie derivative along the linear master dynamics */
      for (int b = 0; b < nv; b++) {
        int eb = jn_series_exp(sp, imu, b);
        if (!eb) continue;
        int lo = sp->down[imu * nv + b];
        for (int b2 = 0; b2 < nv; b2++) {
          double g = s->G[b * nv + b2];
          if (g == 0.0) continue;
          int nu = sp->up[lo * nv + b2] - d0;
          L[(size_t)col * (size_t)N + (size_t)(k * nd + nu)] += (double)eb * g;
        }
      }
      for (int k2 = 0; k2 < s->nu; k2++)
        L[(size_t)(k2 * nd + mu) * (size_t)N + (size_t)col] += s->cpl[k * s->nu + k2];
    }
  }
  /* no unknowns where the masters span V (one degree of freedom left by the sliding): the
   * plane is the whole motion, nothing to solve */
  lapack_int info = 0;
  double rcond = 1.0;
  if (N > 0) {
    double anorm = LAPACKE_dlange(LAPACK_COL_MAJOR, '1', N, N, L, N);
    rcond = 0.0;
    info = LAPACKE_dgetrf(LAPACK_COL_MAJOR, N, N, L, N, piv);
    if (info == 0) LAPACKE_dgecon(LAPACK_COL_MAJOR, '1', N, L, N, anorm, &rcond);
  }
  inf->degree = d;
  inf->n_unknowns = N;
  inf->rcond = rcond;
  resonance(s, d, inf);
  inf->warn = rcond < JN_NNM_RCOND_WARN || inf->resonance < JN_NNM_RESONANCE_WARN;
  if (info != 0) {
    status = jn_fail(ctx, JN_ERR_SOLVER,
                     "NNM series: the degree-%d system is singular (an exact internal "
                     "resonance, %d:%d with mode %d); ask for a two-mode manifold or a lower order",
                     d, inf->p, inf->q, inf->resonance_nnm);
    goto cleanup;
  }
  if (N > 0) LAPACKE_dgetrs(LAPACK_COL_MAJOR, 'N', N, 1, L, N, piv, rhs, N);
  for (int i = 0; i < N; i++)
    if (!isfinite(rhs[i])) {
      status = jn_fail(ctx, JN_ERR_SOLVER, "NNM series: degree %d gave a non-finite term", d);
      goto cleanup;
    }
  for (int k = 0; k < s->ns; k++)
    for (int mu = 0; mu < nd; mu++) {
      double v = 0.0;
      if (s->U)
        for (int j = 0; j < s->nu; j++)
          v += s->U[k * s->nu + j] * rhs[j * nd + mu];
      else
        v = rhs[k * nd + mu];
      s->S[(size_t)s->slave[k] * (size_t)nm + (size_t)(d0 + mu)] = v;
    }

cleanup:
  jn_dealloc(ctx, L);
  jn_dealloc(ctx, rhs);
  jn_dealloc(ctx, piv);
  return status;
}

/* The linear order: the real invariant plane(s) of the damped eigenpair(s), W (2n x 2 dim,
 * real and imaginary parts of the scaled state eigenvectors [phi; lambda phi / w]), written
 * over the masters: S1 = W R^-1 with R the master rows of W. */
static int linear_order(solver *s, const jn_modes *md) {
  jn_nnm *o = s->o;
  int n = s->n, N = 2 * n, nv = s->nm2;
  double W[JN_NNM_MAX_STATES * 4], Rm[16], Ri[16];
  lapack_int piv[4];
  for (int a = 0; a < o->dim; a++) {
    const double *pr = jn_modes_shape_re(md, o->num[a] - 1);
    const double *pi = jn_modes_shape_im(md, o->num[a] - 1);
    double complex lam = lam_scaled(o, a);
    for (int i = 0; i < n; i++) {
      double complex phi = pr[i] + I * pi[i], vel = lam * phi;
      W[(2 * a) * N + i] = creal(phi);
      W[(2 * a + 1) * N + i] = cimag(phi);
      W[(2 * a) * N + n + i] = creal(vel);
      W[(2 * a + 1) * N + n + i] = cimag(vel);
    }
  }
  for (int b = 0; b < nv; b++)
    for (int c = 0; c < nv; c++) {
      Rm[c * nv + b] = W[c * N + o->mc[b]];
      Ri[c * nv + b] = b == c ? 1.0 : 0.0;
    }
  double anorm = LAPACKE_dlange(LAPACK_COL_MAJOR, '1', nv, nv, Rm, nv), rc = 0.0;
  lapack_int info = LAPACKE_dgetrf(LAPACK_COL_MAJOR, nv, nv, Rm, nv, piv);
  if (info == 0) LAPACKE_dgecon(LAPACK_COL_MAJOR, '1', nv, Rm, nv, anorm, &rc);
  if (info != 0 || rc < 1e-8)
    return jn_fail(o->h.ctx, JN_ERR_INPUT,
                   "NNM %d: the master coordinate%s hardly move%s in the linear mode, so the "
                   "manifold is no graph over %s; choose another --master",
                   o->num[0], o->dim > 1 ? "s" : "", o->dim > 1 ? "" : "s",
                   o->dim > 1 ? "them" : "it");
  LAPACKE_dgetrs(LAPACK_COL_MAJOR, 'N', nv, nv, Rm, nv, piv, Ri, nv);
  /* S1 = W R^-1 */
  for (int c = 0; c < N; c++)
    for (int b = 0; b < nv; b++) {
      double sum = 0.0;
      for (int k = 0; k < nv; k++)
        sum += W[k * N + c] * Ri[b * nv + k];
      s->S1[b * N + c] = sum;
    }
  for (int b = 0; b < nv; b++) /* exactly the identity on the masters, not R R^-1 */
    for (int c = 0; c < nv; c++)
      s->S1[c * N + o->mc[b]] = b == c ? 1.0 : 0.0;
  /* G = A[mc rows] S1 */
  for (int b = 0; b < nv; b++)
    for (int b2 = 0; b2 < nv; b2++) {
      double sum = 0.0;
      for (int c = 0; c < N; c++)
        sum += s->A[c * N + o->mc[b]] * s->S1[b2 * N + c];
      s->G[b * nv + b2] = sum;
    }
  /* degree-1 residual S1 G - A S1 (zero for an exact eigenplane) */
  o->lin_res = 0.0;
  for (int c = 0; c < N; c++)
    for (int b2 = 0; b2 < nv; b2++) {
      double r = 0.0;
      for (int b = 0; b < nv; b++)
        r += s->S1[b * N + c] * s->G[b * nv + b2];
      for (int k = 0; k < N; k++)
        r -= s->A[k * N + c] * s->S1[b2 * N + k];
      o->lin_res = fmax(o->lin_res, fabs(r));
    }
  /* the coupling of degree-d terms through the master forces, and the linear flow */
  double *cpl = s->U ? s->cpl + s->nu * s->nu : s->cpl;
  for (int k = 0; k < s->ns; k++)
    for (int k2 = 0; k2 < s->ns; k2++) {
      int c = s->slave[k], c2 = s->slave[k2];
      double sum = -s->A[c2 * N + c];
      for (int b = 0; b < nv; b++)
        sum += s->S1[b * N + c] * s->A[c2 * N + o->mc[b]];
      cpl[k * s->ns + k2] = sum;
    }
  /* in V: U^T cpl U (cpl maps the slave part of V into itself) */
  for (int j = 0; s->U && j < s->nu; j++)
    for (int j2 = 0; j2 < s->nu; j2++) {
      double sum = 0.0;
      for (int k = 0; k < s->ns; k++)
        for (int k2 = 0; k2 < s->ns; k2++)
          sum += s->U[k * s->nu + j] * cpl[k * s->ns + k2] * s->U[k2 * s->nu + j2];
      s->cpl[j * s->nu + j2] = sum;
    }
  return JN_OK;
}

/* Where dampers slide, the unknowns of a monomial are the coordinates of its slave terms on
 * an orthonormal basis U of V with the masters' components zero (the terms of degree >= 2
 * of the graph): the null space of Rc and the master rows. A master combination that is one
 * of V's equations (a master that does not move in V) leaves no graph over it. */
static int sliding_unknowns(solver *s, const jn_an_front *f) {
  jn_nnm *o = s->o;
  int N = 2 * s->n, rows = f->nc + s->nm2, nu = N - rows, status = JN_OK;
  double *C = jn_calloc(s->o->h.ctx, (size_t)rows * (size_t)N, sizeof *C);
  double *Q = jn_calloc(s->o->h.ctx, (size_t)N * (size_t)(nu > 0 ? nu : 1), sizeof *Q);
  double *work = jn_calloc(s->o->h.ctx, (size_t)N * (size_t)(N + rows), sizeof *work);
  if (!C || !Q || !work) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  memcpy(C, f->Rc, (size_t)f->nc * (size_t)N * sizeof *C);
  for (int b = 0; b < s->nm2; b++)
    C[(size_t)(f->nc + b) * N + o->mc[b]] = 1.0;
  if (nu < 0 || jn_an_null_basis(C, rows, N, Q, work) != 0) {
    status = jn_fail(o->h.ctx, JN_ERR_INPUT,
                     "NNM %d: the master coordinate%s cannot move while the damper%s slide%s, so "
                     "the manifold is no graph over %s; choose another --master",
                     o->num[0], o->dim > 1 ? "s" : "", f->nc > 2 ? "s" : "", f->nc > 2 ? "" : "s",
                     o->dim > 1 ? "them" : "it");
    goto cleanup;
  }
  s->nu = nu;
  for (int k = 0; k < s->ns; k++)
    for (int j = 0; j < nu; j++)
      s->U[k * nu + j] = Q[(size_t)j * N + s->slave[k]];

cleanup:
  JN_AN_FREE(s->o->h.ctx, C, Q, work);
  return status;
}

static int solver_init(solver *s, jn_nnm *o, const jn_an_front *f) {
  jn_ctx *ctx = o->h.ctx;
  const jn_modes *md = f->md;
  int n = o->h.n, N = 2 * n, nm = o->h.sp.nmono;
  memset(s, 0, sizeof *s);
  s->o = o;
  s->n = n;
  s->nm2 = 2 * o->dim;
  s->ns = N - s->nm2;
  s->slave = jn_calloc(ctx, (size_t)N, sizeof *s->slave);
  s->A = jn_calloc(ctx, (size_t)(N * N), sizeof *s->A);
  s->S1 = jn_calloc(ctx, (size_t)(N * 4), sizeof *s->S1);
  s->G = jn_calloc(ctx, 16, sizeof *s->G);
  s->nu = s->ns;
  s->cpl = jn_calloc(ctx, (size_t)(2 * N * N), sizeof *s->cpl);
  if (f->slide && !(s->U = jn_calloc(ctx, (size_t)(N * N), sizeof *s->U))) return JN_ERR_NOMEM;
  s->S = jn_calloc(ctx, (size_t)N * (size_t)nm, sizeof *s->S);
  s->F = jn_calloc(ctx, (size_t)N * (size_t)nm, sizeof *s->F);
  s->R = jn_calloc(ctx, (size_t)N * (size_t)nm, sizeof *s->R);
  s->work = jn_calloc(ctx, (size_t)(4 * nm), sizeof(double));
  s->t3 = jn_calloc(ctx, (size_t)nm, sizeof(double));
  s->eig = jn_calloc(ctx, (size_t)N, sizeof *s->eig);
  s->eig_num = jn_calloc(ctx, (size_t)N, sizeof *s->eig_num);
  if (!s->slave || !s->A || !s->S1 || !s->G || !s->cpl || !s->S || !s->F || !s->R || !s->work ||
      !s->t3 || !s->eig || !s->eig_num)
    return JN_ERR_NOMEM;
  int k = 0;
  for (int c = 0; c < N; c++) {
    int is_master = 0;
    for (int b = 0; b < s->nm2; b++)
      is_master |= o->mc[b] == c;
    if (!is_master) s->slave[k++] = c;
  }
  /* scaled laws F(U, w Vh) / w^2 and the scaled linear state matrix they give */
  double w = o->omega;
  s->laws = f->laws;
  memcpy(s->A, f->A, (size_t)(N * N) * sizeof *s->A);
  /* slave eigenvalues: every linear mode of the branch except the masters' */
  s->n_eig = 0;
  for (int j = 0; j < jn_modes_count(md); j++) {
    int skip = 0;
    for (int a = 0; a < o->dim; a++)
      skip |= o->num[a] == j + 1;
    if (skip) continue;
    double re, im;
    jn_modes_eigenvalue(md, j, &re, &im);
    s->eig[s->n_eig] = (re + I * im) / w;
    s->eig_num[s->n_eig++] = j + 1;
    if (jn_modes_oscillatory(md, j)) {
      s->eig[s->n_eig] = (re - I * im) / w;
      s->eig_num[s->n_eig++] = j + 1;
    }
  }
  return JN_OK;
}

/* ---- creation --------------------------------------------------------------------------- */

void jn_nnm_free(jn_nnm *o) {
  if (!o) return;
  jn_ctx *ctx = o->h.ctx;
  jn_an_head_free(&o->h);
  JN_AN_FREE(ctx, o->coef, o->rate, o);
}

/* The default master of mode j: its largest shape component, skipping `taken`. */
static int dominant(const jn_modes *md, int j, int taken) {
  const double *pr = jn_modes_shape_re(md, j), *pi = jn_modes_shape_im(md, j);
  int best = -1;
  double bmax = -1.0;
  for (int i = 0; i < jn_modes_ndof(md); i++) {
    double a = hypot(pr[i], pi[i]);
    if (i != taken && a > bmax) {
      bmax = a;
      best = i;
    }
  }
  return best;
}

static int create(jn_ctx *ctx, const jn_mech *m, const jn_bits *bits, int dim, const int *nums,
                  const int *masters, int order, jn_nnm **out) {
  int n = jn_mech_ndof(m), status = JN_OK;
  jn_an_front f;
  jn_nnm *o = NULL;
  solver s;
  memset(&s, 0, sizeof s);
  *out = NULL;
  if (n <= dim) /* the graph needs slaves; the parametrisation does not */
    return jn_fail(ctx, JN_ERR_INPUT, "a %d-mode manifold of a %d-coordinate model has no slaves",
                   dim, n);
  if ((status = jn_an_front_init(ctx, m, bits, dim, nums, order, &f)) != JN_OK) return status;
  const jn_modes *md = f.md;
  if (!(o = jn_calloc(ctx, 1, sizeof *o))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  o->dim = dim;
  if ((status = jn_an_head_take(&o->h, ctx, n, order, &f)) != JN_OK) goto cleanup;
  for (int a = 0; a < dim; a++) {
    int j = nums[a] - 1;
    o->num[a] = nums[a];
    o->lam_re[a] = f.lam_re[a];
    o->lam_im[a] = f.lam_im[a];
    int k = masters[a];
    if (k < 0) k = dominant(md, j, a == 1 ? o->master[0] : -1);
    if (k < 0 || k >= n || (a == 1 && k == o->master[0])) {
      status = jn_fail(ctx, JN_ERR_INPUT, "master coordinate %d: out of range or repeated", k);
      goto cleanup;
    }
    o->master[a] = k;
    o->mc[2 * a] = k;
    o->mc[2 * a + 1] = n + k;
  }
  o->omega = hypot(o->lam_re[0], o->lam_im[0]);
  if (o->h.sp.nmono > JN_NNM_MAX_TERMS) {
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "order %d: %d series terms, at most %d (a pair manifold allows a lower order)",
                     order, o->h.sp.nmono, JN_NNM_MAX_TERMS);
    goto cleanup;
  }
  int nm = o->h.sp.nmono;
  o->coef = jn_calloc(ctx, (size_t)(2 * n) * (size_t)nm, sizeof *o->coef);
  o->rate = jn_calloc(ctx, (size_t)(2 * dim) * (size_t)nm, sizeof *o->rate);
  if (!o->coef || !o->rate) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  if ((status = solver_init(&s, o, &f)) != JN_OK) goto cleanup;
  if (f.slide && (status = sliding_unknowns(&s, &f)) != JN_OK) goto cleanup;
  if ((status = linear_order(&s, md)) != JN_OK) goto cleanup;
  int N = 2 * n;
  for (int c = 0; c < N; c++)
    for (int b = 0; b < 2 * dim; b++)
      s.S[(size_t)c * (size_t)nm + (size_t)o->h.sp.deg_off[1] + (size_t)b] = s.S1[b * N + c];
  for (int d = 2; d <= order; d++)
    if ((status = solve_degree(&s, d, &o->h.info[d])) != JN_OK) goto cleanup;
  /* the reduced dynamics as a series, and everything back to SI: a term with velocity
   * exponents summing to q carries w^-q, velocity rows one more w, rates of velocities w^2 */
  jn_an_head_flow(&o->h, s.laws, s.S, s.F, s.work, order);
  for (int t = 0; t < nm; t++) {
    int q = 0;
    for (int a = 0; a < dim; a++)
      q += jn_series_exp(&o->h.sp, t, 2 * a + 1);
    double sc = pow(o->omega, -(double)q);
    for (int c = 0; c < N; c++)
      o->coef[(size_t)c * (size_t)nm + (size_t)t] =
          s.S[(size_t)c * (size_t)nm + (size_t)t] * sc * (c >= n ? o->omega : 1.0);
    for (int b = 0; b < 2 * dim; b++)
      o->rate[(size_t)b * (size_t)nm + (size_t)t] =
          s.F[(size_t)o->mc[b] * (size_t)nm + (size_t)t] * sc * o->omega * (b % 2 ? o->omega : 1.0);
  }
  *out = o;
  o = NULL;

cleanup:
  if (status == JN_ERR_NOMEM) jn_fail(ctx, JN_ERR_NOMEM, "out of memory computing an NNM");
  solver_free(ctx, &s);
  jn_nnm_free(o);
  jn_an_front_free(ctx, &f);
  return status;
}

/* The int branch as a bit vector, then create. */
static int create_int(jn_ctx *ctx, const jn_mech *m, int branch, int dim, const int *nums,
                      const int *masters, int order, jn_nnm **out) {
  jn_bits *bits = jn_calloc(ctx, (size_t)jn_an_branch_words(m), sizeof *bits);
  *out = NULL;
  if (!bits) return JN_ERR_NOMEM;
  int status = jn_an_branch_bits(ctx, m, branch, bits);
  if (status == JN_OK) status = create(ctx, m, bits, dim, nums, masters, order, out);
  jn_dealloc(ctx, bits);
  return status;
}

int jn_nnm_create(jn_ctx *ctx, const jn_mech *m, int branch, int nnm, int master, int order,
                  jn_nnm **out) {
  return create_int(ctx, m, branch, 1, &nnm, &master, order, out);
}

int jn_nnm_create_pair(jn_ctx *ctx, const jn_mech *m, int branch, const int nnm[2],
                       const int master[2], int order, jn_nnm **out) {
  return create_int(ctx, m, branch, 2, nnm, master, order, out);
}

int jn_nnm_create_pair_bits(jn_ctx *ctx, const jn_mech *m, const jn_bits *branch, const int nnm[2],
                            const int master[2], int order, jn_nnm **out) {
  return create(ctx, m, branch, 2, nnm, master, order, out);
}

int jn_nnm_create_bits(jn_ctx *ctx, const jn_mech *m, const jn_bits *branch, int nnm, int master,
                       int order, jn_nnm **out) {
  return create(ctx, m, branch, 1, &nnm, &master, order, out);
}

/* ---- queries and evaluation ------------------------------------------------------------- */

int jn_nnm_ndof(const jn_nnm *o) { return o->h.n; }
int jn_nnm_dim(const jn_nnm *o) { return o->dim; }
int jn_nnm_order(const jn_nnm *o) { return o->h.order; }
int jn_nnm_branch(const jn_nnm *o) { return o->h.branch; }
const jn_bits *jn_nnm_branch_bits(const jn_nnm *o) { return o->h.bits; }
int jn_nnm_number(const jn_nnm *o, int a) { return o->num[a]; }
int jn_nnm_master(const jn_nnm *o, int a) { return o->master[a]; }
double jn_nnm_omega(const jn_nnm *o, int a) { return hypot(o->lam_re[a], o->lam_im[a]); }
void jn_nnm_lambda(const jn_nnm *o, int a, double *re, double *im) {
  *re = o->lam_re[a];
  *im = o->lam_im[a];
}
const jn_nnm_order_info *jn_nnm_info(const jn_nnm *o, int d) {
  return (d >= 2 && d <= o->h.order) ? &o->h.info[d] : NULL;
}
double jn_nnm_linear_residual(const jn_nnm *o) { return o->lin_res; }
int jn_nnm_n_terms(const jn_nnm *o) { return o->h.sp.nmono; }
void jn_nnm_term_exps(const jn_nnm *o, int t, int *exps) {
  for (int a = 0; a < o->h.sp.nvar; a++)
    exps[a] = jn_series_exp(&o->h.sp, t, a);
}
double jn_nnm_coef(const jn_nnm *o, int c, int t) {
  return o->coef[(size_t)c * (size_t)o->h.sp.nmono + (size_t)t];
}

void jn_nnm_eval(const jn_nnm *o, const double *w, double *y) {
  double mono[JN_NNM_MAX_TERMS];
  int nm = o->h.sp.nmono;
  jn_series_monomials(&o->h.sp, w, mono);
  for (int c = 0; c < 2 * o->h.n; c++) {
    const double *a = o->coef + (size_t)c * (size_t)nm;
    double sum = 0.0;
    for (int t = nm - 1; t >= 0; t--)
      sum += a[t] * mono[t];
    y[c] = sum;
  }
  for (int b = 0; b < 2 * o->dim; b++)
    y[o->mc[b]] = w[b];
}

void jn_nnm_eval_tangent(const jn_nnm *o, const double *w, double *y, double *dy) {
  double mono[JN_NNM_MAX_TERMS];
  const jn_series_space *sp = &o->h.sp;
  int nm = sp->nmono, nv = sp->nvar, N = 2 * o->h.n;
  jn_series_monomials(sp, w, mono);
  jn_nnm_eval(o, w, y);
  memset(dy, 0, (size_t)(N * nv) * sizeof *dy);
  for (int t = 1; t < nm; t++)
    for (int b = 0; b < nv; b++) {
      int lo = sp->down[t * nv + b];
      if (lo < 0) continue;
      double dm = (double)sp->ex[t * nv + b] * mono[lo];
      for (int c = 0; c < N; c++)
        dy[b * N + c] += o->coef[(size_t)c * (size_t)nm + (size_t)t] * dm;
    }
  for (int b = 0; b < nv; b++)
    for (int b2 = 0; b2 < nv; b2++)
      dy[b2 * N + o->mc[b]] = b == b2 ? 1.0 : 0.0;
}

void jn_nnm_flow(const jn_nnm *o, const double *y, double *ydot) {
  jn_mech_flow_bits(o->h.mech, y, o->h.bits, ydot);
}

void jn_nnm_flow_jacobian(const jn_nnm *o, const double *y, double *J) {
  int n = o->h.n, N = 2 * n;
  jn_kernel_jacobian(o->h.mech, y, o->h.bits, J);
  /* the sliding flow's accelerations are P a (P linear and constant): so is its Jacobian */
  for (int c = 0; o->h.slide && c < N; c++)
    jn_an_slide_project(o->h.mech, o->h.slide, J + (size_t)c * N + n, 1);
}

void jn_nnm_master_rate(const jn_nnm *o, const double *w, double *wdot) {
  double y[JN_NNM_MAX_STATES], f[JN_NNM_MAX_STATES];
  jn_nnm_eval(o, w, y);
  jn_nnm_flow(o, y, f);
  for (int b = 0; b < 2 * o->dim; b++)
    wdot[b] = f[o->mc[b]];
}

void jn_nnm_master_rate_series(const jn_nnm *o, const double *w, double *wdot) {
  double mono[JN_NNM_MAX_TERMS];
  int nm = o->h.sp.nmono;
  jn_series_monomials(&o->h.sp, w, mono);
  for (int b = 0; b < 2 * o->dim; b++) {
    double sum = 0.0;
    for (int t = nm - 1; t >= 0; t--)
      sum += o->rate[(size_t)b * (size_t)nm + (size_t)t] * mono[t];
    wdot[b] = sum;
  }
}

void jn_nnm_residual(const jn_nnm *o, const double *w, double *r) {
  double y[JN_NNM_MAX_STATES], f[JN_NNM_MAX_STATES], dy[JN_NNM_MAX_STATES * 4], wdot[4];
  int N = 2 * o->h.n, nv = 2 * o->dim;
  jn_nnm_eval_tangent(o, w, y, dy);
  jn_nnm_flow(o, y, f);
  for (int b = 0; b < nv; b++)
    wdot[b] = f[o->mc[b]];
  for (int c = 0; c < N; c++) {
    double sum = -f[c];
    for (int b = 0; b < nv; b++)
      sum += dy[b * N + c] * wdot[b];
    r[c] = sum;
  }
  for (int b = 0; b < nv; b++)
    r[o->mc[b]] = 0.0;
}

void jn_nnm_masters(const jn_nnm *o, const double *y, double *w) {
  for (int b = 0; b < 2 * o->dim; b++)
    w[b] = y[o->mc[b]];
}

double jn_nnm_deviation(const jn_nnm *o, const double *y, double *r) {
  double w[4], ym[JN_NNM_MAX_STATES];
  jn_nnm_masters(o, y, w);
  jn_nnm_eval(o, w, ym);
  return jn_an_deviation(o->h.n, o->omega, y, ym, -1, r);
}
