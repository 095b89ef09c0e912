/* The on-off semi-active damper laws, "skyhook" and "groundhook": a damper that is c_max
 * (p0 = c_min, p1 = c_max) where its reference velocity W and its relative velocity V have the
 * same sign, W V > 0, and c_min otherwise. Skyhook's W is the velocity of the body at the
 * corner (the force c V then pushes against the body's motion, as a damper to the sky would);
 * groundhook's W is minus the wheel's velocity (the force pushes against the wheel's motion).
 * W is the element's auxiliary row 1, given by the model (jn_mech_add_element_rows); its
 * guard's sign is +1 for skyhook, -1 for groundhook, so that the row is the plain velocity of
 * the body or the wheel in both. Guards, in order: V (bit 0, the damper's rebound bit, as for
 * every damper), W (bit 1 set where W >= 0), and the sliding guard (bit 2): on W = 0 where the
 * flows of both sides point into it, the motion slides on it (Filippov) with the damper force that
 * keeps W' = 0, computed by models/slide.c; bit 2 is set while it slides. */
#include "models/slide.h"

static const char *check(const jn_law *law) {
  return jn_semiactive_check_law(law, 2, "c_min and c_max only");
}

static int guards(const jn_law *law, double sign, jn_guard *out) {
  jn_law_damper_guard(law, out);
  out[1] = jn_semiactive_guard(JN_GUARD_ON_V, sign, 0.0, "reference", "reference velocity >= 0");
  out[2] = jn_semiactive_guard(JN_GUARD_ON_SLIDE, 1.0, 0.0, "slide", "sliding on W = 0");
  return 3;
}
static int guards_sky(const jn_law *law, jn_guard *out) { return guards(law, 1.0, out); }
static int guards_ground(const jn_law *law, jn_guard *out) { return guards(law, -1.0, out); }

/* c_max where the reference and the rebound bits agree (W V > 0, up to the sides' zero); while
 * sliding only the spring: the damper's force is the multiplier models/slide.c adds. */
static void decode(const jn_law *law, unsigned state, jn_elaw *out) {
  out->c3 = 0.0;
  out->c1 = (state & 4u) ? 0.0 : ((state & 1u) == ((state >> 1) & 1u) ? law->p[1] : law->p[0]);
}

static const jn_law_keydef keys[] = {JN_LAW_KEYS_SEMIACTIVE, JN_LAW_KEYS_END};

const jn_law_kind jn_law_skyhook = {
    "skyhook", check, guards_sky, decode, jn_semiactive_linearize, keys, JN_REF_BODY};
const jn_law_kind jn_law_groundhook = {
    "groundhook", check, guards_ground, decode, jn_semiactive_linearize, keys, JN_REF_WHEEL};
