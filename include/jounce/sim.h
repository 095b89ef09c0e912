/* The simulator: integrates a jn_system from t0 to t_end with every guard crossing located by
 * the integrator's root-finding, switches branch there, restarts, and reports the trajectory
 * on a user grid (from dense output, never by forcing steps) together with every event. */
#ifndef JOUNCE_SIM_H
#define JOUNCE_SIM_H

#include "jounce/system.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  JN_INT_CVODE_BDF_KLU = 0, /* BDF, Newton with the KLU sparse direct solver (the stiff path) */
  JN_INT_CVODE_BDF_DENSE,   /* BDF, Newton with a dense LU (the Jacobian scattered dense) */
  JN_INT_CVODE_ADAMS,       /* Adams-Moulton with fixed-point iteration (non-stiff) */
  JN_INT_ARKODE_ERK,        /* explicit Dormand-Prince 5(4), ARKODE root-finding */
  JN_INT_ARKODE_ERK8,       /* explicit Fehlberg 8(7), ARKODE root-finding */
  JN_INT_ARKODE_DIRK,       /* implicit SDIRK 4(3) with KLU, ARKODE root-finding */
  /* Naive baselines, for benchmarks: they need a system with sign_branches. */
  JN_INT_CVODE_BDF_NOROOT, /* BDF + KLU, the branch picked from the state inside the RHS */
  JN_INT_RK4_FIXED,        /* classic RK4, fixed step h_fixed, branch by the sign per step */
  JN_INT_DOP853, /* jounce's own explicit Dormand-Prince 8(5,3) on plain arrays, guards located
                    on its order-7 dense output (core/erk.c) */
  /* default: DOP853, handed over to BDF + KLU (cvode-bdf-klu) for the rest of the run once
   * the step size is held at DOP853's stability boundary -- h times the local Lipschitz
   * estimate above 6.1 on 15 checks in a row (Hairer's stiffness test). jn_sim_stats says
   * which ran. */
  JN_INT_AUTO,
  JN_INT_COUNT
} jn_integrator;

/* Name <-> enum: "cvode-bdf-klu", "cvode-bdf-dense", "cvode-adams", "arkode-erk",
 * "arkode-erk8", "arkode-dirk", "cvode-bdf-noroot", "rk4-fixed", "dop853", "auto". */
JN_API const char *jn_integrator_name(jn_integrator integ);
JN_API int jn_integrator_from_name(const char *name, jn_integrator *out);

/* What the simulator does to the integrator at a switch. */
typedef enum {
  JN_RESTART_REINIT = 0, /* re-initialise at the event (order 1, a fresh first step) */
  JN_RESTART_KEEP_STEP,  /* re-initialise, but start with the last step size taken */
  JN_RESTART_CONTINUE,   /* no re-initialisation: change the branch and go on (exact only where
                            the flow is smooth across the guard; for measurements) */
  /* default: reinit for CVODE's multistep methods, keep-step for ARKODE's one-step methods.
   * Measured on the benchmark (bench/README.md): keeping the step saves ARKODE 17-40% of the
   * right-hand sides (the fresh first-step estimate and its ramp-up at every switch) at about
   * the same error, while CVODE, which restarts at order 1 either way, gains no steps and
   * spends 3-11% more right-hand sides on a first step too long for order 1. */
  JN_RESTART_AUTO,
  JN_RESTART_COUNT
} jn_restart;

/* Name <-> enum: "reinit", "keep-step", "continue", "auto". */
JN_API const char *jn_restart_name(jn_restart restart);
JN_API int jn_restart_from_name(const char *name, jn_restart *out);

