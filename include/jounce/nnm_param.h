/* Nonlinear normal modes by the parametrisation method (the approach of SSMTool and MORFE):
 * the invariant manifold of one damped eigenpair of a branch as a map y = W(z, conj z) from a
 * complex normal coordinate z, and the reduced dynamics on it z' = R(z, conj z), both power
 * series to total degree K in (z, conj z), solved degree by degree from the invariance
 * equation DW(z) R(z) = F(W(z)). Unlike the Shaw-Pierre graph (jounce/nnm.h) no coordinate is
 * singled out: the manifold need not be a graph over a master pair, and the style decides
 * which monomials the reduced dynamics keeps. A master coordinate is still chosen, only to
 * normalise z (the master's linear part is u = Re z) and to compare with the graph method at
 * equal master values (jn_nnm_param_from_masters, jn_nnm_param_check).
 *
 * Conventions: z = xi[0] + i xi[1] (m, or rad, like the master); states y = [x, x'] in SI;
 * NNMs are numbered 1, 2, ... by increasing |lambda| in the branch, as for jn_nnm_create. */
#ifndef JOUNCE_NNM_PARAM_H
#define JOUNCE_NNM_PARAM_H

#include "jounce/mech.h"
#include "jounce/nnm.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  /* Complex normal form: R keeps only the monomials z^(q+1) conj(z)^q, resonant with lambda in
   * the conservative limit (Im of (q + 1) lambda + q conj(lambda) equals Im lambda), so
   * R = z g(|z|^2) and the backbone (frequency and decay against amplitude) is g itself. */
  JN_PARAM_NORMAL_FORM = 0,
  /* Graph over the linear modal plane (SSMTool's "graph" style): R keeps every monomial and W
   * has no component along the eigenvectors beyond degree 1. The same manifold, another
   * parametrisation; R is not polar-decoupled, so there is no backbone. */
  JN_PARAM_GRAPH_STYLE = 1
} jn_param_style;

/* "normal-form", "graph". */
JN_API const char *jn_param_style_name(jn_param_style style);
JN_API int jn_param_style_from_name(const char *name, jn_param_style *out);

typedef struct jn_nnm_param jn_nnm_param;

/* NNM `nnm` of `branch` to total degree `order`, master `master` as for jn_nnm_create
 * (jounce/nnm.h; here the master only normalises z), in the given style, with its own copy of
 * the model. Fails as that does (JN_ERR_INPUT), and (JN_ERR_SOLVER) where a degree's system is
 * singular (an exact outer resonance). */
JN_API int jn_nnm_param_create(jn_ctx *ctx, const jn_mech *m, int branch, int nnm, int master,
                               int order, jn_param_style style, jn_nnm_param **out);
/* The same for a branch given as a bit vector (any number of guards, jounce/system.h). */
JN_API int jn_nnm_param_create_bits(jn_ctx *ctx, const jn_mech *m, const jn_bits *branch, int nnm,
                                    int master, int order, jn_param_style style,
                                    jn_nnm_param **out);
JN_API void jn_nnm_param_free(jn_nnm_param *p);

JN_API int jn_nnm_param_ndof(const jn_nnm_param *p);
JN_API int jn_nnm_param_order(const jn_nnm_param *p);
JN_API int jn_nnm_param_branch(const jn_nnm_param *p);
JN_API int jn_nnm_param_number(const jn_nnm_param *p);
JN_API int jn_nnm_param_master(const jn_nnm_param *p);
JN_API jn_param_style jn_nnm_param_style(const jn_nnm_param *p);
/* The object's own copy of the model. */
JN_API const jn_mech *jn_nnm_param_mech(const jn_nnm_param *p);
/* |lambda| (rad/s) and lambda (Im > 0) of the linear mode. */
JN_API double jn_nnm_param_omega(const jn_nnm_param *p);
JN_API void jn_nnm_param_lambda(const jn_nnm_param *p, double *re, double *im);
/* Degree d = 2 .. order: the smallest rcond of that degree's monomial systems (each one
 * complex, 2 ndof + kept unknowns, in time scaled by 1/|lambda|), the nearest outer resonance
 * |p lambda + q conj(lambda) - mu| / |lambda| over the eigenvalues mu the style does not absorb
 * into R, and the total number of unknowns; NULL outside 2 .. order. */
JN_API const jn_nnm_order_info *jn_nnm_param_info(const jn_nnm_param *p, int degree);

/* The series: n_terms monomials z^p conj(z)^q (exps[0] = p, exps[1] = q). W's coefficient of
 * state component c (0 .. 2 ndof - 1) and R's (z' = sum r_pq z^p conj(z)^q) are complex, SI
 * (m per m^(p+q), velocity rows per s, R per s); W is real: w_qp = conj(w_pq). */
JN_API int jn_nnm_param_n_terms(const jn_nnm_param *p);
JN_API void jn_nnm_param_term_exps(const jn_nnm_param *p, int t, int *exps);
JN_API void jn_nnm_param_w_coef(const jn_nnm_param *p, int c, int t, double *re, double *im);
JN_API void jn_nnm_param_r_coef(const jn_nnm_param *p, int t, double *re, double *im);

