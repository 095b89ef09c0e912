/* The scalar element laws of the mechanical form: the law table (one line per law: its name,
 * its guards, the check of its coefficients, its decoding into the effective law of each state
 * of its guards, its linearised twin), the order of an element's guards (the law's, then the
 * contact's), the scalar forms of a law for library users (force, derivatives,
 * spring potential) through that decoding, and the unilateral contact (the load that decides
 * lifting, the lifted force, the element potential across lift-off). Every law decodes to a
 * spring polynomial plus f0 + c1 V + c3 V^3 per state, so evaluation never branches on the
 * law. */
#include "models/kernel.h"

#include <math.h>
#include <string.h>

/* ---- the law table: one line per law ----------------------------------------------------
 * A law is registered by one line here and written in one place: its coefficient check, its
 * guards, its decoding into the effective law of each state of those guards (models/kernel.h),
 * and its linearised twin. Forces, derivatives, series forms, energies and guards all follow from
 * the decoded law, so nothing else in the library names a law. */

static const char *check_none(const jn_law *law) {
  return law->c1[0] == 0 && law->c1[1] == 0 && law->c3[0] == 0 && law->c3[1] == 0
             ? NULL
             : "a law without damper takes no coefficients";
}

static const char *check_linear(const jn_law *law) {
  return law->c1[0] == law->c1[1] && law->c3[0] == 0 && law->c3[1] == 0 ? NULL : "c1 only";
}

static const char *check_pwl(const jn_law *law) {
  return law->c3[0] == 0 && law->c3[1] == 0 ? NULL : "no cubic term";
}

static const char *check_any(const jn_law *law) {
  (void)law;
  return NULL;
}

/* The built-in laws are already in effective form: c1[side] V + c3[side] V^3, the side the
 * state of the damper's guard (a law without guards has state 0, the compression side, which
 * equals the rebound side for them). */
static void decode_direct(const jn_law *law, unsigned state, jn_elaw *out) {
  out->c1 = law->c1[state & 1u];
  out->c3 = law->c3[state & 1u];
}

static int guards_none(const jn_law *law, jn_guard *out) {
  (void)law, (void)out;
  return 0;
}

/* A two-sided damper's one guard: g = V_e (with the road's rate), bit set = rebound. */
static const jn_guard damper_guard = {JN_GUARD_ON_V,   0,        1,         1.0, 0.0,
                                      JN_GUARD_DAMPER, "damper", "rebound", 0.0};

int jn_law_damper_guard(const jn_law *law, jn_guard *out) {
  (void)law;
  out[0] = damper_guard;
  return 1;
}

/* The linearised twin of every damper: linear with the mean of the sides' c1. */
static void linearize_mean(jn_law *law) {
  if (law->damper == JN_DAMPER_NONE) return;
  double mean = 0.5 * (law->c1[0] + law->c1[1]);
  law->damper = JN_DAMPER_LINEAR;
  law->c1[0] = law->c1[1] = mean;
  law->c3[0] = law->c3[1] = 0.0;
}

/* The keys of the built-in laws in model files */
static const jn_law_keydef keys_linear[] = {
    JN_LAW_KEY("c", "N s/m", "damping", c1[0], JN_LK_REQUIRED | JN_LK_BOTH), JN_LAW_KEYS_END};
static const jn_law_keydef keys_pwl[] = {JN_LAW_KEYS_C1_SIDES, JN_LAW_KEYS_END};
static const jn_law_keydef keys_pwc[] = {
    JN_LAW_KEYS_C1_SIDES,
    JN_LAW_KEY("c3_compression", "N s^3/m^3", "cubic damping in compression", c3[0],
               JN_LK_REQUIRED),
    JN_LAW_KEY("c3_rebound", "N s^3/m^3", "cubic damping in rebound", c3[1], JN_LK_REQUIRED),
    JN_LAW_KEYS_END};

static const jn_law_kind law_none = {"none",         check_none, guards_none, decode_direct,
                                     linearize_mean, NULL,       JN_REF_NONE};
