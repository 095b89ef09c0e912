/* Skeleton curves of the conservative system, three ways: harmonic linearisation with MAC
 * tracking, shooting with pseudo-arclength continuation and Floquet multipliers, and the
 * period of the reduced dynamics on the conservative NNM. The shooting integrates the state
 * with its variational equations, and the NNM method the reduced dynamics, on the library's
 * simulator (any of its integrators, by default auto: the augmented system is smooth, and an
 * explicit adaptive method is the cheapest unless a stiff element makes it stiff). Bump and
 * rebound stops stay in the conservative twin: a soft stop's force is continuous at its gap,
 * so the shooting follows the backbone across it (each stop a guard of the augmented system,
 * located by the simulator; the sensitivities need no jump there, the saltation matrix of a
 * continuous vector field being the identity), while the two methods built on one smooth
 * branch stop where the motion would reach a stop. */
#include "jounce/skeleton.h"
#include "jounce/limits.h"

#include "core/lapack.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "analysis/internal.h"
#include "jounce/modes.h"
#include "jounce/nnm.h"
#include "jounce/sim.h"
#include "models/kernel.h"

#define MAXN JN_SKELETON_MAX_COORDS

typedef struct {
  double amp, freq;
  double amps[MAXN];
  double floquet;
  int stable;
} point;

struct jn_skeleton {
  jn_ctx *ctx;
  int n, master, count, cap;
  point *p;
  char stop[256];
  double seconds;
};

const char *jn_skel_method_name(jn_skel_method m) {
  static const char *const names[] = {"harmonic", "shooting", "nnm"};
  return (m >= JN_SKEL_HARMONIC && m <= JN_SKEL_NNM) ? names[m] : "unknown";
}

void jn_skeleton_free(jn_skeleton *s) {
  if (!s) return;
  jn_dealloc(s->ctx, s->p);
  jn_dealloc(s->ctx, s);
}

/* an index outside 0 .. count - 1 (count may be 0) gives NAN, NULL or -1, never a read */
static int in_range(const jn_skeleton *s, int i) { return s && i >= 0 && i < s->count; }
int jn_skeleton_n_points(const jn_skeleton *s) { return s ? s->count : 0; }
int jn_skeleton_master(const jn_skeleton *s) { return s ? s->master : -1; }
double jn_skeleton_amp(const jn_skeleton *s, int i) { return in_range(s, i) ? s->p[i].amp : NAN; }
double jn_skeleton_freq_hz(const jn_skeleton *s, int i) {
  return in_range(s, i) ? s->p[i].freq : NAN;
}
const double *jn_skeleton_amps(const jn_skeleton *s, int i) {
  return in_range(s, i) ? s->p[i].amps : NULL;
}
double jn_skeleton_floquet_max(const jn_skeleton *s, int i) {
  return in_range(s, i) ? s->p[i].floquet : NAN;
}
int jn_skeleton_stable(const jn_skeleton *s, int i) { return in_range(s, i) ? s->p[i].stable : -1; }
const char *jn_skeleton_stop(const jn_skeleton *s) { return s ? s->stop : ""; }
double jn_skeleton_seconds(const jn_skeleton *s) { return s ? s->seconds : NAN; }

void jn_skel_opts_default(jn_skel_opts *o) {
  memset(o, 0, sizeof *o);
  o->nnm = 1;
  o->master = -1;
  o->amp_max = 0.05;
  o->n_points = 200;
  o->order = 9;
  o->integrator = JN_INT_AUTO;
  o->rtol = 1e-11;
  o->atol = 1e-13;
}

/* Wall time, what jn_skeleton_seconds reports: clock() would give the process CPU time, which
 * counts every thread of a parallel caller. */
static double wall_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int push(jn_skeleton *s, const point *pt) {
  void *items = s->p;
  int status = jn_an_room(s->ctx, &items, &s->cap, s->count, sizeof *s->p, 256);
  s->p = items;
  if (status != JN_OK) return status;
  s->p[s->count++] = *pt;
  return JN_OK;
}

/* The conservative twin: every damper removed, contacts made bilateral. Bump and rebound stops
 * stay, guards of a conservative law: the twin's only guards. A law may add to its element's
 * spring (models/law_stiffening.c: the cubic term is decoded through the damper), so the twin's
 * spring is the decoded law's, taken before the damper goes: read from jn_law.k alone, the
 * stiffening would go with the damper. No law's spring depends on the state of its guards,
 * and with every stop bit clear the decoded spring is the element's own, stops excluded. */
