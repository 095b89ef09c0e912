/* Bump and rebound stops, the part of an element's law that acts beyond a clearance: a stop
 * spring sign(e) sum_p stop_k[p] |e|^p on the excess deflection e past U = -gap[0]
 * (compression) or U = +gap[1] (rebound). Each stop is one position guard of its element
 * (after its damper's, before its contact's, models/laws.c); while engaged it adds the stop
 * spring, expanded about U = 0 into the effective law's spring and constant force, so the
 * kernel evaluates it as it evaluates every other law. The potential is written on the
 * excess deflection itself, so the energy is exact on both sides of the guard. */
#include "models/kernel.h"

#include <math.h>

int jn_law_n_stops(const jn_law *law) { return (law->gap[0] > 0) + (law->gap[1] > 0); }

int jn_law_stop_guards(const jn_law *law, jn_guard *out) {
  /* compression: g = -U - gap[0] >= 0 in the stop; rebound: g = U - gap[1] >= 0 */
  static const jn_guard stop[2] = {
      {JN_GUARD_ON_X, 0, 1, -1.0, 0.0, JN_GUARD_STOP, "stop_compression", "in the compression stop",
       0.0},
      {JN_GUARD_ON_X, 0, 1, 1.0, 0.0, JN_GUARD_STOP, "stop_rebound", "in the rebound stop", 0.0}};
  int n = 0;
  for (int b = 0; b < 2; b++)
    if (law->gap[b] > 0) {
      out[n] = stop[b];
      out[n++].c = law->gap[b];
    }
  return n;
}

const char *jn_law_stop_check(const jn_law *law) {
  for (int b = 0; b < 2; b++)
    if (!isfinite(law->gap[b]) || law->gap[b] < 0) return "a stop's gap must be finite and >= 0";
  int any = 0;
  for (int p = 0; p <= JN_SPRING_MAX_DEGREE; p++) {
    if (!isfinite(law->stop_k[p]) || law->stop_k[p] < 0)
      return "the stop spring's coefficients must be finite and >= 0";
    any |= law->stop_k[p] != 0;
  }
  if (law->stop_k[0] != 0) return "the stop spring has no stop_k0";
  int stops = jn_law_n_stops(law);
  if (stops && !any) return "a stop needs a stop spring (stop_k1, stop_k3, ...)";
  if (!stops && any) return "a stop spring needs a gap (in compression or rebound)";
  if (stops && law->contact) return "stops on a unilateral contact are not supported yet";
  return NULL;
}

/* Adds the stop on side b (0 compression, 1 rebound), sign(e) sum_p k_p |e|^p with
 * e = U - u0, u0 = -gap[0] or gap[1] and sign(e) = s fixed on the engaged side, to out:
 * s^(p+1) k_p (U - u0)^p expanded by the binomial theorem, U^0 into f0. */
static void add_stop(const jn_law *law, int b, jn_elaw *out) {
  double s = b ? 1.0 : -1.0, u0 = b ? law->gap[1] : -law->gap[0];
  for (int p = 1; p <= JN_SPRING_MAX_DEGREE; p++) {
    double kp = law->stop_k[p];
    if (kp == 0) continue;
    double a = (p % 2 ? 1.0 : s) * kp; /* s^(p+1): 1 for odd p */
    double binom = 1.0, pw = 1.0;      /* C(p, q) and (-u0)^(p - q), from q = p down */
    for (int q = p; q >= 0; q--) {
      double term = a * binom * pw;
      if (q == 0)
        out->f0 += term;
      else
        out->k[q] += term;
      binom = binom * q / (p - q + 1);
      pw *= -u0;
    }
  }
}

void jn_law_stop_decode(const jn_law *law, unsigned state, jn_elaw *out) {
  for (int b = 0; b < 2; b++) {
    if (!(law->gap[b] > 0)) continue;
    if (state & 1u) add_stop(law, b, out);
    state >>= 1;
  }
}

void jn_law_stop_epot(const jn_law *law, jn_epot *out) {
  for (int b = 0; b < 2; b++) {
    out->gap[b] = law->gap[b];
    out->sdeg[b] = 0;
    for (int p = 1; p <= JN_SPRING_MAX_DEGREE; p++) {
      out->stop[b][p] = law->stop_k[p] / (double)(p + 1);
      if (law->gap[b] > 0 && law->stop_k[p] != 0) out->sdeg[b] = p;
    }
  }
}

/* Horner from the highest non-zero degree: the zeros above it would only multiply a zero by
 * the excess, which is positive. */
double jn_epot_stops(const jn_epot *p, double U) {
  double P = 0.0;
  for (int b = 0; b < 2; b++) {
    double e = b ? U - p->gap[1] : -(U + p->gap[0]); /* the excess, > 0 in the stop */
    if (!p->sdeg[b] || !(e > 0)) continue;
    double s = 0.0;
    for (int q = p->sdeg[b]; q >= 1; q--)
      s = (s + p->stop[b][q]) * e;
    P += s * e;
  }
  return P;
}
