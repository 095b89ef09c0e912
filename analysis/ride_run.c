/* The ride run (jounce/ride.h): a model driven over its road, sampled on the output grid
 * through jn_outputs (the flow's own accelerations, the deflections and the tyre loads), and
 * the ride figures of the record: comfort at a body point, working space per suspension,
 * road holding per tyre. The sampling step is the grid's, so the series are equally spaced;
 * the switch points the simulator also reports are left out for that reason. */
#include "jounce/ride.h"

#include <math.h>
#include <string.h>

#include "jounce/outputs.h"

struct jn_ride_report {
  jn_ctx *ctx;
  const jn_mech *m;
  jn_outputs *out;
  jn_sim *sim;
  int n, ne, failed; /* failed: a status from the observer, which can only stop the run */
  const double *row;
  double *vals;
  long len, cap;
  double dt;
  double *t, *acc, *acc_w; /* len */
  double *series;          /* len x ne: a suspension's U, a tyre's dynamic load */
  int *tyre;               /* ne: the tyre's index among the loads, or -1 */
  jn_ride_comfort comfort;
  int n_travel, n_wheels;
  int *travel_el, *wheel_el;
  jn_ride_travel *travel;
  jn_ride_wheel *wheel;
  jn_sim_stats stats;
  int n_warnings;
  char **warnings; /* the run's (jn_sim_warning), copied before its simulator goes */
};

static int grow(jn_ride_report *r) {
  long cap = r->cap ? 2 * r->cap : 4096;
  double *t = jn_realloc(r->ctx, r->t, (size_t)cap * sizeof *t);
  if (t) r->t = t;
  double *a = t ? jn_realloc(r->ctx, r->acc, (size_t)cap * sizeof *a) : NULL;
  if (a) r->acc = a;
  double *s = a ? jn_realloc(r->ctx, r->series, (size_t)cap * (size_t)r->ne * sizeof *s) : NULL;
  if (!s) return JN_ERR_NOMEM;
  r->series = s;
  r->cap = cap;
  return JN_OK;
}

/* Grid points only. The quantities are "accel,U,load" in jn_outputs' order: n accelerations,
 * ne deflections, then one load per tyre in element order. */
static int sample(double t, const double *y, int branch, int kind, void *ud) {
  jn_ride_report *r = ud;
  (void)branch;
  if (kind != JN_OUT_GRID) return 0;
  if (r->len == r->cap && (r->failed = grow(r)) != JN_OK) return 1;
  jn_outputs_eval(r->out, t, y, jn_sim_branch_bits(r->sim), kind, r->vals);
  double a = 0.0;
  for (int i = 0; i < r->n; i++)
    a += (r->row ? r->row[i] : (double)(i == 0)) * r->vals[i];
  r->t[r->len] = t;
  r->acc[r->len] = a;
  double *s = r->series + (size_t)r->len * (size_t)r->ne;
  for (int e = 0; e < r->ne; e++)
    s[e] = r->tyre[e] >= 0 ? r->vals[r->n + r->ne + r->tyre[e]] - jn_outputs_static_load(r->out, e)
                           : r->vals[r->n + e];
  r->len++;
  return 0;
}

/* The figures of the record. */
static int figures(jn_ride_report *r) {
  int status;
  long n = r->len;
  /* the grid's last interval is shorter when dt does not divide the run: drop that point */
  if (n > 2 && fabs((r->t[n - 1] - r->t[n - 2]) - r->dt) > 1e-9 * r->dt) n--;
  r->len = n;
  if (n < 2)
    return jn_fail(r->ctx, JN_ERR_INPUT,
                   "ride: %ld sample(s): the run needs a longer t_end or "
                   "a smaller dt_out",
                   n);
  if (!(r->acc_w = jn_calloc(r->ctx, (size_t)n, sizeof *r->acc_w))) return JN_ERR_NOMEM;
  if ((status = jn_ride_comfort_of(r->ctx, r->acc, n, r->dt, &r->comfort)) != JN_OK ||
      (status = jn_ride_weight_wk(r->ctx, r->acc, n, r->dt, r->acc_w)) != JN_OK)
    return status;
  double *col = jn_calloc(r->ctx, (size_t)n, sizeof *col);
  if (!col) return JN_ERR_NOMEM;
  for (int e = 0, it = 0, iw = 0; e < r->ne && status == JN_OK; e++) {
    for (long k = 0; k < n; k++)
      col[k] = r->series[(size_t)k * (size_t)r->ne + (size_t)e];
    if (r->tyre[e] >= 0) {
      r->wheel_el[iw] = e;
      status = jn_ride_wheel_of(r->ctx, col, n, jn_outputs_static_load(r->out, e), &r->wheel[iw++]);
    } else {
      r->travel_el[it] = e;
      status = jn_ride_travel_of(r->ctx, col, n, &r->travel[it++]);
    }
  }
  jn_dealloc(r->ctx, col);
  return status;
}

