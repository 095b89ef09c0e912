/* Spreading a sweep over threads and processes. Without JOUNCE_MPI, or with one process, the
 * sweep runs on this process's OpenMP threads; under mpirun with more processes, rank 0 keeps
 * the store and hands out cases (cli/mpi/distribute.c, a module this file loads only then). */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "cli/sweep_mpi.h"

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
#else
#include <dlfcn.h>
#include <limits.h>
#include <unistd.h>

/* The module beside the program (a build tree), else where `cmake --install` puts it, relative
 * to the program's own directory (JOUNCE_MPI_MODULE: bin -> lib/jounce/jounce-mpi.so). */
static void *load_module(char *err, size_t cap) {
  char exe[PATH_MAX], path[PATH_MAX + 64];
  ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) {
    snprintf(err, cap, "/proc/self/exe: %s", strerror(errno));
    return NULL;
  }
  exe[n] = '\0';
  char *slash = strrchr(exe, '/');
  if (slash) *slash = '\0';
  static const char *const where[] = {"jounce-mpi.so", JOUNCE_MPI_MODULE};
  void *h = NULL;
  for (size_t i = 0; !h && i < sizeof where / sizeof *where; i++) {
    snprintf(path, sizeof path, "%s/%s", exe, where[i]);
    /* RTLD_GLOBAL: OpenMPI's own components, which it opens later, look libmpi's symbols up
     * in the global scope */
    h = access(path, F_OK) == 0 ? dlopen(path, RTLD_NOW | RTLD_GLOBAL) : NULL;
    if (!h && access(path, F_OK) == 0) snprintf(err, cap, "%s", dlerror());
  }
  if (!h && !err[0])
    snprintf(err, cap, "%.*s/jounce-mpi.so not found (nor %s from there)", PATH_MAX, exe, where[1]);
  return h;
}

static int distribute(const run_spec *r, sweep_store *st) {
  /* not started by mpirun: no MPI at all (a singleton MPI_Init costs time and memory) */
  if (!getenv("OMPI_COMM_WORLD_SIZE") && !getenv("PMIX_RANK") && !getenv("PMI_SIZE"))
    return run_here(r, st);
  char err[2 * PATH_MAX] = "";
  void *h = load_module(err, sizeof err);
  void *sym = h ? dlsym(h, SWEEP_MPI_ENTRY) : NULL;
  if (!sym) {
    cli_error("sweep under mpirun: the MPI module is not loaded: %s", h ? dlerror() : err);
    return EXIT_OTHER;
  }
  sweep_mpi_fn fn;
  memcpy(&fn, &sym, sizeof fn); /* object to function pointer, as POSIX allows */
  const sweep_host host = {run_here,       sweep_store_open,   sweep_store_is_done, sweep_store_put,
                           sweep_progress, sweep_store_finish, sweep_run_case};
  /* the module stays loaded: OpenMPI leaves handlers behind after MPI_Finalize */
  return fn(&host, r, st);
}
#endif
