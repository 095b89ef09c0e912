/* The "stiffening" element law, a cubic-stiffness damper: a piecewise-linear damper
 * (c1[0] V in compression, c1[1] V in rebound) whose element also stiffens with its
 * deflection, p[0] U^3 on top of the element's own spring, on both sides. It is the whole of
 * a law added to the library: this file and one line in the law table (models/laws.c);
 * forces, tangents, series forms, energies, guards and the linearised twin follow from the
 * effective law it decodes to. It exists to prove that, and is a usable law besides. */
#include "models/kernel.h"

static const char *check(const jn_law *law) {
  if (law->c3[0] != 0 || law->c3[1] != 0) return "no cubic damper term";
  for (int i = 1; i < JN_LAW_MAX_PARAMS; i++)
    if (law->p[i] != 0) return "p0 (the cubic stiffness) only";
  return NULL;
}

static void decode(const jn_law *law, unsigned side, jn_elaw *out) {
  out->k[3] += law->p[0];
  out->c1 = law->c1[side];
  out->c3 = 0.0;
}

/* Linear: the mean damping, the stiffening dropped with the spring's other nonlinear terms. */
static void linearize(jn_law *law) {
  double mean = 0.5 * (law->c1[0] + law->c1[1]);
  law->damper = JN_DAMPER_LINEAR;
  law->c1[0] = law->c1[1] = mean;
  law->p[0] = 0.0;
}

static const jn_law_keydef keys[] = {
    JN_LAW_KEYS_C1_SIDES,
    JN_LAW_KEY("stiffening_k3", "N/m^3", "the cubic term stiffening_k3 U^3 added to the spring",
               p[0], JN_LK_REQUIRED),
    JN_LAW_KEYS_END};

const jn_law_kind jn_law_stiffening = {"stiffening", check, jn_law_damper_guard, decode,
                                       linearize,    keys,  JN_REF_NONE};
