/* The simulator: drives CVODE over a hybrid automaton. It owns the SUNDIALS context, the
 * integrator memory and the linear solver (KLU on the model's CSC pattern, or dense), steps in
 * one-step mode so that the output grid is filled from dense output (CVodeGetDky) without
 * forcing steps, hands every root to switching/ and restarts the integrator in the new branch,
 * and keeps the counters across restarts (CVodeReInit clears CVODE's own). */
#include "core/internal.h"
#include "switching/switching.h"

#include <cvode/cvode.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <string.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <time.h>

struct jn_sim {
  jn_ctx *ctx;
  const jn_system *sys;
  jn_sim_opts opts;
  SUNContext sunctx;
  void *cvode;
  N_Vector y, ytmp;
  SUNMatrix J;
  SUNLinearSolver LS;
  SUNNonlinearSolver NLS;
  sunindextype *colptr, *rowind; /* the pattern in SUNDIALS' index type */
  double *jac_values;            /* scratch for the dense path */
  int *roots, *dirs, *fired_guard, *fired_dir;
  jn_zeno zeno;
  int branch, branch0;
  int initialised;
  double t_fail; /* time of a callback failure, reported in the message */
  int cb_status; /* JN_OK, or the failure a callback recorded */
  jn_output_fn out_fn;
  void *out_ud;
  jn_event_fn ev_fn;
  void *ev_ud;
  jn_sim_stats stats;
};

static const char *const integrator_names[JN_INT_COUNT] = {"cvode-bdf-klu", "cvode-bdf-dense",
                                                           "cvode-adams"};

const char *jn_integrator_name(jn_integrator integ) {
  return (integ >= 0 && integ < JN_INT_COUNT) ? integrator_names[integ] : "unknown";
}

int jn_integrator_from_name(const char *name, jn_integrator *out) {
  for (int i = 0; i < JN_INT_COUNT; i++)
    if (strcmp(name, integrator_names[i]) == 0) {
      *out = (jn_integrator)i;
      return JN_OK;
    }
  return JN_ERR_INPUT;
}

void jn_sim_opts_default(jn_sim_opts *o) {
  memset(o, 0, sizeof *o);
  o->t0 = 0.0;
  o->t_end = 1.0;
  o->rtol = 1e-10;
  o->atol = 1e-12;
  o->dt_out = 1e-3;
  o->integrator = JN_INT_CVODE_BDF_KLU;
  o->initial_branch = -1;
  o->max_steps = 100000;
  o->zeno_events = 50;
  o->zeno_window = 0.0;
  o->max_events = 0;
}

static double now_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A callback failure is recorded once, with the time, and turned into CVODE's unrecoverable
 * return so that the integrator stops at once. */
static int callback_failed(jn_sim *s, double t, int status, const char *what) {
  if (s->cb_status == JN_OK) {
    s->t_fail = t;
    s->cb_status = status;
    if (status != JN_OK && jn_ctx_status(s->ctx) == JN_OK)
      jn_fail(s->ctx, status, "%s at t = %.9g", what, t);
  }
  return -1;
}

static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *ud) {
  jn_sim *s = ud;
  const jn_system_desc *d = &s->sys->d;
  double *yd = N_VGetArrayPointer(ydot);
  if (d->flow(t, N_VGetArrayPointer(y), yd, s->branch, d->user_data) != 0)
    return callback_failed(s, t, JN_ERR_CALLBACK, "the model's flow failed");
  for (int i = 0; i < d->n; i++)
    if (!isfinite(yd[i])) {
      jn_fail(s->ctx, JN_ERR_CALLBACK,
              "the right-hand side is not finite at t = %.9g: d/dt %s = %g in branch %d", t,
              d->names[i], yd[i], s->branch);
      return callback_failed(s, t, JN_ERR_CALLBACK, "");
    }
  return 0;
}

static int guard_fn(sunrealtype t, N_Vector y, sunrealtype *g, void *ud) {
  jn_sim *s = ud;
  const jn_system_desc *d = &s->sys->d;
  if (d->guards(t, N_VGetArrayPointer(y), g, s->branch, d->user_data) != 0)
    return callback_failed(s, t, JN_ERR_CALLBACK, "the model's guards failed");
  return 0;
}

