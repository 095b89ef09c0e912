/* Linear modes from the mechanical form: the linear stiffness and damping matrices assembled
 * from B and each law's linear coefficients, the undamped modes by LAPACK's symmetric-definite
 * solver (dsygv, M diagonal and positive), the damped modes of a branch by the general
 * eigensolver on the state matrix (dgeev), the numbering by |lambda|, the shape normalisation
 * of the paper's Fig. 3, and the flags for near-degenerate and near-resonant pairs. */
#include "jounce/modes.h"
#include "jounce/limits.h"

#include "core/lapack.h"
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/internal.h"
#include "models/hybrid.h"
#include "models/slide.h"

typedef struct {
  double re, im; /* lambda, Im >= 0 */
  double omega;
  int osc;
  double *shape_re, *shape_im; /* n values each */
  int dominant;
} mode;

struct jn_modes {
  jn_ctx *ctx;
  int n, count, damped, branch;
  int nslide; /* sliding constraints the modes are reduced by (modes of a sliding branch) */
  int slide_el[JN_SLIDE_MAX]; /* their elements */
  mode *m;
  double *store;
  int n_pairs;
  jn_mode_pair *pairs;
};

void jn_mech_linear_matrices_bits(const jn_mech *m, const jn_bits *bits, double *K, double *C) {
  jn_kernel_linear(m, bits, K, C);
}

void jn_mech_linear_matrices(const jn_mech *m, int branch, double *K, double *C) {
  jn_bits w = (jn_bits)(unsigned)branch;
  jn_kernel_linear(m, &w, K, C);
}

void jn_modes_free(jn_modes *modes) {
  if (!modes) return;
  jn_dealloc(modes->ctx, modes->m);
  jn_dealloc(modes->ctx, modes->store);
  jn_dealloc(modes->ctx, modes->pairs);
  jn_dealloc(modes->ctx, modes);
}

static jn_modes *modes_alloc(jn_ctx *ctx, int n, int count) {
  jn_modes *md = jn_calloc(ctx, 1, sizeof *md);
  if (!md) return NULL;
  md->ctx = ctx;
  md->n = n;
  md->count = count;
  md->m = jn_calloc(ctx, (size_t)count, sizeof *md->m);
  md->store = jn_calloc(ctx, (size_t)(2 * n * count), sizeof *md->store);
  md->pairs = jn_calloc(ctx, (size_t)(count * count + 1), sizeof *md->pairs);
  if (!md->m || !md->store || !md->pairs) {
    jn_modes_free(md);
    return NULL;
  }
  for (int j = 0; j < count; j++) {
    md->m[j].shape_re = md->store + (size_t)(2 * n * j);
    md->m[j].shape_im = md->m[j].shape_re + n;
  }
  return md;
}

/* Unit length, largest component real and positive: the shape is then unique for a simple
 * eigenvalue, whatever phase and scale the eigensolver returned. */
static void normalise_shape(mode *md, int n) {
  int big = 0;
  double bmax = -1.0, norm = 0.0;
  for (int i = 0; i < n; i++) {
    double a = hypot(md->shape_re[i], md->shape_im[i]);
    norm += a * a;
    if (a > bmax * (1.0 + 1e-12)) {
      bmax = a;
      big = i;
    }
  }
  norm = sqrt(norm);
  if (norm == 0.0) return;
  double complex rot = conj(md->shape_re[big] + I * md->shape_im[big]) / (bmax * norm);
  for (int i = 0; i < n; i++) {
    double complex z = (md->shape_re[i] + I * md->shape_im[i]) * rot;
    md->shape_re[i] = creal(z);
    md->shape_im[i] = cimag(z);
  }
  md->shape_im[big] = 0.0;
  md->dominant = big;
}

static void find_pairs(jn_modes *md) {
  md->n_pairs = 0;
  for (int a = 0; a < md->count; a++)
    for (int b = a + 1; b < md->count; b++) {
      double wa = md->m[a].omega, wb = md->m[b].omega;
      if (!(wb > 0)) continue;
      int best = 0;
      double det = HUGE_VAL;
      if (fabs(wb - wa) / wb < JN_MODES_DEGENERATE_TOL) {
        best = 1;
        det = fabs(wb - wa) / wb;
      } else if (wa > 0) {
        int r = (int)lround(wb / wa);
        if (r >= 2 && r <= JN_MODES_RESONANCE_MAX &&
            fabs(wb - r * wa) / wb < JN_MODES_RESONANT_TOL) {
          best = r;
          det = fabs(wb - r * wa) / wb;
        }
      }
      if (best) md->pairs[md->n_pairs++] = (jn_mode_pair){a, b, best, det};
    }
}

