/* The native explicit integrator: Dormand and Prince's DOP853 (order 8, with Hairer's
 * combined 5th/3rd-order error estimate and step-size control as in dop853.f / SciPy) on plain
 * arrays, with no vector library underneath. The guards are evaluated once per accepted step;
 * only on a step where one changes sign in a direction that counts are the three extra stages
 * of the order-7 dense output computed, and the crossing is located on that interpolant by
 * the Illinois method, so a switch costs 3 right-hand sides and a few interpolations instead
 * of a step-size cut. The output grid reads the same interpolant (computed on demand, once per
 * step). Hairer's stiffness test (h times the local Lipschitz estimate beyond the stability
 * boundary, 6.1, on 15 checks in a row) is offered to the caller, which hands a stiff run to
 * BDF. */
#include "core/erk.h"

#include <float.h>
#include <math.h>
#include <string.h>

#include "core/dop853_tab.h"
#include "core/excursion.h"
#include "core/sim_internal.h"

enum { NK = DOP_STAGES_EXT, STIFF_STEPS = 15, NONSTIFF_RESET = 6 };
enum { SUSPECT = 2 }; /* roots[j] while guard j's excursion is being searched */
static const double SAFETY = 0.9, MIN_FACTOR = 0.2, MAX_FACTOR = 10.0;
static const double STIFF_BOUND = 6.1; /* DOP853's stability boundary on the negative axis */

struct jn_erk {
  jn_ctx *ctx;
  int n, ng;
  int n2; /* n rounded up to even: the length of the buffers below and of the passes over
             them, which then need no scalar tail; the pad (where n is odd) stays 0, as every
             pass writes base + 0-terms there and the callbacks never see it */
  jn_erk_rhs_fn f;
  jn_erk_guard_fn g;
  void *ud;
  double rtol, atol;
  double t, h_next;
  double h_max;        /* the largest step allowed, > 0; HUGE_VAL without a limit */
  double t_old, h_old; /* the last accepted step: [t_old, t_old + h_old] */
  /* The buffers below change roles by pointer swaps, never by copies: an accepted step makes
   * y_new the state and the old y the start; stage 12 (f at the step's end) becomes fy. */
  double *y, *fy;        /* state at t and f there (FSAL) */
  double *y_old, *f_old; /* at t_old */
  double *y_new;         /* the end of the step being tried; after it, scratch */
  double *f_spare;       /* the third f buffer: stage 12 of the next step tried */
  double *k[NK];         /* the stages; k[0] is the step's f at its start (fy, then f_old) and
                            k[12] f at its end (fy once accepted): views, not buffers */
  double *tmp, *y12;     /* a stage argument; the argument of stage 12 (stiffness test) */
  double *F;             /* DOP_DENSE_POWER x n dense-output coefficients */
  double *ev;            /* 2 n: the squares of the last step's error estimates */
  double *block;         /* the one allocation all of these point into */
  int dense_ready;
  double *gp, *gn, *gm, *glo, *ghi; /* guards at the step start, its end, scratch; brackets */
  double *sp, *sn;                  /* the guards' slopes dg/dt at the step start and end */
  double *bt0, *bg0, *bt1, *bg1;    /* each crossing's bracket before location: times, values */
  int sp_ready;                     /* sp holds the slopes at the current step start */
  int *active, *dirs, *roots;
  int *twin;    /* while guard twin_of is located: 1 for the guards whose values match it so far */
  int twin_of;  /* the guard being located (its twins' candidates in twin) */
  int *located; /* located already, as a twin of an earlier guard */
  int stiff_hits, nonstiff_hits;
  int trial_failed; /* the last right-hand side could not be evaluated at its trial state */
  jn_erk_stats st;
};

void jn_erk_free(jn_erk *e) {
  if (!e) return;
  jn_ctx *ctx = e->ctx;
  jn_dealloc(ctx, e->block);
  jn_dealloc(ctx, e->gp);
  jn_dealloc(ctx, e->active);
  jn_dealloc(ctx, e);
}