static int undamped(jn_ctx *ctx, const jn_mech *m, jn_mech **out) {
  *out = NULL;
  int n = jn_mech_ndof(m), st = jn_mech_create(ctx, n, out);
  for (int i = 0; i < n && !st; i++)
    st = jn_mech_set_coord(*out, i, jn_mech_coord_name(m, i), jn_mech_mass(m, i));
  for (int e = 0; e < jn_mech_n_elements(m) && !st; e++) {
    const int *coord;
    const double *coef;
    int nt = jn_mech_element_row(m, e, &coord, &coef);
    jn_law law = *jn_mech_element_law(m, e);
    jn_elaw decoded;
    jn_law_decode(&law, 0, &decoded);
    memcpy(law.k, decoded.k, sizeof law.k);
    memset(law.p, 0, sizeof law.p);
    law.damper = JN_DAMPER_NONE;
    law.c1[0] = law.c1[1] = law.c3[0] = law.c3[1] = 0.0;
    law.contact = 0;
    law.preload = 0.0;
    st = jn_mech_add_element(*out, jn_mech_element_name(m, e), nt, coord, coef, &law);
  }
  if (st) {
    jn_mech_free(*out);
    *out = NULL;
  }
  return st;
}

/* ---- the conservative flow and its variational equations, on the simulator ------------- */

/* The state with ns sensitivity columns, y = [x, v, S (2n x ns, column-major)], as a
 * jn_system in scaled time s in [0, 1] with t = s span: one simulator then serves every
 * period of the continuation (its options, t_end among them, are fixed when it is made), and
 * a negative span integrates backwards. */
typedef struct {
  const jn_mech *m; /* the conservative twin: its guards are its stops' */
  int n, ns;
  double span; /* the physical time that s = 1 stands for */
  double *tan; /* 2 ne: the elements' dF/dU and dF/dV (scratch) */
  double *Kt;  /* n x n tangent stiffness (scratch) */
} cflow;

/* One integrator of the augmented system: the system, its simulator, its state. */
typedef struct {
  cflow c;
  jn_system *sys;
  jn_sim *sim;
  double *y; /* dim values */
  int dim;
} shooter;

/* Accelerations at positions y (velocities y + n are not used: the twin has no dampers) and,
 * when Kt is given, the tangent stiffness B^T diag(dF/dU) B (n x n), both by the kernel, in
 * the stop branch `branch` (bit j: the twin's guard j, a stop, engaged). */
static void accel_and_stiffness(const cflow *c, const double *y, int branch, double *a,
                                double *Kt) {
  jn_bits bits = (jn_bits)(unsigned)branch;
  jn_kernel_accel(c->m, y, &bits, a);
  if (!Kt) return;
  double *dU = c->tan, *dV = c->tan + jn_mech_n_elements(c->m);
  jn_kernel_tangents(c->m, y, &bits, dU, dV);
  jn_kernel_dense(c->m, dU, NULL, Kt, NULL);
}

/* The stops engaged at state y, by the signs of their guards (each set where g >= 0). */
static int stop_branch(const jn_mech *m, const double *y) {
  int b = 0;
  for (int j = 0; j < jn_mech_n_guards(m); j++)
    if (jn_mech_guard_value(m, j, 0.0, y) >= 0) b |= 1 << j;
  return b;
}

static int cflow_guards(double t, const double *y, double *g, int branch, void *ud) {
  (void)branch;
  const cflow *c = ud;
  for (int j = 0; j < jn_mech_n_guards(c->m); j++)
    g[j] = jn_mech_guard_value(c->m, j, t, y);
  return 0;
}

/* From rest on a stop's gap the start rule picks the side the motion goes to. */
static int cflow_initial(double t, const double *y, int *branch, void *ud) {
  (void)t;
  const cflow *c = ud;
  jn_bits bits = 0;
  if (jn_mech_initial_bits(c->m, y, &bits) != JN_OK) return -1;
  *branch = (int)bits;
  return 0;
}

/* dy/ds = span [v, a(x), S'] with S' = [[0, I], [-M^-1 Kt, 0]] S. */
static int cflow_rhs(double t, const double *y, double *dy, int branch, void *ud) {
  (void)t;
  const cflow *c = ud;
  int n = c->n, N = 2 * n;
  double sp = c->span, *Kt = c->Kt;
  accel_and_stiffness(c, y, branch, dy + n, c->ns ? Kt : NULL);
  for (int i = 0; i < n; i++) {
    dy[i] = sp * y[n + i];
    dy[n + i] *= sp;
  }
  for (int s = 0; s < c->ns; s++) {
    const double *S = y + N + s * N;
    double *dS = dy + N + s * N;
    for (int i = 0; i < n; i++) {
      double sum = 0.0;
      for (int k = 0; k < n; k++)
        sum += Kt[k * n + i] * S[k];
      dS[i] = sp * S[n + i];
      dS[n + i] = -sp * sum / jn_mech_mass(c->m, i);
    }
  }
  return 0;
}