/* The state on the manifold at z = xi[0] + i xi[1] into y (2 ndof values). */
JN_API void jn_nnm_param_eval(const jn_nnm_param *p, const double *xi, double *y);
/* The same and its tangent dy (2 ndof x 2, column-major: d y / d xi_0, d y / d xi_1). */
JN_API void jn_nnm_param_eval_tangent(const jn_nnm_param *p, const double *xi, double *y,
                                      double *dy);
/* The reduced dynamics: xidot = (Re R, Im R) at z. */
JN_API void jn_nnm_param_rate(const jn_nnm_param *p, const double *xi, double *xidot);
/* The flow of the full model in the manifold's branch, ydot = [x', x''] (2 ndof values). */
JN_API void jn_nnm_param_flow(const jn_nnm_param *p, const double *y, double *ydot);
/* The invariance residual DW(z) R(z) - F(W(z)) (2 ndof values, m/s and m/s^2): it includes
 * the error of the truncated R as well as that of the manifold. */
JN_API void jn_nnm_param_residual(const jn_nnm_param *p, const double *xi, double *r);
/* The residual of the manifold as a set, defined exactly as jn_nnm_residual for the graph
 * method: at y = W(z), the tangent vector whose master components are the master components
 * of F(y), minus F(y) (zero in the master rows). Independent of R and of how z parametrises
 * the manifold, so both methods are measured by one yardstick. */
JN_API void jn_nnm_param_residual_graph(const jn_nnm_param *p, const double *xi, double *r);

/* The z on the manifold whose master values are w = (u, v) (SI): Newton on (xi_0, xi_1) from
 * `guess` (NULL: the linear inverse). Returns JN_OK, or JN_ERR_SOLVER where it does not
 * converge (the manifold folds over the master, or does not reach w within its series). */
JN_API int jn_nnm_param_from_masters(const jn_nnm_param *p, const double *w, const double *guess,
                                     double *xi);
/* Deviation of state y from the manifold, as jn_nnm_deviation for the graph: r = y - W(z) with
 * z from y's master values (velocities divided by w = |lambda|), delta = |r| / |s|. `xi` holds
 * a guess (may be NULL) and receives z. Returns delta, or -1 where z is not found. */
JN_API double jn_nnm_param_deviation(const jn_nnm_param *p, const double *y, double *xi, double *r);

/* Backbone, normal-form style only: at |z| = rho, g = R(z) / z = lambda + sum_q r_q rho^(2q)
 * does not depend on arg z, so rho' = Re(g) rho and arg(z)' = Im(g) exactly on the reduced
 * dynamics: frequency Im(g), damping ratio -Re(g) / |g| (the linear mode's at rho = 0).
 * amp is the master amplitude max over arg z of |u| on the manifold (sampled finely). */
typedef struct {
  double rho;          /* |z|, m */
  double amp;          /* max |u| over the orbit of that rho, m */
  double omega;        /* Im g, rad/s */
  double frequency_hz; /* omega / (2 pi) */
  double decay;        /* -Re g, 1/s */
  double damping;      /* -Re g / |g| */
} jn_nnm_param_backbone_point;
JN_API int jn_nnm_param_backbone(jn_ctx *ctx, const jn_nnm_param *p, double rho,
                                 jn_nnm_param_backbone_point *out);
/* The rho whose backbone amp equals `amp` (bisection); JN_ERR_SOLVER where not reached. */
JN_API int jn_nnm_param_backbone_at(jn_ctx *ctx, const jn_nnm_param *p, double amp,
                                    jn_nnm_param_backbone_point *out);

/* ---- accuracy (analysis/nnm_param_check.c) --------------------------------------------- */

typedef struct {
  double amp;          /* the amplitude checked, in the master's unit */
  double residual;     /* max over |(u, v / w)| <= amp of jn_nnm_param_residual_graph, scaled
                        * |(r_x / w, r_y / w^2)| in m: the graph method's measure */
  double residual_r;   /* the same over jn_nnm_param_residual (manifold and R) */
  double drift;        /* max over the run of |r| of jn_nnm_param_deviation, m */
  double max_delta;    /* max of delta while |s| >= amp / 100 */
  double t_end;        /* `periods` damped periods 2 pi / Im(lambda), s */
  double rho_max;      /* the largest |z| met on the disc */
  int residual_points; /* disc points sampled */
  int unreached;       /* disc and trajectory points whose z was not found (counted, skipped) */
} jn_nnm_param_check_result;

/* The graph method's two measures for the parametrised manifold, at the same points: (a) the
 * residual on 8 rings x 48 angles of the master disc |(u, v / w)| <= amp (each point's z by
 * jn_nnm_param_from_masters, continued ring by ring), and (b) the drift of the branch's smooth
 * flow (the system of jn_nnm_branch_system, so the same ODE) started at W(z) with masters
 * (amp, 0), integrated by jn_sim at rtol 1e-11 for `periods` periods on the same output grid.
 * A one-coordinate model has no slaves: its drift is 0. Where no z has the start's master
 * values (the truncated manifold folds back before u = amp), drift and max_delta are NaN. */
JN_API int jn_nnm_param_check(jn_ctx *ctx, const jn_nnm_param *p, double amp, double periods,
                              jn_nnm_param_check_result *out);

#ifdef __cplusplus
}
#endif
#endif
