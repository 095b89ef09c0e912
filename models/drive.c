/* The road of one run of a model (jn_model_road): the profiles a caller gives (the command
 * line's --road list, the Python binding's road=) or else the model file's [road] section, at
 * the caller's speed or else the file's road.speed, checked against the model's road elements.
 * The command line and the binding share it so that the same arguments give the same road and
 * the same message: only the option names' prefix differs ("--road" and "road"). */
#include <math.h>
#include <stdio.h>

#include "jounce/road.h"

/* The context's message behind `LABEL ARG: `, keeping the status. */
static int refail(jn_ctx *ctx, int status, const char *opt, const char *label, const char *arg) {
  char msg[512];
  snprintf(msg, sizeof msg, "%s", jn_ctx_errmsg(ctx));
  return jn_fail(ctx, status, "%s%s %s: %s", opt, label, arg, msg);
}

int jn_model_road(jn_ctx *ctx, const jn_model *model, const char *opt, const char *const *specs,
                  int n_specs, double speed, jn_road **out) {
  int status, from_file = n_specs == 0;
  int n = from_file ? jn_model_n_road_profiles(model) : n_specs;
  jn_road *road = NULL;
  char sp[32];
  *out = NULL;
  if (!opt) opt = "";
  if (n == 0 && !isnan(speed))
    return jn_fail(ctx, JN_ERR_INPUT, "%sspeed without %sroad: there is no road to drive on", opt,
                   opt);
  if (n == 0) return JN_OK;
  if ((status = jn_road_create(ctx, &road)) != JN_OK) goto cleanup;
  for (int i = 0; i < n; i++) {
    const char *spec = from_file ? jn_model_road_profile(model, i) : specs[i];
    if ((status = jn_road_add(road, spec)) != JN_OK) {
      status = refail(ctx, status, opt, "road", spec);
      goto cleanup;
    }
  }
  int speed_given = !isnan(speed);
  if (!speed_given) speed = jn_model_road_speed(model);
  snprintf(sp, sizeof sp, "%g", speed);
  if ((status = jn_road_set_motion(road, speed, 0.0)) != JN_OK) {
    status = speed_given || !from_file ? refail(ctx, status, opt, "speed", sp)
                                       : refail(ctx, status, "", "road.speed", sp);
    goto cleanup;
  }
  if (jn_mech_n_road_elements(jn_model_mech(model)) == 0) {
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "%s%s %s: the model has no element on the road (a network says between = "
                     "MASS road)",
                     from_file ? "" : opt, from_file ? "[road]" : "road",
                     from_file ? jn_model_road_profile(model, 0) : specs[0]);
    goto cleanup;
  }
  *out = road;
  road = NULL;
cleanup:
  jn_road_free(road);
  return status;
}
