/* The integrator back-ends behind one small interface (create, init, reinit, one step, dense
 * output, root information, counters): CVODE (BDF with KLU or dense LU, Adams with fixed-point
 * iteration, BDF without root-finding), ARKODE's ARKStep (explicit Dormand-Prince 5(4) and
 * Fehlberg 8(7), implicit SDIRK with KLU) and a fixed-step classic RK4 with cubic Hermite dense
 * output. The callbacks evaluate the model in the simulator's current branch, or, for the
 * naive baselines, in the branch the state's guard signs give. */
#include <arkode/arkode_arkstep.h>
#include <cvode/cvode.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "core/sim_internal.h"

/* A callback failure is recorded once and turned into the integrator's unrecoverable return,
 * so that it stops at once; the run loop reports the recorded message. */
static int callback_failed(jn_sim *s, double t, const char *what) {
  if (s->cb_status == JN_OK) {
    s->cb_status = JN_ERR_CALLBACK;
    if (what) jn_fail(s->ctx, JN_ERR_CALLBACK, "%s at t = %.9g", what, t);
  }
  return -1;
}

/* The name of an integrator return flag in buf. SUNDIALS' Get*ReturnFlagName allocate the
 * string they return, which the caller must free. */
static const char *flag_name(jn_family fam, int flag, char *buf, size_t len) {
  char *name = fam == FAM_CVODE ? CVodeGetReturnFlagName(flag) : ARKStepGetReturnFlagName(flag);
  snprintf(buf, len, "%s", name ? name : "unknown flag");
  free(name);
  return buf;
}

int jn_sim_state_bits(jn_sim *s, double t, const double *y, jn_bits *bits) {
  const jn_system_desc *d = &s->sys->d;
  memset(bits, 0, (size_t)s->nwords * sizeof *bits);
  if (d->n_guards == 0) return JN_OK;
  if (jn_sim_guards(s, t, y, s->g) != JN_OK) return JN_ERR_CALLBACK;
  for (int j = 0; j < d->n_guards; j++)
    if (s->g[j] >= 0) bits[j >> 6] |= (jn_bits)1 << (j & 63);
  return JN_OK;
}

int jn_sim_directions(jn_sim *s, int *dir) {
  return jn_switching_directions(s->ctx, s->sys, s->bits, dir);
}

int jn_sim_band_update(jn_sim *s, double t) {
  const jn_system_desc *d = &s->sys->d;
  int status;
  s->x_ready = 0; /* a (re)start: the excursion watch begins afresh */
  if (d->n_guards == 0) return JN_OK;
  if ((status = jn_sim_directions(s, s->dirs)) != JN_OK) return status;
  /* the raw guard values decide the side only for guards that count either way */
  if (jn_switching_guards(s->sys, t, N_VGetArrayPointer(s->y), s->bits, s->g) != 0)
    return jn_fail(s->ctx, JN_ERR_CALLBACK, "the model's guards failed at t = %.9g", t);
  jn_switching_band_shift(d->n_guards, s->tau, s->dirs, s->g, s->shift);
  return JN_OK;
}

/* The index of the first non-finite of n values, or -1. A double is not finite exactly where
 * its exponent field is all ones, and then (and only then) adding 2^52 to that field carries
 * into the sign bit: one pass of integer operations without branches, which the compiler
 * vectorises, and the culprit is looked for only when there is one. */
static inline int first_nonfinite(const double *v, int n) {
  const uint64_t EXP = 0x7ff0000000000000u, ONE = (uint64_t)1 << 52;
  uint64_t acc = 0;
#pragma GCC unroll 4
  for (int i = 0; i < n; i++) {
    uint64_t u;
    memcpy(&u, &v[i], sizeof u);
    acc |= (u & EXP) + ONE;
  }
  if (!(acc >> 63)) return -1;
  for (int i = 0; i < n; i++)
    if (!isfinite(v[i])) return i;
  return -1;
}

/* The state as "a = 0.1, a_dot = 0" (at most 16 values), for messages. */
static const char *state_text(const jn_system_desc *d, const double *y, char *buf, size_t size) {
  size_t len = 0;
  buf[0] = '\0';
  for (int k = 0; k < d->n && k < 16 && len + 64 < size; k++)
    len += (size_t)snprintf(buf + len, size - len, "%s%s = %.6g", k ? ", " : "", d->names[k], y[k]);
  if (d->n > 16 && len + 8 < size) snprintf(buf + len, size - len, ", ...");
  return buf;
}

/* The branch as text for a message: the int, or the hexadecimal mask of a wide one. */
static const char *branch_text(const jn_sim *s, const jn_bits *bits, char *buf, size_t len) {
  jn_bits_format(bits, s->sys->d.n_guards, buf, len);
  return buf;
}

