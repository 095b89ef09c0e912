/* The jobs a sweep runs per case, each turning one combination of inputs into one row of
 * scalar results: `simulate` (events, final state norm, max |x| per coordinate, steps),
 * `settle` (time-to-settle after the switches, cli/settle_summary.c) and `ride` (the ride
 * figures of jn_ride_run), each with the number of its run's warnings (jn_sim_warning), which
 * the sweep's summary counts, `transmissibility` (the peaks of the linearised twin's exact
 * response to a sine road: no run, no warnings), `skeleton` (the backbone of an NNM by
 * shooting, at the amplitude amp) and `nnm` (an NNM of a branch and its accuracy at amp).
 * Each case gets its own context, model, road and simulator, so cases run in any thread. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli/branch.h"
#include "cli/settle_cli.h"
#include "cli/sweep.h"

/* The model and initial state of one case: the base --set / --ic plus the swept ones. */
typedef struct {
  jn_ctx *ctx;
  jn_model *model;
  cli_road road;       /* the case's road (--road, --speed, a swept speed, or [road]) */
  const jn_mech *mech; /* the model's mechanical form, or its copy on the road */
  jn_system *sys;
  double *y0;
  const char **sets, **ics;
  char **owned;
  int n_owned;
} case_setup;

static void case_free(case_setup *c) {
  for (int i = 0; i < c->n_owned; i++)
    free(c->owned[i]);
  free(c->owned);
  free((void *)c->sets);
  free((void *)c->ics);
  free(c->y0);
  jn_system_free(c->sys);
  cli_road_free(c->ctx, &c->road);
  jn_model_free(c->model);
  jn_ctx_free(c->ctx);
}

static int case_build(const sweep_args *a, const double *values, case_setup *c, char *err,
                      size_t errcap) {
  int status = JN_ERR_NOMEM;
  memset(c, 0, sizeof *c);
  cli_model_args m = a->base;
  m.model = a->model;
  int n_sets = m.n_sets, n_ics = m.n_ics;
  c->ctx = jn_ctx_create(NULL);
  c->sets = calloc((size_t)(n_sets + a->n_axes + 1), sizeof *c->sets);
  c->ics = calloc((size_t)(n_ics + a->n_axes + 1), sizeof *c->ics);
  c->owned = calloc((size_t)a->n_axes + 1, sizeof *c->owned);
  if (!c->ctx || !c->sets || !c->ics || !c->owned) goto fail;
  if (n_sets) memcpy((void *)c->sets, m.sets, (size_t)n_sets * sizeof *c->sets);
  if (n_ics) memcpy((void *)c->ics, m.ics, (size_t)n_ics * sizeof *c->ics);
  for (int k = 0; k < a->n_axes; k++) {
    const char *key = a->axes[k].key;
    int is_set = strncmp(key, "set.", 4) == 0, is_ic = strncmp(key, "ic.", 3) == 0;
    if (!is_set && !is_ic) continue;
    char *s = malloc(strlen(key) + 32);
    if (!s) goto fail;
    sprintf(s, "%s=%.17g", key + (is_set ? 4 : 3), values[k]);
    c->owned[c->n_owned++] = s;
    if (is_set)
      c->sets[n_sets++] = s;
    else
      c->ics[n_ics++] = s;
  }
  m.sets = c->sets, m.n_sets = n_sets, m.ics = c->ics, m.n_ics = n_ics;
  c->road.specs = a->road.specs, c->road.n_specs = a->road.n_specs;
  c->road.speed = a->road.speed, c->road.speed_given = a->road.speed_given;
  for (int k = 0; k < a->n_axes; k++)
    if (strcmp(a->axes[k].key, "speed") == 0) c->road.speed = values[k], c->road.speed_given = 1;
  if ((status = cli_load_model(c->ctx, &m, &c->model)) ||
      (status = cli_road_setup(c->ctx, &c->road, c->model, a->opts.t0, a->opts.t_end, &c->mech)) ||
      (status = jn_mech_system(c->ctx, c->mech, 0, &c->sys)))
    goto fail;
  c->y0 = calloc((size_t)jn_system_get_desc(c->sys)->n, sizeof *c->y0);
  if (!c->y0) {
    status = jn_fail(c->ctx, JN_ERR_NOMEM, "out of memory");
    goto fail;
  }
  if ((status = cli_initial_state(c->ctx, c->model, c->sys, &m, c->y0))) goto fail;
  return JN_OK;

fail:
  snprintf(err, errcap, "%s", c->ctx ? jn_ctx_errmsg(c->ctx) : "out of memory");
  if (status == JN_OK) status = JN_ERR_NOMEM;
  return status;
}

