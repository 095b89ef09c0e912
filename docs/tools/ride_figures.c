/* The ride figures of one run through the library's jn_ride_run (analysis/ride_run.c), for
 * docs/tools/semiactive.sh until `jounce ride` is there: model M (a file, with its [road]
 * section) to T_END from rest in static equilibrium on the road (every position r(0) of the
 * left track: the quarter car's equilibrium on a road that starts at that height), sampled
 * at 1 kHz, the body point at the origin. Prints one CSV
 * row: a_w, VDV, the crest factor, the largest working space |U| of the suspensions, the
 * largest RMS dynamic tyre load over the static load, the smallest tyre load, the fraction of
 * samples off the road and the number of switches; with a third argument, also writes the
 * body's unweighted acceleration as CSV (t, accel) to that file.
 * usage: ride_figures MODEL T_END [ACCEL.csv] */
#include <stdio.h>
#include <stdlib.h>

#include "jounce/jounce.h"

int main(int argc, char **argv) {
  if (argc != 3 && argc != 4) {
    fprintf(stderr, "usage: ride_figures MODEL T_END [ACCEL.csv]\n");
    return 2;
  }
  int rc = 1;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  jn_ride_report *rep = NULL;
  FILE *f = NULL;
  if (!ctx || jn_model_load(ctx, argv[1], NULL, 0, 0, &model) != JN_OK) goto fail;
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = atof(argv[2]), o.dt_out = 1e-3, o.rtol = 1e-9, o.atol = 1e-11;
  o.max_steps = 10000000;
  const jn_mech *m = jn_model_mech(model);
  double y0[64] = {0}, g[32], row[32];
  if (2 * jn_mech_ndof(m) > 64) goto fail;
  if (jn_mech_road(m)) {
    double r0, rd;
    jn_road_at(jn_mech_road(m), JN_TRACK_LEFT, 0.0, 0.0, &r0, &rd);
    for (int i = 0; i < jn_mech_ndof(m); i++)
      y0[i] = r0;
  }
  jn_model_gravity(model, g);
  if (jn_model_body_point(model, 0, 0, row) != JN_OK ||
      jn_ride_run(ctx, m, &o, y0, row, g, &rep) != JN_OK)
    goto fail;
  const jn_ride_comfort *c = jn_ride_report_comfort(rep);
  double travel = 0, ratio = 0, min_load = 1e300, off = 0;
  for (int i = 0; i < jn_ride_report_n_travel(rep); i++) {
    const jn_ride_travel *t = jn_ride_report_travel(rep, i, NULL);
    if (t->max_abs > travel) travel = t->max_abs;
  }
  for (int i = 0; i < jn_ride_report_n_wheels(rep); i++) {
    const jn_ride_wheel *w = jn_ride_report_wheel(rep, i, NULL, NULL);
    if (w->rms_ratio > ratio) ratio = w->rms_ratio;
    if (w->min_load < min_load) min_load = w->min_load;
    if (w->off_fraction > off) off = w->off_fraction;
  }
  if (printf("%.6g,%.6g,%.4g,%.6g,%.6g,%.6g,%.4g,%ld\n", c->aw, c->vdv, c->crest, travel, ratio,
             min_load, off, jn_ride_report_stats(rep)->events) < 0)
    goto fail;
  if (argc == 4) {
    const double *t = jn_ride_report_t(rep), *a = jn_ride_report_accel(rep, 0);
    if (!(f = fopen(argv[3], "w")) || fprintf(f, "t,accel\n") < 0) goto fail;
    for (long k = 0; k < jn_ride_report_len(rep); k++)
      if (fprintf(f, "%.6f,%.9g\n", t[k], a[k]) < 0) goto fail;
    if (fclose(f) != 0) {
      f = NULL;
      goto fail;
    }
    f = NULL;
  }
  rc = fflush(stdout) == 0 ? 0 : 1;
  goto cleanup;
fail:
  fprintf(stderr, "ride_figures: %s\n", ctx ? jn_ctx_errmsg(ctx) : "no context");
cleanup:
  if (f) fclose(f);
  jn_ride_report_free(rep);
  jn_model_free(model);
  jn_ctx_free(ctx);
  return rc;
}
