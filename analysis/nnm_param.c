/* The parametrisation method for one damped eigenpair: the solve of the invariance equation
 * DW(z) R(z) = F(W(z)) degree by degree in the complex normal coordinates (z, conj z), the
 * evaluation of W and R, the inversion of the master values (z from (u, v)) and the backbone
 * that the normal form gives. The solve runs in time scaled by 1/|lambda| like the graph
 * method (analysis/nnm.c), and the forces are composed with the series exactly, on the
 * monomial tables of analysis/series.c with complex coefficients. At degree d every monomial
 * z^p conj(z)^q is its own small complex system (the linear part of the invariance equation
 * does not mix monomials in eigen-coordinates):
 *   (s I - A) W_pq + phi R_pq + conj(phi) R'_pq = -E_pq,   s = p lambda + q conj(lambda),
 * E_pq the degree-d part of DW R - F(W) with the degree-d unknowns zero, R_pq kept only where
 * the style says, and each kept R bordered by the condition that W_pq has no component along
 * its eigenvector. Only p >= q is solved; p < q are the conjugates (W is real). */
#include "jounce/nnm_param.h"
#include "jounce/limits.h"

#include "core/lapack.h"
#include <complex.h>
#include <math.h>
#include <string.h>

#include "analysis/internal.h"
#include "analysis/series.h"

struct jn_nnm_param {
  jn_an_nnm_head h; /* context, model, branch, n, order, series space, info */
  int num, master;
  jn_param_style style;
  double omega, lam_re, lam_im;
  int *mirror;       /* nmono: the index of z^q conj(z)^p for z^p conj(z)^q */
  double complex *W; /* 2n x nmono, SI */
  double complex *R; /* nmono, SI (1/s): z' */
};

const char *jn_param_style_name(jn_param_style style) {
  return style == JN_PARAM_GRAPH_STYLE ? "graph" : "normal-form";
}

int jn_param_style_from_name(const char *name, jn_param_style *out) {
  if (strcmp(name, "normal-form") == 0)
    *out = JN_PARAM_NORMAL_FORM;
  else if (strcmp(name, "graph") == 0)
    *out = JN_PARAM_GRAPH_STYLE;
  else
    return JN_ERR_INPUT;
  return JN_OK;
}

/* ---- the solver ------------------------------------------------------------------------- */

typedef struct {
  jn_nnm_param *o;
  int n, N, nm;
  int Nr;                        /* the dimension solved in: N, or dim V where dampers slide */
  const double *T;               /* N x Nr: V's basis (the front's), NULL: the whole space */
  double *A;                     /* scaled real state matrix, Nr x Nr column-major (on V) */
  double complex *phr;           /* phi on V's basis (phi itself without T) */
  const jn_elaw *laws;           /* per element, scaled (the front end's) */
  double complex lam, *phi, *l1; /* scaled eigenvalue, right eigenvector (N), left (Nr, row) */
  double complex *eig;           /* N eigenvalues of A (scaled) ... */
  int *eig_num;                  /* ... and the mode number of each */
  double complex *W, *R1, *R2, *F, *E, *work, *t1; /* work: 4 nmono for the flow series */
} solver;

static void solver_free(jn_ctx *ctx, solver *s) {
  JN_AN_FREE(ctx, s->A, s->phi, s->T ? s->phr : NULL, s->l1, s->eig, s->eig_num, s->W, s->R1, s->R2,
             s->F, s->E, s->work, s->t1);
}

/* E = DW R - F(W) truncated at degree d (R2, the rate of conj z, from R1 by symmetry). */
static void error_series(solver *s, int d) {
  const jn_series_space *sp = &s->o->h.sp;
  const double complex *rate[2] = {s->R1, s->R2};
  for (int t = 0; t < s->nm; t++)
    s->R2[t] = conj(s->R1[s->o->mirror[t]]);
  jn_an_head_cflow(&s->o->h, s->laws, s->W, s->F, s->work, d);
  jn_cseries_invariance(sp, s->W, s->F, s->N, NULL, 2, rate, s->E, s->t1, d);
}

/* The bordered system of monomial t (p >= q): unknowns W_pq, then R_pq if kept1, then the
 * conj(z) rate R'_pq if kept2; the resonance and rcond go into inf. */