/* --branch against the case's model (cli/branch.h: any width); without one, b->text is NULL
 * and nothing is resolved. The caller frees b, whatever the status. */
static int case_branch(const sweep_args *a, const case_setup *c, cli_branch *b, char *err,
                       size_t errcap) {
  memset(b, 0, sizeof *b);
  b->text = a->branch;
  if (!a->branch) return JN_OK;
  int status = cli_branch_resolve(c->ctx, c->mech, b);
  if (status != JN_OK) snprintf(err, errcap, "%s", jn_ctx_errmsg(c->ctx));
  return status;
}

/* ---- simulate ------------------------------------------------------------------------- */

typedef struct {
  int n;
  double *max_abs;
} sim_obs;

static int track_max(double t, const double *y, int branch, int kind, void *ud) {
  (void)t, (void)branch, (void)kind;
  sim_obs *o = ud;
  for (int i = 0; i < o->n; i++)
    if (fabs(y[i]) > o->max_abs[i]) o->max_abs[i] = fabs(y[i]);
  return 0;
}

/* The header needs the model: the first of the first few cases that builds gives it, and the
 * resolved model for the journal's signature. When none builds, the inputs are wrong for
 * every case: a bad input. On success the caller frees c. */
static int prepare_first(const sweep_args *a, case_setup *c, sweep_text *model_ini, char *err,
                         size_t errcap) {
  double *values = calloc((size_t)a->n_axes + 1, sizeof *values);
  int status = JN_ERR_NOMEM;
  char first_err[1024] = "";
  for (long i = 0; values && i < a->n_cases && i < 16; i++) {
    sweep_case_values(a, i, values);
    err[0] = '\0';
    if ((status = case_build(a, values, c, err, errcap)) == JN_OK) break;
    if (i == 0) snprintf(first_err, sizeof first_err, "%s", err);
    case_free(c);
  }
  free(values);
  if (status != JN_OK) {
    snprintf(err, errcap, "%s", first_err[0] ? first_err : "out of memory");
    return status;
  }
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  if (!f || jn_model_write_ini(c->model, f) != JN_OK) status = JN_ERR_NOMEM;
  if (f && fclose(f) != 0) status = JN_ERR_NOMEM;
  if (status == JN_OK) sweep_text_printf(model_ini, "%s", text);
  free(text);
  if (status != JN_OK) {
    snprintf(err, errcap, "out of memory");
    case_free(c);
  }
  return status;
}

static int simulate_prepare(const sweep_args *a, sweep_text *header, sweep_text *model_ini,
                            char *err, size_t errcap) {
  case_setup c;
  int status = prepare_first(a, &c, model_ini, err, errcap);
  if (status != JN_OK) return status;
  const jn_mech *m = jn_model_mech(c.model);
  sweep_text_printf(header, "events,final_state_norm");
  for (int i = 0; i < jn_mech_ndof(m); i++)
    sweep_text_printf(header, ",max_abs_%s", jn_mech_coord_name(m, i));
  sweep_text_printf(header, ",steps,warnings%s", a->timing ? ",wall_time" : "");
  case_free(&c);
  return JN_OK;
}

