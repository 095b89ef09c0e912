/* The full car with piecewise-linear dampers written by hand (paper eq. 2.1-2.3, the parameter
 * table of docs/models.md), shared by the hand-written peers (plain_cvode.c, plain_dop853.c):
 * the right-hand side, the guards (the relative velocities V_i), the start rule, the record of
 * one run and the grid and event files `jn_bench score` reads. No jounce code. */
#ifndef JOUNCE_BENCH_PEERS_FULLCAR_H
#define JOUNCE_BENCH_PEERS_FULLCAR_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#define NQ 7 /* z, alpha, beta, x1..x4 */
#define NS 14
#define GRID 1000
#define T_END 5.0

/* Table 1 and the design notes' assumed springs and dampers. */
static const double M_BODY = 2369, I_PITCH = 4108, I_ROLL = 938, M_FRONT = 77, M_REAR = 108.5;
static const double C_TYRE = 258000, L1 = 1.459, L2 = 1.486, D1 = 0.868, D2 = 0.837;
static const double K_FRONT[4] = {55000, 1.0e6, 0, 1.0e10}; /* U, U^3, U^5, U^7 */
static const double K_REAR[4] = {60000, 1.2e6, 0, 1.2e10};
static const double C_FRONT[2] = {700, 2100}; /* compression, rebound */
static const double C_REAR[2] = {900, 2700};

/* corner i moves with H_i q, eq. (2.1): 1 front left, 2 front right, 3 rear left, 4 rear right */
static const double H[4][3] = {{1, -L1, D1}, {1, -L1, -D1}, {1, L2, D2}, {1, L2, -D2}};

typedef struct {
  int branch; /* bit i set: damper i in rebound (V_i >= 0) */
  long nrhs;
} car;

static inline double spring(int i, double U) {
  const double *k = i < 2 ? K_FRONT : K_REAR;
  double U2 = U * U;
  return U * (k[0] + U2 * (k[1] + U2 * (k[2] + U2 * k[3])));
}

static inline double spring_rate(int i, double U) {
  const double *k = i < 2 ? K_FRONT : K_REAR;
  double U2 = U * U;
  return k[0] + U2 * (3 * k[1] + U2 * (5 * k[2] + U2 * 7 * k[3]));
}

static inline double damping(int i, int branch) {
  return (i < 2 ? C_FRONT : C_REAR)[(branch >> i) & 1];
}

static inline void deflections(const double *y, int i, double *U, double *V) {
  *U = H[i][0] * y[0] + H[i][1] * y[1] + H[i][2] * y[2] - y[3 + i];
  *V = H[i][0] * y[NQ] + H[i][1] * y[NQ + 1] + H[i][2] * y[NQ + 2] - y[NQ + 3 + i];
}

static inline void accelerations(const double *y, int branch, double *a) {
  double F[4];
  for (int i = 0; i < 4; i++) {
    double U, V;
    deflections(y, i, &U, &V);
    F[i] = spring(i, U) + damping(i, branch) * V;
  }
  a[0] = -(F[0] + F[1] + F[2] + F[3]) / M_BODY;
  a[1] = -(H[0][1] * F[0] + H[1][1] * F[1] + H[2][1] * F[2] + H[3][1] * F[3]) / I_PITCH;
  a[2] = -(H[0][2] * F[0] + H[1][2] * F[1] + H[2][2] * F[2] + H[3][2] * F[3]) / I_ROLL;
  for (int i = 0; i < 4; i++)
    a[3 + i] = (F[i] - C_TYRE * y[3 + i]) / (i < 2 ? M_FRONT : M_REAR);
}

/* From rest every V_i is 0: the damper starts in the branch of sign(V_i') (rebound at 0). */
static inline int start_branch(const double *y) {
  double a[NQ];
  int b = 0;
  accelerations(y, 0, a);
  for (int i = 0; i < 4; i++) {
    double r = H[i][0] * a[0] + H[i][1] * a[1] + H[i][2] * a[2] - a[3 + i];
    double U, V;
    deflections(y, i, &U, &V);
    if (V > 0 || (V == 0 && r >= 0)) b |= 1 << i;
  }
  return b;
}

static inline void root_directions(int branch, int *dir) {
  for (int i = 0; i < 4; i++)
    dir[i] = ((branch >> i) & 1) ? -1 : 1;
}

static inline double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static inline double cpu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct {
  double grid[GRID + 1][NS];
  double ev_t[4096];
  int ev_g[4096], ev_d[4096];
  int n_ev;
  long steps, rhs, jac, setups, roots, restarts;
} record;

