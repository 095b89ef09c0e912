/* Forced response: periodic orbits of a periodically forced hybrid automaton by shooting
 * (Newton on the period map, the monodromy matrix from the variational equations integrated
 * along every branch and the saltation matrix of the guard at every switch), their Floquet
 * multipliers and stability; harmonic forcing of a mechanical model (a sine road under its
 * road elements, in phase or with the wheelbase delay at a speed, or a harmonic force on one
 * mass); frequency-response curves by pseudo-arclength continuation in the forcing frequency
 * or amplitude, through folds, with the bifurcations marked; and the exact steady response
 * of the linearised twin (the transmissibility). */
#ifndef JOUNCE_FRC_H
#define JOUNCE_FRC_H

#include "jounce/mech.h"
#include "jounce/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- periodic orbits of any automaton ----------------------------------------------------- */

typedef struct {
  double rtol, atol;        /* integration of the state and its variational equations */
  jn_integrator integrator; /* default dop853 (the augmented system is not stiff) */
  long max_steps;           /* per segment between switches */
  int max_iter;             /* Newton iterations (default 30) */
  double tol;               /* Newton stops when the step is below tol * |y|_inf (1e-10) */
  /* 1 (default): the monodromy takes the saltation matrix of the guard at every switch,
   * S = R_y + (f+ - R_y f-) n^T / (n . f- + dg/dt), n = dg/dy, R the reset (identity when the
   * system has none), so S = I where the flow is continuous across the guard. 0: only R_y, as
   * if the switch did not move the orbit -- wrong where the flow jumps; for comparison. */
  int saltation;
} jn_shoot_opts;

/* rtol 1e-10, atol 1e-12, dop853, 100000 steps, 30 iterations, tol 1e-10, saltation on. */
JN_API void jn_shoot_opts_default(jn_shoot_opts *o);

/* The period map of sys over [t0, t0 + T] from y0 (n states): y(t0 + T) into yT and, when
 * monodromy is not NULL, its derivative d y(t0 + T) / d y0 (n x n, column-major). Systems with
 * wide branches (more than 30 guards) take the identity as the saltation matrix at every
 * switch, right where the flow is continuous across the guard (piecewise dampers); where it
 * jumps by more than 1e-6 of its size at a switch the map stops: JN_ERR_INPUT, not yet. */
JN_API int jn_period_map(jn_ctx *ctx, const jn_system *sys, double t0, double T, const double *y0,
                         const jn_shoot_opts *o, double *yT, double *monodromy);

typedef struct jn_orbit jn_orbit;

/* A periodic orbit y(t0 + T) = y(t0) by Newton from `guess` (n states). No convergence is
 * JN_ERR_SOLVER with the residual in the message. */
JN_API int jn_orbit_shoot(jn_ctx *ctx, const jn_system *sys, double t0, double T,
                          const double *guess, const jn_shoot_opts *o, jn_orbit **out);
JN_API void jn_orbit_free(jn_orbit *orb);
JN_API int jn_orbit_dim(const jn_orbit *orb);
JN_API const double *jn_orbit_y0(const jn_orbit *orb);
JN_API const double *jn_orbit_monodromy(const jn_orbit *orb); /* n x n, column-major */
JN_API int jn_orbit_iterations(const jn_orbit *orb);
/* Floquet multiplier i (0 .. n - 1, by decreasing modulus); NAN outside. */
JN_API void jn_orbit_multiplier(const jn_orbit *orb, int i, double *re, double *im);
JN_API double jn_orbit_floquet_max(const jn_orbit *orb);
/* 1 when every multiplier lies inside the unit circle (by more than JN_FRC_FLOQUET_TOL). */
JN_API int jn_orbit_stable(const jn_orbit *orb);
/* The switches along the converged orbit's last period map: their time, the guard that
 * fired, and the saltation matrix used (n x n, column-major); NULL / NAN / -1 outside. */
JN_API int jn_orbit_n_switches(const jn_orbit *orb);
JN_API double jn_orbit_switch_time(const jn_orbit *orb, int i);
JN_API int jn_orbit_switch_guard(const jn_orbit *orb, int i);
JN_API const double *jn_orbit_saltation(const jn_orbit *orb, int i);

/* |mu| within this of 1 counts as on the unit circle (neither stable nor unstable). */
#define JN_FRC_FLOQUET_TOL 1e-9

/* Eigenvalues of an n x n column-major matrix (the monodromy), sorted by decreasing modulus. */
JN_API int jn_floquet_multipliers(jn_ctx *ctx, int n, const double *monodromy, double *re,
                                  double *im);

