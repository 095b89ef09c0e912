/* jounce._jounce.ride and jounce._jounce.frc: the runs of a model under a road or a harmonic
 * forcing whose answer is not a trajectory. ride drives the model over its road (road=, or the
 * model file's [road]) with jn_ride_run and returns the figures `jounce ride --json` prints and
 * the sampled body acceleration; frc continues periodic orbits in the forcing frequency or
 * amplitude with jn_frc_create (or takes the linearised twin's exact response on a grid with
 * jn_frc_linear; or, for method rom, the forced ROM's curve of jn_frc_rom_create beside the
 * shooting curve and its error against it, jn_fig_curve_compare) and returns the curves as
 * arrays. The arguments arrive checked by the Python
 * layer (_forced.py) and are checked again here where C could crash; the library runs with the
 * GIL released. */
#include "_jounce.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jounce/figures.h"
#include "jounce/frc.h"
#include "jounce/nnm.h"
#include "jounce/ride.h"

/* A new 1-D double array of n values copied from v (NULL with the exception set). */
static PyObject *doubles(const double *v, npy_intp n) {
  double *copy = malloc((size_t)(n ? n : 1) * sizeof *copy);
  if (copy && n) memcpy(copy, v, (size_t)n * sizeof *v);
  return jn_py_array_own(copy, 1, &n, NPY_DOUBLE);
}

/* A list of dicts built by `item` (NULL on failure, with the exception set). */
static PyObject *list_of(int n, PyObject *(*item)(const void *, int), const void *src) {
  PyObject *l = PyList_New(n);
  for (int i = 0; l && i < n; i++) {
    PyObject *x = item(src, i);
    if (!x)
      Py_CLEAR(l);
    else
      PyList_SET_ITEM(l, i, x);
  }
  return l;
}

static PyObject *travel_item(const void *src, int i) {
  const char *name;
  const jn_ride_travel *t = jn_ride_report_travel(src, i, &name);
  return Py_BuildValue("{s:s,s:d,s:d,s:d}", "name", name, "min", t->min, "max", t->max,
                       "working_space", t->max_abs);
}

static PyObject *tyre_item(const void *src, int i) {
  const char *name;
  double st;
  const jn_ride_wheel *w = jn_ride_report_wheel(src, i, &name, &st);
  return Py_BuildValue("{s:s,s:d,s:d,s:d,s:d}", "name", name, "static_load", st, "min_load",
                       w->min_load, "rms_ratio", w->rms_ratio, "off_fraction", w->off_fraction);
}

static PyObject *warning_item(const void *src, int i) {
  return PyUnicode_FromString(jn_ride_report_warning(src, i));
}

/* The figures of a ride report as `jounce ride --json` has them, with the samples. */
static PyObject *ride_dict(const jn_ride_report *rep) {
  const jn_ride_comfort *c = jn_ride_report_comfort(rep);
  const jn_sim_stats *st = jn_ride_report_stats(rep);
  npy_intp n = jn_ride_report_len(rep);
  return Py_BuildValue(
      "{s:n,s:d,s:{s:d,s:d,s:d,s:d,s:d,s:d},s:N,s:N,s:N,s:N,s:N,s:N,s:{s:l,s:l,s:l,s:l,s:d,s:d,"
      "s:s,s:d}}",
      "samples", (Py_ssize_t)n, "dt", jn_ride_report_dt(rep), "comfort", "rms", c->rms, "aw", c->aw,
      "vdv", c->vdv, "peak", c->peak, "crest", c->crest, "duration", c->duration, "suspensions",
      list_of(jn_ride_report_n_travel(rep), travel_item, rep), "tyres",
      list_of(jn_ride_report_n_wheels(rep), tyre_item, rep), "warnings",
      list_of(jn_ride_report_n_warnings(rep), warning_item, rep), "t",
      doubles(jn_ride_report_t(rep), n), "a", doubles(jn_ride_report_accel(rep, 0), n), "a_w",
      doubles(jn_ride_report_accel(rep, 1), n), "stats", "steps", st->steps, "rhs_evals",
      st->rhs_evals, "jac_evals", st->jac_evals, "events", st->events, "t_final", st->t_final,
      "wall_time", st->wall_time, "integrator", jn_integrator_name(st->integrator), "t_stiff",
      st->t_stiff);
}