/* The Jacobian for the implicit integrators, in the pattern of cflow_pattern: every block of
 * n + ... columns (the state, then each sensitivity column) gets [[0, I], [-M^-1 Kt, 0]]. The
 * sensitivities' dependence on x (through the derivative of Kt) is left out: it only steers
 * the Newton iteration of an implicit step, whose converged solution does not depend on it,
 * and it would take the third derivatives of the potential. */
static int cflow_jac(double t, const double *y, double *val, int branch, void *ud) {
  (void)t;
  cflow *c = ud;
  int n = c->n;
  double a[MAXN], sp = c->span;
  accel_and_stiffness(c, y, branch, a, c->Kt);
  for (int b = 0; b <= c->ns; b++) {
    for (int k = 0; k < n; k++) {
      *val++ = 0.0; /* the diagonal */
      for (int i = 0; i < n; i++)
        *val++ = -sp * c->Kt[k * n + i] / jn_mech_mass(c->m, i);
    }
    for (int k = 0; k < n; k++) {
      *val++ = sp;
      *val++ = 0.0; /* the diagonal */
    }
  }
  return 0;
}

/* A simulator of a system over scaled time s in [0, 1] (its flow multiplies by the span it is
 * run for), with the skeleton's integrator and tolerances: one branch, or with the stops of
 * the twin `stops` (not NULL, with guards) its guards under the sign rule. */
static int scaled_sim(jn_ctx *ctx, int dim, const int *colptr, const int *rowind, jn_flow_fn flow,
                      jn_jac_fn jac, void *ud, const jn_mech *stops, const jn_skel_opts *o,
                      jn_system **sys, jn_sim **sim) {
  jn_system_desc d;
  memset(&d, 0, sizeof d);
  d.n = dim;
  d.n_branches = 1;
  if (stops && jn_mech_n_guards(stops) > 0) {
    d.n_guards = jn_mech_n_guards(stops);
    d.n_branches = 1 << d.n_guards;
    d.sign_branches = 1;
    d.guards = cflow_guards;
    d.initial_branch = cflow_initial;
  }
  d.nnz = colptr[dim];
  d.colptr = colptr;
  d.rowind = rowind;
  d.min_period = 1.0; /* a half period or a period, in scaled time */
  d.flow = flow;
  d.jac = jac;
  d.user_data = ud;
  jn_sim_opts so;
  jn_sim_opts_default(&so);
  so.t0 = 0.0;
  so.t_end = 1.0;
  so.dt_out = 0.0;
  so.rtol = o->rtol;
  so.atol = o->atol;
  so.integrator = o->integrator;
  so.max_steps = 1000000;
  int status = jn_system_create(ctx, &d, sys);
  return status == JN_OK ? jn_sim_create(ctx, *sys, &so, sim) : status;
}

static void shooter_free(jn_ctx *ctx, shooter *sh) {
  jn_sim_free(sh->sim);
  jn_system_free(sh->sys);
  jn_dealloc(ctx, sh->y);
  jn_dealloc(ctx, sh->c.Kt);
  memset(sh, 0, sizeof *sh);
}

/* The simulator of the state with ns sensitivity columns (tan: 2 ne scratch values). */
static int shooter_create(jn_ctx *ctx, const jn_mech *m, int ns, const jn_skel_opts *o, double *tan,
                          shooter *sh) {
  int n = jn_mech_ndof(m), N = 2 * n, dim = N * (1 + ns), status = JN_OK;
  int per = n * (n + 1) + 2 * n, nnz = (ns + 1) * per;
  int *colptr = jn_calloc(ctx, (size_t)dim + 1, sizeof *colptr);
  int *rowind = jn_calloc(ctx, (size_t)nnz, sizeof *rowind);
  memset(sh, 0, sizeof *sh);
  sh->c = (cflow){m, n, ns, 1.0, tan, jn_calloc(ctx, (size_t)(n * n), sizeof(double))};
  sh->y = jn_calloc(ctx, (size_t)dim, sizeof *sh->y);
  sh->dim = dim;
  if (!colptr || !rowind || !sh->c.Kt || !sh->y) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  /* per block at offset b N: position column k holds the diagonal and the n acceleration rows,
   * velocity column k its identity row k and the diagonal (rows ascending in both) */
  int q = 0, col = 0;
  for (int b = 0; b <= ns; b++) {
    int off = b * N;
    for (int k = 0; k < n; k++, col++) {
      colptr[col] = q;
      rowind[q++] = off + k;
      for (int i = 0; i < n; i++)
        rowind[q++] = off + n + i;
    }
    for (int k = 0; k < n; k++, col++) {
      colptr[col] = q;
      rowind[q++] = off + k;
      rowind[q++] = off + n + k;
    }
  }
  colptr[dim] = q;
  status =
      scaled_sim(ctx, dim, colptr, rowind, cflow_rhs, cflow_jac, &sh->c, m, o, &sh->sys, &sh->sim);

cleanup:
  if (status == JN_ERR_NOMEM) jn_fail(ctx, JN_ERR_NOMEM, "out of memory (skeleton)");
  jn_dealloc(ctx, colptr);
  jn_dealloc(ctx, rowind);
  if (status != JN_OK) shooter_free(ctx, sh);
  return status;
}