/* C = P Q (rows x cols, column-major) over `inner` terms, P's entry (i, k) at
 * P[i * pi + k * pk] (so P may be a transpose), Q's (k, j) at Q[k + j * qj]; each sum runs
 * over k in order. */
static void product(const double *P, size_t pi, size_t pk, const double *Q, size_t qj, int rows,
                    int cols, int inner, double *C) {
  for (int j = 0; j < cols; j++)
    for (int i = 0; i < rows; i++) {
      double s = 0.0;
      for (int k = 0; k < inner; k++)
        s += P[(size_t)i * pi + (size_t)k * pk] * Q[(size_t)k + (size_t)j * qj];
      C[(size_t)j * rows + i] = s;
    }
}

/* X = Z^T A Z (r x r) for A n x n and Z n x r, column-major: the matrices of a held branch on
 * the basis of its free motions (Z^T M Z = I, jn_hybrid_basis). */
static void reduce(const double *A, const double *Z, int n, int r, double *X, double *tmp) {
  size_t N = (size_t)n;
  product(A, 1, N, Z, N, n, r, n, tmp); /* A Z */
  product(Z, N, 1, tmp, N, r, r, n, X); /* Z^T (A Z) */
}

/* x = Z q: a shape of the reduced problem in the model's coordinates. */
static void expand(const double *Z, int n, int r, const double *q, double *x) {
  for (int i = 0; i < n; i++) {
    double s = 0.0;
    for (int j = 0; j < r; j++)
      s += Z[(size_t)j * n + i] * q[j];
    x[i] = s;
  }
}

/* The undamped modes on the basis Z (n x r) of the free motions, or of every motion when Z is
 * NULL (r = n). */