static inline int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static const char *const state_names[NS] = {"z",      "alpha",  "beta",   "x1",        "x2",
                                            "x3",     "x4",     "z_dot",  "alpha_dot", "beta_dot",
                                            "x1_dot", "x2_dot", "x3_dot", "x4_dot"};

static inline int write_files(const char *dir, const char *cname, const char *name, double rtol,
                              const record *r) {
  char path[600];
  snprintf(path, sizeof path, "%s/%s.%s.%.0e.grid.csv", dir, cname, name, rtol);
  FILE *f = fopen(path, "w");
  if (!f) return -1;
  fprintf(f, "t");
  for (int i = 0; i < NS; i++)
    fprintf(f, ",%s", state_names[i]);
  fprintf(f, "\n");
  for (int k = 0; k <= GRID; k++) {
    fprintf(f, "%.17g", k == GRID ? T_END : k * (T_END / GRID));
    for (int i = 0; i < NS; i++)
      fprintf(f, ",%.17g", r->grid[k][i]);
    fprintf(f, "\n");
  }
  fclose(f);
  snprintf(path, sizeof path, "%s/%s.%s.%.0e.events.csv", dir, cname, name, rtol);
  if (!(f = fopen(path, "w"))) return -1;
  fprintf(f, "t,guard,dir,name\n");
  for (int i = 0; i < r->n_ev; i++)
    fprintf(f, "%.17g,%d,%d,suspension%d\n", r->ev_t[i], r->ev_g[i], r->ev_d[i], r->ev_g[i] + 1);
  fclose(f);
  return 0;
}

/* "1e-4,1e-6,...": up to max tolerances into out; returns how many. */
static inline int parse_rtols(char *list, double *out, int max) {
  int n = 0;
  for (char *s = list, *end; *s && n < max; s = *end ? end + 1 : end) {
    out[n++] = strtod(s, &end);
    if (end == s) break;
  }
  return n;
}

/* A warm-up run, then at least `repeats` timed runs (and until they add up to min_time s, at
 * most 25): wall and thread CPU seconds of each. Returns the status of the last run. */
static inline int time_runs(int (*run_once)(void *), void *arg, int repeats, double min_time,
                            double *walls, double *cpus, int *nrep) {
  double total = 0;
  int status = run_once(arg);
  *nrep = 0;
  while (status == 0 && *nrep < 64 && (*nrep < repeats || (total < min_time && *nrep < 25))) {
    double t0 = now(), c0 = cpu_now();
    status = run_once(arg);
    walls[*nrep] = now() - t0;
    cpus[*nrep] = cpu_now() - c0;
    total += walls[(*nrep)++];
  }
  return status;
}

/* The run's row in jn_bench's columns (the error columns are left for `jn_bench score`, which
 * reads the grid and event files written here): medians of the timed repeats. */
static inline void peer_row(const char *cname, const char *name, double rtol, int status,
                            double *walls, double *cpus, int nrep, const record *rec,
                            const char *out_dir) {
  qsort(walls, (size_t)nrep, sizeof walls[0], cmp_double);
  qsort(cpus, (size_t)nrep, sizeof cpus[0], cmp_double);
  double cmed = nrep == 0  ? NAN
                : nrep % 2 ? cpus[nrep / 2]
                           : 0.5 * (cpus[nrep / 2 - 1] + cpus[nrep / 2]);
  double med = nrep == 0  ? NAN
               : nrep % 2 ? walls[nrep / 2]
                          : 0.5 * (walls[nrep / 2 - 1] + walls[nrep / 2]);
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  write_files(out_dir, cname, name, rtol, rec);
  /* jn_bench's columns; the error columns are left for `jn_bench score` */
  printf("%s,%s,reinit,%.3g,%.3g,0,%s,%d,%.6g,%.6g,%.6g,%ld,%ld,%ld,%ld,%ld,,,%ld,%d,,,,,,,"
         "%ld,%d,4,%g,%.6g\n",
         cname, name, rtol, 1e-3 * rtol, status == 0 ? "ok" : "fail", nrep, med,
         nrep ? walls[0] : NAN, nrep ? walls[nrep - 1] : NAN, rec->steps, rec->rhs, rec->jac,
         rec->setups, rec->roots, rec->restarts, rec->n_ev, ru.ru_maxrss, NS, T_END, cmed);
  fflush(stdout);
}

#endif
