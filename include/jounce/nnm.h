/* Nonlinear normal modes by the Shaw-Pierre method (the paper's eqs. 3.1-3.4): the invariant
 * manifold of the damped flow of one branch, tangent at the origin to the real plane of a
 * damped eigenpair, written as a graph over a master pair (u, v) = (x_k, x_k'), every other
 * coordinate and velocity a power series x_i = X_i(u, v), x_i' = Y_i(u, v) to total degree K.
 * The series is solved degree by degree, one linear system per degree, with every element law
 * applied exactly to truncated series. A two-mode (four-dimensional) manifold over two master
 * pairs (u1, v1, u2, v2) is built the same way, for modes in internal resonance. Each branch of
 * a piecewise model has its own manifold (its laws are smooth polynomials).
 *
 * NNMs are numbered 1, 2, ... by increasing |lambda| of the damped eigenvalue in that branch,
 * like the JSON and the command line (jounce/modes.h indices are 0-based array indices: NNM j
 * is linear mode j - 1). The master vector w holds (u, v) (or (u1, v1, u2, v2)) in SI units;
 * states are [x, x'] (2 ndof values). */
#ifndef JOUNCE_NNM_H
#define JOUNCE_NNM_H

#include "jounce/limits.h"
#include "jounce/mech.h"
#include "jounce/system.h"

