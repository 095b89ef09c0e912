/* The continuous semi-active damper laws, "clipped-skyhook" and "clipped-groundhook": the
 * damping c = clip(c_ref W / V, c_min, c_max) (p0 = c_min, p1 = c_max, p2 = c_ref > 0), so
 * that the force c V is the ideal skyhook (groundhook) force c_ref W wherever a damper can
 * give it and the nearest force it can give elsewhere; W is the reference velocity of the
 * on-off laws (models/law_onoff.c: the body's velocity at the corner, or minus the wheel's),
 * the element's auxiliary row 1 times the guard sign. The force is continuous in the state,
 * and its three pieces c_min V, c_ref W and c_max V meet on planes through the origin of
 * (V, W): guards V (bit 0, the rebound bit), W - (c_min / c_ref) V (bit 1) and
 * W - (c_max / c_ref) V (bit 2), so every change of piece is located, never sampled. With
 * V >= 0 the ratio c_ref W / V is below c_min where bit 1 is clear and at least c_max where
 * bit 2 is set; with V < 0 the inequalities turn over. */
#include "models/slide.h"

#include <math.h>

static const char *check(const jn_law *law) {
  const char *why = jn_semiactive_check_law(law, 3, "c_min, c_max and the reference damping only");
  if (!why && (!(law->p[2] > 0) || !isfinite(law->p[2]))) why = "a reference damping > 0";
  return why;
}

static int guards(const jn_law *law, double sign, jn_guard *out) {
  jn_law_damper_guard(law, out);
  out[1] = jn_semiactive_guard(JN_GUARD_ON_V, sign, -law->p[0] / law->p[2], "clip_min",
                               "c_ref W / V above c_min");
  out[2] = jn_semiactive_guard(JN_GUARD_ON_V, sign, -law->p[1] / law->p[2], "clip_max",
                               "c_ref W / V at c_max or above");
  return 3;
}
static int guards_sky(const jn_law *law, jn_guard *out) { return guards(law, 1.0, out); }
static int guards_ground(const jn_law *law, jn_guard *out) { return guards(law, -1.0, out); }

static void decode(const jn_law *law, unsigned state, double sign, jn_elaw *out) {
  int rebound = state & 1u, above_min = (state >> 1) & 1u, above_max = (state >> 2) & 1u;
  int lo = rebound ? !above_min : above_min, hi = rebound ? above_max : !above_max;
  out->c3 = 0.0;
  out->c1 = lo ? law->p[0] : hi ? law->p[1] : 0.0;
  out->cw = lo || hi ? 0.0 : sign * law->p[2]; /* c_ref W, W = sign (row 1 . x') */
}
static void decode_sky(const jn_law *law, unsigned state, jn_elaw *out) {
  decode(law, state, 1.0, out);
}
static void decode_ground(const jn_law *law, unsigned state, jn_elaw *out) {
  decode(law, state, -1.0, out);
}

static const jn_law_keydef keys_sky[] = {JN_LAW_KEYS_SEMIACTIVE,
                                         JN_LAW_KEY("c_sky", "N s/m",
                                                    "the ideal skyhook's damping c_ref", p[2],
                                                    JN_LK_REQUIRED | JN_LK_POSITIVE),
                                         JN_LAW_KEYS_END};
static const jn_law_keydef keys_ground[] = {JN_LAW_KEYS_SEMIACTIVE,
                                            JN_LAW_KEY("c_ground", "N s/m",
                                                       "the ideal groundhook's damping c_ref", p[2],
                                                       JN_LK_REQUIRED | JN_LK_POSITIVE),
                                            JN_LAW_KEYS_END};

const jn_law_kind jn_law_clipped_skyhook = {
    "clipped-skyhook",       check,    guards_sky, decode_sky,
    jn_semiactive_linearize, keys_sky, JN_REF_BODY};
const jn_law_kind jn_law_clipped_groundhook = {
    "clipped-groundhook",    check,       guards_ground, decode_ground,
    jn_semiactive_linearize, keys_ground, JN_REF_WHEEL};
