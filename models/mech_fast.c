/* The mechanical form's flow specialised per model (models/mech_fast.h). At creation the
 * elements are cut into runs of consecutive elements with the same row length, spring kind
 * (linear, odd of degree 3 or 5-7, general) and damper form (none, c1 V, V (c1 + c3 V^2), or
 * the general f0 + d0 + V (c1 + c3 V^2)), and each run's effective laws (models/kernel.h) are
 * laid out as plain coefficients, one block per state of the run's guards (a run's guards are
 * consecutive bits of the branch, since guards are numbered in element order). A call then
 * reads each run's state from the branch once and evaluates the run with its row length,
 * spring, damper form and, for rows +1 first and -1 last, those unit coefficients fixed at
 * compile time: no law pointer, no row offsets, no terms known to be zero, no products by +-1.
 * The elements stay in their order and every kept operation is the general kernel's, in its
 * order (the terms dropped only ever add or multiply a zero or multiply by +-1), so the
 * numbers are jn_kernel_accel's up to the sign of a zero; tests/test_mech_fast.c holds them
 * equal on every preset. A driven model (a road, harmonic forces) takes the same runs with the
 * road's shift of every deflection and rate added where the general kernel adds it
 * (jn_kernel_accel_shift): the coefficients do not depend on the road, so the road may be set
 * or changed after the flow is made. */
#include "models/mech_fast.h"

#include <string.h>

/* Row lengths unrolled at compile time (a full car's corners have 4 terms, an anti-roll bar
 * 3, a network's links 2, its grounded elements and the tyres 1); any other length loops. */
enum { NT_1, NT_2, NT_3, NT_4, NT_ANY, NT_KINDS };
/* A spring of degree <= 1 is k1 U; an odd one (no even term in any state of the run) of
 * degree 3, or 5 to 7, is U (k1 + U2 (k3 + ...)) with its degree fixed at compile time (a
 * degree 5 as a degree 7 with k7 = 0: the extra step adds k5 to 0 U2, exactly); any other is
 * jn_spring_eval from its degree. */
enum { SPRING_LINEAR, SPRING_ODD3, SPRING_ODD7, SPRING_POLY, SPRING_KINDS };
/* coefficients a spring kind keeps (POLY: deg + 1, k0 = 0 first, so that c[p] = k_p) */
static const int spring_coefs[SPRING_POLY] = {1, 2, 4};
/* The damper forms, each the general law with terms that are zero in every state dropped:
 * NONE F = spring; LINEAR + c1 V; CUBIC + V (c1 + c3 V^2); FULL f0 + (spring + (d0 + V (c1 +
 * c3 V^2))), the kernel's own formula (stops, contacts, valves). */
enum { DAMPER_NONE, DAMPER_LINEAR, DAMPER_CUBIC, DAMPER_FULL, DAMPER_KINDS };
static const int damper_coefs[DAMPER_KINDS] = {0, 1, 2, 4};

/* what one step of a kind's row part adds to it */
#define ROW_STRIDE (SPRING_KINDS * DAMPER_KINDS)

/* Most guards a run of several elements may have (one element alone may have more): its
 * coefficients take 2^guards blocks, so this bounds the table at 16 times the elements'
 * coefficients (the full car's four dampers make one run). */
#define RUN_MAX_GUARDS 4

typedef struct {
  int kind;       /* (row * SPRING_KINDS + spring) * DAMPER_KINDS + damper, row (nt kind * 2 +
                     shared) * 2 + unit */
  int nt, deg;    /* terms per element, spring degree (>= 1; 3 or 7 for the odd kinds) */
  int e0, count;  /* elements e0 .. e0 + count - 1 */
  int stride;     /* coefficients per element: the spring's, then the damper's */
  int k0;         /* the run's first term in the mechanical form's col / val */
  const int *col; /* m->col + k0, m->val + k0 */
  const double *val;
  int word;       /* its guards: bits shift .. of word `word` of the branch (and of the next */
  unsigned shift; /* one where `two`), masked (mask 0: no guards, one block) */
  int two;
  jn_bits mask;
  long coef;  /* offset of its first block in jn_mech_fast.coef */
  long block; /* count * stride: one block per state of its guards */
} run;