/* From rest at x0, S = [I; 0] over the first ns columns, to physical time span: sh->y holds
 * the end state. A failure of the integration is not one of the skeleton (the continuation
 * shortens its step or stops): its message is dropped. */
static int shoot(shooter *sh, jn_ctx *ctx, const double *x0, double span) {
  int n = sh->c.n, N = 2 * n;
  memset(sh->y, 0, (size_t)sh->dim * sizeof *sh->y);
  memcpy(sh->y, x0, (size_t)n * sizeof *sh->y);
  for (int s = 0; s < sh->c.ns; s++)
    sh->y[N + s * N + s] = 1.0;
  if (span == 0.0) return 0;
  sh->c.span = span;
  if (jn_sim_run(sh->sim, sh->y, sh->y, NULL) != JN_OK) {
    jn_ctx_clear(ctx);
    return -1;
  }
  return 0;
}

/* ---- harmonic linearisation ------------------------------------------------------------- */

/* Where the one-branch methods end: the first element whose deflection U[e] (at a turning
 * point of the motion; `both`: -U[e] is one too) passes a stop's gap. Its name and side into
 * the stop text, and 1; 0 where the motion stays clear of every stop. */
static int past_stop(jn_skeleton *s, const jn_mech *m, const double *U, int both,
                     const char *method, double amp) {
  for (int e = 0; e < jn_mech_n_elements(m); e++) {
    const jn_law *l = jn_mech_element_law(m, e);
    for (int b = 0; b < 2; b++) {
      double toward = b ? U[e] : -U[e]; /* rebound: U > gap[1]; compression: -U > gap[0] */
      if (both) toward = fabs(U[e]);
      if (!(l->gap[b] > 0) || !(toward > l->gap[b])) continue;
      snprintf(s->stop, sizeof s->stop,
               "%s: at amplitude %g element %s reaches its %s stop, which the one smooth branch "
               "of this method does not take (--method shooting follows the backbone across it)",
               method, amp, jn_mech_element_name(m, e), b ? "rebound" : "compression");
      return 1;
    }
  }
  return 0;
}

/* First-harmonic coefficient of U^p for U = A cos(theta): A^p C(p, (p-1)/2) / 2^(p-1) for odd
 * p, 0 for even p. */
static double k_equivalent(const jn_elaw *law, double A) {
  double k = 0.0;
  for (int p = 1; p <= JN_SPRING_MAX_DEGREE; p += 2) {
    double c = 1.0;
    for (int i = 1; i <= (p - 1) / 2; i++)
      c = c * (double)(p - (p - 1) / 2 + i) / (double)i;
    k += law->k[p] * c / pow(2.0, p - 1) * pow(A, p - 1);
  }
  return k;
}

static double mac(const jn_mech *m, const double *a, const double *b) {
  double ab = 0, aa = 0, bb = 0;
  for (int i = 0; i < jn_mech_ndof(m); i++) {
    double w = jn_mech_mass(m, i);
    ab += a[i] * w * b[i];
    aa += a[i] * w * a[i];
    bb += b[i] * w * b[i];
  }
  return ab * ab / (aa * bb);
}

