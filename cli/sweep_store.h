/* The results of a sweep: rows held by case index, the journal that makes a sweep resumable,
 * and the final file written in case order. Not thread-safe: callers serialise put(). */
#ifndef JOUNCE_CLI_SWEEP_STORE_H
#define JOUNCE_CLI_SWEEP_STORE_H

#include <stdio.h>

#include "cli/sweep.h"

typedef struct {
  long n_cases, done, failed, done_now; /* done_now: finished in this run */
  char **rows;
  char *header, *journal_path;
  FILE *journal;
  int io_error, show_progress, finished; /* finished: the results file was committed */
  double t_start, last_print, last_sync;
} sweep_store;

/* Opens (or resumes from) OUT.journal; `signature` identifies the sweep's arguments. Prints
 * the error and returns an exit status on failure. */
int sweep_store_open(sweep_store *st, const sweep_args *a, const char *job_header,
                     unsigned long long signature);
int sweep_store_is_done(const sweep_store *st, long i);
/* Takes ownership of row (NULL = out of memory in the case, recorded as failed). */
void sweep_store_put(sweep_store *st, long i, char *row, int failed);
/* Writes OUT in case order; returns an exit status. The journal stays until
 * sweep_store_drop_journal, called when the whole command (the figure too) has succeeded. A
 * sweep whose OUT is not a file (stdout, a device) keeps no journal. */
int sweep_store_finish(sweep_store *st, const sweep_args *a);
void sweep_store_drop_journal(sweep_store *st);
void sweep_store_close(sweep_store *st);
void sweep_progress(sweep_store *st, int force);

/* The signature of a command line: every argument but --threads N and --quiet. */
unsigned long long sweep_signature(int argc, char **argv);

/* Runs the sweep, spread over MPI ranks when built with JOUNCE_MPI and started by mpirun with
 * more than one process, else with run_local on this process's threads. */
typedef int (*sweep_local_fn)(const sweep_args *a, const sweep_job *job, sweep_store *st);
int sweep_mpi_or_local(int argc, char **argv, sweep_args *a, const sweep_job *job,
                       const char *job_header, sweep_store *st, sweep_local_fn run_local);

#endif