static int simulate_run(const sweep_args *a, const double *values, sweep_text *row, char *err,
                        size_t errcap) {
  case_setup c;
  jn_sim *sim = NULL;
  int status = case_build(a, values, &c, err, errcap);
  if (status != JN_OK) goto cleanup;
  const jn_system_desc *d = jn_system_get_desc(c.sys);
  int ndof = jn_mech_ndof(c.mech);
  jn_sim_opts o = a->opts;
  cli_road_opts(&c.road, &o);
  double *y = calloc((size_t)d->n, sizeof *y), *mx = calloc((size_t)d->n, sizeof *mx);
  sim_obs obs = {ndof, mx};
  if (!y || !mx) {
    status = JN_ERR_NOMEM;
    snprintf(err, errcap, "out of memory");
  } else if ((status = jn_sim_create(c.ctx, c.sys, &o, &sim)) == JN_OK) {
    jn_sim_set_output(sim, track_max, &obs);
    status = jn_sim_run(sim, c.y0, y, NULL);
  }
  if (status != JN_OK && !err[0]) snprintf(err, errcap, "%s", jn_ctx_errmsg(c.ctx));
  if (status == JN_OK) {
    const jn_sim_stats *st = jn_sim_get_stats(sim);
    double norm = 0.0;
    for (int i = 0; i < d->n; i++)
      norm += y[i] * y[i];
    sweep_text_printf(row, "%ld,%.12g", st->events, sqrt(norm));
    for (int i = 0; i < ndof; i++)
      sweep_text_printf(row, ",%.12g", mx[i]);
    sweep_text_printf(row, ",%ld,%d", st->steps, jn_sim_n_warnings(sim));
    if (a->timing) sweep_text_printf(row, ",%.6f", st->wall_time);
  }
  free(y);
  free(mx);

cleanup:
  jn_sim_free(sim);
  case_free(&c);
  return status;
}

/* ---- settle --------------------------------------------------------------------------- */

/* A job whose result columns are fixed: the model must build for some case, as for
 * simulate. */
static int fixed_prepare(const sweep_args *a, const char *columns, sweep_text *header,
                         sweep_text *model_ini, char *err, size_t errcap) {
  case_setup c;
  cli_branch b;
  int status = prepare_first(a, &c, model_ini, err, errcap);
  if (status != JN_OK) return status;
  status = case_branch(a, &c, &b, err, errcap); /* a bad --branch fails every case: exit 2 */
  cli_branch_free(&b);
  case_free(&c);
  sweep_text_printf(header, "%s%s", columns, a->timing ? ",wall_time" : "");
  return status;
}

static int settle_prepare(const sweep_args *a, sweep_text *header, sweep_text *model_ini, char *err,
                          size_t errcap) {
  return fixed_prepare(a, SETTLE_ROW_HEADER, header, model_ini, err, errcap);
}

static double wall_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int settle_run(const sweep_args *a, const double *values, sweep_text *row, char *err,
                      size_t errcap) {
  case_setup c;
  cli_branch b = {0};
  int status = case_build(a, values, &c, err, errcap);
  if (status == JN_OK) status = case_branch(a, &c, &b, err, errcap);
  if (status == JN_OK) {
    jn_settle_opts o;
    jn_settle_opts_default(&o);
    o.nnm = a->nnm;
    o.order = a->order;
    o.tol = a->tol;
    o.branch = b.text ? b.branch : -1; /* the int form where it fits, else the bits */
    o.branch_bits = b.text && b.branch < 0 ? b.bits : NULL;
    o.amp = a->amp;
    o.sim = a->opts;
    cli_road_opts(&c.road, &o.sim);
    for (int k = 0; k < a->n_axes; k++)
      if (strcmp(a->axes[k].key, "amp") == 0) o.amp = values[k];
    double t0 = wall_now();
    char buf[SETTLE_ROW_MAX];
    status = settle_row(c.ctx, c.mech, &o, buf, sizeof buf);
    if (status != JN_OK)
      snprintf(err, errcap, "%s", jn_ctx_errmsg(c.ctx));
    else
      sweep_text_printf(row, "%s", buf);
    if (status == JN_OK && a->timing) sweep_text_printf(row, ",%.6f", wall_now() - t0);
  }
  cli_branch_free(&b);
  case_free(&c);
  return status;
}

