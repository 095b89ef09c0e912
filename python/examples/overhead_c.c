/* The C side of python/examples/overhead.py: the case (full-car-pwl, z = 0.1, 5 s,
 * dt_out 1e-3) run `repeat` times through jn_sim_run in one process, against the same shared
 * library the binding uses; prints the median wall and CPU time of jn_sim_run alone (no
 * observer) and of jn_sim_run keeping the trajectory in a jn_traj (what a C user who wants
 * the rows does), as one JSON object. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "jounce/jounce.h"

static double now(clockid_t c) {
  struct timespec ts;
  clock_gettime(c, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, cmp);
  return v[n / 2];
}

int main(int argc, char **argv) {
  int repeat = argc > 1 ? atoi(argv[1]) : 21, status = 1;
  if (repeat < 1 || repeat > 10000) repeat = 21;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  jn_traj *tr = NULL;
  double *t[4] = {calloc((size_t)repeat, sizeof(double)), calloc((size_t)repeat, sizeof(double)),
                  calloc((size_t)repeat, sizeof(double)), calloc((size_t)repeat, sizeof(double))};
  double y0[14] = {0.1}, y[14];
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 5.0;
  if (!ctx || !t[0] || !t[1] || !t[2] || !t[3] ||
      jn_model_load(ctx, "full-car-pwl", NULL, 0, 0, &model) ||
      jn_mech_system(ctx, jn_model_mech(model), 0, &sys) || jn_sim_create(ctx, sys, &o, &sim) ||
      jn_traj_create(ctx, 14, &tr))
    goto cleanup;
  for (int pass = 0; pass < 2; pass++)
    for (int i = 0; i < repeat; i++) {
      if (pass) {
        jn_traj_clear(tr);
        jn_traj_attach(tr, sim);
      } else {
        jn_sim_set_output(sim, NULL, NULL);
        jn_sim_set_event_handler(sim, NULL, NULL);
      }
      double w0 = now(CLOCK_MONOTONIC), c0 = now(CLOCK_PROCESS_CPUTIME_ID);
      if (jn_sim_run(sim, y0, y, NULL) != JN_OK) goto cleanup;
      t[2 * pass][i] = now(CLOCK_MONOTONIC) - w0;
      t[2 * pass + 1][i] = now(CLOCK_PROCESS_CPUTIME_ID) - c0;
    }
  printf(
      "{\"wall\": %.9g, \"cpu\": %.9g, \"traj_wall\": %.9g, \"traj_cpu\": %.9g, \"rows\": %ld}\n",
      median(t[0], repeat), median(t[1], repeat), median(t[2], repeat), median(t[3], repeat),
      jn_traj_len(tr));
  status = 0;

cleanup:
  if (status) fprintf(stderr, "overhead_c: %s\n", ctx ? jn_ctx_errmsg(ctx) : "out of memory");
  for (int k = 0; k < 4; k++)
    free(t[k]);
  jn_traj_free(tr);
  jn_sim_free(sim);
  jn_system_free(sys);
  jn_model_free(model);
  jn_ctx_free(ctx);
  return status;
}
