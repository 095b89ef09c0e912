/* Guard excursions inside one step: the cheap test that decides whether a guard may have left
 * its side of zero and come back between two step ends, and the search on the step's
 * interpolant that settles it. The test costs nothing beyond the guard values and slopes at
 * the ends; the search runs only on the rare steps the test flags (a guard turning back near
 * zero), so a run without such steps pays one extra guard evaluation per step (the slope). */
#include "core/excursion.h"

#include <float.h>
#include <math.h>

enum { SEARCH_MAX = 60, ILLINOIS_MAX = 200 };

/* The cubic Hermite model on theta in [0, 1] with H(0) = a, H(1) = b, H'(0) = p, H'(1) = q. */
static double hermite(double a, double b, double p, double q, double x) {
  double x1 = 1.0 - x;
  return a * (1 + 2 * x) * x1 * x1 + p * x * x1 * x1 + b * x * x * (3 - 2 * x) - q * x * x * x1;
}

/* The smallest value of that model on [0, 1] and where: the ends or a zero of H' inside. */
static double hermite_min(double a, double b, double p, double q, double *x_min) {
  double A = 6 * (a - b) + 3 * (p + q), B = 6 * (b - a) - 4 * p - 2 * q, C = p;
  double best = a < b ? a : b, roots[2];
  int nr = 0;
  *x_min = a < b ? 0.0 : 1.0;
  if (fabs(A) > 1e-300) {
    double disc = B * B - 4 * A * C;
    if (disc >= 0) {
      double sq = sqrt(disc), r = -0.5 * (B + (B >= 0 ? sq : -sq));
      if (r != 0) roots[nr++] = C / r;
      roots[nr++] = r / A;
    }
  } else if (fabs(B) > 1e-300)
    roots[nr++] = -C / B;
  for (int i = 0; i < nr; i++) {
    if (!(roots[i] > 0 && roots[i] < 1)) continue;
    double v = hermite(a, b, p, q, roots[i]);
    if (v < best) best = v, *x_min = roots[i];
  }
  return best;
}

int jn_excursion_suspect(double g0, double g1, double d0, double d1) {
  double side = g0 > 0 ? 1.0 : -1.0, a = side * g0, b = side * g1, p = side * d0, q = side * d1;
  /* the model dips well toward zero inside: the margin covers the model's error where the
   * step spans much of the guard's oscillation. (Where the model's minimum is at an end,
   * the guard is monotone to the model's accuracy and cannot have turned back.) */
  double lo = a < b ? a : b, x;
  /* the basis bounds first (h00 + h01 = 1, p h10 >= -4/27 max(0, -p), q h11 >= -4/27
   * max(0, q)): most guards are far from zero for their slopes, and cost nothing more */
  if (lo - (4.0 / 27.0) * (fmax(-p, 0.0) + fmax(q, 0.0)) > 0.25 * lo) return 0;
  return hermite_min(a, b, p, q, &x) <= 0.25 * lo;
}

int jn_excursion_search(jn_excursion_eval_fn eval, void *ud, int j, double t0, double t1, double g0,
                        double g1, double d0, double d1, double *g, double *t_hit, double *g_hit) {
  static const double CGOLD = 0.3819660112501051;
  double side = g0 > 0 ? 1.0 : -1.0, h = t1 - t0, theta;
  hermite_min(side * g0, side * g1, side * d0, side * d1, &theta);
  theta = fmin(fmax(theta, 0.05), 0.95);
  /* Brent's minimisation of side g_j on (t0, t1) (his fmin), stopped at the first point that
   * reaches zero; the location tolerance is far below anything that changes the verdict */
  double lo = t0, hi = t1, tol = 1e-7 * fabs(h) + 4 * DBL_EPSILON * fabs(t1);
  double x = t0 + theta * h, w = x, v = x, fx, fw, fv, d = 0.0, e = 0.0;
  if (eval(x, g, ud) != 0) return -1;
  fx = fw = fv = side * g[j];
  for (int it = 0; it < SEARCH_MAX; it++) {
    if (fx <= 0) {
      *t_hit = x, *g_hit = side * fx;
      return 1;
    }
    double xm = 0.5 * (lo + hi), tol2 = 2 * tol;
    if (fabs(x - xm) <= tol2 - 0.5 * (hi - lo)) break;
    int golden = 1;
    if (fabs(e) > tol) {
      double r = (x - w) * (fx - fv), qq = (x - v) * (fx - fw), p = (x - v) * qq - (x - w) * r;
      qq = 2 * (qq - r);
      if (qq > 0) p = -p;
      qq = fabs(qq);
      double e_old = e;
      e = d;
      if (fabs(p) < fabs(0.5 * qq * e_old) && p > qq * (lo - x) && p < qq * (hi - x)) {
        d = p / qq, golden = 0;
        double u = x + d;
        if (u - lo < tol2 || hi - u < tol2) d = xm >= x ? tol : -tol;
      }
    }
    if (golden) {
      e = x >= xm ? lo - x : hi - x;
      d = CGOLD * e;
    }
    double u = fabs(d) >= tol ? x + d : x + (d >= 0 ? tol : -tol);
    if (eval(u, g, ud) != 0) return -1;
    double fu = side * g[j];
    if (fu <= fx) {
      if (u >= x)
        lo = x;
      else
        hi = x;
      v = w, fv = fw, w = x, fw = fx, x = u, fx = fu;
    } else {
      if (u < x)
        lo = u;
      else
        hi = u;
      if (fu <= fw || w == x)
        v = w, fv = fw, w = u, fw = fu;
      else if (fu <= fv || v == x || v == w)
        v = u, fv = fu;
    }
  }
  if (fx <= 0) {
    *t_hit = x, *g_hit = side * fx;
    return 1;
  }
  return 0;
}

int jn_excursion_locate(jn_excursion_eval_fn eval, void *ud, int j, double lo, double g_lo,
                        double hi, double g_hi, double ttol, double *g, double *lo_out,
                        double *hi_out) {
  int side = g_lo > 0 ? 1 : -1, last = 0;
  for (int it = 0; it < ILLINOIS_MAX && hi - lo > ttol; it++) {
    double tm = g_hi != g_lo ? hi - g_hi * (hi - lo) / (g_hi - g_lo) : 0.5 * (lo + hi);
    tm = fmin(fmax(tm, lo + 0.25 * ttol), hi - 0.25 * ttol);
    if (eval(tm, g, ud) != 0) return -1;
    double gm = g[j];
    if (side > 0 ? gm <= 0.0 : gm >= 0.0) { /* reached the other side */
      hi = tm, g_hi = gm;
      if (last > 0) g_lo *= 0.5; /* Illinois: the stale end's value halved */
      last = 1;
    } else {
      lo = tm, g_lo = gm;
      if (last < 0) g_hi *= 0.5;
      last = -1;
    }
  }
  *lo_out = lo, *hi_out = hi;
  return 0;
}