/* ---- transmissibility ------------------------------------------------------------------- */

/* The linearised twin's transmissibility peaks from a sine road (jn_fig_transmissibility):
 * exact, so no integration. */
static int tr_prepare(const sweep_args *a, sweep_text *header, sweep_text *model_ini, char *err,
                      size_t errcap) {
  case_setup c;
  int status = prepare_first(a, &c, model_ini, err, errcap);
  if (status != JN_OK) return status;
  const jn_mech *m = jn_model_mech(c.model);
  if (jn_mech_n_road_elements(m) == 0) {
    snprintf(err, errcap,
             "--job transmissibility: the model has no element on the road (a network says "
             "between = MASS road)");
    case_free(&c);
    return JN_ERR_INPUT;
  }
  for (int i = 0; i < jn_mech_ndof(m); i++)
    sweep_text_printf(header, "%speak_%s,peak_hz_%s", i ? "," : "", jn_mech_coord_name(m, i),
                      jn_mech_coord_name(m, i));
  if (a->timing) sweep_text_printf(header, ",wall_time");
  case_free(&c);
  return JN_OK;
}

static int tr_run(const sweep_args *a, const double *values, sweep_text *row, char *err,
                  size_t errcap) {
  case_setup c;
  int status = case_build(a, values, &c, err, errcap);
  double t0 = wall_now(), *peak = NULL;
  if (status != JN_OK) goto cleanup;
  const jn_mech *m = jn_model_mech(c.model);
  int n = jn_mech_ndof(m);
  if (!(peak = calloc(2 * (size_t)n, sizeof *peak))) {
    status = JN_ERR_NOMEM;
    snprintf(err, errcap, "out of memory");
    goto cleanup;
  }
  if ((status = jn_fig_transmissibility(c.ctx, m, peak, peak + n)) != JN_OK) {
    snprintf(err, errcap, "%s", jn_ctx_errmsg(c.ctx));
    goto cleanup;
  }
  for (int i = 0; i < n; i++)
    sweep_text_printf(row, "%s%.12g,%.12g", i ? "," : "", peak[i], peak[n + i]);
  if (a->timing) sweep_text_printf(row, ",%.6f", wall_now() - t0);

cleanup:
  free(peak);
  case_free(&c);
  return status;
}

/* ---- ride ----------------------------------------------------------------------------- */

static int ride_prepare(const sweep_args *a, sweep_text *header, sweep_text *model_ini, char *err,
                        size_t errcap) {
  case_setup c;
  int status = prepare_first(a, &c, model_ini, err, errcap);
  if (status != JN_OK) return status;
  int road = jn_mech_road(c.mech) != NULL;
  case_free(&c);
  if (!road) {
    snprintf(err, errcap,
             "ride: no road: give --road SPEC (and --speed V), or a model file "
             "with a [road] section");
    return JN_ERR_INPUT;
  }
  sweep_text_printf(header,
                    "aw,rms,vdv,peak,crest,max_working_space,max_load_ratio,"
                    "max_off_fraction,warnings%s",
                    a->timing ? ",wall_time" : "");
  return JN_OK;
}

/* jounce ride's figures at the body's centre (coordinate 0: x1, or the full car's z), the
 * largest working space over the suspensions and the worst tyre. */