/* ---- harmonic forcing of a mechanical model ----------------------------------------------- */

typedef enum {
  JN_FORCING_ROAD = 0, /* r = amplitude sin(2 pi f t) (m) under every road element */
  JN_FORCING_MASS      /* amplitude sin(2 pi f t) (N) on coordinate `coord` */
} jn_forcing_kind;

typedef struct {
  jn_forcing_kind kind;
  double amplitude, frequency; /* m or N; Hz */
  int coord;                   /* JN_FORCING_MASS: the coordinate */
  /* JN_FORCING_ROAD: with speed > 0 (m/s) a wheel `offset` behind the front axle sees the
   * sine offset / speed later (the full car's rear wheels (l1 + l2) / speed); 0: every wheel
   * in phase. */
  double speed;
} jn_forcing;

/* The exact steady response of the linearised twin of m (jn_mech_linearize) to the forcing:
 * complex amplitudes of the whole state (2 ndof values) with y(t) = Im(Y e^{i 2 pi f t}). */
JN_API int jn_frc_linear(jn_ctx *ctx, const jn_mech *m, const jn_forcing *f, double *re,
                         double *im);

/* ---- frequency-response curves ------------------------------------------------------------ */

typedef enum { JN_FRC_PEAK_TO_PEAK = 0, JN_FRC_RMS } jn_frc_measure;
typedef enum { JN_FRC_FREQUENCY = 0, JN_FRC_AMPLITUDE } jn_frc_param;
typedef enum {
  JN_BIF_FOLD = 1,        /* a real multiplier through +1 where the curve turns */
  JN_BIF_BRANCH_POINT,    /* a real multiplier through +1 where it does not */
  JN_BIF_PERIOD_DOUBLING, /* a real multiplier through -1 */
  JN_BIF_NEIMARK_SACKER   /* a complex pair through the unit circle */
} jn_bif_kind;
/* "fold", "branch-point", "period-doubling", "neimark-sacker" */
JN_API const char *jn_bif_name(jn_bif_kind kind);

struct jn_frc;
typedef struct {
  jn_frc_param param; /* what is continued; the forcing holds the other one fixed */
  double from, to;    /* the parameter's range (Hz, or m / N); the curve starts at `from` */
  int period;         /* k >= 1: orbits of period k / f (subharmonics) */
  int coord;          /* the state measured (0 .. 2 ndof - 1) */
  jn_frc_measure measure;
  /* The budget: the curve stops (jn_frc_stop says why, the points so far kept) after
   * max_points points, when the step falls below ds_min, or when the last JN_FRC_STALL_POINTS
   * points together covered less than JN_FRC_STALL_ARC of scaled arclength (no progress). */
  int max_points; /* default 3000 */
  double ds_max;  /* largest arclength step, scaled (default 0.2) */
  double ds_min;  /* smallest (default 1e-7) */
  int samples;    /* grid points per forcing period for the measures (default 400) */
  jn_shoot_opts shoot;
  /* Called after every point when not NULL (a progress line): the curve so far. */
  void (*progress)(const struct jn_frc *curve, void *user);
  void *progress_user;
} jn_frc_opts;
#define JN_FRC_STALL_POINTS 100
#define JN_FRC_STALL_ARC 1e-3
JN_API void jn_frc_opts_default(jn_frc_opts *o);

typedef struct jn_frc jn_frc;

/* The curve of m under forcing f (its frequency or amplitude replaced by the continued
 * parameter). A curve that stops early (no convergence, the step below its minimum, the point
 * budget) is not a failure: jn_frc_stop says where and why ("" when it reached `to`). */
JN_API int jn_frc_create(jn_ctx *ctx, const jn_mech *m, const jn_forcing *f, const jn_frc_opts *o,
                         jn_frc **out);
/* The same from the orbit Newton reaches from y0 (2 ndof values, at t = 0, p = o->from)
 * instead of the linear response: a seed from a long run (a subharmonic attractor, with
 * o->period > 1). With dir (2 ndof values, or NULL) the first step leaves along dir with the
 * parameter held: the switch onto the period-2k branch at a period doubling of the period-k
 * one, y0 the orbit there and dir the multiplier -1's eigenvector. */
JN_API int jn_frc_create_from(jn_ctx *ctx, const jn_mech *m, const jn_forcing *f,
                              const jn_frc_opts *o, const double *y0, const double *dir,
                              jn_frc **out);