struct jn_mech_fast {
  const jn_mech *m;
  int nrun;
  run *runs;
  double *coef;
};

static int nt_kind(int nt) {
  return nt >= 1 && nt <= 4 ? nt - 1 : NT_ANY; /* NT_1 .. NT_4 are 0 .. 3 */
}

/* What element e is, as a run sees it: its row kind, spring kind and degree (the highest over
 * the states of its guards; at least 1; 3 or 7 for the odd kinds) and damper form. */
static void classify(const jn_mech *m, int e, int *ntk, int *spring, int *deg, int *damper) {
  const jn_elaw *l = m->eff + m->eoff[e];
  int ns = 1 << m->gcount[e], d = 1, even = 0, f0 = 0, c1 = 0, c3 = 0;
  for (int s = 0; s < ns; s++) {
    if (l[s].deg > d) d = l[s].deg;
    for (int p = 2; p <= l[s].deg; p += 2)
      even |= l[s].k[p] != 0.0;
    f0 |= l[s].f0 != 0.0 || l[s].d0 != 0.0;
    c1 |= l[s].c1 != 0.0;
    c3 |= l[s].c3 != 0.0;
  }
  *ntk = nt_kind(m->row[e + 1] - m->row[e]);
  *spring = d == 1          ? SPRING_LINEAR
            : even || d > 7 ? SPRING_POLY
            : d == 3        ? SPRING_ODD3
                            : SPRING_ODD7;
  *deg = *spring == SPRING_ODD7 ? 7 : d;
  *damper = f0 ? DAMPER_FULL : c3 ? DAMPER_CUBIC : c1 ? DAMPER_LINEAR : DAMPER_NONE;
}

/* Element e's coefficients in the state `st` of its guards: its spring's (k1, k3, .. for the
 * odd kinds; k0 = 0, k1 .. k_deg for POLY), then its damper's. */
static void put_coefs(const jn_mech *m, int e, unsigned st, int spring, int deg, int damper,
                      double *c) {
  const jn_elaw *l = m->eff + m->eoff[e] + st;
  int nk = spring == SPRING_POLY ? deg + 1 : spring_coefs[spring];
  for (int i = 0; i < nk; i++)
    c[i] = l->k[spring == SPRING_POLY ? i : 2 * i + 1]; /* k[0] is 0 */
  double *d = c + nk;
  switch (damper) {
  case DAMPER_LINEAR: d[0] = l->c1; break;
  case DAMPER_CUBIC: d[0] = l->c1, d[1] = l->c3; break;
  case DAMPER_FULL: d[0] = l->f0, d[1] = l->d0, d[2] = l->c1, d[3] = l->c3; break;
  default: break;
  }
}

/* The rows whose runs also come with unit coefficients (a run's `unit` bit): every element's
 * first term is +1 and, with two terms or more, its last -1, the relative deflection x_a - x_b
 * of a body's corner over a wheel, a network's link, or a tyre's x alone. Multiplying by +-1
 * is exact, so these runs leave those products out and take the same numbers. (NT kind, NT,
 * shared), as ROW_KINDS. */
#define UNIT_ROWS(X) X(NT_1, 1, 0) X(NT_2, 2, 0) X(NT_2, 2, 1) X(NT_4, 4, 1)
#define UNIT_ROW(NTK, NT, SH) (NTK) * 2 + (SH),
static const int unit_rows[] = {UNIT_ROWS(UNIT_ROW)};

/* Non-zero when the run of `count` elements of `nt` terms from term k0 has unit coefficients
 * (UNIT_ROWS) and its row kind is one of those unrolled with them. */
static int unit_row(const jn_mech *m, int k0, int nt, int count, int row) {
  int listed = 0;
  for (size_t i = 0; i < sizeof unit_rows / sizeof *unit_rows; i++)
    listed |= unit_rows[i] == row;
  for (int i = 0; listed && i < count; i++) {
    const double *w = m->val + k0 + i * nt;
    if (w[0] != 1.0 || (nt > 1 && w[nt - 1] != -1.0)) return 0;
  }
  return listed;
}