static int ride_run(const sweep_args *a, const double *values, sweep_text *row, char *err,
                    size_t errcap) {
  case_setup c;
  jn_ride_report *rep = NULL;
  double *g = NULL;
  int status = case_build(a, values, &c, err, errcap);
  if (status != JN_OK) goto cleanup;
  if (!jn_mech_road(c.mech)) {
    status = JN_ERR_INPUT;
    snprintf(err, errcap,
             "ride: no road: give --road SPEC (and --speed V), or a model file "
             "with a [road] section");
    goto cleanup;
  }
  jn_sim_opts o = a->opts;
  cli_road_opts(&c.road, &o);
  if (!(g = calloc((size_t)jn_mech_ndof(c.mech), sizeof *g))) {
    status = JN_ERR_NOMEM;
    snprintf(err, errcap, "out of memory");
    goto cleanup;
  }
  jn_model_gravity(c.model, g);
  if ((status = jn_ride_run(c.ctx, c.mech, &o, c.y0, NULL, g, &rep)) != JN_OK) {
    snprintf(err, errcap, "%s", jn_ctx_errmsg(c.ctx));
    goto cleanup;
  }
  const jn_ride_comfort *cf = jn_ride_report_comfort(rep);
  double ws = 0.0, ratio = 0.0, off = 0.0;
  for (int i = 0; i < jn_ride_report_n_travel(rep); i++)
    ws = fmax(ws, jn_ride_report_travel(rep, i, NULL)->max_abs);
  for (int i = 0; i < jn_ride_report_n_wheels(rep); i++) {
    const jn_ride_wheel *w = jn_ride_report_wheel(rep, i, NULL, NULL);
    ratio = fmax(ratio, w->rms_ratio);
    off = fmax(off, w->off_fraction);
  }
  sweep_text_printf(row, "%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%d", cf->aw, cf->rms,
                    cf->vdv, cf->peak, cf->crest, ws, ratio, off, jn_ride_report_n_warnings(rep));
  if (a->timing) sweep_text_printf(row, ",%.6f", jn_ride_report_stats(rep)->wall_time);
cleanup:
  jn_ride_report_free(rep);
  free(g);
  case_free(&c);
  return status;
}

/* ---- skeleton ------------------------------------------------------------------------- */

/* The amplitude of a case: --amp, or its swept bare key. */
static double case_amp(const sweep_args *a, const double *values) {
  double amp = a->amp;
  for (int k = 0; k < a->n_axes; k++)
    if (strcmp(a->axes[k].key, "amp") == 0) amp = values[k];
  return amp;
}

static int skel_prepare(const sweep_args *a, sweep_text *header, sweep_text *model_ini, char *err,
                        size_t errcap) {
  return fixed_prepare(a, "f_linear_hz,f_hz,relative_shift,floquet_max,n_unstable", header,
                       model_ini, err, errcap);
}

/* NNM --nnm's backbone of the conservative twin by shooting up to amp (jn_fig_skeleton_at:
 * the reference method of jounce skeleton, it follows soft stops). A curve that stops short
 * of amp fails the case with the reason. */
static int skel_run(const sweep_args *a, const double *values, sweep_text *row, char *err,
                    size_t errcap) {
  case_setup c;
  int status = case_build(a, values, &c, err, errcap);
  if (status != JN_OK) goto cleanup;
  jn_fig_skeleton f;
  double t0 = wall_now();
  if ((status = jn_fig_skeleton_at(c.ctx, jn_model_mech(c.model), a->nnm, case_amp(a, values),
                                   a->opts.integrator, a->opts.rtol, a->opts.atol, &f)) != JN_OK) {
    snprintf(err, errcap, "%s", jn_ctx_errmsg(c.ctx));
    goto cleanup;
  }
  sweep_text_printf(row, "%.12g,%.12g,%.12g,%.12g,%d", f.f_linear_hz, f.f_hz, f.relative_shift,
                    f.floquet_max, f.n_unstable);
  if (a->timing) sweep_text_printf(row, ",%.6f", wall_now() - t0);

cleanup:
  case_free(&c);
  return status;
}

/* ---- nnm ------------------------------------------------------------------------------ */

