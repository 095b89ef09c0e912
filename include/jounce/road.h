/* Road inputs: height profiles r on a left and a right wheel track, given in distance (a bump,
 * a pothole, a random ISO 8608 road, a measured file) or in time (a sine, a chirp), read at a
 * wheel as r(t) and r'(t) for a vehicle driving at a speed, and the stop times an integrator
 * must not step across (every jump or kink of a profile). Conventions (design notes, "Road
 * inputs"): heights in m, positive upward; the front axle is at s(t) = s0 + v t and a wheel
 * `offset` metres behind it at s(t) - offset; left track = corners 1 and 3, right = 2 and 4. */
#ifndef JOUNCE_ROAD_H
#define JOUNCE_ROAD_H

#include "jounce/ctx.h"
#include "jounce/model.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { JN_TRACK_LEFT = 0, JN_TRACK_RIGHT = 1 };

typedef struct jn_road jn_road;

/* An empty road: r = 0 on both tracks, speed 0, s0 = 0. */
JN_API int jn_road_create(jn_ctx *ctx, jn_road **out);
JN_API void jn_road_free(jn_road *road);

/* Adds one profile, written "KIND:KEY=VALUE,KEY=VALUE,..." (the CLI's --road SPEC); profiles
 * on one track add up. Lengths in m, or with a "cm" or "mm" suffix; frequencies in Hz; times
 * in s. Every kind takes track=left|right|both (default both). Kinds, with X the start:
 *   step:height=H,at=X             r = H for s >= X, else 0
 *   ramp:height=H,length=L,at=X    r rises linearly from 0 at X to H at X + L, then stays H
 *   half-sine:height=H,length=L,at=X   r = H sin(pi (s - X) / L) on [X, X + L], else 0
 *   pothole:depth=D,length=L,at=X  r = -D (1 - cos(2 pi (s - X) / L)) / 2 on [X, X + L]
 *   sine:amplitude=A,wavelength=W  r = A sin(2 pi s / W)                      (in distance)
 *   sine:amplitude=A,frequency=F   r = A sin(2 pi F t)                        (in time)
 *   chirp:amplitude=A,f0=F0,f1=F1,duration=T   r = A sin(2 pi (F0 t + (F1 - F0) t^2 / (2 T)))
 *                                  on [0, T], else 0: a linear sweep          (in time)
 *   iso8608:class=C,length=L[,seed=S][,coherence=G]   a random road of ISO 8608 class C
 *                                  (A .. H), L long and repeating after L, seed S (default 1);
 *                                  both tracks have the ISO PSD, and their correlation in
 *                                  every band is G in [0, 1] (default 0: independent)
 *   file:path=F.csv                columns s,height (both tracks) or s,left,right; linear
 *                                  between the knots, the end heights held beyond them
 * Profiles in time are the same at every wheel; delay=yes delays one by offset / speed.
 * Bad input (an unknown kind or key, a missing or repeated key, a negative length, a file
 * that is not a regular file, is empty, has a non-finite value or an s that does not
 * increase) is JN_ERR_INPUT with a message naming the kind and the key; the road is then
 * unchanged. */
JN_API int jn_road_add(jn_road *road, const char *spec);
JN_API int jn_road_n_profiles(const jn_road *road);
/* Non-zero when some profile is given in distance, so that a speed > 0 is needed. */
JN_API int jn_road_needs_speed(const jn_road *road);

/* The motion: speed in m/s and the front axle's distance s0 at t = 0. A speed <= 0 is
 * JN_ERR_INPUT when the road has a profile in distance (or one with delay=yes). */
JN_API int jn_road_set_motion(jn_road *road, double speed, double s0);

/* The height r and its rate r' = dr/dt at time t of a wheel on `track` (JN_TRACK_*) that runs
 * `offset` m behind the front axle (0 for the front wheels and the quarter car, l1 + l2 for
 * the rear wheels). At a jump (a step) r is the height after it and r' ignores the jump. */
JN_API void jn_road_at(const jn_road *road, int track, double offset, double t, double *r,
                       double *rdot);

/* The stop times of that wheel strictly inside (t0, t1), ascending and without repeats: the
 * times it meets a jump or a kink of any profile on its track (the start and end of a bump,
 * ramp or pothole, a step, every knot of a file, the start and end of a chirp). Writes the
 * first `cap` of them to `times` (which may be NULL when cap is 0) and their number to *n. */
JN_API int jn_road_stop_times(const jn_road *road, int track, double offset, double t0, double t1,
                              double *times, long cap, long *n);

/* The road of a run of `model`: the profiles `specs` (n_specs jn_road_add specs; n_specs 0:
 * the model file's [road] profiles) at `speed` m/s (NAN: the model file's road.speed), into
 * *out (the caller frees it; it must outlive every mechanical form it is set under). No profile
 * at all is JN_OK with *out NULL (a flat road), but a speed given then is JN_ERR_INPUT. Bad
 * input (a bad spec, a speed the profiles refuse, a model without road elements) is
 * JN_ERR_INPUT with a message naming the option as `opt` "road SPEC" or `opt` "speed V"
 * (opt "--" for the command line, "" for the binding), or road.speed / [road] for the file's. */
JN_API int jn_model_road(jn_ctx *ctx, const jn_model *model, const char *opt,
                         const char *const *specs, int n_specs, double speed, jn_road **out);

/* A speed: m/s (or another velocity suffix of jn_parse_quantity_as), or with a "kmh" or
 * "km/h" suffix (36kmh = 10 m/s). Lengths in specs are jn_parse_quantity_as(JN_UNIT_LENGTH). */
JN_API int jn_parse_speed(const char *s, double *out);

#ifdef __cplusplus
}
#endif
#endif