typedef struct {
  double t0, t_end;
  double rtol, atol; /* scalar tolerances */
  double dt_out;     /* output grid spacing; <= 0: one point at t0 and one at t_end */
  jn_integrator integrator;
  int initial_branch; /* used when the system has no initial_branch rule; -1 = 0 */
  long max_steps;     /* per restart segment; CVODE's mxstep */
  /* Chattering: more than zeno_events events inside zeno_window seconds stop the run.
   * zeno_window <= 0 takes 1e-3 of the system's min_period. */
  int zeno_events;
  double zeno_window;
  long max_events; /* total; 0 = unlimited */
  double h_fixed;  /* step of rk4-fixed, s */
  jn_restart restart;
  /* Non-zero: run on SUNDIALS' own serial vector and sparse-matrix kernels and let KLU redo its
   * analysis at every restart, instead of jounce's kernels (which give the same numbers bit for
   * bit; only KLU's refactorisation rounds differently) -- slower where SUNDIALS is built
   * without optimisation. For measuring jounce against a hand-written CVODE loop. */
  int stock_kernels;
  /* The largest step any integrator may take, s; 0 = no limit (rk4-fixed steps h_fixed). */
  double h_max;
  /* Times that no step crosses, in any order (copied by jn_sim_create): every integrator ends
   * a step exactly at each one inside (t0, t_end) and restarts there, so a kink or a jump of a
   * forcing -- a road profile's, from jn_road_stop_times or jn_mech_stop_times -- is never
   * stepped over. NULL when n_stop_times is 0. */
  const double *stop_times;
  long n_stop_times;
  /* Non-zero: the run keeps no warnings of its own (jn_sim_n_warnings is 0) and spends nothing
   * on them, for a caller that never reads them. The energy watch evaluates the system's
   * energy at every output point and switch: 6% of a 5 s full-car run at rtol 1e-6 with 1000
   * output points (bench/README.md). The trajectory is the same either way. */
  int no_warnings;
} jn_sim_opts;

/* Defaults: t0 0, t_end 1, rtol 1e-10, atol 1e-12 (switch times to about 1e-9 s), dt_out
 * 1e-3, auto, max_steps 100000, zeno_events 50, zeno_window from min_period, max_events 0,
 * h_fixed 1e-4, restart JN_RESTART_AUTO, no maximum step, no stop times, warnings kept. */
JN_API void jn_sim_opts_default(jn_sim_opts *opts);

/* One event: one or more guards that fired at the same instant, handled as one switch. The
 * branches before and after are bit vectors (JN_BITS_WORDS(n_guards) words, at least one) for
 * every system; from and to are their int form, -1 only where a branch does not fit one (a
 * wide branch with a bit at 30 or beyond). */
typedef struct {
  double t;
  int from, to;     /* the int forms of from_bits and to_bits, or -1 */
  int n_fired;      /* how many guards fired */
  const int *guard; /* their indices */
  const int *dir;   /* their directions, JN_DIR_RISING or JN_DIR_FALLING */
  const double *y;  /* the state at t after the reset (n values) */
  /* the branches before and after, valid during the call (to_bits is jn_sim_branch_bits) */
  const jn_bits *from_bits, *to_bits;
} jn_event;

/* Called for every output point (kind JN_OUT_GRID) and at every event instant (kind
 * JN_OUT_EVENT, with the branch after the switch): branch is the int form, -1 where it does
 * not fit one (jn_sim_branch_bits has the bits). Return non-zero to stop the run. */
enum { JN_OUT_GRID = 0, JN_OUT_EVENT = 1 };
typedef int (*jn_output_fn)(double t, const double *y, int branch, int kind, void *user_data);
typedef int (*jn_event_fn)(const jn_event *ev, void *user_data);

typedef struct {
  long steps, rhs_evals, jac_evals, lin_setups, root_evals;
  long err_test_fails, nonlin_conv_fails;
  long events;   /* switches: instants, however many guards fired at each */
  long restarts; /* integrator re-initialisations */
  double t_final;
  double wall_time; /* seconds */
  /* The method that ran: the integrator asked for, or for auto dop853 -- cvode-bdf-klu when
   * the run was handed over, at t_stiff (NaN when it was not). */
  jn_integrator integrator;
  double t_stiff;
} jn_sim_stats;