/* Non-zero when the `count` elements of `nt` terms from term k0 on (2 <= nt <= 4) have the
 * same coordinates in all their terms but the last: corners of one body (the full car's four,
 * on z, alpha, beta), springs from one mass. Their run loads those coordinates once and keeps
 * their accelerations in registers across its elements. */
static int shares(const jn_mech *m, int k0, int nt, int count) {
  if (nt < 2 || nt > 4 || count < 2) return 0;
  for (int i = 1; i < count; i++)
    for (int k = 0; k < nt - 1; k++)
      if (m->col[k0 + i * nt + k] != m->col[k0 + k]) return 0;
  return 1;
}

/* The runs of m into f->runs (f->nrun of them), their coefficient offsets, and the total
 * number of coefficients; runs NULL only counts. */
static long cut_runs(const jn_mech *m, run *runs, int *nrun) {
  int nr = 0;
  long total = 0;
  run cur = {0};
  int open = 0, gfirst = 0, gcount = 0;
  for (int e = 0; e <= m->ne; e++) {
    int ntk = 0, spring = 0, deg = 0, damper = 0, g = e < m->ne ? m->gcount[e] : 0;
    if (e < m->ne) classify(m, e, &ntk, &spring, &deg, &damper);
    int kind = (ntk * 4 * SPRING_KINDS + spring) * DAMPER_KINDS + damper;
    int fits = open && kind == cur.kind && deg == cur.deg && gcount + g <= RUN_MAX_GUARDS;
    if (open && (e == m->ne || !fits)) {
      int shared = shares(m, cur.k0, cur.nt, cur.count), row = cur.kind / ROW_STRIDE / 2;
      cur.kind += shared * 2 * ROW_STRIDE;
      if (unit_row(m, cur.k0, cur.nt, cur.count, row + shared)) cur.kind += ROW_STRIDE;
      cur.word = gfirst >> 6;
      cur.shift = (unsigned)(gfirst & 63);
      cur.two = (int)cur.shift + gcount > 64;
      cur.mask = gcount ? (((jn_bits)1 << gcount) - 1) : 0;
      cur.coef = total;
      cur.block = (long)cur.count * cur.stride;
      total += (long)(cur.mask + 1) * cur.block;
      if (runs) runs[nr] = cur;
      nr++;
      open = 0;
    }
    if (e == m->ne) break;
    if (!open) {
      cur.kind = kind;
      cur.nt = m->row[e + 1] - m->row[e];
      cur.deg = deg;
      cur.count = 0;
      cur.stride = (spring == SPRING_POLY ? deg + 1 : spring_coefs[spring]) + damper_coefs[damper];
      cur.k0 = m->row[e];
      cur.e0 = e;
      gfirst = gcount = 0;
      open = 1;
    }
    if (g && !gcount) gfirst = m->gfirst[e];
    gcount += g;
    cur.count++;
  }
  *nrun = nr;
  return total;
}

/* The coefficients of run r, one block per state of its guards. */
static void fill_run(const jn_mech *m, const run *r, int e0, double *coef) {
  int damper = r->kind % DAMPER_KINDS, spring = r->kind / DAMPER_KINDS % SPRING_KINDS;
  int gbase = (int)r->shift + 64 * r->word;
  for (jn_bits st = 0; st <= r->mask; st++) {
    double *c = coef + r->coef + (long)st * r->block;
    for (int i = 0; i < r->count; i++) {
      int e = e0 + i, g = m->gcount[e];
      unsigned s = g ? (unsigned)(st >> (m->gfirst[e] - gbase)) & ((1u << g) - 1u) : 0u;
      put_coefs(m, e, s, spring, r->deg, damper, c + (long)i * r->stride);
    }
  }
}

static void general_where_missing(jn_mech_fast *f);