/* A right-hand side with a non-finite value i: the message, away from the hot path. */
static void __attribute__((noinline, cold))
flow_not_finite(jn_sim *s, double t, const double *y, const double *yd, const jn_bits *bits, int i,
                char *msg, size_t size) {
  const jn_system_desc *d = &s->sys->d;
  char state[512], branch[JN_SIM_BRANCH_TEXT];
  int k = first_nonfinite(y, d->n);
  if (k >= 0) /* the run only ever hands finite states on: this one is an integrator's trial */
    snprintf(msg, size,
             "the integrator's trial state is not finite in the step from t = %.9g: %s = %g, "
             "reached from a finite state (its step or Newton iteration diverged)",
             s->t_accepted, d->names[k], y[k]);
  else
    snprintf(msg, size,
             "the right-hand side is not finite at t = %.9g: d/dt %s = %g in branch %s, at the "
             "state %s",
             t, d->names[i], yd[i], branch_text(s, bits, branch, sizeof branch),
             state_text(d, y, state, sizeof state));
}

/* A right-hand side with non-finite value i: at a trial stage of DOP853 (trial = 1) returns 1,
 * and the step is rejected and tried shorter, as an explicit method must when a too-long step
 * throws its stages far off the motion (a stiff spring beyond its range); the message is kept
 * for the case where no shorter step helps. Anywhere else the run stops. Out of line: the hot
 * path keeps no message buffer. */
static int __attribute__((noinline, cold))
flow_rejected(jn_sim *s, double t, const double *y, const double *yd, const jn_bits *bits, int i,
              int trial) {
  if (trial) {
    flow_not_finite(s, t, y, yd, bits, i, s->trial_msg, sizeof s->trial_msg);
    return 1;
  }
  char msg[sizeof s->trial_msg];
  flow_not_finite(s, t, y, yd, bits, i, msg, sizeof msg);
  jn_fail(s->ctx, JN_ERR_CALLBACK, "%s", msg);
  return callback_failed(s, t, NULL);
}

/* The flow at (t, y): 0, -1 where the model failed, or flow_rejected's answer to a non-finite
 * value. */
static int eval_flow(jn_sim *s, double t, const double *y, double *yd, const jn_bits *bits,
                     int trial) {
  /* one call for every system: an int one is behind the adapter jn_system_create chose */
  if (s->flow(t, y, yd, bits, s->flow_ud) != 0)
    return callback_failed(s, t, "the model's flow failed");
  int i = first_nonfinite(yd, s->sys->d.n);
  return i < 0 ? 0 : flow_rejected(s, t, y, yd, bits, i, trial);
}

/* The integrators' own messages are kept, not printed: the run's error quotes the last. */
static void keep_message(int code, const char *module, const char *function, char *msg, void *ud) {
  (void)module, (void)function;
  jn_sim *s = ud;
  if (code < 0) snprintf(s->integ_msg, sizeof s->integ_msg, "%s", msg);
}

/* The branch the model is evaluated in: the simulator's, or the state's for naive runs. */
static int eval_branch(jn_sim *s, double t, const double *y, const jn_bits **bits) {
  *bits = s->bits;
  if (!s->naive) return 0;
  *bits = s->nbits;
  if (jn_sim_state_bits(s, t, y, s->nbits) != JN_OK)
    return callback_failed(s, t, "the model's guards failed");
  return 0;
}

static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *ud) {
  jn_sim *s = ud;
  const jn_bits *bits;
  const double *yy = N_VGetArrayPointer(y);
  if (eval_branch(s, t, yy, &bits) != 0) return -1;
  return eval_flow(s, t, yy, N_VGetArrayPointer(ydot), bits, 0);
}

int jn_sim_guards(jn_sim *s, double t, const double *y, double *g) {
  const jn_system_desc *d = &s->sys->d;
  if (jn_switching_guards(s->sys, t, y, s->bits, g) != 0) return JN_ERR_CALLBACK;
  for (int j = 0; j < d->n_guards; j++)
    g[j] += s->shift[j];
  return JN_OK;
}

static int guard_fn(sunrealtype t, N_Vector y, sunrealtype *g, void *ud) {
  jn_sim *s = ud;
  if (jn_sim_guards(s, t, N_VGetArrayPointer(y), g) != JN_OK)
    return callback_failed(s, t, "the model's guards failed");
  return 0;
}

/* The same two for the native integrator, on plain arrays. */
static int erk_rhs(double t, const double *y, double *f, void *ud) {
  jn_sim *s = ud;
  return eval_flow(s, t, y, f, s->bits, 1);
}