static int harmonic(jn_skeleton *s, const jn_mech *m, const jn_skel_opts *o, const double *phi0,
                    double *tan) {
  int n = jn_mech_ndof(m), k = s->master, ne = jn_mech_n_elements(m);
  double phi[2 * MAXN] = {0}, prev[MAXN], K[MAXN * MAXN], Mm[MAXN * MAXN], w[MAXN];
  double *ke = tan, *Ue = tan + ne;
  jn_bits rest = 0;
  for (int i = 0; i < n; i++)
    phi[i] = phi0[i] / phi0[k];
  for (int step = 1; step <= o->n_points; step++) {
    double a = o->amp_max * step / o->n_points, freq = 0.0, best = 0.0;
    int conv = 0;
    memcpy(prev, phi, (size_t)n * sizeof *phi);
    for (int it = 0; it < 1000 && !conv; it++) {
      memset(Mm, 0, sizeof Mm);
      jn_kernel_uv(m, phi, Ue, ke); /* ke: the velocities' V, overwritten below */
      for (int e = 0; e < ne; e++)
        ke[e] = k_equivalent(jn_kernel_law(m, e, &rest), fabs(a * Ue[e]));
      jn_kernel_dense(m, ke, NULL, K, NULL);
      for (int i = 0; i < n; i++)
        Mm[i * n + i] = jn_mech_mass(m, i);
      if (LAPACKE_dsygv(LAPACK_COL_MAJOR, 1, 'V', 'U', n, K, n, Mm, n, w) != 0) {
        snprintf(s->stop, sizeof s->stop, "harmonic: eigenproblem failed at amplitude %g", a);
        return JN_OK;
      }
      /* follow the mode by shape correlation with the previous amplitude, never by order */
      int jb = 0;
      best = -1.0;
      for (int j = 0; j < n; j++) {
        double c = mac(m, prev, K + j * n);
        if (c > best) best = c, jb = j;
      }
      double *v = K + jb * n, nrm = v[k];
      if (fabs(nrm) < 1e-12) {
        snprintf(s->stop, sizeof s->stop,
                 "harmonic: the master stops moving in the mode at amplitude %g (branch lost)", a);
        return JN_OK;
      }
      /* plain fixed-point iteration, under-relaxed once it is slow to contract */
      double change = 0.0, relax = it < 50 ? 1.0 : 0.5;
      for (int i = 0; i < n; i++) {
        change = fmax(change, fabs(v[i] / nrm - phi[i]));
        phi[i] += relax * (v[i] / nrm - phi[i]);
      }
      freq = sqrt(fmax(w[jb], 0.0)) / (2 * JN_PI);
      conv = change < 1e-10;
    }
    if (!conv || best < 0.9) {
      snprintf(s->stop, sizeof s->stop,
               "harmonic: %s at amplitude %g (MAC %.3f with the previous shape); stopped there",
               !conv ? "the fixed point did not converge" : "the mode jumps", a, best);
      return JN_OK;
    }
    point pt = {a, freq, {0}, NAN, -1};
    double x[2 * MAXN] = {0}; /* positions, then (unused) velocities */
    for (int i = 0; i < n; i++) {
      pt.amps[i] = fabs(a * phi[i]);
      x[i] = a * phi[i];
    }
    jn_kernel_uv(m, x, Ue, ke); /* U = a B phi, at both turning points of a cos(theta) */
    if (past_stop(s, m, Ue, 1, "harmonic", a)) return JN_OK;
    if (push(s, &pt)) return JN_ERR_NOMEM;
  }
  return JN_OK;
}

/* ---- shooting --------------------------------------------------------------------------- */

/* The two simulators of the shooting: the half orbit with n sensitivity columns (Newton's
 * Jacobian), the full period with 2 n (the monodromy matrix). Every error is controlled,
 * the sensitivities' too: on the state alone, a small orbit (whose states are near the
 * absolute floor) gets steps too long for the sensitivities, and the Floquet multipliers would
 * leave the unit circle by integration error, not by instability. */
typedef struct {
  jn_ctx *ctx;
  shooter half, full;
} shooters;

/* v(T/2) from rest at x0 and its Jacobian [dv/dx0 (n x n) | dv/dT (n)], row-major n x (n+1);
 * also x(T/2). */
static int half_orbit(shooters *sh, const double *x0, double T, double *H, double *J, double *xh) {
  const cflow *c = &sh->half.c;
  int n = c->n, N = 2 * n;
  const double *y = sh->half.y;
  if (shoot(&sh->half, sh->ctx, x0, T / 2) != 0) return -1;
  double a[MAXN]; /* continuous across a stop's gap: the branch of the signs will do */
  accel_and_stiffness(c, y, stop_branch(c->m, y), a, NULL);
  for (int i = 0; i < n; i++) {
    H[i] = y[n + i];
    xh[i] = y[i];
    for (int s = 0; s < n; s++)
      J[i * (n + 1) + s] = y[N + s * N + n + i];
    J[i * (n + 1) + n] = 0.5 * a[i];
  }
  return 0;
}