#ifdef __cplusplus
extern "C" {
#endif

#define JN_NNM_DEFAULT_ORDER 7
/* JN_NNM_MAX_ORDER, JN_NNM_MAX_TERMS and JN_NNM_MAX_COORDS: jounce/limits.h */
/* At a degree whose linear system has rcond below this, or whose nearest internal resonance
 * |p lambda + q conj(lambda) - mu| / |lambda| is below this, the order info says warn. */
#define JN_NNM_RCOND_WARN 1e-10
#define JN_NNM_RESONANCE_WARN 0.05

typedef struct {
  int degree;
  int n_unknowns;     /* size of the degree's linear system */
  double rcond;       /* LAPACK dgecon (1-norm), the system in time scaled by 1/|lambda| */
  double resonance;   /* min |sum_a (p_a lambda_a + q_a conj lambda_a) - mu| / |lambda_1| */
  int resonance_nnm;  /* the slave mode (1-based number) of that mu */
  int p, q;           /* exponents on lambda and on conj(lambda) (summed over master modes) */
  int resonance_conj; /* mu is the conjugate (Im < 0) of that mode's eigenvalue */
  int warn;           /* rcond or resonance below its threshold */
} jn_nnm_order_info;

typedef struct jn_nnm jn_nnm;

/* NNM `nnm` (1-based) of `branch`, master coordinate `master` (0 .. ndof-1, or -1 for the
 * coordinate that dominates the linear mode shape), to total degree `order` (1 ..
 * JN_NNM_MAX_ORDER). The object keeps its own copy of the model. Fails (JN_ERR_INPUT) for an
 * overdamped mode, a master that does not move in the mode (the graph over it would not exist)
 * or a branch with a lifted contact (the origin is no equilibrium there). */
JN_API int jn_nnm_create(jn_ctx *ctx, const jn_mech *m, int branch, int nnm, int master, int order,
                         jn_nnm **out);
/* The four-dimensional manifold of two modes over two master coordinates (masters may hold
 * -1 for the default; they must differ). */
JN_API int jn_nnm_create_pair(jn_ctx *ctx, const jn_mech *m, int branch, const int nnm[2],
                              const int master[2], int order, jn_nnm **out);
/* The same for a branch given as a bit vector (any number of guards, jounce/system.h);
 * jn_nnm_create is its int form. */
JN_API int jn_nnm_create_bits(jn_ctx *ctx, const jn_mech *m, const jn_bits *branch, int nnm,
                              int master, int order, jn_nnm **out);
JN_API int jn_nnm_create_pair_bits(jn_ctx *ctx, const jn_mech *m, const jn_bits *branch,
                                   const int nnm[2], const int master[2], int order, jn_nnm **out);
JN_API void jn_nnm_free(jn_nnm *nnm);

JN_API int jn_nnm_ndof(const jn_nnm *nnm);
JN_API int jn_nnm_dim(const jn_nnm *nnm); /* master pairs: 1, or 2 for a pair manifold */
JN_API int jn_nnm_order(const jn_nnm *nnm);
/* The branch: its int form (-1 when the mask does not fit an int), its bit vector. */
JN_API int jn_nnm_branch(const jn_nnm *nnm);
JN_API const jn_bits *jn_nnm_branch_bits(const jn_nnm *nnm);
JN_API int jn_nnm_number(const jn_nnm *nnm, int a); /* the NNM number of master pair a */
JN_API int jn_nnm_master(const jn_nnm *nnm, int a); /* the master coordinate of pair a */
/* |lambda| (rad/s) and lambda (Im > 0) of the linear mode of pair a. */
JN_API double jn_nnm_omega(const jn_nnm *nnm, int a);
JN_API void jn_nnm_lambda(const jn_nnm *nnm, int a, double *re, double *im);
/* Degree d = 2 .. order: the conditioning of that degree's solve. */
JN_API const jn_nnm_order_info *jn_nnm_info(const jn_nnm *nnm, int degree);
/* max |residual| of the linear order (the eigenplane in the invariance equations), scaled. */
JN_API double jn_nnm_linear_residual(const jn_nnm *nnm);

/* The series: n_terms monomials; term t has exponents exps[2 dim] over (u1, v1[, u2, v2]);
 * coef(c, t) is the SI coefficient of state component c (0 .. 2 ndof - 1) on that monomial.
 * Master components have coefficient 1 on their own variable and 0 elsewhere. */
JN_API int jn_nnm_n_terms(const jn_nnm *nnm);
JN_API void jn_nnm_term_exps(const jn_nnm *nnm, int t, int *exps);
JN_API double jn_nnm_coef(const jn_nnm *nnm, int c, int t);

/* The state on the manifold at master vector w (2 dim values) into y (2 ndof values). */
JN_API void jn_nnm_eval(const jn_nnm *nnm, const double *w, double *y);
/* The same and its tangent: dy (2 ndof x 2 dim, column-major, column b = d y / d w_b). */
JN_API void jn_nnm_eval_tangent(const jn_nnm *nnm, const double *w, double *y, double *dy);
/* The reduced dynamics w' on the manifold, (v_a, f_{k_a}) with the forces of the full model
 * evaluated at the manifold point (exact), or the truncated series of that composition. */
JN_API void jn_nnm_master_rate(const jn_nnm *nnm, const double *w, double *wdot);
JN_API void jn_nnm_master_rate_series(const jn_nnm *nnm, const double *w, double *wdot);
/* The invariance residual of eq. (3.3) at w: r = (d y / d w) w' - f(y), 2 ndof values (m/s in
 * the position rows, m/s^2 in the velocity rows; zero in the master rows). */
JN_API void jn_nnm_residual(const jn_nnm *nnm, const double *w, double *r);
/* The scaled norm |(r_x / w, r_y / w^2)| (m) of a residual r (2 ndof values) of an NNM with
 * time scale w = |lambda|: the measure of jounce nnm --check, both methods. */
JN_API double jn_nnm_residual_scaled(int ndof, double omega, const double *r);
/* max of jn_nnm_residual_scaled of jn_nnm_residual over the disc |(u, v / w)| <= amp of a
 * one-mode manifold (rings of radius amp k / 8, k = 1 .. 8, 48 angles each; w = |lambda|),
 * m: part (a) of jn_nnm_check. */
JN_API double jn_nnm_disc_residual(const jn_nnm *nnm, double amp);
/* The masters of a full state y. */
JN_API void jn_nnm_masters(const jn_nnm *nnm, const double *y, double *w);
/* Deviation of state y from the manifold (design notes): r = slave x_i - X_i(u, v) and
 * (y_i - Y_i(u, v)) / w, delta = |r| / |s|, s = y with every velocity divided by w, w =
 * |lambda| of the (first) mode. r (may be NULL) gets 2 ndof values, zero in the master rows.
 * Returns delta (0 for y = 0). */
JN_API double jn_nnm_deviation(const jn_nnm *nnm, const double *y, double *r);
/* The flow of the full model in the manifold's branch at state y: ydot = [x', x''] (2 ndof). */
JN_API void jn_nnm_flow(const jn_nnm *nnm, const double *y, double *ydot);
/* Its Jacobian d ydot / d y, dense 2 ndof x 2 ndof, column-major. */
JN_API void jn_nnm_flow_jacobian(const jn_nnm *nnm, const double *y, double *J);

/* ---- accuracy (analysis/nnm_check.c) ---------------------------------------------------- */

/* The smooth flow of the manifold's branch as a one-branch system (no guards): for a smooth
 * model the full model itself, for a piecewise one the branch's laws held fixed. The system
 * references `nnm`, which must outlive it. */
JN_API int jn_nnm_branch_system(jn_ctx *ctx, const jn_nnm *nnm, jn_system **out);

typedef struct {
  double amp;          /* the amplitude checked, m (or rad) */
  double residual;     /* max over the disc |(u, v / w)| <= amp of |(r_x / w, r_y / w^2)|, m */
  double drift;        /* max over the run of |r| of jn_nnm_deviation (velocities / w), m */
  double max_delta;    /* max over the run of delta (design notes) while |s| >= amp / 100 */
  double t_end;        /* the run: `periods` damped periods 2 pi / Im(lambda), s */
  int residual_points; /* points sampled on the disc */
} jn_nnm_check_result;

/* (a) the invariance residual of eq. (3.3) over the disc (polar grid; random points on the
 * 4-D ball for a pair manifold) and (b) the drift off the manifold of the branch's flow started
 * on it at u = amp, v = 0, integrated by jn_sim (rtol 1e-11) for `periods` periods. */
JN_API int jn_nnm_check(jn_ctx *ctx, const jn_nnm *nnm, double amp, double periods,
                        jn_nnm_check_result *out);

/* ---- reduced-order model (analysis/rom.c) ----------------------------------------------- */

/* The one-degree-of-freedom dynamics on NNM `nnm` as a hybrid automaton over w = (u, v): in
 * branch b the flow is the master rate on branch b's manifold (jn_nnm_master_rate), each
 * damper's guard is its V_e evaluated on that manifold, and at a switch the master pair is
 * kept and the state moves to the next branch's manifold. The manifolds of every branch are
 * built to `order` over one master (given, or the coordinate that dominates branch 0's mode):
 * all of them up front where there are at most 2^JN_TABLE_MAX_ENUM_GUARDS (jounce/limits.h),
 * else each when the motion first enters its branch. Any number of guards: up to
 * JN_BRANCH_MAX_BITS the automaton's branch is the mask; beyond, it is the number of the
 * visited branch in the order of first visit (jn_rom_branch_name writes its bits). Models
 * with unilateral contacts are refused (a lifted branch has no NNM). */
typedef struct jn_rom jn_rom;
JN_API int jn_rom_create(jn_ctx *ctx, const jn_mech *m, int nnm, int master, int order,
                         jn_rom **out);
JN_API void jn_rom_free(jn_rom *rom);
JN_API const jn_system *jn_rom_system(const jn_rom *rom);
JN_API const jn_nnm *jn_rom_manifold(const jn_rom *rom, int branch);
/* The full state y0 on the manifold at w0 = (u, v) of the branch the motion starts in: the
 * lowest self-consistent branch, whose manifold point the model's start rule puts in that
 * branch itself (beyond JN_TABLE_MAX_ENUM_GUARDS guards: the one the start rule leads to from
 * branch 0, for a start from rest, v = 0). When there is none, *branch is -1 and y0 is on
 * branch 0's manifold. */
JN_API void jn_rom_start(const jn_rom *rom, const double *w0, double *y0, int *branch);
/* Every coordinate and velocity from the reduced state w in `branch` (NAN where the branch
 * has no such NNM). */
JN_API void jn_rom_rebuild(const jn_rom *rom, const double *w, int branch, double *y);
/* The automaton branch as the branch text of jounce/system.h (the mask in decimal below 2^30,
 * else 0x...); returns the length it needs, as snprintf. */
JN_API int jn_rom_branch_name(const jn_rom *rom, int branch, char *buf, size_t len);

#ifdef __cplusplus
}
#endif
#endif