static int erk_guards(double t, const double *y, double *g, void *ud) {
  jn_sim *s = ud;
  if (jn_sim_guards(s, t, y, g) != JN_OK) return callback_failed(s, t, "the model's guards failed");
  return 0;
}

static int eval_jac(jn_sim *s, double t, const double *y, double *values) {
  const jn_system_desc *d = &s->sys->d;
  const jn_bits *bits;
  if (eval_branch(s, t, y, &bits) != 0) return -1;
  if (s->jac(t, y, values, bits, s->flow_ud) != 0)
    return callback_failed(s, t, "the model's Jacobian failed");
  /* a non-finite Jacobian turns the Newton iteration's states into NaN: named here, at the
   * finite state where it arises, not later at a state of NaNs */
  int k = first_nonfinite(values, d->nnz), c = 0;
  if (k < 0) return 0;
  while (d->colptr[c + 1] <= k)
    c++;
  char state[512], branch[JN_SIM_BRANCH_TEXT];
  jn_fail(s->ctx, JN_ERR_CALLBACK,
          "the Jacobian is not finite at t = %.9g: d(d/dt %s)/d %s = %g in branch %s, at the "
          "state %s",
          t, d->names[d->rowind[k]], d->names[c], values[k],
          branch_text(s, bits, branch, sizeof branch), state_text(d, y, state, sizeof state));
  return callback_failed(s, t, NULL);
}

static int jac_sparse(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud, N_Vector t1,
                      N_Vector t2, N_Vector t3) {
  (void)fy, (void)t1, (void)t2, (void)t3;
  jn_sim *s = ud;
  const jn_system_desc *d = &s->sys->d;
  /* the integrator may have rebuilt the structure of J; the pattern is ours, so restore it */
  memcpy(SM_INDEXPTRS_S(J), s->colptr, ((size_t)d->n + 1) * sizeof(sunindextype));
  memcpy(SM_INDEXVALS_S(J), s->rowind, (size_t)d->nnz * sizeof(sunindextype));
  return eval_jac(s, t, N_VGetArrayPointer(y), SM_DATA_S(J));
}

static int jac_dense(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud, N_Vector t1,
                     N_Vector t2, N_Vector t3) {
  (void)fy, (void)t1, (void)t2, (void)t3;
  jn_sim *s = ud;
  const jn_system_desc *d = &s->sys->d;
  if (eval_jac(s, t, N_VGetArrayPointer(y), s->jac_values) != 0) return -1;
  SUNMatZero(J);
  for (int c = 0; c < d->n; c++) {
    double *col = SM_COLUMN_D(J, c);
    for (int k = d->colptr[c]; k < d->colptr[c + 1]; k++)
      col[d->rowind[k]] = s->jac_values[k];
  }
  return 0;
}

int jn_integ_create(jn_sim *s) {
  const jn_system_desc *d = &s->sys->d;
  int status;
  switch (s->opts.integrator) {
  case JN_INT_CVODE_BDF_KLU:
  case JN_INT_CVODE_BDF_DENSE:
  case JN_INT_CVODE_BDF_NOROOT:
    s->fam = FAM_CVODE;
    s->mem = CVodeCreate(CV_BDF, s->sunctx);
    break;
  case JN_INT_CVODE_ADAMS:
    s->fam = FAM_CVODE;
    s->mem = CVodeCreate(CV_ADAMS, s->sunctx);
    break;
  case JN_INT_ARKODE_ERK:
  case JN_INT_ARKODE_ERK8:
  case JN_INT_ARKODE_DIRK:
    s->fam = FAM_ARKODE;
    return JN_OK; /* ARKStepCreate needs the initial state: made at init */
  case JN_INT_RK4_FIXED:
    s->fam = FAM_RK4;
    s->rk = jn_calloc(s->ctx, 8 * (size_t)d->n, sizeof *s->rk);
    return s->rk ? JN_OK : JN_ERR_NOMEM;
  case JN_INT_DOP853:
  case JN_INT_AUTO: /* BDF's memory is made if and when the run turns out stiff */
    s->fam = FAM_ERK;
    status = jn_erk_create(s->ctx, d->n, d->n_guards, erk_rhs, erk_guards, s, s->opts.rtol,
                           s->opts.atol, &s->erk);
    if (status == JN_OK) jn_erk_set_max_step(s->erk, s->opts.h_max);
    return status;
  default: return jn_fail(s->ctx, JN_ERR_INPUT, "unknown integrator %d", (int)s->opts.integrator);
  }
  return s->mem ? JN_OK : jn_fail(s->ctx, JN_ERR_NOMEM, "could not create the integrator");
}

