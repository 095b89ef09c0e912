/* Scalar figures of one analysis, the per-case results of `jounce sweep`'s jobs and of the
 * Python binding's jounce.sweep (both call these, so their columns are the same numbers): the
 * linearised twin's transmissibility peaks from a sine road, the backbone's frequency shift
 * at an amplitude, an NNM's frequency and accuracy at an amplitude; and the forced ROM's
 * amplitude error against the shooting curve, which `jounce frc --method rom` and
 * jounce.frc(method="rom") report. */
#ifndef JOUNCE_FIGURES_H
#define JOUNCE_FIGURES_H

#include "jounce/frc.h"
#include "jounce/mech.h"
#include "jounce/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The transmissibility's frequency grid: JN_FIG_TR_POINTS frequencies log-spaced on
 * [JN_FIG_TR_F0, JN_FIG_TR_F1] Hz. */
#define JN_FIG_TR_F0 0.1
#define JN_FIG_TR_F1 50.0
#define JN_FIG_TR_POINTS 2000

/* For each of m's ndof coordinates i the peak of |X_i / R| of the linearised twin under a
 * sine road R under every road element (in phase), over the grid, refined by golden-section
 * search of the exact response (jn_frc_linear) in the grid cells beside the best point, and
 * the frequency of that peak (Hz): peak[i], peak_hz[i]. A model with no element on the road
 * is JN_ERR_INPUT. */
JN_API int jn_fig_transmissibility(jn_ctx *ctx, const jn_mech *m, double *peak, double *peak_hz);

typedef struct {
  double f_linear_hz, f_hz, relative_shift, floquet_max;
  int n_unstable;
} jn_fig_skeleton;

/* How many continuation points the backbone takes up to amp. */
#define JN_FIG_SKEL_POINTS 20

/* NNM nnm's backbone of m's conservative twin by shooting, JN_FIG_SKEL_POINTS points up to the
 * master amplitude amp, integrated with (integrator, rtol, atol): the linear mode's frequency,
 * the backbone's at amp, their relative difference, the largest Floquet multiplier on the way
 * and the number of orbits beyond the unit circle. A curve that stops short of amp is
 * JN_ERR_SOLVER with the reason. */
JN_API int jn_fig_skeleton_at(jn_ctx *ctx, const jn_mech *m, int nnm, double amp,
                              jn_integrator integrator, double rtol, double atol,
                              jn_fig_skeleton *out);

typedef struct {
  double frequency_hz, zeta, residual, drift, max_delta;
  int master; /* the coordinate */
} jn_fig_nnm;

/* The periods over which jn_fig_nnm_at checks the manifold. */
#define JN_FIG_NNM_PERIODS 10

/* NNM nnm of branch `branch` to `order` over its dominant master and jn_nnm_check's accuracy
 * at amp over JN_FIG_NNM_PERIODS periods: its frequency (Hz), damping ratio, master, the
 * invariance residual, the drift and the largest deviation. */
JN_API int jn_fig_nnm_at(jn_ctx *ctx, const jn_mech *m, int branch, int nnm, int order, double amp,
                         jn_fig_nnm *out);
/* The same for a branch given as a bit vector (any number of guards, jounce/system.h), as
 * jn_nnm_create_bits takes it; jn_fig_nnm_at is its int form. */
JN_API int jn_fig_nnm_at_bits(jn_ctx *ctx, const jn_mech *m, const jn_bits *branch, int nnm,
                              int order, double amp, jn_fig_nnm *out);

/* A curve's amplitude error against a reference curve (the forced ROM's against shooting), in
 * the continued parameter p (the frequency, or the forcing amplitude): at every point of `c`
 * whose p lies inside the reference's range, the amplitude of the nearest reference branch at
 * p (linear between its points; every segment spanning p is a branch there, so folds are
 * fine) and the relative difference; the worst and where; the same where the reference
 * amplitude is at least its peak / sqrt 2 (the resonance); and both peaks and their p. */
typedef struct {
  double worst, at;     /* worst relative error and its p (0 and NAN: nothing compared) */
  double near, at_near; /* the same in the resonance */
  int compared, compared_near;
  double peak, at_peak, peak_ref, at_peak_ref; /* NAN when a curve is empty */
} jn_fig_curve_error;
JN_API void jn_fig_curve_compare(const jn_frc *ref, const jn_frc *c, jn_frc_param param,
                                 jn_fig_curve_error *e);

#ifdef __cplusplus
}
#endif
#endif