int jn_erk_create(jn_ctx *ctx, int n, int n_guards, jn_erk_rhs_fn f, jn_erk_guard_fn g, void *ud,
                  double rtol, double atol, jn_erk **out) {
  *out = NULL;
  jn_erk *e = jn_calloc(ctx, 1, sizeof *e);
  if (!e) return JN_ERR_NOMEM;
  size_t nn = (size_t)(n + 1) / 2 * 2, ng = (size_t)(n_guards > 0 ? n_guards : 1);
  e->ctx = ctx, e->n = n, e->n2 = (int)nn, e->ng = n_guards, e->f = f, e->g = g, e->ud = ud;
  e->rtol = rtol, e->atol = atol;
  e->h_max = HUGE_VAL;
  /* one block of doubles, each buffer n2 long: y fy y_old f_old y_new f_spare tmp y12 (8), stages
   * 1-11 and 13-15 (NK - 2), F (7), ev (2) */
  e->y = e->block = jn_calloc(ctx, (8 + NK - 2 + DOP_DENSE_POWER + 2) * nn, sizeof *e->y);
  e->gp = jn_calloc(ctx, 11 * ng, sizeof *e->gp);
  e->active = jn_calloc(ctx, 5 * ng, sizeof *e->active);
  if (!e->block || !e->gp || !e->active) {
    jn_erk_free(e);
    return JN_ERR_NOMEM;
  }
  e->fy = e->y + nn, e->y_old = e->fy + nn, e->f_old = e->y_old + nn, e->y_new = e->f_old + nn;
  e->f_spare = e->y_new + nn, e->tmp = e->f_spare + nn, e->y12 = e->tmp + nn;
  double *next = e->y12 + nn;
  for (int s = 1; s < NK; s++)
    if (s != DOP_STAGES) e->k[s] = next, next += nn;
  e->k[0] = e->fy, e->k[DOP_STAGES] = e->f_spare;
  e->F = next, e->ev = e->F + DOP_DENSE_POWER * nn;
  e->gn = e->gp + ng, e->gm = e->gn + ng, e->glo = e->gm + ng, e->ghi = e->glo + ng;
  e->sp = e->ghi + ng, e->sn = e->sp + ng, e->bt0 = e->sn + ng, e->bg0 = e->bt0 + ng;
  e->bt1 = e->bg0 + ng, e->bg1 = e->bt1 + ng;
  e->dirs = e->active + ng, e->roots = e->dirs + ng, e->twin = e->roots + ng,
  e->located = e->twin + ng;
  *out = e;
  return JN_OK;
}

static int rhs(jn_erk *e, double t, const double *y, double *f) {
  e->st.rhs++;
  int r = e->f(t, y, f, e->ud);
  e->trial_failed = r > 0;
  return r != 0 ? JN_ERR_CALLBACK : JN_OK;
}

static int guards(jn_erk *e, double t, const double *y, double *g) {
  e->st.guard_evals++;
  return e->g(t, y, g, e->ud) != 0 ? JN_ERR_CALLBACK : JN_OK;
}

/* The RMS norm of v scaled by atol + rtol |y|. */
static double scaled_norm(const jn_erk *e, const double *v, const double *y) {
  double s = 0.0;
  for (int i = 0; i < e->n; i++) {
    double w = v[i] / (e->atol + e->rtol * fabs(y[i]));
    s += w * w;
  }
  return sqrt(s / e->n);
}

/* Hairer's starting step (Solving ODEs I, II.4), for the error estimator's order 7. */
static int initial_step(jn_erk *e, double t_stop, double *h) {
  int n = e->n, status;
  double d0 = scaled_norm(e, e->y, e->y), d1 = scaled_norm(e, e->fy, e->y);
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  h0 = fmin(h0, t_stop - e->t);
  for (int i = 0; i < n; i++)
    e->tmp[i] = e->y[i] + h0 * e->fy[i];
  double *df = e->k[1]; /* scratch: stage 1 of the first step overwrites it */
  if ((status = rhs(e, e->t + h0, e->tmp, df)) != JN_OK) return status;
  for (int i = 0; i < n; i++)
    df[i] -= e->fy[i];
  double d2 = scaled_norm(e, df, e->y) / h0;
  double h1 = (d1 <= 1e-15 && d2 <= 1e-15) ? fmax(1e-6, h0 * 1e-3)
                                           : pow(0.01 / fmax(d1, d2), 1.0 / (7 + 1));
  *h = fmin(100 * h0, h1);
  return JN_OK;
}

