/* The automaton of a mechanical form with rigid stops and dry friction (jounce/hybrid.h): it
 * wraps the smooth mechanical system (models/mech.c, which evaluates every element's own law
 * through the kernel) and adds, per attached item, two guards and a two-bit code after the
 * mechanical guards. Here is what couples the items through the masses, on the one
 * constrained-flow layer (models/constraint.c): the constant forces of sliding friction and
 * stop preloads, the forces of every active constraint (each held element, and each on-off
 * damper sliding on its switching surface, whose forces the smooth part then leaves to this
 * wrapper) solved together, the impulses of impacts and of sticking (the same matrix, so that
 * momentum moves only along M^-1 B_S^T), the stick test and the active-set loop that keeps
 * every held element's multiplier admissible, the sliding dampers' transition rule on the
 * joint flow and the end of a slide an item's switch makes impossible, the Jacobian of the
 * constrained flow (the projector P applied to the smooth one) and the start rule. What each
 * law does at its guards is models/impact.c's, models/friction.c's and models/slide.c's. Held
 * elements keep U (a stop) or V (friction) exactly, because every integrator preserves linear
 * invariants of the flow. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/dense.h"
#include "models/constraint.h"
#include "models/hybrid.h"
#include "models/kernel.h"
#include "models/slide.h"
#include "switching/switching.h"

/* ---- the items attached to a jn_mech ------------------------------------------------------ */

void jn_hybrid_free(jn_ctx *ctx, jn_hybrid *h) {
  if (!h) return;
  jn_dealloc(ctx, h->it);
  jn_dealloc(ctx, h);
}

int jn_hybrid_copy(jn_ctx *ctx, const jn_hybrid *h, jn_hybrid **out) {
  *out = NULL;
  if (!h || h->n == 0) return JN_OK;
  jn_hybrid *c = jn_calloc(ctx, 1, sizeof *c);
  if (!c || !(c->it = jn_calloc(ctx, (size_t)h->n, sizeof *c->it))) {
    jn_dealloc(ctx, c);
    return JN_ERR_NOMEM;
  }
  memcpy(c->it, h->it, (size_t)h->n * sizeof *c->it);
  c->n = c->cap = h->n;
  *out = c;
  return JN_OK;
}

static int add_item(jn_mech *m, const jn_hybrid_item *item) {
  jn_ctx *ctx = m->ctx;
  int e = item->e;
  if (e < 0 || e >= m->ne) return jn_fail(ctx, JN_ERR_INPUT, "element %d out of range", e);
  if (m->rcoef[e] != 0)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "element %s: a stop or dry friction on an element on the road is not there "
                   "yet (holding it would need the road's acceleration)",
                   m->ename[e]);
  if (m->law[e].contact)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "element %s: a stop or dry friction on a unilateral contact is not there yet "
                   "(a contact that lifts off is a constraint of its own)",
                   m->ename[e]);
  if (!m->hy && !(m->hy = jn_calloc(ctx, 1, sizeof *m->hy))) return JN_ERR_NOMEM;
  jn_hybrid *h = m->hy;
  for (int i = 0; i < h->n; i++)
    if (h->it[i].e == e)
      return jn_fail(ctx, JN_ERR_INPUT,
                     "element %s already has a stop or dry friction (one per element; put the "
                     "other on an element in parallel)",
                     m->ename[e]);
  if (h->n == h->cap) {
    int cap = h->cap ? 2 * h->cap : 4;
    jn_hybrid_item *it = jn_realloc(ctx, h->it, (size_t)cap * sizeof *it);
    if (!it) return JN_ERR_NOMEM;
    h->it = it;
    h->cap = cap;
  }
  h->it[h->n++] = *item;
  return JN_OK;
}

int jn_mech_set_element_stop(jn_mech *m, int e, const jn_stop *stop) {
  const char *why = jn_stop_check(stop);
  if (why)
    return jn_fail(m->ctx, JN_ERR_INPUT, "element %s: rigid stop: %s",
                   e >= 0 && e < m->ne ? m->ename[e] : "?", why);
  jn_hybrid_item item = {JN_HYBRID_STOP, e, *stop, 0.0, 0.0};
  return add_item(m, &item);
}

int jn_mech_set_element_friction(jn_mech *m, int e, double F, double F_s) {
  const char *why = jn_friction_check(F, F_s);
  if (why)
    return jn_fail(m->ctx, JN_ERR_INPUT, "element %s: dry friction: %s",
                   e >= 0 && e < m->ne ? m->ename[e] : "?", why);
  jn_hybrid_item item = {JN_HYBRID_FRICTION, e, {0, 0, 0, 0}, F, F_s};
  return add_item(m, &item);
}

int jn_mech_n_hybrid(const jn_mech *m) { return m->hy ? m->hy->n : 0; }

int jn_mech_hybrid_item(const jn_mech *m, int i, int *element, jn_stop *stop, double *F,
                        double *F_s) {
  if (i < 0 || i >= jn_mech_n_hybrid(m)) return -1;
  const jn_hybrid_item *it = &m->hy->it[i];
  if (element) *element = it->e;
  if (stop) *stop = it->stop;
  if (F) *F = it->F;
  if (F_s) *F_s = it->Fs;
  return it->kind;
}

int jn_mech_hybrid_check_state(jn_ctx *ctx, const jn_mech *m, const double *y) {
  for (int i = 0; i < jn_mech_n_hybrid(m); i++) {
    const jn_hybrid_item *it = &m->hy->it[i];
    if (it->kind != JN_HYBRID_STOP) continue;
    double U = jn_kernel_row_dot(m, it->e, y), g[2];
    jn_stop_guards(&it->stop, JN_STOP_FREE, U, 0.0, g);
    if (g[0] < 0 || g[1] < 0)
      return jn_fail(ctx, JN_ERR_INPUT,
                     "the initial state puts element %s beyond its %s stop (U = %.9g m, the stop "
                     "at %.9g m): a rigid stop cannot be passed",
                     m->ename[it->e], g[0] < 0 ? "compression" : "rebound", U,
                     (g[0] < 0 ? -it->stop.gap_compression : it->stop.gap_rebound) + 0.0);
  }
  return JN_OK;
}

/* Item i's two-bit code in the branch `bits`: the bits after the ng0 mechanical guards'. */
static int code_of(int ng0, const jn_bits *bits, int i) {
  return (int)jn_bits_field(bits, ng0 + 2 * i, 2);
}

int jn_mech_hybrid_n_bits(const jn_mech *m) { return m->ng + 2 * jn_mech_n_hybrid(m); }

/* Item i's code in a branch of `words` words: the full bit vector, or the one word of an int
 * branch, whose bits beyond the int are clear, so that an item past its word is in code 0.
 * The int forms below are this on their one word. */
