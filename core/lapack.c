/* LAPACK loaded on first use (see core/lapack.h): dlopen of liblapacke.so.3 once per process,
 * the BLAS underneath held to one thread, and a refusal, with the reason, where the address
 * space left under `ulimit -v` is too small for OpenBLAS (which reserves its buffers at load
 * and retries a failed mmap for ever, so the process would hang instead of failing). The
 * loaded table is the one piece of process-wide state in the library: a shared library is
 * process-wide by nature, and it is written once, under pthread_once, and only read after. */
#include "core/lapack.h"

#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "jounce/lapack.h"

/* The address space OpenBLAS 0.3.21 (Debian 12) needs at load: measured by loading it under
 * decreasing `ulimit -v` -- on one thread it hangs with 173 MiB left and loads with 193, on
 * two it hangs with 193 and loads with 242. Taken as 200 MiB plus 50 MiB per further thread
 * (its thread count is fixed at load: OPENBLAS_NUM_THREADS, else one per core). */
static double needed_mib(void) {
  const char *env = getenv("OPENBLAS_NUM_THREADS");
  long threads = env && *env ? strtol(env, NULL, 10) : sysconf(_SC_NPROCESSORS_ONLN);
  if (threads < 1) threads = 1;
  return 200.0 + 50.0 * (double)(threads - 1);
}

typedef struct {
  int ok;
  char why[320];
#define JN_LAPACK_FIELD(ret, name, params, args, fail) ret(*name) params;
  JN_LAPACK_FUNCS(JN_LAPACK_FIELD)
#undef JN_LAPACK_FIELD
} lapack_table;

static lapack_table table;
static pthread_once_t table_once = PTHREAD_ONCE_INIT;

/* The address space left under RLIMIT_AS, in MiB; HUGE_VAL without a limit. */
static double headroom_mib(void) {
  struct rlimit rl;
  if (getrlimit(RLIMIT_AS, &rl) != 0 || rl.rlim_cur == RLIM_INFINITY) return HUGE_VAL;
  unsigned long pages = 0;
  FILE *f = fopen("/proc/self/statm", "r");
  if (f) {
    if (fscanf(f, "%lu", &pages) != 1) pages = 0;
    fclose(f);
  }
  double used = (double)pages * 4096.0;
  return ((double)rl.rlim_cur - used) / (1024.0 * 1024.0);
}

/* Whatever BLAS the system selected (OpenBLAS, BLIS, the reference one): one thread. */
static void one_thread(void *h) {
  static const char *const setters[] = {"openblas_set_num_threads", "goto_set_num_threads",
                                        "bli_thread_set_num_threads"};
  for (size_t i = 0; i < sizeof setters / sizeof *setters; i++) {
    void *sym = dlsym(h, setters[i]);
    if (!sym) continue;
    void (*set)(int);
    memcpy(&set, &sym, sizeof set); /* object to function pointer, as POSIX allows */
    set(1);
  }
}

static void load_table(void) {
  double room = headroom_mib(), need = needed_mib();
  if (room < need) {
    snprintf(table.why, sizeof table.why,
             "LAPACK not loaded: the address-space limit (ulimit -v) leaves %.0f MiB and "
             "OpenBLAS needs about %.0f MiB at load (it would retry a failed mmap for ever); "
             "raise the limit",
             room, need);
    return;
  }
  void *h = dlopen("liblapacke.so.3", RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    const char *e = dlerror();
    snprintf(table.why, sizeof table.why, "LAPACK not loaded: %s", e ? e : "liblapacke.so.3");
    return;
  }
  one_thread(h);
#define JN_LAPACK_SYM(ret, name, params, args, fail)                                               \
  {                                                                                                \
    void *sym = dlsym(h, "LAPACKE_" #name);                                                        \
    if (!sym) {                                                                                    \
      snprintf(table.why, sizeof table.why, "LAPACK not loaded: no LAPACKE_%s in %s", #name,       \
               "liblapacke.so.3");                                                                 \
      return;                                                                                      \
    }                                                                                              \
    memcpy(&table.name, &sym, sizeof table.name);                                                  \
  }
  JN_LAPACK_FUNCS(JN_LAPACK_SYM)
#undef JN_LAPACK_SYM
  table.ok = 1; /* the handle stays open for the life of the process */
}

static int loaded(void) {
  pthread_once(&table_once, load_table);
  return table.ok;
}

int jn_lapack_load(jn_ctx *ctx) {
  return loaded() ? JN_OK : jn_fail(ctx, JN_ERR_IO, "%s", table.why);
}

#define JN_LAPACK_TRAMPOLINE(ret, name, params, args, fail)                                        \
  ret jn_lapacke_##name params { return loaded() ? table.name args : (fail); }
JN_LAPACK_FUNCS(JN_LAPACK_TRAMPOLINE)
#undef JN_LAPACK_TRAMPOLINE