int jn_erk_restart(jn_erk *e, double t, const double *y, double h0, const int *dirs) {
  int status;
  e->t = t;
  memcpy(e->y, y, (size_t)e->n * sizeof *y);
  e->dense_ready = 0, e->sp_ready = 0;
  e->t_old = t, e->h_old = 0.0;
  if ((status = rhs(e, t, e->y, e->fy)) != JN_OK) return status;
  e->h_next = h0;
  if (e->ng > 0) {
    memcpy(e->dirs, dirs, (size_t)e->ng * sizeof *dirs);
    if ((status = guards(e, t, e->y, e->gp)) != JN_OK) return status;
    /* a guard exactly at zero at the start is watched only once it has left zero, as in
     * CVODE: the crossing that put it there is the one that was just handled */
    for (int j = 0; j < e->ng; j++)
      e->active[j] = e->gp[j] != 0.0;
  }
  return JN_OK;
}

/* The sums over the stages, with the rows of the DOP853 table fixed at compile time: each
 * kernel below is an always_inline body written out by FOR_STAGES for the stages 0..15, each
 * term kept only where its coefficient is not zero (a condition on a constant of the table,
 * which the compiler folds), so that a row is one vectorised pass over the components with its
 * terms, their count and their coefficients fixed, and rows that read the same stages share
 * one pass. In every sum the terms are added left to right in the order of the stages, each
 * the product (h a_ij) K_j[i], the same operations as adding the stages one at a time: the
 * results do not depend on how the passes are arranged. Their n is the even n2, and says so
 * (n &= ~1), so that the compiler emits the two-at-a-time loop alone. */
#define FOR_STAGES(X)                                                                              \
  X(0) X(1) X(2) X(3) X(4) X(5) X(6) X(7) X(8) X(9) X(10) X(11) X(12) X(13) X(14) X(15)
/* coefficient j of the row A of m entries; 0 beyond them */
#define COEF(A, m, j) ((j) < (m) ? (A)[(j) < (m) ? (j) : 0] : 0.0)

/* out = base + (h A_0) k_0 + (h A_1) k_1 + ... over the non-zero A_j (m entries). */
static inline __attribute__((always_inline)) void row_sum(const double *A, int m, int n, double h,
                                                          const double *restrict base,
                                                          double *const *k, double *restrict out) {
#define ROW_DECL(j)                                                                                \
  const double *restrict K##j = k[j];                                                              \
  const double c##j = h * COEF(A, m, j);
#define ROW_TERM(j)                                                                                \
  if (COEF(A, m, j) != 0.0) v += c##j * K##j[i];
  FOR_STAGES(ROW_DECL)
  n &= ~1;
  for (int i = 0; i < n; i++) {
    double v = base[i];
    FOR_STAGES(ROW_TERM)
    out[i] = v;
  }
#undef ROW_DECL
#undef ROW_TERM
}

/* Stage s (1..11, 13..15) of a step of h from (t0, y0): its argument into arg (row s of dop_a
 * by row_sum), f there into k[s]. Called with a constant s, each call is that row's pass. */
static inline __attribute__((always_inline)) int stage(jn_erk *e, int s, double t0,
                                                       const double *y0, double h, double *arg) {
  row_sum(dop_a[s], s, e->n2, h, y0, e->k, arg);
  return rhs(e, t0 + dop_c[s] * h, arg, e->k[s]);
}

/* fmax(|a|, |b|) without the library call that would keep the loop scalar: the same value for
 * every input (a NaN loses to a number, as in fmax); `|`, not `||`, so that it is a select and
 * not a branch. */
static inline double max_abs(double a, double b) {
  a = fabs(a), b = fabs(b);
  return ((b != b) | (a > b)) ? a : b;
}

/* The solution y1 = y0 + (h b_0) k_0 + ... of a step from y0 and the squares of its two error
 * estimates (dop_e5, dop_e3) scaled by atol + rtol max(|y0|, |y1|), in one vectorised pass:
 * the three rows read the same stages (0 and 5..11; not 12, so the error is known before f at
 * y1). Restrict parameters of an inlined function for the reason given at dense_rows. */