int jn_ride_run(jn_ctx *ctx, const jn_mech *m, const jn_sim_opts *opts, const double *y0,
                const double *body_row, const double *gravity, jn_ride_report **out) {
  int status = JN_OK;
  jn_system *sys = NULL;
  double *stops = NULL;
  *out = NULL;
  if (!(opts->dt_out > 0))
    return jn_fail(ctx, JN_ERR_INPUT, "ride: the sampling step dt_out = %g must be positive",
                   opts->dt_out);
  jn_ride_report *r = jn_calloc(ctx, 1, sizeof *r);
  if (!r) return JN_ERR_NOMEM;
  r->ctx = ctx;
  r->m = m;
  r->n = jn_mech_ndof(m);
  r->ne = jn_mech_n_elements(m);
  r->row = body_row;
  r->dt = opts->dt_out;
  if ((status = jn_outputs_create(ctx, m, "accel,U,load", gravity, &r->out)) != JN_OK) goto cleanup;
  r->vals = jn_calloc(ctx, (size_t)jn_outputs_n(r->out), sizeof *r->vals);
  r->tyre = jn_calloc(ctx, (size_t)r->ne + 1, sizeof *r->tyre);
  r->travel_el = jn_calloc(ctx, (size_t)r->ne + 1, sizeof *r->travel_el);
  r->wheel_el = jn_calloc(ctx, (size_t)r->ne + 1, sizeof *r->wheel_el);
  r->travel = jn_calloc(ctx, (size_t)r->ne + 1, sizeof *r->travel);
  r->wheel = jn_calloc(ctx, (size_t)r->ne + 1, sizeof *r->wheel);
  if (!r->vals || !r->tyre || !r->travel_el || !r->wheel_el || !r->travel || !r->wheel) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  /* the tyres are the elements with a load column: find them by name */
  for (int e = 0; e < r->ne; e++) {
    r->tyre[e] = -1;
    for (int i = r->n + r->ne; i < jn_outputs_n(r->out); i++)
      if (strcmp(jn_outputs_name(r->out, i) + 5, jn_mech_element_name(m, e)) == 0)
        r->tyre[e] = i - r->n - r->ne;
    if (r->tyre[e] >= 0)
      r->n_wheels++;
    else
      r->n_travel++;
  }
  jn_sim_opts o = *opts;
  if (o.n_stop_times == 0) {
    long ns = 0;
    if ((status = jn_mech_stop_times(m, o.t0, o.t_end, &stops, &ns)) != JN_OK) goto cleanup;
    o.stop_times = stops;
    o.n_stop_times = ns;
  }
  if ((status = jn_mech_system(ctx, m, 0, &sys)) != JN_OK ||
      (status = jn_sim_create(ctx, sys, &o, &r->sim)) != JN_OK)
    goto cleanup;
  jn_sim_set_output(r->sim, sample, r);
  status = jn_sim_run(r->sim, y0, NULL, NULL);
  r->stats = *jn_sim_get_stats(r->sim);
  if (status == JN_OK && jn_sim_n_warnings(r->sim) > 0) {
    int nw = jn_sim_n_warnings(r->sim);
    if (!(r->warnings = jn_calloc(ctx, (size_t)nw, sizeof *r->warnings))) status = JN_ERR_NOMEM;
    for (int i = 0; status == JN_OK && i < nw; i++, r->n_warnings++)
      if (!(r->warnings[i] = jn_strdup(ctx, jn_sim_warning(r->sim, i)))) status = JN_ERR_NOMEM;
  }
  if (r->failed) status = r->failed;
  if (status == JN_OK) status = figures(r);
cleanup:
  jn_sim_free(r->sim);
  r->sim = NULL;
  jn_system_free(sys);
  jn_dealloc(ctx, stops);
  if (status != JN_OK) {
    jn_ride_report_free(r);
    return status;
  }
  *out = r;
  return JN_OK;
}

void jn_ride_report_free(jn_ride_report *r) {
  if (!r) return;
  jn_ctx *ctx = r->ctx;
  jn_outputs_free(r->out);
  jn_dealloc(ctx, r->vals);
  jn_dealloc(ctx, r->t);
  jn_dealloc(ctx, r->acc);
  jn_dealloc(ctx, r->acc_w);
  jn_dealloc(ctx, r->series);
  jn_dealloc(ctx, r->tyre);
  jn_dealloc(ctx, r->travel_el);
  jn_dealloc(ctx, r->wheel_el);
  jn_dealloc(ctx, r->travel);
  jn_dealloc(ctx, r->wheel);
  for (int i = 0; i < r->n_warnings; i++)
    jn_dealloc(ctx, r->warnings[i]);
  jn_dealloc(ctx, r->warnings);
  jn_dealloc(ctx, r);
}

const jn_ride_comfort *jn_ride_report_comfort(const jn_ride_report *r) { return &r->comfort; }
int jn_ride_report_n_travel(const jn_ride_report *r) { return r->n_travel; }
const jn_ride_travel *jn_ride_report_travel(const jn_ride_report *r, int i, const char **name) {
  if (i < 0 || i >= r->n_travel) return NULL;
  if (name) *name = jn_mech_element_name(r->m, r->travel_el[i]);
  return &r->travel[i];
}
int jn_ride_report_n_wheels(const jn_ride_report *r) { return r->n_wheels; }
const jn_ride_wheel *jn_ride_report_wheel(const jn_ride_report *r, int i, const char **name,
                                          double *static_load) {
  if (i < 0 || i >= r->n_wheels) return NULL;
  if (name) *name = jn_mech_element_name(r->m, r->wheel_el[i]);
  if (static_load) *static_load = jn_outputs_static_load(r->out, r->wheel_el[i]);
  return &r->wheel[i];
}
long jn_ride_report_len(const jn_ride_report *r) { return r->len; }
double jn_ride_report_dt(const jn_ride_report *r) { return r->dt; }
const double *jn_ride_report_t(const jn_ride_report *r) { return r->t; }
const double *jn_ride_report_accel(const jn_ride_report *r, int weighted) {
  return weighted ? r->acc_w : r->acc;
}
const jn_sim_stats *jn_ride_report_stats(const jn_ride_report *r) { return &r->stats; }
int jn_ride_report_n_warnings(const jn_ride_report *r) { return r->n_warnings; }
const char *jn_ride_report_warning(const jn_ride_report *r, int i) {
  return i >= 0 && i < r->n_warnings ? r->warnings[i] : NULL;
}
