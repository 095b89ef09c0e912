/* The command line's road and forces: --road SPEC (repeatable) and --speed V turned into a
 * jn_road under a copy of the model's mechanical form, with the stop times of its road
 * elements over the run, and --force SPEC (repeatable) into harmonic forces on that copy's
 * masses, so that simulate drives the model; and --outputs, the quantities of
 * jounce/outputs.h as columns. Bad input names the option. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/road_cli.h"

int cli_road_option(cli_road *r, const char *cmd, int is_speed, const char *arg) {
  if (!is_speed) return cli_push(&r->specs, &r->n_specs, arg) ? EXIT_OTHER : EXIT_OK;
  if (jn_parse_speed(arg, &r->speed) != JN_OK || !(r->speed >= 0))
    return cli_usage_error(cmd, "--speed %s: expected a speed >= 0 in m/s, or with kmh", arg);
  r->speed_given = 1;
  return EXIT_OK;
}

int cli_force_option(cli_road *r, const char *arg) {
  return cli_push(&r->forces, &r->n_forces, arg) ? EXIT_OTHER : EXIT_OK;
}

int cli_force_parse(jn_ctx *ctx, const jn_mech *m, const char *spec, int frequency_optional,
                    int *coord, double *amplitude, double *frequency, double *phase) {
  return jn_mech_parse_force(ctx, m, "--", spec, frequency_optional, coord, amplitude, frequency,
                             phase);
}

/* The context's message behind `option SPEC: `, keeping the status. */
static int refail(jn_ctx *ctx, int status, const char *option, const char *arg) {
  char msg[512];
  snprintf(msg, sizeof msg, "%s", jn_ctx_errmsg(ctx));
  return jn_fail(ctx, status, "%s %s: %s", option, arg, msg);
}

int cli_road_setup(jn_ctx *ctx, cli_road *r, const jn_model *model, double t0, double t1,
                   const jn_mech **mech) {
  int status;
  *mech = jn_model_mech(model);
  /* --road replaces the model file's [road] profiles, --speed its speed */
  if ((status = jn_model_road(ctx, model, "--", r->specs, r->n_specs,
                              r->speed_given ? r->speed : NAN, &r->road)) != JN_OK)
    return status;
  if (!r->road && r->n_forces == 0) return JN_OK;
  if ((status = jn_mech_clone(ctx, *mech, &r->mech)) != JN_OK) return status;
  for (int i = 0; i < r->n_forces; i++) {
    int coord;
    double amp, freq, phase;
    if ((status = cli_force_parse(ctx, r->mech, r->forces[i], 0, &coord, &amp, &freq, &phase)) ||
        (status = jn_mech_add_force(r->mech, coord, amp, freq, phase)))
      return status;
  }
  *mech = r->mech;
  if (!r->road) return JN_OK;
  jn_mech_set_road(r->mech, r->road);
  return jn_mech_stop_times(r->mech, t0, t1, &r->stops, &r->n_stops);
}

void cli_road_opts(const cli_road *r, jn_sim_opts *o) {
  o->stop_times = r->stops;
  o->n_stop_times = r->n_stops;
}

int cli_outputs_setup(jn_ctx *ctx, cli_outputs *co, const jn_model *model, const jn_mech *mech) {
  int status;
  if (!co->list) return JN_OK;
  double *g = calloc((size_t)jn_mech_ndof(mech), sizeof *g);
  if (!g) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  jn_model_gravity(model, g);
  status = jn_outputs_create(ctx, mech, co->list, g, &co->o);
  free(g);
  if (status != JN_OK) return refail(ctx, status, "--outputs", co->list);
  co->n = jn_outputs_n(co->o);
  co->kind_col = -1;
  co->vals = calloc((size_t)co->n + 1, sizeof *co->vals);
  co->names = calloc((size_t)co->n + 1, sizeof *co->names);
  if (!co->vals || !co->names) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  for (int i = 0; i < co->n; i++) {
    co->names[i] = jn_outputs_name(co->o, i);
    if (jn_outputs_is_kind(co->o, i)) co->kind_col = i;
  }
  return JN_OK;
}

void cli_outputs_eval(cli_outputs *co, double t, const double *y, const jn_bits *bits, int kind) {
  if (co->o) jn_outputs_eval(co->o, t, y, bits, kind, co->vals);
}

void cli_outputs_free(cli_outputs *co) {
  jn_outputs_free(co->o);
  free(co->vals);
  free((void *)co->names);
  co->o = NULL, co->vals = NULL, co->names = NULL;
  co->n = 0;
}

void cli_road_lists_free(cli_road *r) {
  free((void *)r->specs);
  free((void *)r->forces);
  r->specs = r->forces = NULL;
  r->n_specs = r->n_forces = 0;
}

void cli_road_free(jn_ctx *ctx, cli_road *r) {
  if (ctx) jn_dealloc(ctx, r->stops);
  jn_mech_free(r->mech);
  jn_road_free(r->road);
  r->stops = NULL, r->mech = NULL, r->road = NULL;
  r->n_stops = 0;
}