static int code_in(const jn_mech *m, const jn_bits *bits, int words, int i) {
  if (i < 0 || i >= jn_mech_n_hybrid(m)) return -1;
  return (m->ng + 2 * i + 1) >> 6 < words ? code_of(m->ng, bits, i) : 0;
}

static int full_words(const jn_mech *m) {
  int w = JN_BITS_WORDS(jn_mech_hybrid_n_bits(m));
  return w > 0 ? w : 1;
}

int jn_mech_hybrid_code_bits(const jn_mech *m, const jn_bits *branch, int i) {
  return code_in(m, branch, full_words(m), i);
}

int jn_mech_hybrid_code(const jn_mech *m, int branch, int i) {
  jn_bits w = (jn_bits)(unsigned)branch;
  return code_in(m, &w, 1, i);
}

static int held(const jn_hybrid_item *it, int code) {
  return it->kind == JN_HYBRID_STOP ? code == JN_STOP_HELD : code == JN_FRICTION_STUCK;
}

/* The items held in a branch of `words` words (code_in) into idx (may be NULL); their count. */
static int held_set(const jn_mech *m, const jn_bits *bits, int words, int *idx) {
  int k = 0;
  for (int i = 0; i < jn_mech_n_hybrid(m); i++)
    if (held(&m->hy->it[i], code_in(m, bits, words, i))) {
      if (idx) idx[k] = i;
      k++;
    }
  return k;
}

int jn_mech_hybrid_constrained_bits(const jn_mech *m, const jn_bits *branch) {
  return held_set(m, branch, full_words(m), NULL) > 0;
}

int jn_mech_hybrid_constrained(const jn_mech *m, int branch) {
  jn_bits w = (jn_bits)(unsigned)branch;
  return held_set(m, &w, 1, NULL) > 0;
}

/* ---- the linear algebra of held elements ---------------------------------------------------- */

/* The held items listed in idx as constraints of the layer (models/constraint.c): each keeps
 * its own row (a stop U, friction V). */
static void as_cons(const jn_hybrid *h, const int *idx, int k, jn_cons *c) {
  for (int a = 0; a < k; a++)
    c[a] = (jn_cons){h->it[idx[a]].e, JN_CONS_OWN};
}

/* Moves x by M^-1 B_S^T z so that B_ei x = target_i for the k items in idx (positions or
 * velocities): the smallest change in the kinetic metric, momentum-consistent. z has k
 * values of room, G k^2, c k constraints. */
static void project(const jn_mech *m, const jn_hybrid *h, const int *idx, int k,
                    const double *target, double *x, double *G, double *z, jn_cons *c) {
  as_cons(h, idx, k, c);
  jn_cons_correct(m, c, k, x, target, z, G);
}

/* ---- the automaton ------------------------------------------------------------------------ */

typedef struct {
  const jn_mech *m;
  const jn_hybrid *h;
  jn_system *inner;
  const jn_system_desc *id;
  int n, ns, diss, ng0, nh, ng, nbits;
  int nw;  /* JN_BITS_WORDS(ng): the branch's words */
  int nsl; /* the model's on-off dampers that can slide (their forces are solved here) */
  double tail_time;
  int nnz, *colptr, *rowind;
  int *inner_slot; /* inner nnz -> slot here */
  int nt, *tcoord; /* the coordinates the items' and sliding dampers' elements touch */
  int *tpos;       /* n: index into tcoord, or -1 */
  int *drow;       /* nt x ns: slot of (n + tcoord[r], c) */
  int *dslot;      /* nt: slot of (2n, n + tcoord[r]) with dissipation */
  char **gname;
} hyb_sys;

/* Scratch of one call (the flow must not write to the system, which threads may share): on
 * the stack up to SMALL constraints (items and sliding dampers), else allocated. */
#define SMALL 24
typedef struct {
  double G[SMALL * SMALL], r[SMALL * 3];
  int idx[SMALL];
  jn_cons c[SMALL];
  double *Gp, *rp;
  int *idxp;
  jn_cons *cp;
  void *heap;
} work;

/* Room for the constraints of m (its items and sliding dampers). */
static int work_open_m(const jn_mech *m, work *w, int nrhs) {
  size_t k = (size_t)jn_mech_n_hybrid(m) + (size_t)m->nslide;
  w->heap = NULL;
  if (k <= SMALL && nrhs <= 3) {
    w->Gp = w->G, w->rp = w->r, w->idxp = w->idx, w->cp = w->c;
    return 0;
  }
  size_t nd = k * k + k * (size_t)nrhs;
  double *buf = jn_alloc(m->ctx, nd * sizeof *buf + k * (sizeof(jn_cons) + sizeof(int)) + 1);
  if (!buf) return -1;
  w->heap = buf;
  w->Gp = buf, w->rp = buf + k * k;
  w->cp = (jn_cons *)(buf + nd);
  w->idxp = (int *)(w->cp + k);
  return 0;
}
static int work_open(const hyb_sys *s, work *w, int nrhs) { return work_open_m(s->m, w, nrhs); }
static void work_close_m(const jn_mech *m, work *w) {
  if (w->heap) jn_dealloc(m->ctx, w->heap);
}
static void work_close(const hyb_sys *s, work *w) { work_close_m(s->m, w); }

/* The branch `inner` (its mechanical guards' bits; the items' bits are replaced) with the
 * items' codes `codes`, into out (s->nw words; may be inner itself). */
static void with_codes(const hyb_sys *s, const jn_bits *inner, const int *codes, jn_bits *out) {
  if (out != inner) memcpy(out, inner, (size_t)s->nw * sizeof *out);
  for (int i = 0; i < s->nh; i++) {
    jn_bits_put(out, s->ng0 + 2 * i, codes[i] & 1);
    jn_bits_put(out, s->ng0 + 2 * i + 1, codes[i] >> 1 & 1);
  }
}

/* The sliding dampers of `bits` (models/slide.c), as a mask. */
static int slide_mask_m(const jn_mech *m, const jn_bits *bits) {
  return m->nslide ? jn_slide_mask(m, bits) : 0;
}
static int slide_mask(const hyb_sys *s, const jn_bits *bits) { return slide_mask_m(s->m, bits); }

/* The constraints active in `bits`, into c: every held item (idx its index), then every
 * sliding damper (idx nh + its index); their count. */
static int active_set(const jn_mech *m, const jn_bits *bits, int *idx, jn_cons *c) {
  int k = 0, nh = jn_mech_n_hybrid(m);
  for (int i = 0; i < nh; i++)
    if (held(&m->hy->it[i], code_of(m->ng, bits, i))) idx[k++] = i;
  if (k) as_cons(m->hy, idx, k, c);
  int d = jn_slide_cons(m, slide_mask_m(m, bits), c + k, idx + k);
  for (int a = k; a < k + d; a++)
    idx[a] += nh;
  return k + d;
}