static const jn_law_kind law_linear = {"linear",       check_linear, guards_none, decode_direct,
                                       linearize_mean, keys_linear,  JN_REF_NONE};
static const jn_law_kind law_pwl = {"piecewise-linear", check_pwl,      jn_law_damper_guard,
                                    decode_direct,      linearize_mean, keys_pwl,
                                    JN_REF_NONE};
static const jn_law_kind law_pwc = {"piecewise-cubic", check_any,      jn_law_damper_guard,
                                    decode_direct,     linearize_mean, keys_pwc,
                                    JN_REF_NONE};
extern const jn_law_kind jn_law_stiffening;                 /* models/law_stiffening.c */
extern const jn_law_kind jn_law_skyhook, jn_law_groundhook; /* law_onoff.c */
extern const jn_law_kind jn_law_clipped_skyhook, jn_law_clipped_groundhook; /* law_clipped.c */
extern const jn_law_kind jn_law_valve;                                      /* law_valve.c */

/* The law id (jn_damper_law) is the position in this table; the built-in ones are named in
 * jounce/mech.h, a law added here is found by its name (jn_damper_law_from_name). */
static const jn_law_kind *const kinds[] = {
    &law_none,
    &law_linear,
    &law_pwl,
    &law_pwc,
    &jn_law_stiffening,
    &jn_law_skyhook,
    &jn_law_groundhook,
    &jn_law_clipped_skyhook,
    &jn_law_clipped_groundhook,
    &jn_law_valve,
};
#define N_KINDS ((int)(sizeof kinds / sizeof *kinds))

const jn_law_kind *jn_law_kind_get(jn_damper_law id) {
  return (int)id >= 0 && (int)id < N_KINDS ? kinds[id] : NULL;
}

const char *jn_damper_law_name(jn_damper_law law) {
  const jn_law_kind *k = jn_law_kind_get(law);
  return k ? k->name : "unknown";
}

int jn_damper_law_from_name(const char *name, jn_damper_law *out) {
  for (int i = 0; i < N_KINDS; i++)
    if (strcmp(name, kinds[i]->name) == 0) {
      *out = (jn_damper_law)i;
      return JN_OK;
    }
  return JN_ERR_INPUT;
}

int jn_damper_law_count(void) { return N_KINDS; }

int jn_damper_law_n_keys(jn_damper_law law) {
  const jn_law_kind *k = jn_law_kind_get(law);
  int n = 0;
  while (k && k->keys && k->keys[n].k.name)
    n++;
  return n;
}

const jn_law_key *jn_damper_law_key(jn_damper_law law, int i) {
  return i >= 0 && i < jn_damper_law_n_keys(law) ? &jn_law_kind_get(law)->keys[i].k : NULL;
}

/* The guards of the law itself (not its element's contact). */
static int law_guards(const jn_law *law, jn_guard *out) {
  const jn_law_kind *k = jn_law_kind_get(law->damper);
  return k ? k->guards(law, out) : 0;
}

int jn_law_is_piecewise(const jn_law *law) {
  jn_guard g[JN_ELEMENT_MAX_GUARDS];
  return law_guards(law, g) > 0;
}

static const jn_guard contact_guard = {JN_GUARD_ON_LOAD, 0,         1,        1.0, 0.0,
                                       JN_GUARD_CONTACT, "contact", "lifted", 0.0};

/* The order of an element's guards, which the state bits of jn_law_decode follow: the law's,
 * its stops', then the contact's. */
int jn_law_guards(const jn_law *law, jn_guard *out) {
  int n = law_guards(law, out);
  n += jn_law_stop_guards(law, out + n);
  if (law->contact) out[n++] = contact_guard;
  return n;
}

/* The spring of the decoded law (a law may add to the spring, models/law_stiffening.c). */
static double spring(const jn_law *law, double U) {
  jn_elaw l;
  jn_law_decode(law, 0, &l);
  return jn_elaw_spring(&l, U);
}

