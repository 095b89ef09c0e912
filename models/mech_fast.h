/* The mechanical form's flow specialised per model when its automaton is made
 * (models/mech_fast.c): the accelerations -M^-1 B^T F(Bx, Bx') of every element, in runs of
 * consecutive elements that share a row length, a spring degree and a damper form, each run
 * with its coefficients laid out per state of its guards, so that a call reads the run's
 * state once and evaluates plain polynomials over contiguous arrays, never a law or its
 * decoding. Private to the library. */
#ifndef JOUNCE_MODELS_MECH_FAST_H
#define JOUNCE_MODELS_MECH_FAST_H

#include "models/kernel.h"

typedef struct jn_mech_fast jn_mech_fast;

/* The specialised flow of m (driven or not: the road and the forces are the caller's, at each
 * call). m must outlive it and not change, except for its road and forces. */
int jn_mech_fast_create(const jn_mech *m, jn_mech_fast **out);
void jn_mech_fast_free(jn_mech_fast *f);
/* a = -M^-1 B^T F(B x, B x') in branch `bits` (y = [x, x']): the same arithmetic in the same
 * order as jn_kernel_accel, so the same numbers (zeros may differ in sign). */
void jn_mech_fast_accel(const jn_mech_fast *f, const double *y, const jn_bits *bits, double *a);
/* The same with every element's deflection and rate shifted by the road (sh: dU for the ne
 * elements, then dV; jn_mech_road_shift): jn_kernel_accel_shift's numbers, the flow of a model
 * on a road (the harmonic forces are added after it, as the general flow adds them). */
void jn_mech_fast_accel_shift(const jn_mech_fast *f, const double *y, const jn_bits *bits,
                              const double *sh, double *a);
/* The energy, kinetic plus the elements' potentials (jn_mech_energy's numbers: the same sums
 * in the same order), with each deflection from the runs. */
double jn_mech_fast_energy(const jn_mech_fast *f, const double *y);
/* How many runs f has, and (into *shared) how many of them share coordinates (tests). */
int jn_mech_fast_runs(const jn_mech_fast *f, int *shared);

#endif
