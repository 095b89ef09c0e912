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
  int n_fields;                          /* columns of the header, which every row has */
  unsigned long long sig[3];             /* the signature: version, model, options */
  double t_start, last_print, last_sync;
} sweep_store;

/* Opens (or resumes from) OUT.journal. The journal's signature covers the program version,
 * the resolved model `model_ini` and every option that determines a row; rows of a journal
 * that is stale (another version or model) or that fail their check are computed again.
 * Prints the error and returns an exit status on failure. */
int sweep_store_open(sweep_store *st, const sweep_args *a, const char *job_header,
                     const char *model_ini);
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

#endif