static int nnm_prepare(const sweep_args *a, sweep_text *header, sweep_text *model_ini, char *err,
                       size_t errcap) {
  return fixed_prepare(a, "frequency_hz,zeta,master,residual,drift,max_delta", header, model_ini,
                       err, errcap);
}

/* NNM --nnm of branch --branch (default 0) to --order, over its dominant master, and the
 * accuracy of jounce nnm --check at amp (jn_fig_nnm_at): the invariance residual over the disc
 * and the drift of the branch's flow started on the manifold (m, or rad). */
static int nnm_run(const sweep_args *a, const double *values, sweep_text *row, char *err,
                   size_t errcap) {
  case_setup c;
  cli_branch b = {0};
  int status = case_build(a, values, &c, err, errcap);
  if (status != JN_OK || (status = case_branch(a, &c, &b, err, errcap)) != JN_OK) goto cleanup;
  const jn_mech *m = jn_model_mech(c.model);
  jn_fig_nnm f;
  double t0 = wall_now(), amp = case_amp(a, values);
  if ((status = b.text && b.branch < 0
                    ? jn_fig_nnm_at_bits(c.ctx, m, b.bits, a->nnm, a->order, amp, &f)
                    : jn_fig_nnm_at(c.ctx, m, b.text ? b.branch : 0, a->nnm, a->order, amp, &f)) !=
      JN_OK) {
    snprintf(err, errcap, "%s", jn_ctx_errmsg(c.ctx));
    goto cleanup;
  }
  sweep_text_printf(row, "%.12g,%.12g,%s,%.6g,%.6g,%.6g", f.frequency_hz, f.zeta,
                    jn_mech_coord_name(m, f.master), f.residual, f.drift, f.max_delta);
  if (a->timing) sweep_text_printf(row, ",%.6f", wall_now() - t0);

cleanup:
  cli_branch_free(&b);
  case_free(&c);
  return status;
}

/* Why the jobs without a branch refuse --branch (the binding's jounce.sweep says the same). */
#define RUN_NO_BRANCH "each run starts in the branch its initial state enters"

static const sweep_job jobs[] = {
    {"simulate", "events, final_state_norm, max_abs_<coordinate>..., steps, warnings",
     "final_state_norm", simulate_prepare, simulate_run, NULL, RUN_NO_BRANCH},
    {"settle",
     "initial_branch, n_consistent, n_switches, first_switch_t, first_tau, mean_tau, n_settled, "
     "delta_after_first_switch, max_relative_residual, reliable, warnings",
     "mean_tau", settle_prepare, settle_run, NULL, NULL},
    {"transmissibility",
     "peak_<coordinate>, peak_hz_<coordinate>... (the linearised twin on a sine road, 0.1-50 Hz)",
     "peak_x1", tr_prepare, tr_run, "runs no simulation (the linear response is exact)",
     "its figure is the linearised twin's response, in which each piecewise damper is linear "
     "with the mean of its two branches' coefficients"},
    {"ride", "aw, rms, vdv, peak, crest, max_working_space, max_load_ratio, max_off_fraction", "aw",
     ride_prepare, ride_run, NULL, RUN_NO_BRANCH},
    {"skeleton", "f_linear_hz, f_hz, relative_shift, floquet_max, n_unstable", "f_hz", skel_prepare,
     skel_run, "takes its periods from the orbits (no time span)",
     "its figure is the backbone of the conservative twin, which has no dampers; its orbits "
     "cross the stops' guards as they come"},
    {"nnm", "frequency_hz, zeta, master, residual, drift, max_delta", "residual", nnm_prepare,
     nnm_run, "checks its manifold over 10 periods of the mode (no time span)", NULL},
};

const sweep_job *sweep_find_job(const char *name) {
  for (size_t i = 0; i < sizeof jobs / sizeof jobs[0]; i++)
    if (strcmp(jobs[i].name, name) == 0) return &jobs[i];
  return NULL;
}

const char *sweep_job_names(void) {
  return "simulate, settle, ride, transmissibility, skeleton, nnm";
}
