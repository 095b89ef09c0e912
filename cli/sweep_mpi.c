/* Spreading a sweep over threads and processes. Without JOUNCE_MPI, or with one process, the
 * sweep runs on this process's OpenMP threads; under mpirun with more processes, rank 0 keeps
 * the store and hands out cases (the distribution is described where it is implemented). */
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "cli/sweep_store.h"

/* The cases not yet done, on this process's threads, in any order: rows go to the store by
 * case index. */
static int run_local(const sweep_args *a, const sweep_job *job, int n_results, sweep_store *st) {
  int threads = a->threads;
#ifdef _OPENMP
  if (threads <= 0) threads = omp_get_num_procs();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
#endif
  for (long i = 0; i < a->n_cases; i++) {
    if (sweep_store_is_done(st, i)) continue;
    int failed = 0;
    char *row = sweep_run_case(a, job, n_results, i, &failed);
#ifdef _OPENMP
#pragma omp critical(sweep_store)
#endif
    {
      sweep_store_put(st, i, row, failed);
      sweep_progress(st, 0);
    }
  }
  (void)threads;
  return st->io_error ? EXIT_OTHER : EXIT_OK;
}

/* What every runner needs: the sweep, its job, and what the store and journal are opened with. */
typedef struct {
  const sweep_args *a;
  const sweep_job *job;
  const char *job_header, *model_ini;
  int n_results;
} run_spec;

/* The whole sweep on this process: open (or resume) the store, run, write the file. */
static int run_here(const run_spec *r, sweep_store *st) {
  const sweep_args *a = r->a;
  int rc = sweep_store_open(st, a, r->job_header, r->model_ini);
  if (rc == EXIT_OK) rc = run_local(a, r->job, r->n_results, st);
  sweep_progress(st, 1);
  if (rc == EXIT_OK) rc = sweep_store_finish(st, a);
  return rc;
}

static int distribute(const run_spec *r, sweep_store *st);

int sweep_run_all(const sweep_args *a, const sweep_job *job, const char *job_header,
                  const char *model_ini, int (*then)(const sweep_args *, const sweep_job *)) {
  sweep_store st;
  memset(&st, 0, sizeof st);
  run_spec r = {a, job, job_header, model_ini, sweep_csv_fields(job_header)};
  int rc = distribute(&r, &st);
  if (rc == EXIT_OK && st.finished && then) rc = then(a, job);
  if (rc == EXIT_OK) sweep_store_drop_journal(&st);
  sweep_store_close(&st);
  return rc;
}

#ifndef JOUNCE_HAVE_MPI
static int distribute(const run_spec *r, sweep_store *st) { return run_here(r, st); }
#endif

#ifdef JOUNCE_HAVE_MPI
/* Master and workers. Rank 0 keeps the store and the journal; one of its OpenMP threads is
 * the dispatcher, which polls (with short sleeps, so as not to burn a core) for requests and
 * results, and hands out the next unfinished case to whoever asks first: dynamic balancing,
 * as cases differ in cost by orders of magnitude. The other threads of rank 0 and every
 * thread of the other ranks compute: a worker thread asks for a case, runs it and sends the
 * finished row back. Threads talk MPI directly (MPI_THREAD_MULTIPLE); with less thread
 * support each worker rank computes on one thread. */
#include <mpi.h>
#include <time.h>

enum { TAG_REQUEST = 1, TAG_RESULT = 2, TAG_CASE = 1000 };

typedef struct {
  long next;
} dispatch;

static long next_case(dispatch *dp, const sweep_store *st, long n_cases, int open_ok) {
  long i = -1;
#pragma omp critical(sweep_dispatch)
  {
    while (open_ok && dp->next < n_cases && sweep_store_is_done(st, dp->next))
      dp->next++;
    if (open_ok && dp->next < n_cases) i = dp->next++;
  }
  return i;
}

static void store_row(sweep_store *st, long i, char *row, int failed) {
#pragma omp critical(sweep_store)
  {
    sweep_store_put(st, i, row, failed);
    sweep_progress(st, 0);
  }
}

