/* The branch of an analysis and the front end of both NNM methods (analysis/internal.h): the
 * int branch as a convenience over the bit vector, the checks every NNM request passes, the
 * damped modes, and the laws of the branch scaled by the time scale 1/|lambda|, with the linear
 * state matrix they give, so that the graph method (nnm.c) and the parametrisation
 * (nnm_param.c) solve in the same scaling from the same data; where on-off dampers slide, the
 * sliding flow's state matrix and series flow (accelerations projected by the sliding forces)
 * and the subspace V = {R x = 0, R x' = 0} the manifolds of the origin lie in; and what both
 * solvers hold alike (jn_an_solver) with the end of both creations. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "analysis/internal.h"
#include "models/slide.h"

int jn_an_branch_bits(jn_ctx *ctx, const jn_mech *m, int branch, jn_bits *bits) {
  int ng = jn_mech_n_guards(m);
  memset(bits, 0, (size_t)jn_an_branch_words(m) * sizeof *bits);
  if (ng <= JN_BRANCH_MAX_BITS && (branch < 0 || branch >= 1 << ng))
    return jn_fail(ctx, JN_ERR_INPUT, "branch %d: out of range, the model has branches 0 .. %d",
                   branch, (1 << ng) - 1);
  if (branch < 0)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "branch %d: out of range, a branch is a mask of the %d guards (>= 0)", branch,
                   ng);
  bits[0] = (jn_bits)(unsigned)branch;
  return JN_OK;
}

int jn_an_branch_read(jn_ctx *ctx, const jn_mech *m, const jn_bits *bits, int *branch) {
  int ng = jn_mech_n_guards(m), words = jn_an_branch_words(m);
  for (int j = ng; j < 64 * words; j++)
    if (JN_BITS_GET(bits, j))
      return jn_fail(ctx, JN_ERR_INPUT, "branch: bit %d is set, the model has %d guards", j, ng);
  *branch = -1;
  if (ng <= JN_BRANCH_MAX_BITS || bits[0] < ((jn_bits)1 << JN_BRANCH_MAX_BITS)) {
    int wide = 0;
    for (int w = 1; w < words; w++)
      wide |= bits[w] != 0;
    if (!wide) *branch = (int)bits[0];
  }
  return JN_OK;
}

int jn_an_room(jn_ctx *ctx, void **items, int *cap, int count, size_t size, int first) {
  if (count < *cap) return JN_OK;
  int want = *cap ? 2 * *cap : first;
  void *p = jn_realloc(ctx, *items, (size_t)want * size);
  if (!p) return JN_ERR_NOMEM;
  *items = p;
  *cap = want;
  return JN_OK;
}

void jn_an_note_resonance(jn_nnm_order_info *inf, double dist, double complex eig, int num, int p,
                          int q) {
  if (!(dist < inf->resonance)) return;
  inf->resonance = dist;
  inf->resonance_nnm = num;
  inf->resonance_conj = cimag(eig) < 0;
  inf->p = p;
  inf->q = q;
}

int jn_an_smooth_check(jn_ctx *ctx, const jn_mech *m, const char *what) {
  int e;
  if (jn_mech_n_hybrid(m) == 0) return JN_OK;
  int kind = jn_mech_hybrid_item(m, 0, &e, NULL, NULL, NULL);
  return jn_fail(ctx, JN_ERR_INPUT,
                 "%s does not apply to a model with %s (element %s): %s; the linear modes of a "
                 "held or stuck branch are jounce modes --branch B",
                 what, kind == JN_HYBRID_STOP ? "a rigid stop" : "dry friction",
                 jn_mech_element_name(m, e),
                 kind == JN_HYBRID_STOP
                     ? "an impact is a jump of the velocity, which no smooth invariant manifold "
                       "follows"
                     : "a sliding branch carries the constant friction force, so its flow has no "
                       "equilibrium at the origin, and sticking is a sliding mode on V = 0");
}

void jn_an_free_blocks(jn_ctx *ctx, void *const *blocks, size_t n) {
  for (size_t i = 0; i < n; i++)
    jn_dealloc(ctx, blocks[i]);
}

/* ---- the front end ---------------------------------------------------------------------- */

