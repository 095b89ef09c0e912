/* The hand-written peer: the full car with piecewise-linear dampers (paper eq. 2.1-2.3, the
 * parameter table of the design notes) as one C right-hand side, integrated by a plain loop
 * over CVODE with its root-finding, no jounce code at all: one-step mode, the 1000-interval
 * output grid from CVodeGetDky, CVodeReInit at every switch with the root directions of the
 * new branch. It is what a user would write by hand, and the yardstick for jounce's overhead:
 * the same method, tolerances and restarts give the same steps, so the time ratio is the cost
 * of jounce's layers. Prints CSV rows in jn_bench's format (the error columns are filled in by
 * `jn_bench score` from the grid and event files it writes).
 *
 *   plain_cvode [--method bdf|adams] [--lsolver klu|dense|dense-fd] [--rtol a,b,..]
 *               [--repeats R] [--start heave|roll] --out DIR */
#include <cvode/cvode.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <sys/resource.h>
#include <time.h>

#include "fullcar.h"

static int rhs(double t, N_Vector Y, N_Vector Ydot, void *ud) {
  (void)t;
  car *c = ud;
  const double *y = N_VGetArrayPointer(Y);
  double *yd = N_VGetArrayPointer(Ydot);
  memcpy(yd, y + NQ, NQ * sizeof *yd);
  accelerations(y, c->branch, yd + NQ);
  c->nrhs++;
  return 0;
}

static int guards(double t, N_Vector Y, double *g, void *ud) {
  (void)t, (void)ud;
  const double *y = N_VGetArrayPointer(Y);
  for (int i = 0; i < 4; i++) {
    double U;
    deflections(y, i, &U, &g[i]);
  }
  return 0;
}

/* The dense Jacobian: d(x')/dv = I, d(v')/dx = -Minv B^T K B, d(v')/dv = -Minv B^T C B, with
 * B the 4 x 7 map of the suspension deflections plus the tyres on the wheel diagonal. */
static void jacobian_dense(const double *y, int branch, double J[NS][NS]) {
  static const double inv_m[NQ] = {1 / 2369.0, 1 / 4108.0, 1 / 938.0, 1 / 77.0,
                                   1 / 77.0,   1 / 108.5,  1 / 108.5};
  memset(J, 0, sizeof(double) * NS * NS);
  for (int i = 0; i < NQ; i++)
    J[i][NQ + i] = 1.0;
  for (int i = 0; i < 4; i++) {
    double U, V, row[NQ] = {H[i][0], H[i][1], H[i][2], 0, 0, 0, 0};
    row[3 + i] = -1.0;
    deflections(y, i, &U, &V);
    double k = spring_rate(i, U), c = damping(i, branch);
    for (int a = 0; a < NQ; a++)
      for (int b = 0; b < NQ; b++) {
        J[NQ + a][b] -= inv_m[a] * row[a] * row[b] * k;
        J[NQ + a][NQ + b] -= inv_m[a] * row[a] * row[b] * c;
      }
  }
  for (int i = 0; i < 4; i++)
    J[NQ + 3 + i][3 + i] -= C_TYRE * inv_m[3 + i];
}

/* The CSC pattern: every entry the dense Jacobian can make non-zero, and the diagonal. */
static int pattern_colptr[NS + 1], pattern_rowind[NS * NS], pattern_nnz;

static void make_pattern(void) {
  double y[NS];
  for (int i = 0; i < NS; i++)
    y[i] = 0.01 * (i + 1);
  double J[NS][NS];
  jacobian_dense(y, 0, J);
  pattern_nnz = 0;
  for (int col = 0; col < NS; col++) {
    pattern_colptr[col] = pattern_nnz;
    for (int r = 0; r < NS; r++)
      if (J[r][col] != 0 || r == col) pattern_rowind[pattern_nnz++] = r;
  }
  pattern_colptr[NS] = pattern_nnz;
}