static int any_active(const hyb_sys *s, const jn_bits *bits) {
  for (int i = 0; i < s->nh; i++)
    if (held(&s->h->it[i], code_of(s->ng0, bits, i))) return 1;
  return slide_mask(s, bits) != 0;
}

int jn_hybrid_constrain(const jn_mech *m, double t, const double *y, const jn_bits *bits, double *a,
                        double *power, double *lam, double *force) {
  int n = m->n, nh = jn_mech_n_hybrid(m);
  for (int i = 0; i < nh; i++) {
    const jn_hybrid_item *it = &m->hy->it[i];
    int code = code_of(m->ng, bits, i);
    double f =
        it->kind == JN_HYBRID_STOP ? jn_stop_force(&it->stop) : jn_friction_force(it->F, code);
    if (f != 0) jn_cons_push(m, it->e, -f, a);
    if (power && it->kind == JN_HYBRID_FRICTION) *power += f * jn_kernel_row_dot(m, it->e, y + n);
    if (force) force[i] = f;
  }
  for (int i = 0; lam && i < nh + m->nslide; i++)
    lam[i] = 0.0;
  work w;
  if (work_open_m(m, &w, 1) != 0) return 1;
  int k = active_set(m, bits, w.idxp, w.cp);
  jn_cons_correct(m, w.cp, k, a, NULL, w.rp, w.Gp);
  for (int c = 0; c < k; c++) {
    int who = w.idxp[c];
    if (who < nh) { /* a held item's multiplier pulls the other way */
      if (lam) lam[who] = -w.rp[c];
      if (force) force[who] = w.rp[c];
      continue;
    }
    if (lam) lam[who] = w.rp[c];
    if (power) *power += w.rp[c] * jn_mech_rate_at(m, w.cp[c].e, t, y + n);
  }
  work_close_m(m, &w);
  return 0;
}

/* The smooth part's branch: its own guards' bits of `bits`, as an int where it has one (the
 * items' bits above them masked off), else the bits themselves (a wide smooth part reads
 * only its own guards' bits). */
static int inner_int(const hyb_sys *s, const jn_bits *bits) {
  return (int)(bits[0] & (((jn_bits)1 << s->ng0) - 1));
}

/* The flow in `bits`: the smooth system's (without the sliding dampers' forces), then the
 * constant forces of the free items and the forces of every active constraint solved together
 * (jn_hybrid_constrain); lam as there (may be NULL). */
static int eval(const hyb_sys *s, double t, const double *y, const jn_bits *bits, double *ydot,
                double *lam) {
  int n = s->n;
  const jn_system_desc *id = s->id;
  int failed = id->wide ? id->flow_bits(t, y, ydot, bits, id->user_data)
                        : id->flow(t, y, ydot, inner_int(s, bits), id->user_data);
  if (failed != 0) return 1;
  return jn_hybrid_constrain(s->m, t, y, bits, ydot + n, s->diss ? &ydot[2 * n] : NULL, lam, NULL);
}

static int hyb_flow_bits(double t, const double *y, double *ydot, const jn_bits *bits, void *ud) {
  return eval(ud, t, y, bits, ydot, NULL);
}

static int hyb_guards_bits(double t, const double *y, double *g, const jn_bits *bits, void *ud) {
  const hyb_sys *s = ud;
  const jn_mech *m = s->m;
  const jn_system_desc *id = s->id;
  int status = 0;
  int failed = 0;
  if (s->ng0 > 0)
    failed = !id->wide         ? id->guards(t, y, g, inner_int(s, bits), id->user_data)
             : id->guards_bits ? id->guards_bits(t, y, g, bits, id->user_data)
                               : id->guards(t, y, g, -1, id->user_data);
  if (failed != 0) return 1;
  double *ydot = NULL, *lam = NULL;
  if (any_active(s, bits)) {
    size_t len = (size_t)s->ns + (size_t)s->nh + (size_t)s->nsl;
    if (!(ydot = jn_alloc(m->ctx, len * sizeof *ydot))) return 1;
    lam = ydot + s->ns;
    status = eval(s, t, y, bits, ydot, lam);
  }
  /* a sliding damper's guard is the margin of its force, solved with the held ones' */
  int smask = slide_mask(s, bits);
  for (int i = 0; status == 0 && i < s->nsl; i++)
    if (smask >> i & 1)
      g[m->slide[i].gs] =
          jn_slide_margin(m, i, lam[s->nh + i], jn_mech_rate_at(m, m->slide[i].e, t, y + s->n));
  for (int i = 0; status == 0 && i < s->nh; i++) {
    const jn_hybrid_item *it = &s->h->it[i];
    int code = code_of(s->ng0, bits, i);
    double U, V, l = lam ? lam[i] : 0.0;
    jn_kernel_uv_of(m, it->e, y, &U, &V);
    if (it->kind == JN_HYBRID_STOP)
      jn_stop_guards(&it->stop, code, U, l, g + s->ng0 + 2 * i);
    else
      jn_friction_guards(it->Fs, code, V, l, g + s->ng0 + 2 * i);
  }
  jn_dealloc(m->ctx, ydot);
  return status;
}

static int hyb_dirs_bits(const jn_bits *bits, int *dir, void *ud) {
  const hyb_sys *s = ud;
  const jn_system_desc *id = s->id;
  if (id->guard_dirs) { /* the smooth part's own (sliding dampers) */
    if (id->guard_dirs(inner_int(s, bits), dir, id->user_data) != 0) return 1;
  } else if (id->guard_dirs_bits) {
    if (id->guard_dirs_bits(bits, dir, id->user_data) != 0) return 1;
  } else {
    jn_switching_sign_dirs(s->ng0, bits, dir);
  }
  for (int j = s->ng0; j < s->ng; j++)
    dir[j] = JN_DIR_FALLING; /* every item guard is written to fall where it acts */
  return 0;
}

static double kinetic(const jn_mech *m, const double *v) {
  double E = 0.0;
  for (int i = 0; i < m->n; i++)
    E += 0.5 * m->mass[i] * v[i] * v[i];
  return E;
}

/* Item i impacts its stop going from code `from` to `to`. */
static int impacts(const jn_hybrid_item *it, int from, int to) {
  return it->kind == JN_HYBRID_STOP && from != JN_STOP_HELD && to != from;
}

