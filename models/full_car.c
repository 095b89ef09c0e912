/* The full car of the paper's Section 2, eq. (2.1)-(2.3): a rigid body q = [z, alpha, beta]
 * (heave, pitch, roll) on four corners over four unsprung masses x1..x4 (1 front left, 2 front
 * right, 3 rear left, 4 rear right), each on a tyre. Written in the mechanical form: element
 * "suspension<i>" has U_i = H_i q - x_i with H the matrix of eq. (2.1), a 7th-degree odd
 * spring per axle and a linear, piecewise-linear, piecewise-cubic or semi-active damper per
 * axle (skyhook on the body's velocity at the corner, groundhook on the wheel's); element
 * "tyre<i>" has U = x_i and the tyre stiffness, optionally a unilateral contact preloaded by
 * the static axle load. Guards and branch bits follow the element order: the piecewise
 * dampers of corners 1..4 first, then the contacts of wheels 1..4; an axle's dry friction or
 * rigid stop ([front], [rear]: jounce/hybrid.h) acts on both its corners, after those. */
#include "jounce/road.h"
#include "models/builders.h"
#include "models/kernel.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *fc_known(jn_kv *kv, const char *section, char *buf, size_t cap) {
  static const struct {
    const char *section, *keys;
  } k[] = {{"model", "type"},
           {"body", "mass, pitch_inertia, roll_inertia"},
           {"geometry", "l1, l2 (centre of gravity to front / rear axle), d1, d2 (front / rear "
                        "half track)"},
           {"tyre", "stiffness, contact (bilateral|unilateral), gravity (unilateral)"}};
  if (strcmp(section, "front") == 0 || strcmp(section, "rear") == 0)
    return jn_kv_damper_known(kv, section, "damper", 0, NULL,
                              "unsprung_mass, k1, k3, k5, k7, antiroll, " JN_KV_STOP_KEYS,
                              JN_KV_HYBRID_KEYS, buf, cap);
  for (size_t i = 0; i < sizeof k / sizeof k[0]; i++)
    if (strcmp(section, k[i].section) == 0) return k[i].keys;
  return NULL;
}

/* One axle's corner law, unsprung mass and anti-roll bar rate (0: none) from [front] or
 * [rear]. */
static int read_axle(jn_kv *kv, const char *section, jn_law *law, double *mass, double *bar) {
  int status;
  static const char *const odd[3] = {"k3", "k5", "k7"};
  memset(law, 0, sizeof *law);
  if ((status = jn_kv_number(kv, section, "unsprung_mass", JN_KV_POSITIVE, HUGE_VAL, 1, 0, mass)) ||
      (status = jn_kv_number(kv, section, "antiroll", JN_KV_POSITIVE, HUGE_VAL, 0, 0.0, bar)) ||
      (status = jn_kv_number(kv, section, "k1", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &law->k[1])))
    return status;
  for (int i = 0; i < 3; i++)
    if ((status =
             jn_kv_number(kv, section, odd[i], -HUGE_VAL, HUGE_VAL, 0, 0.0, &law->k[3 + 2 * i])))
      return status;
  if ((status = jn_kv_stops(kv, section, 1, law))) return status;
  return jn_kv_damper(kv, section, "damper", 0, NULL, law);
}

