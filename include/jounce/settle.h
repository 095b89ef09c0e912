/* Switching analysis (the paper's Section 4): how far a damper switch throws the motion off the
 * nonlinear normal mode of the new branch, and how long it takes to settle on it.
 *
 * - The manifold table (analysis/manifold_table.c): NNM j of the branches of a piecewise
 *   model (2^guards branches: 2 for the quarter car, 16 for the full car, and a bit vector of
 *   any width beyond 30 guards), all over one master coordinate, computed on first use and
 *   looked up by the branch's bits in O(1): it holds what the motion visits.
 * - Projection: for any state and branch, the masters (u, v), the manifold point and the
 *   deviation delta of the design notes ("Definitions that several commands share").
 * - Time-to-settle (analysis/settle.c): an observer for the simulator that evaluates delta on
 *   the output grid and at every event instant (no steps are forced) and, per switch, reports
 *   delta just after it, the time-to-settle tau of the design notes (or none) and delta just
 *   before the next switch; and a driver that starts a run on NNM j of a self-consistent
 *   branch and runs it.
 *
 * Time-to-settle after a switch at t_s: the smallest tau >= 0 with delta(t) <= tol for every t
 * in [t_s + tau, t_next), t_next the next switch or the end of the run; none (NAN here, null
 * in JSON) when delta never stays below tol before t_next. Between output samples the state
 * is the cubic Hermite interpolant of the two samples and their exact rates (the branch's
 * flow), so the last crossing of tol and any peak hidden between samples are located to far
 * better than the grid spacing (see docs/settle.md). */
#ifndef JOUNCE_SETTLE_H
#define JOUNCE_SETTLE_H

#include "jounce/nnm.h"
#include "jounce/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- the per-branch manifold table (analysis/manifold_table.c) ------------------------- */

typedef struct jn_nnm_table jn_nnm_table;

/* NNM `nnm` of every branch of `m`, with `nnm`, `order` and `master` as for jn_nnm_create
 * (jounce/nnm.h; NNMs numbered by |lambda| in each branch), every branch over the same master
 * (for -1, the coordinate that dominates linear mode `nnm` of branch 0), so that u means the
 * same thing in every branch. Only the master is decided here; a branch's NNM is computed on
 * first use. The table keeps its own copy of the model. */
JN_API int jn_nnm_table_create(jn_ctx *ctx, const jn_mech *m, int nnm, int master, int order,
                               jn_nnm_table **out);
JN_API void jn_nnm_table_free(jn_nnm_table *t);

JN_API const jn_mech *jn_nnm_table_mech(const jn_nnm_table *t);
/* 2^guards, or -1 where that does not fit an int (more than JN_BRANCH_MAX_BITS guards). */
JN_API int jn_nnm_table_n_branches(const jn_nnm_table *t);
JN_API int jn_nnm_table_n_guards(const jn_nnm_table *t);
/* The branches asked for so far (computed or failed): at most JN_TABLE_MAX_BRANCHES. */
JN_API int jn_nnm_table_n_visited(const jn_nnm_table *t);
JN_API int jn_nnm_table_nnm(const jn_nnm_table *t);
JN_API int jn_nnm_table_order(const jn_nnm_table *t);
JN_API int jn_nnm_table_master(const jn_nnm_table *t);

/* The NNM of `branch`, computing it when it is not yet computed. A failure (an overdamped
 * mode, a lifted contact, a master that does not move) is remembered with its message:
 * asking again fails the same way without recomputing. */
JN_API int jn_nnm_table_get(jn_nnm_table *t, int branch, const jn_nnm **out);
/* The same for a branch as a bit vector (JN_BITS_WORDS(guards) words, at least one). */
JN_API int jn_nnm_table_get_bits(jn_nnm_table *t, const jn_bits *bits, const jn_nnm **out);
/* The NNM of `branch` if it is computed, else NULL; never computes. */
JN_API const jn_nnm *jn_nnm_table_peek(const jn_nnm_table *t, int branch);
/* Computes every branch; returns the first failure (the other branches are still tried).
 * JN_ERR_INPUT beyond JN_TABLE_MAX_ENUM_GUARDS guards. */
JN_API int jn_nnm_table_fill(jn_nnm_table *t);
JN_API int jn_nnm_table_n_computed(const jn_nnm_table *t);

/* ---- projection ------------------------------------------------------------------------ */

/* For state y (2 ndof values) in `branch`: the masters w = (u, v), the manifold point
 * y_manifold (2 ndof values) at w, and delta (design notes). w, y_manifold and delta may be
 * NULL. Computes the branch's NNM on first use. */