static int solve_monomial(solver *s, int t, int p, int q, jn_nnm_order_info *inf) {
  jn_nnm_param *o = s->o;
  jn_ctx *ctx = o->h.ctx;
  int N = s->Nr, nm = s->nm, status = JN_OK;
  int kept1 = o->style == JN_PARAM_GRAPH_STYLE || p - q == 1;
  int kept2 = o->style == JN_PARAM_GRAPH_STYLE;
  int Ns = N + kept1 + kept2;
  double complex sv = (double)p * s->lam + (double)q * conj(s->lam);
  double complex *M = jn_calloc(ctx, (size_t)Ns * (size_t)Ns, sizeof *M);
  double complex *x = jn_calloc(ctx, (size_t)Ns, sizeof *x);
  lapack_int *piv = jn_calloc(ctx, (size_t)Ns, sizeof *piv);
  if (!M || !x || !piv) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  for (int j = 0; j < N; j++) {
    for (int i = 0; i < N; i++)
      M[(size_t)j * (size_t)Ns + (size_t)i] = -s->A[j * N + i];
    M[(size_t)j * (size_t)Ns + (size_t)j] += sv;
  }
  int b = N;
  if (kept1) {
    for (int i = 0; i < N; i++) {
      M[(size_t)b * (size_t)Ns + (size_t)i] = s->phr[i];
      M[(size_t)i * (size_t)Ns + (size_t)b] = s->l1[i];
    }
    b++;
  }
  if (kept2)
    for (int i = 0; i < N; i++) {
      M[(size_t)b * (size_t)Ns + (size_t)i] = conj(s->phr[i]);
      M[(size_t)i * (size_t)Ns + (size_t)b] = conj(s->l1[i]);
    }
  for (int i = 0; i < N; i++) { /* on V: the error's coordinates (it lies in V) */
    double complex e = 0.0;
    if (s->T)
      for (int c = 0; c < s->N; c++)
        e += s->T[(size_t)i * s->N + c] * s->E[(size_t)c * (size_t)nm + (size_t)t];
    else
      e = s->E[(size_t)i * (size_t)nm + (size_t)t];
    x[i] = -e;
  }
  /* the outer resonances: eigenvalues the kept rates do not absorb */
  for (int j = 0; j < N; j++) {
    int own = cabs(s->eig[j] - s->lam) < 1e-12, own_c = cabs(s->eig[j] - conj(s->lam)) < 1e-12;
    if ((own && kept1) || (own_c && kept2)) continue;
    jn_an_note_resonance(inf, cabs(sv - s->eig[j]), s->eig[j], s->eig_num[j], p, q);
  }
  double anorm = LAPACKE_zlange(LAPACK_COL_MAJOR, '1', Ns, Ns, M, Ns), rcond = 0.0;
  lapack_int info = LAPACKE_zgetrf(LAPACK_COL_MAJOR, Ns, Ns, M, Ns, piv);
  if (info == 0) LAPACKE_zgecon(LAPACK_COL_MAJOR, '1', Ns, M, Ns, anorm, &rcond);
  inf->rcond = fmin(inf->rcond, rcond);
  inf->n_unknowns += Ns;
  if (info != 0) {
    status = jn_fail(ctx, JN_ERR_SOLVER,
                     "parametrisation: the system of z^%d conj(z)^%d is singular (an exact "
                     "resonance with mode %d); lower the order",
                     p, q, inf->resonance_nnm);
    goto cleanup;
  }
  LAPACKE_zgetrs(LAPACK_COL_MAJOR, 'N', Ns, 1, M, Ns, piv, x, Ns);
  for (int i = 0; i < Ns; i++)
    if (!isfinite(creal(x[i])) || !isfinite(cimag(x[i]))) {
      status = jn_fail(ctx, JN_ERR_SOLVER,
                       "parametrisation: z^%d conj(z)^%d gave a non-finite "
                       "term",
                       p, q);
      goto cleanup;
    }
  int tm = o->mirror[t];
  for (int c = 0; c < s->N; c++) {
    double complex v = 0.0;
    if (s->T)
      for (int i = 0; i < N; i++)
        v += s->T[(size_t)i * s->N + c] * x[i];
    else
      v = x[c];
    if (tm == t) v = creal(v); /* z^p conj(z)^p: a real coefficient, exactly */
    s->W[(size_t)c * (size_t)nm + (size_t)t] = v;
    s->W[(size_t)c * (size_t)nm + (size_t)tm] = conj(v);
  }
  double complex r1 = kept1 ? x[N] : 0.0, r2 = kept2 ? x[N + kept1] : 0.0;
  if (tm == t) {
    s->R1[t] = 0.5 * (r1 + conj(r2)); /* the two are conjugate up to rounding */
  } else {
    s->R1[t] = r1;
    s->R1[tm] = conj(r2);
  }

cleanup:
  jn_dealloc(ctx, M);
  jn_dealloc(ctx, x);
  jn_dealloc(ctx, piv);
  return status;
}

