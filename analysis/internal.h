/* Private to analysis/: what a branch is for an analysis (a bit vector of any width, with its
 * int form where it fits), and the front end both NNM methods share: the validation of a
 * request, the damped modes of the branch, the element laws of the branch scaled to time
 * 1/|lambda| and the scaled linear state matrix they give. */
#ifndef JOUNCE_ANALYSIS_INTERNAL_H
#define JOUNCE_ANALYSIS_INTERNAL_H

#include "jounce/hybrid.h"
#include "jounce/modes.h"
#include "jounce/nnm.h"
#include "models/kernel.h"

/* The bit vector of int branch `branch` into bits (JN_BITS_WORDS(guards), at least one word):
 * 0 .. 2^guards - 1 with up to JN_BRANCH_MAX_BITS guards, any branch >= 0 beyond (its bits
 * are the low ones, the others clear). Returns a status with the message in ctx. */
int jn_an_branch_bits(jn_ctx *ctx, const jn_mech *m, int branch, jn_bits *bits);
/* Checks that bits names a branch of m (no bit beyond the guards); the int form, or -1 when
 * it does not fit an int, into *branch. */
int jn_an_branch_check(jn_ctx *ctx, const jn_mech *m, const jn_bits *bits, int *branch);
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

/* Frees every block of a list (NULL entries are fine): the solvers' scratch. */
void jn_an_free_blocks(jn_ctx *ctx, void *const *blocks, size_t n);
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
} jn_an_front;

/* Validates (coordinates <= JN_NNM_MAX_COORDS, the branch, the order, the
 * NNMs: in range, oscillating, distinct; no lifted contact in the branch) and builds the
 * front. On failure f holds nothing to free; otherwise jn_an_front_free. */
int jn_an_front_init(jn_ctx *ctx, const jn_mech *m, const jn_bits *bits, int dim, const int *nums,
                     int order, jn_an_front *f);
void jn_an_front_free(jn_ctx *ctx, jn_an_front *f);
/* Hands the model copy, the branch bits and the int branch over to an NNM object. */
void jn_an_front_move(jn_an_front *f, jn_mech **mech, jn_bits **bits, int *branch);

#endif
