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
#include <stdlib.h>
#include <string.h>

#include "analysis/internal.h"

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

int jn_modes_undamped(jn_ctx *ctx, const jn_mech *m, jn_modes **out) {
  int n = jn_mech_ndof(m), status = JN_OK;
  double *K = jn_calloc(ctx, (size_t)(n * n), sizeof *K);
  double *Mm = jn_calloc(ctx, (size_t)(n * n), sizeof *Mm);
  double *w = jn_calloc(ctx, (size_t)n, sizeof *w);
  jn_modes *md = NULL;
  *out = NULL;
  if (!K || !Mm || !w || !(md = modes_alloc(ctx, n, n))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  jn_bits rest = 0; /* the stiffness is the same in every branch without a lifted contact */
  jn_kernel_linear(m, &rest, K, NULL);
  for (int i = 0; i < n; i++)
    Mm[i * n + i] = jn_mech_mass(m, i);
  lapack_int info = LAPACKE_dsygv(LAPACK_COL_MAJOR, 1, 'V', 'U', n, K, n, Mm, n, w);
  if (info != 0) {
    status = jn_fail(ctx, JN_ERR_SOLVER,
                     "undamped modes: LAPACK dsygv failed (info %d); is the stiffness matrix "
                     "symmetric and the model free of rigid-body modes?",
                     (int)info);
    goto cleanup;
  }
  for (int j = 0; j < n; j++) {
    mode *mj = &md->m[j];
    if (w[j] < 0 && w[j] > -1e-9 * fabs(w[n - 1])) w[j] = 0.0;
    mj->omega = w[j] >= 0 ? sqrt(w[j]) : -sqrt(-w[j]); /* negative: unstable, shown signed */
    mj->re = 0.0;
    mj->im = mj->omega;
    mj->osc = 1;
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
  return status;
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

int jn_modes_damped_bits(jn_ctx *ctx, const jn_mech *m, const jn_bits *bits, jn_modes **out) {
  int n = jn_mech_ndof(m), N = 2 * n, status = JN_OK, branch;
  char name[64];
  *out = NULL;
  if ((status = jn_an_branch_check(ctx, m, bits, &branch)) != JN_OK) return status;
  jn_bits_format(bits, jn_mech_n_guards(m), name, sizeof name);
  double *K = jn_calloc(ctx, (size_t)(n * n), sizeof *K);
  double *C = jn_calloc(ctx, (size_t)(n * n), sizeof *C);
  double *A = jn_calloc(ctx, (size_t)(N * N), sizeof *A);
  double *VR = jn_calloc(ctx, (size_t)(N * N), sizeof *VR);
  double *wr = jn_calloc(ctx, (size_t)N, sizeof *wr), *wi = jn_calloc(ctx, (size_t)N, sizeof *wi);
  jn_modes *md = NULL;
  if (!K || !C || !A || !VR || !wr || !wi || !(md = modes_alloc(ctx, n, N))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  jn_kernel_linear(m, bits, K, C);
  for (int i = 0; i < n; i++) {
    A[(size_t)((n + i) * N + i)] = 1.0;
    double mi = jn_mech_mass(m, i);
    for (int k = 0; k < n; k++) {
      A[(size_t)(k * N + n + i)] = -K[k * n + i] / mi;
      A[(size_t)((n + k) * N + n + i)] = -C[k * n + i] / mi;
    }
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
    for (int i = 0; i < n; i++) {
      mj->shape_re[i] = VR[(size_t)(j * N + i)];
      mj->shape_im[i] = mj->osc ? VR[(size_t)((j + 1) * N + i)] : 0.0;
    }
    normalise_shape(mj, n);
    count++;
  }
  md->count = count;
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
  return status;
}

int jn_modes_count(const jn_modes *md) { return md->count; }
int jn_modes_ndof(const jn_modes *md) { return md->n; }
int jn_modes_is_damped(const jn_modes *md) { return md->damped; }
int jn_modes_branch(const jn_modes *md) { return md->branch; }
double jn_modes_omega(const jn_modes *md, int j) { return md->m[j].omega; }
double jn_modes_frequency_hz(const jn_modes *md, int j) { return md->m[j].omega / (2 * JN_PI); }
double jn_modes_damping_ratio(const jn_modes *md, int j) {
  return md->m[j].omega > 0 ? -md->m[j].re / md->m[j].omega : 0.0;
}
void jn_modes_eigenvalue(const jn_modes *md, int j, double *re, double *im) {
  *re = md->m[j].re;
  *im = md->m[j].im;
}
int jn_modes_oscillatory(const jn_modes *md, int j) { return md->m[j].osc; }
const double *jn_modes_shape_re(const jn_modes *md, int j) { return md->m[j].shape_re; }
const double *jn_modes_shape_im(const jn_modes *md, int j) { return md->m[j].shape_im; }
int jn_modes_dominant(const jn_modes *md, int j) { return md->m[j].dominant; }
int jn_modes_n_pairs(const jn_modes *md) { return md->n_pairs; }
const jn_mode_pair *jn_modes_pair(const jn_modes *md, int i) { return &md->pairs[i]; }
