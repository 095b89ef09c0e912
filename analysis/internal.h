/* Private to analysis/: what a branch is for an analysis (a bit vector of any width, with its
 * int form where it fits), and the front end both NNM methods share: the validation of a
 * request, the damped modes of the branch, the element laws of the branch scaled to time
 * 1/|lambda| and the scaled linear state matrix they give. */
#ifndef JOUNCE_ANALYSIS_INTERNAL_H
#define JOUNCE_ANALYSIS_INTERNAL_H

#include <complex.h>

#include "analysis/series.h"
#include "jounce/hybrid.h"
#include "jounce/modes.h"
#include "jounce/nnm.h"
#include "jounce/settle.h"
#include "models/kernel.h"

/* The bit vector of int branch `branch` into bits (JN_BITS_WORDS(guards), at least one word):
 * 0 .. 2^guards - 1 with up to JN_BRANCH_MAX_BITS guards, any branch >= 0 beyond (its bits
 * are the low ones, the others clear). Returns a status with the message in ctx. */
int jn_an_branch_bits(jn_ctx *ctx, const jn_mech *m, int branch, jn_bits *bits);
/* Checks that bits names a branch of m (no bit beyond the guards); the int form, or -1 when
 * it does not fit an int, into *branch. */
int jn_an_branch_read(jn_ctx *ctx, const jn_mech *m, const jn_bits *bits, int *branch);
/* JN_ERR_INPUT naming `what` ("NNM", ...) where the model has rigid stops or dry friction
 * (jounce/hybrid.h): the analyses built on a smooth branch flow do not apply there. */
int jn_an_smooth_check(jn_ctx *ctx, const jn_mech *m, const char *what);
/* The number of words a branch of m takes (at least one). */
static inline int jn_an_branch_words(const jn_mech *m) {
  int w = JN_BITS_WORDS(jn_mech_n_guards(m));
  return w > 0 ? w : 1;
}

/* The 2 x 2 Jacobian of the reduced dynamics jn_nnm_master_rate at w (column-major, the CSC
 * values of a dense 2 x 2), by central differences: it only steers an implicit integrator's
 * Newton iteration. */
void jn_an_master_jacobian(const jn_nnm *nn, const double *w, double *J);

/* The manifold table's slots (analysis/manifold_table.c): one per branch asked for, numbered
 * in the order of first use. jn_an_table_slot finds or adds the slot of bits (checked against
 * the model's guards); slot_get computes its NNM on first use (a failure is remembered). */
int jn_an_table_slot(jn_nnm_table *t, const jn_bits *bits, int *slot);
const jn_bits *jn_an_table_slot_bits(const jn_nnm_table *t, int slot);
const jn_nnm *jn_an_table_slot_peek(const jn_nnm_table *t, int slot);
int jn_an_table_slot_get(jn_nnm_table *t, int slot, const jn_nnm **out);
/* The slot of the branch that slot `slot`'s manifold point at (u = amp, v = 0) enters by the
 * start rule (-1 where the branch has no such NNM). */
int jn_an_table_entered(jn_nnm_table *t, int slot, double amp, int *entered);
/* The start rule followed from branch 0 at (u = amp, v = 0): the branch whose manifold point
 * the start rule puts in the branch itself, reached from branch 0 through the branches each
 * point enters, into *slot, or -1 when the path comes back to a branch, reaches one without
 * the NNM or runs JN_TABLE_START_STEPS long. path gets the branches it went through
 * ("0 -> 0x5 -> 0x5"). Fails only on bad input or memory. */
int jn_an_table_start(jn_nnm_table *t, double amp, int *slot, char *path, size_t len);

/* Room for one more element in the growing array *items of *cap elements of `size` bytes
 * holding `count`: doubles the capacity (from `first`) when it is full. JN_ERR_NOMEM (the
 * array kept) when that fails. */
int jn_an_room(jn_ctx *ctx, void **items, int *cap, int count, size_t size, int first);

/* Keeps in inf the nearest internal resonance so far: dist from slave eigenvalue eig (of
 * linear mode num) at the monomial of degrees (p, q). */
void jn_an_note_resonance(jn_nnm_order_info *inf, double dist, double complex eig, int num, int p,
                          int q);

/* Frees every block of a list (NULL entries are fine): the solvers' scratch. */
void jn_an_free_blocks(jn_ctx *ctx, void *const *blocks, size_t n);
/* The deviation delta = |r| / |y| of state y (2n values) from the manifold point ym, both
 * scaled with the velocities over omega (design notes), r the scaled differences (may be
 * NULL), coordinate `skip` and its velocity left out of r (-1: none): both NNM methods'
 * deviation. */
