/* What a run of a model is driven by, from the text a user gives: the road (jn_model_road):
 * the profiles a caller gives (the command line's --road list, the Python binding's road=) or
 * else the model file's [road] section, at the caller's speed or else the file's road.speed,
 * checked against the model's road elements; and a harmonic force's spec (jn_mech_parse_force,
 * --force and force=). The command line and the binding share both so that the same arguments
 * give the same run and the same message: only the option names' prefix differs ("--road" and
 * "road"). */
#include <math.h>
#include <stdio.h>
#include <string.h>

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

int jn_mech_parse_force(jn_ctx *ctx, const jn_mech *m, const char *opt, const char *spec,
                        int frequency_optional, int *coord, double *amplitude, double *frequency,
                        double *phase) {
  static const char *const keys[] = {"mass", "amplitude", "frequency", "phase"};
  char buf[512], *save = NULL;
  int seen[4] = {0};
  *coord = -1;
  *amplitude = *frequency = NAN;
  *phase = 0.0;
  if (strlen(spec) >= sizeof buf)
    return jn_fail(ctx, JN_ERR_INPUT, "%sforce: the spec is longer than %zu characters", opt,
                   sizeof buf - 1);
  strcpy(buf, spec);
  for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    char *eq = strchr(tok, '=');
    int k = -1;
    if (eq) {
      *eq = '\0';
      for (int i = 0; i < 4; i++)
        if (strcmp(tok, keys[i]) == 0) k = i;
    }
    if (k < 0)
      return jn_fail(ctx, JN_ERR_INPUT,
                     "%sforce %s: '%s' is not KEY=VALUE with KEY mass, amplitude, frequency or "
                     "phase",
                     opt, spec, tok);
    if (seen[k]++)
      return jn_fail(ctx, JN_ERR_INPUT, "%sforce %s: %s given twice", opt, spec, keys[k]);
    const char *val = eq + 1;
    double v = 0.0;
    if (k == 0) {
      for (int i = 0; i < jn_mech_ndof(m); i++)
        if (strcmp(jn_mech_coord_name(m, i), val) == 0) *coord = i;
      if (*coord < 0)
        return jn_fail(ctx, JN_ERR_INPUT, "%sforce %s: mass: the model has no coordinate '%s'", opt,
                       spec, val);
      continue;
    }
    if (jn_parse_number(val, &v) != JN_OK || (k == 2 && !(v > 0)))
      return jn_fail(ctx, JN_ERR_INPUT, "%sforce %s: %s=%s: expected a finite number%s", opt, spec,
                     keys[k], val,
                     k == 2   ? " > 0 (Hz)"
                     : k == 1 ? " (N)"
                              : " (rad)");
    if (k == 1) *amplitude = v;
    if (k == 2) *frequency = v;
    if (k == 3) *phase = v;
  }
  if (!seen[0] || !seen[1] || (!seen[2] && !frequency_optional))
    return jn_fail(ctx, JN_ERR_INPUT, "%sforce %s: %s= is required", opt, spec,
                   !seen[0]   ? "mass"
                   : !seen[1] ? "amplitude"
                              : "frequency");
  return JN_OK;
}
