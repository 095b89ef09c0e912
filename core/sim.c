/* The simulator: drives CVODE or ARKODE over a hybrid automaton. It owns the SUNDIALS
 * context, the integrator memory and the linear solver (KLU on the model's CSC pattern, or
 * dense), steps in one-step mode so that the output grid is filled from dense output
 * (CVodeGetDky / ARKStepGetDky) without forcing steps, hands every root to switching/ and
 * restarts the integrator in the new branch, and keeps the counters across restarts (ReInit
 * clears the integrator's own). It also runs the two naive baselines users often write, for
 * the benchmarks: BDF without root-finding (the branch picked from the state inside the
 * right-hand side) and fixed-step RK4 (the branch picked by the sign at each step). A system
 * with more guards than an int holds (wide branches, jounce/system.h) keeps its branch as a
 * bit vector here, with the sign rule applied in place of the transition rule. */
#include <math.h>
#include <string.h>
#include <time.h>

#include "core/sim_internal.h"

static const char *const integrator_names[JN_INT_COUNT] = {
    "cvode-bdf-klu", "cvode-bdf-dense",  "cvode-adams", "arkode-erk", "arkode-erk8",
    "arkode-dirk",   "cvode-bdf-noroot", "rk4-fixed",   "dop853",     "auto"};

static const char *const restart_names[JN_RESTART_COUNT] = {"reinit", "keep-step", "continue",
                                                            "auto"};

/* The index of `name` in names[0 .. n - 1], or -1; and the name of index i, or "unknown". */
static int name_index(const char *const *names, int n, const char *name) {
  for (int i = 0; name && i < n; i++)
    if (strcmp(name, names[i]) == 0) return i;
  return -1;
}
static const char *index_name(const char *const *names, int n, int i) {
  return i >= 0 && i < n ? names[i] : "unknown";
}

const char *jn_integrator_name(jn_integrator integ) {
  return index_name(integrator_names, JN_INT_COUNT, (int)integ);
}
int jn_integrator_from_name(const char *name, jn_integrator *out) {
  int i = name_index(integrator_names, JN_INT_COUNT, name);
  if (i >= 0) *out = (jn_integrator)i;
  return i >= 0 ? JN_OK : JN_ERR_INPUT;
}

const char *jn_restart_name(jn_restart restart) {
  return index_name(restart_names, JN_RESTART_COUNT, (int)restart);
}
int jn_restart_from_name(const char *name, jn_restart *out) {
  int i = name_index(restart_names, JN_RESTART_COUNT, name);
  if (i >= 0) *out = (jn_restart)i;
  return i >= 0 ? JN_OK : JN_ERR_INPUT;
}

void jn_sim_opts_default(jn_sim_opts *o) {
  memset(o, 0, sizeof *o);
  o->t0 = 0.0;
  o->t_end = 1.0;
  o->rtol = 1e-10;
  o->atol = 1e-12;
  o->dt_out = 1e-3;
  o->integrator = JN_INT_AUTO;
  o->initial_branch = -1;
  o->max_steps = 100000;
  o->zeno_events = 50;
  o->zeno_window = 0.0;
  o->max_events = 0;
  o->h_fixed = 1e-4;
  o->restart = JN_RESTART_AUTO;
}

static double now_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void jn_sim_free(jn_sim *s) {
  if (!s) return;
  jn_ctx *ctx = s->ctx;
  jn_integ_free(s);
  if (s->y) N_VDestroy(s->y);
  if (s->ytmp) N_VDestroy(s->ytmp);
  if (s->sunctx) SUNContext_Free(&s->sunctx);
  jn_dealloc(ctx, s->colptr);
  jn_dealloc(ctx, s->rowind);
  jn_dealloc(ctx, s->jac_values);
  jn_dealloc(ctx, s->g);
  jn_dealloc(ctx, s->roots);
  jn_dealloc(ctx, s->dirs);
  jn_dealloc(ctx, s->fired_guard);
  jn_dealloc(ctx, s->fired_dir);
  jn_dealloc(ctx, s->bits);
  jn_dealloc(ctx, s->nbits); /* and tbits, pbits */
  jn_dealloc(ctx, s->tau);
  jn_dealloc(ctx, s->shift);
  jn_dealloc(ctx, s->gband);
  jn_dealloc(ctx, s->stops);
  jn_dealloc(ctx, s->xg);
  jn_dealloc(ctx, s->xy0);
  jn_zeno_free(ctx, &s->zeno);
  jn_dealloc(ctx, s);
}