static int undamped_on(jn_ctx *ctx, const jn_mech *m, const double *Z, int r, jn_modes **out) {
  int n = jn_mech_ndof(m), status = JN_OK, nr = Z ? r : n;
  double *K = jn_calloc(ctx, (size_t)(n * n), sizeof *K);
  double *Mm = jn_calloc(ctx, (size_t)(n * n), sizeof *Mm);
  double *w = jn_calloc(ctx, (size_t)n, sizeof *w);
  double *tmp = Z ? jn_calloc(ctx, (size_t)(2 * n * n), sizeof *tmp) : NULL;
  jn_modes *md = NULL;
  *out = NULL;
  if (!K || !Mm || !w || (Z && !tmp) || !(md = modes_alloc(ctx, n, nr))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  jn_bits rest = 0; /* the stiffness is the same in every branch without a lifted contact */
  jn_kernel_linear(m, &rest, K, NULL);
  if (Z) { /* K_r = Z^T K Z, M_r = I */
    reduce(K, Z, n, r, tmp + (size_t)n * n, tmp);
    memcpy(K, tmp + (size_t)n * n, (size_t)r * r * sizeof *K);
    memset(Mm, 0, (size_t)n * n * sizeof *Mm);
    for (int i = 0; i < r; i++)
      Mm[i * r + i] = 1.0;
  } else {
    for (int i = 0; i < n; i++)
      Mm[i * n + i] = jn_mech_mass(m, i);
  }
  lapack_int info = LAPACKE_dsygv(LAPACK_COL_MAJOR, 1, 'V', 'U', nr, K, nr, Mm, nr, w);
  if (info != 0) {
    status = jn_fail(ctx, JN_ERR_SOLVER,
                     "undamped modes: LAPACK dsygv failed (info %d); is the stiffness matrix "
                     "symmetric and the model free of rigid-body modes?",
                     (int)info);
    goto cleanup;
  }
  for (int j = 0; j < nr; j++) {
    mode *mj = &md->m[j];
    if (w[j] < 0 && w[j] > -1e-9 * fabs(w[nr - 1])) w[j] = 0.0;
    mj->omega = w[j] >= 0 ? sqrt(w[j]) : -sqrt(-w[j]); /* negative: unstable, shown signed */
    mj->re = 0.0;
    mj->im = mj->omega;
    mj->osc = 1;
    if (Z)
      expand(Z, n, r, K + (size_t)j * r, mj->shape_re);
    else
      memcpy(mj->shape_re, K + (size_t)(j * n), (size_t)n * sizeof(double));
    normalise_shape(mj, n);
  }
  find_pairs(md);
  *out = md;
  md = NULL;

cleanup:
  jn_modes_free(md);
  jn_dealloc(ctx, K);
  jn_dealloc(ctx, Mm);
  jn_dealloc(ctx, w);
  jn_dealloc(ctx, tmp);
  return status;
}

int jn_modes_undamped(jn_ctx *ctx, const jn_mech *m, jn_modes **out) {
  return undamped_on(ctx, m, NULL, 0, out);
}

static int cmp_omega(const void *x, const void *y) {
  const mode *a = x, *b = y;
  if (a->omega != b->omega) return a->omega < b->omega ? -1 : 1;
  return (a->im < b->im) - (a->im > b->im);
}

int jn_modes_damped(jn_ctx *ctx, const jn_mech *m, int branch, jn_modes **out) {
  jn_bits *bits = jn_calloc(ctx, (size_t)jn_an_branch_words(m), sizeof *bits);
  *out = NULL;
  if (!bits) return JN_ERR_NOMEM;
  int status = jn_an_branch_bits(ctx, m, branch, bits);
  if (status == JN_OK) status = jn_modes_damped_bits(ctx, m, bits, out);
  jn_dealloc(ctx, bits);
  return status;
}

/* The k rows of R (row-major k x n) made orthonormal into E by Gram-Schmidt (twice, which
 * is enough: Kahan); -1 where a row is dependent on those before it (what is left of it is
 * below 1e-10 of its length), else 0. */
static int orthonormal_rows(const double *R, int k, int n, double *E) {
  for (int p = 0; p < k; p++) {
    double *e = E + (size_t)p * n, len = 0.0, nrm = 0.0;
    memcpy(e, R + (size_t)p * n, (size_t)n * sizeof *e);
    for (int i = 0; i < n; i++)
      len += e[i] * e[i];
    for (int pass = 0; pass < 2; pass++)
      for (int q = 0; q < p; q++) {
        double d = 0.0;
        for (int i = 0; i < n; i++)
          d += e[i] * E[(size_t)q * n + i];
        for (int i = 0; i < n; i++)
          e[i] -= d * E[(size_t)q * n + i];
      }
    for (int i = 0; i < n; i++)
      nrm += e[i] * e[i];
    if (!(nrm > 1e-20 * len)) return -1;
    nrm = sqrt(nrm);
    for (int i = 0; i < n; i++)
      e[i] /= nrm;
  }
  return 0;
}

/* An orthonormal basis Q (n x (n - k), column-major) of the null space of the k rows of R
 * (row-major k x n, independent): Gram-Schmidt on the columns of the projector I - E^T E (E
 * R's rows made orthonormal), each time the column of largest remaining norm (so no column is
 * taken that is nearly dependent on those before: the largest has norm^2 >= remaining
 * dimension / n). -1 where R's rows are dependent. work: n (n + k) values. Also the NNM front
 * end's (analysis/nnm_front.c), for the subspace a sliding branch's manifolds lie in. */
int jn_an_null_basis(const double *R, int k, int n, double *Q, double *work) {
  double *P = work; /* n x n, column-major: the projector's columns, then their residuals */
  double *E = work + (size_t)n * n;
  if (orthonormal_rows(R, k, n, E) != 0) return -1;
  for (int c = 0; c < n; c++)
    for (int i = 0; i < n; i++) {
      double v = i == c ? 1.0 : 0.0;
      for (int p = 0; p < k; p++)
        v -= E[(size_t)p * n + i] * E[(size_t)p * n + c];
      P[(size_t)c * n + i] = v;
    }
  for (int j = 0; j < n - k; j++) {
    int best = 0;
    double bn = -1.0;
    for (int c = 0; c < n; c++) {
      double s = 0.0;
      for (int i = 0; i < n; i++)
        s += P[(size_t)c * n + i] * P[(size_t)c * n + i];
      if (s > bn) bn = s, best = c;
    }
    double *q = Q + (size_t)j * n, nrm = sqrt(bn);
    for (int i = 0; i < n; i++)
      q[i] = P[(size_t)best * n + i] / nrm;
    for (int c = 0; c < n; c++) { /* remove q from every column (q is in their span) */
      double d = 0.0;
      for (int i = 0; i < n; i++)
        d += q[i] * P[(size_t)c * n + i];
      for (int i = 0; i < n; i++)
        P[(size_t)c * n + i] -= d * q[i];
    }
  }
  return 0;
}

/* The state matrix of a branch where k on-off dampers slide on W_i = R_i x' = 0 (Filippov,
 * models/slide.c), on the subspace {R x = 0, R x' = 0}: A_s, the branch's state matrix with
 * every column's accelerations projected by the sliding forces (jn_slide_correct, linear in
 * the accelerations), keeps R x' and R x constant (d(R x')/dt = R P a = 0, d(R x)/dt = R x'),
 * so that subspace is invariant; on the basis T = diag(Q, Q), Q an orthonormal basis of the
 * null space of R, A_s T = T (T^T A_s T). What it leaves out: the direction R x' (off the
 * sliding surface, no mode) and R x (constant on it, a zero eigenvalue each: every value of R
 * x is held by the sliding force). Writes Q (n x (n - k)) and the 2(n - k) square matrix
 * into A; the number k of sliding dampers is returned, or -1 where their forces are not
 * determined (their reference rows, or D, dependent). */
static int sliding_state(const jn_mech *m, int mask, const double *K, const double *C, double *Q,
                         double *A, int *els, double *work) {
  int n = jn_mech_ndof(m), N = 2 * n, k = 0;
  double *As = work, *R = As + (size_t)N * N, *T = R + (size_t)JN_SLIDE_MAX * n;
  double *tmp = T + (size_t)N * N;
  memset(As, 0, (size_t)N * N * sizeof *As);
  for (int i = 0; i < n; i++) {
    As[(size_t)(n + i) * N + i] = 1.0;
    for (int c = 0; c < n; c++) {
      As[(size_t)c * N + n + i] = -K[c * n + i] / jn_mech_mass(m, i);
      As[(size_t)(n + c) * N + n + i] = -C[c * n + i] / jn_mech_mass(m, i);
    }
  }
  for (int i = 0; i < m->nslide; i++) {
    if (!(mask >> i & 1)) continue;
    const int *col;
    const double *val;
    int nt = jn_mech_element_aux_row(m, m->slide[i].e, 1, &col, &val);
    memset(R + (size_t)k * n, 0, (size_t)n * sizeof *R);
    for (int t = 0; t < nt; t++)
      R[(size_t)k * n + col[t]] = val[t];
    els[k++] = m->slide[i].e;
  }
  /* D lambda = R a0 must determine the forces: D = R M^-1 Bs^T, its rows independent (four
   * corners of one rigid body, say, are not: three of them hold the fourth) */
  double *D = tmp;
  for (int p = 0; p < k; p++)
    for (int q = 0; q < k; q++) {
      const int *col;
      const double *val;
      int nt = jn_mech_element_row(m, els[q], &col, &val);
      double d = 0.0;
      for (int t = 0; t < nt; t++)
        d += R[(size_t)p * n + col[t]] * val[t] / jn_mech_mass(m, col[t]);
      D[p * k + q] = d;
    }
  if (orthonormal_rows(D, k, k, tmp + k * k) != 0 || jn_an_null_basis(R, k, n, Q, tmp) != 0)
    return -1;
  for (int c = 0; c < N; c++)
    if (jn_slide_correct(m, mask, As + (size_t)c * N + n, NULL) != 0) return -1;
  int r = n - k;
  memset(T, 0, (size_t)N * 2 * r * sizeof *T);
  for (int j = 0; j < r; j++)
    for (int i = 0; i < n; i++) {
      T[(size_t)j * N + i] = Q[(size_t)j * n + i];
      T[(size_t)(r + j) * N + n + i] = Q[(size_t)j * n + i];
    }
  reduce(As, T, N, 2 * r, A, tmp);
  return k;
}

/* A branch whose constraints leave no free motion (`why`, after the branch's name): no modes. */
static int no_motion(jn_ctx *ctx, const char *name, const char *why) {
  return jn_fail(ctx, JN_ERR_INPUT, "branch %s%s", name, why);
}

/* The damped modes of branch `bits` on the basis Z (n x r, Z^T M Z = I) of the free motions
 * of a held branch, or of every motion when Z is NULL; a branch where on-off dampers slide
 * takes the subspace of sliding_state. `branch` is what the modes report. */
static int damped_on(jn_ctx *ctx, const jn_mech *m, const jn_bits *bits, const double *Z, int r,
                     int branch, const char *name, jn_modes **out) {
  int n = jn_mech_ndof(m), status = JN_OK, nslide = 0;
  int mask = !Z && m->nslide ? jn_slide_mask(m, bits) : 0;
  int nr = Z ? r : n, N = 2 * nr;
  *out = NULL;
  size_t nwork = mask ? (size_t)(2 * n) * (size_t)(2 * n) * 3 + (size_t)(JN_SLIDE_MAX + 2) * n
                      : (size_t)(2 * n * n + 2 * n);
  double *K = jn_calloc(ctx, (size_t)(n * n), sizeof *K);
  double *C = jn_calloc(ctx, (size_t)(n * n), sizeof *C);
  double *A = jn_calloc(ctx, (size_t)(N * N), sizeof *A);
  double *VR = jn_calloc(ctx, (size_t)(N * N), sizeof *VR);
  double *wr = jn_calloc(ctx, (size_t)N, sizeof *wr), *wi = jn_calloc(ctx, (size_t)N, sizeof *wi);
  double *tmp = Z || mask ? jn_calloc(ctx, nwork, sizeof *tmp) : NULL;
  double *Q = mask ? jn_calloc(ctx, (size_t)(n * n), sizeof *Q) : NULL;
  jn_modes *md = NULL;
  if (!K || !C || !A || !VR || !wr || !wi || ((Z || mask) && !tmp) || (mask && !Q) ||
      !(md = modes_alloc(ctx, n, N))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  jn_kernel_linear(m, bits, K, C);
  if (mask) {
    if ((nslide = sliding_state(m, mask, K, C, Q, A, md->slide_el, tmp)) < 0) {
      status =
          jn_fail(ctx, JN_ERR_INPUT,
                  "branch %s: the forces of the sliding dampers are not determined there (their "
                  "reference velocities are dependent, so some of them hold the others): it has "
                  "no modes; take a branch where fewer of them slide",
                  name);
      goto cleanup;
    }
    nr = n - nslide, N = 2 * nr, Z = Q, r = nr;
  } else {
    if (Z) { /* K_r = Z^T K Z, C_r = Z^T C Z, M_r = I */
      reduce(K, Z, n, r, tmp + (size_t)n * n, tmp);
      memcpy(K, tmp + (size_t)n * n, (size_t)r * r * sizeof *K);
      reduce(C, Z, n, r, tmp + (size_t)n * n, tmp);
      memcpy(C, tmp + (size_t)n * n, (size_t)r * r * sizeof *C);
    }
    for (int i = 0; i < nr; i++) {
      A[(size_t)((nr + i) * N + i)] = 1.0;
      double mi = Z ? 1.0 : jn_mech_mass(m, i);
      for (int k = 0; k < nr; k++) {
        A[(size_t)(k * N + nr + i)] = -K[k * nr + i] / mi;
        A[(size_t)((nr + k) * N + nr + i)] = -C[k * nr + i] / mi;
      }
    }
  }
  if (N == 0) {
    status = no_motion(ctx, name,
                       ": the sliding dampers hold every coordinate, no motion is left to have "
                       "modes");
    goto cleanup;
  }
  lapack_int info = LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'V', N, A, N, wr, wi, NULL, 1, VR, N);
  if (info != 0) {
    status = jn_fail(ctx, JN_ERR_SOLVER, "damped modes of branch %s: LAPACK dgeev failed (%d)",
                     name, (int)info);
    goto cleanup;
  }
  int count = 0;
  for (int j = 0; j < N; j++) {
    mode *mj = &md->m[count];
    if (wi[j] < 0) continue; /* the conjugate of the previous column pair */
    mj->re = wr[j];
    mj->im = wi[j];
    mj->omega = hypot(wr[j], wi[j]);
    mj->osc = wi[j] > 0;
    if (Z) {
      expand(Z, n, r, VR + (size_t)j * N, mj->shape_re);
      if (mj->osc)
        expand(Z, n, r, VR + (size_t)(j + 1) * N, mj->shape_im);
      else
        memset(mj->shape_im, 0, (size_t)n * sizeof *mj->shape_im);
    } else {
      for (int i = 0; i < n; i++) {
        mj->shape_re[i] = VR[(size_t)(j * N + i)];
        mj->shape_im[i] = mj->osc ? VR[(size_t)((j + 1) * N + i)] : 0.0;
      }
    }
    normalise_shape(mj, n);
    count++;
  }
  if (nslide) { /* the sliding flow's structural zeros come out of dgeev as rounding (a
                 * Jordan block of size j as eps^(1/j)): below 1e-6 of the largest, zero */
    double big = 0.0;
    for (int j = 0; j < count; j++)
      big = fmax(big, md->m[j].omega);
    for (int j = 0; j < count; j++)
      if (md->m[j].omega < 1e-6 * big) {
        md->m[j].re = md->m[j].im = md->m[j].omega = 0.0;
        md->m[j].osc = 0;
      }
  }
  md->count = count;
  md->nslide = nslide;
  /* sorting moves the structs; the shapes stay where they are, pointed to */
  qsort(md->m, (size_t)count, sizeof *md->m, cmp_omega);
  md->damped = 1;
  md->branch = branch;
  find_pairs(md);
  *out = md;
  md = NULL;

cleanup:
  jn_modes_free(md);
  jn_dealloc(ctx, K);
  jn_dealloc(ctx, C);
  jn_dealloc(ctx, A);
  jn_dealloc(ctx, VR);
  jn_dealloc(ctx, wr);
  jn_dealloc(ctx, wi);
  jn_dealloc(ctx, tmp);
  jn_dealloc(ctx, Q);
  return status;
}

int jn_modes_damped_bits(jn_ctx *ctx, const jn_mech *m, const jn_bits *bits, jn_modes **out) {
  int branch, status;
  char name[64];
  *out = NULL;
  if ((status = jn_an_branch_read(ctx, m, bits, &branch)) != JN_OK) return status;
  jn_bits_format(bits, jn_mech_n_guards(m), name, sizeof name);
  return damped_on(ctx, m, bits, NULL, 0, branch, name, out);
}

int jn_modes_held_bits(jn_ctx *ctx, const jn_mech *m, const jn_bits *branch, int damped,
                       jn_modes **out) {
  int n = jn_mech_ndof(m), ng = jn_mech_n_guards(m), nbits = jn_mech_hybrid_n_bits(m);
  int gw = jn_an_branch_words(m), r = 0, status = JN_OK, slide = 0, held = -1;
  char name[80];
  double *Z = NULL;
  jn_bits *low = NULL;
  *out = NULL;
  for (int j = nbits; j < 64 * JN_BITS_WORDS(nbits > 0 ? nbits : 1); j++)
    if (JN_BITS_GET(branch, j))
      return jn_fail(ctx, JN_ERR_INPUT,
                     "branch: bit %d is set, the model has %d branch bits (%d guards, two per "
                     "stop or friction element)",
                     j, nbits, ng);
  jn_bits_format(branch, nbits > 0 ? nbits : 1, name, sizeof name);
  Z = jn_calloc(ctx, (size_t)n * (size_t)n + 1, sizeof *Z);
  low = jn_calloc(ctx, (size_t)gw, sizeof *low);
  if (!Z || !low) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  /* the smooth part's damper branch: the guards' bits alone */
  for (int j = 0; j < ng; j++)
    jn_bits_put(low, j, JN_BITS_GET(branch, j));
  /* the basis of a held branch keeps the held elements fixed, not a sliding damper's W = 0 */
  if (m->nslide) slide = jn_slide_mask(m, low);
  for (int i = 0; slide && i < m->nslide && held < 0; i++)
    if (slide >> i & 1) held = i;
  if (held >= 0) {
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "branch %s: damper %s slides on its switching surface while a stop or dry "
                     "friction is held there: modes of such a branch are not yet there; take the "
                     "branch without bit %d",
                     name, m->ename[m->slide[held].e], m->slide[held].gs);
    goto cleanup;
  }
  if ((status = jn_hybrid_basis(ctx, m, branch, Z, &r)) != JN_OK) goto cleanup;
  if (r == 0) {
    status = no_motion(ctx, name,
                       " holds every coordinate: a held branch without free motion has no modes");
    goto cleanup;
  }
  status = damped ? damped_on(ctx, m, low, Z, r, -1, name, out) : undamped_on(ctx, m, Z, r, out);
  if (status == JN_OK) {
    int wide = branch[0] >> JN_BRANCH_MAX_BITS != 0; /* the int form is below 2^30 */
    for (int w = 1; w < JN_BITS_WORDS(nbits); w++)
      wide |= branch[w] != 0;
    (*out)->branch = wide ? -1 : (int)branch[0];
  }

cleanup:
  jn_dealloc(ctx, Z);
  jn_dealloc(ctx, low);
  return status;
}

