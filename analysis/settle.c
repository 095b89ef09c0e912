/* Time-to-settle: an observer for the simulator that measures delta (design notes) against the
 * NNM of the active branch at every output point and at every event instant, cuts the run
 * into segments at the switches, and per segment finds the time-to-settle; plus the driver that
 * starts a run on the manifold of a self-consistent branch, and the residual check that says
 * whether the series can resolve delta down to the tolerance at the amplitude the motion
 * reached.
 *
 * Why the Hermite interpolant: the simulator reports the state only on its output grid and at
 * events, so the last crossing of tol lies between two samples. Each sample's rate is the
 * branch's own flow (exact), and the cubic Hermite interpolant through two samples and their
 * rates is accurate to O(h^4), which puts tau to far better than the grid spacing without
 * forcing a step, and lets a peak of delta that rises above tol between two samples below it
 * be found (delta oscillates at the transverse modes' frequencies). The samples are streamed:
 * only the last three and the interval of the latest crossing are kept. */
#include "jounce/settle.h"
#include "jounce/limits.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

typedef struct {
  double t, delta;
  double *y, *f; /* state and its rate in the segment's branch (N values each) */
} sample;

struct jn_settle {
  jn_ctx *ctx;
  jn_nnm_table *table;
  int own_table;
  double tol, merge_window;
  int refine, N;
  jn_delta_fn fn;
  void *ud;
  /* the segments */
  jn_settle_segment *seg;
  int n_seg, cap_seg, open;
  /* the streamed samples of the open segment: ring[0] the latest, ring[1], ring[2] before */
  sample ring[3], ca, cb, tmp;
  int count;          /* samples of the open segment that entered the tau logic */
  int above;          /* the latest sample is above tol */
  int ever_above;     /* some point of the segment is above tol */
  int have_cand;      /* ca, cb bracket the latest crossing down through tol, from cand_lo */
  double cand_lo;     /* a time in [ca.t, cb.t] where delta > tol */
  double *y_m;        /* N values: the manifold point of the latest sample */
  double *block;      /* the storage of the samples and y_m (the ring rotates its pointers) */
  double *branch_amp; /* per branch: the largest |(u, v / w)| reached, -1 if never visited */
  /* a failure inside a callback, reported by jn_settle_finish */
  int cb_status;
  char cb_msg[512];
  /* what jn_settle_run decided */
  int *consistent, n_consistent, initial_branch;
  double t_end;
  jn_sim_stats stats;
  /* the run of jn_settle_run, kept for its warnings (jn_settle_sim) */
  jn_system *run_sys;
  jn_sim *run_sim;
};

int jn_settle_create(jn_ctx *ctx, jn_nnm_table *table, double tol, jn_settle **out) {
  *out = NULL;
  if (!(tol > 0) || !isfinite(tol))
    return jn_fail(ctx, JN_ERR_INPUT, "settle tolerance %g: must be positive", tol);
  int N = 2 * jn_mech_ndof(jn_nnm_table_mech(table)), nb = jn_nnm_table_n_branches(table);
  jn_settle *s = jn_calloc(ctx, 1, sizeof *s);
  if (!s) return JN_ERR_NOMEM;
  s->ctx = ctx;
  s->table = table;
  s->tol = tol;
  s->refine = 1;
  s->merge_window = 1e-9;
  s->N = N;
  s->initial_branch = -1;
  /* one block for the six samples' states and rates and the manifold point */
  double *blk = jn_calloc(ctx, (size_t)(13 * N), sizeof *blk);
  s->branch_amp = jn_calloc(ctx, (size_t)nb, sizeof *s->branch_amp);
  s->consistent = jn_calloc(ctx, (size_t)nb, sizeof *s->consistent);
  if (!blk || !s->branch_amp || !s->consistent) {
    jn_dealloc(ctx, blk);
    jn_settle_free(s);
    return jn_fail(ctx, JN_ERR_NOMEM, "out of memory creating a settle observer");
  }
  sample *all[6] = {&s->ring[0], &s->ring[1], &s->ring[2], &s->ca, &s->cb, &s->tmp};
  for (int i = 0; i < 6; i++) {
    all[i]->y = blk + (size_t)(2 * i) * (size_t)N;
    all[i]->f = blk + (size_t)(2 * i + 1) * (size_t)N;
  }
  s->y_m = blk + (size_t)12 * (size_t)N;
  s->block = blk;
  for (int b = 0; b < nb; b++)
    s->branch_amp[b] = -1.0;
  *out = s;
  return JN_OK;
}