/* The jumps of the state from the codes `from` to `to`: each impacting stop leaves at the
 * speed its law gives (jn_stop_rebound_speed), each stop held and each friction element stuck
 * in `to` keeps V = 0, all in one momentum-consistent impulse (project); then each impacting
 * or held stop is put on its stop the same way in the positions. A crossing is located a
 * little beyond the stop (the guard band), a penetration d at speed Vin, that is d / Vin after
 * the contact: a bounce is put where it would be by then, d speed / Vin off the stop, so that
 * the band costs no time. The kinetic energy the impacts take goes to the dissipated state. */
static int jumps(const hyb_sys *s, double t, double *y, const jn_bits *inner, const int *from,
                 const int *to) {
  const jn_mech *m = s->m;
  int n = s->n, k = 0;
  double *x = y, *v = y + n;
  work w;
  if (work_open(s, &w, 3) != 0) return 1;
  double *target = w.rp, *z = w.rp + s->nh, *place = w.rp + 2 * s->nh, *a = NULL;
  int have_a = 0, i;
  for (i = 0; i < s->nh; i++) {
    const jn_hybrid_item *it = &s->h->it[i];
    place[i] = NAN;
    if (it->kind != JN_HYBRID_STOP) {
      if (held(it, to[i])) w.idxp[k] = i, target[k++] = 0.0;
      continue;
    }
    double U, V;
    jn_kernel_uv_of(m, it->e, y, &U, &V);
    int side = jn_stop_side(&it->stop, U);
    double pos = jn_stop_position(&it->stop, side), Vin = side * V, d = side * (U - pos);
    if (impacts(it, from[i], to[i])) {
      /* back to the contact, dt = d / Vin earlier under the acceleration A into the stop, and
       * forward again after the bounce */
      double dt = d > 0 && Vin > 0 ? d / Vin : 0.0, A = 0.0;
      if (dt > 0) {
        /* the rate before the jumps: a, and the branch `from` after it */
        size_t len = (size_t)s->ns * sizeof *a + (size_t)s->nw * sizeof(jn_bits);
        if (!a && !(a = jn_alloc(m->ctx, len))) break;
        jn_bits *before = (jn_bits *)(a + s->ns);
        if (!have_a) with_codes(s, inner, from, before);
        if (!have_a && eval(s, t, y, before, a, NULL) != 0) break;
        have_a = 1;
        A = side * jn_kernel_row_dot(m, it->e, a + n);
      }
      double Vc = fmax(Vin - A * dt, 0.0);
      double speed = jn_stop_rebound_speed(&it->stop, from[i], to[i], Vc);
      w.idxp[k] = i;
      target[k++] = -side * (speed > 0 ? fmax(speed - A * dt, 0.0) : 0.0);
      place[i] = speed > 0 ? pos - side * (speed * dt - 0.5 * A * dt * dt) : pos; /* held: on it */
    } else if (held(it, to[i])) {
      w.idxp[k] = i;
      target[k++] = 0.0;
      place[i] = pos;
    }
  }
  jn_dealloc(m->ctx, a);
  if (i < s->nh) { /* out of memory, or the flow failed */
    work_close(s, &w);
    return 1;
  }
  double E0 = kinetic(m, v);
  project(m, s->h, w.idxp, k, target, v, w.Gp, z, w.cp);
  if (s->diss) y[2 * n] += E0 - kinetic(m, v);
  k = 0;
  for (i = 0; i < s->nh; i++)
    if (!isnan(place[i])) w.idxp[k] = i, target[k++] = place[i];
  project(m, s->h, w.idxp, k, target, x, w.Gp, z, w.cp);
  work_close(s, &w);
  return 0;
}

/* Scratch of the transition rule and the start rule: a state copy, its rate, multipliers,
 * a branch, the items' codes before and after. */
typedef struct {
  double *y, *ydot, *lam;
  jn_bits *b;
  int *from, *to;
} rule_work;

static int rule_open(const hyb_sys *s, rule_work *r) {
  size_t ns = (size_t)s->ns, nh = (size_t)s->nh, nl = nh + (size_t)s->nsl, nw = (size_t)s->nw;
  double *buf = jn_alloc(s->m->ctx, (2 * ns + nl) * sizeof *buf + nw * sizeof(jn_bits) +
                                        2 * nh * sizeof(int) + 1);
  if (!buf) return 1;
  r->y = buf, r->ydot = buf + ns, r->lam = buf + 2 * ns;
  r->b = (jn_bits *)(buf + 2 * ns + nl);
  r->from = (int *)(r->b + nw), r->to = r->from + nh;
  return 0;
}

/* The active-set loop: with the state after the jumps from `from` to `to`, every held
 * element's multiplier must be admissible (a stop pushing away from itself, friction within
 * F_s); the worst offender is let go (a stop flies off, a friction element slides the way
 * its force drives it) and the multipliers solved again, until all hold. */
static int settle_codes(const hyb_sys *s, double t, const double *y, const jn_bits *inner,
                        rule_work *r) {
  const jn_mech *m = s->m;
  for (int iter = 0; iter <= s->nh; iter++) {
    memcpy(r->y, y, (size_t)s->ns * sizeof *r->y);
    with_codes(s, inner, r->to, r->b);
    if (jumps(s, t, r->y, inner, r->from, r->to) != 0 ||
        eval(s, t, r->y, r->b, r->ydot, r->lam) != 0)
      return 1;
    int worst = -1, code = 0;
    double excess = 0.0;
    for (int i = 0; i < s->nh; i++) {
      const jn_hybrid_item *it = &s->h->it[i];
      if (!held(it, r->to[i])) continue;
      double over;
      int c;
      if (it->kind == JN_HYBRID_STOP) {
        int side = jn_stop_side(&it->stop, jn_kernel_row_dot(m, it->e, r->y));
        if (jn_stop_holds(&it->stop, side, r->lam[i])) continue;
        over = fabs(r->lam[i]);
        c = r->from[i] == JN_STOP_FREE ? JN_STOP_FREE_ODD : JN_STOP_FREE;
      } else {
        if ((c = jn_friction_settle(it->Fs, r->lam[i])) == JN_FRICTION_STUCK) continue;
        over = fabs(r->lam[i]) - it->Fs;
      }
      if (worst < 0 || over > excess) worst = i, excess = over, code = c;
    }
    if (worst < 0) return 0;
    r->to[worst] = code;
  }
  return 0;
}