static int check_opts(jn_ctx *ctx, const jn_sim_opts *o) {
  if (!isfinite(o->t0) || !isfinite(o->t_end) || !(o->t_end > o->t0))
    return jn_fail(ctx, JN_ERR_INPUT, "t_end (%g) must be finite and after t0 (%g)", o->t_end,
                   o->t0);
  if (!(o->rtol >= 1e-14 && o->rtol <= 0.1))
    return jn_fail(ctx, JN_ERR_INPUT, "rtol %g is out of range: allowed 1e-14 .. 0.1", o->rtol);
  if (!(o->atol > 0 && o->atol <= 1.0))
    return jn_fail(ctx, JN_ERR_INPUT, "atol %g is out of range: allowed (0, 1]", o->atol);
  if (!isfinite(o->dt_out)) return jn_fail(ctx, JN_ERR_INPUT, "dt_out must be finite");
  if (o->integrator < 0 || o->integrator >= JN_INT_COUNT)
    return jn_fail(ctx, JN_ERR_INPUT, "unknown integrator %d", (int)o->integrator);
  if (o->restart < JN_RESTART_REINIT || o->restart > JN_RESTART_AUTO)
    return jn_fail(ctx, JN_ERR_INPUT, "unknown restart policy %d", (int)o->restart);
  if (o->max_steps <= 0 || o->zeno_events <= 0 || o->max_events < 0 || !(o->zeno_window >= 0))
    return jn_fail(ctx, JN_ERR_INPUT,
                   "max_steps and zeno_events must be positive, zeno_window and max_events not "
                   "negative");
  if (!(o->h_max >= 0) || !isfinite(o->h_max))
    return jn_fail(ctx, JN_ERR_INPUT, "h_max %g must be finite and not negative", o->h_max);
  if (o->n_stop_times < 0 || (o->n_stop_times > 0 && !o->stop_times))
    return jn_fail(ctx, JN_ERR_INPUT, "n_stop_times %ld without stop_times", o->n_stop_times);
  for (long i = 0; i < o->n_stop_times; i++)
    if (!isfinite(o->stop_times[i]))
      return jn_fail(ctx, JN_ERR_INPUT, "stop time %ld is not finite", i);
  return JN_OK;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* The stop times, sorted and without repeats, kept by the simulator (the caller's array may
 * go away after jn_sim_create). */
static int copy_stops(jn_sim *s, const jn_sim_opts *o) {
  const jn_system_desc *d = &s->sys->d;
  s->opts.stop_times = NULL;
  /* the system's own (its forcing's features) join the caller's */
  long n_sys = d->stop_times ? d->stop_times(o->t0, o->t_end, NULL, 0, d->user_data) : 0;
  if (n_sys < 0) return jn_fail(s->ctx, JN_ERR_CALLBACK, "the system's stop times failed");
  long n = o->n_stop_times + n_sys;
  if (n == 0) return JN_OK;
  if (!(s->stops = jn_calloc(s->ctx, (size_t)n, sizeof *s->stops))) return JN_ERR_NOMEM;
  if (o->n_stop_times) memcpy(s->stops, o->stop_times, (size_t)o->n_stop_times * sizeof *s->stops);
  if (n_sys &&
      d->stop_times(o->t0, o->t_end, s->stops + o->n_stop_times, n_sys, d->user_data) != n_sys)
    return jn_fail(s->ctx, JN_ERR_CALLBACK, "the system's stop times changed between calls");
  for (long i = o->n_stop_times; i < n; i++)
    if (!isfinite(s->stops[i]))
      return jn_fail(s->ctx, JN_ERR_CALLBACK, "the system's stop time %ld is not finite",
                     i - o->n_stop_times);
  qsort(s->stops, (size_t)n, sizeof *s->stops, cmp_double);
  long m = 0;
  for (long i = 0; i < n; i++)
    if (m == 0 || s->stops[i] > s->stops[m - 1]) s->stops[m++] = s->stops[i];
  s->n_stops = m;
  return JN_OK;
}

/* The next place a step must end after t: the first stop time beyond t, or t_end. */
static double next_stop(const jn_sim *s, double t) {
  for (long i = 0; i < s->n_stops; i++)
    if (s->stops[i] > t && s->stops[i] < s->opts.t_end) return s->stops[i];
  return s->opts.t_end;
}

int jn_sim_create(jn_ctx *ctx, const jn_system *sys, const jn_sim_opts *opts, jn_sim **out) {
  int status;
  jn_sim *s = NULL;
  *out = NULL;
  if ((status = check_opts(ctx, opts)) != JN_OK) return status;
  const jn_system_desc *d = &sys->d;
  int naive = opts->integrator == JN_INT_CVODE_BDF_NOROOT || opts->integrator == JN_INT_RK4_FIXED;
  if (naive && d->n_guards > 0 && !d->sign_branches)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "integrator %s picks the branch from the guard signs, which this system does "
                   "not allow (sign_branches)",
                   jn_integrator_name(opts->integrator));
  if (opts->integrator == JN_INT_RK4_FIXED &&
      !(opts->h_fixed > 0 && opts->h_fixed <= opts->t_end - opts->t0))
    return jn_fail(ctx, JN_ERR_INPUT, "rk4-fixed needs a step h_fixed in (0, t_end - t0]");
  size_t ng = (size_t)(d->n_guards > 0 ? d->n_guards : 1);
  s = jn_calloc(ctx, 1, sizeof *s);
  if (!s) return JN_ERR_NOMEM;
  s->ctx = ctx;
  s->sys = sys;
  s->opts = *opts;
  s->naive = naive;
  s->wide = d->wide;
  s->nwords = d->n_guards > 0 ? JN_BITS_WORDS(d->n_guards) : 1;
  s->colptr = jn_calloc(ctx, (size_t)d->n + 1, sizeof *s->colptr);
  s->rowind = jn_calloc(ctx, (size_t)d->nnz, sizeof *s->rowind);
  s->jac_values = jn_calloc(ctx, (size_t)d->nnz, sizeof *s->jac_values);
  s->g = jn_calloc(ctx, 2 * ng, sizeof *s->g); /* two sets: see merge_simultaneous */
  s->roots = jn_calloc(ctx, ng, sizeof *s->roots);
  s->dirs = jn_calloc(ctx, ng, sizeof *s->dirs);
  s->fired_guard = jn_calloc(ctx, ng, sizeof *s->fired_guard);
  s->fired_dir = jn_calloc(ctx, ng, sizeof *s->fired_dir);
  s->bits = jn_calloc(ctx, (size_t)s->nwords, sizeof *s->bits);
  /* nbits, tbits and pbits, one block */
  s->nbits = jn_calloc(ctx, 3 * (size_t)s->nwords, sizeof *s->nbits);
  s->tbits = s->nbits ? s->nbits + s->nwords : NULL;
  s->pbits = s->nbits ? s->tbits + s->nwords : NULL;
  s->flow = sys->flow, s->jac = sys->jac, s->flow_ud = sys->flow_ud;
  s->tau = jn_calloc(ctx, ng, sizeof *s->tau);
  s->shift = jn_calloc(ctx, ng, sizeof *s->shift);
  s->gband = jn_calloc(ctx, 2 * ng, sizeof *s->gband);
  s->xg = jn_calloc(ctx, 7 * ng, sizeof *s->xg);
  s->xy0 = jn_calloc(ctx, 2 * (size_t)d->n, sizeof *s->xy0);
  if (!s->colptr || !s->rowind || !s->jac_values || !s->g || !s->roots || !s->dirs ||
      !s->fired_guard || !s->fired_dir || !s->bits || !s->nbits || !s->tau || !s->shift ||
      !s->gband || !s->xg || !s->xy0) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  if ((status = copy_stops(s, opts)) != JN_OK) goto cleanup;
  s->xlo = s->xg + 5 * ng, s->xhi = s->xlo + ng, s->xy = s->xy0 + d->n;
  double window = opts->zeno_window > 0 ? opts->zeno_window : 1e-3 * d->min_period;
  if ((status = jn_zeno_init(ctx, &s->zeno, opts->zeno_events, window)) != JN_OK) goto cleanup;
  for (int i = 0; i <= d->n; i++)
    s->colptr[i] = d->colptr[i];
  for (int k = 0; k < d->nnz; k++)
    s->rowind[k] = d->rowind[k];
  if (SUNContext_Create(NULL, &s->sunctx) != 0) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "SUNContext_Create failed");
    goto cleanup;
  }
  s->y = N_VNew_Serial(d->n, s->sunctx);
  s->ytmp = N_VNew_Serial(d->n, s->sunctx);
  if (!s->y || !s->ytmp) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "could not allocate the state vectors");
    goto cleanup;
  }
  /* before the integrator clones its work vectors from y */
  if (!opts->stock_kernels) {
    jn_kernels_install(s->y);
    jn_kernels_install(s->ytmp);
  }
  if ((status = jn_integ_create(s)) != JN_OK) goto cleanup;
  *out = s;
  return JN_OK;