void jn_settle_free(jn_settle *s) {
  if (!s) return;
  jn_ctx *ctx = s->ctx;
  jn_sim_free(s->run_sim); /* before the table: the run's system is of the table's model */
  jn_system_free(s->run_sys);
  jn_dealloc(ctx, s->block);
  jn_dealloc(ctx, s->seg);
  jn_dealloc(ctx, s->branch_amp);
  jn_dealloc(ctx, s->consistent);
  if (s->own_table) jn_nnm_table_free(s->table);
  jn_dealloc(ctx, s);
}

void jn_settle_set_refine(jn_settle *s, int refine) { s->refine = refine != 0; }
void jn_settle_set_merge_window(jn_settle *s, double dt) { s->merge_window = fmax(dt, 0.0); }
void jn_settle_set_sample_fn(jn_settle *s, jn_delta_fn fn, void *ud) {
  s->fn = fn;
  s->ud = ud;
}
int jn_settle_n_segments(const jn_settle *s) { return s->n_seg; }
const jn_settle_segment *jn_settle_segment_at(const jn_settle *s, int i) {
  return i >= 0 && i < s->n_seg ? &s->seg[i] : NULL;
}
double jn_settle_tol(const jn_settle *s) { return s->tol; }
int jn_settle_n_consistent(const jn_settle *s) { return s->n_consistent; }
int jn_settle_consistent_branch(const jn_settle *s, int i) {
  return i >= 0 && i < s->n_consistent ? s->consistent[i] : -1;
}
int jn_settle_initial_branch(const jn_settle *s) { return s->initial_branch; }
double jn_settle_t_end(const jn_settle *s) { return s->t_end; }
jn_nnm_table *jn_settle_table(const jn_settle *s) { return s->table; }
const jn_sim_stats *jn_settle_stats(const jn_settle *s) { return &s->stats; }
const jn_sim *jn_settle_sim(const jn_settle *s) { return s->run_sim; }

/* ---- delta between samples -------------------------------------------------------------- */

/* delta at time t on the cubic Hermite interpolant of samples a and b. */
static double delta_between(const jn_settle *s, const jn_nnm *nn, const sample *a, const sample *b,
                            double t, double *y) {
  double h = b->t - a->t, x = (t - a->t) / h, x2 = x * x, x3 = x2 * x;
  double h00 = 2 * x3 - 3 * x2 + 1, h10 = x3 - 2 * x2 + x, h01 = -2 * x3 + 3 * x2, h11 = x3 - x2;
  for (int c = 0; c < s->N; c++)
    y[c] = h00 * a->y[c] + h10 * h * a->f[c] + h01 * b->y[c] + h11 * h * b->f[c];
  return jn_nnm_deviation(nn, y, NULL);
}

/* The largest delta on [a.t, b.t]: the best of nine points, then golden-section search in the
 * bracket around it (delta is smooth and, over one sample interval, has at most one peak when
 * the grid resolves the transverse oscillation). */
static double peak_between(const jn_settle *s, const jn_nnm *nn, const sample *a, const sample *b,
                           double *t_peak) {
  double *y = s->tmp.y, best = -1.0, tb = a->t;
  const int K = 8;
  for (int k = 0; k <= K; k++) {
    double t = a->t + (b->t - a->t) * k / K, d = delta_between(s, nn, a, b, t, y);
    if (d > best) best = d, tb = t;
  }
  double step = (b->t - a->t) / K, lo = fmax(a->t, tb - step), hi = fmin(b->t, tb + step);
  const double g = 0.6180339887498949;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = delta_between(s, nn, a, b, x1, y), f2 = delta_between(s, nn, a, b, x2, y);
  for (int it = 0; it < 60 && hi - lo > 1e-14 * fmax(1.0, fabs(hi)); it++) {
    if (f1 > f2) {
      hi = x2, x2 = x1, f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = delta_between(s, nn, a, b, x1, y);
    } else {
      lo = x1, x1 = x2, f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = delta_between(s, nn, a, b, x2, y);
    }
  }
  double tm = f1 > f2 ? x1 : x2, fm = fmax(f1, f2);
  if (fm > best) best = fm, tb = tm;
  *t_peak = tb;
  return best;
}