static int jac_sparse(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud, N_Vector t1,
                      N_Vector t2, N_Vector t3) {
  (void)fy, (void)t1, (void)t2, (void)t3;
  jn_sim *s = ud;
  const jn_system_desc *d = &s->sys->d;
  /* CVODE may have rebuilt the structure of J; the pattern is ours, so restore it. */
  memcpy(SM_INDEXPTRS_S(J), s->colptr, ((size_t)d->n + 1) * sizeof(sunindextype));
  memcpy(SM_INDEXVALS_S(J), s->rowind, (size_t)d->nnz * sizeof(sunindextype));
  if (d->jac(t, N_VGetArrayPointer(y), SM_DATA_S(J), s->branch, d->user_data) != 0)
    return callback_failed(s, t, JN_ERR_CALLBACK, "the model's Jacobian failed");
  return 0;
}

static int jac_dense(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud, N_Vector t1,
                     N_Vector t2, N_Vector t3) {
  (void)fy, (void)t1, (void)t2, (void)t3;
  jn_sim *s = ud;
  const jn_system_desc *d = &s->sys->d;
  if (d->jac(t, N_VGetArrayPointer(y), s->jac_values, s->branch, d->user_data) != 0)
    return callback_failed(s, t, JN_ERR_CALLBACK, "the model's Jacobian failed");
  SUNMatZero(J);
  for (int c = 0; c < d->n; c++) {
    double *col = SM_COLUMN_D(J, c);
    for (int k = d->colptr[c]; k < d->colptr[c + 1]; k++)
      col[d->rowind[k]] = s->jac_values[k];
  }
  return 0;
}

void jn_sim_free(jn_sim *s) {
  if (!s) return;
  jn_ctx *ctx = s->ctx;
  if (s->cvode) CVodeFree(&s->cvode);
  if (s->LS) SUNLinSolFree(s->LS);
  if (s->NLS) SUNNonlinSolFree(s->NLS);
  if (s->J) SUNMatDestroy(s->J);
  if (s->y) N_VDestroy(s->y);
  if (s->ytmp) N_VDestroy(s->ytmp);
  if (s->sunctx) SUNContext_Free(&s->sunctx);
  jn_dealloc(ctx, s->colptr);
  jn_dealloc(ctx, s->rowind);
  jn_dealloc(ctx, s->jac_values);
  jn_dealloc(ctx, s->roots);
  jn_dealloc(ctx, s->dirs);
  jn_dealloc(ctx, s->fired_guard);
  jn_dealloc(ctx, s->fired_dir);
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
  if (o->max_steps <= 0 || o->zeno_events <= 0 || o->max_events < 0 || !(o->zeno_window >= 0))
    return jn_fail(ctx, JN_ERR_INPUT,
                   "max_steps and zeno_events must be positive, zeno_window and max_events not "
                   "negative");
  return JN_OK;
}

int jn_sim_create(jn_ctx *ctx, const jn_system *sys, const jn_sim_opts *opts, jn_sim **out) {
  int status;
  jn_sim *s = NULL;
  *out = NULL;
  if ((status = check_opts(ctx, opts)) != JN_OK) return status;
  const jn_system_desc *d = &sys->d;
  size_t ng = (size_t)(d->n_guards > 0 ? d->n_guards : 1);
  s = jn_calloc(ctx, 1, sizeof *s);
  if (!s) return JN_ERR_NOMEM;
  s->ctx = ctx;
  s->sys = sys;
  s->opts = *opts;
  s->colptr = jn_calloc(ctx, (size_t)d->n + 1, sizeof *s->colptr);
  s->rowind = jn_calloc(ctx, (size_t)d->nnz, sizeof *s->rowind);
  s->jac_values = jn_calloc(ctx, (size_t)d->nnz, sizeof *s->jac_values);
  s->roots = jn_calloc(ctx, ng, sizeof *s->roots);
  s->dirs = jn_calloc(ctx, ng, sizeof *s->dirs);
  s->fired_guard = jn_calloc(ctx, ng, sizeof *s->fired_guard);
  s->fired_dir = jn_calloc(ctx, ng, sizeof *s->fired_dir);
  if (!s->colptr || !s->rowind || !s->jac_values || !s->roots || !s->dirs || !s->fired_guard ||
      !s->fired_dir) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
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
  int lmm = opts->integrator == JN_INT_CVODE_ADAMS ? CV_ADAMS : CV_BDF;
  s->cvode = CVodeCreate(lmm, s->sunctx);
  if (!s->cvode) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "CVodeCreate failed");
    goto cleanup;
  }
  *out = s;
  return JN_OK;

