/* The scalar element laws of the mechanical form: the law table (one line per law: its name,
 * its guard, the check of its coefficients, its decoding into the effective law of each damper
 * side, its linearised twin), the scalar forms of a law for library users (force, derivatives,
 * spring potential) through that decoding, and the unilateral contact (the load that decides
 * lifting, the lifted force, the element potential across lift-off). Every law decodes to a
 * spring polynomial plus c1 V + c3 V^3 per side, so evaluation never branches on the law. */
#include "models/kernel.h"

#include <math.h>
#include <string.h>

/* ---- the law table: one line per law ----------------------------------------------------
 * A law is registered by one line here and written in one place: its coefficient check, its
 * decoding into the effective law of each damper side (models/kernel.h), and its linearised
 * twin. Forces, derivatives, series forms, energies and guards all follow from the decoded
 * law, so nothing else in the library names a law. */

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

/* The built-in laws are already in effective form: c1[side] V + c3[side] V^3. */
static void decode_direct(const jn_law *law, int side, jn_elaw *out) {
  out->c1 = law->c1[side];
  out->c3 = law->c3[side];
}

/* The linearised twin of every damper: linear with the mean of the sides' c1. */
static void linearize_mean(jn_law *law) {
  if (law->damper == JN_DAMPER_NONE) return;
  double mean = 0.5 * (law->c1[0] + law->c1[1]);
  law->damper = JN_DAMPER_LINEAR;
  law->c1[0] = law->c1[1] = mean;
  law->c3[0] = law->c3[1] = 0.0;
}

static const jn_law_kind law_none = {"none", 0, check_none, decode_direct, linearize_mean};
static const jn_law_kind law_linear = {"linear", 0, check_linear, decode_direct, linearize_mean};
static const jn_law_kind law_pwl = {"piecewise-linear", 1, check_pwl, decode_direct,
                                    linearize_mean};
static const jn_law_kind law_pwc = {"piecewise-cubic", 1, check_any, decode_direct, linearize_mean};
extern const jn_law_kind jn_law_stiffening; /* models/law_stiffening.c */

/* The law id (jn_damper_law) is the position in this table; the built-in ones are named in
 * jounce/mech.h, a law added here is found by its name (jn_damper_law_from_name). */
static const jn_law_kind *const kinds[] = {
    &law_none, &law_linear, &law_pwl, &law_pwc, &jn_law_stiffening,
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

int jn_law_is_piecewise(const jn_law *law) {
  const jn_law_kind *k = jn_law_kind_get(law->damper);
  return k && k->piecewise;
}

/* The spring of the decoded law (a law may add to the spring, models/law_stiffening.c). */
static double spring(const jn_law *law, double U) {
  jn_elaw l;
  jn_law_decode(law, 0, &l);
  return jn_elaw_spring(&l, U);
}

void jn_law_decode(const jn_law *law, int side, jn_elaw *out) {
  memset(out, 0, sizeof *out);
  memcpy(out->k, law->k, sizeof out->k);
  const jn_law_kind *kind = jn_law_kind_get(law->damper);
  if (kind) kind->decode(law, side, out);
  out->k[0] = 0.0;
  out->deg = 0;
  for (int p = 1; p <= JN_SPRING_MAX_DEGREE; p++) {
    if (out->k[p] != 0.0) out->deg = p;
  }
}

double jn_law_force(const jn_law *law, double U, double V, int rebound) {
  jn_elaw l;
  jn_law_decode(law, rebound ? 1 : 0, &l);
  return jn_elaw_force(&l, U, V);
}

double jn_law_dF_dU(const jn_law *law, double U) {
  jn_elaw l;
  jn_law_decode(law, 0, &l);
  return jn_elaw_dU(&l, U);
}

double jn_law_dF_dV(const jn_law *law, double V, int rebound) {
  jn_elaw l;
  jn_law_decode(law, rebound ? 1 : 0, &l);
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
  if (!law->contact) return jn_law_potential(law, U);
  double Ul = jn_law_lift_deflection(law);
  if (U <= Ul) return jn_law_potential(law, U);
  return jn_law_potential(law, Ul) + law->preload * (U - Ul);
}