static int attach_linear_solver(jn_sim *s, int dense) {
  const jn_system_desc *d = &s->sys->d;
  int flag;
  if (dense) {
    s->J = SUNDenseMatrix(d->n, d->n, s->sunctx);
    if (s->J) s->LS = SUNLinSol_Dense(s->y, s->J, s->sunctx);
  } else {
    s->J = SUNSparseMatrix(d->n, d->n, d->nnz, CSC_MAT, s->sunctx);
    /* before the integrator clones its saved Jacobian from J */
    if (!s->opts.stock_kernels) jn_kernels_install_matrix(s->J);
    if (s->J) s->LS = SUNLinSol_KLU(s->y, s->J, s->sunctx);
    if (!s->opts.stock_kernels) jn_kernels_install_klu(s->LS);
  }
  if (!s->LS) return jn_fail(s->ctx, JN_ERR_NOMEM, "could not create the linear solver");
  if (s->fam == FAM_CVODE) {
    flag = CVodeSetLinearSolver(s->mem, s->LS, s->J);
    if (flag == CV_SUCCESS) flag = CVodeSetJacFn(s->mem, dense ? jac_dense : jac_sparse);
  } else {
    flag = ARKStepSetLinearSolver(s->mem, s->LS, s->J);
    if (flag == ARK_SUCCESS) flag = ARKStepSetJacFn(s->mem, dense ? jac_dense : jac_sparse);
  }
  return flag == 0 ? JN_OK
                   : jn_fail(s->ctx, JN_ERR_SOLVER, "linear solver set-up failed (%d)", flag);
}

static int init_cvode(jn_sim *s, double t0) {
  const jn_system_desc *d = &s->sys->d;
  const jn_sim_opts *o = &s->opts;
  int flag = CVodeInit(s->mem, rhs, t0, s->y);
  if (flag == CV_SUCCESS) flag = CVodeSetUserData(s->mem, s);
  if (flag == CV_SUCCESS) flag = CVodeSetErrHandlerFn(s->mem, keep_message, s);
  if (flag == CV_SUCCESS) flag = CVodeSStolerances(s->mem, o->rtol, o->atol);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(s->mem, o->max_steps);
  if (flag == CV_SUCCESS) flag = CVodeSetStopTime(s->mem, o->t_end);
  if (flag == CV_SUCCESS && o->h_max > 0) flag = CVodeSetMaxStep(s->mem, o->h_max);
  if (flag == CV_SUCCESS && d->n_guards > 0 && !s->naive)
    flag = CVodeRootInit(s->mem, d->n_guards, guard_fn);
  if (flag != CV_SUCCESS) {
    char nm[64];
    return jn_fail(s->ctx, JN_ERR_SOLVER, "CVODE set-up failed: %s",
                   flag_name(FAM_CVODE, flag, nm, sizeof nm));
  }
  if (o->integrator == JN_INT_CVODE_ADAMS) {
    s->NLS = SUNNonlinSol_FixedPoint(s->y, 0, s->sunctx);
    if (!s->NLS) return jn_fail(s->ctx, JN_ERR_NOMEM, "could not create the fixed-point solver");
    flag = CVodeSetNonlinearSolver(s->mem, s->NLS);
    return flag == CV_SUCCESS ? JN_OK : jn_fail(s->ctx, JN_ERR_SOLVER, "CVODE set-up failed");
  }
  return attach_linear_solver(s, o->integrator == JN_INT_CVODE_BDF_DENSE);
}

static int init_arkode(jn_sim *s, double t0) {
  const jn_system_desc *d = &s->sys->d;
  const jn_sim_opts *o = &s->opts;
  int implicit = o->integrator == JN_INT_ARKODE_DIRK, flag;
  s->mem = ARKStepCreate(implicit ? NULL : rhs, implicit ? rhs : NULL, t0, s->y, s->sunctx);
  if (!s->mem) return jn_fail(s->ctx, JN_ERR_NOMEM, "could not create ARKStep");
  if (implicit)
    flag = ARKStepSetTableNum(s->mem, ARKODE_SDIRK_5_3_4, ARKODE_ERK_NONE);
  else
    flag = ARKStepSetTableNum(s->mem, ARKODE_DIRK_NONE,
                              o->integrator == JN_INT_ARKODE_ERK8 ? ARKODE_FEHLBERG_13_7_8
                                                                  : ARKODE_DORMAND_PRINCE_7_4_5);
  /* root location and the output grid both read the interpolant: take its highest degree */
  if (flag == ARK_SUCCESS) flag = ARKStepSetInterpolantDegree(s->mem, ARK_INTERP_MAX_DEGREE);
  if (flag == ARK_SUCCESS) flag = ARKStepSetUserData(s->mem, s);
  if (flag == ARK_SUCCESS) flag = ARKStepSetErrHandlerFn(s->mem, keep_message, s);
  if (flag == ARK_SUCCESS) flag = ARKStepSStolerances(s->mem, o->rtol, o->atol);
  if (flag == ARK_SUCCESS) flag = ARKStepSetMaxNumSteps(s->mem, o->max_steps);
  if (flag == ARK_SUCCESS) flag = ARKStepSetStopTime(s->mem, o->t_end);
  if (flag == ARK_SUCCESS && o->h_max > 0) flag = ARKStepSetMaxStep(s->mem, o->h_max);
  if (flag == ARK_SUCCESS && d->n_guards > 0) flag = ARKStepRootInit(s->mem, d->n_guards, guard_fn);
  if (flag != ARK_SUCCESS) {
    char nm[64];
    return jn_fail(s->ctx, JN_ERR_SOLVER, "ARKODE set-up failed: %s",
                   flag_name(FAM_ARKODE, flag, nm, sizeof nm));
  }
  return implicit ? attach_linear_solver(s, 0) : JN_OK;
}

