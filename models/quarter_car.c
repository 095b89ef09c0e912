/* The quarter car of the paper's eq. (4.1)-(4.2): body x1 on a spring and damper over the
 * wheel x2, the wheel on a linear tyre. Spring linear or cubic (k1 U + k3 U^3), damper linear,
 * piecewise-linear or piecewise-cubic in V = x1' - x2' (V < 0 compression), or semi-active
 * (skyhook on x1', groundhook on x2', on-off or clipped). Written in the
 * mechanical form: element "suspension" U = x1 - x2, element "tyre" U = x2. */
#include "jounce/road.h"
#include "models/builders.h"
#include "models/kernel.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *qc_known(jn_kv *kv, const char *section, char *buf, size_t cap) {
  static const struct {
    const char *section, *keys;
  } k[] = {{"model", "type"},
           {"body", "mass"},
           {"wheel", "mass"},
           {"tyre", "stiffness, contact (bilateral|unilateral), gravity (unilateral)"},
           {"spring", "law (linear|cubic), k1, k3 (cubic), " JN_KV_STOP_KEYS},
           {"suspension", JN_KV_HYBRID_KEYS}};
  if (strcmp(section, "damper") == 0)
    return jn_kv_damper_known(kv, section, "law", 0, NULL, NULL, NULL, buf, cap);
  for (size_t i = 0; i < sizeof k / sizeof k[0]; i++)
    if (strcmp(section, k[i].section) == 0) return k[i].keys;
  return NULL;
}

static int qc_build(jn_kv *kv, jn_mech **out) {
  int status;
  double M, m, ct, g;
  int unilateral;
  const char *spring_law;
  jn_law susp = {0}, tyre = {0};
  jn_mech *mech = NULL;
  *out = NULL;
  if ((status = jn_kv_number(kv, "body", "mass", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &M)) ||
      (status = jn_kv_number(kv, "wheel", "mass", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &m)) ||
      (status = jn_kv_number(kv, "tyre", "stiffness", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &ct)) ||
      (status = jn_kv_contact(kv, &unilateral, &g)) ||
      (status = jn_kv_word(kv, "spring", "law", "linear|cubic", NULL, &spring_law)) ||
      (status = jn_kv_number(kv, "spring", "k1", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &susp.k[1])))
    return status;
  if (strcmp(spring_law, "cubic") == 0 &&
      (status = jn_kv_number(kv, "spring", "k3", -HUGE_VAL, HUGE_VAL, 1, 0, &susp.k[3])))
    return status;
  if ((status = jn_kv_stops(kv, "spring", 0, &susp)) ||
      (status = jn_kv_damper(kv, "damper", "law", 0, NULL, &susp)))
    return status;
  tyre.k[1] = ct;
  tyre.damper = JN_DAMPER_NONE;
  /* a unilateral tyre carries the whole static weight, (M + m) g, at x2 = 0 */
  tyre.contact = unilateral;
  tyre.preload = unilateral ? (M + m) * g : 0.0;
  /* a semi-active damper's reference velocity, row 1: the body's (skyhook) or the wheel's */
  int ref = jn_law_semiactive_ref(&susp), nrows = ref ? 2 : 1;
  const int susp_coord[2] = {0, 1}, tyre_coord[1] = {1}, ref_coord[1] = {ref == JN_REF_WHEEL};
  const double susp_coef[2] = {1.0, -1.0}, tyre_coef[1] = {1.0}, ref_coef[1] = {1.0};
  const int nt[2] = {2, 1}, *co[2] = {susp_coord, ref_coord};
  const double *cf[2] = {susp_coef, ref_coef};
  if ((status = jn_mech_create(kv->ctx, 2, &mech)) ||
      (status = jn_mech_set_coord(mech, 0, "x1", M)) ||
      (status = jn_mech_set_coord(mech, 1, "x2", m)) ||
      (status = jn_mech_add_element_rows(mech, "suspension", nrows, nt, co, cf, &susp)) ||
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