static int solve_degree(solver *s, int d, jn_nnm_order_info *inf) {
  const jn_series_space *sp = &s->o->h.sp;
  int status = JN_OK;
  memset(inf, 0, sizeof *inf);
  inf->degree = d;
  inf->rcond = HUGE_VAL;
  inf->resonance = HUGE_VAL;
  error_series(s, d);
  for (int t = sp->deg_off[d]; t < sp->deg_off[d + 1] && status == JN_OK; t++) {
    int p = jn_series_exp(sp, t, 0), q = jn_series_exp(sp, t, 1);
    if (p >= q) status = solve_monomial(s, t, p, q, inf);
  }
  inf->resonance /= cabs(s->lam); /* |lambda| is 1 in scaled time; kept for clarity */
  inf->warn = inf->rcond < JN_NNM_RCOND_WARN || inf->resonance < JN_NNM_RESONANCE_WARN;
  return status;
}

/* Scaled laws, the scaled state matrix, and its eigen-decomposition: the master pair's right
 * eigenvector phi (normalised so that the master component is 1/2: u = Re z at degree 1), the
 * left eigenvector l1 (l1 A = lambda l1, l1 phi = 1), and every eigenvalue with the number of
 * its mode (matched to jn_modes, so the numbering is the library's). */
static int solver_init(solver *s, jn_nnm_param *o, const jn_an_front *f) {
  jn_ctx *ctx = o->h.ctx;
  const jn_modes *md = f->md;
  int n = o->h.n, N = 2 * n, nm = o->h.sp.nmono, status = JN_OK;
  memset(s, 0, sizeof *s);
  s->o = o;
  s->n = n;
  s->N = N;
  s->nm = nm;
  s->T = f->T;
  int R = s->Nr = f->T ? f->nr : N;
  s->A = jn_calloc(ctx, (size_t)(R * R), sizeof *s->A);
  s->phi = jn_calloc(ctx, (size_t)N, sizeof *s->phi);
  s->phr = f->T ? jn_calloc(ctx, (size_t)R, sizeof *s->phr) : s->phi;
  s->l1 = jn_calloc(ctx, (size_t)R, sizeof *s->l1);
  s->eig = jn_calloc(ctx, (size_t)R, sizeof *s->eig);
  s->eig_num = jn_calloc(ctx, (size_t)R, sizeof *s->eig_num);
  s->W = jn_calloc(ctx, (size_t)N * (size_t)nm, sizeof *s->W);
  s->F = jn_calloc(ctx, (size_t)N * (size_t)nm, sizeof *s->F);
  s->E = jn_calloc(ctx, (size_t)N * (size_t)nm, sizeof *s->E);
  s->R1 = jn_calloc(ctx, (size_t)nm, sizeof *s->R1);
  s->R2 = jn_calloc(ctx, (size_t)nm, sizeof *s->R2);
  s->work = jn_calloc(ctx, (size_t)(4 * nm), sizeof *s->work);
  s->t1 = jn_calloc(ctx, (size_t)nm, sizeof *s->t1);
  double *Ac = jn_calloc(ctx, (size_t)(R * R), sizeof *Ac);
  double *VL = jn_calloc(ctx, (size_t)(R * R), sizeof *VL);
  double *VR = jn_calloc(ctx, (size_t)(R * R), sizeof *VR);
  double *wr = jn_calloc(ctx, (size_t)R, sizeof *wr), *wi = jn_calloc(ctx, (size_t)R, sizeof *wi);
  if (!s->A || !s->phi || !s->phr || !s->l1 || !s->eig || !s->eig_num || !s->W || !s->F || !s->E ||
      !s->R1 || !s->R2 || !s->work || !s->t1 || !Ac || !VL || !VR || !wr || !wi) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  double w = o->omega;
  s->laws = f->laws;
  if (f->T) { /* T^T A T: A maps V into itself, so A T = T (T^T A T) */
    for (int j = 0; j < R; j++)
      for (int i = 0; i < R; i++) {
        double sum = 0.0;
        for (int c = 0; c < N; c++)
          for (int k = 0; k < N; k++)
            sum += f->T[(size_t)i * N + c] * f->A[(size_t)k * N + c] * f->T[(size_t)j * N + k];
        s->A[(size_t)j * R + i] = sum;
      }
  } else {
    memcpy(s->A, f->A, (size_t)(N * N) * sizeof *s->A);
  }
  memcpy(Ac, s->A, (size_t)(R * R) * sizeof *Ac);
  if (LAPACKE_dgeev(LAPACK_COL_MAJOR, 'V', 'V', R, Ac, R, wr, wi, VL, R, VR, R) != 0) {
    status = jn_fail(ctx, JN_ERR_SOLVER, "parametrisation: the eigenproblem of branch %d failed",
                     o->h.branch);
    goto cleanup;
  }
  double complex lam_m = (o->lam_re + I * o->lam_im) / w;
  int jm = -1;
  for (int j = 0; j < R; j++) {
    s->eig[j] = wr[j] + I * wi[j];
    if (wi[j] > 0 && (jm < 0 || cabs(s->eig[j] - lam_m) < cabs(s->eig[jm] - lam_m))) jm = j;
    double best = HUGE_VAL;
    for (int k = 0; k < jn_modes_count(md); k++) {
      double re, im;
      jn_modes_eigenvalue(md, k, &re, &im);
      double dist = fmin(cabs(s->eig[j] - (re + I * im) / w), cabs(s->eig[j] - (re - I * im) / w));
      if (dist < best) best = dist, s->eig_num[j] = k + 1;
    }
  }
  if (jm < 0 || cabs(s->eig[jm] - lam_m) > 1e-8) {
    status =
        jn_fail(ctx, JN_ERR_INTERNAL, "parametrisation: the eigenvalue of NNM %d is lost", o->num);
    goto cleanup;
  }
  s->lam = s->eig[jm];
  for (int i = 0; i < R; i++) {
    s->phr[i] = VR[jm * R + i] + I * VR[(jm + 1) * R + i];
    s->l1[i] = VL[jm * R + i] - I * VL[(jm + 1) * R + i]; /* u^H: a row */
  }
  for (int c = 0; f->T && c < N; c++) { /* phi = T phr */
    double complex v = 0.0;
    for (int i = 0; i < R; i++)
      v += f->T[(size_t)i * N + c] * s->phr[i];
    s->phi[c] = v;
  }
  double pmax = 0.0;
  for (int i = 0; i < n; i++)
    pmax = fmax(pmax, cabs(s->phi[i]));
  double complex pk = s->phi[o->master];
  if (!(cabs(pk) > 1e-8 * pmax)) {
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "NNM %d: the master coordinate hardly moves in the linear mode, so it cannot "
                     "normalise z; choose another --master",
                     o->num);
    goto cleanup;
  }
  double complex lp = 0.0;
  for (int i = 0; f->T && i < N; i++)
    s->phi[i] /= 2.0 * pk;
  for (int i = 0; i < R; i++)
    s->phr[i] /= 2.0 * pk;
  for (int i = 0; i < R; i++)
    lp += s->l1[i] * s->phr[i];
  for (int i = 0; i < R; i++)
    s->l1[i] /= lp;

