/* The dry friction law (jounce/hybrid.h): the Coulomb force F sign(V) while the element slides,
 * the guards of each code (V = 0 while sliding, the two static limits of the multiplier while
 * stuck), and what follows a guard: a slide that reaches V = 0 is tested for sticking (the
 * stick test itself, a joint solve for every stuck element's force, is models/hybrid.c's), a
 * stuck element whose force would exceed F_s slides the way the unbalanced force drives it.
 * The multiplier lam is the force the element must exert, in the direction of increasing V,
 * to keep V = 0: lam > 0 means the other forces drive V negative. */
#include <math.h>

#include "models/hybrid.h"

const char *jn_friction_check(double F, double Fs) {
  if (!(F > 0) || !isfinite(F)) return "the friction force must be finite and > 0";
  if (!(Fs >= F) || !isfinite(Fs)) return "the static friction must be finite and >= friction";
  return NULL;
}

/* An element's force F_e acts as a = -M^-1 B^T F_e: sliding with V > 0 it is +F. */
double jn_friction_force(double F, int code) {
  return code == JN_FRICTION_SLIDE_POS ? F : code == JN_FRICTION_SLIDE_NEG ? -F : 0.0;
}

/* Sliding: g0 = V (with V > 0) or -V (with V < 0), falling where V reaches 0; g1 = +1.
 * Stuck: g0 = Fs - lam, g1 = Fs + lam, falling where |lam| reaches Fs. */
void jn_friction_guards(double Fs, int code, double V, double lam, double *g) {
  if (code == JN_FRICTION_STUCK) {
    g[0] = Fs - lam;
    g[1] = Fs + lam;
    return;
  }
  g[0] = code == JN_FRICTION_SLIDE_POS ? V : -V;
  g[1] = 1.0;
}

int jn_friction_settle(double Fs, double lam) {
  if (fabs(lam) <= Fs) return JN_FRICTION_STUCK;
  return lam > 0 ? JN_FRICTION_SLIDE_NEG : JN_FRICTION_SLIDE_POS;
}

int jn_friction_after_guard(int code, int which) {
  if (code != JN_FRICTION_STUCK) return JN_FRICTION_STUCK; /* V = 0: the stick test decides */
  return which == 0 ? JN_FRICTION_SLIDE_NEG : JN_FRICTION_SLIDE_POS;
}