int jn_integ_start(jn_sim *s) {
  if (s->opts.integrator == JN_INT_AUTO) s->fam = FAM_ERK; /* every run starts explicit */
  s->stiff_pending = 0;
  s->stats.integrator = s->opts.integrator == JN_INT_AUTO ? JN_INT_DOP853 : s->opts.integrator;
  s->stats.t_stiff = NAN;
  return JN_OK;
}

/* auto: the run is stiff from t on; BDF + KLU takes it over in the current branch. */
static int hand_over(jn_sim *s, double t) {
  int status;
  jn_integ_harvest(s);
  s->fam = FAM_CVODE;
  if (!s->mem) {
    s->mem = CVodeCreate(CV_BDF, s->sunctx);
    if (!s->mem) return jn_fail(s->ctx, JN_ERR_NOMEM, "could not create the integrator");
    if ((status = init_cvode(s, t)) != JN_OK) return status;
  }
  if ((status = jn_integ_reinit(s, t)) != JN_OK) return status;
  s->stats.restarts++;
  s->stats.integrator = JN_INT_CVODE_BDF_KLU;
  s->stats.t_stiff = t;
  return JN_OK;
}

int jn_integ_init(jn_sim *s, double t0) {
  int status = JN_OK;
  if (s->fam == FAM_CVODE)
    status = init_cvode(s, t0);
  else if (s->fam == FAM_ARKODE)
    status = init_arkode(s, t0);
  if (status == JN_OK) s->initialised = 1;
  return status;
}

int jn_integ_reinit(jn_sim *s, double t) {
  const jn_system_desc *d = &s->sys->d;
  int flag = 0, status;
  if (s->fam == FAM_RK4) {
    s->rk_t = s->rk_base = t;
    s->rk_h = 0.0;
    s->rk_k = 0;
    return jn_sim_band_update(s, t);
  }
  if (s->fam == FAM_ERK) {
    /* one-step: nothing to restart but the step, kept unless the policy says reinit */
    double h0 =
        s->opts.restart != JN_RESTART_REINIT && s->stats.events > 0 ? jn_erk_h_next(s->erk) : 0.0;
    if ((status = jn_sim_band_update(s, t)) != JN_OK) return status;
    return jn_erk_restart(s->erk, t, N_VGetArrayPointer(s->y), h0, s->dirs);
  }
  int implicit = s->opts.integrator == JN_INT_ARKODE_DIRK;
  /* the stop time is set again after every restart: ARKStepReInit forgets it */
  double h_last = 0.0;
  int keep = s->opts.restart == JN_RESTART_KEEP_STEP ||
             (s->opts.restart == JN_RESTART_AUTO && s->fam == FAM_ARKODE);
  if (keep && s->stats.events > 0) {
    if (s->fam == FAM_CVODE)
      CVodeGetLastStep(s->mem, &h_last);
    else
      ARKStepGetLastStep(s->mem, &h_last);
  }
  if (s->fam == FAM_CVODE) {
    flag = CVodeReInit(s->mem, t, s->y);
    if (flag == CV_SUCCESS) flag = CVodeSetInitStep(s->mem, h_last);
    if (flag == CV_SUCCESS) flag = CVodeSetStopTime(s->mem, s->t_seg);
  } else {
    flag = ARKStepReInit(s->mem, implicit ? NULL : rhs, implicit ? rhs : NULL, t, s->y);
    if (flag == ARK_SUCCESS) flag = ARKStepSetInitStep(s->mem, h_last);
    if (flag == ARK_SUCCESS) flag = ARKStepSetStopTime(s->mem, s->t_seg);
    if (flag == ARK_SUCCESS && s->opts.h_max > 0) flag = ARKStepSetMaxStep(s->mem, s->opts.h_max);
  }
  if (flag == 0 && (status = jn_sim_band_update(s, t)) != JN_OK) return status;
  if (flag == 0 && d->n_guards > 0 && !s->naive)
    flag = s->fam == FAM_CVODE ? CVodeSetRootDirection(s->mem, s->dirs)
                               : ARKStepSetRootDirection(s->mem, s->dirs);
  if (flag != 0) {
    char nm[64];
    return jn_fail(s->ctx, JN_ERR_SOLVER, "integrator restart failed at t = %.9g: %s", t,
                   flag_name(s->fam, flag, nm, sizeof nm));
  }
  return JN_OK;
}