/* The last time in [lo, b.t] where delta falls through tol (delta(lo) > tol >= delta(b)). */
static double last_crossing(const jn_settle *s, const jn_nnm *nn, const sample *a, const sample *b,
                            double lo) {
  double *y = s->tmp.y, step = (b->t - lo) / 8;
  /* the last of eight sub-points that is above tol (lo is): the crossing after it is the
   * last one, when the interval resolves delta's oscillation */
  int k = 7;
  while (k > 0 && !(delta_between(s, nn, a, b, lo + step * k, y) > s->tol))
    k--;
  double hi = fmin(b->t, lo + step * (k + 1));
  lo = lo + step * k;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * fmax(1.0, fabs(hi)); it++) {
    double mid = 0.5 * (lo + hi);
    if (delta_between(s, nn, a, b, mid, y) > s->tol)
      lo = mid;
    else
      hi = mid;
  }
  return hi;
}

static void copy_sample(int N, sample *dst, const sample *src) {
  dst->t = src->t;
  dst->delta = src->delta;
  memcpy(dst->y, src->y, (size_t)N * sizeof *dst->y);
  memcpy(dst->f, src->f, (size_t)N * sizeof *dst->f);
}

static void set_candidate(jn_settle *s, const sample *a, const sample *b, double lo) {
  copy_sample(s->N, &s->ca, a);
  copy_sample(s->N, &s->cb, b);
  s->cand_lo = lo;
  s->have_cand = 1;
  s->ever_above = 1;
}

/* A hidden peak at or around sample `mid` (a local maximum of the samples, below tol but not
 * far): look in (mid, next) first, then (prev, mid); the later one counts. */
static void hidden_peak(jn_settle *s, const jn_nnm *nn, const sample *prev, const sample *mid,
                        const sample *next) {
  double tp;
  if (next && next->t > mid->t && peak_between(s, nn, mid, next, &tp) > s->tol)
    set_candidate(s, mid, next, tp);
  else if (prev && mid->t > prev->t && peak_between(s, nn, prev, mid, &tp) > s->tol)
    set_candidate(s, prev, mid, tp);
}

static int is_local_max(const jn_settle *s, const sample *prev, const sample *mid,
                        const sample *next) {
  return s->refine && mid->delta <= s->tol && mid->delta > 0.5 * s->tol &&
         (!prev || mid->delta >= prev->delta) && (!next || mid->delta >= next->delta);
}

/* ---- segments --------------------------------------------------------------------------- */

static int open_segment(jn_settle *s, double t, int from, int to) {
  if (s->n_seg == s->cap_seg) {
    int cap = s->cap_seg ? 2 * s->cap_seg : 16;
    jn_settle_segment *g = jn_realloc(s->ctx, s->seg, (size_t)cap * sizeof *g);
    if (!g) return JN_ERR_NOMEM;
    s->seg = g;
    s->cap_seg = cap;
  }
  jn_settle_segment *g = &s->seg[s->n_seg++];
  memset(g, 0, sizeof *g);
  g->t = t;
  g->from = from;
  g->to = to;
  g->tau = NAN;
  s->open = 1;
  s->count = 0;
  s->above = s->ever_above = s->have_cand = 0;
  return JN_OK;
}

static void close_segment(jn_settle *s, int next_is_switch) {
  jn_settle_segment *g = &s->seg[s->n_seg - 1];
  const sample *last = &s->ring[0];
  s->open = 0;
  s->branch_amp[g->to] = fmax(s->branch_amp[g->to], g->amp_max);
  if (s->count == 0) return;
  const jn_nnm *nn = jn_nnm_table_peek(s->table, g->to);
  /* the last sample may be a local maximum hiding a peak before it */
  if (s->count >= 2 && is_local_max(s, &s->ring[1], last, NULL))
    hidden_peak(s, nn, &s->ring[1], last, NULL);
  g->t_next = last->t;
  g->next_is_switch = next_is_switch;
  g->delta_before_next = last->delta;
  if (s->above)
    g->tau = NAN;
  else if (!s->ever_above)
    g->tau = 0.0;
  else if (!s->refine)
    g->tau = s->cb.t - g->t;
  else
    g->tau = last_crossing(s, nn, &s->ca, &s->cb, s->cand_lo) - g->t;
}