cleanup:
  JN_AN_FREE(ctx, Ac, VL, VR, wr, wi);
  return status;
}

/* ---- creation --------------------------------------------------------------------------- */

void jn_nnm_param_free(jn_nnm_param *o) {
  if (!o) return;
  jn_ctx *ctx = o->h.ctx;
  jn_an_head_free(&o->h);
  JN_AN_FREE(ctx, o->mirror, o->W, o->R, o);
}

int jn_nnm_param_create_bits(jn_ctx *ctx, const jn_mech *m, const jn_bits *branch, int nnm,
                             int master, int order, jn_param_style style, jn_nnm_param **out) {
  int n = jn_mech_ndof(m), status = JN_OK;
  jn_an_front f;
  jn_nnm_param *o = NULL;
  solver s;
  memset(&s, 0, sizeof s);
  memset(&f, 0, sizeof f);
  *out = NULL;
  if (style != JN_PARAM_NORMAL_FORM && style != JN_PARAM_GRAPH_STYLE)
    return jn_fail(ctx, JN_ERR_INPUT, "parametrisation style %d: unknown", (int)style);
  if ((status = jn_an_front_init(ctx, m, branch, 1, &nnm, order, &f)) != JN_OK) return status;
  if (!(o = jn_calloc(ctx, 1, sizeof *o))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  if ((status = jn_an_head_take(&o->h, ctx, n, order, &f)) != JN_OK) goto cleanup;
  o->num = nnm;
  o->style = style;
  o->lam_re = f.lam_re[0];
  o->lam_im = f.lam_im[0];
  o->omega = f.omega;
  o->master = master >= 0 ? master : jn_modes_dominant(f.md, nnm - 1);
  if (o->master < 0 || o->master >= n) {
    status =
        jn_fail(ctx, JN_ERR_INPUT, "master coordinate %d: out of range 0 .. %d", o->master, n - 1);
    goto cleanup;
  }
  int nm = o->h.sp.nmono, N = 2 * n;
  o->mirror = jn_calloc(ctx, (size_t)nm, sizeof *o->mirror);
  o->W = jn_calloc(ctx, (size_t)N * (size_t)nm, sizeof *o->W);
  o->R = jn_calloc(ctx, (size_t)nm, sizeof *o->R);
  if (!o->mirror || !o->W || !o->R) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  for (int t = 0; t < nm; t++) {
    int e[2] = {jn_series_exp(&o->h.sp, t, 1), jn_series_exp(&o->h.sp, t, 0)};
    o->mirror[t] = jn_series_index(&o->h.sp, e);
  }
  if ((status = solver_init(&s, o, &f)) != JN_OK) goto cleanup;
  int t10 = o->h.sp.deg_off[1], t01 = o->mirror[t10];
  for (int c = 0; c < N; c++) {
    s.W[(size_t)c * (size_t)nm + (size_t)t10] = s.phi[c];
    s.W[(size_t)c * (size_t)nm + (size_t)t01] = conj(s.phi[c]);
  }
  s.R1[t10] = s.lam;
  for (int d = 2; d <= order; d++)
    if ((status = solve_degree(&s, d, &o->h.info[d])) != JN_OK) goto cleanup;
  /* back to SI: z keeps the master's unit, only time is scaled */
  for (int c = 0; c < N; c++)
    for (int t = 0; t < nm; t++)
      o->W[(size_t)c * (size_t)nm + (size_t)t] =
          s.W[(size_t)c * (size_t)nm + (size_t)t] * (c >= n ? o->omega : 1.0);
  for (int t = 0; t < nm; t++)
    o->R[t] = s.R1[t] * o->omega;
  *out = o;
  o = NULL;

cleanup:
  if (status == JN_ERR_NOMEM) jn_fail(ctx, JN_ERR_NOMEM, "out of memory computing an NNM");
  solver_free(ctx, &s);
  jn_nnm_param_free(o);
  jn_an_front_free(ctx, &f);
  return status;
}

int jn_nnm_param_create(jn_ctx *ctx, const jn_mech *m, int branch, int nnm, int master, int order,
                        jn_param_style style, jn_nnm_param **out) {
  jn_bits *bits = jn_calloc(ctx, (size_t)jn_an_branch_words(m), sizeof *bits);
  *out = NULL;
  if (!bits) return JN_ERR_NOMEM;
  int status = jn_an_branch_bits(ctx, m, branch, bits);
  if (status == JN_OK)
    status = jn_nnm_param_create_bits(ctx, m, bits, nnm, master, order, style, out);
  jn_dealloc(ctx, bits);
  return status;
}

/* ---- queries and evaluation ------------------------------------------------------------- */

int jn_nnm_param_ndof(const jn_nnm_param *o) { return o->h.n; }
int jn_nnm_param_order(const jn_nnm_param *o) { return o->h.order; }
int jn_nnm_param_branch(const jn_nnm_param *o) { return o->h.branch; }
int jn_nnm_param_number(const jn_nnm_param *o) { return o->num; }
int jn_nnm_param_master(const jn_nnm_param *o) { return o->master; }
const jn_mech *jn_nnm_param_mech(const jn_nnm_param *o) { return o->h.mech; }
jn_param_style jn_nnm_param_style(const jn_nnm_param *o) { return o->style; }
double jn_nnm_param_omega(const jn_nnm_param *o) { return o->omega; }
void jn_nnm_param_lambda(const jn_nnm_param *o, double *re, double *im) {
  *re = o->lam_re;
  *im = o->lam_im;
}
const jn_nnm_order_info *jn_nnm_param_info(const jn_nnm_param *o, int d) {
  return (d >= 2 && d <= o->h.order) ? &o->h.info[d] : NULL;
}
int jn_nnm_param_n_terms(const jn_nnm_param *o) { return o->h.sp.nmono; }
void jn_nnm_param_term_exps(const jn_nnm_param *o, int t, int *exps) {
  exps[0] = jn_series_exp(&o->h.sp, t, 0);
  exps[1] = jn_series_exp(&o->h.sp, t, 1);
}
void jn_nnm_param_w_coef(const jn_nnm_param *o, int c, int t, double *re, double *im) {
  double complex v = o->W[(size_t)c * (size_t)o->h.sp.nmono + (size_t)t];
  *re = creal(v);
  *im = cimag(v);
}
void jn_nnm_param_r_coef(const jn_nnm_param *o, int t, double *re, double *im) {
  *re = creal(o->R[t]);
  *im = cimag(o->R[t]);
}

static void monomials(const jn_nnm_param *o, const double *xi, double complex *mono) {
  double complex w[2] = {xi[0] + I * xi[1], xi[0] - I * xi[1]};
  jn_cseries_monomials(&o->h.sp, w, mono);
}

void jn_nnm_param_eval(const jn_nnm_param *o, const double *xi, double *y) {
  double complex mono[JN_NNM_MAX_TERMS];
  int nm = o->h.sp.nmono;
  monomials(o, xi, mono);
  for (int c = 0; c < 2 * o->h.n; c++) {
    const double complex *a = o->W + (size_t)c * (size_t)nm;
    double complex sum = 0.0;
    for (int t = nm - 1; t >= 0; t--)
      sum += a[t] * mono[t];
    y[c] = creal(sum);
  }
}

void jn_nnm_param_eval_tangent(const jn_nnm_param *o, const double *xi, double *y, double *dy) {
  double complex mono[JN_NNM_MAX_TERMS];
  const jn_series_space *sp = &o->h.sp;
  int nm = sp->nmono, N = 2 * o->h.n;
  monomials(o, xi, mono);
  for (int c = 0; c < N; c++) {
    const double complex *a = o->W + (size_t)c * (size_t)nm;
    double complex sum = 0.0, d1 = 0.0, d2 = 0.0;
    for (int t = nm - 1; t >= 0; t--) {
      sum += a[t] * mono[t];
      int lo1 = sp->down[2 * t], lo2 = sp->down[2 * t + 1];
      if (lo1 >= 0) d1 += a[t] * (double)sp->ex[2 * t] * mono[lo1];
      if (lo2 >= 0) d2 += a[t] * (double)sp->ex[2 * t + 1] * mono[lo2];
    }
    y[c] = creal(sum);
    dy[c] = creal(d1 + d2);      /* d/d Re z */
    dy[N + c] = -cimag(d1 - d2); /* d/d Im z = Re(i (d1 - d2)) */
  }
}

void jn_nnm_param_rate(const jn_nnm_param *o, const double *xi, double *xidot) {
  double complex mono[JN_NNM_MAX_TERMS], sum = 0.0;
  monomials(o, xi, mono);
  for (int t = o->h.sp.nmono - 1; t >= 0; t--)
    sum += o->R[t] * mono[t];
  xidot[0] = creal(sum);
  xidot[1] = cimag(sum);
}

void jn_nnm_param_flow(const jn_nnm_param *o, const double *y, double *ydot) {
  jn_mech_flow_bits(o->h.mech, y, o->h.bits, ydot);
}

void jn_nnm_param_residual(const jn_nnm_param *o, const double *xi, double *r) {
  double y[JN_NNM_MAX_STATES], dy[2 * JN_NNM_MAX_STATES], f[JN_NNM_MAX_STATES], xd[2];
  int N = 2 * o->h.n;
  jn_nnm_param_eval_tangent(o, xi, y, dy);
  jn_nnm_param_rate(o, xi, xd);
  jn_nnm_param_flow(o, y, f);
  for (int c = 0; c < N; c++)
    r[c] = dy[c] * xd[0] + dy[N + c] * xd[1] - f[c];
}

void jn_nnm_param_residual_graph(const jn_nnm_param *o, const double *xi, double *r) {
  double y[JN_NNM_MAX_STATES], dy[2 * JN_NNM_MAX_STATES], f[JN_NNM_MAX_STATES];
  int N = 2 * o->h.n, k = o->master, kv = o->h.n + o->master;
  jn_nnm_param_eval_tangent(o, xi, y, dy);
  jn_nnm_param_flow(o, y, f);
  /* the tangent vector with the master rates of F: solve the 2x2 master rows */
  double a = dy[k], b = dy[N + k], c = dy[kv], d = dy[N + kv], det = a * d - b * c;
  double x0 = (d * f[k] - b * f[kv]) / det, x1 = (a * f[kv] - c * f[k]) / det;
  for (int i = 0; i < N; i++)
    r[i] = dy[i] * x0 + dy[N + i] * x1 - f[i];
  r[k] = r[kv] = 0.0;
}

int jn_nnm_param_from_masters(const jn_nnm_param *o, const double *w, const double *guess,
                              double *xi) {
  int n = o->h.n, N = 2 * n, k = o->master;
  double om = o->omega, y[JN_NNM_MAX_STATES], dy[2 * JN_NNM_MAX_STATES];
  double tu = w[0], tv = w[1] / om, scale = hypot(tu, tv);
  if (scale == 0.0) {
    xi[0] = xi[1] = 0.0;
    return JN_OK;
  }
  if (guess) {
    xi[0] = guess[0];
    xi[1] = guess[1];
  } else { /* degree 1: u = Re z, v / w = Re(lambda z / w) */
    double lr = o->lam_re / om, li = o->lam_im / om;
    xi[0] = tu;
    xi[1] = (lr * tu - tv) / li;
  }
  jn_nnm_param_eval_tangent(o, xi, y, dy);
  double f0 = y[k] - tu, f1 = y[n + k] / om - tv, fn = hypot(f0, f1);
  for (int it = 0; it < 60; it++) {
    if (fn <= 1e-14 * scale) return JN_OK;
    double a = dy[k], b = dy[N + k], c = dy[n + k] / om, d = dy[N + n + k] / om;
    double det = a * d - b * c;
    if (!(fabs(det) > 0) || !isfinite(det)) return JN_ERR_SOLVER;
    double s0 = (d * f0 - b * f1) / det, s1 = (a * f1 - c * f0) / det;
    /* backtracking: a full Newton step may leave the series' disc of convergence */
    double lam = 1.0, x0 = xi[0], x1 = xi[1], gn = HUGE_VAL;
    for (int h = 0; h < 30; h++, lam *= 0.5) {
      xi[0] = x0 - lam * s0;
      xi[1] = x1 - lam * s1;
      jn_nnm_param_eval_tangent(o, xi, y, dy);
      f0 = y[k] - tu;
      f1 = y[n + k] / om - tv;
      gn = hypot(f0, f1);
      if (gn < fn) break;
    }
    if (!(gn < fn)) return gn <= 1e-11 * scale ? JN_OK : JN_ERR_SOLVER;
    fn = gn;
  }
  return fn <= 1e-11 * scale ? JN_OK : JN_ERR_SOLVER;
}

double jn_nnm_param_deviation(const jn_nnm_param *o, const double *y, double *xi, double *r) {
  double w[2] = {y[o->master], y[o->h.n + o->master]}, z[2], ym[JN_NNM_MAX_STATES];
  if (jn_nnm_param_from_masters(o, w, xi, z) != JN_OK) return -1.0;
  if (xi) {
    xi[0] = z[0];
    xi[1] = z[1];
  }
  jn_nnm_param_eval(o, z, ym);
  return jn_an_deviation(o->h.n, o->omega, y, ym, o->master, r);
}

/* ---- backbone --------------------------------------------------------------------------- */

static double master_at(const jn_nnm_param *o, double rho, double th) {
  double xi[2] = {rho * cos(th), rho * sin(th)}, y[JN_NNM_MAX_STATES];
  jn_nnm_param_eval(o, xi, y);
  return fabs(y[o->master]);
}

int jn_nnm_param_backbone(jn_ctx *ctx, const jn_nnm_param *o, double rho,
                          jn_nnm_param_backbone_point *out) {
  memset(out, 0, sizeof *out);
  if (o->style != JN_PARAM_NORMAL_FORM)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "backbone: needs the normal-form style (the %s style's R depends on arg z)",
                   jn_param_style_name(o->style));
  if (!(rho >= 0) || !isfinite(rho))
    return jn_fail(ctx, JN_ERR_INPUT, "backbone: rho must be finite and >= 0");
  double complex g = o->lam_re + I * o->lam_im;
  if (rho > 0) {
    double xi[2] = {rho, 0.0}, rd[2];
    jn_nnm_param_rate(o, xi, rd);
    g = (rd[0] + I * rd[1]) / rho;
  }
  /* the master's extreme over the orbit: a fine scan, then golden-section refinement */
  double best = -1.0, tb = 0.0, h = 2 * JN_PI / 96;
  for (int k = 0; k < 96; k++) {
    double v = master_at(o, rho, k * h);
    if (v > best) best = v, tb = k * h;
  }
  double a = tb - h, b = tb + h, gr = 0.5 * (sqrt(5.0) - 1.0);
  for (int it = 0; it < 60; it++) {
    double c = b - gr * (b - a), d = a + gr * (b - a);
    if (master_at(o, rho, c) > master_at(o, rho, d))
      b = d;
    else
      a = c;
  }
  out->rho = rho;
  out->amp = fmax(best, master_at(o, rho, 0.5 * (a + b)));
  out->omega = cimag(g);
  out->frequency_hz = cimag(g) / (2 * JN_PI);
  out->decay = -creal(g);
  out->damping = -creal(g) / cabs(g);
  return JN_OK;
}