/* The flow as the sliding dampers' transition rule reads it (models/slide.c). */
static int slide_flow_cb(const void *ud, double t, const double *y, const jn_bits *bits,
                         double *acc, double *lam) {
  const hyb_sys *s = ud;
  size_t len = (size_t)s->ns + (size_t)s->nh + (size_t)s->nsl;
  double *ydot = jn_alloc(s->m->ctx, len * sizeof *ydot);
  if (!ydot) return 1;
  int rc = eval(s, t, y, bits, ydot, ydot + s->ns);
  if (rc == 0 && acc) memcpy(acc, ydot + s->n, (size_t)s->n * sizeof *acc);
  if (rc == 0 && lam) memcpy(lam, ydot + s->ns + s->nh, (size_t)s->nsl * sizeof *lam);
  jn_dealloc(s->m->ctx, ydot);
  return rc;
}

/* After the items' codes changed (an impact, a stop held or let go, a stick or a slip), a
 * sliding damper stays on W = 0 only where the jump left W at 0 and the joint flow keeps it
 * there (W' = 0: its force is not redundant with a held element's on the same motion, which
 * takes the whole force, as a stop held on the damper's own element does); otherwise it
 * leaves W = 0 to the side W, or else W', goes. One that stays must have its force between
 * c_min V and c_max V (the others' forces jumped with the codes); else it leaves to the side
 * whose force it passed, as where its margin falls. r holds the state after the jumps, its
 * rate and forces with the new codes; the dampers' bits of w are updated. */
static void release_slides(const hyb_sys *s, double t, jn_bits *w, const rule_work *r) {
  const jn_mech *m = s->m;
  int mask = jn_slide_mask(m, w), n = s->n;
  double amax = 0.0, vmax = 0.0;
  for (int i = 0; i < n; i++) {
    vmax = fmax(vmax, fabs(r->y[n + i]));
    amax = fmax(amax, fabs(r->ydot[n + i]));
  }
  for (int i = 0; i < s->nsl; i++) {
    if (!(mask >> i & 1)) continue;
    double W = jn_slide_ref_rate(m, i, r->y + n), Wd = jn_slide_ref_rate(m, i, r->ydot + n);
    double side = fabs(W) > JN_DENSE_TOL * 10 * vmax ? W : fabs(Wd) > 1e-9 * amax ? Wd : 0.0;
    if (side == 0.0) {
      double lam = r->lam[s->nh + i], V = jn_mech_rate_at(m, m->slide[i].e, t, r->y + n);
      if (jn_slide_margin(m, i, lam, V) >= 0) continue;
      int v = JN_BITS_GET(w, m->slide[i].gv);
      side = jn_slide_leaves_to_max(m, i, lam, V) == v ? 1.0 : -1.0;
    }
    jn_bits_put(w, m->slide[i].gw, side > 0);
    jn_bits_put(w, m->slide[i].gs, 0);
  }
}

/* `to` holds a copy of `from` on entry (switching/). */
static int hyb_transition_bits(double t, const double *y, const int *fired, const jn_bits *from,
                               jn_bits *to, void *ud) {
  const hyb_sys *s = ud;
  const jn_mech *m = s->m;
  int status = 0;
  if (s->nsl) { /* the sliding dampers' rule, on the joint flow (it keeps the items' bits) */
    if (jn_slide_transition(m, t, y, fired, from, to, slide_flow_cb, s) != 0) return 1;
  } else {
    for (int j = 0; j < s->ng0; j++) /* the smooth part's sign rule */
      if (fired[j]) jn_bits_put(to, j, fired[j] > 0);
  }
  rule_work r;
  if (rule_open(s, &r) != 0) return 1;
  for (int i = 0; i < s->nh; i++) {
    const jn_hybrid_item *it = &s->h->it[i];
    int code = r.from[i] = r.to[i] = code_of(s->ng0, from, i);
    for (int which = 0; which < 2; which++) {
      if (!fired[s->ng0 + 2 * i + which]) continue;
      if (it->kind == JN_HYBRID_FRICTION)
        r.to[i] = jn_friction_after_guard(code, which);
      else if (code == JN_STOP_HELD)
        r.to[i] = JN_STOP_FREE; /* its force let go */
      else
        r.to[i] = code == JN_STOP_FREE ? JN_STOP_FREE_ODD : JN_STOP_FREE; /* a bounce, for now */
    }
  }
  /* Each impact: the acceleration back onto the stop after a plain bounce decides between a
   * bounce, the Zeno tail and holding (jn_stop_after_impact). */
  int any = 0;
  for (int i = 0; i < s->nh; i++)
    any |= impacts(&s->h->it[i], r.from[i], r.to[i]);
  if (any) {
    memcpy(r.y, y, (size_t)s->ns * sizeof *r.y);
    with_codes(s, to, r.to, r.b);
    if (jumps(s, t, r.y, from, r.from, r.to) != 0 || eval(s, t, r.y, r.b, r.ydot, r.lam) != 0)
      status = 1;
    for (int i = 0; status == 0 && i < s->nh; i++) {
      const jn_hybrid_item *it = &s->h->it[i];
      if (!impacts(it, r.from[i], r.to[i])) continue;
      double U, V;
      jn_kernel_uv_of(m, it->e, y, &U, &V);
      int side = jn_stop_side(&it->stop, U);
      double A = side * jn_kernel_row_dot(m, it->e, r.ydot + s->n), vout;
      double depth = fmax(side * (U - jn_stop_position(&it->stop, side)), 0.0);
      r.to[i] = jn_stop_after_impact(&it->stop, r.from[i], fmax(side * V, 0.0), A, s->tail_time,
                                     depth, &vout);
    }
  }
  if (status == 0) status = settle_codes(s, t, y, to, &r);
  int changed = 0;
  for (int i = 0; i < s->nh; i++)
    changed |= r.to[i] != r.from[i];
  if (status == 0 && changed && slide_mask(s, to)) release_slides(s, t, to, &r);
  with_codes(s, to, r.to, to);
  jn_dealloc(m->ctx, r.y);
  return status;
}

static int hyb_reset_bits(double t, double *y, const jn_bits *from, const jn_bits *to, void *ud) {
  const hyb_sys *s = ud;
  rule_work r;
  if (rule_open(s, &r) != 0) return 1;
  for (int i = 0; i < s->nh; i++) {
    r.from[i] = code_of(s->ng0, from, i);
    r.to[i] = code_of(s->ng0, to, i);
  }
  int status = jumps(s, t, y, from, r.from, r.to);
  jn_dealloc(s->m->ctx, r.y);
  return status;
}

/* The start rule: the smooth part's, then each stop held where the state sits on it at rest
 * and each friction element stuck where V = 0, as far as the active-set loop lets them. A
 * state beyond a stop has no motion: the rule fails. */