/* The branch changed but the integrator goes on with its history: only the root directions
 * follow the new branch. The step that crossed the guard was taken in the old branch. */
int jn_integ_continue(jn_sim *s, double t) {
  const jn_system_desc *d = &s->sys->d;
  int status = jn_sim_band_update(s, t), flag;
  if (status != JN_OK || d->n_guards == 0 || s->fam == FAM_RK4) return status;

  flag = s->fam == FAM_CVODE ? CVodeSetRootDirection(s->mem, s->dirs)
                             : ARKStepSetRootDirection(s->mem, s->dirs);
  return flag == 0 ? JN_OK : jn_fail(s->ctx, JN_ERR_SOLVER, "setting root directions failed");
}

/* One classic RK4 step in the branch of its start, and f at its end for Hermite output. */
static int rk4_step(jn_sim *s, double t_end, double *t) {
  int n = s->sys->d.n;
  const jn_bits *bits = s->bits;
  double *k1 = s->rk, *k2 = k1 + n, *k3 = k2 + n, *k4 = k3 + n, *y0 = k4 + n, *f0 = y0 + n;
  double *f1 = f0 + n, *tmp = f1 + n, *y = N_VGetArrayPointer(s->y);
  /* step ends as multiples of h from the start, not sums of h: n steps of t_end / n end at
   * t_end, without a sliver of a step after them */
  double t0 = s->rk_t + s->rk_h, t1 = s->rk_base + (double)(s->rk_k + 1) * s->opts.h_fixed;
  if (t1 > t_end || t_end - t1 < 1e-9 * s->opts.h_fixed) t1 = t_end;
  double h = t1 - t0;
  memcpy(y0, y, (size_t)n * sizeof *y);
  if (eval_flow(s, t0, y0, k1, bits, 0)) return s->cb_status;
  for (int i = 0; i < n; i++)
    tmp[i] = y0[i] + 0.5 * h * k1[i];
  if (eval_flow(s, t0 + 0.5 * h, tmp, k2, bits, 0)) return s->cb_status;
  for (int i = 0; i < n; i++)
    tmp[i] = y0[i] + 0.5 * h * k2[i];
  if (eval_flow(s, t0 + 0.5 * h, tmp, k3, bits, 0)) return s->cb_status;
  for (int i = 0; i < n; i++)
    tmp[i] = y0[i] + h * k3[i];
  if (eval_flow(s, t0 + h, tmp, k4, bits, 0)) return s->cb_status;
  for (int i = 0; i < n; i++)
    y[i] = y0[i] + h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  memcpy(f0, k1, (size_t)n * sizeof *f0);
  if (eval_flow(s, t0 + h, y, f1, bits, 0)) return s->cb_status;
  s->rk_t = t0;
  s->rk_h = h;
  s->rk_k++;
  s->rk_steps++;
  s->rk_rhs += 5;
  *t = t1;
  return t1 >= t_end ? STEP_TSTOP : STEP_OK;
}

static int erk_step(jn_sim *s, double t_end, double *t) {
  s->trial_msg[0] = '\0';
  int r = jn_erk_step(s->erk, t_end, s->opts.integrator == JN_INT_AUTO);
  if (r < 0 && s->cb_status == JN_OK && s->trial_msg[0]) /* no shorter step got past it */
    return s->cb_status = jn_fail(s->ctx, JN_ERR_CALLBACK, "%s", s->trial_msg);
  if (r < 0) return s->cb_status != JN_OK ? s->cb_status : r;
  *t = jn_erk_t(s->erk);
  memcpy(N_VGetArrayPointer(s->y), jn_erk_y(s->erk), (size_t)s->sys->d.n * sizeof(double));
  /* the hand-over waits for the next step: the output grid of this one still reads DOP853's
   * dense output */
  if (r == JN_ERK_STIFF) s->stiff_pending = 1;
  return r == JN_ERK_STIFF ? STEP_OK : r;
}