/* Subharmonic starts. jn_frc_seed_long: the state after `periods` forcing periods (1 / f each)
 * of the motion from rest under f, a seed for jn_frc_create_from that has settled on an
 * attractor (a subharmonic one too). jn_frc_period_doubling: at period doubling b of the curve
 * `base` (a shooting curve of m under fo with options o, period k), the parameter p, the
 * period-k orbit there (y0, 2 ndof values, Newton from base's nearest point) and the
 * eigenvector of its multiplier nearest -1 (dir): jn_frc_create_from(..., y0, dir) with period
 * 2k and from = p follows the period-2k branch that leaves there. JN_ERR_INPUT when b is no
 * period doubling, JN_ERR_SOLVER when no real multiplier lies near -1. */
JN_API int jn_frc_seed_long(jn_ctx *ctx, const jn_mech *m, const jn_forcing *f, int periods,
                            const jn_shoot_opts *so, double *y);
JN_API int jn_frc_period_doubling(jn_ctx *ctx, const jn_mech *m, const jn_forcing *fo,
                                  const jn_frc_opts *o, const jn_frc *base, int b, double *p,
                                  double *y0, double *dir);

/* The forced single-mode reduced-order model on the branch manifolds (jounce rom's automaton
 * over the master pair (u, v), switching from manifold to manifold at the guards), the forcing
 * projected onto the mode: what it adds to the full flow at the manifold point, mapped onto
 * each branch's linear modal plane along the other modes (left eigenvectors). Its orbits are
 * shot and continued as jn_frc_create's; every point's measures and y0 are the full state
 * lifted from the manifolds, its multipliers the ROM's two (jn_frc_n_multipliers). At most
 * JN_BRANCH_MAX_BITS guards; models with unilateral contacts, stops or friction are refused
 * (JN_ERR_INPUT), as by jn_rom_create. */
typedef struct {
  int nnm;    /* 1-based (default 1) */
  int master; /* coordinate, -1 (default) for the one dominating branch 0's mode */
  int order;  /* of the manifolds (default JN_NNM_DEFAULT_ORDER) */
  /* The curve stops before the first orbit along which the manifolds' invariance defect
   * (the residual of the invariance equations relative to the state, in metres) exceeds
   * this: beyond it the series no longer describe the flow. Default JN_FRC_ROM_DEFECT_MAX;
   * INFINITY: no limit. */
  double defect_max;
} jn_frc_rom_opts;
#define JN_FRC_ROM_DEFECT_MAX 0.1
JN_API void jn_frc_rom_opts_default(jn_frc_rom_opts *r);
JN_API int jn_frc_rom_create(jn_ctx *ctx, const jn_mech *m, const jn_forcing *f,
                             const jn_frc_opts *o, const jn_frc_rom_opts *r, jn_frc **out);
JN_API void jn_frc_free(jn_frc *c);
JN_API int jn_frc_n_points(const jn_frc *c);
JN_API int jn_frc_dim(const jn_frc *c); /* states, 2 ndof */
/* Point i (0 .. n_points - 1; NAN, NULL or -1 outside): the forcing frequency (Hz) and
 * amplitude, the measure of the chosen state, the peak-to-peak of every state, the orbit's
 * state at t = 0, its largest |multiplier| and stability, and its multipliers. */
JN_API double jn_frc_frequency(const jn_frc *c, int i);
JN_API double jn_frc_forcing_amplitude(const jn_frc *c, int i);
JN_API double jn_frc_amplitude(const jn_frc *c, int i);
JN_API const double *jn_frc_peak_to_peak(const jn_frc *c, int i);
JN_API const double *jn_frc_y0(const jn_frc *c, int i);
JN_API double jn_frc_floquet_max(const jn_frc *c, int i);
JN_API int jn_frc_stable(const jn_frc *c, int i);
JN_API void jn_frc_multiplier(const jn_frc *c, int i, int k, double *re, double *im);
/* Multipliers per point: 2 ndof, or 2 for the reduced-order model (k beyond: NAN). */
JN_API int jn_frc_n_multipliers(const jn_frc *c);
/* Bifurcations found between consecutive points: kind, where (frequency, forcing amplitude,
 * measure; a fold at the turning point of a parabola through three points, the others by
 * interpolating |mu| - 1), and the index of the point after it. */
JN_API int jn_frc_n_bifurcations(const jn_frc *c);
JN_API int jn_frc_bifurcation(const jn_frc *c, int i, jn_bif_kind *kind, double *frequency,
                              double *forcing_amplitude, double *amplitude, int *after);
JN_API const char *jn_frc_stop(const jn_frc *c);

#ifdef __cplusplus
}
#endif
#endif
