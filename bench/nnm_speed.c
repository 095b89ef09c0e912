/* Speed of the mode analysis (issue 4, item 8), a benchmark and not a timed test: all seven
 * NNMs of the full car to order 9 (target: under 50 ms together), one NNM to order 15, and the
 * skeleton of NNM 1 by shooting with 200 continuation points (target: under 5 s). Wall-clock
 * times, the best of several repetitions for the short jobs. Run: build/bench/nnm_speed. */
#include <stdio.h>
#include <time.h>

#include "jounce/jounce.h"

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double all_nnms(jn_ctx *ctx, const jn_mech *m, int order, int *fails) {
  double t0 = now();
  for (int j = 1; j <= jn_mech_ndof(m); j++) {
    jn_nnm *nn = NULL;
    if (jn_nnm_create(ctx, m, 0, j, -1, order, &nn) != JN_OK) ++*fails;
    jn_nnm_free(nn);
  }
  return now() - t0;
}

int main(void) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  if (!ctx || jn_model_load(ctx, "full-car", NULL, 0, 0, &model) != JN_OK) {
    fprintf(stderr, "nnm_speed: %s\n", ctx ? jn_ctx_errmsg(ctx) : "out of memory");
    return 1;
  }
  const jn_mech *m = jn_model_mech(model);
  int fails = 0;
  double best9 = 1e9, best15 = 1e9;
  for (int r = 0; r < 20; r++) {
    double t = all_nnms(ctx, m, 9, &fails);
    best9 = t < best9 ? t : best9;
  }
  for (int r = 0; r < 5; r++) {
    double t0 = now();
    jn_nnm *nn = NULL;
    if (jn_nnm_create(ctx, m, 0, 1, -1, 15, &nn) != JN_OK) fails++;
    jn_nnm_free(nn);
    double t = now() - t0;
    best15 = t < best15 ? t : best15;
  }
  jn_skel_opts o;
  jn_skel_opts_default(&o);
  o.amp_max = 0.1;
  jn_skeleton *s = NULL;
  double t0 = now();
  if (jn_skeleton_create(ctx, m, JN_SKEL_SHOOTING, &o, &s) != JN_OK) fails++;
  double tsk = now() - t0;
  int npts = s ? jn_skeleton_n_points(s) : 0;
  jn_skeleton_free(s);
  printf("full car, all 7 NNMs to order 9:     %8.2f ms  (target < 50 ms: %s)\n", 1e3 * best9,
         best9 < 0.05 ? "met" : "MISSED");
  printf("full car, NNM 1 to order 15:          %8.2f ms\n", 1e3 * best15);
  printf("full car, skeleton by shooting:       %8.3f s for %d points to 0.1 m  (target < 5 s: "
         "%s)\n",
         tsk, npts, tsk < 5 ? "met" : "MISSED");
  jn_model_free(model);
  jn_ctx_free(ctx);
  return fails ? 1 : 0;
}