int jn_integ_step(jn_sim *s, double t_end, double *t) {
  int flag;
  if (s->fam == FAM_RK4) return rk4_step(s, t_end, t);
  if (s->fam == FAM_ERK && !s->stiff_pending) return erk_step(s, t_end, t);
  if (s->stiff_pending) {
    s->stiff_pending = 0;
    int status = hand_over(s, jn_erk_t(s->erk));
    if (status != JN_OK) return status;
  }
  if (s->fam == FAM_CVODE)
    flag = CVode(s->mem, t_end, s->y, t, CV_ONE_STEP);
  else
    flag = ARKStepEvolve(s->mem, t_end, s->y, t, ARK_ONE_STEP);
  if (flag == CV_ROOT_RETURN) return STEP_ROOT; /* ARK_ROOT_RETURN has the same value */
  if (flag == CV_TSTOP_RETURN) return STEP_TSTOP;
  if (flag >= 0) return STEP_OK;
  if (s->cb_status != JN_OK) return s->cb_status;
  double tcur = *t;
  char nm[64];
  if (s->fam == FAM_CVODE)
    CVodeGetCurrentTime(s->mem, &tcur);
  else
    ARKStepGetCurrentTime(s->mem, &tcur);
  return jn_fail(s->ctx, JN_ERR_SOLVER, "%s failed at t = %.9g: %s%s%s%s",
                 s->fam == FAM_CVODE ? "CVODE" : "ARKODE", tcur,
                 flag_name(s->fam, flag, nm, sizeof nm), s->integ_msg[0] ? " (" : "", s->integ_msg,
                 s->integ_msg[0] ? ")" : "");
}

int jn_integ_dky(jn_sim *s, double t, N_Vector out) {
  if (s->fam == FAM_CVODE)
    return CVodeGetDky(s->mem, t, 0, out) == CV_SUCCESS ? JN_OK : JN_ERR_INTERNAL;
  if (s->fam == FAM_ARKODE)
    return ARKStepGetDky(s->mem, t, 0, out) == ARK_SUCCESS ? JN_OK : JN_ERR_INTERNAL;
  if (s->fam == FAM_ERK) return jn_erk_dense(s->erk, t, N_VGetArrayPointer(out));
  /* cubic Hermite on the last RK4 step */
  int n = s->sys->d.n;
  const double *y0 = s->rk + 4 * n, *f0 = y0 + n, *f1 = f0 + n, *y1 = N_VGetArrayPointer(s->y);
  double *o = N_VGetArrayPointer(out), h = s->rk_h;
  if (h <= 0) {
    memcpy(o, y1, (size_t)n * sizeof *o);
    return JN_OK;
  }
  double th = (t - s->rk_t) / h, h00 = (1 + 2 * th) * (1 - th) * (1 - th),
         h10 = th * (1 - th) * (1 - th);
  double h01 = th * th * (3 - 2 * th), h11 = th * th * (th - 1);
  for (int i = 0; i < n; i++)
    o[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i];
  return JN_OK;
}

int jn_integ_deriv(jn_sim *s, double t, N_Vector out) {
  if (s->fam == FAM_CVODE)
    return CVodeGetDky(s->mem, t, 1, out) == CV_SUCCESS ? JN_OK : JN_ERR_INTERNAL;
  if (s->fam == FAM_ARKODE)
    return ARKStepGetDky(s->mem, t, 1, out) == ARK_SUCCESS ? JN_OK : JN_ERR_INTERNAL;
  return JN_ERR_INTERNAL;
}

int jn_integ_fail_steps(jn_sim *s, double t) {
  /* each integrator in its own words: SUNDIALS' flag names, none for the native ones */
  const char *who = s->fam == FAM_CVODE    ? "CVODE"
                    : s->fam == FAM_ARKODE ? "ARKODE"
                    : s->fam == FAM_ERK    ? "DOP853"
                                           : "rk4-fixed";
  const char *flag = s->fam == FAM_CVODE    ? "CV_TOO_MUCH_WORK"
                     : s->fam == FAM_ARKODE ? "ARK_TOO_MUCH_WORK"
                                            : "too much work";
  return jn_fail(s->ctx, JN_ERR_SOLVER,
                 "%s failed at t = %.9g: %s (more than %ld steps since the last switch; raise "
                 "--max-steps or %s)",
                 who, t, flag, s->opts.max_steps,
                 s->fam == FAM_RK4 ? "take a longer --h-fixed" : "loosen the tolerances");
}