static inline __attribute__((always_inline)) void
solution_and_error(int n, double h, double atol, double rtol, const double *restrict y0,
                   double *const *k, double *restrict y1, double *restrict q5,
                   double *restrict q3) {
#define SOL_DECL(j)                                                                                \
  const double *restrict K##j = k[j];                                                              \
  const double b##j = h * COEF(dop_b, DOP_STAGES, j);
#define SOL_TERM(j)                                                                                \
  if (COEF(dop_b, DOP_STAGES, j) != 0.0) v += b##j * K##j[i];                                      \
  if (COEF(dop_e5, 13, j) != 0.0) v5 += COEF(dop_e5, 13, j) * K##j[i];                             \
  if (COEF(dop_e3, 13, j) != 0.0) v3 += COEF(dop_e3, 13, j) * K##j[i];
  _Static_assert(sizeof dop_e5 / sizeof *dop_e5 == 13 && sizeof dop_e3 / sizeof *dop_e3 == 13,
                 "the error rows have 13 entries");
  FOR_STAGES(SOL_DECL)
  n &= ~1;
  for (int i = 0; i < n; i++) {
    double v = y0[i], v5 = 0.0, v3 = 0.0;
    FOR_STAGES(SOL_TERM)
    y1[i] = v;
    double sc = atol + rtol * max_abs(y0[i], v);
    double a5 = v5 / sc, a3 = v3 / sc;
    q5[i] = a5 * a5, q3[i] = a3 * a3;
  }
#undef SOL_DECL
#undef SOL_TERM
}

/* A step of h from (t0, y0, f0 = f(t0, y0)): stages 1..11, y_new with the squares of its error
 * estimates into ev, and f at y_new into stage 12, which is the spare f buffer (k[0] and k[12]
 * are set here, so that the step reads its start in place instead of a copy). */
static int rk_step(jn_erk *e, double t0, const double *y0, double *f0, double h) {
  int status;
  e->k[0] = f0, e->k[DOP_STAGES] = e->f_spare;
  /* the stages written out, not looped over, each its own pass; the argument of the last in
   * y12 for the stiffness test */
#define STAGE(s, arg)                                                                              \
  if ((status = stage(e, s, t0, y0, h, arg)) != JN_OK) return status
  STAGE(1, e->tmp);
  STAGE(2, e->tmp);
  STAGE(3, e->tmp);
  STAGE(4, e->tmp);
  STAGE(5, e->tmp);
  STAGE(6, e->tmp);
  STAGE(7, e->tmp);
  STAGE(8, e->tmp);
  STAGE(9, e->tmp);
  STAGE(10, e->tmp);
  STAGE(11, e->y12);
#undef STAGE
  solution_and_error(e->n2, h, e->atol, e->rtol, y0, e->k, e->y_new, e->ev, e->ev + e->n2);
  return rhs(e, t0 + h, e->y_new, e->k[DOP_STAGES]);
}

/* Hairer's error norm of the step rk_step made: the 5th-order estimate, damped by the
 * 3rd-order one where they disagree, which makes it behave like an order-8 estimate; the
 * squares summed in the order of the components. */
static double error_norm(const jn_erk *e, double h) {
  int n = e->n;
  const double *q5 = e->ev, *q3 = e->ev + e->n2;
  double e5 = 0.0, e3 = 0.0;
  for (int i = 0; i < n; i++)
    e5 += q5[i], e3 += q3[i];
  if (e5 == 0.0 && e3 == 0.0) return 0.0;
  return fabs(h) * e5 / sqrt((e5 + 0.01 * e3) * n);
}

/* The seven coefficient rows of the interpolant of a step of h from (y0, f0) to (y1, f1),
 * whose stages are k (k[0] is f0, k[12] f1): the first three from the ends, the four of dop_d
 * in one pass that loads each stage once for all four. The rows are restrict parameters (of an
 * inlined function: the compiler keeps what they say), without which the pass would not be
 * vectorised: their alias checks against the stages would be too many. */