cleanup:
  jn_sim_free(s);
  return status;
}

/* CVodeInit and the solver attachments are made at the first run (they need an initial
 * state); later runs and restarts use CVodeReInit. */
static int first_init(jn_sim *s, double t0) {
  const jn_system_desc *d = &s->sys->d;
  jn_ctx *ctx = s->ctx;
  int flag = CVodeInit(s->cvode, rhs, t0, s->y);
  if (flag == CV_SUCCESS) flag = CVodeSetUserData(s->cvode, s);
  if (flag == CV_SUCCESS) flag = CVodeSStolerances(s->cvode, s->opts.rtol, s->opts.atol);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(s->cvode, s->opts.max_steps);
  if (flag == CV_SUCCESS) flag = CVodeSetStopTime(s->cvode, s->opts.t_end);
  if (flag == CV_SUCCESS && d->n_guards > 0) flag = CVodeRootInit(s->cvode, d->n_guards, guard_fn);
  if (flag != CV_SUCCESS)
    return jn_fail(ctx, JN_ERR_SOLVER, "CVODE set-up failed: %s", CVodeGetReturnFlagName(flag));
  switch (s->opts.integrator) {
  case JN_INT_CVODE_BDF_KLU:
    s->J = SUNSparseMatrix(d->n, d->n, d->nnz, CSC_MAT, s->sunctx);
    if (s->J) s->LS = SUNLinSol_KLU(s->y, s->J, s->sunctx);
    if (!s->LS) return jn_fail(ctx, JN_ERR_NOMEM, "could not create the KLU solver");
    flag = CVodeSetLinearSolver(s->cvode, s->LS, s->J);
    if (flag == CV_SUCCESS) flag = CVodeSetJacFn(s->cvode, jac_sparse);
    break;
  case JN_INT_CVODE_BDF_DENSE:
    s->J = SUNDenseMatrix(d->n, d->n, s->sunctx);
    if (s->J) s->LS = SUNLinSol_Dense(s->y, s->J, s->sunctx);
    if (!s->LS) return jn_fail(ctx, JN_ERR_NOMEM, "could not create the dense solver");
    flag = CVodeSetLinearSolver(s->cvode, s->LS, s->J);
    if (flag == CV_SUCCESS) flag = CVodeSetJacFn(s->cvode, jac_dense);
    break;
  default:
    s->NLS = SUNNonlinSol_FixedPoint(s->y, 0, s->sunctx);
    if (!s->NLS) return jn_fail(ctx, JN_ERR_NOMEM, "could not create the fixed-point solver");
    flag = CVodeSetNonlinearSolver(s->cvode, s->NLS);
    break;
  }
  if (flag != CV_SUCCESS)
    return jn_fail(ctx, JN_ERR_SOLVER, "CVODE solver set-up failed: %d", flag);
  s->initialised = 1;
  return JN_OK;
}

/* Adds CVODE's counters to ours; called before every restart after an event and at the
 * end of a run. */
static void harvest_stats(jn_sim *s) {
  long v;
  jn_sim_stats *st = &s->stats;
  if (CVodeGetNumSteps(s->cvode, &v) == CV_SUCCESS) st->steps += v;
  if (CVodeGetNumRhsEvals(s->cvode, &v) == CV_SUCCESS) st->rhs_evals += v;
  if (CVodeGetNumErrTestFails(s->cvode, &v) == CV_SUCCESS) st->err_test_fails += v;
  if (CVodeGetNumNonlinSolvConvFails(s->cvode, &v) == CV_SUCCESS) st->nonlin_conv_fails += v;
  if (CVodeGetNumGEvals(s->cvode, &v) == CV_SUCCESS) st->root_evals += v;
  if (s->LS) {
    if (CVodeGetNumJacEvals(s->cvode, &v) == CV_SUCCESS) st->jac_evals += v;
    if (CVodeGetNumLinSolvSetups(s->cvode, &v) == CV_SUCCESS) st->lin_setups += v;
    if (CVodeGetNumLinRhsEvals(s->cvode, &v) == CV_SUCCESS) st->rhs_evals += v;
  }
}

