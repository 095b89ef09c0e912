/* The quarter car of the paper's eq. (4.1)-(4.2): body x1 on a spring and damper over the
 * wheel x2, the wheel on a linear tyre. Spring linear or cubic (k1 U + k3 U^3), damper linear,
 * piecewise-linear or piecewise-cubic in V = x1' - x2' (V < 0 compression). Written in the
 * mechanical form: element "suspension" U = x1 - x2, element "tyre" U = x2. */
#include "jounce/road.h"
#include "models/builders.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *qc_known(const char *section) {
  static const struct {
    const char *section, *keys;
  } k[] = {{"model", "type"},
           {"body", "mass"},
           {"wheel", "mass"},
           {"tyre", "stiffness"},
           {"spring", "law (linear|cubic), k1, k3 (cubic), " JN_KV_STOP_KEYS},
           {"damper", "law (linear|piecewise-linear|piecewise-cubic), c (linear), c1_compression, "
                      "c1_rebound, c3_compression, c3_rebound (piecewise-cubic)"},
           {"suspension", JN_KV_HYBRID_KEYS}};
  for (size_t i = 0; i < sizeof k / sizeof k[0]; i++)
    if (strcmp(section, k[i].section) == 0) return k[i].keys;
  return NULL;
}

static int qc_build(jn_kv *kv, jn_mech **out) {
  int status;
  double M, m, ct;
  const char *spring_law;
  jn_law susp = {0}, tyre = {0};
  jn_mech *mech = NULL;
  *out = NULL;
  if ((status = jn_kv_number(kv, "body", "mass", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &M)) ||
      (status = jn_kv_number(kv, "wheel", "mass", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &m)) ||
      (status = jn_kv_number(kv, "tyre", "stiffness", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &ct)) ||
      (status = jn_kv_word(kv, "spring", "law", "linear|cubic", NULL, &spring_law)) ||
      (status = jn_kv_number(kv, "spring", "k1", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &susp.k[1])))
    return status;
  if (strcmp(spring_law, "cubic") == 0 &&
      (status = jn_kv_number(kv, "spring", "k3", -HUGE_VAL, HUGE_VAL, 1, 0, &susp.k[3])))
    return status;
  if ((status = jn_kv_stops(kv, "spring", &susp)) ||
      (status = jn_kv_damper(kv, "damper", "law", "linear|piecewise-linear|piecewise-cubic", NULL,
                             &susp)))
    return status;
  tyre.k[1] = ct;
  tyre.damper = JN_DAMPER_NONE;
  const int susp_coord[2] = {0, 1}, tyre_coord[1] = {1};
  const double susp_coef[2] = {1.0, -1.0}, tyre_coef[1] = {1.0};
  if ((status = jn_mech_create(kv->ctx, 2, &mech)) ||
      (status = jn_mech_set_coord(mech, 0, "x1", M)) ||
      (status = jn_mech_set_coord(mech, 1, "x2", m)) ||
      (status = jn_mech_add_element(mech, "suspension", 2, susp_coord, susp_coef, &susp)) ||
      (status = jn_mech_add_element(mech, "tyre", 1, tyre_coord, tyre_coef, &tyre)) ||
      (status = jn_mech_set_element_road(mech, 1, -1.0, JN_TRACK_LEFT, 0.0)) ||
      (status = jn_kv_hybrid(kv, "suspension", mech, 0)) ||
      (status = jn_kv_check_unused(kv, qc_known))) {
    jn_mech_free(mech);
    return status;
  }
  *out = mech;
  return JN_OK;
}

const jn_model_kind jn_type_quarter_car = {"quarter-car", qc_build, qc_known, NULL};