double jn_an_deviation(int n, double omega, const double *y, const double *ym, int skip, double *r);
#define JN_AN_FREE(ctx, ...)                                                                       \
  do {                                                                                             \
    void *const blocks_[] = {__VA_ARGS__};                                                         \
    jn_an_free_blocks(ctx, blocks_, sizeof blocks_ / sizeof *blocks_);                             \
  } while (0)

/* What both NNM methods start from. */
typedef struct {
  jn_mech *mech; /* a copy of the model, handed to the object */
  jn_modes *md;  /* the damped modes of the branch */
  jn_bits *bits; /* the branch */
  int words;     /* its length */
  int branch;    /* its int form, or -1 */
  int dim;       /* master pairs: 1 or 2 */
  int num[2];    /* the NNMs (1-based) */
  double lam_re[2], lam_im[2];
  double omega;  /* |lambda| of the first NNM: the time scale */
  jn_elaw *laws; /* per element, F(U, w Vh) / w^2 in the branch */
  double *A;     /* the scaled linear state matrix, 2 ndof square, column-major */
  /* Where on-off dampers slide (models/slide.c), the flow keeps R x and R x' constant, and
   * the manifolds of the origin lie in V = {R x = 0, R x' = 0}: the flow there is smooth, but
   * off V it has a double zero eigenvalue per sliding damper (a Jordan block), an exact
   * resonance of every p = q monomial of an undamped master. So the solvers work in V: */
  int slide;  /* the mask of the sliding dampers (jn_slide_mask), 0: none */
  int nc;     /* 2 k: the rows of Rc */
  double *Rc; /* nc x 2 ndof, row-major: [R_i 0] and [0 R_i] per sliding damper i */
  int nr;     /* the dimension of V, 2 ndof - nc */
  double *T;  /* 2 ndof x nr, column-major, orthonormal columns spanning V; NULL: no slide */
} jn_an_front;

/* An orthonormal basis Q (n x (n - k), column-major) of the null space of the k independent
 * rows of R (row-major k x n); work: n (n + k) values; -1 where the rows are dependent
 * (analysis/modes.c). */
int jn_an_null_basis(const double *R, int k, int n, double *Q, double *work);
/* The accelerations of a flow series of branch `mask`'s sliding flow: every column j < ncols
 * of the ndof rows acc (row i at acc + i ncols) projected by the sliding forces, as
 * jn_slide_correct does to one acceleration vector (it is linear in it); a complex series is
 * 2 nmono real columns. */
void jn_an_slide_project(const jn_mech *m, int mask, double *acc, int ncols);

/* Validates (coordinates <= JN_NNM_MAX_COORDS, the branch, the order, the
 * NNMs: in range, oscillating, distinct; no lifted contact in the branch) and builds the
 * front. On failure f holds nothing to free; otherwise jn_an_front_free. */
int jn_an_front_init(jn_ctx *ctx, const jn_mech *m, const jn_bits *bits, int dim, const int *nums,
                     int order, jn_an_front *f);
void jn_an_front_free(jn_ctx *ctx, jn_an_front *f);
/* What both NNM objects (analysis/nnm.c, analysis/nnm_param.c) hold alike: their context,
 * the model copy and the branch handed over by the front end, the coordinates, the order with
 * its series space (2 dim variables) and the conditioning per degree (order + 1). */
typedef struct {
  jn_ctx *ctx;
  jn_mech *mech; /* own copy */
  jn_bits *bits; /* the branch */
  int n, order, branch;
  jn_series_space sp;
  jn_nnm_order_info *info;
  int slide; /* the front's mask of sliding dampers */
} jn_an_nnm_head;
/* Fills h (n coordinates, `order`): the model copy and the branch taken over from the front,
 * the series space and the info array made. On failure h holds what it took: free it with
 * jn_an_head_free, which frees what h holds (not h). */
int jn_an_head_take(jn_an_nnm_head *h, jn_ctx *ctx, int n, int order, jn_an_front *f);
void jn_an_head_free(jn_an_nnm_head *h);
/* The flow series F of the state series S on h's branch (jn_series_flow with the scaled
 * laws), its accelerations projected where dampers slide; real and complex. */
void jn_an_head_flow(const jn_an_nnm_head *h, const jn_elaw *laws, const double *S, double *F,
                     double *work, int d);
void jn_an_head_cflow(const jn_an_nnm_head *h, const jn_elaw *laws, const double complex *S,
                      double complex *F, double complex *work, int d);

#endif