static inline __attribute__((always_inline)) void
dense_rows(int n, double h, const double *restrict y0, const double *restrict y1,
           const double *restrict f0, const double *restrict f1, double *const *k,
           double *restrict F0, double *restrict F1, double *restrict F2, double *restrict F3,
           double *restrict F4, double *restrict F5, double *restrict F6) {
#define D_DECL(j)                                                                                  \
  const double *restrict K##j = k[j];                                                              \
  const double d0_##j = h * dop_d[0][j], d1_##j = h * dop_d[1][j], d2_##j = h * dop_d[2][j],       \
               d3_##j = h * dop_d[3][j];
#define D_TERM(j)                                                                                  \
  if (dop_d[0][j] != 0.0) r0 += d0_##j * K##j[i];                                                  \
  if (dop_d[1][j] != 0.0) r1 += d1_##j * K##j[i];                                                  \
  if (dop_d[2][j] != 0.0) r2 += d2_##j * K##j[i];                                                  \
  if (dop_d[3][j] != 0.0) r3 += d3_##j * K##j[i];
  FOR_STAGES(D_DECL)
  n &= ~1;
  for (int i = 0; i < n; i++) {
    double dy = y1[i] - y0[i];
    F0[i] = dy;
    F1[i] = h * f0[i] - dy;
    F2[i] = 2 * dy - h * (f1[i] + f0[i]);
    double r0 = 0.0, r1 = 0.0, r2 = 0.0, r3 = 0.0;
    FOR_STAGES(D_TERM)
    F3[i] = r0, F4[i] = r1, F5[i] = r2, F6[i] = r3;
  }
#undef D_DECL
#undef D_TERM
}

/* The three extra stages and the coefficients of the order-7 interpolant of the last step. */
static int make_dense(jn_erk *e) {
  if (e->dense_ready) return JN_OK;
  int status;
  double h = e->h_old;
  _Static_assert(NK == DOP_STAGES + 4, "three extra stages, 13..15");
  if ((status = stage(e, 13, e->t_old, e->y_old, h, e->tmp)) != JN_OK ||
      (status = stage(e, 14, e->t_old, e->y_old, h, e->tmp)) != JN_OK ||
      (status = stage(e, 15, e->t_old, e->y_old, h, e->tmp)) != JN_OK)
    return status;
  size_t n = (size_t)e->n2;
  double *F = e->F;
  dense_rows(e->n2, h, e->y_old, e->y, e->f_old, e->fy, e->k, F, F + n, F + 2 * n, F + 3 * n,
             F + 4 * n, F + 5 * n, F + 6 * n);
  e->dense_ready = 1;
  return JN_OK;
}

/* Hairer's contd8: the order-7 interpolant in x = (t - t_old) / h, nested in x and 1 - x in
 * turn, written out over the seven coefficient rows so that the components go two at a time. */
static void dense_eval(const jn_erk *e, double t, double *restrict out) {
  _Static_assert(DOP_DENSE_POWER == 7, "dense_eval nests seven rows");
  size_t n = (size_t)e->n, s = (size_t)e->n2; /* out has n values, the rows s */
  double x = e->h_old > 0 ? (t - e->t_old) / e->h_old : 0.0, x1 = 1.0 - x;
  const double *restrict F0 = e->F, *restrict F1 = F0 + s, *restrict F2 = F1 + s,
                         *restrict F3 = F2 + s, *restrict F4 = F3 + s, *restrict F5 = F4 + s,
                         *restrict F6 = F5 + s, *restrict y0 = e->y_old;
  for (size_t i = 0; i < n; i++) {
    double v = F6[i] * x;
    v = (v + F5[i]) * x1;
    v = (v + F4[i]) * x;
    v = (v + F3[i]) * x1;
    v = (v + F2[i]) * x;
    v = (v + F1[i]) * x1;
    out[i] = (v + F0[i]) * x + y0[i];
  }
}

int jn_erk_dense(jn_erk *e, double t, double *out) {
  if (e->h_old <= 0) {
    memcpy(out, e->y, (size_t)e->n * sizeof *out);
    return JN_OK;
  }
  int status = make_dense(e);
  if (status == JN_OK) dense_eval(e, t, out);
  return status;
}

/* The guards on the interpolant of the last step, for the excursion search and location. */
static int guards_on_dense(double t, double *g, void *ud) {
  jn_erk *e = ud;
  dense_eval(e, t, e->tmp);
  return guards(e, t, e->tmp, g);
}