static int hyb_initial_bits(double t, const double *y, jn_bits *bits, void *ud) {
  const hyb_sys *s = ud;
  const jn_mech *m = s->m;
  const jn_system_desc *id = s->id;
  int inner = 0;
  memset(bits, 0, (size_t)s->nw * sizeof *bits);
  if (id->wide) {
    if (id->initial_bits && id->initial_bits(t, y, bits, id->user_data) != 0) return 1;
  } else {
    if (id->initial_branch && id->initial_branch(t, y, &inner, id->user_data) != 0) return 1;
    bits[0] = (jn_bits)(unsigned)inner;
  }
  rule_work r;
  if (rule_open(s, &r) != 0) return 1;
  int status = 0;
  for (int i = 0; i < s->nh; i++) {
    const jn_hybrid_item *it = &s->h->it[i];
    double U, V;
    jn_kernel_uv_of(m, it->e, y, &U, &V);
    int code;
    if (it->kind == JN_HYBRID_FRICTION) {
      code = V > 0 ? JN_FRICTION_SLIDE_POS : V < 0 ? JN_FRICTION_SLIDE_NEG : JN_FRICTION_STUCK;
    } else {
      double g[2];
      jn_stop_guards(&it->stop, JN_STOP_FREE, U, 0.0, g);
      if (g[0] < 0 || g[1] < 0) status = 1;
      code = (g[0] == 0 || g[1] == 0) && V == 0 ? JN_STOP_HELD : JN_STOP_FREE;
    }
    r.from[i] = r.to[i] = code;
  }
  if (status == 0) status = settle_codes(s, t, y, bits, &r);
  with_codes(s, bits, r.to, bits);
  jn_dealloc(m->ctx, r.y);
  return status;
}

/* The Jacobian: the smooth system's, scattered into the wider pattern; the friction power's
 * row; and, with held elements, the acceleration rows of the coordinates they touch replaced
 * by P J (P = I - M^-1 B_S^T G^-1 B_S, constant in a branch: the constant forces drop out). */
static int hyb_jac_bits(double t, const double *y, double *val, const jn_bits *bits, void *ud) {
  const hyb_sys *s = ud;
  const jn_mech *m = s->m;
  const jn_system_desc *id = s->id;
  int ns = s->ns, nt = s->nt, nh = s->nh, kmax = nh + s->nsl;
  size_t nd = (size_t)id->nnz + (size_t)(nt + kmax) * (size_t)ns;
  double *buf = jn_alloc(m->ctx, nd * sizeof *buf);
  if (!buf) return 1;
  double *iv = buf, *R = iv + id->nnz, *W = R + (size_t)nt * ns;
  int status = id->wide ? id->jac_bits(t, y, iv, bits, id->user_data)
                        : id->jac(t, y, iv, inner_int(s, bits), id->user_data);
  memset(val, 0, (size_t)s->nnz * sizeof *val);
  for (int k = 0; status == 0 && k < s->id->nnz; k++)
    val[s->inner_slot[k]] += iv[k];
  for (int i = 0; status == 0 && s->diss && i < nh; i++) {
    const jn_hybrid_item *it = &s->h->it[i];
    if (it->kind != JN_HYBRID_FRICTION) continue;
    double f = jn_friction_force(it->F, code_of(s->ng0, bits, i));
    for (int p = m->row[it->e]; p < m->row[it->e + 1]; p++)
      val[s->dslot[s->tpos[m->col[p]]]] += f * m->val[p];
  }
  work w;
  if (status == 0 && work_open(s, &w, 1) == 0) {
    int k = active_set(m, bits, w.idxp, w.cp);
    if (k > 0) {
      for (int r = 0; r < nt; r++)
        for (int c = 0; c < ns; c++)
          R[(size_t)r * ns + c] = val[s->drow[(size_t)r * ns + c]];
      jn_cons_project_rows(m, w.cp, k, s->tpos, ns, R, W, w.Gp);
      for (int r = 0; r < nt; r++)
        for (int c = 0; c < ns; c++)
          val[s->drow[(size_t)r * ns + c]] = R[(size_t)r * ns + c];
    }
    work_close(s, &w);
  } else {
    status = 1;
  }
  jn_dealloc(m->ctx, buf);
  return status;
}

/* The int forms of the rules, for up to JN_BRANCH_MAX_BITS branch bits: the same code on a
 * one-word branch. */
static int hyb_flow(double t, const double *y, double *ydot, int branch, void *ud) {
  jn_bits w = (jn_bits)(unsigned)branch;
  return hyb_flow_bits(t, y, ydot, &w, ud);
}
static int hyb_jac(double t, const double *y, double *val, int branch, void *ud) {
  jn_bits w = (jn_bits)(unsigned)branch;
  return hyb_jac_bits(t, y, val, &w, ud);
}
static int hyb_guards(double t, const double *y, double *g, int branch, void *ud) {
  jn_bits w = (jn_bits)(unsigned)branch;
  return hyb_guards_bits(t, y, g, &w, ud);
}
static int hyb_dirs(int branch, int *dir, void *ud) {
  jn_bits w = (jn_bits)(unsigned)branch;
  return hyb_dirs_bits(&w, dir, ud);
}
static int hyb_transition(double t, const double *y, const int *fired, int branch, int *next,
                          void *ud) {
  jn_bits from = (jn_bits)(unsigned)branch, to = from;
  int status = hyb_transition_bits(t, y, fired, &from, &to, ud);
  *next = (int)to;
  return status;
}
static int hyb_reset(double t, double *y, int from, int to, void *ud) {
  jn_bits a = (jn_bits)(unsigned)from, b = (jn_bits)(unsigned)to;
  return hyb_reset_bits(t, y, &a, &b, ud);
}
static int hyb_initial(double t, const double *y, int *branch, void *ud) {
  jn_bits w = 0;
  int status = hyb_initial_bits(t, y, &w, ud);
  *branch = (int)w;
  return status;
}

static double hyb_energy(const double *y, void *ud) {
  const hyb_sys *s = ud;
  double E = s->id->energy ? s->id->energy(y, s->id->user_data) : 0.0;
  for (int i = 0; i < s->nh; i++) { /* a preload's constant force: potential P U */
    const jn_hybrid_item *it = &s->h->it[i];
    if (it->kind == JN_HYBRID_STOP)
      E += jn_stop_force(&it->stop) * jn_kernel_row_dot(s->m, it->e, y);
  }
  return E;
}

static void hyb_free(void *ud) {
  hyb_sys *s = ud;
  if (!s) return;
  jn_ctx *ctx = s->m->ctx;
  jn_system_free(s->inner);
  for (int j = 0; s->gname && j < 2 * s->nh; j++)
    jn_dealloc(ctx, s->gname[j]);
  void *arrays[] = {s->colptr, s->rowind, s->inner_slot, s->tcoord,
                    s->tpos,   s->drow,   s->dslot,      s->gname};
  for (size_t i = 0; i < sizeof arrays / sizeof *arrays; i++)
    jn_dealloc(ctx, arrays[i]);
  jn_dealloc(ctx, s);
}