/* Newton on [v(T/2) = 0; extra] with extra = tau . (z - zp) (tau != NULL) or x0_k = a. */
static int correct(shooters *sh, double *z, const double *tau, const double *zp, int k, double a,
                   double *xh) {
  int n = sh->half.c.n, n1 = n + 1;
  double H[MAXN], J[MAXN * (MAXN + 1)], A[(MAXN + 1) * (MAXN + 1)], r[MAXN + 1];
  lapack_int piv[MAXN + 1];
  for (int it = 0; it < 12; it++) {
    if (half_orbit(sh, z, z[n], H, J, xh) != 0) return -1;
    double hn = 0.0, scale = 0.0;
    for (int i = 0; i < n; i++) {
      hn = fmax(hn, fabs(H[i]));
      scale = fmax(scale, fabs(z[i]));
    }
    for (int i = 0; i < n; i++) {
      for (int j = 0; j < n1; j++)
        A[j * n1 + i] = J[i * n1 + j];
      r[i] = -H[i];
    }
    if (tau) {
      double d = 0.0;
      for (int j = 0; j < n1; j++) {
        A[j * n1 + n] = tau[j];
        d += tau[j] * (z[j] - zp[j]);
      }
      r[n] = -d;
    } else {
      for (int j = 0; j < n1; j++)
        A[j * n1 + n] = j == k ? 1.0 : 0.0;
      r[n] = a - z[k];
    }
    if (LAPACKE_dgesv(LAPACK_COL_MAJOR, n1, 1, A, n1, piv, r, n1) != 0) return -1;
    double dz = 0.0;
    for (int j = 0; j < n1; j++) {
      z[j] += r[j];
      dz = fmax(dz, fabs(r[j]));
    }
    if (!(z[n] > 0)) return -1;
    (void)hn;
    if (dz < 1e-11 * (scale + z[n])) return 0;
  }
  return -1;
}

/* Floquet multipliers over the full period from the monodromy matrix. */
static double floquet(shooters *sh, const double *x0, double T, int *stable) {
  int n = sh->full.c.n, N = 2 * n;
  const double *y = sh->full.y;
  double wr[2 * MAXN], wi[2 * MAXN], Mo[4 * MAXN * MAXN];
  *stable = -1;
  if (shoot(&sh->full, sh->ctx, x0, T) != 0) return NAN;
  memcpy(Mo, y + N, (size_t)(N * N) * sizeof *Mo);
  if (LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'N', N, Mo, N, wr, wi, NULL, 1, NULL, 1) != 0)
    return NAN;
  double mx = 0.0;
  for (int i = 0; i < N; i++)
    mx = fmax(mx, hypot(wr[i], wi[i]));
  *stable = mx <= 1.0 + JN_SKEL_FLOQUET_TOL;
  return mx;
}

static int shooting(jn_skeleton *s, const jn_mech *m, const jn_skel_opts *o, const double *phi0,
                    double w0, shooters *sh) {
  int n = jn_mech_ndof(m), k = s->master, n1 = n + 1;
  double z[MAXN + 1], zp[MAXN + 1], tau[MAXN + 1], xh[MAXN];
  double target = o->amp_max / o->n_points, a0 = 0.5 * target;
  for (int i = 0; i < n; i++)
    z[i] = a0 * phi0[i] / phi0[k];
  z[n] = 2 * JN_PI / w0;
  if (correct(sh, z, NULL, NULL, k, a0, xh) != 0) {
    snprintf(s->stop, sizeof s->stop, "shooting: no periodic orbit near the linear mode");
    return JN_OK;
  }
  /* the first tangent: along the amplitude */
  memset(tau, 0, sizeof tau);
  tau[k] = 1.0;
  double ds = target;
  for (int guard = 0; guard < 50 * o->n_points; guard++) {
    int stable;
    double fm = floquet(sh, z, z[n], &stable);
    point pt = {z[k], 1.0 / z[n], {0}, fm, stable};
    for (int i = 0; i < n; i++)
      pt.amps[i] = fmax(fabs(z[i]), fabs(xh[i]));
    if (push(s, &pt)) return JN_ERR_NOMEM;
    if (z[k] >= o->amp_max * (1 - 1e-12)) return JN_OK;
    /* tangent: [J; tau_prev] t = [0; 1] */
    double H[MAXN], J[MAXN * (MAXN + 1)], A[(MAXN + 1) * (MAXN + 1)], t[MAXN + 1];
    lapack_int piv[MAXN + 1];
    if (half_orbit(sh, z, z[n], H, J, xh) != 0) break;
    for (int i = 0; i < n; i++) {
      for (int j = 0; j < n1; j++)
        A[j * n1 + i] = J[i * n1 + j];
      t[i] = 0.0;
    }
    for (int j = 0; j < n1; j++)
      A[j * n1 + n] = tau[j];
    t[n] = 1.0;
    if (LAPACKE_dgesv(LAPACK_COL_MAJOR, n1, 1, A, n1, piv, t, n1) != 0) break;
    double nrm = 0.0;
    for (int j = 0; j < n1; j++)
      nrm += t[j] * t[j];
    nrm = sqrt(nrm);
    for (int j = 0; j < n1; j++)
      tau[j] = t[j] / nrm * (t[k] >= 0 ? 1 : -1);
    int ok = 0;
    for (int tries = 0; tries < 12 && !ok; tries++) {
      double last = z[k];
      for (int j = 0; j < n1; j++)
        zp[j] = z[j] + ds * tau[j];
      if (zp[k] > o->amp_max) { /* land exactly on amp_max */
        memcpy(zp, z, sizeof zp);
        ok = correct(sh, zp, NULL, NULL, k, o->amp_max, xh) == 0;
      } else {
        double zz[MAXN + 1];
        memcpy(zz, zp, sizeof zz);
        ok = correct(sh, zz, tau, zp, k, 0, xh) == 0 && zz[k] > last;
        if (ok) memcpy(zp, zz, sizeof zz);
        if (ok && zp[k] > o->amp_max) { /* the corrector passed it: land on amp_max too */
          memcpy(zp, z, sizeof zp);
          ok = correct(sh, zp, NULL, NULL, k, o->amp_max, xh) == 0;
        }
      }
      if (ok) {
        double da = zp[k] - last;
        memcpy(z, zp, sizeof z);
        ds *= fmin(2.0, fmax(0.5, target / fmax(da, 1e-3 * target)));
      } else {
        ds *= 0.5;
      }
    }
    if (!ok) {
      snprintf(s->stop, sizeof s->stop,
               "shooting: continuation stalled at amplitude %g (no convergence)", z[k]);
      return JN_OK;
    }
  }
  if (!s->stop[0]) snprintf(s->stop, sizeof s->stop, "shooting: stopped at amplitude %g", z[k]);
  return JN_OK;
}