void jn_law_decode(const jn_law *law, unsigned state, jn_elaw *out) {
  jn_guard g[JN_ELEMENT_MAX_GUARDS];
  int nl = law_guards(law, g), ns = jn_law_n_stops(law);
  memset(out, 0, sizeof *out);
  if (law->contact && ((state >> (nl + ns)) & 1u)) {
    out->f0 = law->preload; /* lifted: the static load, nothing else */
    return;
  }
  memcpy(out->k, law->k, sizeof out->k);
  const jn_law_kind *kind = jn_law_kind_get(law->damper);
  if (kind) kind->decode(law, state & ((1u << nl) - 1u), out);
  out->k[0] = 0.0;
  jn_law_stop_decode(law, state >> nl, out);
  out->deg = 0;
  for (int p = 1; p <= JN_SPRING_MAX_DEGREE; p++) {
    if (out->k[p] != 0.0) out->deg = p;
  }
}

/* The state of a law's own guards on damper side `rebound` (the public scalar forms). */
static unsigned side_state(const jn_law *law, int rebound) {
  return rebound && jn_law_is_piecewise(law) ? 1u : 0u;
}

double jn_law_force(const jn_law *law, double U, double V, int rebound) {
  jn_elaw l;
  jn_law_decode(law, side_state(law, rebound), &l);
  return jn_elaw_force(&l, U, V);
}

double jn_law_force_at(const jn_law *law, double U, double V) {
  jn_guard g[JN_ELEMENT_MAX_GUARDS];
  int ng = jn_law_guards(law, g);
  unsigned state = 0;
  for (int i = 0; i < ng; i++) {
    double x = g[i].on == JN_GUARD_ON_X ? U : V, gv;
    if (g[i].on == JN_GUARD_ON_LOAD)
      gv = -jn_law_contact_load(law, U);
    else
      gv = g[i].row ? -1.0 : g[i].sign * x - g[i].c; /* an auxiliary row: unknown here */
    if (gv >= 0) state |= 1u << i;
  }
  jn_elaw l;
  jn_law_decode(law, state, &l);
  return jn_elaw_force(&l, U, V);
}

double jn_law_dF_dU(const jn_law *law, double U) {
  jn_elaw l;
  jn_law_decode(law, 0, &l);
  return jn_elaw_dU(&l, U);
}

double jn_law_dF_dV(const jn_law *law, double V, int rebound) {
  jn_elaw l;
  jn_law_decode(law, side_state(law, rebound), &l);
  return jn_elaw_dV(&l, V);
}

double jn_law_potential(const jn_law *law, double U) {
  jn_elaw l;
  jn_law_decode(law, 0, &l);
  double s = 0.0;
  for (int p = l.deg; p >= 1; p--)
    s = (s + l.k[p] / (double)(p + 1)) * U;
  return s * U;
}

double jn_law_contact_load(const jn_law *law, double U) { return law->preload - spring(law, U); }

double jn_law_lifted_force(const jn_law *law) { return law->preload; }

double jn_law_lift_deflection(const jn_law *law) {
  if (!law->contact) return HUGE_VAL;
  if (law->preload <= 0) return 0.0;
  /* Bracket, then bisect: the spring need not be linear, only increasing up to the lift. */
  double lo = 0.0, hi = law->k[1] > 0 ? law->preload / law->k[1] : 1.0;
  for (int i = 0; i < 200 && spring(law, hi) < law->preload; i++) {
    lo = hi;
    hi *= 2.0;
  }
  if (spring(law, hi) < law->preload) return HUGE_VAL;
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; i++) {
    double mid = 0.5 * (lo + hi);
    if (spring(law, mid) < law->preload)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

double jn_law_element_potential(const jn_law *law, double U) {
  if (!law->contact) return jn_law_potential(law, U) + jn_law_stop_potential(law, U);
  double Ul = jn_law_lift_deflection(law);
  if (U <= Ul) return jn_law_potential(law, U);
  return jn_law_potential(law, Ul) + law->preload * (U - Ul);
}
