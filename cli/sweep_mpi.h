/* What the program and its MPI module share. An MPI build puts the distribution over ranks
 * (cli/mpi/distribute.c) in a module of its own, jounce-mpi.so, linked against libmpi, which
 * the program loads only when a sweep runs under mpirun: every other command, and a sweep on
 * threads, starts without OpenMPI's eight libraries (about half of `jounce version`'s CPU time
 * in an MPI build). The module calls back into the program through the table below, not by
 * symbol, as the program exports none. */
#ifndef JOUNCE_CLI_SWEEP_MPI_H
#define JOUNCE_CLI_SWEEP_MPI_H

#include "cli/sweep_store.h"

/* What every runner needs: the sweep, its job, and what the store and journal are opened with. */
typedef struct {
  const sweep_args *a;
  const sweep_job *job;
  const char *job_header, *model_ini;
  int n_results;
} run_spec;

/* The program's side: the whole sweep on one process, the store, one case. */
typedef struct {
  int (*run_here)(const run_spec *r, sweep_store *st);
  int (*store_open)(sweep_store *st, const sweep_args *a, const char *job_header,
                    const char *model_ini);
  int (*is_done)(const sweep_store *st, long i);
  void (*put)(sweep_store *st, long i, char *row, int failed);
  void (*progress)(sweep_store *st, int force);
  int (*finish)(sweep_store *st, const sweep_args *a);
  char *(*run_case)(const sweep_args *a, const sweep_job *job, int n_results, long i, int *failed);
} sweep_host;

/* The module's one entry: the sweep over the ranks of mpirun (or on this process when there
 * is one rank); returns an exit status. */
#define SWEEP_MPI_ENTRY "jounce_sweep_mpi_distribute"
typedef int (*sweep_mpi_fn)(const sweep_host *host, const run_spec *r, sweep_store *st);

#endif
