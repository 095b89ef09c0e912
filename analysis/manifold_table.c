/* The per-branch manifold table: NNM j of the branches of a piecewise model over one master
 * coordinate, computed on first use, since a run visits only some of the 2^guards branches.
 * A branch is a bit vector of any width; the table holds one slot per branch asked for, in
 * the order of first use, found by a hash of the bits (O(1) lookup during a run), so its size
 * is what the motion visits, never 2^guards. It also owns the projection of a state onto a
 * branch's manifold and the start rule on the manifold (which branches are self-consistent at
 * a given amplitude: every branch where there are few enough to try, else the one the start
 * rule leads to). A failed branch keeps its status and message, so the lookup in a simulator
 * callback never repeats an expensive failure. */
#include "jounce/limits.h"
#include "jounce/settle.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "analysis/internal.h"
#include "jounce/modes.h"

typedef struct {
  jn_nnm *nn;    /* NULL until computed */
  int status;    /* 0 not tried, 1 computed, < 0 the failure */
  char *error;   /* the failure's message */
  jn_bits *bits; /* the branch, `words` words */
} slot;

struct jn_nnm_table {
  jn_ctx *ctx;
  jn_mech *mech; /* own copy */
  int nnm, order, master, n_guards, words, n_branches, n_computed;
  slot *slots; /* n_slots in the order of first use */
  int n_slots, cap_slots;
  int *hash; /* cap_hash entries (a power of two): slot index + 1, 0 for empty */
  int cap_hash;
  jn_bits *scratch; /* `words` words: a branch being looked up */
};

static unsigned long hash_bits(const jn_bits *bits, int words) {
  jn_bits h = 1469598103934665603ULL;
  for (int w = 0; w < words; w++) {
    h ^= bits[w];
    h *= 1099511628211ULL;
    h ^= h >> 29;
  }
  return (unsigned long)h;
}

/* The hash position of bits: its slot's entry or the empty entry where it would go. */
static int *hash_find(const jn_nnm_table *t, const jn_bits *bits) {
  unsigned long mask = (unsigned long)t->cap_hash - 1, i = hash_bits(bits, t->words) & mask;
  for (;; i = (i + 1) & mask) {
    int *e = &t->hash[i];
    if (*e == 0 || memcmp(t->slots[*e - 1].bits, bits, (size_t)t->words * sizeof *bits) == 0)
      return e;
  }
}

static int grow_hash(jn_nnm_table *t) {
  int cap = t->cap_hash ? 2 * t->cap_hash : 64;
  int *h = jn_calloc(t->ctx, (size_t)cap, sizeof *h);
  if (!h) return JN_ERR_NOMEM;
  jn_dealloc(t->ctx, t->hash);
  t->hash = h;
  t->cap_hash = cap;
  for (int s = 0; s < t->n_slots; s++)
    *hash_find(t, t->slots[s].bits) = s + 1;
  return JN_OK;
}

int jn_an_table_slot(jn_nnm_table *t, const jn_bits *bits, int *out) {
  int *e = hash_find(t, bits);
  if (*e) {
    *out = *e - 1;
    return JN_OK;
  }
  int branch, status = jn_an_branch_read(t->ctx, t->mech, bits, &branch);
  if (status != JN_OK) return status;
  /* a branch where an on-off damper slides has NNMs of its origin (analysis/nnm_front.c),
   * but a motion enters its surface with the reference R x anywhere, and the sliding flow's
   * equilibrium moves with R x: the manifold of the origin is not the one it follows */
  for (int j = 0; j < t->n_guards; j++)
    if (JN_BITS_GET(bits, j) && t->mech->gspec[j].on == JN_GUARD_ON_SLIDE) {
      char name[64];
      jn_bits_format(bits, t->n_guards, name, sizeof name);
      return jn_fail(t->ctx, JN_ERR_INPUT,
                     "branch %s: damper %s slides on its switching surface there, entered with "
                     "its reference position R x anywhere, where the manifold of the origin "
                     "(jounce nnm --branch %s) does not pass: reduced models through a sliding "
                     "branch are not yet there; take the branch without bit %d",
                     name, t->mech->ename[t->mech->guard_el[j]], name, j);
    }
  if (t->n_slots == JN_TABLE_MAX_BRANCHES)
    return jn_fail(t->ctx, JN_ERR_INPUT,
                   "manifold table: the motion visited more than %d branches (a manifold each)",
                   JN_TABLE_MAX_BRANCHES);
  void *items = t->slots;
  status = jn_an_room(t->ctx, &items, &t->cap_slots, t->n_slots, sizeof *t->slots, 16);
  t->slots = items;
  if (status != JN_OK) return status;
  slot *s = &t->slots[t->n_slots];
  memset(s, 0, sizeof *s);
  if (!(s->bits = jn_calloc(t->ctx, (size_t)t->words, sizeof *s->bits))) return JN_ERR_NOMEM;
  memcpy(s->bits, bits, (size_t)t->words * sizeof *bits);
  t->n_slots++;
  /* at most half full, so that the probes stay short */
  if (2 * t->n_slots > t->cap_hash) {
    if ((status = grow_hash(t)) != JN_OK) {
      jn_dealloc(t->ctx, s->bits);
      t->n_slots--;
      return status;
    }
  } else {
    *e = t->n_slots;
  }
  *out = t->n_slots - 1;
  return JN_OK;
}

