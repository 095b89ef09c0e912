/* The sweep engine's pieces shared by the commands that run sweeps (jounce sweep, cli/sweep.c,
 * and jounce settle --sweep, cli/settle.c), the jobs (cli/sweep_jobs.c), the cases and their
 * rows (cli/sweep_cases.c), the runners on threads and MPI ranks (cli/sweep_mpi.c) and the
 * results store with its journal (cli/sweep_store.c). The files call each other in one
 * direction only: command -> sweep.c -> jobs, runners -> store, cases. */
#ifndef JOUNCE_CLI_SWEEP_H
#define JOUNCE_CLI_SWEEP_H

#include <stddef.h>

#include "cli/cli.h"
#include "cli/road_cli.h"

/* One swept input: a model key (set.SECTION.KEY), an initial condition (ic.NAME) or a job
 * parameter (a bare name such as amp), on a grid or drawn at random. */
typedef struct {
  char *key;
  int random;     /* 0 grid, 1 normal(a, b), 2 uniform(a, b) */
  double *values; /* grid values */
  int n;          /* grid length (1 for random axes) */
  double a, b;    /* distribution parameters */
} sweep_axis;

/* A parsed sweep: everything that determines its rows, plus where they go. */
typedef struct {
  const char *cmd; /* the command that parsed it, for messages: "sweep" or "settle" */
  const char *job, *model, *out, *plot, *plot_value;
  const char *json;    /* --json: the summary (cases, failed, warned) as JSON; "-" stdout */
  cli_model_args base; /* --set / --ic / --linearized given once for every case */
  jn_sim_opts opts;    /* tolerances, t_end, integrator */
  sweep_axis *axes;
  int n_axes;
  long samples;
  unsigned long long seed;
  int threads, quiet, timing;
  double max_rows; /* --max-rows: the bound on each case's output grid (CLI_MAX_ROWS) */
  /* job parameters with defaults, overridable per case by a swept bare key */
  double amp, tol;
  int nnm, order;
  const char *branch; /* --branch as given (cli/branch.h: any width), resolved against each
                         case's model; NULL: the job's default */
  long n_cases;
  /* --road, --speed for every case (only the list and the speed: each case builds its own
   * road); a swept bare key `speed` replaces the speed per case */
  cli_road road;
} sweep_args;

/* The defaults of every field (no axes, t_end 0 = not given). */
void sweep_args_init(sweep_args *a);
/* Frees the axes and the base lists (the strings themselves belong to argv). */
void sweep_args_free(sweep_args *a);
/* Appends a --sweep (random = 0) or --random (1) specification; prints the error and returns
 * an exit status on bad input. */
int sweep_add_axis(sweep_args *a, const char *spec, int random);
/* Checks the parsed sweep as a whole (required options, case count, plot) and counts the
 * cases; prints the error and returns an exit status. */
int sweep_check(sweep_args *a);
/* Runs a checked sweep: the job's header, the cases on threads or MPI ranks (resuming from
 * the journal), the results file and the figure. Returns an exit status. */
int sweep_execute(sweep_args *a);

/* The input values of case i, one per axis. */
void sweep_case_values(const sweep_args *a, long i, double *values);

/* A growable text: every row and header of a sweep, whatever its length. */
typedef struct {
  char *s;
  size_t len, cap;
  int failed; /* out of memory at some append: the text is incomplete */
} sweep_text;
void sweep_text_printf(sweep_text *t, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
void sweep_text_free(sweep_text *t);

/* The number of fields of one CSV line (a field in double quotes may hold commas). */
int sweep_csv_fields(const char *line);

/* A job: the header of its result columns, and one case. prepare() builds the model of a
 * first case, appends the job's result columns to `header` and the resolved model (INI) to
 * `model_ini`; run() appends the result columns of one case to `row` or returns a JN_ERR_*
 * status with the message in `err`. Both must be thread-safe: they get their own context. */
typedef struct {
  const char *name;
  const char *help;
  const char *plot_value; /* the result column --plot draws by default */
  int (*prepare)(const sweep_args *a, sweep_text *header, sweep_text *model_ini, char *err,
                 size_t errcap);
  int (*run)(const sweep_args *a, const double *values, sweep_text *row, char *err, size_t errcap);
  /* Not NULL for a job that takes no time span (--t-end refused): why, for the message. */
  const char *no_time_span;
  /* Not NULL for a job that takes no branch (--branch refused): why. */
  const char *no_branch;
} sweep_job;

const sweep_job *sweep_find_job(const char *name);
const char *sweep_job_names(void);

/* Runs every case not yet in the journal, on this process's threads or, with JOUNCE_MPI and
 * more than one process under mpirun, over MPI ranks, and writes the results file
 * (cli/sweep_mpi.c); `job_header` is the job's result columns, `model_ini` the resolved model
 * of a first case, which the journal's signature covers. `then` (NULL: nothing), run on the
 * process that wrote the results file once it is written (the figure), must succeed too before
 * the journal is removed. Returns an exit status. */
int sweep_run_all(const sweep_args *a, const sweep_job *job, const char *job_header,
                  const char *model_ini, int (*then)(const sweep_args *, const sweep_job *));

/* The input columns of case i ("i,v1,v2,..."), as rows and the journal check write them. */
void sweep_case_inputs(const sweep_args *a, long i, sweep_text *t);
/* One case from start to finished CSV row (inputs, status, results, error), with
 * `n_results` result columns whatever happened: thread-safe. NULL when out of memory. */
char *sweep_run_case(const sweep_args *a, const sweep_job *job, int n_results, long i, int *failed);

#endif