/* The Jacobian into CVODE's matrix from the one dense form: dense, or in the CSC pattern. */
static int jac(double t, N_Vector Y, N_Vector fy, SUNMatrix Jm, void *ud, N_Vector t1, N_Vector t2,
               N_Vector t3) {
  (void)t, (void)fy, (void)t1, (void)t2, (void)t3;
  car *c = ud;
  double J[NS][NS];
  jacobian_dense(N_VGetArrayPointer(Y), c->branch, J);
  if (SUNMatGetID(Jm) == SUNMATRIX_DENSE) {
    for (int col = 0; col < NS; col++) {
      double *dst = SM_COLUMN_D(Jm, col);
      for (int r = 0; r < NS; r++)
        dst[r] = J[r][col];
    }
    return 0;
  }
  sunindextype *cp = SM_INDEXPTRS_S(Jm), *ri = SM_INDEXVALS_S(Jm);
  double *v = SM_DATA_S(Jm);
  for (int col = 0; col <= NS; col++)
    cp[col] = pattern_colptr[col];
  for (int k = 0; k < pattern_nnz; k++)
    ri[k] = pattern_rowind[k];
  for (int col = 0; col < NS; col++)
    for (int k = pattern_colptr[col]; k < pattern_colptr[col + 1]; k++)
      v[k] = J[pattern_rowind[k]][col];
  return 0;
}

typedef struct {
  int adams, lsolver; /* lsolver 0 klu, 1 dense, 2 dense with CVODE's difference quotients */
  double rtol;
} config;

/* CVodeReInit clears the counters: they are collected before every restart. */
static void collect(void *mem, int lsolve, record *r) {
  long v;
  if (CVodeGetNumSteps(mem, &v) == 0) r->steps += v;
  if (CVodeGetNumRhsEvals(mem, &v) == 0) r->rhs += v;
  if (CVodeGetNumGEvals(mem, &v) == 0) r->roots += v;
  if (!lsolve) return;
  if (CVodeGetNumJacEvals(mem, &v) == 0) r->jac += v;
  if (CVodeGetNumLinSolvSetups(mem, &v) == 0) r->setups += v;
  if (CVodeGetNumLinRhsEvals(mem, &v) == 0) r->rhs += v;
}

/* One run from y0 to T_END; the integrator is made once and re-initialised at every run. */
__attribute__((noinline)) static int run(void *mem, int lsolve, N_Vector y, const double *y0,
                                         car *c, record *r) {
  double *yy = N_VGetArrayPointer(y), t = 0.0;
  int dir[4], roots[4], status = 0;
  long k = 1;
  memcpy(yy, y0, NS * sizeof *yy);
  c->branch = start_branch(y0);
  r->n_ev = 0;
  r->steps = r->rhs = r->jac = r->setups = r->roots = r->restarts = 0;
  memcpy(r->grid[0], y0, NS * sizeof *yy);
  N_Vector out = N_VClone(y);
  CVodeReInit(mem, 0.0, y);
  CVodeSetStopTime(mem, T_END);
  root_directions(c->branch, dir);
  CVodeSetRootDirection(mem, dir);
  while (t < T_END) {
    int flag = CVode(mem, T_END, y, &t, CV_ONE_STEP);
    if (flag < 0) {
      status = flag;
      break;
    }
    for (; k <= GRID; k++) {
      double tk = k == GRID ? T_END : (double)k * (T_END / GRID);
      if (tk > t) break;
      CVodeGetDky(mem, tk, 0, out);
      memcpy(r->grid[k], N_VGetArrayPointer(out), NS * sizeof *yy);
    }
    if (flag == CV_ROOT_RETURN) {
      CVodeGetRootInfo(mem, roots);
      for (int i = 0; i < 4; i++) {
        if (!roots[i]) continue;
        c->branch ^= 1 << i;
        if (r->n_ev < 4096) {
          r->ev_t[r->n_ev] = t;
          r->ev_g[r->n_ev] = i;
          r->ev_d[r->n_ev++] = roots[i];
        }
      }
      collect(mem, lsolve, r);
      CVodeReInit(mem, t, y);
      CVodeSetStopTime(mem, T_END);
      root_directions(c->branch, dir);
      CVodeSetRootDirection(mem, dir);
      r->restarts++;
    }
    if (flag == CV_TSTOP_RETURN) break;
  }
  collect(mem, lsolve, r);
  N_VDestroy(out);
  return status;
}