/* Rank 0's dispatcher: serves until every remote compute thread was told there is no more. */
static void serve(dispatch *dp, sweep_store *st, long n_cases, int open_ok, int remote_threads) {
  struct timespec nap = {0, 200000};
  while (remote_threads > 0) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      nanosleep(&nap, NULL);
      continue;
    }
    if (status.MPI_TAG == TAG_REQUEST) {
      int tid;
      MPI_Recv(&tid, 1, MPI_INT, status.MPI_SOURCE, TAG_REQUEST, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      long i = next_case(dp, st, n_cases, open_ok);
      MPI_Send(&i, 1, MPI_LONG, status.MPI_SOURCE, TAG_CASE + tid, MPI_COMM_WORLD);
      if (i < 0) remote_threads--;
    } else {
      int len;
      MPI_Get_count(&status, MPI_CHAR, &len);
      char *buf = malloc((size_t)len + 1);
      MPI_Recv(buf, len, MPI_CHAR, status.MPI_SOURCE, TAG_RESULT, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      long i = -1;
      int failed = 0, skip = 0;
      if (buf) {
        buf[len] = '\0';
        sscanf(buf, "%ld\t%d\t%n", &i, &failed, &skip);
      }
      if (buf && i >= 0 && i < n_cases && skip > 0) {
        char *row = strdup(buf + skip);
        store_row(st, i, row, failed);
      }
      free(buf);
    }
  }
}

/* A remote compute thread: ask, run, send back, until told -1. */
static void work_remote(const run_spec *r, int tid) {
  for (;;) {
    long i;
    MPI_Send(&tid, 1, MPI_INT, 0, TAG_REQUEST, MPI_COMM_WORLD);
    MPI_Recv(&i, 1, MPI_LONG, 0, TAG_CASE + tid, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (i < 0) return;
    int failed = 1;
    char *row = sweep_run_case(r->a, r->job, r->n_results, i, &failed);
    size_t len = (row ? strlen(row) : 0) + 48;
    char *msg = malloc(len);
    if (!msg)
      abort(); /* cannot report the case; MPI will bring the sweep down, the journal stays */
    int n = snprintf(msg, len, "%ld\t%d\t%s", i, row ? failed : 1, row ? row : "");
    MPI_Send(msg, n, MPI_CHAR, 0, TAG_RESULT, MPI_COMM_WORLD);
    free(msg);
    free(row);
  }
}

static int distribute(const run_spec *r, sweep_store *st) {
  const sweep_args *a = r->a;
  int provided, rank, size, rc = EXIT_OK;
  /* not started by mpirun: no MPI at all (a singleton MPI_Init costs time and memory) */
  if (!getenv("OMPI_COMM_WORLD_SIZE") && !getenv("PMIX_RANK") && !getenv("PMI_SIZE"))
    return run_here(r, st);
  MPI_Init_thread(NULL, NULL, MPI_THREAD_MULTIPLE, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size == 1) {
    rc = run_here(r, st);
    MPI_Finalize();
    return rc;
  }
  /* threads per rank: the cores of this node shared among its ranks, unless --threads */
  MPI_Comm node;
  int local;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank, MPI_INFO_NULL, &node);
  MPI_Comm_size(node, &local);
  MPI_Comm_free(&node);
  int threads = a->threads > 0 ? a->threads : omp_get_num_procs() / local;
  if (threads < 1) threads = 1;
  if (provided < MPI_THREAD_MULTIPLE && rank > 0) threads = 1;
  int remote = 0, mine = rank == 0 ? 0 : threads;
  MPI_Reduce(&mine, &remote, 1, MPI_INT, MPI_SUM, 0, MPI_COMM_WORLD);
  if (rank == 0) {
    dispatch dp = {0};
    rc = sweep_store_open(st, a, r->job_header, r->model_ini);
    int open_ok = rc == EXIT_OK;
    /* thread 0 dispatches; the others compute on rank 0 (the dispatcher mostly sleeps) */
#pragma omp parallel num_threads(threads + 1)
    {
      if (omp_get_thread_num() == 0) {
        serve(&dp, st, a->n_cases, open_ok, remote);
      } else {
        long i;
        while ((i = next_case(&dp, st, a->n_cases, open_ok)) >= 0) {
          int failed = 0;
          char *row = sweep_run_case(a, r->job, r->n_results, i, &failed);
          store_row(st, i, row, failed);
        }
      }
    }
    if (open_ok) {
      sweep_progress(st, 1);
      rc = st->io_error ? EXIT_OTHER : sweep_store_finish(st, a);
    }
  } else if (threads == 1) {
    work_remote(r, 0);
  } else {
#pragma omp parallel num_threads(threads)
    work_remote(r, omp_get_thread_num());
  }
  MPI_Finalize();
  return rc;
}
#endif