cleanup:
  jn_sim_free(s);
  return status;
}

static int emit(jn_sim *s, double t, const double *y, int kind) {
  jn_diag_observe(s, t, y);
  if (s->out_fn && s->out_fn(t, y, s->branch, kind, s->out_ud) != 0)
    return jn_fail(s->ctx, JN_ERR_CALLBACK, "the output observer stopped the run at t = %.9g", t);
  return JN_OK;
}

/* The int form of the branch `bits`: word 0 of an int system; of a wide one, the mask where
 * it is below 2^30 (where jn_bits_format writes a number), else -1. */
static int branch_int(const jn_sim *s, const jn_bits *bits) {
  if (!s->wide) return (int)bits[0];
  for (int w = 1; w < s->nwords; w++)
    if (bits[w]) return -1;
  return bits[0] >> JN_BRANCH_MAX_BITS ? -1 : (int)bits[0];
}

/* Reports a switch from the current branch to `next` (bits, already in the state y) and
 * watches for chattering; the caller restarts the integrator when it locates events. */
static int record_event(jn_sim *s, double t, const double *y, const jn_bits *next, int n_fired) {
  const jn_system_desc *d = &s->sys->d;
  size_t nb = (size_t)s->nwords * sizeof *s->bits;
  memcpy(s->pbits, s->bits, nb); /* next is never s->bits: tbits or nbits */
  memcpy(s->bits, next, nb);
  jn_event ev = {t,        s->branch, branch_int(s, next), n_fired, s->fired_guard, s->fired_dir, y,
                 s->pbits, s->bits};
  s->branch = ev.to;
  s->stats.events++;
  if (s->ev_fn && s->ev_fn(&ev, s->ev_ud) != 0)
    return jn_fail(s->ctx, JN_ERR_CALLBACK, "the event observer stopped the run at t = %.9g", t);
  int status = emit(s, t, y, JN_OUT_EVENT);
  if (status != JN_OK) return status;
  jn_zeno_verdict zeno = jn_zeno_push(&s->zeno, t, s->seg_steps);
  if (zeno != JN_ZENO_NONE) {
    char why[128];
    if (zeno == JN_ZENO_ACCUMULATING)
      snprintf(why, sizeof why, "their spacing shrinking toward an accumulation point at t = %.9g",
               s->zeno.t_limit);
    else
      snprintf(why, sizeof why, "at most 2 integrator steps apart (no motion resolved between)");
    char from[JN_SIM_BRANCH_TEXT], to[JN_SIM_BRANCH_TEXT];
    jn_bits_format(ev.from_bits, d->n_guards, from, sizeof from);
    jn_bits_format(ev.to_bits, d->n_guards, to, sizeof to);
    return jn_fail(s->ctx, JN_ERR_ZENO,
                   "chattering: more than %d switches within %.3g s, %s, the last at t = %.12g on "
                   "guard %s (branch %s -> %s); the model may need a sliding mode, or raise "
                   "--zeno-events / lower --zeno-window",
                   s->zeno.limit, s->zeno.window, why, t, d->guard_names[s->fired_guard[0]], from,
                   to);
  }
  if (s->opts.max_events > 0 && s->stats.events >= s->opts.max_events)
    return jn_fail(s->ctx, JN_ERR_ZENO, "the event limit (%ld) was reached at t = %.9g",
                   s->opts.max_events, t);
  return JN_OK;
}