double jn_integ_dense_end(jn_sim *s) {
  double t = 0.0;
  if (s->fam == FAM_ERK) return jn_erk_dense_end(s->erk);
  if (s->fam == FAM_RK4) return s->rk_t + s->rk_h;
  if (s->fam == FAM_CVODE)
    CVodeGetCurrentTime(s->mem, &t);
  else
    ARKStepGetCurrentTime(s->mem, &t);
  return t;
}

double jn_integ_last_step(jn_sim *s) {
  double h = 0.0;
  if (s->fam == FAM_ERK) return jn_erk_h_next(s->erk);
  if (s->fam == FAM_RK4) return s->rk_h;
  if (s->fam == FAM_CVODE)
    CVodeGetLastStep(s->mem, &h);
  else
    ARKStepGetLastStep(s->mem, &h);
  return h;
}

int jn_integ_root_info(jn_sim *s, int *roots) {
  if (s->fam == FAM_ERK) {
    memcpy(roots, jn_erk_roots(s->erk), (size_t)s->sys->d.n_guards * sizeof *roots);
    return JN_OK;
  }
  int flag =
      s->fam == FAM_CVODE ? CVodeGetRootInfo(s->mem, roots) : ARKStepGetRootInfo(s->mem, roots);
  return flag == 0 ? JN_OK : JN_ERR_INTERNAL;
}

void jn_integ_harvest(jn_sim *s) {
  long v, w;
  jn_sim_stats *st = &s->stats;
  if (s->fam == FAM_ERK) {
    jn_erk_stats e = {0};
    jn_erk_harvest(s->erk, &e);
    st->steps += e.steps;
    st->rhs_evals += e.rhs;
    st->root_evals += e.guard_evals;
    st->err_test_fails += e.rejected;
    return;
  }
  if (s->fam == FAM_RK4) {
    st->steps += s->rk_steps;
    st->rhs_evals += s->rk_rhs;
    s->rk_steps = s->rk_rhs = 0;
    return;
  }
  if (!s->mem || !s->initialised) return;
  int roots = s->sys->d.n_guards > 0 && !s->naive; /* asking without root-finding is an error */
  if (s->fam == FAM_CVODE) {
    if (CVodeGetNumSteps(s->mem, &v) == CV_SUCCESS) st->steps += v;
    if (CVodeGetNumRhsEvals(s->mem, &v) == CV_SUCCESS) st->rhs_evals += v;
    if (CVodeGetNumErrTestFails(s->mem, &v) == CV_SUCCESS) st->err_test_fails += v;
    if (CVodeGetNumNonlinSolvConvFails(s->mem, &v) == CV_SUCCESS) st->nonlin_conv_fails += v;
    if (roots && CVodeGetNumGEvals(s->mem, &v) == CV_SUCCESS) st->root_evals += v;
    if (s->LS) {
      if (CVodeGetNumJacEvals(s->mem, &v) == CV_SUCCESS) st->jac_evals += v;
      if (CVodeGetNumLinSolvSetups(s->mem, &v) == CV_SUCCESS) st->lin_setups += v;
      if (CVodeGetNumLinRhsEvals(s->mem, &v) == CV_SUCCESS) st->rhs_evals += v;
    }
    return;
  }
  if (ARKStepGetNumSteps(s->mem, &v) == ARK_SUCCESS) st->steps += v;
  if (ARKStepGetNumRhsEvals(s->mem, &v, &w) == ARK_SUCCESS) st->rhs_evals += v + w;
  if (ARKStepGetNumErrTestFails(s->mem, &v) == ARK_SUCCESS) st->err_test_fails += v;
  if (roots && ARKStepGetNumGEvals(s->mem, &v) == ARK_SUCCESS) st->root_evals += v;
  if (s->LS) {
    if (ARKStepGetNumNonlinSolvConvFails(s->mem, &v) == ARK_SUCCESS) st->nonlin_conv_fails += v;
    if (ARKStepGetNumJacEvals(s->mem, &v) == ARK_SUCCESS) st->jac_evals += v;
    if (ARKStepGetNumLinSolvSetups(s->mem, &v) == ARK_SUCCESS) st->lin_setups += v;
  }
}

void jn_integ_free(jn_sim *s) {
  if (s->mem) {
    if (s->fam == FAM_CVODE || s->opts.integrator == JN_INT_AUTO)
      CVodeFree(&s->mem);
    else
      ARKStepFree(&s->mem);
  }
  if (s->LS) SUNLinSolFree(s->LS);
  if (s->NLS) SUNNonlinSolFree(s->NLS);
  if (s->J) SUNMatDestroy(s->J);
  jn_dealloc(s->ctx, s->rk);
  jn_erk_free(s->erk);
}
