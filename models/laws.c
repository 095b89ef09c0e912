/* The scalar element laws of the mechanical form: a polynomial spring in the deflection and a
 * damper that is linear, piecewise-linear or piecewise-cubic in the relative velocity, with
 * their derivatives and the spring potential, and the unilateral contact (the load that
 * decides lifting, the lifted force, the element potential across lift-off). Every law is
 * stored as c1[b] V + c3[b] V^3 per branch b, so that evaluation never branches on the law. */
#include "jounce/mech.h"

#include <math.h>
#include <string.h>

static const char *const law_names[] = {"none", "linear", "piecewise-linear", "piecewise-cubic"};

const char *jn_damper_law_name(jn_damper_law law) {
  return (law >= JN_DAMPER_NONE && law <= JN_DAMPER_PIECEWISE_CUBIC) ? law_names[law] : "unknown";
}

int jn_damper_law_from_name(const char *name, jn_damper_law *out) {
  for (int i = 0; i <= (int)JN_DAMPER_PIECEWISE_CUBIC; i++)
    if (strcmp(name, law_names[i]) == 0) {
      *out = (jn_damper_law)i;
      return JN_OK;
    }
  return JN_ERR_INPUT;
}

int jn_law_is_piecewise(const jn_law *law) {
  return law->damper == JN_DAMPER_PIECEWISE_LINEAR || law->damper == JN_DAMPER_PIECEWISE_CUBIC;
}

static double spring(const jn_law *law, double U) {
  double s = 0.0;
  for (int p = JN_SPRING_MAX_DEGREE; p >= 1; p--)
    s = (s + law->k[p]) * U;
  return s;
}

double jn_law_force(const jn_law *law, double U, double V, int rebound) {
  int b = rebound ? 1 : 0;
  return spring(law, U) + V * (law->c1[b] + law->c3[b] * V * V);
}

double jn_law_dF_dU(const jn_law *law, double U) {
  double s = 0.0;
  for (int p = JN_SPRING_MAX_DEGREE; p >= 2; p--)
    s = (s + (double)p * law->k[p]) * U;
  return s + law->k[1];
}

double jn_law_dF_dV(const jn_law *law, double V, int rebound) {
  int b = rebound ? 1 : 0;
  return law->c1[b] + 3.0 * law->c3[b] * V * V;
}

double jn_law_potential(const jn_law *law, double U) {
  double s = 0.0;
  for (int p = JN_SPRING_MAX_DEGREE; p >= 1; p--)
    s = (s + law->k[p] / (double)(p + 1)) * U;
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