/* The same, and every twin candidate whose value differs from the located guard's loses it. */
static int guards_on_dense_twins(double t, double *g, void *ud) {
  jn_erk *e = ud;
  int r = guards_on_dense(t, g, ud);
  for (int k = 0; r == 0 && k < e->ng; k++)
    if (e->twin[k] && !(g[k] == g[e->twin_of])) e->twin[k] = 0;
  return r;
}

/* The crossing of guard j inside its bracket [bt0, bt1] of the last step, on the interpolant
 * to CVODE's time tolerance: [*lo, *hi], *hi on the far side. A later crossing guard with the
 * same bracket whose values equal j's at every iterate (the left and right dampers of a
 * symmetric motion) would take the same iterates to the same result: it gets j's, and
 * *twins says so (its glo and ghi are set; the caller skips it). */
static int locate(jn_erk *e, int j, double *lo, double *hi, int *twins) {
  double ttol = 100 * DBL_EPSILON * (fabs(e->bt1[j]) + fabs(e->h_old));
  *twins = 0;
  for (int k = 0; k < e->ng; k++) {
    e->twin[k] = k > j && e->roots[k] && e->bt0[k] == e->bt0[j] && e->bg0[k] == e->bg0[j] &&
                 e->bt1[k] == e->bt1[j] && e->bg1[k] == e->bg1[j];
    *twins |= e->twin[k];
  }
  e->twin_of = j;
  int r = jn_excursion_locate(*twins ? guards_on_dense_twins : guards_on_dense, e, j, e->bt0[j],
                              e->bg0[j], e->bt1[j], e->bg1[j], ttol, e->gm, lo, hi);
  if (r != 0) return JN_ERR_CALLBACK;
  for (int k = 0; *twins && k < e->ng; k++)
    if (e->twin[k]) e->glo[k] = *lo, e->ghi[k] = *hi;
  return JN_OK;
}

/* Whether a crossing in direction `rising` (1) or falling (0) counts for guard j. */
static int counts(const jn_erk *e, int j, int rising) {
  return rising ? e->dirs[j] != JN_DIR_FALLING : e->dirs[j] != JN_DIR_RISING;
}

/* Guard slopes dg/dt at (t, y) with y' = f, by the difference over a step h backward (h < 0:
 * forward) along f: exact for guards affine in y and t (dampers' V, a tyre's x - r(t)). */
static int slopes(jn_erk *e, double t, const double *y, const double *f, const double *g, double h,
                  double *out) {
  for (int i = 0; i < e->n; i++)
    e->tmp[i] = y[i] - h * f[i];
  int status = guards(e, t - h, e->tmp, out);
  for (int j = 0; status == JN_OK && j < e->ng; j++)
    out[j] = (g[j] - out[j]) / h;
  return status;
}

/* A guard with the same sign at both ends of the last step may still have left its side and
 * come back inside it (neighbouring masses turning within one long explicit step): where the
 * slopes at the ends say it may have, its interpolant is searched, and a crossing found
 * becomes a root bracketed by the step start (or the excursion's far point) as usual. */
static int find_excursions(jn_erk *e, int *any) {
  int status, suspects = 0;
  double h = e->h_old, t1 = e->t;
  if (!e->sp_ready && (status = slopes(e, e->t_old, e->y_old, e->f_old, e->gp, -h, e->sp)) != JN_OK)
    return status;
  if ((status = slopes(e, t1, e->y, e->fy, e->gn, h, e->sn)) != JN_OK) return status;
  e->sp_ready = 1;
  for (int j = 0; j < e->ng; j++) {
    if (e->roots[j] || !e->active[j] || !(e->gp[j] * e->gn[j] > 0)) continue;
    if (jn_excursion_suspect(e->gp[j], e->gn[j], h * e->sp[j], h * e->sn[j]))
      e->roots[j] = SUSPECT, suspects = 1;
  }
  if (!suspects) return JN_OK;
  if ((status = make_dense(e)) != JN_OK) return status;
  for (int j = 0; j < e->ng; j++) {
    if (e->roots[j] != SUSPECT) continue;
    e->roots[j] = 0;
    double tx, gx;
    int hit = jn_excursion_search(guards_on_dense, e, j, e->t_old, t1, e->gp[j], e->gn[j],
                                  h * e->sp[j], h * e->sn[j], e->gm, &tx, &gx);
    if (hit < 0) return JN_ERR_CALLBACK;
    e->bt0[j] = e->t_old, e->bg0[j] = e->gp[j], e->bt1[j] = tx, e->bg1[j] = gx;
    if (hit && counts(e, j, e->gp[j] < 0)) /* the way out */
      e->roots[j] = e->gp[j] < 0 ? 1 : -1, *any = 1;
    else if (hit && counts(e, j, e->gn[j] > 0)) { /* the way back */
      e->bt0[j] = tx, e->bg0[j] = gx, e->bt1[j] = t1, e->bg1[j] = e->gn[j];
      e->roots[j] = e->gn[j] > 0 ? 1 : -1, *any = 1;
    }
  }
  return JN_OK;
}