/* ---- the reduced dynamics on the conservative NNM --------------------------------------- */

/* The reduced dynamics on the manifold, w = (u, v), in scaled time as above. */
typedef struct {
  const jn_nnm *nn;
  double span;
} rflow;

static int rflow_rhs(double t, const double *w, double *dw, int branch, void *ud) {
  (void)t, (void)branch;
  const rflow *r = ud;
  jn_nnm_master_rate(r->nn, w, dw);
  dw[0] *= r->span;
  dw[1] *= r->span;
  return 0;
}

static int rflow_jac(double t, const double *w, double *val, int branch, void *ud) {
  (void)t, (void)branch;
  const rflow *r = ud;
  jn_an_master_jacobian(r->nn, w, val);
  for (int i = 0; i < 4; i++)
    val[i] *= r->span;
  return 0;
}

static int reduced(jn_skeleton *s, jn_ctx *ctx, const jn_mech *m, const jn_skel_opts *o,
                   double *tan) {
  static const int colptr[3] = {0, 2, 4}, rowind[4] = {0, 1, 0, 1};
  jn_nnm *nn = NULL;
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  int n = jn_mech_ndof(m), ne = jn_mech_n_elements(m);
  int status = jn_nnm_create(ctx, m, 0, o->nnm, s->master, o->order, &nn);
  if (status != JN_OK) return status;
  rflow rf = {nn, 1.0};
  if ((status = scaled_sim(ctx, 2, colptr, rowind, rflow_rhs, rflow_jac, &rf, NULL, o, &sys,
                           &sim)) != JN_OK)
    goto cleanup;
  double w = jn_nnm_omega(nn, 0), thalf = JN_PI / w, y[2 * MAXN];
  for (int step = 1; step <= o->n_points; step++) {
    double a = o->amp_max * step / o->n_points, wv[2] = {a, 0.0}, t = 0.0;
    int ok = 0;
    /* Newton on t for v(t) = 0 past the first half swing, integrating the reduced dynamics
     * from the last iterate to the next */
    for (int it = 0; it < 30 && !ok; it++) {
      rf.span = thalf - t;
      if (rf.span != 0.0 && jn_sim_run(sim, wv, wv, NULL) != JN_OK) {
        jn_ctx_clear(ctx); /* said below: no half period */
        break;
      }
      t = thalf;
      double rate[2];
      jn_nnm_master_rate(nn, wv, rate);
      if (!(fabs(rate[1]) > 0) || !isfinite(wv[0])) break;
      double corr = -wv[1] / rate[1];
      thalf = t + corr;
      ok = fabs(corr) < 1e-13 * t;
    }
    if (!ok || !(thalf > 0)) {
      snprintf(s->stop, sizeof s->stop,
               "nnm: the reduced dynamics has no half period at amplitude %g (outside the "
               "series' reach)",
               a);
      break;
    }
    point pt = {a, 1.0 / (2 * thalf), {0}, NAN, -1};
    double w0v[2] = {a, 0.0}, y0[2 * MAXN];
    jn_nnm_eval(nn, w0v, y0);
    jn_nnm_eval(nn, wv, y);
    for (int i = 0; i < n; i++)
      pt.amps[i] = fmax(fabs(y0[i]), fabs(y[i]));
    /* the turning points of a conservative NNM are where every coordinate turns */
    jn_kernel_uv(m, y0, tan, tan + ne);
    if (past_stop(s, m, tan, 0, "nnm", a)) break;
    jn_kernel_uv(m, y, tan, tan + ne);
    if (past_stop(s, m, tan, 0, "nnm", a)) break;
    if ((status = push(s, &pt))) break;
  }

cleanup:
  jn_sim_free(sim);
  jn_system_free(sys);
  jn_nnm_free(nn);
  return status;
}