PyObject *jn_py_ride(PyObject *self, PyObject *args, PyObject *kw) {
  (void)self;
  static char *kwlist[] = {"model", "y0",   "t0",        "t_end",       "dt_out",      "integrator",
                           "rtol",  "atol", "max_steps", "zeno_events", "zeno_window", "h_fixed",
                           "at_x",  "at_y", "road",      "speed",       NULL};
  PyObject *model_o, *y0_o, *road_o = NULL, *r = NULL;
  const char *integ;
  double at_x, at_y, speed = NAN;
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  if (!PyArg_ParseTupleAndKeywords(args, kw, "OOdddsddliddddO|d", kwlist, &model_o, &y0_o, &o.t0,
                                   &o.t_end, &o.dt_out, &integ, &o.rtol, &o.atol, &o.max_steps,
                                   &o.zeno_events, &o.zeno_window, &o.h_fixed, &at_x, &at_y,
                                   &road_o, &speed))
    return NULL;
  jn_py_model *pm = jn_py_model_check(model_o);
  if (!pm) return NULL;
  if (jn_integrator_from_name(integ, &o.integrator) != JN_OK)
    return PyErr_Format(jn_py_input_error, "integrator %s: unknown", integ);
  /* the Python layer's checks, again: a typo must neither fill memory nor run for ever */
  if (!(o.t_end > o.t0) || !(o.dt_out > 0) || !((o.t_end - o.t0) / o.dt_out <= 5e7))
    return PyErr_Format(jn_py_input_error, "ride: expected t0 < t_end and at most 5e7 samples");
  jn_py_inputs in;
  if (jn_py_inputs_get(road_o, speed, NULL, &in) < 0) return NULL;
  int n = pm->ndof, status;
  double *y0 = calloc(2 * (size_t)n + 1, sizeof *y0), *row = calloc((size_t)n, sizeof *row),
         *g = calloc((size_t)n, sizeof *g), *stops = NULL;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *mech = NULL;
  jn_road *road = NULL;
  jn_ride_report *rep = NULL;
  if (!y0 || !row || !g || !ctx) {
    PyErr_NoMemory();
    goto cleanup;
  }
  if (jn_py_doubles(y0_o, pm->n_states, "ic", y0) != 0) goto cleanup;
  if ((status = jn_model_body_point(pm->model, at_x, at_y, row)) != JN_OK) {
    /* the model reports into the context it was loaded in (read with the GIL held);
     * PyErr_Format has no %g */
    char msg[640];
    snprintf(msg, sizeof msg, "at=(%g, %g): %s", at_x, at_y, jn_ctx_errmsg(pm->ctx));
    PyErr_SetString(jn_py_error_type(status), msg);
    goto cleanup;
  }
  jn_model_gravity(pm->model, g);
  Py_BEGIN_ALLOW_THREADS;
  status = jn_py_drive(ctx, pm->model, &in, o.t0, o.t_end, &mech, &road, &stops, &o.n_stop_times);
  o.stop_times = stops;
  if (status == JN_OK && !road)
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "ride: no road: give road=SPEC (and speed=V), or a model file with a [road] "
                     "section");
  if (status == JN_OK) status = jn_ride_run(ctx, mech, &o, y0, row, g, &rep);
  Py_END_ALLOW_THREADS;
  if (status != JN_OK) {
    jn_py_fail(ctx, status);
    goto cleanup;
  }
  r = ride_dict(rep);
cleanup:
  jn_py_inputs_free(&in);
  jn_ride_report_free(rep);
  jn_mech_free(mech);
  jn_road_free(road);
  if (ctx) jn_dealloc(ctx, stops);
  jn_ctx_free(ctx);
  free(y0);
  free(row);
  free(g);
  return r;
}

/* ---- frequency-response curves ----------------------------------------------------------- */

/* The columns of a curve: per point the parameters, the measure, the largest |multiplier| and
 * stability, and per point and state the peak-to-peak, the orbit's state at t = 0 and the
 * multipliers (NAN where the linear method has none). */
typedef struct {
  npy_intp n, dim;
  double *freq, *famp, *amp, *fmax, *ptp, *y0, *mu_re, *mu_im;
  npy_bool *stable;
} curve_cols;

static int cols_alloc(curve_cols *c, npy_intp n, npy_intp dim) {
  size_t m = (size_t)(n ? n : 1), md = m * (size_t)(dim ? dim : 1);
  c->n = n, c->dim = dim;
  c->freq = malloc(m * sizeof(double)), c->famp = malloc(m * sizeof(double));
  c->amp = malloc(m * sizeof(double)), c->fmax = malloc(m * sizeof(double));
  c->ptp = malloc(md * sizeof(double)), c->y0 = malloc(md * sizeof(double));
  c->mu_re = malloc(md * sizeof(double)), c->mu_im = malloc(md * sizeof(double));
  c->stable = malloc(m);
  return c->freq && c->famp && c->amp && c->fmax && c->ptp && c->y0 && c->mu_re && c->mu_im &&
                 c->stable
             ? 0
             : -1;
}

