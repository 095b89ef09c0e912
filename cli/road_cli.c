/* The command line's road: --road SPEC (repeatable) and --speed V turned into a jn_road under
 * a copy of the model's mechanical form, and the stop times of its road elements over the
 * run, so that simulate drives the model over the road. Bad input names the option. */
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

void cli_road_free(jn_ctx *ctx, cli_road *r) {
  if (ctx) jn_dealloc(ctx, r->stops);
  jn_mech_free(r->mech);
  jn_road_free(r->road);
  r->stops = NULL, r->mech = NULL, r->road = NULL;
  r->n_stops = 0;
}