double jn_an_deviation(int n, double omega, const double *y, const double *ym, int skip,
                       double *r) {
  double rr = 0.0, ss = 0.0;
  for (int c = 0; c < 2 * n; c++) {
    double sc = c >= n ? 1.0 / omega : 1.0;
    double rc = skip >= 0 && (c == skip || c == n + skip) ? 0.0 : (y[c] - ym[c]) * sc;
    if (r) r[c] = rc;
    rr += rc * rc;
    ss += y[c] * sc * y[c] * sc;
  }
  return ss > 0 ? sqrt(rr / ss) : 0.0;
}

void jn_an_front_free(jn_ctx *ctx, jn_an_front *f) {
  jn_mech_free(f->mech);
  jn_modes_free(f->md);
  JN_AN_FREE(ctx, f->bits, f->laws, f->A, f->Rc, f->T);
  memset(f, 0, sizeof *f);
}

int jn_an_head_take(jn_an_nnm_head *h, jn_ctx *ctx, int n, int order, jn_an_front *f) {
  h->ctx = ctx;
  h->n = n;
  h->order = order;
  h->mech = f->mech;
  h->bits = f->bits;
  h->branch = f->branch;
  h->slide = f->slide;
  f->mech = NULL;
  f->bits = NULL;
  int status = jn_series_space_init(ctx, 2 * f->dim, order, &h->sp);
  if (status == JN_OK && !(h->info = jn_calloc(ctx, (size_t)order + 1, sizeof *h->info)))
    status = JN_ERR_NOMEM;
  return status;
}

void jn_an_head_free(jn_an_nnm_head *h) {
  jn_series_space_free(&h->sp);
  jn_mech_free(h->mech);
  jn_dealloc(h->ctx, h->bits);
  jn_dealloc(h->ctx, h->info);
}

void jn_an_slide_project(const jn_mech *m, int mask, double *acc, int ncols) {
  int n = jn_mech_ndof(m);
  double a[JN_NNM_MAX_COORDS];
  for (int j = 0; j < ncols; j++) {
    for (int i = 0; i < n; i++)
      a[i] = acc[(size_t)i * (size_t)ncols + (size_t)j];
    jn_slide_correct(m, mask, a, NULL);
    for (int i = 0; i < n; i++)
      acc[(size_t)i * (size_t)ncols + (size_t)j] = a[i];
  }
}

void jn_an_head_flow(const jn_an_nnm_head *h, const jn_elaw *laws, const double *S, double *F,
                     double *work, int d) {
  jn_series_flow(&h->sp, h->mech, laws, S, F, work, d);
  if (h->slide) jn_an_slide_project(h->mech, h->slide, F + (size_t)h->n * h->sp.nmono, h->sp.nmono);
}

void jn_an_head_cflow(const jn_an_nnm_head *h, const jn_elaw *laws, const double complex *S,
                      double complex *F, double complex *work, int d) {
  jn_cseries_flow(&h->sp, h->mech, laws, S, F, work, d);
  if (h->slide)
    jn_an_slide_project(h->mech, h->slide, (double *)(F + (size_t)h->n * h->sp.nmono),
                        2 * h->sp.nmono);
}

/* Where dampers slide: the rows Rc of V's equations and the basis T of V (jn_an_front), and
 * the scaled state matrix made the sliding flow's, each column's accelerations projected. */
static int sliding_space(jn_ctx *ctx, const jn_mech *m, jn_an_front *f) {
  int n = jn_mech_ndof(m), N = 2 * n, k = 0;
  for (int i = 0; i < m->nslide; i++)
    k += f->slide >> i & 1;
  f->nc = 2 * k;
  f->nr = N - 2 * k;
  f->Rc = jn_calloc(ctx, (size_t)(2 * k * N), sizeof *f->Rc);
  f->T = jn_calloc(ctx, (size_t)N * (size_t)(f->nr > 0 ? f->nr : 1), sizeof *f->T);
  double *work = jn_calloc(ctx, (size_t)N * (size_t)(N + 2 * k), sizeof *work);
  int status = JN_OK;
  if (!f->Rc || !f->T || !work) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  for (int i = 0, p = 0; i < m->nslide; i++) {
    if (!(f->slide >> i & 1)) continue;
    const int *col;
    const double *val;
    int nt = jn_mech_element_aux_row(m, m->slide[i].e, 1, &col, &val);
    for (int t = 0; t < nt; t++) {
      f->Rc[(size_t)(2 * p) * N + col[t]] = val[t];
      f->Rc[(size_t)(2 * p + 1) * N + n + col[t]] = val[t];
    }
    p++;
  }
  /* the modes were found (so the sliding forces are determined and R's rows independent) */
  if (jn_an_null_basis(f->Rc, 2 * k, N, f->T, work) != 0)
    status = jn_fail(ctx, JN_ERR_INTERNAL, "NNM: the sliding rows are dependent");
  for (int c = 0; c < N && status == JN_OK; c++)
    jn_an_slide_project(m, f->slide, f->A + (size_t)c * N + n, 1);

cleanup:
  jn_dealloc(ctx, work);
  return status;
}

