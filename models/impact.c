/* The rigid stop law (jounce/hybrid.h): where an element's deflection may go, the two guards
 * of each code (the impact guards U = -gap_compression and U = gap_rebound while free, the
 * constraint force's sign while held), and Newton's impact with the Zeno rule: after a bounce
 * at speed v+ = e Vin into an acceleration A that pushes back onto the stop, the remaining
 * flights form the geometric series 2 v+ / A (1 + e + e^2 + ...), so the accumulation comes
 * 2 v+ / (A (1 - e)) later. Once that time is below the tail threshold the bounce is replaced
 * by one flight of exactly that length (take-off speed v+ / (1 - e)), whose landing is plastic
 * and holds the element: the accumulation point becomes an ordinary switch, located by the
 * integrator like any other, and the impulse of the whole series is the same (models/hybrid.c
 * applies it). */
#include <math.h>

#include "models/hybrid.h"

const char *jn_stop_check(const jn_stop *s) {
  double c = s->gap_compression, r = s->gap_rebound;
  if (isnan(c) || isnan(r) || c < 0 || r < 0) return "the gaps must be >= 0 (HUGE_VAL: none)";
  if (isinf(c) && isinf(r)) return "a stop needs a gap in compression or in rebound";
  if (!(c + r > 0)) return "the compression and rebound gaps cannot both be 0";
  if (!(s->restitution >= 0 && s->restitution < 1)) return "the restitution must be in [0, 1)";
  if (!(s->preload >= 0) || !isfinite(s->preload)) return "the preload must be finite and >= 0";
  if (s->preload > 0 && c != 0)
    return "a preload is the load on the compression stop at rest, so it needs "
           "gap_compression = 0";
  return NULL;
}

double jn_stop_force(const jn_stop *s) { return s->preload; }

int jn_stop_side(const jn_stop *s, double U) {
  if (isinf(s->gap_rebound)) return -1;
  if (isinf(s->gap_compression)) return 1;
  return U >= 0.5 * (s->gap_rebound - s->gap_compression) ? 1 : -1;
}

double jn_stop_position(const jn_stop *s, int side) {
  return side < 0 ? -s->gap_compression : s->gap_rebound;
}

/* Free: g0 = U + gap_c (falling: into the compression stop), g1 = gap_r - U (into the rebound
 * one), +1 for a side without a stop. Held: the guard of the side held is its push away from
 * the stop (falling through 0: it lets go), the other side's is +1. */
void jn_stop_guards(const jn_stop *s, int code, double U, double lam, double *g) {
  if (code == JN_STOP_HELD) {
    int side = jn_stop_side(s, U);
    g[0] = side < 0 ? lam : 1.0;
    g[1] = side > 0 ? -lam : 1.0;
    return;
  }
  g[0] = isinf(s->gap_compression) ? 1.0 : U + s->gap_compression;
  g[1] = isinf(s->gap_rebound) ? 1.0 : s->gap_rebound - U;
}

int jn_stop_holds(const jn_stop *s, int side, double lam) {
  (void)s;
  return side < 0 ? lam >= 0 : lam <= 0;
}

int jn_stop_after_impact(const jn_stop *s, int code, double Vin, double A, double tail_time,
                         double *vout) {
  double e = s->restitution, v = e * Vin;
  if (code == JN_STOP_TAIL || (A > 0 && v == 0)) { /* the tail's landing, or a plastic impact */
    *vout = 0.0;
    return JN_STOP_HELD;
  }
  if (A > 0 && 2.0 * v / (A * (1.0 - e)) < tail_time) {
    *vout = v / (1.0 - e);
    return JN_STOP_TAIL;
  }
  *vout = v;
  return code == JN_STOP_FREE ? JN_STOP_FREE_ODD : JN_STOP_FREE;
}

double jn_stop_rebound_speed(const jn_stop *s, int from, int to, double Vin) {
  (void)from;
  double v = s->restitution * Vin;
  if (to == JN_STOP_HELD) return 0.0;
  return to == JN_STOP_TAIL ? v / (1.0 - s->restitution) : v;
}