static int fc_build(jn_kv *kv, jn_mech **out) {
  int status;
  double M, Ip, Ir, l1, l2, d1, d2, m[2], bar[2], ct, g = 9.81;
  int unilateral;
  jn_law axle[2], tyre[2];
  jn_mech *mech = NULL;
  *out = NULL;
  if ((status = jn_kv_number(kv, "body", "mass", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &M)) ||
      (status = jn_kv_number(kv, "body", "pitch_inertia", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &Ip)) ||
      (status = jn_kv_number(kv, "body", "roll_inertia", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &Ir)) ||
      (status = jn_kv_number(kv, "geometry", "l1", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &l1)) ||
      (status = jn_kv_number(kv, "geometry", "l2", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &l2)) ||
      (status = jn_kv_number(kv, "geometry", "d1", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &d1)) ||
      (status = jn_kv_number(kv, "geometry", "d2", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &d2)) ||
      (status = read_axle(kv, "front", &axle[0], &m[0], &bar[0])) ||
      (status = read_axle(kv, "rear", &axle[1], &m[1], &bar[1])) ||
      (status = jn_kv_number(kv, "tyre", "stiffness", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &ct)) ||
      (status = jn_kv_contact(kv, &unilateral, &g)))
    return status;
  for (int a = 0; a < 2; a++) {
    memset(&tyre[a], 0, sizeof tyre[a]);
    tyre[a].k[1] = ct;
    tyre[a].damper = JN_DAMPER_NONE;
    tyre[a].contact = unilateral;
  }
  if (unilateral) {
    /* Static load of one wheel: half its axle's share of the body (lever rule on l1, l2) plus
     * its own weight. */
    tyre[0].preload = 0.5 * M * g * l2 / (l1 + l2) + m[0] * g;
    tyre[1].preload = 0.5 * M * g * l1 / (l1 + l2) + m[1] * g;
  }

  /* Rows of H, eq. (2.1): corner i moves with z - l alpha +- d beta (front l = l1, rear -l2). */
  const double H[4][3] = {{1, -l1, d1}, {1, -l1, -d1}, {1, l2, d2}, {1, l2, -d2}};
  static const char *const coords[7] = {"z", "alpha", "beta", "x1", "x2", "x3", "x4"};
  const double mass[7] = {M, Ip, Ir, m[0], m[0], m[1], m[1]};
  if ((status = jn_mech_create(kv->ctx, 7, &mech))) return status;
  for (int i = 0; i < 7 && status == JN_OK; i++)
    status = jn_mech_set_coord(mech, i, coords[i], mass[i]);
  for (int c = 0; c < 4 && status == JN_OK; c++) {
    char name[32];
    const int coord[4] = {0, 1, 2, 3 + c};
    const double coef[4] = {H[c][0], H[c][1], H[c][2], -1.0};
    /* a semi-active damper's reference velocity, row 1: the body's at the corner, H_c q'
     * (skyhook), or the wheel's, x_c' (groundhook) */
    int ref = jn_law_semiactive_ref(&axle[c / 2]), wheel = ref == JN_REF_WHEEL;
    const int nt[2] = {4, wheel ? 1 : 3}, *co[2] = {coord, wheel ? coord + 3 : coord};
    const double one = 1.0, *cf[2] = {coef, wheel ? &one : coef};
    snprintf(name, sizeof name, "suspension%d", c + 1);
    status = jn_mech_add_element_rows(mech, name, ref ? 2 : 1, nt, co, cf, &axle[c / 2]);
    /* dry friction or a rigid stop of the axle, on both its corners */
    if (status == JN_OK) status = jn_kv_hybrid(kv, c < 2 ? "front" : "rear", mech, c);
  }
  for (int c = 0; c < 4 && status == JN_OK; c++) {
    char name[32];
    const int coord[1] = {3 + c};
    const double coef[1] = {1.0};
    snprintf(name, sizeof name, "tyre%d", c + 1);
    status = jn_mech_add_element(mech, name, 1, coord, coef, &tyre[c / 2]);
    /* on the road: corners 1, 3 on the left track, 2, 4 on the right; the rear axle l1 + l2
     * behind the front one */
    if (status == JN_OK)
      status = jn_mech_set_element_road(mech, 4 + c, -1.0, c % 2 ? JN_TRACK_RIGHT : JN_TRACK_LEFT,
                                        c < 2 ? 0.0 : l1 + l2);
  }
  /* Anti-roll bars, after every other element so that guards and branches keep their numbers:
   * an element on U_left - U_right = 2 d beta - x_left + x_right (H_left - H_right = [0, 0, 2 d])
   * with stiffness bar / 2, so that in pure roll (U_right = -U_left) each wheel feels bar
   * times its own deflection, the bar's rate at the wheel, and in heave nothing. */
  for (int a = 0; a < 2 && status == JN_OK; a++) {
    if (bar[a] == 0) continue;
    const int coord[3] = {2, 3 + 2 * a, 4 + 2 * a};
    const double coef[3] = {2 * (a ? d2 : d1), -1.0, 1.0};
    jn_law law = {0};
    law.k[1] = 0.5 * bar[a];
    law.damper = JN_DAMPER_NONE;
    status =
        jn_mech_add_element(mech, a ? "antiroll_rear" : "antiroll_front", 3, coord, coef, &law);
  }
  if (status == JN_OK) status = jn_kv_check_unused(kv, fc_known);
  if (status != JN_OK) {
    jn_mech_free(mech);
    return status;
  }
  *out = mech;
  return JN_OK;
}

/* q = [z, alpha, beta, x1 .. x4]: pitch and roll are angles */
static jn_unit fc_unit(int i) { return i == 1 || i == 2 ? JN_UNIT_ANGLE : JN_UNIT_LENGTH; }

const jn_model_kind jn_type_full_car = {"full-car", fc_build, fc_known, fc_unit};