/* The guards that fired at t (in s->roots), and those that cross, in a direction that counts,
 * by t + JN_SIMULTANEOUS (|t| + |h|) on the dense output: then the event moves to that time. */
static int merge_simultaneous(jn_sim *s, double *t) {
  const jn_system_desc *d = &s->sys->d;
  if (jn_integ_root_info(s, s->roots) != JN_OK)
    return jn_fail(s->ctx, JN_ERR_INTERNAL, "root information failed at t = %.9g", *t);
  if (d->n_guards < 2) return JN_OK;
  double h = fabs(jn_integ_last_step(s));
  double t_hi = fmin(*t + JN_SIMULTANEOUS * (fabs(*t) + h), jn_integ_dense_end(s));
  if (!(t_hi > *t) || jn_integ_dky(s, t_hi, s->ytmp) != JN_OK) return JN_OK;
  double *ga = s->g, *gb = s->g + d->n_guards;
  int any = 0;
  if (jn_sim_guards(s, *t, N_VGetArrayPointer(s->y), ga) != JN_OK ||
      jn_sim_guards(s, t_hi, N_VGetArrayPointer(s->ytmp), gb) != JN_OK)
    return jn_fail(s->ctx, JN_ERR_CALLBACK, "the model's guards failed at t = %.9g", *t);
  for (int j = 0; j < d->n_guards; j++) {
    if (s->roots[j]) continue;
    int rising = ga[j] < 0 && gb[j] >= 0, falling = ga[j] > 0 && gb[j] <= 0;
    if ((rising && s->dirs[j] != JN_DIR_FALLING) || (falling && s->dirs[j] != JN_DIR_RISING))
      s->roots[j] = rising ? 1 : -1, any = 1;
  }
  if (any) {
    N_VScale(1.0, s->ytmp, s->y);
    *t = t_hi;
  }
  return JN_OK;
}