int jn_modes_held(jn_ctx *ctx, const jn_mech *m, int branch, int damped, jn_modes **out) {
  int words = JN_BITS_WORDS(jn_mech_hybrid_n_bits(m)), status;
  jn_bits *bits = jn_calloc(ctx, (size_t)(words > 0 ? words : 1), sizeof *bits);
  *out = NULL;
  if (!bits) return JN_ERR_NOMEM;
  bits[0] = (jn_bits)(unsigned)branch;
  status = jn_modes_held_bits(ctx, m, bits, damped, out);
  jn_dealloc(ctx, bits);
  return status;
}

/* a mode index outside 0 .. count - 1 gives NAN, NULL or -1, never a read */
static int mode_ok(const jn_modes *md, int j) { return md && j >= 0 && j < md->count; }
int jn_modes_count(const jn_modes *md) { return md ? md->count : 0; }
int jn_modes_ndof(const jn_modes *md) { return md->n; }
int jn_modes_is_damped(const jn_modes *md) { return md->damped; }
int jn_modes_branch(const jn_modes *md) { return md->branch; }
int jn_modes_n_sliding(const jn_modes *md) { return md ? md->nslide : 0; }
int jn_modes_sliding_element(const jn_modes *md, int i) {
  return md && i >= 0 && i < md->nslide ? md->slide_el[i] : -1;
}
double jn_modes_omega(const jn_modes *md, int j) { return mode_ok(md, j) ? md->m[j].omega : NAN; }
double jn_modes_frequency_hz(const jn_modes *md, int j) {
  return mode_ok(md, j) ? md->m[j].omega / (2 * JN_PI) : NAN;
}
double jn_modes_damping_ratio(const jn_modes *md, int j) {
  if (!mode_ok(md, j)) return NAN;
  return md->m[j].omega > 0 ? -md->m[j].re / md->m[j].omega : 0.0;
}
void jn_modes_eigenvalue(const jn_modes *md, int j, double *re, double *im) {
  *re = mode_ok(md, j) ? md->m[j].re : NAN;
  *im = mode_ok(md, j) ? md->m[j].im : NAN;
}
int jn_modes_oscillatory(const jn_modes *md, int j) { return mode_ok(md, j) ? md->m[j].osc : -1; }
const double *jn_modes_shape_re(const jn_modes *md, int j) {
  return mode_ok(md, j) ? md->m[j].shape_re : NULL;
}
const double *jn_modes_shape_im(const jn_modes *md, int j) {
  return mode_ok(md, j) ? md->m[j].shape_im : NULL;
}
int jn_modes_dominant(const jn_modes *md, int j) { return mode_ok(md, j) ? md->m[j].dominant : -1; }
int jn_modes_n_pairs(const jn_modes *md) { return md ? md->n_pairs : 0; }
const jn_mode_pair *jn_modes_pair(const jn_modes *md, int i) {
  return md && i >= 0 && i < md->n_pairs ? &md->pairs[i] : NULL;
}
