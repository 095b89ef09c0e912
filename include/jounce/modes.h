/* Linear modes of a model in the mechanical form. Undamped: the symmetric generalised
 * eigenproblem K phi = w^2 M phi with K = B^T diag(k1_e) B (each spring's linear term), the
 * shapes normalised to unit Euclidean length as in the paper's Fig. 3. Damped, per branch: the
 * eigenvalues lambda of the 2n x 2n state matrix [[0, I], [-M^-1 K, -M^-1 C_b]], C_b =
 * B^T diag(c1_e[b]) B (each damper's linear coefficient in branch b). In both cases modes are
 * numbered 1, 2, ... by increasing |lambda| (the undamped w); a complex-conjugate pair is one
 * mode, an overdamped (real) eigenvalue is a mode of its own. Near-degenerate and
 * near-resonant pairs of modes are listed. */
#ifndef JOUNCE_MODES_H
#define JOUNCE_MODES_H

#include "jounce/mech.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Pairs flagged by jn_modes_*: |w_b - w_a| / w_b below this is near-degenerate ... */
#define JN_MODES_DEGENERATE_TOL 0.05
/* ... and |w_b - r w_a| / w_b below this, for an integer r in 2 .. JN_MODES_RESONANCE_MAX,
 * near-resonant (an internal r:1 resonance, a small divisor for the NNM series). */
#define JN_MODES_RESONANT_TOL 0.02
#define JN_MODES_RESONANCE_MAX 9

typedef struct {
  int a, b;        /* mode indices (0-based), w_a <= w_b */
  int ratio;       /* 1: near-degenerate; r >= 2: w_b close to r w_a */
  double detuning; /* |w_b - ratio w_a| / w_b */
} jn_mode_pair;

typedef struct jn_modes jn_modes;

/* The linear stiffness K = B^T diag(k1) B and damping C = B^T diag(c1[branch bits]) B, dense
 * n x n, column-major (symmetric, so the layout is moot). Either pointer may be NULL. */
JN_API void jn_mech_linear_matrices(const jn_mech *m, int branch, double *K, double *C);
/* The same for a branch given as a bit vector (any number of guards, jounce/system.h). */
JN_API void jn_mech_linear_matrices_bits(const jn_mech *m, const jn_bits *bits, double *K,
                                         double *C);

/* Undamped modes (damping ignored). */
JN_API int jn_modes_undamped(jn_ctx *ctx, const jn_mech *m, jn_modes **out);
/* Damped modes of `branch` (0 .. 2^guards - 1). */
JN_API int jn_modes_damped(jn_ctx *ctx, const jn_mech *m, int branch, jn_modes **out);
/* Damped modes of the branch `bits` (JN_BITS_WORDS(guards) words, at least one), for any
 * number of guards; jn_modes_damped is its int form, for masks that fit an int. */
JN_API int jn_modes_damped_bits(jn_ctx *ctx, const jn_mech *m, const jn_bits *bits, jn_modes **out);
JN_API void jn_modes_free(jn_modes *modes);

/* The per-mode accessors below take j in 0 .. count - 1 (and pairs i in 0 .. n_pairs - 1);
 * any other index gives NAN, NULL or -1. */
JN_API int jn_modes_count(const jn_modes *modes);
JN_API int jn_modes_ndof(const jn_modes *modes);
JN_API int jn_modes_is_damped(const jn_modes *modes);
JN_API int jn_modes_branch(const jn_modes *modes);
/* Damped modes of a branch where k on-off semi-active dampers slide on their switching
 * surfaces W_i = R_i x' = 0 (Filippov): k, else 0. Their modes are those of the sliding flow
 * (the branch's accelerations with the dampers' forces that keep every W_i' = 0) on the
 * invariant subspace R x = 0, R x' = 0: 2(n - k) eigenvalues. The flow of the sliding
 * surface has k more, each exactly zero (R x is constant while sliding: every value of it is
 * held), and the direction off the surface (R x') none; neither is listed as a mode. */
JN_API int jn_modes_n_sliding(const jn_modes *modes);
/* The element of sliding damper i (0 .. jn_modes_n_sliding - 1), else -1. */
JN_API int jn_modes_sliding_element(const jn_modes *modes, int i);
/* Mode j (0-based): w in rad/s (|lambda|, or the undamped natural frequency), w / (2 pi),
 * the damping ratio -Re(lambda)/|lambda| (0 undamped), lambda itself (Im >= 0; undamped:
 * i w), whether it is oscillatory (a complex pair; always for undamped). */
JN_API double jn_modes_omega(const jn_modes *modes, int j);
JN_API double jn_modes_frequency_hz(const jn_modes *modes, int j);
JN_API double jn_modes_damping_ratio(const jn_modes *modes, int j);
JN_API void jn_modes_eigenvalue(const jn_modes *modes, int j, double *re, double *im);
JN_API int jn_modes_oscillatory(const jn_modes *modes, int j);
/* The shape of mode j over the n coordinates: unit Euclidean length, the largest component
 * real and positive. Undamped shapes are real (imaginary part zero). For a damped mode this
 * is the position part phi of the state eigenvector [phi; lambda phi]. */
JN_API const double *jn_modes_shape_re(const jn_modes *modes, int j);
JN_API const double *jn_modes_shape_im(const jn_modes *modes, int j);
/* The coordinate with the largest |phi_i| in mode j. */
JN_API int jn_modes_dominant(const jn_modes *modes, int j);

JN_API int jn_modes_n_pairs(const jn_modes *modes);
JN_API const jn_mode_pair *jn_modes_pair(const jn_modes *modes, int i);

#ifdef __cplusplus
}
#endif
#endif