int jn_mech_fast_create(const jn_mech *m, jn_mech_fast **out) {
  jn_ctx *ctx = m->ctx;
  *out = NULL;
  jn_mech_fast *f = jn_calloc(ctx, 1, sizeof *f);
  if (!f) return JN_ERR_NOMEM;
  f->m = m;
  long total = cut_runs(m, NULL, &f->nrun);
  f->runs = jn_calloc(ctx, (size_t)f->nrun + 1, sizeof *f->runs);
  f->coef = jn_calloc(ctx, (size_t)total + 1, sizeof *f->coef);
  if (!f->runs || !f->coef) {
    jn_mech_fast_free(f);
    return JN_ERR_NOMEM;
  }
  cut_runs(m, f->runs, &f->nrun);
  for (int r = 0; r < f->nrun; r++) {
    fill_run(m, &f->runs[r], f->runs[r].e0, f->coef);
    f->runs[r].col = m->col + f->runs[r].k0;
    f->runs[r].val = m->val + f->runs[r].k0;
  }
  general_where_missing(f);
  *out = f;
  return JN_OK;
}

int jn_mech_fast_runs(const jn_mech_fast *f, int *shared) {
  *shared = 0;
  for (int q = 0; q < f->nrun; q++)
    *shared += f->runs[q].kind / ROW_STRIDE / 2 % 2;
  return f->nrun;
}

void jn_mech_fast_free(jn_mech_fast *f) {
  if (!f) return;
  jn_ctx *ctx = f->m->ctx;
  jn_dealloc(ctx, f->runs);
  jn_dealloc(ctx, f->coef);
  jn_dealloc(ctx, f);
}

/* The elements of one run, with its row length NT (0: r->nt at run time), whether its
 * elements share all coordinates but the last (SHARED; shares()), whether its coefficients are
 * unit ones (UNIT; UNIT_ROWS), spring SPRING and damper DAMPER fixed at compile time. Each
 * row sum starts from its first product (the general kernel's 0 + p differs from p only in
 * the sign of a zero). The shared coordinates' accelerations take the run's
 * subtractions in a register in element order, which is the order they take them in a[]:
 * no other term of the run touches them (a row names a coordinate once). sh (the run's first
 * element's dU; its dV ne further on) is the road's shift, NULL (known at compile time in each
 * caller) without one: added after the row sums, as the general kernel adds it, to every
 * element, on the road or not (a zero shift leaves the sum as it is). */
static inline __attribute__((always_inline)) void
run_elements(int NT, int SHARED, int UNIT, int SPRING, int DAMPER, const run *r,
             const int *restrict col, const double *restrict val, const double *restrict c,
             const double *restrict x, const double *restrict v, const double *restrict sh, int ne,
             double *restrict a) {
  int nt = NT ? NT : r->nt, deg = r->deg, stride = r->stride, S = SHARED ? NT - 1 : 0;
  double xs[3] = {0}, vs[3] = {0}, acc[3] = {0};
  const int *col0 = col;
  for (int k = 0; k < S; k++) {
    xs[k] = x[col0[k]];
    vs[k] = v[col0[k]];
    acc[k] = a[col0[k]];
  }
  for (int i = 0; i < r->count; i++, col += nt, val += nt, c += stride) {
    /* term k's coefficient: +1 first and -1 last in a unit run, which the compiler folds */
#define W(k) (UNIT && (k) == 0 ? 1.0 : UNIT && (k) == NT - 1 ? -1.0 : val[k])
#define XK(k) ((k) < S ? xs[k] : x[col[k]])
#define VK(k) ((k) < S ? vs[k] : v[col[k]])
    double U = W(0) * XK(0), V = DAMPER != DAMPER_NONE ? W(0) * VK(0) : 0.0;
#pragma GCC unroll 4
    for (int k = 1; k < nt; k++) {
      U += W(k) * XK(k);
      if (DAMPER != DAMPER_NONE) V += W(k) * VK(k);
    }
    if (sh) {
      U += sh[i];
      if (DAMPER != DAMPER_NONE) V += sh[ne + i];
    }
    double s, F, U2 = U * U;
    const double *d = c + (SPRING == SPRING_POLY ? deg + 1 : spring_coefs[SPRING]);
    switch (SPRING) {
    case SPRING_LINEAR: s = c[0] * U; break;
    case SPRING_ODD3: s = U * (c[1] * U2 + c[0]); break;
    case SPRING_ODD7: s = U * (((c[3] * U2 + c[2]) * U2 + c[1]) * U2 + c[0]); break;
    default: s = jn_spring_eval(c, deg, U); break;
    }
    switch (DAMPER) {
    case DAMPER_LINEAR: F = s + V * d[0]; break;
    case DAMPER_CUBIC: F = s + V * (d[0] + d[1] * V * V); break;
    case DAMPER_FULL: F = d[0] + (s + (d[1] + V * (d[2] + d[3] * V * V))); break;
    default: F = s; break;
    }
#pragma GCC unroll 4
    for (int k = 0; k < nt; k++) {
      if (k < S)
        acc[k] -= W(k) * F;
      else
        a[col[k]] -= W(k) * F;
    }
#undef W
#undef XK
#undef VK
  }
  for (int k = 0; k < S; k++)
    a[col0[k]] = acc[k];
}

