/* Skeleton (backbone) curves of the conservative system (every damper removed): the frequency
 * of NNM j against its amplitude, three ways. Harmonic linearisation (the paper's method):
 * each spring replaced by its first-harmonic equivalent stiffness at the amplitude of its
 * deflection, the amplitude-dependent eigenproblem followed from the linear mode by mode-shape
 * correlation (MAC), stopping where the branch is lost or jumps. Shooting: exact periodic
 * orbits from rest (all velocities zero at t = 0 and T/2) by Newton with the variational
 * equations and pseudo-arclength continuation, with Floquet multipliers (the reference).
 * NNM: the period of the reduced dynamics on the conservative Shaw-Pierre manifold. The
 * amplitude is that of the master coordinate (default: the one dominating the linear mode). */
#ifndef JOUNCE_SKELETON_H
#define JOUNCE_SKELETON_H

#include "jounce/mech.h"
#include "jounce/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { JN_SKEL_HARMONIC = 0, JN_SKEL_SHOOTING, JN_SKEL_NNM } jn_skel_method;
JN_API const char *jn_skel_method_name(jn_skel_method m); /* "harmonic", "shooting", "nnm" */

typedef struct jn_skeleton jn_skeleton;

typedef struct {
  int nnm;        /* 1-based, numbered by the undamped frequencies */
  int master;     /* coordinate index, -1 = dominant in the linear mode */
  double amp_max; /* continue the master amplitude from ~0 to this */
  int n_points;   /* points along the curve (default 200 when <= 0) */
  int order;      /* series order for JN_SKEL_NNM (default 9 when <= 0) */
  /* How shooting integrates the orbits with their variational equations and the NNM method
   * its reduced dynamics (harmonic linearisation integrates nothing): any of the simulator's
   * integrators, with scalar tolerances on every component, the sensitivities' included.
   * Defaults auto, 1e-11, 1e-13; a struct whose rtol and atol are both 0 (filled only up to
   * `order`) gets all three defaults. */
  jn_integrator integrator;
  double rtol, atol;
} jn_skel_opts;

/* nnm 1, master -1, amp_max 0.05, n_points 200, order 9, and the integration defaults. */
JN_API void jn_skel_opts_default(jn_skel_opts *opts);

/* Computes one curve. A curve that stops early (branch lost, jump, no convergence) is not a
 * failure: jn_skeleton_stop says where and why ("" when it reached amp_max). */
JN_API int jn_skeleton_create(jn_ctx *ctx, const jn_mech *m, jn_skel_method method,
                              const jn_skel_opts *opts, jn_skeleton **out);
JN_API void jn_skeleton_free(jn_skeleton *s);

/* A curve may hold no point at all (n_points 0: the method stopped before its first point,
 * and jn_skeleton_stop says why). Point accessors take i in 0 .. n_points - 1; any other i
 * gives NAN (NULL for amps, -1 for stable). */
JN_API int jn_skeleton_n_points(const jn_skeleton *s);
JN_API int jn_skeleton_master(const jn_skeleton *s);
JN_API double jn_skeleton_amp(const jn_skeleton *s, int i);     /* master amplitude */
JN_API double jn_skeleton_freq_hz(const jn_skeleton *s, int i); /* w / 2 pi */
/* every coordinate's amplitude */
JN_API const double *jn_skeleton_amps(const jn_skeleton *s, int i);
/* How far outside the unit circle a Floquet multiplier may lie and still count as on it. The
 * monodromy matrix is integrated with its own error controlled (by default relative 1e-11), so
 * a conservative orbit's multipliers come out within 7e-9 of the unit circle at every
 * amplitude (measured from 1e-9 to 1e-3 m on the full car's seven modes with the default
 * integrator); the double multiplier 1 (a Jordan block) is what splits most. */
#define JN_SKEL_FLOQUET_TOL 1e-6
/* Shooting only: the largest |Floquet multiplier| and whether all lie on the unit circle
 * (within JN_SKEL_FLOQUET_TOL; conservative orbits are at best neutrally stable); NAN / -1
 * otherwise. */
JN_API double jn_skeleton_floquet_max(const jn_skeleton *s, int i);
JN_API int jn_skeleton_stable(const jn_skeleton *s, int i);
JN_API const char *jn_skeleton_stop(const jn_skeleton *s);
JN_API double jn_skeleton_seconds(const jn_skeleton *s); /* wall time of the computation */

#ifdef __cplusplus
}
#endif
#endif
