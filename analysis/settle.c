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

#include "analysis/internal.h"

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
  int count;           /* samples of the open segment that entered the tau logic */
  int above;           /* the latest sample is above tol */
  int ever_above;      /* some point of the segment is above tol */
  int have_cand;       /* ca, cb bracket the latest crossing down through tol, from cand_lo */
  double cand_lo;      /* a time in [ca.t, cb.t] where delta > tol */
  double *y_m;         /* N values: the manifold point of the latest sample */
  double *block;       /* the storage of the samples and y_m (the ring rotates its pointers) */
  jn_sim *sim;         /* the attached run: its branch bits */
  int slot, from_slot; /* the table slots of the open segment's branch and the one before */
  jn_bits *tmp_bits;   /* `words` words */
  int words;
  /* per table slot (cap_amp of them): the largest |(u, v / w)| reached, -1 if never visited */
  double *branch_amp;
  int cap_amp;
  /* a failure inside a callback, reported by jn_settle_finish */
  int cb_status;
  char cb_msg[512];
  /* what jn_settle_run decided: table slots */
  int *consistent, n_consistent, initial_slot;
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
  int N = 2 * jn_mech_ndof(jn_nnm_table_mech(table));
  jn_settle *s = jn_calloc(ctx, 1, sizeof *s);
  if (!s) return JN_ERR_NOMEM;
  s->ctx = ctx;
  s->table = table;
  s->tol = tol;
  s->refine = 1;
  s->merge_window = 1e-9;
  s->N = N;
  s->initial_slot = -1;
  /* one block for the six samples' states and rates and the manifold point */
  double *blk = jn_calloc(ctx, (size_t)(13 * N), sizeof *blk);
  s->words = jn_an_branch_words(jn_nnm_table_mech(table));
  s->tmp_bits = jn_calloc(ctx, (size_t)s->words, sizeof *s->tmp_bits);
  if (!blk || !s->tmp_bits) {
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
  jn_dealloc(ctx, s->tmp_bits);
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
/* The int form of a slot's branch: the mask up to JN_BRANCH_MAX_BITS guards, else -1 (as the
 * simulator reports wide branches). */
static int slot_int(const jn_settle *s, int slot) {
  const jn_bits *bits = jn_an_table_slot_bits(s->table, slot);
  return bits && jn_nnm_table_n_guards(s->table) <= JN_BRANCH_MAX_BITS ? (int)bits[0] : -1;
}

int jn_settle_n_consistent(const jn_settle *s) { return s->n_consistent; }
int jn_settle_consistent_branch(const jn_settle *s, int i) {
  return i >= 0 && i < s->n_consistent ? slot_int(s, s->consistent[i]) : -1;
}
const jn_bits *jn_settle_consistent_bits(const jn_settle *s, int i) {
  return i >= 0 && i < s->n_consistent ? jn_an_table_slot_bits(s->table, s->consistent[i]) : NULL;
}
int jn_settle_initial_branch(const jn_settle *s) { return slot_int(s, s->initial_slot); }
const jn_bits *jn_settle_initial_bits(const jn_settle *s) {
  return jn_an_table_slot_bits(s->table, s->initial_slot);
}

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

/* A segment from slot `from` (-1 for the start) to slot `to`. */
static int open_segment(jn_settle *s, double t, int from, int to) {
  void *items = s->seg;
  int status = jn_an_room(s->ctx, &items, &s->cap_seg, s->n_seg, sizeof *s->seg, 16);
  s->seg = items;
  if (status != JN_OK) return status;
  jn_settle_segment *g = &s->seg[s->n_seg++];
  memset(g, 0, sizeof *g);
  g->t = t;
  g->from = from < 0 ? -1 : slot_int(s, from);
  g->to = slot_int(s, to);
  g->from_bits = jn_an_table_slot_bits(s->table, from);
  g->to_bits = jn_an_table_slot_bits(s->table, to);
  g->tau = NAN;
  s->from_slot = from;
  s->slot = to;
  s->open = 1;
  s->count = 0;
  s->above = s->ever_above = s->have_cand = 0;
  return JN_OK;
}

static void close_segment(jn_settle *s, int next_is_switch) {
  jn_settle_segment *g = &s->seg[s->n_seg - 1];
  const sample *last = &s->ring[0];
  s->open = 0;
  s->branch_amp[s->slot] = fmax(s->branch_amp[s->slot], g->amp_max);
  if (s->count == 0) return;
  const jn_nnm *nn = jn_an_table_slot_peek(s->table, s->slot);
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

/* Room in branch_amp for every slot of the table (new ones never visited). */
static int amp_room(jn_settle *s, int slot) {
  if (slot < s->cap_amp) return JN_OK;
  int cap = 2 * slot + 16;
  double *a = jn_realloc(s->ctx, s->branch_amp, (size_t)cap * sizeof *a);
  if (!a) return jn_fail(s->ctx, JN_ERR_NOMEM, "out of memory");
  for (int i = s->cap_amp; i < cap; i++)
    a[i] = -1.0;
  s->branch_amp = a;
  s->cap_amp = cap;
  return JN_OK;
}

/* One delta sample of the open segment, measured on the NNM of table slot `slot`. */
static int push(jn_settle *s, double t, const double *y, int slot, int kind) {
  const jn_nnm *nn;
  int status = amp_room(s, slot);
  if (status == JN_OK) status = jn_an_table_slot_get(s->table, slot, &nn);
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
  if (s->fn && s->fn(t, y, slot_int(s, slot), jn_an_table_slot_bits(s->table, slot), kind, w,
                     s->y_m, delta, s->ud) != 0) {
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

/* The table slot of the attached run's current branch. */
static int run_slot(jn_settle *s, int *slot) {
  int status = jn_an_table_slot(s->table, jn_sim_branch_bits(s->sim), slot);
  if (status != JN_OK) {
    s->cb_status = status;
    snprintf(s->cb_msg, sizeof s->cb_msg, "%s", jn_ctx_errmsg(s->ctx));
  }
  return status;
}

static int fail_nomem(jn_settle *s) {
  s->cb_status = jn_fail(s->ctx, JN_ERR_NOMEM, "out of memory");
  snprintf(s->cb_msg, sizeof s->cb_msg, "out of memory");
  return 1;
}

static int on_output(double t, const double *y, int branch, int kind, void *ud) {
  jn_settle *s = ud;
  int slot;
  (void)branch;                       /* the run's bits say it for every width */
  if (kind == JN_OUT_EVENT) return 0; /* measured in on_event, with the state before it */
  if (s->n_seg == 0) {
    if (run_slot(s, &slot) != JN_OK) return 1;
    if (open_segment(s, t, -1, slot) != JN_OK) return fail_nomem(s);
  }
  return push(s, t, y, s->slot, JN_OUT_GRID);
}

static int on_event(const jn_event *ev, void *ud) {
  jn_settle *s = ud;
  int to;
  if (run_slot(s, &to) != JN_OK) return 1; /* the branch after the switch */
  if (s->n_seg == 0) {
    /* no grid point yet: the branch before is the one after with the fired guards undone */
    jn_bits *b = s->tmp_bits;
    memcpy(b, jn_sim_branch_bits(s->sim), (size_t)s->words * sizeof *b);
    for (int i = 0; i < ev->n_fired; i++)
      b[ev->guard[i] >> 6] ^= (jn_bits)1 << (ev->guard[i] & 63);
    int from;
    if (jn_an_table_slot(s->table, b, &from) != JN_OK || open_segment(s, ev->t, -1, from) != JN_OK)
      return fail_nomem(s);
  }
  /* no reset in the mechanical form: ev->y is also the state just before the switch */
  jn_settle_segment *g = &s->seg[s->n_seg - 1];
  if (g->from_bits && ev->t - g->t <= s->merge_window) {
    /* a crossing within the event-location accuracy of the previous switch (left and right
     * dampers of a symmetric motion): the same switch, its intermediate branch held for no
     * time; reopen the segment in the final branch */
    int n_events = g->n_events, from = s->from_slot;
    double t_s = g->t;
    s->n_seg--;
    if (open_segment(s, t_s, from, to) != JN_OK) return fail_nomem(s);
    s->seg[s->n_seg - 1].n_events = n_events + 1;
    return push(s, ev->t, ev->y, to, JN_OUT_EVENT);
  }
  int from = s->slot;
  if (push(s, ev->t, ev->y, from, JN_DELTA_BEFORE_SWITCH)) return 1;
  close_segment(s, 1);
  if (open_segment(s, ev->t, from, to) != JN_OK) return fail_nomem(s);
  s->seg[s->n_seg - 1].n_events = 1;
  return push(s, ev->t, ev->y, to, JN_OUT_EVENT);
}

void jn_settle_attach(jn_settle *s, jn_sim *sim) {
  s->n_seg = 0;
  s->open = 0;
  s->cb_status = JN_OK;
  s->sim = sim;
  for (int b = 0; b < s->cap_amp; b++)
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

/* max over the disc |(u, v / w)| <= amp of the invariance residual, as jounce nnm --check. */
static double disc_residual(const jn_nnm *nn, double amp) {
  return fabs(amp) > 0 ? jn_nnm_disc_residual(nn, fabs(amp)) : 0.0;
}

/* -1, 0, 1 as branch a is below, equal to or above b, as numbers (the highest word first). */
static int cmp_bits(const jn_bits *a, const jn_bits *b, int words) {
  for (int w = words - 1; w >= 0; w--)
    if (a[w] != b[w]) return a[w] < b[w] ? -1 : 1;
  return 0;
}

int jn_settle_residuals(jn_settle *s, jn_settle_residual *out, int cap, int *n) {
  *n = 0;
  /* the visited slots in increasing branch order, by insertion (a run visits few) */
  int *order = jn_calloc(s->ctx, (size_t)s->cap_amp + 1, sizeof *order), nv = 0, status = JN_OK;
  if (!order) return jn_fail(s->ctx, JN_ERR_NOMEM, "out of memory");
  for (int b = 0; b < s->cap_amp; b++) {
    if (s->branch_amp[b] < 0) continue;
    int i = nv++;
    for (; i > 0 && cmp_bits(jn_an_table_slot_bits(s->table, order[i - 1]),
                             jn_an_table_slot_bits(s->table, b), s->words) > 0;
         i--)
      order[i] = order[i - 1];
    order[i] = b;
  }
  for (int i = 0; i < nv; i++) {
    int b = order[i];
    const jn_nnm *nn;
    if ((status = jn_an_table_slot_get(s->table, b, &nn)) != JN_OK) break;
    double amp = s->branch_amp[b], res = disc_residual(nn, amp);
    if (*n < cap) {
      jn_settle_residual *o = &out[*n];
      o->branch = slot_int(s, b);
      o->bits = jn_an_table_slot_bits(s->table, b);
      o->amp = amp;
      o->residual = res;
      o->relative = amp > 0 ? res / amp : 0.0;
    }
    (*n)++;
  }
  jn_dealloc(s->ctx, order);
  return status;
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

/* The requested start branch (opts->branch_bits, else opts->branch >= 0) as a slot, or -1. */
static int requested_slot(jn_settle *s, const jn_settle_opts *o, int *slot) {
  *slot = -1;
  if (!o->branch_bits && o->branch < 0) return JN_OK;
  if (!o->branch_bits) {
    if (jn_nnm_table_n_branches(s->table) > 0 && o->branch >= jn_nnm_table_n_branches(s->table))
      return jn_fail(s->ctx, JN_ERR_INPUT,
                     "--branch %d: out of range, the model has branches 0 .. %d", o->branch,
                     jn_nnm_table_n_branches(s->table) - 1);
    memset(s->tmp_bits, 0, (size_t)s->words * sizeof *s->tmp_bits);
    s->tmp_bits[0] = (jn_bits)(unsigned)o->branch;
  }
  return jn_an_table_slot(s->table, o->branch_bits ? o->branch_bits : s->tmp_bits, slot);
}

/* The slot's branch as text (decimal below 2^30, else 0x...). */
static const char *slot_name(const jn_settle *s, int slot, char *buf, size_t len) {
  jn_bits_format(jn_an_table_slot_bits(s->table, slot), jn_nnm_table_n_guards(s->table), buf, len);
  return buf;
}

/* Few guards: every branch is tried, the self-consistent ones listed, the lowest the default
 * start (as the paper's tables do); this is what jounce settle has always printed. */
static int start_by_trying(jn_settle *s, const jn_settle_opts *o, int *start) {
  jn_nnm_table *table = s->table;
  int nb = jn_nnm_table_n_branches(table), status, *entered = NULL, *cons = NULL, want;
  char msg[1024];
  entered = jn_calloc(s->ctx, (size_t)nb, sizeof *entered);
  cons = s->consistent = jn_calloc(s->ctx, (size_t)nb, sizeof *cons);
  if (!entered || !cons) {
    status = jn_fail(s->ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  if ((status = jn_nnm_table_consistent(table, o->amp, cons, &s->n_consistent, entered)) != JN_OK ||
      (status = requested_slot(s, o, &want)) != JN_OK)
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
    status = jn_fail(s->ctx, JN_ERR_INPUT,
                     "no branch is self-consistent for NNM %d at %s = %g, %s_dot = 0: the "
                     "relative velocities of every branch's manifold point put it in another "
                     "branch (%s)%s; try another amplitude or sign",
                     o->nnm, mname, o->amp, mname, msg, why);
    goto cleanup;
  }
  int b0 = cons[0];
  if (want >= 0) {
    int wb = slot_int(s, want), ok = 0;
    for (int i = 0; i < s->n_consistent; i++)
      ok |= cons[i] == wb;
    if (!ok) {
      size_t len = 0;
      for (int i = 0; i < s->n_consistent && len + 16 < sizeof msg; i++)
        len += (size_t)snprintf(msg + len, sizeof msg - len, "%s%d", i ? ", " : "", cons[i]);
      status = jn_fail(s->ctx, JN_ERR_INPUT,
                       "--branch %d is not self-consistent for NNM %d at %s = %g (its manifold "
                       "point enters branch %d); self-consistent: %s",
                       wb, o->nnm, mname, o->amp, entered[wb], msg);
      goto cleanup;
    }
    b0 = wb;
  }
  /* the list as slots, like every other branch the analysis keeps */
  for (int i = 0; i < s->n_consistent && status == JN_OK; i++) {
    s->tmp_bits[0] = (jn_bits)(unsigned)cons[i];
    status = jn_an_table_slot(table, s->tmp_bits, &cons[i]);
  }
  s->tmp_bits[0] = (jn_bits)(unsigned)b0;
  if (status == JN_OK) status = jn_an_table_slot(table, s->tmp_bits, start);

cleanup:
  jn_dealloc(s->ctx, entered);
  return status;
}

/* Many guards: the start rule followed from branch 0 to a branch that enters itself (the
 * only self-consistent branch listed), or the requested branch checked on its own. */
static int start_by_following(jn_settle *s, const jn_settle_opts *o, int *start) {
  jn_nnm_table *table = s->table;
  const char *mname = jn_mech_coord_name(jn_nnm_table_mech(table), jn_nnm_table_master(table));
  char path[1024], a[80], b[80];
  int want, status;
  if (!(s->consistent = jn_calloc(s->ctx, 1, sizeof *s->consistent)))
    return jn_fail(s->ctx, JN_ERR_NOMEM, "out of memory");
  if ((status = requested_slot(s, o, &want)) != JN_OK) return status;
  if (want >= 0) {
    int e;
    if ((status = jn_an_table_entered(table, want, o->amp, &e)) != JN_OK) return status;
    if (e != want)
      return jn_fail(s->ctx, JN_ERR_INPUT,
                     "--branch %s is not self-consistent for NNM %d at %s = %g (its manifold "
                     "point enters %s)",
                     slot_name(s, want, a, sizeof a), o->nnm, mname, o->amp,
                     e < 0 ? "none: the branch has no such NNM" : slot_name(s, e, b, sizeof b));
    *start = want;
  } else {
    if ((status = jn_an_table_start(table, o->amp, start, path, sizeof path)) != JN_OK)
      return status;
    if (*start < 0)
      return jn_fail(s->ctx, JN_ERR_INPUT,
                     "no self-consistent branch for NNM %d at %s = %g, %s_dot = 0 on the start "
                     "rule's path from branch 0 (%s; %d guards, more than %d, so the branches "
                     "are not tried one by one); try another amplitude or sign, or --branch",
                     o->nnm, mname, o->amp, mname, path, jn_nnm_table_n_guards(table),
                     JN_TABLE_MAX_ENUM_GUARDS);
  }
  s->consistent[0] = *start;
  s->n_consistent = 1;
  return JN_OK;
}

static int choose_start(jn_settle *s, const jn_settle_opts *o, int *start) {
  *start = -1;
  return jn_nnm_table_n_guards(s->table) <= JN_TABLE_MAX_ENUM_GUARDS
             ? start_by_trying(s, o, start)
             : start_by_following(s, o, start);
}

int jn_settle_run(jn_ctx *ctx, const jn_mech *m, const jn_settle_opts *o, jn_nnm_table *table,
                  jn_delta_fn fn, void *ud, jn_settle **out) {
  jn_settle *s = NULL;
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  int status = JN_OK, own = table == NULL;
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
  int start;
  if ((status = choose_start(s, o, &start)) != JN_OK) goto cleanup;
  s->initial_slot = start;
  const jn_nnm *nn0;
  if ((status = jn_an_table_slot_get(table, start, &nn0)) != JN_OK) goto cleanup;
  double w0[4] = {o->amp, 0, 0, 0}, y0[JN_NNM_MAX_STATES], re, im;
  jn_nnm_eval(nn0, w0, y0);
  jn_nnm_lambda(nn0, 0, &re, &im);
  jn_sim_opts so = o->sim;
  so.initial_branch = slot_int(s, start); /* wide: the start rule at y0 gives it */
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
  jn_sim_free(sim);
  jn_system_free(sys);
  if (status != JN_OK) {
    jn_settle_free(s);
    return status;
  }
  *out = s;
  return JN_OK;
}
