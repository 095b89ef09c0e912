/* jn_traj: an in-memory trajectory and event log filled by the simulator's observers, for
 * library users and tests that want the whole run at hand rather than streamed to a file. */
#include "core/sim_internal.h"

#include <math.h>
#include <string.h>

typedef struct {
  double t;
  int guard, dir, from, to;
} ev_row;

struct jn_traj {
  jn_ctx *ctx;
  int n;
  long len, cap, n_ev, cap_ev;
  double *t, *y;
  int *branch, *kind;
  ev_row *ev;
  /* the branches as bits: nwords a row, 2 nwords (from, to) an event row; 0 before an attach */
  const jn_sim *sim;
  int nwords;
  jn_bits *bits, *ev_bits;
};

int jn_traj_create(jn_ctx *ctx, int n, jn_traj **out) {
  *out = NULL;
  if (n <= 0) return jn_fail(ctx, JN_ERR_INPUT, "trajectory: n must be positive");
  jn_traj *tr = jn_calloc(ctx, 1, sizeof *tr);
  if (!tr) return JN_ERR_NOMEM;
  tr->ctx = ctx;
  tr->n = n;
  *out = tr;
  return JN_OK;
}

void jn_traj_free(jn_traj *tr) {
  if (!tr) return;
  jn_ctx *ctx = tr->ctx;
  jn_dealloc(ctx, tr->t);
  jn_dealloc(ctx, tr->y);
  jn_dealloc(ctx, tr->branch);
  jn_dealloc(ctx, tr->kind);
  jn_dealloc(ctx, tr->ev);
  jn_dealloc(ctx, tr->bits);
  jn_dealloc(ctx, tr->ev_bits);
  jn_dealloc(ctx, tr);
}

static int grow(jn_traj *tr) {
  long cap = tr->cap ? 2 * tr->cap : 256;
  double *t = jn_realloc(tr->ctx, tr->t, (size_t)cap * sizeof *t);
  if (!t) return JN_ERR_NOMEM;
  tr->t = t;
  double *y = jn_realloc(tr->ctx, tr->y, (size_t)cap * (size_t)tr->n * sizeof *y);
  if (!y) return JN_ERR_NOMEM;
  tr->y = y;
  int *b = jn_realloc(tr->ctx, tr->branch, (size_t)cap * sizeof *b);
  if (!b) return JN_ERR_NOMEM;
  tr->branch = b;
  int *k = jn_realloc(tr->ctx, tr->kind, (size_t)cap * sizeof *k);
  if (!k) return JN_ERR_NOMEM;
  tr->kind = k;
  jn_bits *w = jn_realloc(tr->ctx, tr->bits, (size_t)cap * (size_t)tr->nwords * sizeof *w);
  if (!w) return JN_ERR_NOMEM;
  tr->bits = w;
  tr->cap = cap;
  return JN_OK;
}

static int on_output(double t, const double *y, int branch, int kind, void *ud) {
  jn_traj *tr = ud;
  if (tr->len == tr->cap && grow(tr) != JN_OK) return 1;
  tr->t[tr->len] = t;
  memcpy(tr->y + tr->len * tr->n, y, (size_t)tr->n * sizeof *y);
  tr->branch[tr->len] = branch;
  tr->kind[tr->len] = kind;
  memcpy(tr->bits + tr->len * tr->nwords, jn_sim_branch_bits(tr->sim),
         (size_t)tr->nwords * sizeof *tr->bits);
  tr->len++;
  return 0;
}

static int on_event(const jn_event *ev, void *ud) {
  jn_traj *tr = ud;
  for (int i = 0; i < ev->n_fired; i++) {
    if (tr->n_ev == tr->cap_ev) {
      long cap = tr->cap_ev ? 2 * tr->cap_ev : 64;
      ev_row *e = jn_realloc(tr->ctx, tr->ev, (size_t)cap * sizeof *e);
      if (!e) return 1;
      tr->ev = e;
      jn_bits *w =
          jn_realloc(tr->ctx, tr->ev_bits, 2 * (size_t)cap * (size_t)tr->nwords * sizeof *w);
      if (!w) return 1;
      tr->ev_bits = w;
      tr->cap_ev = cap;
    }
    size_t nb = (size_t)tr->nwords * sizeof *tr->ev_bits;
    jn_bits *w = tr->ev_bits + 2 * tr->n_ev * tr->nwords;
    memcpy(w, ev->from_bits, nb);
    memcpy(w + tr->nwords, ev->to_bits, nb);
    tr->ev[tr->n_ev++] = (ev_row){ev->t, ev->guard[i], ev->dir[i], ev->from, ev->to};
  }
  return 0;
}

void jn_traj_attach(jn_traj *tr, jn_sim *sim) {
  if (sim->nwords != tr->nwords) { /* rows of another width: their bits would not fit */
    jn_traj_clear(tr);
    tr->cap = tr->cap_ev = 0; /* grow() sizes every buffer afresh */
    tr->nwords = sim->nwords;
  }
  tr->sim = sim;
  jn_sim_set_output(sim, on_output, tr);
  jn_sim_set_event_handler(sim, on_event, tr);
}

void jn_traj_clear(jn_traj *tr) {
  tr->len = 0;
  tr->n_ev = 0;
}

/* an index outside the rows (a run may have none) gives NAN, NULL or -1, never a read */
static int row_ok(const jn_traj *tr, long i) { return tr && i >= 0 && i < tr->len; }
long jn_traj_len(const jn_traj *tr) { return tr ? tr->len : 0; }
double jn_traj_t(const jn_traj *tr, long i) { return row_ok(tr, i) ? tr->t[i] : NAN; }
const double *jn_traj_y(const jn_traj *tr, long i) {
  return row_ok(tr, i) ? tr->y + i * tr->n : NULL;
}
int jn_traj_branch(const jn_traj *tr, long i) { return row_ok(tr, i) ? tr->branch[i] : -1; }
int jn_traj_kind(const jn_traj *tr, long i) { return row_ok(tr, i) ? tr->kind[i] : -1; }
long jn_traj_n_events(const jn_traj *tr) { return tr ? tr->n_ev : 0; }

const jn_bits *jn_traj_branch_bits(const jn_traj *tr, long i) {
  return row_ok(tr, i) ? tr->bits + i * tr->nwords : NULL;
}

void jn_traj_event_bits(const jn_traj *tr, long i, const jn_bits **from, const jn_bits **to) {
  int ok = tr && i >= 0 && i < tr->n_ev;
  const jn_bits *w = ok ? tr->ev_bits + 2 * i * tr->nwords : NULL;
  if (from) *from = w;
  if (to) *to = ok ? w + tr->nwords : NULL;
}

void jn_traj_event(const jn_traj *tr, long i, double *t, int *guard, int *dir, int *from, int *to) {
  static const ev_row none = {NAN, -1, 0, -1, -1};
  const ev_row *e = tr && i >= 0 && i < tr->n_ev ? &tr->ev[i] : &none;
  if (t) *t = e->t;
  if (guard) *guard = e->guard;
  if (dir) *dir = e->dir;
  if (from) *from = e->from;
  if (to) *to = e->to;
}