/* (Re)starts the integrator at (t, y) in the current branch. */
static int restart(jn_sim *s, double t) {
  const jn_system_desc *d = &s->sys->d;
  int flag = CVodeReInit(s->cvode, t, s->y);
  if (flag == CV_SUCCESS && d->n_guards > 0) {
    int status = jn_switching_directions(s->ctx, s->sys, s->branch, s->dirs);
    if (status != JN_OK) return status;
    flag = CVodeSetRootDirection(s->cvode, s->dirs);
  }
  if (flag != CV_SUCCESS)
    return jn_fail(s->ctx, JN_ERR_SOLVER, "CVODE restart failed at t = %.9g: %s", t,
                   CVodeGetReturnFlagName(flag));
  s->stats.restarts++;
  return JN_OK;
}

static int emit(jn_sim *s, double t, const double *y, int kind) {
  if (s->out_fn && s->out_fn(t, y, s->branch, kind, s->out_ud) != 0)
    return jn_fail(s->ctx, JN_ERR_CALLBACK, "the output observer stopped the run at t = %.9g", t);
  return JN_OK;
}

static int handle_root(jn_sim *s, double t) {
  const jn_system_desc *d = &s->sys->d;
  double *y = N_VGetArrayPointer(s->y);
  int next, n_fired, status;
  if (CVodeGetRootInfo(s->cvode, s->roots) != CV_SUCCESS)
    return jn_fail(s->ctx, JN_ERR_INTERNAL, "CVodeGetRootInfo failed at t = %.9g", t);
  status = jn_switching_apply(s->ctx, s->sys, t, y, s->branch, s->roots, &next, s->fired_guard,
                              s->fired_dir, &n_fired);
  if (status != JN_OK || next == s->branch) return status;
  jn_event ev = {t, s->branch, next, n_fired, s->fired_guard, s->fired_dir, y};
  s->branch = next;
  s->stats.events++;
  if (s->ev_fn && s->ev_fn(&ev, s->ev_ud) != 0)
    return jn_fail(s->ctx, JN_ERR_CALLBACK, "the event observer stopped the run at t = %.9g", t);
  if ((status = emit(s, t, y, JN_OUT_EVENT)) != JN_OK) return status;
  if (jn_zeno_push(&s->zeno, t))
    return jn_fail(s->ctx, JN_ERR_ZENO,
                   "chattering: more than %d switches within %.3g s, the last at t = %.12g on "
                   "guard %s (branch %d -> %d); the model may need a sliding mode, or raise "
                   "--zeno-events / lower --zeno-window",
                   s->zeno.limit, s->zeno.window, t, d->guard_names[s->fired_guard[0]], ev.from,
                   ev.to);
  if (s->opts.max_events > 0 && s->stats.events >= s->opts.max_events)
    return jn_fail(s->ctx, JN_ERR_ZENO, "the event limit (%ld) was reached at t = %.9g",
                   s->opts.max_events, t);
  harvest_stats(s); /* CVodeReInit clears CVODE's counters */
  return restart(s, t);
}

static int start_branch(jn_sim *s, const double *y0) {
  const jn_system_desc *d = &s->sys->d;
  int b = s->opts.initial_branch >= 0 ? s->opts.initial_branch : 0;
  if (d->initial_branch && s->opts.initial_branch < 0 &&
      d->initial_branch(s->opts.t0, y0, &b, d->user_data) != 0)
    return jn_fail(s->ctx, JN_ERR_CALLBACK, "the start rule failed at t0");
  if (b < 0 || b >= d->n_branches)
    return jn_fail(s->ctx, JN_ERR_INPUT, "initial branch %d is out of range (0 .. %d)", b,
                   d->n_branches - 1);
  s->branch = s->branch0 = b;
  return JN_OK;
}