/* After an accepted step: the guards at its end, and the first counted crossing located. */
static int check_guards(jn_erk *e, int *rooted) {
  int status, any = 0;
  *rooted = 0;
  if ((status = guards(e, e->t, e->y, e->gn)) != JN_OK) return status;
  for (int j = 0; j < e->ng; j++) {
    e->roots[j] = 0;
    if (!e->active[j]) continue;
    double a = e->gp[j], b = e->gn[j];
    int rising = a < 0 && b >= 0, falling = a > 0 && b <= 0;
    if ((rising && counts(e, j, 1)) || (falling && counts(e, j, 0))) {
      e->roots[j] = rising ? 1 : -1, any = 1;
      e->bt0[j] = e->t_old, e->bg0[j] = a, e->bt1[j] = e->t_old + e->h_old, e->bg1[j] = b;
    }
  }
  if ((status = find_excursions(e, &any)) != JN_OK) return status;
  if (!any) {
    for (int j = 0; j < e->ng; j++) {
      if (!e->active[j] && e->gn[j] != 0.0) e->active[j] = 1;
      e->gp[j] = e->gn[j];
      e->sp[j] = e->sn[j];
    }
    return JN_OK;
  }
  if ((status = make_dense(e)) != JN_OK) return status;
  /* every crossing located; guards whose crossing is bracketed within JN_SIMULTANEOUS of the
   * earliest fire with it, at the latest of their located times */
  double t_first = e->t, t_ev = e->t_old;
  memset(e->located, 0, (size_t)e->ng * sizeof *e->located);
  for (int j = 0; j < e->ng; j++) {
    if (!e->roots[j]) continue;
    if (!e->located[j]) {
      int twins;
      if ((status = locate(e, j, &e->glo[j], &e->ghi[j], &twins)) != JN_OK) return status;
      for (int k = j + 1; twins && k < e->ng; k++)
        e->located[k] |= e->twin[k];
    }
    if (e->ghi[j] < t_first) t_first = e->ghi[j];
  }
  double window = t_first + JN_SIMULTANEOUS * (fabs(t_first) + e->h_old);
  for (int j = 0; j < e->ng; j++) {
    if (!e->roots[j]) continue;
    if (e->glo[j] > window)
      e->roots[j] = 0;
    else if (e->ghi[j] > t_ev)
      t_ev = e->ghi[j];
  }
  /* the state at the crossing by a step of full order from the step's start rather than from
   * the order-7 interpolant, whose error is not controlled: a switch must not cost accuracy */
  if ((status = rk_step(e, e->t_old, e->y_old, e->f_old, t_ev - e->t_old)) != JN_OK) return status;
  e->h_old = t_ev - e->t_old;
  e->t = t_ev;
  /* the step's end becomes the state (the old end is scratch), its f the state's */
  double *y_end = e->y, *f_end = e->fy;
  e->y = e->y_new, e->y_new = y_end;
  e->fy = e->k[DOP_STAGES], e->f_spare = f_end;
  e->dense_ready = 0, e->sp_ready = 0;
  if ((status = guards(e, t_ev, e->y, e->gp)) != JN_OK) return status;
  for (int j = 0; j < e->ng; j++)
    if (!e->active[j] && e->gp[j] != 0.0) e->active[j] = 1;
  *rooted = 1;
  return JN_OK;
}

/* Hairer's test: h |f(y_new) - f(y12)| / |y_new - y12| estimates h times the dominant
 * eigenvalue (stage 12 is evaluated at t + h, like y_new); called on the accepted step, whose
 * y_new and f there are y and fy. */
