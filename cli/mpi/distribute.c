/* The module jounce-mpi.so of an MPI build (cli/sweep_mpi.h says why it is a module): a sweep
 * spread over the ranks of mpirun, loaded by cli/sweep_mpi.c only when the sweep runs under
 * mpirun. */
#include <mpi.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli/sweep_mpi.h"

/* Master and workers. Rank 0 keeps the store and the journal; one of its OpenMP threads is
 * the dispatcher, which polls (with short sleeps, so as not to burn a core) for requests and
 * results, and hands out the next unfinished case to whoever asks first: dynamic balancing,
 * as cases differ in cost by orders of magnitude. The other threads of rank 0 and every
 * thread of the other ranks compute: a worker thread asks for a case, runs it and sends the
 * finished row back. Threads talk MPI directly (MPI_THREAD_MULTIPLE); with less thread
 * support each worker rank computes on one thread. */

enum { TAG_REQUEST = 1, TAG_RESULT = 2, TAG_CASE = 1000 };

typedef struct {
  long next;
} dispatch;

static long next_case(const sweep_host *h, dispatch *dp, const sweep_store *st, long n_cases,
                      int open_ok) {
  long i = -1;
#pragma omp critical(sweep_dispatch)
  {
    while (open_ok && dp->next < n_cases && h->is_done(st, dp->next))
      dp->next++;
    if (open_ok && dp->next < n_cases) i = dp->next++;
  }
  return i;
}

static void store_row(const sweep_host *h, sweep_store *st, long i, char *row, int failed) {
#pragma omp critical(sweep_store)
  {
    h->put(st, i, row, failed);
    h->progress(st, 0);
  }
}

/* Rank 0's dispatcher: serves until every remote compute thread was told there is no more. */
static void serve(const sweep_host *h, dispatch *dp, sweep_store *st, long n_cases, int open_ok,
                  int remote_threads) {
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
      long i = next_case(h, dp, st, n_cases, open_ok);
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
        store_row(h, st, i, row, failed);
      }
      free(buf);
    }
  }
}

/* A remote compute thread: ask, run, send back, until told -1. */
static void work_remote(const sweep_host *h, const run_spec *r, int tid) {
  for (;;) {
    long i;
    MPI_Send(&tid, 1, MPI_INT, 0, TAG_REQUEST, MPI_COMM_WORLD);
    MPI_Recv(&i, 1, MPI_LONG, 0, TAG_CASE + tid, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (i < 0) return;
    int failed = 1;
    char *row = h->run_case(r->a, r->job, r->n_results, i, &failed);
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

__attribute__((visibility("default"))) int
jounce_sweep_mpi_distribute(const sweep_host *h, const run_spec *r, sweep_store *st) {
  const sweep_args *a = r->a;
  int provided, rank, size, rc = EXIT_OK;
  MPI_Init_thread(NULL, NULL, MPI_THREAD_MULTIPLE, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size == 1) {
    rc = h->run_here(r, st);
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
    rc = h->store_open(st, a, r->job_header, r->model_ini);
    int open_ok = rc == EXIT_OK;
    /* thread 0 dispatches; the others compute on rank 0 (the dispatcher mostly sleeps) */
#pragma omp parallel num_threads(threads + 1)
    {
      if (omp_get_thread_num() == 0) {
        serve(h, &dp, st, a->n_cases, open_ok, remote);
      } else {
        long i;
        while ((i = next_case(h, &dp, st, a->n_cases, open_ok)) >= 0) {
          int failed = 0;
          char *row = h->run_case(a, r->job, r->n_results, i, &failed);
          store_row(h, st, i, row, failed);
        }
      }
    }
    if (open_ok) {
      h->progress(st, 1);
      rc = st->io_error ? EXIT_OTHER : h->finish(st, a);
    }
  } else if (threads == 1) {
    work_remote(h, r, 0);
  } else {
#pragma omp parallel num_threads(threads)
    work_remote(h, r, omp_get_thread_num());
  }
  MPI_Finalize();
  return rc;
}