/* An int branch as the simulator's bits (s->tbits, all s->nwords words). */
static const jn_bits *int_bits(jn_sim *s, int branch) {
  memset(s->tbits, 0, (size_t)s->nwords * sizeof *s->tbits);
  s->tbits[0] = (jn_bits)(unsigned)branch;
  return s->tbits;
}

/* A located crossing (s->roots, from merge_simultaneous): the switch and the restart. */
static int handle_root(jn_sim *s, double t) {
  double *y = N_VGetArrayPointer(s->y);
  int changed, n_fired;
  int status = jn_switching_apply(s->ctx, s->sys, t, y, s->bits, s->roots, s->tbits, &changed,
                                  s->fired_guard, s->fired_dir, &n_fired);
  if (status != JN_OK || !changed) return status;
  if ((status = record_event(s, t, y, s->tbits, n_fired)) != JN_OK) return status;
  /* a one-step method has no history to continue: there it is the same as keeping the step */
  if (s->opts.restart == JN_RESTART_CONTINUE && s->fam != FAM_ERK && !s->x_root)
    return jn_integ_continue(s, t);
  jn_integ_harvest(s); /* ReInit clears the integrator's counters */
  if ((status = jn_integ_reinit(s, t)) == JN_OK) s->stats.restarts++;
  return status;
}

/* Naive baselines: the branch is whatever the guard signs say after the step; a change is
 * reported at the end of the step that made it, with no location and no restart. */
static int naive_switch(jn_sim *s, double t) {
  const jn_system_desc *d = &s->sys->d;
  const double *y = N_VGetArrayPointer(s->y);
  int n_fired = 0;
  if (jn_sim_state_bits(s, t, y, s->nbits) != JN_OK)
    return jn_fail(s->ctx, JN_ERR_CALLBACK, "the model's guards failed at t = %.9g", t);
  for (int j = 0; j < d->n_guards; j++)
    if (JN_BITS_GET(s->nbits, j) != JN_BITS_GET(s->bits, j)) {
      s->fired_guard[n_fired] = j;
      s->fired_dir[n_fired++] = JN_BITS_GET(s->nbits, j) ? JN_DIR_RISING : JN_DIR_FALLING;
    }
  if (n_fired == 0) return JN_OK;
  int status = record_event(s, t, y, s->nbits, n_fired);
  return status == JN_OK ? jn_sim_band_update(s, t) : status;
}