static void cols_free(curve_cols *c) {
  double **d[] = {&c->freq, &c->famp, &c->amp, &c->fmax, &c->ptp, &c->y0, &c->mu_re, &c->mu_im};
  for (size_t i = 0; i < sizeof d / sizeof *d; i++) {
    free(*d[i]);
    *d[i] = NULL;
  }
  free(c->stable);
  c->stable = NULL;
}

/* The shooting curve's columns. */
static void cols_of_curve(curve_cols *c, const jn_frc *curve) {
  for (npy_intp i = 0; i < c->n; i++) {
    int k = (int)i;
    c->freq[i] = jn_frc_frequency(curve, k);
    c->famp[i] = jn_frc_forcing_amplitude(curve, k);
    c->amp[i] = jn_frc_amplitude(curve, k);
    c->fmax[i] = jn_frc_floquet_max(curve, k);
    c->stable[i] = (npy_bool)(jn_frc_stable(curve, k) != 0);
    memcpy(c->ptp + i * c->dim, jn_frc_peak_to_peak(curve, k), (size_t)c->dim * sizeof(double));
    memcpy(c->y0 + i * c->dim, jn_frc_y0(curve, k), (size_t)c->dim * sizeof(double));
    for (npy_intp j = 0; j < c->dim; j++)
      jn_frc_multiplier(curve, k, (int)j, c->mu_re + i * c->dim + j, c->mu_im + i * c->dim + j);
  }
}

/* The linearised twin's exact response at n points from x0 to x1 of the parameter, as `jounce
 * frc --method linear` has it: stable, no multipliers, the state's complex amplitude Y with
 * ptp 2|Y| and RMS |Y| / sqrt 2 of the measured state. */
static int cols_linear(jn_ctx *ctx, curve_cols *c, const jn_mech *m, const jn_forcing *f0,
                       int by_freq, double x0, double x1, int coord, int rms) {
  int status = JN_OK;
  double *re = malloc((size_t)c->dim * 2 * sizeof *re), *im = re ? re + c->dim : NULL;
  if (!re) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  for (npy_intp i = 0; i < c->n && status == JN_OK; i++) {
    jn_forcing f = *f0;
    double x = x0 + (x1 - x0) * (double)i / (double)(c->n - 1);
    if (by_freq)
      f.frequency = x;
    else
      f.amplitude = x;
    if ((status = jn_frc_linear(ctx, m, &f, re, im)) != JN_OK) break;
    for (npy_intp k = 0; k < c->dim; k++) {
      c->ptp[i * c->dim + k] = 2 * hypot(re[k], im[k]);
      c->y0[i * c->dim + k] = c->mu_re[i * c->dim + k] = c->mu_im[i * c->dim + k] = NAN;
    }
    c->freq[i] = f.frequency;
    c->famp[i] = f.amplitude;
    c->amp[i] = rms ? hypot(re[coord], im[coord]) / sqrt(2.0) : c->ptp[i * c->dim + coord];
    c->fmax[i] = NAN;
    c->stable[i] = 1;
  }
  free(re);
  return status;
}

static PyObject *bif_item(const void *src, int i) {
  jn_bif_kind kind;
  double fr, fa, am;
  int after;
  jn_frc_bifurcation(src, i, &kind, &fr, &fa, &am, &after);
  return Py_BuildValue("{s:s,s:d,s:d,s:d,s:i}", "kind", jn_bif_name(kind), "frequency_hz", fr,
                       "forcing_amplitude", fa, "amplitude", am, "after_point", after);
}