typedef struct jn_sim jn_sim;

/* A simulator bound to one system; reusable for many runs (each run re-initialises). */
JN_API int jn_sim_create(jn_ctx *ctx, const jn_system *sys, const jn_sim_opts *opts, jn_sim **out);
JN_API void jn_sim_free(jn_sim *sim);

/* Observers; either may be NULL. */
JN_API void jn_sim_set_output(jn_sim *sim, jn_output_fn fn, void *user_data);
JN_API void jn_sim_set_event_handler(jn_sim *sim, jn_event_fn fn, void *user_data);

/* Runs from y0 (n values) at opts.t0. On return y_final (may be NULL) holds the last state and
 * *branch_final (may be NULL) the last branch (the int form, or -1: jn_sim_branch_bits). On failure
 * the context names the time and the cause; the statistics still describe the part that ran. */
JN_API int jn_sim_run(jn_sim *sim, const double *y0, double *y_final, int *branch_final);
JN_API const jn_sim_stats *jn_sim_get_stats(const jn_sim *sim);
/* Warnings of the last run: what its own diagnostics show to be wrong with an answer that
 * still came out (each one sentence, no newline): tolerances looser than the documented range
 * (rtol <= 1e-3, atol <= 1e-6), a fixed step beyond the stability limit of a branch's
 * Jacobian, energy that grows in a passive system. Valid until the next run; nothing is
 * printed. */
JN_API int jn_sim_n_warnings(const jn_sim *sim);
JN_API const char *jn_sim_warning(const jn_sim *sim, int i);
/* The branch the run started in (after the start rule), in the int form; -1 where it does not
 * fit one (a wide branch with a bit at 30 or beyond). */
JN_API int jn_sim_initial_branch(const jn_sim *sim);
/* The current branch as a bit vector (JN_BITS_WORDS(n_guards) words), for every system: for
 * wide branches the only form, otherwise word 0 holds the int branch. Valid during a run (in
 * the observers: the branch after the switch) and after it, until the next run. */
JN_API const jn_bits *jn_sim_branch_bits(const jn_sim *sim);

/* An in-memory trajectory and event log, for library users and tests. Attach it with
 * jn_traj_attach, which installs both observers. */
typedef struct jn_traj jn_traj;
JN_API int jn_traj_create(jn_ctx *ctx, int n, jn_traj **out);
JN_API void jn_traj_free(jn_traj *tr);
JN_API void jn_traj_attach(jn_traj *tr, jn_sim *sim);
JN_API void jn_traj_clear(jn_traj *tr);
JN_API long jn_traj_len(const jn_traj *tr);
/* Row i: time, state (n values), branch, kind; a run may have no rows, and an i outside
 * 0 .. len - 1 gives NAN, NULL or -1 (an event index outside 0 .. n_events - 1: t NAN, the
 * integers -1, dir 0). */
JN_API double jn_traj_t(const jn_traj *tr, long i);
JN_API const double *jn_traj_y(const jn_traj *tr, long i);
JN_API int jn_traj_branch(const jn_traj *tr, long i);
JN_API int jn_traj_kind(const jn_traj *tr, long i);
/* Events: one entry per fired guard (simultaneous guards give several entries with one t). */
JN_API long jn_traj_n_events(const jn_traj *tr);
JN_API void jn_traj_event(const jn_traj *tr, long i, double *t, int *guard, int *dir, int *from,
                          int *to);
/* The branches as bits (JN_BITS_WORDS(n_guards) words, at least one), for every system: row i's,
 * and event i's before and after (from and to may be NULL); NULL outside the rows. A trajectory
 * keeps the width of the first simulator attached: attaching one of another number of branch
 * words clears it. */
JN_API const jn_bits *jn_traj_branch_bits(const jn_traj *tr, long i);
JN_API void jn_traj_event_bits(const jn_traj *tr, long i, const jn_bits **from, const jn_bits **to);

#ifdef __cplusplus
}
#endif
#endif