int jn_an_solver_init(jn_ctx *ctx, jn_an_solver *b, const jn_an_front *f, int n, int on_v) {
  int N = 2 * n, R = on_v && f->T ? f->nr : N;
  memset(b, 0, sizeof *b);
  b->laws = f->laws;
  b->rows = R;
  b->A = jn_calloc(ctx, (size_t)(R * R), sizeof *b->A);
  b->eig = jn_calloc(ctx, (size_t)R, sizeof *b->eig);
  b->eig_num = jn_calloc(ctx, (size_t)R, sizeof *b->eig_num);
  if (!b->A || !b->eig || !b->eig_num) return JN_ERR_NOMEM;
  if (R == N) {
    memcpy(b->A, f->A, (size_t)(N * N) * sizeof *b->A);
    return JN_OK;
  }
  for (int j = 0; j < R; j++)
    for (int i = 0; i < R; i++) {
      double sum = 0.0;
      for (int c = 0; c < N; c++)
        for (int k = 0; k < N; k++)
          sum += f->T[(size_t)i * N + c] * f->A[(size_t)k * N + c] * f->T[(size_t)j * N + k];
      b->A[(size_t)j * R + i] = sum;
    }
  return JN_OK;
}

void jn_an_solver_free(jn_ctx *ctx, jn_an_solver *b) {
  JN_AN_FREE(ctx, b->A, b->eig, b->eig_num);
  memset(b, 0, sizeof *b);
}

int jn_an_create_end(jn_ctx *ctx, int status, jn_an_solver *b, jn_an_front *f) {
  if (status == JN_ERR_NOMEM) jn_fail(ctx, JN_ERR_NOMEM, "out of memory computing an NNM");
  jn_an_solver_free(ctx, b);
  jn_an_front_free(ctx, f);
  return status;
}

/* Element laws in time scaled by 1/w, F(U, w Vh) / w^2, and the scaled linear state matrix
 * they give, added into A (zeroed). */
static void scaled_laws(const jn_mech *m, const jn_bits *bits, double w, jn_elaw *laws, double *A) {
  int n = jn_mech_ndof(m), N = 2 * n, ne = jn_mech_n_elements(m);
  for (int e = 0; e < ne; e++) {
    const jn_elaw *l = jn_kernel_law(m, e, bits);
    jn_elaw *k = &laws[e];
    *k = *l;
    for (int p = 0; p <= JN_SPRING_MAX_DEGREE; p++)
      k->k[p] = l->k[p] / (w * w);
    k->c1 = l->c1 / w;
    k->cw = l->cw / w; /* c_ref W, linear in the velocities as c1 V */
    k->c3 = l->c3 * w;
    k->f0 = l->f0 / (w * w);
    k->d0 = l->d0 / (w * w);
  }
  for (int i = 0; i < n; i++)
    A[(n + i) * N + i] = 1.0;
  for (int e = 0; e < ne; e++) {
    const int *coord;
    const double *coef;
    int nt = jn_mech_element_row(m, e, &coord, &coef);
    for (int a = 0; a < nt; a++)
      for (int b = 0; b < nt; b++) {
        double wab = -coef[a] * coef[b] / jn_mech_mass(m, coord[a]);
        A[coord[b] * N + n + coord[a]] += wab * laws[e].k[1];
        A[(n + coord[b]) * N + n + coord[a]] += wab * laws[e].c1;
      }
    if (laws[e].cw == 0.0) continue;
    /* a clipped law between its clips: cw R x' along the element's row, R its reference row
     * (another row of the same coordinates), so the damping block is not symmetric */
    const int *rc;
    const double *rv;
    int nr = jn_mech_element_aux_row(m, e, 1, &rc, &rv);
    for (int a = 0; a < nt; a++)
      for (int b = 0; b < nr; b++)
        A[(n + rc[b]) * N + n + coord[a]] -=
            coef[a] * rv[b] * laws[e].cw / jn_mech_mass(m, coord[a]);
  }
}

