/* Ride comfort and road holding, as functions on sampled series (equally spaced, dt apart):
 * the ISO 2631-1 frequency weighting Wk of a vertical acceleration (Annex A: band limiting
 * 0.4 .. 100 Hz, the acceleration-velocity transition at 12.5 Hz, the upward step 2.37 ..
 * 3.35 Hz), the frequency-weighted RMS a_w, the vibration dose value and the crest factor;
 * the working space of a suspension (its extreme deflections); the RMS dynamic tyre load over
 * the static load and the fraction of time a wheel is off the road. */
#ifndef JOUNCE_RIDE_H
#define JOUNCE_RIDE_H

#include "jounce/ctx.h"
#include "jounce/mech.h"
#include "jounce/sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The zero padding of the weighting, s: the impulse response of Wk's slowest part, the
 * 0.4 Hz high-pass (Q 1/sqrt 2), falls by exp(-2 pi 0.4 20 / sqrt 2) = e^-35 in this time. */
#define JN_RIDE_WK_SETTLE_S 20.0

/* The Wk weighting's complex response H(i 2 pi f) = Hh Hl Ht Hs at frequency f in Hz (the
 * standard's analog transfer function; |H| is the gain, 1.0 near 5 Hz, 0.48 at 1 Hz). */
JN_API void jn_ride_wk_response(double f, double *re, double *im);

/* aw = the acceleration a (n samples, dt apart, m/s^2) weighted by Wk: the record is
 * zero-padded by JN_RIDE_WK_SETTLE_S, transformed, multiplied by H at every frequency of the
 * transform and transformed back: the standard's gain and phase exactly at every frequency up
 * to 1 / (2 dt), and the analog filter run from rest over the record (the padding keeps the
 * response to the end of the record from wrapping onto its start) up to the ringing of a
 * band-limited response, which puts 0.14% of an impulse's response just before it at 1024 Hz
 * sampling. aw may be a. */
JN_API int jn_ride_weight_wk(jn_ctx *ctx, const double *a, long n, double dt, double *aw);

typedef struct {
  double rms;   /* RMS of the unweighted acceleration, m/s^2 */
  double aw;    /* frequency-weighted (Wk) RMS acceleration, m/s^2 */
  double vdv;   /* vibration dose value of the weighted acceleration, (sum aw^4 dt)^1/4, m/s^1.75 */
  double peak;  /* largest |aw|, m/s^2 */
  double crest; /* crest factor peak / aw */
  double duration; /* n dt, s */
} jn_ride_comfort;

/* The comfort figures of a vertical acceleration record. */
JN_API int jn_ride_comfort_of(jn_ctx *ctx, const double *a, long n, double dt,
                              jn_ride_comfort *out);

/* Plain figures of a series x: RMS, the fourth-power dose (sum x^4 dt)^1/4, max |x| / RMS. */
JN_API double jn_ride_rms(const double *x, long n);
JN_API double jn_ride_vdv(const double *x, long n, double dt);
JN_API double jn_ride_crest(const double *x, long n);

typedef struct {
  double min, max; /* extreme deflections U of the suspension from static equilibrium, m */
  double max_abs;  /* the working space used: max |U|, m */
} jn_ride_travel;

/* The working space of one suspension from its deflection series U (n samples). */
JN_API int jn_ride_travel_of(jn_ctx *ctx, const double *U, long n, jn_ride_travel *out);

typedef struct {
  double rms_ratio;    /* RMS of the dynamic tyre load over the static load */
  double min_load;     /* smallest total load (static + dynamic), N */
  double off_fraction; /* fraction of the samples with total load <= 0: off the road */
} jn_ride_wheel;

/* Road holding of one wheel from its dynamic tyre load (compression positive, n samples)
 * and its static load (> 0). */
JN_API int jn_ride_wheel_of(jn_ctx *ctx, const double *dyn_load, long n, double static_load,
                            jn_ride_wheel *out);

/* The one-sided power spectral density of x (n samples, dt apart) by Welch's method: segments
 * of `seg` samples (a power of two, at most n), Hann-windowed, overlapping by half, their
 * periodograms averaged. psd gets seg / 2 + 1 values, at f_k = k / (seg dt) Hz, in units of
 * x^2 / Hz, scaled so that the sum of psd_k / (seg dt) is the mean square of x (a sine of
 * amplitude A gives A^2 / 2). *n_seg (may be NULL) is the number of segments averaged. */
JN_API int jn_ride_psd(jn_ctx *ctx, const double *x, long n, double dt, long seg, double *psd,
                       long *n_seg);

/* A ride run: the model driven over its road (jn_mech_set_road) from y0 with `opts` (dt_out >
 * 0 is the sampling step; with no stop times in opts, the mechanical form's own, from
 * jn_mech_stop_times), and the figures of the whole record: comfort of the vertical
 * acceleration of a body point (`body_row`, ndof coefficients of the point's height over the
 * coordinates, jn_model_body_point; NULL: coordinate 0), the working space of every element
 * that is not a tyre, and the road holding of every tyre (jounce/outputs.h; static loads with
 * `gravity`, NULL: JN_GRAVITY on every coordinate). Only the grid points are sampled, not
 * the switch points. A failed run is its status and message (JN_ERR_SOLVER ...). */
typedef struct jn_ride_report jn_ride_report;
JN_API int jn_ride_run(jn_ctx *ctx, const jn_mech *m, const jn_sim_opts *opts, const double *y0,
                       const double *body_row, const double *gravity, jn_ride_report **out);
JN_API void jn_ride_report_free(jn_ride_report *r);
JN_API const jn_ride_comfort *jn_ride_report_comfort(const jn_ride_report *r);
/* The suspensions (every element that is not a tyre): their number; suspension i's element
 * name and working space (NULL outside 0 .. n - 1). */
JN_API int jn_ride_report_n_travel(const jn_ride_report *r);
JN_API const jn_ride_travel *jn_ride_report_travel(const jn_ride_report *r, int i,
                                                   const char **name);
/* The tyres: their number; tyre i's element name, static load (N) and road holding. */
JN_API int jn_ride_report_n_wheels(const jn_ride_report *r);
JN_API const jn_ride_wheel *jn_ride_report_wheel(const jn_ride_report *r, int i, const char **name,
                                                 double *static_load);
/* The sampled record: its length and step, the times, the body point's acceleration
 * (unweighted, m/s^2) and the same weighted by Wk. */
JN_API long jn_ride_report_len(const jn_ride_report *r);
JN_API double jn_ride_report_dt(const jn_ride_report *r);
JN_API const double *jn_ride_report_t(const jn_ride_report *r);
JN_API const double *jn_ride_report_accel(const jn_ride_report *r, int weighted);
/* The simulator's counters of the run. */
JN_API const jn_sim_stats *jn_ride_report_stats(const jn_ride_report *r);
/* The run's warnings (jn_sim_warning: what its own diagnostics say is wrong with the answer). */
JN_API int jn_ride_report_n_warnings(const jn_ride_report *r);
JN_API const char *jn_ride_report_warning(const jn_ride_report *r, int i);

#ifdef __cplusplus
}
#endif
#endif
