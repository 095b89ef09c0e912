/* The scalar element laws of the mechanical form: a polynomial spring in the deflection and a
 * damper that is linear, piecewise-linear or piecewise-cubic in the relative velocity, with
 * their derivatives and the spring potential. Every law is stored as c1[b] V + c3[b] V^3 per
 * branch b, so that evaluation never branches on the law. */
#include "jounce/mech.h"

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
