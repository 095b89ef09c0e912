/* The model-file keys of rigid stops and dry friction (jounce/hybrid.h), read the same way for
 * every model type from the section of the element they attach to: `friction` and
 * `friction_static` (N), `gap` (both sides) or `gap_compression` / `gap_rebound` (m) with
 * `restitution` for a rigid stop, and `stop_preload` (N, the load a compression stop at gap 0
 * carries at rest). Each message names the key it is about. */
#include <math.h>
#include <stdio.h>

#include "models/builders.h"
#include "models/hybrid.h"

/* The entry of `key` in `section`, or NULL; reading it marks it used. */
static jn_kv_entry *given(jn_kv *kv, const char *section, const char *key) {
  return jn_kv_find(kv, section, key);
}

static int friction_keys(jn_kv *kv, const char *section, jn_mech *mech, int e) {
  jn_kv_entry *f = given(kv, section, "friction"), *fs = given(kv, section, "friction_static");
  if (!f && !fs) return JN_OK;
  if (!f) return jn_kv_fail(kv, fs, "friction_static needs friction (the sliding force, N)");
  double F, Fs;
  int status = jn_kv_number(kv, section, "friction", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &F);
  if (status == JN_OK)
    status = jn_kv_number(kv, section, "friction_static", 0, HUGE_VAL, 0, F, &Fs);
  if (status != JN_OK) return status;
  if (Fs < F)
    return jn_kv_fail(kv, fs,
                      "%s is below friction = %.17g: the static limit is at least the "
                      "sliding force",
                      fs->value, F);
  return jn_mech_set_element_friction(mech, e, F, Fs);
}

static int stop_keys(jn_kv *kv, const char *section, jn_mech *mech, int e) {
  static const char *const keys[] = {"gap", "gap_compression", "gap_rebound", "restitution",
                                     "stop_preload"};
  jn_kv_entry *k[5];
  int any = 0, status;
  for (int i = 0; i < 5; i++)
    any |= (k[i] = given(kv, section, keys[i])) != NULL;
  if (!any) return JN_OK;
  if (!k[3]) {
    /* gap_compression / gap_rebound with a stop spring and no restitution: a soft stop, the
     * element law's (jn_kv_stops); `gap` and `stop_preload` are a rigid stop's only */
    int soft = 0;
    for (int p = 1; p <= JN_SPRING_MAX_DEGREE && !soft; p++) {
      char key[16];
      snprintf(key, sizeof key, "stop_k%d", p);
      soft = jn_kv_find(kv, section, key) != NULL;
    }
    if (soft && !k[0] && !k[4]) return JN_OK;
    for (int i = 0; i < 5; i++)
      if (k[i])
        return jn_kv_fail(kv, k[i], "a rigid stop needs restitution (0 <= e < 1) besides its gap");
  }
  if (k[0] && (k[1] || k[2]))
    return jn_kv_fail(kv, k[0], "give gap (both sides) or gap_compression / gap_rebound, not both");
  if (!k[0] && !k[1] && !k[2])
    return jn_kv_fail(kv, k[3], "restitution needs a gap (gap, gap_compression or gap_rebound)");
  jn_stop s = {HUGE_VAL, HUGE_VAL, 0.0, 0.0};
  double gap;
  if (k[0]) {
    if ((status = jn_kv_number(kv, section, "gap", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &gap)))
      return status;
    s.gap_compression = s.gap_rebound = gap;
  }
  if ((k[1] && (status = jn_kv_number(kv, section, "gap_compression", 0, HUGE_VAL, 1, 0,
                                      &s.gap_compression))) ||
      (k[2] &&
       (status = jn_kv_number(kv, section, "gap_rebound", 0, HUGE_VAL, 1, 0, &s.gap_rebound))) ||
      (status = jn_kv_number(kv, section, "restitution", 0, 1, 1, 0, &s.restitution)) ||
      (status = jn_kv_number(kv, section, "stop_preload", 0, HUGE_VAL, 0, 0, &s.preload)))
    return status;
  if (s.restitution == 1)
    return jn_kv_fail(kv, k[3], "1 is out of range: allowed 0 <= e < 1 (e = 1 never settles)");
  if (s.gap_compression == 0 && s.gap_rebound == 0)
    return jn_kv_fail(kv, k[1], "the compression and rebound gaps cannot both be 0");
  if (s.preload > 0 && s.gap_compression != 0)
    return jn_kv_fail(kv, k[4],
                      "a preload is the load on the compression stop at rest: it needs "
                      "gap_compression = 0");
  return jn_mech_set_element_stop(mech, e, &s);
}

int jn_kv_hybrid(jn_kv *kv, const char *section, jn_mech *mech, int e) {
  int status = friction_keys(kv, section, mech, e);
  return status != JN_OK ? status : stop_keys(kv, section, mech, e);
}
