/* Guard crossings inside one step (core/excursion.c): a guard that leaves its side of zero and
 * comes back within a single step has the same sign at both ends, so the end-point test of
 * root-finding does not see it. From the guard's values and slopes at the step's ends (which
 * every integrator has cheaply) a cubic Hermite model says whether the guard may have touched
 * zero; only then is its interpolant searched. A crossing, found so or by the end-point signs,
 * is located on the interpolant by the Illinois method. Private to the library; used by the native
 * DOP853 (core/erk.c) and by the run loop for the SUNDIALS integrators (core/sim.c). */
#ifndef JOUNCE_CORE_EXCURSION_H
#define JOUNCE_CORE_EXCURSION_H

/* Whether a guard with g0 = g(t0) and g1 = g(t1) of the same sign (both non-zero) and slopes
 * times the step, d0 = h g'(t0) and d1 = h g'(t1), may dip to zero inside [t0, t1]. */
int jn_excursion_suspect(double g0, double g1, double d0, double d1);

/* The guards at time t on the step's interpolant (all n_guards values into g); non-zero on
 * failure. */
typedef int (*jn_excursion_eval_fn)(double t, double *g, void *ud);

/* Searches guard j over [t0, t1] for a point on the other side of zero from g0 (a suspect
 * from jn_excursion_suspect): minimises sign(g0) g_j on the interpolant (Brent's method,
 * started from the Hermite model's minimum) and stops at the first point that reaches zero.
 * Returns 1 with *t_hit and *g_hit set when one is found, 0 when the minimum stays on g0's side,
 * a negative value when eval fails. g is scratch for n_guards values. */
int jn_excursion_search(jn_excursion_eval_fn eval, void *ud, int j, double t0, double t1, double g0,
                        double g1, double d0, double d1, double *g, double *t_hit, double *g_hit);

/* The crossing of guard j bracketed by [lo, hi] (g_lo and g_hi on either side of zero, g_lo
 * non-zero) by the Illinois method on the interpolant, to the time tolerance ttol: the final
 * bracket in *lo_out, *hi_out (*hi_out on the far side). Returns 0, or negative when eval
 * fails. */
int jn_excursion_locate(jn_excursion_eval_fn eval, void *ud, int j, double lo, double g_lo,
                        double hi, double g_hi, double ttol, double *g, double *lo_out,
                        double *hi_out);

#endif