static int slot_of(const hyb_sys *s, int row, int col) {
  return jn_csc_slot(s->colptr, s->rowind, row, col);
}

/* The pattern: the smooth system's, plus the whole acceleration row of every coordinate the
 * items and the sliding dampers touch (P mixes those rows), plus the dissipation row's entries on
 * their velocities. */
static int build_pattern(jn_ctx *ctx, hyb_sys *s) {
  const jn_mech *m = s->m;
  const jn_system_desc *id = s->id;
  int n = s->n, ns = s->ns, status = JN_ERR_NOMEM;
  int *mark = jn_calloc(ctx, (size_t)ns, sizeof *mark);
  s->tpos = jn_calloc(ctx, (size_t)n, sizeof *s->tpos);
  s->tcoord = jn_calloc(ctx, (size_t)n, sizeof *s->tcoord);
  if (!mark || !s->tpos || !s->tcoord) goto cleanup;
  for (int i = 0; i < n; i++)
    s->tpos[i] = -1;
  for (int i = 0; i < s->nh + s->nsl; i++) { /* the items', then the sliding dampers' */
    int e = i < s->nh ? s->h->it[i].e : m->slide[i - s->nh].e;
    for (int p = m->row[e]; p < m->row[e + 1]; p++)
      if (s->tpos[m->col[p]] < 0) s->tpos[m->col[p]] = 1;
  }
  s->nt = 0;
  for (int i = 0; i < n; i++)
    if (s->tpos[i] > 0) s->tcoord[s->nt] = i, s->tpos[i] = s->nt++;
  long cap = id->nnz + (long)ns * (s->nt + 1) + 1;
  s->colptr = jn_calloc(ctx, (size_t)ns + 1, sizeof *s->colptr);
  s->rowind = jn_calloc(ctx, (size_t)cap, sizeof *s->rowind);
  if (!s->colptr || !s->rowind) goto cleanup;
  int k = 0;
  for (int c = 0; c < ns; c++) {
    int start = k;
    s->colptr[c] = k;
    for (int p = id->colptr[c]; p < id->colptr[c + 1]; p++)
      s->rowind[k++] = id->rowind[p], mark[id->rowind[p]] = c + 1;
    for (int r = 0; r < s->nt; r++)
      if (mark[n + s->tcoord[r]] != c + 1)
        s->rowind[k++] = n + s->tcoord[r], mark[n + s->tcoord[r]] = c + 1;
    if (s->diss && c >= n && c < 2 * n && s->tpos[c - n] >= 0 && mark[2 * n] != c + 1)
      s->rowind[k++] = 2 * n, mark[2 * n] = c + 1;
    qsort(s->rowind + start, (size_t)(k - start), sizeof *s->rowind, jn_csc_cmp_int);
  }
  s->colptr[ns] = k;
  s->nnz = k;
  s->inner_slot = jn_calloc(ctx, (size_t)id->nnz + 1, sizeof *s->inner_slot);
  s->drow = jn_calloc(ctx, (size_t)s->nt * (size_t)ns + 1, sizeof *s->drow);
  s->dslot = jn_calloc(ctx, (size_t)s->nt + 1, sizeof *s->dslot);
  if (!s->inner_slot || !s->drow || !s->dslot) goto cleanup;
  for (int c = 0; c < ns; c++)
    for (int p = id->colptr[c]; p < id->colptr[c + 1]; p++)
      s->inner_slot[p] = slot_of(s, id->rowind[p], c);
  for (int r = 0; r < s->nt; r++) {
    for (int c = 0; c < ns; c++)
      s->drow[(size_t)r * ns + c] = slot_of(s, n + s->tcoord[r], c);
    s->dslot[r] = s->diss ? slot_of(s, 2 * n, n + s->tcoord[r]) : -1;
  }
  status = JN_OK;

cleanup:
  jn_dealloc(ctx, mark);
  if (status != JN_OK) jn_fail(ctx, status, "out of memory building the Jacobian pattern");
  return status;
}

static char *guard_name(jn_ctx *ctx, const char *element, const char *suffix) {
  size_t a = strlen(element), b = strlen(suffix);
  char *p = jn_alloc(ctx, a + b + 1);
  if (p) memcpy(p, element, a), memcpy(p + a, suffix, b + 1);
  return p;
}

int jn_hybrid_system(jn_ctx *ctx, const jn_mech *m, unsigned flags, jn_system **out) {
  int status;
  *out = NULL;
  int nh = m->hy->n, nbits = m->ng + 2 * nh;
  hyb_sys *s = jn_calloc(ctx, 1, sizeof *s);
  if (!s) return JN_ERR_NOMEM;
  s->m = m;
  s->h = m->hy;
  s->nsl = m->nslide;
  /* the sliding dampers' forces are solved here, with the held items' */
  unsigned inner_flags = flags | (s->nsl ? JN_MECH_SLIDE_EXTERNAL : 0u);
  if ((status = jn_mech_system_smooth(ctx, m, inner_flags, &s->inner)) != JN_OK) goto cleanup;
  s->id = jn_system_get_desc(s->inner);
  s->n = m->n;
  s->ns = s->id->n;
  s->diss = (flags & JN_MECH_DISSIPATION) != 0;
  s->ng0 = m->ng;
  s->nh = nh;
  s->ng = s->ng0 + 2 * nh;
  s->nbits = nbits;
  s->nw = JN_BITS_WORDS(s->ng);
  s->tail_time = JN_ZENO_TAIL_FRACTION * s->id->min_period;
  if ((status = build_pattern(ctx, s)) != JN_OK) goto cleanup;
  status = JN_ERR_NOMEM;
  const char **gnames = jn_calloc(ctx, (size_t)s->ng, sizeof *gnames);
  if (!gnames || !(s->gname = jn_calloc(ctx, 2 * (size_t)nh, sizeof *s->gname))) {
    jn_dealloc(ctx, (void *)gnames);
    goto cleanup;
  }
  for (int j = 0; j < s->ng0; j++)
    gnames[j] = s->id->guard_names[j];
  for (int i = 0; i < nh; i++) {
    const jn_hybrid_item *it = &s->h->it[i];
    int stop = it->kind == JN_HYBRID_STOP;
    s->gname[2 * i] = guard_name(ctx, m->ename[it->e], stop ? "_stop" : "_friction");
    s->gname[2 * i + 1] =
        guard_name(ctx, m->ename[it->e], stop ? "_stop_rebound" : "_friction_release");
    gnames[s->ng0 + 2 * i] = s->gname[2 * i];
    gnames[s->ng0 + 2 * i + 1] = s->gname[2 * i + 1];
    if (!s->gname[2 * i] || !s->gname[2 * i + 1]) {
      jn_dealloc(ctx, (void *)gnames);
      goto cleanup;
    }
  }
  /* the rules, in the form of the branch: an int up to 30 bits, else a bit vector */
  static const jn_system_desc rules_int = {.flow = hyb_flow,
                                           .jac = hyb_jac,
                                           .guards = hyb_guards,
                                           .guard_dirs = hyb_dirs,
                                           .transition = hyb_transition,
                                           .reset = hyb_reset,
                                           .initial_branch = hyb_initial};
  static const jn_system_desc rules_wide = {.wide = 1,
                                            .flow_bits = hyb_flow_bits,
                                            .jac_bits = hyb_jac_bits,
                                            .guards_bits = hyb_guards_bits,
                                            .guard_dirs_bits = hyb_dirs_bits,
                                            .transition_bits = hyb_transition_bits,
                                            .reset_bits = hyb_reset_bits,
                                            .initial_bits = hyb_initial_bits};
  jn_system_desc d = nbits > JN_BRANCH_MAX_BITS ? rules_wide : rules_int;
  d.n = s->ns;
  d.names = s->id->names;
  d.n_branches = nbits > JN_BRANCH_MAX_BITS ? 0 : 1 << nbits;
  d.n_guards = s->ng;
  d.guard_names = gnames;
  d.nnz = s->nnz;
  d.colptr = s->colptr;
  d.rowind = s->rowind;
  d.min_period = s->id->min_period;
  d.energy = hyb_energy;
  d.passive = s->id->passive; /* impacts and friction only take energy out */
  d.user_data = s;
  d.free_user_data = hyb_free;
  status = jn_system_create(ctx, &d, out);
  jn_dealloc(ctx, (void *)gnames);

cleanup:
  if (status != JN_OK) hyb_free(s);
  return status;
}