/* One delta sample of the open segment (whose branch is `branch`). */
static int push(jn_settle *s, double t, const double *y, int branch, int kind) {
  const jn_nnm *nn;
  int status = jn_nnm_table_get(s->table, branch, &nn);
  if (status != JN_OK) {
    s->cb_status = status;
    snprintf(s->cb_msg, sizeof s->cb_msg, "at t = %.9g: %s", t, jn_ctx_errmsg(s->ctx));
    return 1;
  }
  jn_settle_segment *g = &s->seg[s->n_seg - 1];
  double w[4], omega = jn_nnm_omega(nn, 0);
  jn_nnm_masters(nn, y, w);
  jn_nnm_eval(nn, w, s->y_m);
  double delta = jn_nnm_deviation(nn, y, NULL), amp = hypot(w[0], w[1] / omega);
  if (s->fn && s->fn(t, y, branch, kind, w, s->y_m, delta, s->ud) != 0) {
    s->cb_status = JN_ERR_CALLBACK;
    snprintf(s->cb_msg, sizeof s->cb_msg, "the delta observer stopped the run at t = %.9g", t);
    return 1;
  }
  g->n_samples++;
  if (kind == JN_OUT_EVENT || (s->count == 0 && g->from < 0)) g->delta_after = delta;
  g->delta_max = fmax(g->delta_max, delta);
  g->amp_max = fmax(g->amp_max, amp);
  /* a sample at the time of the previous one (a grid point at the switch instant) adds
   * nothing to the interpolant */
  if (s->count > 0 && !(t > s->ring[0].t)) return 0;
  sample oldest = s->ring[2]; /* its buffers are reused for the newest */
  s->ring[2] = s->ring[1];
  s->ring[1] = s->ring[0];
  s->ring[0] = oldest;
  sample *cur = &s->ring[0];
  cur->t = t;
  cur->delta = delta;
  memcpy(cur->y, y, (size_t)s->N * sizeof *y);
  jn_nnm_flow(nn, y, cur->f);
  s->count++;
  if (s->count == 1) {
    s->above = s->ever_above = delta > s->tol;
    return 0;
  }
  const sample *prev = &s->ring[1], *prev2 = s->count >= 3 ? &s->ring[2] : NULL;
  if (delta > s->tol) {
    s->above = s->ever_above = 1;
    s->have_cand = 0;
    return 0;
  }
  if (s->above)
    set_candidate(s, prev, cur, prev->t);
  else if (is_local_max(s, prev2, prev, cur))
    hidden_peak(s, nn, prev2, prev, cur);
  s->above = 0;
  return 0;
}

static int on_output(double t, const double *y, int branch, int kind, void *ud) {
  jn_settle *s = ud;
  if (kind == JN_OUT_EVENT) return 0; /* measured in on_event, with the state before it */
  if (s->n_seg == 0 && open_segment(s, t, -1, branch) != JN_OK) {
    s->cb_status = jn_fail(s->ctx, JN_ERR_NOMEM, "out of memory");
    snprintf(s->cb_msg, sizeof s->cb_msg, "out of memory");
    return 1;
  }
  return push(s, t, y, branch, JN_OUT_GRID);
}

static int on_event(const jn_event *ev, void *ud) {
  jn_settle *s = ud;
  if (s->n_seg == 0 && open_segment(s, ev->t, -1, ev->from) != JN_OK) goto nomem;
  /* no reset in the mechanical form: ev->y is also the state just before the switch */
  jn_settle_segment *g = &s->seg[s->n_seg - 1];
  if (g->from >= 0 && ev->t - g->t <= s->merge_window) {
    /* a crossing within the event-location accuracy of the previous switch (left and right
     * dampers of a symmetric motion): the same switch, its intermediate branch held for no
     * time; reopen the segment in the final branch */
    int from = g->from, n_events = g->n_events;
    double t_s = g->t;
    s->n_seg--;
    if (open_segment(s, t_s, from, ev->to) != JN_OK) goto nomem;
    s->seg[s->n_seg - 1].n_events = n_events + 1;
    return push(s, ev->t, ev->y, ev->to, JN_OUT_EVENT);
  }
  if (push(s, ev->t, ev->y, ev->from, JN_DELTA_BEFORE_SWITCH)) return 1;
  close_segment(s, 1);
  if (open_segment(s, ev->t, ev->from, ev->to) != JN_OK) goto nomem;
  s->seg[s->n_seg - 1].n_events = 1;
  return push(s, ev->t, ev->y, ev->to, JN_OUT_EVENT);

nomem:
  s->cb_status = jn_fail(s->ctx, JN_ERR_NOMEM, "out of memory");
  snprintf(s->cb_msg, sizeof s->cb_msg, "out of memory");
  return 1;
}