/* At a stop time the forcing kinks or jumps, and a guard resting exactly at its zero (a
 * damper at rest when a bump begins) may leave it now: the start rule, whose rates see the
 * forcing after t, says to which side, and a guard it puts on the other side switches here.
 * Left to the guard band, such a guard departs as tau^2 and is seen only once it passes the
 * band, sqrt(2 band / |g''|) later: 8.8e-9 s for the quarter car at a bump's start at atol
 * 1e-13 (tests/peer/road_bump.py). A guard off its zero, or held inside the band by a motion
 * that decayed, is left to the band; systems with their own transitions are left alone. */
static int stop_switch(jn_sim *s, double t) {
  const jn_system_desc *d = &s->sys->d;
  double *y = N_VGetArrayPointer(s->y);
  int b, next = s->branch, n_fired = 0;
  if (d->n_guards == 0 || s->wide || s->naive || !d->initial_branch || d->transition) return JN_OK;
  if (jn_switching_guards(s->sys, t, y, s->bits, s->g) != 0 ||
      d->initial_branch(t, y, &b, d->user_data) != 0)
    return jn_fail(s->ctx, JN_ERR_CALLBACK, "the model's guards failed at t = %.9g", t);
  for (int j = 0; j < d->n_guards; j++) {
    if (s->g[j] != 0.0 || !(((b ^ s->branch) >> j) & 1)) continue;
    next ^= 1 << j;
    s->fired_guard[n_fired] = j;
    s->fired_dir[n_fired++] = ((b >> j) & 1) ? JN_DIR_RISING : JN_DIR_FALLING;
  }
  if (n_fired == 0) return JN_OK;
  int status = record_event(s, t, y, int_bits(s, next), n_fired);
  return status == JN_OK ? jn_sim_band_update(s, t) : status;
}

static int start_branch(jn_sim *s, const double *y0) {
  const jn_system_desc *d = &s->sys->d;
  memset(s->bits, 0, (size_t)s->nwords * sizeof *s->bits);
  if (s->wide) {
    if (d->initial_bits && d->initial_bits(s->opts.t0, y0, s->bits, d->user_data) != 0)
      return jn_fail(s->ctx, JN_ERR_CALLBACK, "the start rule failed at t0");
    s->branch = s->branch0 = branch_int(s, s->bits);
    return JN_OK;
  }
  int b = s->opts.initial_branch >= 0 ? s->opts.initial_branch : 0;
  if (d->initial_branch && s->opts.initial_branch < 0 &&
      d->initial_branch(s->opts.t0, y0, &b, d->user_data) != 0)
    return jn_fail(s->ctx, JN_ERR_CALLBACK, "the start rule failed at t0");
  if (b < 0 || b >= d->n_branches)
    return jn_fail(s->ctx, JN_ERR_INPUT, "initial branch %d is out of range (0 .. %d)", b,
                   d->n_branches - 1);
  s->branch = s->branch0 = b;
  s->bits[0] = (jn_bits)(unsigned)b;
  return JN_OK;
}