int jn_an_front_init(jn_ctx *ctx, const jn_mech *m, const jn_bits *bits, int dim, const int *nums,
                     int order, jn_an_front *f) {
  int n = jn_mech_ndof(m), ne = jn_mech_n_elements(m), status = JN_OK, branch = -1;
  char name[64];
  memset(f, 0, sizeof *f);
  /* stops and friction first: whatever their number and the model's size, the reason */
  if ((status = jn_an_smooth_check(ctx, m, "NNM")) != JN_OK) return status;
  if (n > JN_NNM_MAX_COORDS)
    return jn_fail(ctx, JN_ERR_INPUT, "NNM: at most %d coordinates (the model has %d)",
                   JN_NNM_MAX_COORDS, n);
  if ((status = jn_an_branch_read(ctx, m, bits, &branch)) != JN_OK) return status;
  if (order < 1 || order > JN_NNM_MAX_ORDER)
    return jn_fail(ctx, JN_ERR_INPUT, "order %d: out of range, allowed 1 .. %d", order,
                   JN_NNM_MAX_ORDER);
  f->words = jn_an_branch_words(m);
  f->branch = branch;
  f->dim = dim;
  jn_bits_format(bits, jn_mech_n_guards(m), name, sizeof name);
  if (!(f->bits = jn_calloc(ctx, (size_t)f->words, sizeof *f->bits))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  memcpy(f->bits, bits, (size_t)f->words * sizeof *bits);
  if ((status = jn_modes_damped_bits(ctx, m, bits, &f->md)) != JN_OK) goto cleanup;
  for (int a = 0; a < dim; a++) {
    int j = nums[a] - 1;
    if (j < 0 || j >= jn_modes_count(f->md)) {
      status = jn_fail(ctx, JN_ERR_INPUT, "NNM %d: out of range, branch %s has modes 1 .. %d",
                       nums[a], name, jn_modes_count(f->md));
      goto cleanup;
    }
    if (!jn_modes_oscillatory(f->md, j)) {
      status = jn_fail(ctx, JN_ERR_INPUT,
                       "NNM %d of branch %s is overdamped (a real eigenvalue %.6g 1/s): it has no "
                       "oscillating invariant plane",
                       nums[a], name, jn_modes_omega(f->md, j));
      goto cleanup;
    }
    if (a == 1 && nums[1] == nums[0]) {
      status = jn_fail(ctx, JN_ERR_INPUT, "a pair manifold needs two different NNMs");
      goto cleanup;
    }
    f->num[a] = nums[a];
    jn_modes_eigenvalue(f->md, j, &f->lam_re[a], &f->lam_im[a]);
  }
  f->omega = hypot(f->lam_re[0], f->lam_im[0]);
  for (int e = 0; e < ne; e++) {
    if (jn_kernel_lifted(m, e, bits)) {
      status = jn_fail(ctx, JN_ERR_INPUT,
                       "branch %s has a lifted contact: the origin is no equilibrium there, so "
                       "the branch has no normal modes (use a branch with every wheel on the road)",
                       name);
      goto cleanup;
    }
    /* an engaged stop or a valve beyond a knee: a constant force, so no equilibrium at the
     * origin either */
    const jn_elaw *l = jn_kernel_law(m, e, bits);
    if (l->f0 != 0 || l->d0 != 0) {
      status = jn_fail(ctx, JN_ERR_INPUT,
                       "branch %s has element %s in a stop or beyond a valve knee: the origin is "
                       "no equilibrium there, so the branch has no normal modes (use a branch "
                       "clear of the stops and inside the knees)",
                       name, jn_mech_element_name(m, e));
      goto cleanup;
    }
  }
  if ((status = jn_mech_clone(ctx, m, &f->mech)) != JN_OK) goto cleanup;
  f->laws = jn_calloc(ctx, (size_t)ne + 1, sizeof *f->laws);
  f->A = jn_calloc(ctx, (size_t)(4 * n * n), sizeof *f->A);
  if (!f->laws || !f->A) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  scaled_laws(f->mech, bits, f->omega, f->laws, f->A);
  f->slide = m->nslide ? jn_slide_mask(m, bits) : 0;
  if (f->slide) status = sliding_space(ctx, f->mech, f);

cleanup:
  if (status == JN_ERR_NOMEM) jn_fail(ctx, JN_ERR_NOMEM, "out of memory computing an NNM");
  if (status != JN_OK) jn_an_front_free(ctx, f);
  return status;
}
