/* The command line's road: --road SPEC (repeatable) and --speed V turned into a jn_road under
 * a copy of the model's mechanical form, and the stop times of its road elements over the
 * run, so that simulate drives the model over the road. Bad input names the option. */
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

/* The context's message behind `option SPEC: `, keeping the status. */
static int refail(jn_ctx *ctx, int status, const char *option, const char *arg) {
  char msg[512];
  snprintf(msg, sizeof msg, "%s", jn_ctx_errmsg(ctx));
  return jn_fail(ctx, status, "%s %s: %s", option, arg, msg);
}

int cli_road_setup(jn_ctx *ctx, cli_road *r, const jn_model *model, double t0, double t1,
                   const jn_mech **mech) {
  int status;
  char sp[32];
  const jn_mech *model_mech = jn_model_mech(model);
  /* --road replaces the model file's [road] profiles, --speed its speed */
  int from_file = r->n_specs == 0, n = from_file ? jn_model_n_road_profiles(model) : r->n_specs;
  double speed = r->speed_given ? r->speed : jn_model_road_speed(model);
  *mech = model_mech;
  if (n == 0) {
    if (r->speed_given)
      return jn_fail(ctx, JN_ERR_INPUT, "--speed without --road: there is no road to drive on");
    return JN_OK;
  }
  if ((status = jn_road_create(ctx, &r->road)) != JN_OK) return status;
  for (int i = 0; i < n; i++) {
    const char *spec = from_file ? jn_model_road_profile(model, i) : r->specs[i];
    if ((status = jn_road_add(r->road, spec)) != JN_OK) return refail(ctx, status, "--road", spec);
  }
  snprintf(sp, sizeof sp, "%g", speed);
  if ((status = jn_road_set_motion(r->road, speed, 0.0)) != JN_OK)
    return refail(ctx, status, r->speed_given || !from_file ? "--speed" : "road.speed", sp);
  if ((status = jn_mech_clone(ctx, model_mech, &r->mech)) != JN_OK) return status;
  if (jn_mech_n_road_elements(r->mech) == 0)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "--road %s: the model has no element on the road (a network says between = "
                   "MASS road)",
                   r->specs[0]);
  jn_mech_set_road(r->mech, r->road);
  if ((status = jn_mech_stop_times(r->mech, t0, t1, &r->stops, &r->n_stops)) != JN_OK)
    return status;
  *mech = r->mech;
  return JN_OK;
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

void cli_road_free(jn_ctx *ctx, cli_road *r) {
  if (ctx) jn_dealloc(ctx, r->stops);
  jn_mech_free(r->mech);
  jn_road_free(r->road);
  r->stops = NULL, r->mech = NULL, r->road = NULL;
  r->n_stops = 0;
}