/* The columns as arrays (the buffers pass to them). */
static PyObject *cols_dict(curve_cols *c, PyObject *bifs, const char *stop) {
  npy_intp dims[2] = {c->n, c->dim};
  PyObject *mu = NULL;
  PyArrayObject *re = (PyArrayObject *)jn_py_array_own(c->mu_re, 2, dims, NPY_DOUBLE);
  c->mu_re = NULL;
  PyArrayObject *im = (PyArrayObject *)jn_py_array_own(c->mu_im, 2, dims, NPY_DOUBLE);
  c->mu_im = NULL;
  if (re && im) { /* multipliers = re + 1j im, one complex array */
    mu = PyArray_Zeros(2, dims, PyArray_DescrFromType(NPY_CDOUBLE), 0);
    for (npy_intp k = 0; mu && k < c->n * c->dim; k++) {
      npy_cdouble *z = (npy_cdouble *)PyArray_DATA((PyArrayObject *)mu) + k;
      z->real = ((double *)PyArray_DATA(re))[k];
      z->imag = ((double *)PyArray_DATA(im))[k];
    }
  }
  Py_XDECREF(re);
  Py_XDECREF(im);
  PyObject *stable = jn_py_array_own(c->stable, 1, dims, NPY_BOOL);
  c->stable = NULL;
  PyObject *d = Py_BuildValue("{s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:s}", "frequency_hz",
                              jn_py_array_own(c->freq, 1, dims, NPY_DOUBLE), "forcing_amplitude",
                              jn_py_array_own(c->famp, 1, dims, NPY_DOUBLE), "amplitude",
                              jn_py_array_own(c->amp, 1, dims, NPY_DOUBLE), "floquet_max",
                              jn_py_array_own(c->fmax, 1, dims, NPY_DOUBLE), "stable", stable,
                              "peak_to_peak", jn_py_array_own(c->ptp, 2, dims, NPY_DOUBLE), "y0",
                              jn_py_array_own(c->y0, 2, dims, NPY_DOUBLE), "multipliers", mu,
                              "bifurcations", bifs, "stop", stop);
  c->freq = c->famp = c->amp = c->fmax = c->ptp = c->y0 = NULL;
  return d;
}

/* A continued curve from `start` and its columns. */
static int curve_cols_of(jn_ctx *ctx, const jn_frc_opts *o, const jn_mech *m, const jn_forcing *f,
                         int start, int seed_periods, jn_frc **curve, curve_cols *c) {
  int status = jn_frc_create_start(ctx, m, f, o, (jn_frc_start)start, seed_periods, curve, NULL);
  if (status == JN_OK && cols_alloc(c, jn_frc_n_points(*curve), jn_frc_dim(*curve)))
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  if (status == JN_OK) cols_of_curve(c, *curve);
  return status;
}

static PyObject *opt_number(int present, double v) {
  return present ? PyFloat_FromDouble(v) : Py_NewRef(Py_None);
}

/* The ROM's error against shooting as the "rom" object of `jounce frc --method rom --json`
 * (None where the JSON leaves a key out: no point compared). */
static PyObject *error_dict(const jn_fig_curve_error *e, const char *stop, int nnm, int order) {
  return Py_BuildValue("{s:s,s:i,s:i,s:i,s:N,s:N,s:N,s:N}", "stop", stop, "nnm", nnm, "order",
                       order, "points_compared", e->compared, "worst_relative_error",
                       opt_number(e->compared, e->worst), "worst_at",
                       opt_number(e->compared, e->at), "worst_relative_error_resonance",
                       opt_number(e->compared_near, e->near), "worst_resonance_at",
                       opt_number(e->compared_near, e->at_near));
}

