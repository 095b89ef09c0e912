/* The sweep engine's pieces shared by the command (cli/sweep.c), the jobs (cli/sweep_jobs.c)
 * and the MPI distribution (cli/sweep_mpi.c): the cases, the jobs, and the results store with
 * its journal. */
#ifndef JOUNCE_CLI_SWEEP_H
#define JOUNCE_CLI_SWEEP_H

#include <stddef.h>

#include "cli/cli.h"

/* One swept input: a model key (set.SECTION.KEY), an initial condition (ic.NAME) or a job
 * parameter (a bare name such as amp), on a grid or drawn at random. */
typedef struct {
  char *key;
  int random;     /* 0 grid, 1 normal(a, b), 2 uniform(a, b) */
  double *values; /* grid values */
  int n;          /* grid length (1 for random axes) */
  double a, b;    /* distribution parameters */
} sweep_axis;

typedef struct {
  const char *job, *model, *out, *plot, *plot_value;
  cli_model_args base; /* --set / --ic / --linearized given once for every case */
  jn_sim_opts opts;    /* tolerances, t_end, integrator */
  sweep_axis *axes;
  int n_axes;
  long samples;
  unsigned long long seed;
  int threads, quiet, timing;
  /* job parameters with defaults, overridable per case by a swept bare key */
  double amp, tol;
  int nnm, order, branch;
  long n_cases;
} sweep_args;

/* Parses a --sweep (random = 0) or --random (1) specification into ax; prints the error and
 * returns an exit status on bad input. The caller frees ax->key and ax->values. */
int sweep_parse_axis(const char *spec, int random, sweep_axis *ax);

/* The input values of case i, one per axis. */
void sweep_case_values(const sweep_args *a, long i, double *values);

/* A job: the header of its result columns, and one case. run() fills `row` with the result
 * columns (comma-separated, no newline) or returns a JN_ERR_* status with the message in
 * `err`. It must be thread-safe: it gets its own context. */
typedef struct {
  const char *name;
  const char *help;
  const char *plot_value; /* the result column --plot draws by default */
  int (*prepare)(const sweep_args *a, char *header, size_t cap, char *err, size_t errcap);
  int (*run)(const sweep_args *a, const double *values, char *row, size_t cap, char *err,
             size_t errcap);
} sweep_job;

const sweep_job *sweep_find_job(const char *name);
const char *sweep_job_names(void);

/* One case from start to finished CSV row (inputs, status, results, error): thread-safe. */
char *sweep_run_case(const sweep_args *a, const sweep_job *job, long i, int *failed);

#endif