int jn_sim_run(jn_sim *s, const double *y0, double *y_final, int *branch_final) {
  const jn_system_desc *d = &s->sys->d;
  const jn_sim_opts *o = &s->opts;
  double *y = N_VGetArrayPointer(s->y), *ytmp = N_VGetArrayPointer(s->ytmp);
  double t = o->t0, wall0 = now_seconds();
  int status = JN_OK;
  long k = 1, n_grid = 1;

  memset(&s->stats, 0, sizeof s->stats);
  s->cb_status = JN_OK;
  jn_zeno_reset(&s->zeno);
  for (int i = 0; i < d->n; i++)
    if (!isfinite(y0[i]))
      return jn_fail(s->ctx, JN_ERR_INPUT, "initial %s is not finite", d->names[i]);
  memcpy(y, y0, (size_t)d->n * sizeof *y);
  if ((status = start_branch(s, y0)) != JN_OK) goto cleanup;
  if (!s->initialised && (status = first_init(s, o->t0)) != JN_OK) goto cleanup;
  if ((status = restart(s, o->t0)) != JN_OK) goto cleanup;
  s->stats.restarts = 0;
  if (o->dt_out > 0) n_grid = (long)ceil((o->t_end - o->t0) / o->dt_out - 1e-9);
  if (n_grid < 1) n_grid = 1;
  if ((status = emit(s, t, y, JN_OUT_GRID)) != JN_OK) goto cleanup;

  long seg_steps = 0, seg_events = 0;
  while (t < o->t_end) {
    int flag = CVode(s->cvode, o->t_end, s->y, &t, CV_ONE_STEP);
    /* one-step mode bypasses CVODE's own mxstep, so the limit per segment is kept here */
    if (s->stats.events != seg_events) {
      seg_events = s->stats.events;
      seg_steps = 0;
    }
    if (++seg_steps > o->max_steps) {
      status = jn_fail(s->ctx, JN_ERR_SOLVER,
                       "CVODE failed at t = %.9g: CV_TOO_MUCH_WORK (more than %ld steps since the "
                       "last switch; raise --max-steps or loosen the tolerances)",
                       t, o->max_steps);
      goto cleanup;
    }
    if (flag < 0) {
      if (s->cb_status != JN_OK) {
        status = s->cb_status;
      } else {
        double tcur = t;
        CVodeGetCurrentTime(s->cvode, &tcur);
        status = jn_fail(s->ctx, JN_ERR_SOLVER, "CVODE failed at t = %.9g: %s", tcur,
                         CVodeGetReturnFlagName(flag));
      }
      goto cleanup;
    }
    /* Grid points passed by this step, from the interpolant of the current branch. */
    for (; k <= n_grid; k++) {
      double tk = k == n_grid ? o->t_end : o->t0 + (double)k * o->dt_out;
      if (tk > t) break;
      if (CVodeGetDky(s->cvode, tk, 0, s->ytmp) != CV_SUCCESS) {
        status = jn_fail(s->ctx, JN_ERR_INTERNAL, "dense output failed at t = %.9g", tk);
        goto cleanup;
      }
      if ((status = emit(s, tk, ytmp, JN_OUT_GRID)) != JN_OK) goto cleanup;
    }
    if (flag == CV_ROOT_RETURN && (status = handle_root(s, t)) != JN_OK) goto cleanup;
    if (flag == CV_TSTOP_RETURN) break;
  }

cleanup:
  harvest_stats(s);
  s->stats.t_final = t;
  s->stats.wall_time = now_seconds() - wall0;
  if (y_final) memcpy(y_final, y, (size_t)d->n * sizeof *y);
  if (branch_final) *branch_final = s->branch;
  return status;
}

const jn_sim_stats *jn_sim_get_stats(const jn_sim *s) { return &s->stats; }
int jn_sim_initial_branch(const jn_sim *s) { return s->branch0; }

void jn_sim_set_output(jn_sim *s, jn_output_fn fn, void *ud) {
  s->out_fn = fn;
  s->out_ud = ud;
}

void jn_sim_set_event_handler(jn_sim *s, jn_event_fn fn, void *ud) {
  s->ev_fn = fn;
  s->ev_ud = ud;
}