/* The projector of a branch of `words` words (code_in). */
static int projector_in(const jn_mech *m, const jn_bits *bits, int words, double *P) {
  int n = m->n, nh = jn_mech_n_hybrid(m), k = 0;
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++)
      P[(size_t)j * n + i] = i == j;
  if (nh == 0) return JN_OK;
  /* P = I - M^-1 B_S^T G^-1 B_S: the layer's projector on the rows of the identity */
  size_t nd = (size_t)nh * nh + (size_t)nh * n + (size_t)n * n;
  double *G = jn_alloc(m->ctx, nd * sizeof *G + (size_t)nh * (sizeof(int) + sizeof(jn_cons)) +
                                   (size_t)n * sizeof(int));
  if (!G) return JN_ERR_NOMEM;
  double *W = G + (size_t)nh * nh, *R = W + (size_t)nh * n;
  jn_cons *c = (jn_cons *)(R + (size_t)n * n);
  int *idx = (int *)(c + nh), *tpos = idx + nh;
  k = held_set(m, bits, words, idx);
  as_cons(m->hy, idx, k, c);
  for (int i = 0; i < n; i++) {
    tpos[i] = i;
    for (int j = 0; j < n; j++)
      R[(size_t)i * n + j] = i == j;
  }
  jn_cons_project_rows(m, c, k, tpos, n, R, W, G);
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++)
      P[(size_t)j * n + i] = R[(size_t)i * n + j];
  jn_dealloc(m->ctx, G);
  return JN_OK;
}

int jn_mech_hybrid_projector_bits(const jn_mech *m, const jn_bits *branch, double *P) {
  return projector_in(m, branch, full_words(m), P);
}

int jn_mech_hybrid_projector(const jn_mech *m, int branch, double *P) {
  jn_bits w = (jn_bits)(unsigned)branch;
  return projector_in(m, &w, 1, P);
}

int jn_hybrid_basis(jn_ctx *ctx, const jn_mech *m, const jn_bits *branch, double *Z, int *r) {
  int n = m->n, nh = jn_mech_n_hybrid(m), k = 0;
  /* in w = M^1/2 x the constraint rows are B_e M^-1/2: orthonormalise them (Q, k rows), then
   * the unit vectors against Q and the basis so far (twice, for rounding); Z = M^-1/2 W */
  double *Q = jn_calloc(ctx, (size_t)(nh + n) * (size_t)n + 1, sizeof *Q);
  if (!Q) return JN_ERR_NOMEM;
  double *W = Q + (size_t)nh * n;
  for (int i = 0; i < nh; i++) {
    if (!held(&m->hy->it[i], code_in(m, branch, full_words(m), i))) continue;
    double *q = Q + (size_t)k * n;
    memset(q, 0, (size_t)n * sizeof *q);
    int e = m->hy->it[i].e;
    for (int p = m->row[e]; p < m->row[e + 1]; p++)
      q[m->col[p]] += m->val[p] / sqrt(m->mass[m->col[p]]);
    for (int pass = 0; pass < 2; pass++)
      for (int j = 0; j < k; j++) {
        double d = 0.0;
        for (int c = 0; c < n; c++)
          d += q[c] * Q[(size_t)j * n + c];
        for (int c = 0; c < n; c++)
          q[c] -= d * Q[(size_t)j * n + c];
      }
    double norm = 0.0;
    for (int c = 0; c < n; c++)
      norm += q[c] * q[c];
    if (!(sqrt(norm) > 1e-10)) continue; /* a redundant constraint */
    for (int c = 0; c < n; c++)
      q[c] /= sqrt(norm);
    k++;
  }
  int got = 0;
  for (int i = 0; i < n && got < n - k; i++) {
    double *w = W + (size_t)got * n;
    memset(w, 0, (size_t)n * sizeof *w);
    w[i] = 1.0;
    for (int pass = 0; pass < 2; pass++) {
      for (int j = 0; j < k + got; j++) {
        const double *b = j < k ? Q + (size_t)j * n : W + (size_t)(j - k) * n;
        double d = 0.0;
        for (int c = 0; c < n; c++)
          d += w[c] * b[c];
        for (int c = 0; c < n; c++)
          w[c] -= d * b[c];
      }
    }
    double norm = 0.0;
    for (int c = 0; c < n; c++)
      norm += w[c] * w[c];
    if (!(sqrt(norm) > 1e-8)) continue;
    for (int c = 0; c < n; c++)
      w[c] /= sqrt(norm);
    got++;
  }
  for (int j = 0; j < got; j++)
    for (int c = 0; c < n; c++)
      Z[(size_t)j * n + c] = W[(size_t)j * n + c] / sqrt(m->mass[c]);
  *r = got;
  jn_dealloc(ctx, Q);
  return JN_OK;
}