/* One function per kind, instantiated from run_elements with and without the road's shift,
 * and a table of them by kind: each is a small function of its own (one function holding
 * every kind inlined behind a switch took the sanitizer builds many minutes to compile), and
 * a call costs an indirect call where the switch cost an indirect jump. */
typedef void (*run_fn)(const run *r, const double *c, const double *x, const double *v,
                       const double *sh, int ne, double *a);
#define KIND(NTK, SH, UN, SP, DM)                                                                  \
  (((((NTK)*2 + (SH)) * 2 + (UN)) * SPRING_KINDS + (SP)) * DAMPER_KINDS + (DM))
#define RUN_NAME(NTK, SH, UN, SP, DM) run_##NTK##_##SH##_##UN##_##SP##_##DM
#define RUN_DEF(NTK, NT, SH, UN, SP, DM)                                                           \
  static void RUN_NAME(NTK, SH, UN, SP, DM)(const run *r, const double *c, const double *x,        \
                                            const double *v, const double *sh, int ne,             \
                                            double *a) {                                           \
    if (sh)                                                                                        \
      run_elements(NT, SH, UN, SP, DM, r, r->col, r->val, c, x, v, sh, ne, a);                     \
    else                                                                                           \
      run_elements(NT, SH, UN, SP, DM, r, r->col, r->val, c, x, v, NULL, ne, a);                   \
  }
#define RUN_TAB(NTK, NT, SH, UN, SP, DM)                                                           \
  [KIND(NTK, SH, UN, SP, DM)] = RUN_NAME(NTK, SH, UN, SP, DM),
#define RUN_DAMPERS(L, NTK, NT, SH, UN, SP)                                                        \
  L(NTK, NT, SH, UN, SP, DAMPER_NONE)                                                              \
  L(NTK, NT, SH, UN, SP, DAMPER_LINEAR)                                                            \
  L(NTK, NT, SH, UN, SP, DAMPER_CUBIC)                                                             \
  L(NTK, NT, SH, UN, SP, DAMPER_FULL)
#define RUN_SPRINGS(L, NTK, NT, SH, UN)                                                            \
  RUN_DAMPERS(L, NTK, NT, SH, UN, SPRING_LINEAR)                                                   \
  RUN_DAMPERS(L, NTK, NT, SH, UN, SPRING_ODD3)                                                     \
  RUN_DAMPERS(L, NTK, NT, SH, UN, SPRING_ODD7)                                                     \
  RUN_DAMPERS(L, NTK, NT, SH, UN, SPRING_POLY)
/* The row kinds unrolled at compile time, (NT kind, NT, shared), for each pass over the runs
 * (the flow, the energy); NT_ANY is each pass's default. */
#define ROW_KINDS(X)                                                                               \
  X(NT_1, 1, 0) X(NT_2, 2, 0) X(NT_2, 2, 1) X(NT_3, 3, 0) X(NT_3, 3, 1) X(NT_4, 4, 0) X(NT_4, 4, 1)
#define DEF_ROW(NTK, NT, SH) RUN_SPRINGS(RUN_DEF, NTK, NT, SH, 0)
#define DEF_UNIT(NTK, NT, SH) RUN_SPRINGS(RUN_DEF, NTK, NT, SH, 1)
#define TAB_ROW(NTK, NT, SH) RUN_SPRINGS(RUN_TAB, NTK, NT, SH, 0)
#define TAB_UNIT(NTK, NT, SH) RUN_SPRINGS(RUN_TAB, NTK, NT, SH, 1)
ROW_KINDS(DEF_ROW)
UNIT_ROWS(DEF_UNIT)
DEF_ROW(NT_ANY, 0, 0)
static const run_fn run_fns[KIND(NT_KINDS, 0, 0, 0, 0)] = {ROW_KINDS(TAB_ROW) UNIT_ROWS(TAB_UNIT)
                                                               TAB_ROW(NT_ANY, 0, 0)};