const jn_bits *jn_an_table_slot_bits(const jn_nnm_table *t, int s) {
  return s >= 0 && s < t->n_slots ? t->slots[s].bits : NULL;
}
const jn_nnm *jn_an_table_slot_peek(const jn_nnm_table *t, int s) {
  return s >= 0 && s < t->n_slots ? t->slots[s].nn : NULL;
}

int jn_an_table_slot_get(jn_nnm_table *t, int s, const jn_nnm **out) {
  *out = NULL;
  if (s < 0 || s >= t->n_slots)
    return jn_fail(t->ctx, JN_ERR_INTERNAL, "manifold table: no branch numbered %d", s);
  slot *sl = &t->slots[s];
  if (sl->status == 1) {
    *out = sl->nn;
    return JN_OK;
  }
  if (sl->status < 0)
    return jn_fail(t->ctx, sl->status, "%s", sl->error ? sl->error : "out of memory");
  jn_nnm *nn = NULL;
  int status = jn_nnm_create_bits(t->ctx, t->mech, sl->bits, t->nnm, t->master, t->order, &nn);
  if (status != JN_OK) {
    /* out of memory is not a property of the branch: do not remember it */
    if (status == JN_ERR_NOMEM) return status;
    char msg[512], name[80];
    jn_bits_format(sl->bits, t->n_guards, name, sizeof name);
    snprintf(msg, sizeof msg, "branch %s: %s", name, jn_ctx_errmsg(t->ctx));
    sl->status = status;
    sl->error = jn_strdup(t->ctx, msg);
    return jn_fail(t->ctx, status, "%s", msg);
  }
  sl->nn = nn;
  sl->status = 1;
  t->n_computed++;
  *out = nn;
  return JN_OK;
}