struct cvode_run {
  void *mem;
  int lsolve;
  N_Vector y;
  const double *y0;
  car *c;
  record *rec;
};

static int cvode_run_once(void *p) {
  struct cvode_run *a = p;
  return run(a->mem, a->lsolve, a->y, a->y0, a->c, a->rec);
}

int main(int argc, char **argv) {
  config cfg = {0, 0, 0};
  peer_args pa;
  peer_args_init(&pa);
  for (int i = 1; i < argc; i++) {
    const char *o = argv[i], *v = i + 1 < argc ? argv[i + 1] : "";
    if (peer_arg(argc, argv, &i, &pa)) continue;
    if (!strcmp(o, "--method")) {
      cfg.adams = !strcmp(v, "adams");
      i++;
    } else if (!strcmp(o, "--lsolver")) {
      cfg.lsolver = !strcmp(v, "dense") ? 1 : !strcmp(v, "dense-fd") ? 2 : 0;
      i++;
    } else {
      fprintf(stderr, "usage: plain_cvode [--method bdf|adams] [--lsolver klu|dense|dense-fd] "
                      "[--rtol a,b,..] [--repeats R] [--start heave|roll] --out DIR\n");
      return 2;
    }
  }
  peer_args_done(&pa);
  const char *lsname[3] = {"klu", "dense", "dense-fd"};
  char name[64];
  if (cfg.adams)
    snprintf(name, sizeof name, "plain-cvode-adams");
  else
    snprintf(name, sizeof name, "plain-cvode-bdf-%s", lsname[cfg.lsolver]);
  make_pattern();
  const double *y0 = pa.y0;
  record *rec = calloc(1, sizeof *rec);
  if (!rec) return 1;
  for (int ti = 0; ti < pa.n_rtols; ti++) {
    cfg.rtol = pa.rtols[ti];
    SUNContext sunctx;
    SUNContext_Create(NULL, &sunctx);
    N_Vector y = N_VNew_Serial(NS, sunctx);
    memcpy(N_VGetArrayPointer(y), y0, sizeof pa.y0);
    car c = {0, 0};
    void *mem = CVodeCreate(cfg.adams ? CV_ADAMS : CV_BDF, sunctx);
    SUNMatrix J = NULL;
    SUNLinearSolver LS = NULL;
    SUNNonlinearSolver NLS = NULL;
    CVodeInit(mem, rhs, 0.0, y);
    CVodeSetUserData(mem, &c);
    CVodeSStolerances(mem, cfg.rtol, 1e-3 * cfg.rtol);
    CVodeSetMaxNumSteps(mem, 100000000L);
    CVodeRootInit(mem, 4, guards);
    if (cfg.adams) {
      NLS = SUNNonlinSol_FixedPoint(y, 0, sunctx);
      CVodeSetNonlinearSolver(mem, NLS);
    } else if (cfg.lsolver == 0) {
      J = SUNSparseMatrix(NS, NS, pattern_nnz, CSC_MAT, sunctx);
      LS = SUNLinSol_KLU(y, J, sunctx);
      CVodeSetLinearSolver(mem, LS, J);
      CVodeSetJacFn(mem, jac);
    } else {
      J = SUNDenseMatrix(NS, NS, sunctx);
      LS = SUNLinSol_Dense(y, J, sunctx);
      CVodeSetLinearSolver(mem, LS, J);
      if (cfg.lsolver == 1) CVodeSetJacFn(mem, jac);
    }
    struct cvode_run arg = {mem, !cfg.adams, y, y0, &c, rec};
    double walls[64], cpus[64];
    int nrep = 0, status = time_runs(cvode_run_once, &arg, pa.repeats, 0.2, walls, cpus, &nrep);
    peer_row(pa.roll ? "fc-pwl-roll" : "fc-pwl-heave", name, cfg.rtol, status, walls, cpus, nrep,
             rec, pa.out_dir);
    CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (NLS) SUNNonlinSolFree(NLS);
    if (J) SUNMatDestroy(J);
    N_VDestroy(y);
    SUNContext_Free(&sunctx);
  }
  free(rec);
  return 0;
}