int jn_nnm_param_backbone_at(jn_ctx *ctx, const jn_nnm_param *o, double amp,
                             jn_nnm_param_backbone_point *out) {
  int status;
  if (!(amp > 0) || !isfinite(amp))
    return jn_fail(ctx, JN_ERR_INPUT, "backbone: the amplitude must be positive");
  /* march rho outward and bisect in the first step that passes amp: past the series' range
   * amp(rho) turns back, and a bracket found by jumping could land on a spurious branch */
  double h = amp / 64, lo = 0.0, prev = 0.0;
  for (int k = 1; k <= 256; k++) {
    if ((status = jn_nnm_param_backbone(ctx, o, k * h, out)) != JN_OK) return status;
    if (!isfinite(out->amp) || out->amp < prev)
      return jn_fail(ctx, JN_ERR_SOLVER,
                     "backbone: the master amplitude stops growing at %.4g before reaching %g "
                     "(beyond the range of the series)",
                     prev, amp);
    if (out->amp >= amp) {
      double hi = k * h;
      for (int it = 0; it < 100 && hi - lo > 1e-14 * hi; it++) {
        double mid = 0.5 * (lo + hi);
        if ((status = jn_nnm_param_backbone(ctx, o, mid, out)) != JN_OK) return status;
        if (out->amp < amp)
          lo = mid;
        else
          hi = mid;
      }
      return jn_nnm_param_backbone(ctx, o, 0.5 * (lo + hi), out);
    }
    lo = k * h;
    prev = out->amp;
  }
  return jn_fail(ctx, JN_ERR_SOLVER, "backbone: the manifold does not reach amplitude %g", amp);
}