JN_API int jn_nnm_table_project(jn_nnm_table *t, int branch, const double *y, double *w,
                                double *y_manifold, double *delta);

/* The start rule on the manifold: branch b is self-consistent at amplitude `amp` when the
 * start rule of the mechanical form (jn_mech_initial_branch) puts the manifold point of b's
 * NNM at (u = amp, v = 0) in b itself. Writes the self-consistent branches in increasing
 * order to `branches` (room for jn_nnm_table_n_branches values) and their number to *n, and,
 * when `entered` is not NULL, for every branch b the branch its manifold point enters (-1
 * where b has no such NNM). Computes every branch's NNM; branches without one (overdamped,
 * lifted) are not self-consistent. Tries every branch, so JN_ERR_INPUT beyond
 * JN_TABLE_MAX_ENUM_GUARDS guards (jn_settle_run then follows the start rule instead). */
JN_API int jn_nnm_table_consistent(jn_nnm_table *t, double amp, int *branches, int *n,
                                   int *entered);

/* ---- time-to-settle (analysis/settle.c) ------------------------------------------------ */

/* Kinds of delta samples passed to a jn_delta_fn: the simulator's JN_OUT_GRID and
 * JN_OUT_EVENT (the state just after a switch, in the new branch), and the same event state
 * in the old branch, just before the switch. */
enum { JN_DELTA_BEFORE_SWITCH = 2 };

/* Called for every delta sample, in time order: t, the state y, the branch whose manifold
 * delta is measured against (its int form, -1 beyond JN_BRANCH_MAX_BITS guards, and its bits,
 * valid during the call), the kind, the masters w and the manifold point ym at w, delta.
 * Return non-zero to stop the run. */
typedef int (*jn_delta_fn)(double t, const double *y, int branch, const jn_bits *bits, int kind,
                           const double *w, const double *ym, double delta, void *user_data);

/* One segment of a run between switches: segment 0 starts at t0 (from = -1), segment i > 0
 * at switch i. */
typedef struct {
  double t;                 /* start: the switch time, or t0 */
  int from, to;             /* branches before and after (from = -1 for the start) */
  double delta_after;       /* delta of the state at t on the NNM of `to` */
  double tau;               /* time-to-settle, s; NAN when delta does not stay below tol */
  double t_next;            /* the next switch, or the end of the run */
  int next_is_switch;       /* 0: the segment ran to the end of the run */
  double delta_before_next; /* delta at t_next (before the next switch) on the NNM of `to` */
  double delta_max;         /* the largest delta sampled in the segment */
  double amp_max;           /* the largest |(u, v / w)| of the masters in the segment, m */
  long n_samples;           /* delta samples in the segment (grid points and event states) */
  int n_events;             /* simulator events merged into this switch (0 for the start) */
  /* The branches as bit vectors, for any number of guards (from_bits NULL for the start);
   * from and to are their int forms, -1 beyond JN_BRANCH_MAX_BITS guards. They point into the
   * table and live as long as it does. */
  const jn_bits *from_bits, *to_bits;
} jn_settle_segment;

typedef struct jn_settle jn_settle;

/* An observer measuring delta against the NNMs of `table` (which it references: the table must
 * outlive it), with settle tolerance tol > 0. */
JN_API int jn_settle_create(jn_ctx *ctx, jn_nnm_table *table, double tol, jn_settle **out);
JN_API void jn_settle_free(jn_settle *s);
/* Locate tau between samples on the Hermite interpolant (default 1), or take the first sample
 * after the last one above tol (0: the grid's resolution, for comparison). */
JN_API void jn_settle_set_refine(jn_settle *s, int refine);
/* Guard crossings less than dt after a switch belong to it (default 1e-9 s, the simulator's
 * event-location accuracy at its default tolerances): the left and right dampers of a
 * symmetric motion cross together, up to rounding, and the zero-length segment between the
 * two crossings would carry no information. */
JN_API void jn_settle_set_merge_window(jn_settle *s, double dt);
/* Forward every delta sample to fn (NULL to stop). */
JN_API void jn_settle_set_sample_fn(jn_settle *s, jn_delta_fn fn, void *user_data);
/* Installs the simulator's output observer and event handler (replacing any) and clears the
 * segments, for one run. */
JN_API void jn_settle_attach(jn_settle *s, jn_sim *sim);
/* After jn_sim_run: closes the last segment at the last sample. Returns the failure that
 * stopped the run from inside the observer (a branch whose NNM could not be computed), with
 * its message in the context, or JN_OK. */