void jn_settle_attach(jn_settle *s, jn_sim *sim) {
  s->n_seg = 0;
  s->open = 0;
  s->cb_status = JN_OK;
  for (int b = 0; b < jn_nnm_table_n_branches(s->table); b++)
    s->branch_amp[b] = -1.0;
  jn_sim_set_output(sim, on_output, s);
  jn_sim_set_event_handler(sim, on_event, s);
}

int jn_settle_finish(jn_settle *s) {
  if (s->open) close_segment(s, 0);
  if (s->cb_status != JN_OK) return jn_fail(s->ctx, s->cb_status, "%s", s->cb_msg);
  return JN_OK;
}

/* ---- reliability ------------------------------------------------------------------------ */

/* max over the disc |(u, v / w)| <= amp of the invariance residual, scaled as in jn_nnm_check
 * (rings of radius amp k / 8, 48 angles each), so that the numbers match jounce nnm --check. */
static double disc_residual(const jn_nnm *nn, double amp) {
  double w = jn_nnm_omega(nn, 0), res = 0.0, r[JN_NNM_MAX_STATES];
  int nd = jn_nnm_ndof(nn);
  amp = fabs(amp);
  for (int k = 1; k <= 8 && amp > 0; k++)
    for (int a = 0; a < 48; a++) {
      double th = 2 * JN_PI * a / 48, rho = amp * k / 8, q = 0.0;
      double wv[2] = {rho * cos(th), rho * w * sin(th)};
      jn_nnm_residual(nn, wv, r);
      for (int c = 0; c < 2 * nd; c++) {
        double x = c < nd ? r[c] / w : r[c] / (w * w);
        q += x * x;
      }
      res = fmax(res, sqrt(q));
    }
  return res;
}

int jn_settle_residuals(jn_settle *s, jn_settle_residual *out, int cap, int *n) {
  *n = 0;
  for (int b = 0; b < jn_nnm_table_n_branches(s->table); b++) {
    if (s->branch_amp[b] < 0) continue;
    const jn_nnm *nn;
    int status = jn_nnm_table_get(s->table, b, &nn);
    if (status != JN_OK) return status;
    double amp = s->branch_amp[b], res = disc_residual(nn, amp);
    if (*n < cap) {
      jn_settle_residual *o = &out[*n];
      o->branch = b;
      o->amp = amp;
      o->residual = res;
      o->relative = amp > 0 ? res / amp : 0.0;
    }
    (*n)++;
  }
  return JN_OK;
}

int jn_settle_reliable(const jn_settle_residual *r, int n, double tol) {
  for (int i = 0; i < n; i++)
    if (!(r[i].relative <= tol)) return 0;
  return 1;
}

/* ---- the driver ------------------------------------------------------------------------- */

void jn_settle_opts_default(jn_settle_opts *o) {
  memset(o, 0, sizeof *o);
  o->nnm = 1;
  o->order = JN_NNM_DEFAULT_ORDER;
  o->master = -1;
  o->amp = 0.05;
  o->tol = 1e-3;
  o->branch = -1;
  o->refine = 1;
  jn_sim_opts_default(&o->sim);
  o->sim.t_end = 0.0; /* five periods of the NNM */
}

/* "branch 0 -> 1, branch 1 -> 0" for the message when no branch is self-consistent. */
static void describe_entered(const int *entered, int nb, char *buf, size_t cap) {
  size_t len = 0;
  buf[0] = '\0';
  for (int b = 0; b < nb && len + 40 < cap; b++) {
    if (entered[b] < 0)
      len +=
          (size_t)snprintf(buf + len, cap - len, "%sbranch %d has no such NNM", b ? "; " : "", b);
    else
      len += (size_t)snprintf(buf + len, cap - len, "%sbranch %d's point enters %d", b ? "; " : "",
                              b, entered[b]);
  }
  if (len + 40 >= cap) snprintf(buf + len, cap - len, " ...");
}