int jn_skeleton_create(jn_ctx *ctx, const jn_mech *m0, jn_skel_method method,
                       const jn_skel_opts *opts, jn_skeleton **out) {
  int n = jn_mech_ndof(m0), status;
  jn_mech *m = NULL;
  jn_modes *md = NULL;
  jn_skeleton *s = NULL;
  double *work = NULL;
  shooters sh;
  jn_skel_opts o = *opts;
  double t0 = wall_seconds();
  memset(&sh, 0, sizeof sh);
  sh.ctx = ctx;
  *out = NULL;
  /* stops and friction first: whatever the model's size, the reason (as jn_an_front_init) */
  if ((status = jn_an_smooth_check(ctx, m0, "the skeleton")) != JN_OK) return status;
  if (n > MAXN) return jn_fail(ctx, JN_ERR_INPUT, "skeleton: at most %d coordinates", MAXN);
  if (o.n_points <= 0) o.n_points = 200;
  if (o.order <= 0) o.order = 9;
  if (o.rtol == 0.0 && o.atol == 0.0) { /* a struct filled up to `order` */
    jn_skel_opts d;
    jn_skel_opts_default(&d);
    o.integrator = d.integrator;
    o.rtol = d.rtol;
    o.atol = d.atol;
  }
  if ((int)o.integrator < 0 || o.integrator >= JN_INT_COUNT)
    return jn_fail(ctx, JN_ERR_INPUT, "skeleton: integrator %d out of range", (int)o.integrator);
  if (!(o.amp_max > 0) || !isfinite(o.amp_max))
    return jn_fail(ctx, JN_ERR_INPUT, "skeleton: --amp-max must be positive");
  if ((status = undamped(ctx, m0, &m)) || (status = jn_modes_undamped(ctx, m, &md))) goto cleanup;
  if (jn_mech_n_guards(m) > JN_BRANCH_MAX_BITS) { /* the stops' branch is an int mask */
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "skeleton: the model has %d bump and rebound stops, at most %d are "
                     "followed",
                     jn_mech_n_guards(m), JN_BRANCH_MAX_BITS);
    goto cleanup;
  }
  if (o.nnm < 1 || o.nnm > jn_modes_count(md)) {
    status = jn_fail(ctx, JN_ERR_INPUT, "skeleton: NNM %d out of range 1 .. %d", o.nnm,
                     jn_modes_count(md));
    goto cleanup;
  }
  int j = o.nnm - 1, k = o.master >= 0 ? o.master : jn_modes_dominant(md, j);
  const double *phi = jn_modes_shape_re(md, j);
  if (k >= n || fabs(phi[k]) < 1e-6) {
    status =
        jn_fail(ctx, JN_ERR_INPUT, "skeleton: the master does not move in linear mode %d", o.nnm);
    goto cleanup;
  }
  if (!(s = jn_calloc(ctx, 1, sizeof *s)) ||
      !(work = jn_calloc(ctx, (size_t)(2 * jn_mech_n_elements(m) + 1), sizeof *work))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  s->ctx = ctx;
  s->n = n;
  s->master = k;
  o.master = k;
  if (method == JN_SKEL_HARMONIC)
    status = harmonic(s, m, &o, phi, work);
  else if (method == JN_SKEL_SHOOTING) {
    if ((status = shooter_create(ctx, m, n, &o, work, &sh.half)) == JN_OK &&
        (status = shooter_create(ctx, m, 2 * n, &o, work, &sh.full)) == JN_OK)
      status = shooting(s, m, &o, phi, jn_modes_omega(md, j), &sh);
  } else
    status = reduced(s, ctx, m, &o, work);
  s->seconds = wall_seconds() - t0;
  if (status == JN_OK) {
    *out = s;
    s = NULL;
  }

cleanup:
  if (status == JN_ERR_NOMEM) jn_fail(ctx, JN_ERR_NOMEM, "out of memory (skeleton)");
  shooter_free(ctx, &sh.half);
  shooter_free(ctx, &sh.full);
  jn_dealloc(ctx, work);
  jn_skeleton_free(s);
  jn_modes_free(md);
  jn_mech_free(m);
  return status;
}