int jn_sim_run(jn_sim *s, const double *y0, double *y_final, int *branch_final) {
  const jn_system_desc *d = &s->sys->d;
  const jn_sim_opts *o = &s->opts;
  double *y = N_VGetArrayPointer(s->y), *ytmp = N_VGetArrayPointer(s->ytmp);
  double t = o->t0, wall0 = now_seconds();
  int status = JN_OK;
  long k = 1, n_grid = 1, seg_events = 0;

  memset(&s->stats, 0, sizeof s->stats);
  memset(&s->diag, 0, sizeof s->diag);
  s->cb_status = JN_OK;
  jn_zeno_reset(&s->zeno);
  jn_integ_start(s);
  for (int i = 0; i < d->n; i++)
    if (!isfinite(y0[i]))
      return jn_fail(s->ctx, JN_ERR_INPUT, "initial %s is not finite", d->names[i]);
  memcpy(y, y0, (size_t)d->n * sizeof *y);
  s->seg_steps = 0;
  s->t_accepted = o->t0;
  s->t_seg = next_stop(s, o->t0);
  if ((status = start_branch(s, y0)) != JN_OK ||
      (status = jn_switching_band(s->ctx, s->sys, o->t0, y, s->bits, o->atol, s->tau, s->gband)) !=
          JN_OK ||
      (status = jn_diag_start(s, o->t0, y0)) != JN_OK)
    goto cleanup;
  if (!s->initialised && (status = jn_integ_init(s, o->t0)) != JN_OK) goto cleanup;
  if ((status = jn_integ_reinit(s, o->t0)) != JN_OK) goto cleanup;
  if (o->dt_out > 0) n_grid = (long)ceil((o->t_end - o->t0) / o->dt_out - 1e-9);
  if (n_grid < 1) n_grid = 1;
  if ((status = emit(s, t, y, JN_OUT_GRID)) != JN_OK) goto cleanup;

  while (t < o->t_end) {
    double t_start = t;
    int step = jn_integ_step(s, s->t_seg, &t), found = 0;
    if (step < 0) {
      status = step;
      goto cleanup;
    }
    s->t_accepted = t;
    /* one-step mode bypasses the integrators' own step limit, so it is kept here */
    if (s->stats.events != seg_events) {
      seg_events = s->stats.events;
      s->seg_steps = 0;
    }
    if (++s->seg_steps > o->max_steps) {
      status = jn_integ_fail_steps(s, t);
      goto cleanup;
    }
    s->x_root = 0;
    if (step == STEP_ROOT && (status = merge_simultaneous(s, &t)) != JN_OK) goto cleanup;
    if (step == STEP_ROOT) s->x_ready = 0; /* a root without a switch leaves them stale too */
    int watch = (s->fam == FAM_CVODE || s->fam == FAM_ARKODE) && !s->naive && d->n_guards > 0;
    if (step != STEP_ROOT && watch && (status = jn_sim_excursions(s, t_start, &t, &found)) != JN_OK)
      goto cleanup;
    if (found) step = STEP_ROOT, s->x_root = 1;
    /* grid points passed by this step, from the interpolant of the current branch */
    for (; k <= n_grid; k++) {
      double tk = k == n_grid ? o->t_end : o->t0 + (double)k * o->dt_out;
      if (tk > t) break;
      if (jn_integ_dky(s, tk, s->ytmp) != JN_OK) {
        status = jn_fail(s->ctx, JN_ERR_INTERNAL, "dense output failed at t = %.9g", tk);
        goto cleanup;
      }
      if ((status = emit(s, tk, ytmp, JN_OUT_GRID)) != JN_OK) goto cleanup;
    }
    if (step == STEP_ROOT && (status = handle_root(s, t)) != JN_OK) goto cleanup;
    if (s->naive && (status = naive_switch(s, t)) != JN_OK) goto cleanup;
    if (step == STEP_TSTOP && t >= o->t_end) break;
    if (step == STEP_TSTOP) {
      /* a stop time: the forcing kinks or jumps here, so the integrator restarts from it */
      s->t_seg = next_stop(s, t);
      if ((status = stop_switch(s, t)) != JN_OK || (status = jn_integ_reinit(s, t)) != JN_OK)
        goto cleanup;
      s->stats.restarts++;
    }
  }

cleanup:
  jn_integ_harvest(s);
  if (status == JN_OK) jn_diag_observe(s, t, y);
  jn_diag_finish(s);
  s->stats.t_final = t;
  s->stats.wall_time = now_seconds() - wall0;
  if (y_final) memcpy(y_final, y, (size_t)d->n * sizeof *y);
  if (branch_final) *branch_final = s->branch;
  return status;
}

const jn_sim_stats *jn_sim_get_stats(const jn_sim *s) { return &s->stats; }
int jn_sim_initial_branch(const jn_sim *s) { return s->branch0; }
const jn_bits *jn_sim_branch_bits(const jn_sim *s) { return s->bits; }

void jn_sim_set_output(jn_sim *s, jn_output_fn fn, void *ud) {
  s->out_fn = fn;
  s->out_ud = ud;
}

void jn_sim_set_event_handler(jn_sim *s, jn_event_fn fn, void *ud) {
  s->ev_fn = fn;
  s->ev_ud = ud;
}