int jn_settle_run(jn_ctx *ctx, const jn_mech *m, const jn_settle_opts *o, jn_nnm_table *table,
                  jn_delta_fn fn, void *ud, jn_settle **out) {
  jn_settle *s = NULL;
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  int *entered = NULL, status = JN_OK, own = table == NULL;
  char msg[1024];
  *out = NULL;
  if (!(o->amp != 0.0) || !isfinite(o->amp))
    return jn_fail(ctx, JN_ERR_INPUT, "--amp %g: must be finite and non-zero", o->amp);
  if (own && (status = jn_nnm_table_create(ctx, m, o->nnm, o->master, o->order, &table)) != JN_OK)
    return status;
  if ((status = jn_settle_create(ctx, table, o->tol, &s)) != JN_OK) {
    if (own) jn_nnm_table_free(table);
    return status;
  }
  s->own_table = own;
  s->refine = o->refine;
  int nb = jn_nnm_table_n_branches(table);
  if (!(entered = jn_calloc(ctx, (size_t)nb, sizeof *entered))) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  if ((status = jn_nnm_table_consistent(table, o->amp, s->consistent, &s->n_consistent, entered)) !=
      JN_OK)
    goto cleanup;
  const char *mname = jn_mech_coord_name(jn_nnm_table_mech(table), jn_nnm_table_master(table));
  if (s->n_consistent == 0) {
    describe_entered(entered, nb, msg, sizeof msg);
    /* a series beyond its range can put its own point in the wrong branch: say so */
    char why[512] = "";
    size_t len = 0;
    for (int b = 0; b < nb && len + 120 < sizeof why; b++) {
      const jn_nnm *nn = jn_nnm_table_peek(table, b);
      double rel = nn ? disc_residual(nn, o->amp) / fabs(o->amp) : 0.0;
      if (!(rel > o->tol)) continue;
      if (!len)
        len += (size_t)snprintf(why, sizeof why,
                                "; the series of order %d is unreliable at this amplitude, which "
                                "can flip those signs:",
                                o->order);
      len += (size_t)snprintf(why + len, sizeof why - len,
                              " branch %d's invariance residual over |(u, v/w)| <= %g is %.3g "
                              "of it (> tol %g);",
                              b, fabs(o->amp), rel, o->tol);
    }
    if (len) why[len - 1] = '\0';
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "no branch is self-consistent for NNM %d at %s = %g, %s_dot = 0: the "
                     "relative velocities of every branch's manifold point put it in another "
                     "branch (%s)%s; try another amplitude or sign",
                     o->nnm, mname, o->amp, mname, msg, why);
    goto cleanup;
  }
  int start = s->consistent[0];
  if (o->branch >= 0) {
    int ok = 0;
    for (int i = 0; i < s->n_consistent; i++)
      ok |= s->consistent[i] == o->branch;
    if (!ok) {
      size_t len = 0;
      for (int i = 0; i < s->n_consistent && len + 16 < sizeof msg; i++)
        len +=
            (size_t)snprintf(msg + len, sizeof msg - len, "%s%d", i ? ", " : "", s->consistent[i]);
      status =
          jn_fail(ctx, JN_ERR_INPUT,
                  "--branch %d is not self-consistent for NNM %d at %s = %g (its manifold "
                  "point enters branch %d); self-consistent: %s",
                  o->branch, o->nnm, mname, o->amp, o->branch < nb ? entered[o->branch] : -1, msg);
      goto cleanup;
    }
    start = o->branch;
  }
  s->initial_branch = start;
  const jn_nnm *nn0;
  if ((status = jn_nnm_table_get(table, start, &nn0)) != JN_OK) goto cleanup;
  double w0[4] = {o->amp, 0, 0, 0}, y0[JN_NNM_MAX_STATES], re, im;
  jn_nnm_eval(nn0, w0, y0);
  jn_nnm_lambda(nn0, 0, &re, &im);
  jn_sim_opts so = o->sim;
  so.initial_branch = start;
  if (!(so.t_end > so.t0)) so.t_end = so.t0 + 5 * 2 * JN_PI / im;
  s->t_end = so.t_end;
  if ((status = jn_mech_system(ctx, jn_nnm_table_mech(table), 0, &sys)) != JN_OK ||
      (status = jn_sim_create(ctx, sys, &so, &sim)) != JN_OK)
    goto cleanup;
  jn_settle_attach(s, sim);
  jn_settle_set_sample_fn(s, fn, ud);
  status = jn_sim_run(sim, y0, NULL, NULL);
  s->stats = *jn_sim_get_stats(sim);
  int fin = jn_settle_finish(s);
  if (fin != JN_OK) status = fin; /* the observer's reason, not "the observer stopped" */
  if (status == JN_OK) {          /* the analysis keeps its run, for the run's warnings */
    s->run_sim = sim, s->run_sys = sys;
    sim = NULL, sys = NULL;
  }

cleanup:
  jn_dealloc(ctx, entered);
  jn_sim_free(sim);
  jn_system_free(sys);
  if (status != JN_OK) {
    jn_settle_free(s);
    return status;
  }
  *out = s;
  return JN_OK;
}