/* Every kind cut_runs makes has its function; one without would take the general row's. */
static void general_where_missing(jn_mech_fast *f) {
  for (int q = 0; q < f->nrun; q++) {
    run *r = &f->runs[q];
    if (!run_fns[r->kind])
      r->kind = KIND(NT_ANY, 0, 0, r->kind / DAMPER_KINDS % SPRING_KINDS, r->kind % DAMPER_KINDS);
  }
}

/* One body for the flow with and without the road's shift (sh NULL), inlined into each. */
static inline __attribute__((always_inline)) void fast_accel(const jn_mech_fast *f, const double *y,
                                                             const jn_bits *bits, const double *sh,
                                                             double *a) {
  const jn_mech *m = f->m;
  const double *x = y, *v = y + m->n;
  int ne = m->ne;
  for (int i = 0; i < m->n; i++)
    a[i] = 0.0;
  for (int q = 0; q < f->nrun; q++) {
    const run *r = &f->runs[q];
    jn_bits st = 0;
    if (r->mask) {
      st = bits[r->word] >> r->shift;
      if (r->two) st |= bits[r->word + 1] << (64 - r->shift);
      st &= r->mask;
    }
    run_fns[r->kind](r, f->coef + r->coef + (long)st * r->block, x, v, sh ? sh + r->e0 : NULL, ne,
                     a);
  }
  if (m->nref) jn_kernel_ref_forces(m, bits, v, a);
  for (int i = 0; i < m->n; i++)
    a[i] *= m->imass[i]; /* as jn_kernel_accel */
}

void jn_mech_fast_accel(const jn_mech_fast *f, const double *y, const jn_bits *bits, double *a) {
  fast_accel(f, y, bits, NULL, a);
}

void jn_mech_fast_accel_shift(const jn_mech_fast *f, const double *y, const jn_bits *bits,
                              const double *sh, double *a) {
  fast_accel(f, y, bits, sh, a);
}

/* The potentials of one run's elements added to E in element order, each at U = B_e x summed
 * as jn_kernel_row_dot sums it (from 0, term by term): the shared coordinates are only held in
 * registers, so the numbers are jn_mech_energy's. */
static inline __attribute__((always_inline)) double
run_energy(int NT, int SHARED, const run *r, const jn_epot *restrict pot, const int *restrict col,
           const double *restrict val, const double *restrict x, double E) {
  int nt = NT ? NT : r->nt, S = SHARED ? NT - 1 : 0;
  double xs[3] = {0};
  for (int k = 0; k < S; k++)
    xs[k] = x[col[k]];
  for (int i = 0; i < r->count; i++, col += nt, val += nt) {
    double U = 0.0;
#pragma GCC unroll 4
    for (int k = 0; k < nt; k++)
      U += val[k] * (k < S ? xs[k] : x[col[k]]);
    E += jn_epot_eval(&pot[i], U);
  }
  return E;
}

#define ENERGY_CASE(NTK, NT, SH)                                                                   \
  case (NTK)*2 + (SH): E = run_energy(NT, SH, r, pot, col, val, y, E); break;

double jn_mech_fast_energy(const jn_mech_fast *f, const double *y) {
  const jn_mech *m = f->m;
  double E = 0.0;
  for (int i = 0; i < m->n; i++)
    E += 0.5 * m->mass[i] * y[m->n + i] * y[m->n + i];
  for (int q = 0; q < f->nrun; q++) {
    const run *r = &f->runs[q];
    const jn_epot *pot = m->pot + r->e0;
    const int *col = r->col;
    const double *val = r->val;
    switch (r->kind / ROW_STRIDE / 2) {
      ROW_KINDS(ENERGY_CASE)
    default: E = run_energy(0, 0, r, pot, col, val, y, E); break;
    }
  }
  return E;
}