PyObject *jn_py_frc(PyObject *self, PyObject *args, PyObject *kw) {
  (void)self;
  static char *kwlist[] = {"model",  "force",  "amplitude", "speed",        "by_freq",    "x0",
                           "x1",     "fixed",  "linear",    "period",       "coord",      "rms",
                           "points", "ds_max", "rtol",      "atol",         "integrator", "rom",
                           "nnm",    "order",  "start",     "seed_periods", NULL};
  PyObject *model_o, *force_o, *r = NULL;
  const char *integ;
  jn_forcing f = {JN_FORCING_ROAD, 0.0, 1.0, 0, 0.0};
  double x0, x1, fixed, ds_max, rtol, atol;
  int by_freq, linear, period, coord, rms, points, rom = 0, start = 0, seed_periods = 0;
  jn_frc_rom_opts ro;
  jn_frc_rom_opts_default(&ro);
  if (!PyArg_ParseTupleAndKeywords(args, kw, "OOddpdddpiipidddz|piiii", kwlist, &model_o, &force_o,
                                   &f.amplitude, &f.speed, &by_freq, &x0, &x1, &fixed, &linear,
                                   &period, &coord, &rms, &points, &ds_max, &rtol, &atol, &integ,
                                   &rom, &ro.nnm, &ro.order, &start, &seed_periods))
    return NULL;
  jn_py_model *pm = jn_py_model_check(model_o);
  if (!pm) return NULL;
  if (coord < 0 || coord >= pm->n_states || period < 1 || points < 0 || ro.nnm < 1 ||
      ro.order < 1 || ro.order > JN_NNM_MAX_ORDER || (rom && linear) || start < 0 ||
      start > JN_FRC_START_PD || (start && (rom || linear)) || seed_periods < 0 ||
      seed_periods > 1000000 ||
      !(isfinite(x0) && isfinite(x1) && isfinite(fixed) && isfinite(f.amplitude)))
    return PyErr_Format(jn_py_input_error, "frc: arguments out of range");
  jn_frc_opts o;
  jn_frc_opts_default(&o);
  if (integ && jn_integrator_from_name(integ, &o.shoot.integrator) != JN_OK)
    return PyErr_Format(jn_py_input_error, "integrator %s: unknown", integ);
  const char *force = NULL;
  if (force_o != Py_None && !(force = jn_py_text(force_o)))
    return PyErr_Format(jn_py_input_error, "force: not a string without NUL characters");
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_frc *curve = NULL, *rcurve = NULL;
  curve_cols c = {0}, rc = {0};
  jn_fig_curve_error err;
  int status = JN_OK;
  if (!ctx) return PyErr_NoMemory();
  const jn_mech *m = jn_model_mech(pm->model);
  if (force) { /* the spec's frequency is --freq's, its amplitude the forcing's */
    double ph, fr;
    f.kind = JN_FORCING_MASS;
    status = jn_mech_parse_force(ctx, m, "", force, 1, &f.coord, &f.amplitude, &fr, &ph);
    if (status == JN_OK && ph != 0.0)
      status =
          jn_fail(ctx, JN_ERR_INPUT, "force %s: frc takes no phase (the orbit has its own)", force);
  }
  if (status != JN_OK) {
    jn_py_fail(ctx, status);
    goto cleanup;
  }
  f.frequency = by_freq ? x0 : fixed;
  if (!by_freq) f.amplitude = x0;
  o.param = by_freq ? JN_FRC_FREQUENCY : JN_FRC_AMPLITUDE;
  o.from = x0, o.to = x1, o.period = period, o.coord = coord;
  o.measure = rms ? JN_FRC_RMS : JN_FRC_PEAK_TO_PEAK;
  if (points > 0) o.max_points = points;
  if (ds_max > 0) o.ds_max = ds_max;
  o.shoot.rtol = rtol, o.shoot.atol = atol;
  Py_BEGIN_ALLOW_THREADS;
  if (linear) {
    status = cols_alloc(&c, points > 0 ? points : 400, 2 * jn_mech_ndof(m))
                 ? jn_fail(ctx, JN_ERR_NOMEM, "out of memory")
                 : cols_linear(ctx, &c, m, &f, by_freq, x0, x1, coord, rms);
  } else {
    /* the ROM first, as the command line: a model it refuses is refused before the long
     * shooting run */
    if (rom) status = jn_frc_rom_create(ctx, m, &f, &o, &ro, &rcurve);
    if (status == JN_OK) status = curve_cols_of(ctx, &o, m, &f, start, seed_periods, &curve, &c);
    if (status == JN_OK && rom) {
      if (cols_alloc(&rc, jn_frc_n_points(rcurve), jn_frc_dim(rcurve)))
        status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
      else
        cols_of_curve(&rc, rcurve);
      jn_fig_curve_compare(curve, rcurve, o.param, &err);
    }
  }
  Py_END_ALLOW_THREADS;
  if (status != JN_OK) {
    jn_py_fail(ctx, status);
    goto cleanup;
  }
  PyObject *bifs = list_of(curve ? jn_frc_n_bifurcations(curve) : 0, bif_item, curve);
  if (bifs) r = cols_dict(&c, bifs, curve ? jn_frc_stop(curve) : "");
  if (r && rom) { /* the ROM's curve and its error against shooting beside the shooting curve */
    PyObject *rb = list_of(jn_frc_n_bifurcations(rcurve), bif_item, rcurve);
    PyObject *rd = rb ? cols_dict(&rc, rb, jn_frc_stop(rcurve)) : NULL;
    PyObject *e = rd ? error_dict(&err, jn_frc_stop(rcurve), ro.nnm, ro.order) : NULL;
    if (!e || PyDict_SetItemString(r, "rom", rd) < 0 || PyDict_SetItemString(r, "rom_error", e))
      Py_CLEAR(r);
    Py_XDECREF(rd);
    Py_XDECREF(e);
  }
cleanup:
  cols_free(&c);
  cols_free(&rc);
  jn_frc_free(curve);
  jn_frc_free(rcurve);
  jn_ctx_free(ctx);
  return r;
}