JN_API int jn_settle_finish(jn_settle *s);
/* Segment i in 0 .. n_segments - 1; NULL for any other i. */
JN_API int jn_settle_n_segments(const jn_settle *s);
JN_API const jn_settle_segment *jn_settle_segment_at(const jn_settle *s, int i);
JN_API double jn_settle_tol(const jn_settle *s);

/* How far to trust the series at the amplitude the motion reached. */
typedef struct {
  int branch;          /* the int form, -1 beyond JN_BRANCH_MAX_BITS guards */
  const jn_bits *bits; /* the branch (into the table) */
  double amp;          /* the largest |(u, v / w)| the motion reached in the branch, m */
  double residual;     /* max over the disc |(u, v / w)| <= amp of the invariance residual of eq.
                          (3.3) scaled as in jn_nnm_check, |(r_x / w, r_y / w^2)|, m */
  double relative;     /* residual / amp: compared with tol, see jn_settle_reliable */
} jn_settle_residual;

/* For every branch the run visited (in increasing branch order, at most `cap`; room for
 * jn_nnm_table_n_visited is enough): the residual over the disc it used. *n gets the number of
 * visited branches. */
JN_API int jn_settle_residuals(jn_settle *s, jn_settle_residual *out, int cap, int *n);
/* A series whose relative residual exceeds tol cannot resolve delta down to tol: the settle
 * times would depend on the order. 1 when every visited branch has relative <= tol. */
JN_API int jn_settle_reliable(const jn_settle_residual *r, int n, double tol);

/* ---- the whole analysis ---------------------------------------------------------------- */

typedef struct {
  int nnm;         /* 1-based */
  int order;       /* default JN_NNM_DEFAULT_ORDER */
  int master;      /* -1: the dominant coordinate (see jn_nnm_table_create) */
  double amp;      /* master amplitude at the start, u = amp, v = 0 */
  double tol;      /* default 1e-3 */
  int branch;      /* start branch; -1: the lowest-numbered self-consistent one (beyond
                      JN_TABLE_MAX_ENUM_GUARDS guards: the one the start rule leads to from
                      branch 0, see jounce/limits.h) */
  int refine;      /* default 1 */
  jn_sim_opts sim; /* t0, t_end, dt_out, tolerances, integrator; t_end <= t0: 5 periods of the
                      NNM in the start branch */
  const jn_bits *branch_bits; /* the start branch as a bit vector (any number of guards), in
                                 place of `branch`; NULL: `branch` */
} jn_settle_opts;

JN_API void jn_settle_opts_default(jn_settle_opts *o);

/* Builds the table (or uses `table` when not NULL: it must be of the same model, NNM and
 * order), finds the self-consistent branches, starts on the manifold of opts->branch (or the
 * lowest consistent one) at (amp, 0), runs the model with every switch located and measures
 * every segment. fn (may be NULL) gets every delta sample. Fails with JN_ERR_INPUT naming the
 * branches when none is self-consistent, or when opts->branch is not. */
JN_API int jn_settle_run(jn_ctx *ctx, const jn_mech *m, const jn_settle_opts *opts,
                         jn_nnm_table *table, jn_delta_fn fn, void *user_data, jn_settle **out);
/* What jn_settle_run decided: the self-consistent branches, the start branch, the t_end used,
 * the table (owned by the analysis unless it was given), the run's statistics. */
/* (consistent_branch: -1 for i outside 0 .. n_consistent - 1.) */
JN_API int jn_settle_n_consistent(const jn_settle *s);
JN_API int jn_settle_consistent_branch(const jn_settle *s, int i);
JN_API int jn_settle_initial_branch(const jn_settle *s);
/* The same as bit vectors, for any number of guards (the int forms above are -1 beyond
 * JN_BRANCH_MAX_BITS guards); NULL for i out of range. */
JN_API const jn_bits *jn_settle_consistent_bits(const jn_settle *s, int i);
JN_API const jn_bits *jn_settle_initial_bits(const jn_settle *s);

JN_API double jn_settle_t_end(const jn_settle *s);
JN_API jn_nnm_table *jn_settle_table(const jn_settle *s);
JN_API const jn_sim_stats *jn_settle_stats(const jn_settle *s);
/* The simulator of jn_settle_run's run, kept until jn_settle_free, for the run's warnings
 * (jn_sim_n_warnings, jn_sim_warning); NULL for an analysis not made by jn_settle_run. Its
 * observers point into the analysis: do not run it again. */
JN_API const jn_sim *jn_settle_sim(const jn_settle *s);

#ifdef __cplusplus
}
#endif
#endif