int jn_nnm_table_create(jn_ctx *ctx, const jn_mech *m, int nnm, int master, int order,
                        jn_nnm_table **out) {
  int ng = jn_mech_n_guards(m), n = jn_mech_ndof(m), status = JN_OK;
  jn_modes *md = NULL;
  jn_nnm_table *t = NULL;
  *out = NULL;
  if ((status = jn_an_smooth_check(ctx, m, "NNM settling")) != JN_OK) return status;
  if (order < 1 || order > JN_NNM_MAX_ORDER)
    return jn_fail(ctx, JN_ERR_INPUT, "order %d: out of range, allowed 1 .. %d", order,
                   JN_NNM_MAX_ORDER);
  if (master < -1 || master >= n)
    return jn_fail(ctx, JN_ERR_INPUT, "master coordinate %d: out of range, 0 .. %d", master, n - 1);
  if (master < 0) {
    if ((status = jn_modes_damped(ctx, m, 0, &md)) != JN_OK) return status;
    if (nnm < 1 || nnm > jn_modes_count(md)) {
      status = jn_fail(ctx, JN_ERR_INPUT, "NNM %d: out of range, branch 0 has modes 1 .. %d", nnm,
                       jn_modes_count(md));
      goto cleanup;
    }
    master = jn_modes_dominant(md, nnm - 1);
  } else if (nnm < 1) {
    return jn_fail(ctx, JN_ERR_INPUT, "NNM %d: the modes are numbered from 1", nnm);
  }
  if (!(t = jn_calloc(ctx, 1, sizeof *t))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  t->ctx = ctx;
  t->nnm = nnm;
  t->order = order;
  t->master = master;
  t->n_guards = ng;
  t->words = jn_an_branch_words(m);
  t->n_branches = ng <= JN_BRANCH_MAX_BITS ? 1 << ng : -1;
  if ((status = jn_mech_clone(ctx, m, &t->mech)) != JN_OK || (status = grow_hash(t)) != JN_OK)
    goto cleanup;
  if (!(t->scratch = jn_calloc(ctx, (size_t)t->words, sizeof *t->scratch))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  *out = t;
  t = NULL;

cleanup:
  if (status == JN_ERR_NOMEM) jn_fail(ctx, JN_ERR_NOMEM, "out of memory creating a manifold table");
  jn_nnm_table_free(t);
  jn_modes_free(md);
  return status;
}

void jn_nnm_table_free(jn_nnm_table *t) {
  if (!t) return;
  jn_ctx *ctx = t->ctx;
  for (int s = 0; s < t->n_slots; s++) {
    jn_nnm_free(t->slots[s].nn);
    jn_dealloc(ctx, t->slots[s].error);
    jn_dealloc(ctx, t->slots[s].bits);
  }
  jn_dealloc(ctx, t->slots);
  jn_dealloc(ctx, t->hash);
  jn_dealloc(ctx, t->scratch);
  jn_mech_free(t->mech);
  jn_dealloc(ctx, t);
}

const jn_mech *jn_nnm_table_mech(const jn_nnm_table *t) { return t->mech; }
int jn_nnm_table_n_branches(const jn_nnm_table *t) { return t->n_branches; }
int jn_nnm_table_n_guards(const jn_nnm_table *t) { return t->n_guards; }
int jn_nnm_table_nnm(const jn_nnm_table *t) { return t->nnm; }
int jn_nnm_table_order(const jn_nnm_table *t) { return t->order; }
int jn_nnm_table_master(const jn_nnm_table *t) { return t->master; }
int jn_nnm_table_n_computed(const jn_nnm_table *t) { return t->n_computed; }
int jn_nnm_table_n_visited(const jn_nnm_table *t) { return t->n_slots; }

/* The bits of int branch `branch` in the scratch words (the low bits; the others clear). */
static const jn_bits *int_bits(const jn_nnm_table *t, int branch) {
  memset(t->scratch, 0, (size_t)t->words * sizeof *t->scratch);
  t->scratch[0] = (jn_bits)(unsigned)branch;
  return t->scratch;
}

/* The slot of int branch `branch`, without creating it (-1 when never asked for). */
static int find_int(const jn_nnm_table *t, int branch) {
  if (branch < 0 || (t->n_branches > 0 && branch >= t->n_branches)) return -1;
  return *hash_find(t, int_bits(t, branch)) - 1;
}

const jn_nnm *jn_nnm_table_peek(const jn_nnm_table *t, int branch) {
  return jn_an_table_slot_peek(t, find_int(t, branch));
}

int jn_nnm_table_get_bits(jn_nnm_table *t, const jn_bits *bits, const jn_nnm **out) {
  int s, status = jn_an_table_slot(t, bits, &s);
  *out = NULL;
  return status != JN_OK ? status : jn_an_table_slot_get(t, s, out);
}

int jn_nnm_table_get(jn_nnm_table *t, int branch, const jn_nnm **out) {
  *out = NULL;
  if (branch < 0 || (t->n_branches > 0 && branch >= t->n_branches))
    return jn_fail(t->ctx, JN_ERR_INPUT, "branch %d: out of range, the model has branches 0 .. %d",
                   branch, t->n_branches > 0 ? t->n_branches - 1 : 0x7fffffff);
  return jn_nnm_table_get_bits(t, int_bits(t, branch), out);
}

int jn_nnm_table_fill(jn_nnm_table *t) {
  if (t->n_guards > JN_TABLE_MAX_ENUM_GUARDS)
    return jn_fail(t->ctx, JN_ERR_INPUT,
                   "manifold table: %d guards, every branch's NNM is computed for at most %d "
                   "(2^%d manifolds)",
                   t->n_guards, JN_TABLE_MAX_ENUM_GUARDS, JN_TABLE_MAX_ENUM_GUARDS);
  int first = JN_OK;
  char msg[512] = "";
  for (int b = 0; b < t->n_branches; b++) {
    const jn_nnm *nn;
    int status = jn_nnm_table_get(t, b, &nn);
    if (status != JN_OK && first == JN_OK) {
      first = status;
      snprintf(msg, sizeof msg, "%s", jn_ctx_errmsg(t->ctx));
    }
  }
  return first == JN_OK ? JN_OK : jn_fail(t->ctx, first, "%s", msg);
}

int jn_nnm_table_project(jn_nnm_table *t, int branch, const double *y, double *w,
                         double *y_manifold, double *delta) {
  const jn_nnm *nn;
  int status = jn_nnm_table_get(t, branch, &nn);
  if (status != JN_OK) return status;
  double wl[4], ym[JN_NNM_MAX_STATES];
  jn_nnm_masters(nn, y, wl);
  if (w) memcpy(w, wl, 2 * sizeof *w);
  if (y_manifold) {
    jn_nnm_eval(nn, wl, ym);
    memcpy(y_manifold, ym, (size_t)(2 * jn_nnm_ndof(nn)) * sizeof *ym);
  }
  if (delta) *delta = jn_nnm_deviation(nn, y, NULL);
  return JN_OK;
}

int jn_an_table_entered(jn_nnm_table *t, int s, double amp, int *e) {
  const jn_nnm *nn;
  int status = jn_an_table_slot_get(t, s, &nn);
  *e = -1;
  if (status == JN_ERR_NOMEM) return status;
  if (status != JN_OK) return JN_OK; /* no NNM j in this branch: it cannot be the start */
  double w[4] = {amp, 0.0, 0.0, 0.0}, y[JN_NNM_MAX_STATES];
  jn_nnm_eval(nn, w, y);
  if ((status = jn_mech_initial_bits(t->mech, y, t->scratch)) != JN_OK) return status;
  return jn_an_table_slot(t, t->scratch, e);
}

int jn_nnm_table_consistent(jn_nnm_table *t, double amp, int *branches, int *n, int *entered) {
  *n = 0;
  if (!isfinite(amp) || amp == 0.0)
    return jn_fail(t->ctx, JN_ERR_INPUT, "start amplitude %g: must be finite and non-zero", amp);
  if (t->n_guards > JN_TABLE_MAX_ENUM_GUARDS)
    return jn_fail(t->ctx, JN_ERR_INPUT,
                   "manifold table: %d guards, the branches are tried one by one for at most %d "
                   "(jn_nnm_table_start follows the start rule instead)",
                   t->n_guards, JN_TABLE_MAX_ENUM_GUARDS);
  for (int b = 0; b < t->n_branches; b++) {
    int s, e, status = jn_an_table_slot(t, int_bits(t, b), &s);
    /* a branch the analyses refuse (a sliding damper's) has no NNM j: it cannot be the start */
    if (status == JN_ERR_INPUT) {
      if (entered) entered[b] = -1;
      continue;
    }
    if (status != JN_OK || (status = jn_an_table_entered(t, s, amp, &e)) != JN_OK) return status;
    int eb = e < 0 ? -1 : (int)t->slots[e].bits[0];
    if (entered) entered[b] = eb;
    if (eb == b) branches[(*n)++] = b;
  }
  jn_ctx_clear(t->ctx); /* the failures of branches without the NNM were expected */
  return JN_OK;
}

/* Appends " -> NAME" (or NAME first) to the path text. */
static void path_add(const jn_nnm_table *t, int s, char *path, size_t len) {
  size_t at = strlen(path);
  if (at + 8 >= len) return;
  if (at) at += (size_t)snprintf(path + at, len - at, " -> ");
  jn_bits_format(t->slots[s].bits, t->n_guards, path + at, len - at);
}

int jn_an_table_start(jn_nnm_table *t, double amp, int *start, char *path, size_t len) {
  int s, status, seen[JN_TABLE_START_STEPS];
  *start = -1;
  path[0] = '\0';
  if (!isfinite(amp) || amp == 0.0)
    return jn_fail(t->ctx, JN_ERR_INPUT, "start amplitude %g: must be finite and non-zero", amp);
  memset(t->scratch, 0, (size_t)t->words * sizeof *t->scratch);
  if ((status = jn_an_table_slot(t, t->scratch, &s)) != JN_OK) return status;
  /* b -> the branch b's point enters, from branch 0, until a branch enters itself; a path that
   * comes back to a branch, or reaches one without the NNM, has no self-consistent end */
  for (int k = 0; k < JN_TABLE_START_STEPS; k++) {
    int e;
    seen[k] = s;
    path_add(t, s, path, len);
    if ((status = jn_an_table_entered(t, s, amp, &e)) != JN_OK) return status;
    if (e == s) {
      *start = s;
      break;
    }
    if (e < 0) {
      snprintf(path + strlen(path), len - strlen(path), " (no such NNM)");
      break;
    }
    int again = 0;
    for (int i = 0; i <= k && !again; i++)
      again = seen[i] == e;
    if (again) {
      path_add(t, e, path, len);
      break;
    }
    s = e;
  }
  jn_ctx_clear(t->ctx); /* the failures of branches without the NNM were expected */
  return JN_OK;
}