static int stiff_check(jn_erk *e, double h) {
  const double *fn = e->fy, *k12 = e->k[DOP_STAGES - 1];
  double num = 0.0, den = 0.0;
  for (int i = 0; i < e->n; i++) {
    double a = fn[i] - k12[i], b = e->y[i] - e->y12[i];
    num += a * a, den += b * b;
  }
  if (den > 0 && h * sqrt(num / den) > STIFF_BOUND) {
    e->nonstiff_hits = 0;
    return ++e->stiff_hits >= STIFF_STEPS;
  }
  if (++e->nonstiff_hits >= NONSTIFF_RESET) e->stiff_hits = 0;
  return 0;
}

int jn_erk_step(jn_erk *e, double t_stop, int detect_stiff) {
  int status, rejected = 0, stop = 0;
  double h = e->h_next;
  if (!(h > 0) && (status = initial_step(e, t_stop, &h)) != JN_OK) return status;
  double min_step = 10 * fabs(nextafter(e->t, HUGE_VAL) - e->t), err;
  for (;;) {
    if (h > e->h_max) h = e->h_max;
    if (h >= t_stop - e->t) h = t_stop - e->t, stop = 1;
    if (h < min_step && !stop)
      return jn_fail(e->ctx, JN_ERR_SOLVER,
                     "DOP853 failed at t = %.9g: the step size fell below %.3g (the flow may be "
                     "stiff or singular here; try --integrator cvode-bdf-klu)",
                     e->t, min_step);
    status = rk_step(e, e->t, e->y, e->fy, h);
    if (status != JN_OK && !e->trial_failed) return status;
    /* a stage the flow cannot take (not finite): as a step far too long, shortened most */
    err = status == JN_OK ? error_norm(e, h) : HUGE_VAL;
    if (err < 1.0) break;
    if (status != JN_OK && h * MIN_FACTOR < min_step) return status; /* its message kept */
    h *= fmax(MIN_FACTOR, SAFETY * pow(err, -1.0 / 8));
    rejected = 1, stop = 0;
    e->st.rejected++;
  }
  double factor = err == 0.0 ? MAX_FACTOR : fmin(MAX_FACTOR, SAFETY * pow(err, -1.0 / 8));
  if (rejected) factor = fmin(1.0, factor);
  e->st.steps++;
  e->t_old = e->t, e->h_old = h;
  /* the start becomes the old state, the end the state (k[0] is f_old now, k[12] fy) */
  double *y_spare = e->y_old, *f_spare = e->f_old;
  e->y_old = e->y, e->y = e->y_new, e->y_new = y_spare;
  e->f_old = e->fy, e->fy = e->k[DOP_STAGES], e->f_spare = f_spare;
  e->t = stop ? t_stop : e->t_old + h;
  e->dense_ready = 0;
  /* keep the grown step only if the stop time did not cut this one short */
  e->h_next = stop && h < e->h_next ? e->h_next : h * factor;
  int stiff = detect_stiff && stiff_check(e, h);
  if (e->ng > 0) {
    int rooted;
    if ((status = check_guards(e, &rooted)) != JN_OK) return status;
    if (rooted) return STEP_ROOT;
  }
  if (stop) return STEP_TSTOP;
  return stiff ? JN_ERK_STIFF : STEP_OK;
}

const double *jn_erk_y(const jn_erk *e) { return e->y; }
double jn_erk_t(const jn_erk *e) { return e->t; }
double jn_erk_h_next(const jn_erk *e) { return e->h_next; }
void jn_erk_set_max_step(jn_erk *e, double h_max) { e->h_max = h_max > 0 ? h_max : HUGE_VAL; }
double jn_erk_dense_end(const jn_erk *e) { return e->t_old + e->h_old; }
const int *jn_erk_roots(const jn_erk *e) { return e->roots; }

void jn_erk_harvest(jn_erk *e, jn_erk_stats *st) {
  st->steps += e->st.steps;
  st->rhs += e->st.rhs;
  st->guard_evals += e->st.guard_evals;
  st->rejected += e->st.rejected;
  memset(&e->st, 0, sizeof e->st);
}
