/* Frequency-response curves of a mechanical model under harmonic forcing. A copy of the model
 * carries the forcing (a sine road under its road elements, or a harmonic force on one mass),
 * whose frequency and amplitude are changed in place between period maps, so that one
 * automaton and one shooter serve the whole curve. The curve is followed by pseudo-arclength
 * continuation in scaled unknowns (the orbit's state at t = 0 and the parameter), the Newton
 * matrix [Phi - I, dR/dp] from the variational monodromy and a central difference in the
 * parameter, bordered by the tangent; steps grow and shrink with the corrector's iterations
 * and the tangent's turn. Floquet multipliers at every point give stability and, between
 * points, the bifurcations. The linearised twin's exact response (complex amplitudes from
 * (K - w^2 M + i w C) X = F) starts the first Newton iteration and is the transmissibility. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "analysis/frc_rom.h"
#include "analysis/shoot.h"
#include "core/lapack.h"
#include "jounce/limits.h"
#include "jounce/nnm.h"
#include "jounce/road.h"
#include "models/kernel.h"

/* ---- the forced copy of the model -------------------------------------------------------- */

typedef struct {
  jn_ctx *ctx;
  jn_mech *m;
  jn_road *road;
  jn_system *sys;
  jn_forcing f;
  int fk; /* JN_FORCING_MASS: the copy's force that carries it */
} family;

static int family_set(family *F, double amplitude, double frequency) {
  int status;
  F->f.amplitude = amplitude;
  F->f.frequency = frequency;
  if (F->f.kind == JN_FORCING_MASS)
    return jn_mech_set_force(F->m, F->fk, amplitude, frequency, 0.0);
  char spec[160];
  jn_road *road = NULL;
  snprintf(spec, sizeof spec, "sine:amplitude=%.17g,frequency=%.17g%s", amplitude, frequency,
           F->f.speed > 0 ? ",delay=yes" : "");
  if ((status = jn_road_create(F->ctx, &road)) != JN_OK) return status;
  if ((status = jn_road_add(road, spec)) != JN_OK ||
      (status = jn_road_set_motion(road, F->f.speed, 0.0)) != JN_OK) {
    jn_road_free(road);
    return status;
  }
  /* the automaton reads the road through the model at every call (jn_mech_set_road), so the
   * system made once stays valid: only the forcing changes */
  jn_mech_set_road(F->m, road);
  jn_road_free(F->road);
  F->road = road;
  return JN_OK;
}

static void family_free(family *F) {
  jn_system_free(F->sys);
  jn_mech_free(F->m);
  jn_road_free(F->road);
}

static int check_forcing(jn_ctx *ctx, const jn_mech *m, const jn_forcing *f) {
  if (f->kind != JN_FORCING_ROAD && f->kind != JN_FORCING_MASS)
    return jn_fail(ctx, JN_ERR_INPUT, "forcing: unknown kind %d", (int)f->kind);
  if (!isfinite(f->amplitude) || !(f->frequency > 0) || !isfinite(f->frequency))
    return jn_fail(ctx, JN_ERR_INPUT,
                   "forcing: the amplitude must be finite and the frequency positive");
  if (f->kind == JN_FORCING_MASS && (f->coord < 0 || f->coord >= jn_mech_ndof(m)))
    return jn_fail(ctx, JN_ERR_INPUT, "forcing: coordinate %d out of range", f->coord);
  if (f->kind == JN_FORCING_ROAD && jn_mech_n_road_elements(m) == 0)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "forcing: the model has no element on the road (a network says between = "
                   "MASS road)");
  if (f->kind == JN_FORCING_ROAD && (!isfinite(f->speed) || f->speed < 0))
    return jn_fail(ctx, JN_ERR_INPUT, "forcing: the speed must be finite and >= 0");
  return JN_OK;
}

static int family_create(jn_ctx *ctx, const jn_mech *m, const jn_forcing *f, family *F) {
  int status;
  memset(F, 0, sizeof *F);
  F->ctx = ctx;
  F->f = *f;
  if ((status = check_forcing(ctx, m, f)) != JN_OK) return status;
  if ((status = jn_mech_clone(ctx, m, &F->m)) != JN_OK) return status;
  /* the copy is driven by this forcing only: no other road, and the model's own forces
   * silenced */
  jn_mech_set_road(F->m, NULL);
  for (int k = 0; k < jn_mech_n_forces(F->m); k++)
    jn_mech_set_force(F->m, k, 0.0, 0.0, 0.0);
  F->fk = jn_mech_n_forces(F->m);
  if (f->kind == JN_FORCING_MASS &&
      (status = jn_mech_add_force(F->m, f->coord, 0.0, f->frequency, 0.0)) != JN_OK)
    return status;
  if ((status = family_set(F, f->amplitude, f->frequency)) != JN_OK) return status;
  return jn_mech_system(ctx, F->m, 0, &F->sys);
}

/* ---- the linearised twin's exact response ------------------------------------------------ */

int jn_frc_linear(jn_ctx *ctx, const jn_mech *m, const jn_forcing *f, double *re, double *im) {
  int status = check_forcing(ctx, m, f), n = jn_mech_ndof(m);
  if (status != JN_OK) return status;
  jn_mech *lin = NULL;
  double *K = NULL;
  lapack_complex_double *A = NULL, *X = NULL;
  lapack_int *ipiv = NULL;
  if ((status = jn_mech_linearize(ctx, m, &lin)) != JN_OK) return status;
  status = JN_ERR_NOMEM;
  size_t nn = (size_t)n * (size_t)n;
  K = jn_calloc(ctx, 2 * nn, sizeof *K);
  A = jn_calloc(ctx, nn, sizeof *A);
  X = jn_calloc(ctx, (size_t)n, sizeof *X);
  ipiv = jn_calloc(ctx, (size_t)n, sizeof *ipiv);
  if (!K || !A || !X || !ipiv) goto cleanup;
  double *C = K + nn, w = 2.0 * JN_PI * f->frequency;
  jn_bits rest = 0;
  jn_kernel_linear(lin, &rest, K, C);
  for (int c = 0; c < n; c++)
    for (int r = 0; r < n; r++)
      A[(size_t)c * n + r] = K[(size_t)c * n + r] + I * w * C[(size_t)c * n + r] -
                             (r == c ? w * w * jn_mech_mass(lin, r) : 0.0);
  /* r = Im(A e^{iwt}) delayed by offset / speed at each wheel; force = Im(F e^{iwt}) */
  if (f->kind == JN_FORCING_MASS) X[f->coord] = f->amplitude;
  for (int e = 0; f->kind == JN_FORCING_ROAD && e < jn_mech_n_elements(lin); e++) {
    double coef, off;
    if (!jn_mech_element_road(lin, e, &coef, NULL, &off)) continue;
    const jn_law *law = jn_mech_element_law(lin, e);
    const int *col;
    const double *val;
    int nt = jn_mech_element_row(lin, e, &col, &val);
    double tau = f->speed > 0 ? off / f->speed : 0.0;
    double complex r = f->amplitude * cexp(-I * w * tau);
    double complex Fe = (law->k[1] + I * w * law->c1[0]) * coef * r;
    for (int k = 0; k < nt; k++)
      X[col[k]] -= val[k] * Fe;
  }
  lapack_int info = LAPACKE_zgetrf(LAPACK_COL_MAJOR, n, n, A, n, ipiv);
  if (info == 0) info = LAPACKE_zgetrs(LAPACK_COL_MAJOR, 'N', n, 1, A, n, ipiv, X, n);
  if (info != 0) {
    status = jn_fail(ctx, info == LAPACK_WORK_MEMORY_ERROR ? JN_ERR_INTERNAL : JN_ERR_SOLVER,
                     "linear response: the dynamic stiffness is singular at %g Hz (info %d)",
                     f->frequency, (int)info);
    goto cleanup;
  }
  for (int i = 0; i < n; i++) {
    re[i] = creal(X[i]), im[i] = cimag(X[i]);
    double complex v = I * w * X[i];
    re[n + i] = creal(v), im[n + i] = cimag(v);
  }
  status = JN_OK;

cleanup:
  jn_mech_free(lin);
  jn_dealloc(ctx, K);
  jn_dealloc(ctx, A);
  jn_dealloc(ctx, X);
  jn_dealloc(ctx, ipiv);
  return status;
}

/* ---- the curve --------------------------------------------------------------------------- */

/* per point: frequency, forcing amplitude, measure, |mu|max, stable, then ptp, y0, mu re, im */
#define P_HEAD 5

typedef struct {
  jn_bif_kind kind;
  double freq, famp, amp;
  int after;
} bif;

struct jn_frc {
  jn_ctx *ctx;
  int N, count, cap, nbif, capbif;
  int nmult; /* multipliers per point: N, or 2 for the reduced-order model */
  double *pts;
  bif *bifs;
  char stop[256];
};

static double *point(const jn_frc *c, int i) { return c->pts + (size_t)i * (P_HEAD + 4 * c->N); }
static int in_range(const jn_frc *c, int i) { return c && i >= 0 && i < c->count; }

void jn_frc_opts_default(jn_frc_opts *o) {
  memset(o, 0, sizeof *o);
  o->param = JN_FRC_FREQUENCY;
  o->period = 1;
  o->measure = JN_FRC_PEAK_TO_PEAK;
  o->max_points = 3000;
  o->ds_max = 0.2;
  o->ds_min = 1e-7;
  o->samples = 400;
  jn_shoot_opts_default(&o->shoot);
}

const char *jn_bif_name(jn_bif_kind kind) {
  switch (kind) {
  case JN_BIF_FOLD: return "fold";
  case JN_BIF_BRANCH_POINT: return "branch-point";
  case JN_BIF_PERIOD_DOUBLING: return "period-doubling";
  case JN_BIF_NEIMARK_SACKER: return "neimark-sacker";
  }
  return "unknown";
}

void jn_frc_free(jn_frc *c) {
  if (!c) return;
  jn_dealloc(c->ctx, c->pts);
  jn_dealloc(c->ctx, c->bifs);
  jn_dealloc(c->ctx, c);
}

int jn_frc_n_points(const jn_frc *c) { return c ? c->count : 0; }
int jn_frc_dim(const jn_frc *c) { return c ? c->N : 0; }
double jn_frc_frequency(const jn_frc *c, int i) { return in_range(c, i) ? point(c, i)[0] : NAN; }
double jn_frc_forcing_amplitude(const jn_frc *c, int i) {
  return in_range(c, i) ? point(c, i)[1] : NAN;
}
double jn_frc_amplitude(const jn_frc *c, int i) { return in_range(c, i) ? point(c, i)[2] : NAN; }
double jn_frc_floquet_max(const jn_frc *c, int i) { return in_range(c, i) ? point(c, i)[3] : NAN; }
int jn_frc_stable(const jn_frc *c, int i) { return in_range(c, i) ? (int)point(c, i)[4] : -1; }
const double *jn_frc_peak_to_peak(const jn_frc *c, int i) {
  return in_range(c, i) ? point(c, i) + P_HEAD : NULL;
}
const double *jn_frc_y0(const jn_frc *c, int i) {
  return in_range(c, i) ? point(c, i) + P_HEAD + c->N : NULL;
}
int jn_frc_n_multipliers(const jn_frc *c) { return c ? c->nmult : 0; }
void jn_frc_multiplier(const jn_frc *c, int i, int k, double *re, double *im) {
  int ok = in_range(c, i) && k >= 0 && k < c->nmult;
  *re = ok ? point(c, i)[P_HEAD + 2 * c->N + k] : NAN;
  *im = ok ? point(c, i)[P_HEAD + 3 * c->N + k] : NAN;
}
int jn_frc_n_bifurcations(const jn_frc *c) { return c ? c->nbif : 0; }
int jn_frc_bifurcation(const jn_frc *c, int i, jn_bif_kind *kind, double *frequency,
                       double *forcing_amplitude, double *amplitude, int *after) {
  if (!c || i < 0 || i >= c->nbif) return JN_ERR_INPUT;
  const bif *b = &c->bifs[i];
  if (kind) *kind = b->kind;
  if (frequency) *frequency = b->freq;
  if (forcing_amplitude) *forcing_amplitude = b->famp;
  if (amplitude) *amplitude = b->amp;
  if (after) *after = b->after;
  return JN_OK;
}
const char *jn_frc_stop(const jn_frc *c) { return c ? c->stop : ""; }

/* The continued problem: the full model's orbits (shot = the forced copy's automaton) or the
 * reduced-order model's (shot = its two-state automaton, rom set, the full state lifted from
 * its manifolds). N is the size of the shot state, Nf that of the full state. */
typedef struct {
  jn_ctx *ctx;
  family F;
  jn_from *rom;
  const jn_system *shot;
  jn_shooter *sh;
  jn_frc_opts o;
  int N, Nf;
  double base_amp, base_freq;
  double *sc;    /* N + 1 scales of the unknowns */
  double defect; /* the ROM's: the largest manifold defect along the last orbit measured */
} cont;

static int set_param(cont *c, double p) {
  return c->o.param == JN_FRC_FREQUENCY ? family_set(&c->F, c->base_amp, p)
                                        : family_set(&c->F, p, c->base_freq);
}
static double period_at(const cont *c, double p) {
  return c->o.period / (c->o.param == JN_FRC_FREQUENCY ? p : c->base_freq);
}

/* R = y(T) - y0 at u = [y0, p] (with the monodromy when Phi is given). */
static int residual(cont *c, const double *u, double *R, double *Phi) {
  int N = c->N, status = set_param(c, u[N]);
  if (status != JN_OK) return status;
  if ((status = jn_shooter_map(c->sh, 0.0, period_at(c, u[N]), u, R, Phi)) != JN_OK) return status;
  for (int i = 0; i < N; i++)
    R[i] -= u[i];
  return JN_OK;
}

/* R, Phi and dR/dp (central difference, plain maps on both sides) at u. */
static int linearise(cont *c, const double *u, double *R, double *Phi, double *Rp, double *w) {
  int N = c->N, status;
  double p = u[N], dp = 1e-5 * fmax(fabs(p), 1e-3 * c->sc[N]);
  memcpy(w, u, (size_t)(N + 1) * sizeof *w);
  w[N] = p + dp;
  if ((status = residual(c, w, Rp, NULL)) != JN_OK) return status;
  w[N] = p - dp;
  if ((status = residual(c, w, w + N + 1, NULL)) != JN_OK) return status;
  for (int i = 0; i < N; i++)
    Rp[i] = (Rp[i] - w[N + 1 + i]) / (2 * dp);
  return residual(c, u, R, Phi);
}

/* The bordered matrix in scaled unknowns, [[Phi - I, Rp], [tau^T]], (N + 1)^2 column-major. */
static void bordered(const cont *c, const double *Phi, const double *Rp, const double *tau,
                     double *M) {
  int N = c->N, L = N + 1;
  for (int col = 0; col < L; col++) {
    for (int r = 0; r < N; r++) {
      double a = col < N ? Phi[(size_t)col * N + r] - (r == col) : Rp[r];
      M[(size_t)col * L + r] = a * c->sc[col] / c->sc[r];
    }
    M[(size_t)col * L + N] = tau[col];
  }
}

static double dot(int n, const double *a, const double *b) {
  double s = 0.0;
  for (int i = 0; i < n; i++)
    s += a[i] * b[i];
  return s;
}

/* The unit tangent at the last linearisation, oriented along `old` (scaled). */
static int tangent(cont *c, const double *Phi, const double *Rp, const double *old, double *tau,
                   double *M) {
  int L = c->N + 1, status;
  bordered(c, Phi, Rp, old, M);
  memset(tau, 0, (size_t)L * sizeof *tau);
  tau[c->N] = 1.0;
  if ((status = jn_shoot_solve(c->ctx, L, M, tau)) != JN_OK) return status;
  double nrm = sqrt(dot(L, tau, tau)), sgn = dot(L, tau, old) < 0 ? -1.0 : 1.0;
  for (int i = 0; i < L; i++)
    tau[i] *= sgn / nrm;
  return JN_OK;
}

/* The measures of the orbit from its state at t = 0: the peak-to-peak of every state (the
 * extremes of the cubic Hermite interpolant through the grid values and their rates, so the
 * error falls as the fourth power of the grid step) and the RMS of the chosen one (the
 * trapezoidal rule, exact to high order on a periodic grid). */
typedef struct {
  const jn_system_desc *d;
  const jn_from *rom; /* the full state lifted from the ROM's (u, v); NULL: the state itself */
  int N, coord, started;
  double t, *y, *dy, *yn, *dyn, *lo, *hi, sq, *y0;
  const jn_sim *sim; /* for a wide system's branch, which the observer sees as -1 */
  double defect; /* the ROM's: the largest jn_from_defect along the orbit */
} msr;

static void hermite_extremes(double h, double q0, double q1, double d0, double d1, double *lo,
                             double *hi) {
  double m0 = d0 * h, m1 = d1 * h;
  double a = 6 * q0 + 3 * m0 - 6 * q1 + 3 * m1, b = -6 * q0 - 4 * m0 + 6 * q1 - 2 * m1, cc = m0;
  double roots[2];
  int nr = 0;
  if (fabs(a) > 1e-300) {
    double disc = b * b - 4 * a * cc;
    if (disc >= 0) {
      double sq = sqrt(disc), qq = -0.5 * (b + (b >= 0 ? sq : -sq));
      roots[nr++] = qq / a;
      if (qq != 0) roots[nr++] = cc / qq;
    }
  } else if (fabs(b) > 1e-300) {
    roots[nr++] = -cc / b;
  }
  for (int k = 0; k < nr; k++) {
    double s = roots[k];
    if (!(s > 0 && s < 1)) continue;
    double s2 = s * s, s3 = s2 * s;
    double p = (2 * s3 - 3 * s2 + 1) * q0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * q1 +
               (s3 - s2) * m1;
    *lo = fmin(*lo, p);
    *hi = fmax(*hi, p);
  }
}

static int on_measure(double t, const double *w, int branch, int kind, void *ud) {
  (void)kind;
  msr *m = ud;
  int N = m->N;
  if (m->rom) {
    if (jn_from_lift(m->rom, t, w, branch, m->yn, m->dyn) != 0) return 1;
    m->defect = fmax(m->defect, jn_from_defect(m->rom, w, branch));
  } else {
    memcpy(m->yn, w, (size_t)N * sizeof *m->yn);
    int failed = m->d->wide
                     ? m->d->flow_bits(t, w, m->dyn, jn_sim_branch_bits(m->sim), m->d->user_data)
                     : m->d->flow(t, w, m->dyn, branch, m->d->user_data);
    if (failed) return 1;
  }
  const double *y = m->yn; /* the full state */
  if (!m->started) memcpy(m->y0, m->yn, (size_t)N * sizeof *m->y0);
  for (int i = 0; i < N; i++) {
    m->lo[i] = fmin(m->lo[i], y[i]);
    m->hi[i] = fmax(m->hi[i], y[i]);
  }
  if (m->started) {
    double h = t - m->t;
    if (h > 0)
      for (int i = 0; i < N; i++)
        hermite_extremes(h, m->y[i], y[i], m->dy[i], m->dyn[i], &m->lo[i], &m->hi[i]);
    m->sq += 0.5 * h * (m->y[m->coord] * m->y[m->coord] + y[m->coord] * y[m->coord]);
  }
  m->started = 1;
  m->t = t;
  memcpy(m->y, m->yn, (size_t)N * sizeof *m->y);
  memcpy(m->dy, m->dyn, (size_t)N * sizeof *m->dy);
  return 0;
}

/* The measures and the full state at t = 0 (y0, Nf values) of the orbit from u. */
static int measure(cont *c, const double *u, double *ptp, double *amp, double *y0) {
  int N = c->Nf, status = set_param(c, u[c->N]);
  if (status != JN_OK) return status;
  double T = period_at(c, u[c->N]);
  double *w = jn_calloc(c->ctx, 6 * (size_t)N, sizeof *w);
  if (!w) return JN_ERR_NOMEM;
  msr m = {jn_system_get_desc(c->shot),
           c->rom,
           N,
           c->o.coord,
           0,
           0.0,
           w,
           w + N,
           w + 2 * N,
           w + 3 * N,
           w + 4 * N,
           w + 5 * N,
           0.0,
           y0,
           NULL,
           0.0};
  for (int i = 0; i < N; i++)
    m.lo[i] = INFINITY, m.hi[i] = -INFINITY;
  jn_sim_opts so;
  jn_sim_opts_default(&so);
  so.t_end = T;
  so.dt_out = T / ((double)c->o.samples * c->o.period);
  so.rtol = c->o.shoot.rtol;
  so.atol = c->o.shoot.atol;
  so.integrator = c->o.shoot.integrator;
  so.max_steps = c->o.shoot.max_steps;
  jn_sim *sim = NULL;
  if ((status = jn_sim_create(c->ctx, c->shot, &so, &sim)) == JN_OK) {
    m.sim = sim;
    jn_sim_set_output(sim, on_measure, &m);
    status = jn_sim_run(sim, u, NULL, NULL);
  }
  jn_sim_free(sim);
  if (status == JN_OK) {
    for (int i = 0; i < N; i++)
      ptp[i] = m.hi[i] - m.lo[i];
    *amp = c->o.measure == JN_FRC_RMS ? sqrt(m.sq / T) : ptp[c->o.coord];
    c->defect = m.defect;
  }
  jn_dealloc(c->ctx, w);
  return status;
}

static int push_point(jn_frc *f, cont *c, const double *u, const double *Phi) {
  int N = c->Nf, status;
  if (f->count == f->cap) {
    int cap = f->cap ? 2 * f->cap : 64;
    double *p = jn_realloc(f->ctx, f->pts, (size_t)cap * (P_HEAD + 4 * (size_t)N) * sizeof *p);
    if (!p) return JN_ERR_NOMEM;
    f->pts = p;
    f->cap = cap;
  }
  double *pt = point(f, f->count);
  double *ptp = pt + P_HEAD, *y0 = ptp + N, *re = y0 + N, *im = re + N;
  for (int k = c->N; k < N; k++)
    re[k] = im[k] = NAN;
  if ((status = measure(c, u, ptp, &pt[2], y0)) != JN_OK ||
      (status = jn_floquet_multipliers(f->ctx, c->N, Phi, re, im)) != JN_OK)
    return status;
  int fr = c->o.param == JN_FRC_FREQUENCY;
  pt[0] = fr ? u[c->N] : c->base_freq;
  pt[1] = fr ? c->base_amp : u[c->N];
  pt[3] = hypot(re[0], im[0]);
  pt[4] = pt[3] < 1.0 - JN_FRC_FLOQUET_TOL;
  f->count++;
  return JN_OK;
}

static int push_bif(jn_frc *f, jn_bif_kind kind, double freq, double famp, double amp) {
  if (f->nbif == f->capbif) {
    int cap = f->capbif ? 2 * f->capbif : 8;
    bif *b = jn_realloc(f->ctx, f->bifs, (size_t)cap * sizeof *b);
    if (!b) return JN_ERR_NOMEM;
    f->bifs = b;
    f->capbif = cap;
  }
  f->bifs[f->nbif++] = (bif){kind, freq, famp, amp, f->count - 1};
  return JN_OK;
}

/* The multipliers of point i outside the unit circle by class: real above +1, real below -1,
 * complex; and the largest modulus in each class (0 when none). */
static void classes(const jn_frc *f, int i, int *cnt, double *big) {
  for (int k = 0; k < 3; k++)
    cnt[k] = 0, big[k] = 0.0;
  for (int k = 0; k < f->nmult; k++) {
    double re, im;
    jn_frc_multiplier(f, i, k, &re, &im);
    int cl = im != 0.0 ? 2 : re > 0 ? 0 : 1;
    double mod = hypot(re, im);
    if (mod > 1.0 + JN_FRC_FLOQUET_TOL) cnt[cl]++;
    big[cl] = fmax(big[cl], mod);
  }
}

/* Bifurcations between the last two points: a fold where the tangent's parameter component
 * changes sign (at fold_p, fold_amp where fold_point located it, else at the turning point of
 * the cubic Hermite interpolant of p along the arclength), the others where a class of multipliers
 * changes its count outside the circle (located by interpolating |mu| - 1). ds is the scaled
 * arclength between the points. */
static int detect(jn_frc *f, const cont *c, const double *tau0, const double *tau1, double ds,
                  double fold_p, double fold_amp) {
  int a = f->count - 2, b = f->count - 1, N = c->N, status, turned;
  int ca[3], cb[3];
  double ba[3], bb[3];
  const double *pa = point(f, a), *pb = point(f, b);
  int fr = c->o.param == JN_FRC_FREQUENCY;
  double qa = pa[fr ? 0 : 1], qb = pb[fr ? 0 : 1];
  classes(f, a, ca, ba);
  classes(f, b, cb, bb);
  turned = tau0[N] * tau1[N] < 0;
  if (turned) {
    /* p(s) on [0, 1] with p'(0) = tau0 ds sc, p'(1) = tau1 ds sc: its extremum */
    double lo = INFINITY, hi = -INFINITY, m0 = tau0[N] * c->sc[N] * ds,
           m1 = tau1[N] * c->sc[N] * ds;
    hermite_extremes(1.0, qa, qb, m0, m1, &lo, &hi);
    double q = tau0[N] > 0 ? hi : lo;
    if (!isfinite(q)) q = 0.5 * (qa + qb);
    double s = qb != qa ? fmin(1.0, fmax(0.0, (q - qa) / (qb - qa))) : 0.5;
    double amp = pa[2] + s * (pb[2] - pa[2]);
    if (isfinite(fold_p)) q = fold_p, amp = fold_amp; /* located on the curve itself */
    if ((status = push_bif(f, JN_BIF_FOLD, fr ? q : pa[0], fr ? pa[1] : q, amp)) != JN_OK)
      return status;
  }
  static const jn_bif_kind kinds[3] = {JN_BIF_BRANCH_POINT, JN_BIF_PERIOD_DOUBLING,
                                       JN_BIF_NEIMARK_SACKER};
  for (int k = 0; k < 3; k++) {
    if (ca[k] == cb[k] || (k == 0 && turned)) continue;
    double va = ba[k] - 1.0, vb = bb[k] - 1.0;
    double s = va != vb ? fmin(1.0, fmax(0.0, va / (va - vb))) : 0.5;
    if ((status = push_bif(f, kinds[k], pa[0] + s * (pb[0] - pa[0]), pa[1] + s * (pb[1] - pa[1]),
                           pa[2] + s * (pb[2] - pa[2]))) != JN_OK)
      return status;
  }
  return JN_OK;
}

/* The first orbit at p = from: Newton from `seed` when given, else from the linearised
 * twin's response (for the ROM its share in the mode); where that does not converge, from the
 * state after 50 forcing periods of the motion. A branch switch (`switching`) starts on an
 * orbit at a bifurcation, where Newton's matrix is singular: a seed that closes to 1e-8 of
 * its size is taken as it is. */
static int first_orbit(cont *c, const double *seed, int switching, double *u, double *Phi) {
  int N = c->N, Nf = c->Nf, iters, status;
  double *re = jn_calloc(c->ctx, 2 * (size_t)Nf, sizeof *re);
  if (!re) return JN_ERR_NOMEM;
  double *im = re + Nf;
  if ((status = set_param(c, u[N])) != JN_OK) goto cleanup;
  if (seed)
    memcpy(u, seed, (size_t)N * sizeof *u);
  else if (jn_frc_linear(c->ctx, c->F.m, &c->F.f, re, im) == JN_OK) {
    if (!c->rom)
      memcpy(u, im, (size_t)N * sizeof *u);
    else if (jn_from_project(c->rom, im, u) != JN_OK)
      u[0] = u[1] = 0.0;
  }
  double T = period_at(c, u[N]);
  if (switching) {
    double *yT = re, gap = 0.0, size = 0.0;
    if ((status = jn_shooter_map(c->sh, 0.0, T, u, yT, Phi)) != JN_OK) goto cleanup;
    for (int i = 0; i < N; i++)
      gap = fmax(gap, fabs(yT[i] - u[i])), size = fmax(size, fabs(u[i]));
    if (gap <= 1e-8 * size) goto cleanup;
  }
  if (jn_shooter_newton(c->sh, 0.0, T, u, Phi, &iters) == JN_OK) goto cleanup;
  if ((status = jn_shooter_map(c->sh, 0.0, 50 * T, u, u, NULL)) != JN_OK) goto cleanup;
  status = jn_shooter_newton(c->sh, 0.0, T, u, Phi, &iters);

cleanup:
  jn_dealloc(c->ctx, re);
  return status;
}

static int check_opts(jn_ctx *ctx, const jn_mech *m, const jn_frc_opts *o) {
  if (o->param != JN_FRC_FREQUENCY && o->param != JN_FRC_AMPLITUDE)
    return jn_fail(ctx, JN_ERR_INPUT, "frc: unknown parameter %d", (int)o->param);
  if (!isfinite(o->from) || !isfinite(o->to) || o->from == o->to)
    return jn_fail(ctx, JN_ERR_INPUT, "frc: the range needs two different finite ends");
  if (o->param == JN_FRC_FREQUENCY && !(fmin(o->from, o->to) > 0))
    return jn_fail(ctx, JN_ERR_INPUT, "frc: frequencies must be positive");
  if (o->period < 1 || o->period > 1000)
    return jn_fail(ctx, JN_ERR_INPUT, "frc: the period multiple must be in 1 .. 1000");
  if (o->coord < 0 || o->coord >= 2 * jn_mech_ndof(m))
    return jn_fail(ctx, JN_ERR_INPUT, "frc: state %d out of range", o->coord);
  if (o->max_points < 2 || !(o->ds_max > 0) || !(o->ds_min > 0) || o->ds_min > o->ds_max ||
      o->samples < 8)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "frc: max_points >= 2, 0 < ds_min <= ds_max and samples >= 8");
  return JN_OK;
}

/* The corrector stops at a step of this size in scaled unknowns (amplitudes of order 1): the
 * residual itself is only known to the integration's tolerance, so much smaller steps are
 * noise, and the quadratic convergence leaves the point far closer than this. */
#define CORRECTOR_TOL 1e-8

/* One continuation step from u along tau with step h: the corrected point in un (its
 * linearisation in Phi, Rp) and the number of corrector iterations, or a status. */
static int correct(cont *c, const double *u, const double *tau, double h, double *un, double *Phi,
                   double *Rp, double *w, int *iters) {
  int N = c->N, L = N + 1, status;
  double *zp = w, *R = zp + L, *M = R + L, *dz = M + (size_t)L * L, *lw = dz + L;
  for (int i = 0; i < L; i++) {
    zp[i] = u[i] / c->sc[i] + h * tau[i];
    un[i] = zp[i] * c->sc[i];
  }
  for (int it = 1; it <= 12; it++) {
    if ((status = linearise(c, un, R, Phi, Rp, lw)) != JN_OK) return status;
    bordered(c, Phi, Rp, tau, M);
    double arc = 0.0;
    for (int i = 0; i < L; i++)
      arc += tau[i] * (un[i] / c->sc[i] - zp[i]);
    for (int r = 0; r < N; r++)
      dz[r] = -R[r] / c->sc[r];
    dz[N] = -arc;
    if ((status = jn_shoot_solve(c->ctx, L, M, dz)) != JN_OK) return status;
    double step = 0.0;
    for (int i = 0; i < L; i++) {
      un[i] += dz[i] * c->sc[i];
      step = fmax(step, fabs(dz[i]));
    }
    if (!(step < 10 * h + 1.0)) return JN_ERR_SOLVER;
    if (step <= CORRECTOR_TOL) {
      *iters = it;
      return JN_OK;
    }
  }
  return JN_ERR_SOLVER;
}

/* The fold between u (tangent tau, parameter component of one sign) and the point a step h
 * along it (the other sign, g_end there): the zero of the tangent's parameter component along
 * the chord's arclength by the Illinois method, each trial point corrected onto the curve. Its
 * parameter and measure, or NAN where it cannot be located (the caller falls back to
 * interpolation). */
static int fold_point(cont *c, const double *u, const double *tau, double h, double g_end,
                      double *p, double *amp) {
  int N = c->N, L = N + 1, status = JN_OK, iters;
  size_t NN = (size_t)N * (size_t)N;
  *p = *amp = NAN;
  double *w = jn_calloc(c->ctx,
                        2 * (size_t)L + NN + (size_t)N + (size_t)L * L +
                            (4 * (size_t)L + (size_t)L * L + 3 * (size_t)L) + 2 * (size_t)c->Nf,
                        sizeof *w);
  if (!w) return JN_ERR_NOMEM;
  double *uf = w, *tf = uf + L, *Phi = tf + L, *Rp = Phi + NN, *M = Rp + N, *cw = M + (size_t)L * L;
  double *ptp = cw + 4 * (size_t)L + (size_t)L * L + 3 * (size_t)L;
  double a = 0.0, b = h, ga = tau[N], gb = g_end, s = 0.0;
  int side = 0;
  for (int it = 0; it < 40 && b - a > 1e-9 * h; it++) {
    s = (a * gb - b * ga) / (gb - ga);
    if (!(s > a && s < b)) s = 0.5 * (a + b);
    if (correct(c, u, tau, s, uf, Phi, Rp, cw, &iters) != JN_OK ||
        tangent(c, Phi, Rp, tau, tf, M) != JN_OK)
      goto cleanup; /* not located: interpolation instead */
    double g = tf[N];
    if (fabs(g) < 1e-12) break;
    if (g * ga > 0) {
      a = s, ga = g;
      if (side == -1) gb *= 0.5;
      side = -1;
    } else {
      b = s, gb = g;
      if (side == 1) ga *= 0.5;
      side = 1;
    }
  }
  if ((status = measure(c, uf, ptp, amp, ptp + c->Nf)) != JN_OK) goto cleanup;
  *p = uf[N];

cleanup:
  jn_dealloc(c->ctx, w);
  if (status != JN_OK) *p = *amp = NAN;
  return status == JN_ERR_NOMEM ? status : JN_OK;
}

void jn_frc_rom_opts_default(jn_frc_rom_opts *r) {
  r->nnm = 1;
  r->master = -1;
  r->order = JN_NNM_DEFAULT_ORDER;
  r->defect_max = JN_FRC_ROM_DEFECT_MAX;
}

/* The stop where the ROM leaves the manifolds' domain (the parameter's name and value, the
 * defect, the limit). */
#define ROM_DOMAIN                                                                                 \
  "the ROM left its manifolds' domain at %s %.9g: their invariance defect along the orbit is "     \
  "%.3g of the state (limit %g); beyond it the series no longer describe the model's flow"

/* The curve of the full model (ro NULL) or of the ROM, from the orbit Newton reaches from
 * `seed` (NULL: from the linear response) and, where `dir` is given, first along that state
 * direction at a fixed parameter (a branch switch). */
static int run(jn_ctx *ctx, const jn_mech *m, const jn_forcing *fo, const jn_frc_opts *o,
               const jn_frc_rom_opts *ro, const double *seed, const double *dir_in, jn_frc **out) {
  int status, Nf = 2 * jn_mech_ndof(m), N = ro ? 2 : Nf, L = N + 1;
  double dmax = !ro ? INFINITY : ro->defect_max > 0 ? ro->defect_max : JN_FRC_ROM_DEFECT_MAX;
  size_t NN = (size_t)N * (size_t)N;
  cont c = {0};
  jn_frc *f = NULL;
  double *w = NULL;
  *out = NULL;
  if ((status = check_opts(ctx, m, o)) != JN_OK) return status;
  c.ctx = ctx;
  c.o = *o;
  c.N = N;
  c.Nf = Nf;
  c.base_amp = fo->amplitude;
  c.base_freq = fo->frequency;
  jn_forcing start = *fo;
  if (o->param == JN_FRC_FREQUENCY)
    start.frequency = o->from;
  else
    start.amplitude = o->from;
  if ((status = family_create(ctx, m, &start, &c.F)) != JN_OK) goto cleanup;
  c.shot = c.F.sys;
  if (ro) {
    if ((status = jn_from_create(ctx, c.F.m, c.F.sys, ro->nnm, ro->master, ro->order, &c.rom)) !=
        JN_OK)
      goto cleanup;
    c.shot = jn_from_system(c.rom);
  }
  if ((status = jn_shooter_create(ctx, c.shot, &o->shoot, &c.sh)) != JN_OK) goto cleanup;
  status = JN_ERR_NOMEM;
  if (!(f = jn_calloc(ctx, 1, sizeof *f))) goto cleanup;
  f->ctx = ctx;
  f->N = Nf;
  f->nmult = N;
  /* u, un, tau, tau1, sc, Phi, Rp, M, and correct()'s and linearise()'s scratch */
  size_t nw = 6 * (size_t)L + NN + (size_t)N + (size_t)L * L + 4 * (size_t)L + (size_t)L * L +
              3 * (size_t)L;
  if (!(w = jn_calloc(ctx, nw, sizeof *w))) goto cleanup;
  double *u = w, *un = u + L, *tau = un + L, *tau1 = tau + L, *Phi = tau1 + L, *Rp = Phi + NN;
  double *M = Rp + N, *cw = M + (size_t)L * L;
  c.sc = cw + 4 * (size_t)L + (size_t)L * L + 3 * (size_t)L;
  u[N] = o->from;
  if ((status = first_orbit(&c, seed, dir_in != NULL, u, Phi)) != JN_OK) {
    snprintf(f->stop, sizeof f->stop, "no periodic orbit found at the start: %s",
             jn_ctx_errmsg(ctx));
    status = JN_OK;
    goto cleanup;
  }
  if ((status = push_point(f, &c, u, Phi)) != JN_OK) goto cleanup;
  const char *pname = o->param == JN_FRC_FREQUENCY ? "f" : "amplitude";
  if (c.rom && c.defect > dmax) {
    f->count = 0;
    snprintf(f->stop, sizeof f->stop, ROM_DOMAIN " (already at the start)", pname, u[N], c.defect,
             dmax);
    goto cleanup;
  }
  if (o->progress) o->progress(f, o->progress_user);
  /* scales: half the peak-to-peak of the full state's positions and of its velocities at the
   * start (the ROM's (u, v) is a position and a velocity too) */
  double lx = 0.0, lv = 0.0;
  for (int i = 0; i < Nf; i++) {
    double a = 0.5 * jn_frc_peak_to_peak(f, 0)[i];
    if (i < Nf / 2)
      lx = fmax(lx, a);
    else
      lv = fmax(lv, a);
  }
  if (!(lx > 0)) lx = 1e-6;
  if (!(lv > 0)) lv = lx * 2 * JN_PI * c.base_freq;
  for (int i = 0; i < N; i++)
    c.sc[i] = i < N / 2 ? lx : lv;
  c.sc[N] = fabs(o->to - o->from);
  double dir = o->to > o->from ? 1.0 : -1.0;
  const double *along = dir_in;
  double *Rtmp = un; /* the tangent needs dR/dp at the start */
  if ((status = linearise(&c, u, Rtmp, Phi, Rp, cw)) != JN_OK) goto cleanup;
  memset(tau1, 0, (size_t)L * sizeof *tau1);
  tau1[N] = dir;
  if (along) {
    /* a branch switch: the new branch leaves along `along` with the parameter held */
    double nrm = 0.0;
    for (int i = 0; i < N; i++) {
      tau[i] = along[i] / c.sc[i];
      nrm += tau[i] * tau[i];
    }
    if (!(nrm > 0)) {
      status = jn_fail(ctx, JN_ERR_INPUT, "frc: the start direction is zero");
      goto cleanup;
    }
    for (int i = 0; i < N; i++)
      tau[i] /= sqrt(nrm);
    tau[N] = 0.0;
  } else if ((status = tangent(&c, Phi, Rp, tau1, tau, M)) != JN_OK)
    goto cleanup;
  double h = fmax(0.25 * o->ds_max, o->ds_min), hmin = o->ds_min;
  double arcs[JN_FRC_STALL_POINTS] = {0}, arc = 0.0; /* the last steps' lengths, their sum */
  int steps = 0;
  while (f->count < o->max_points) {
    int iters = 0;
    status = correct(&c, u, tau, h, un, Phi, Rp, cw, &iters);
    if (status == JN_OK) status = tangent(&c, Phi, Rp, tau, tau1, M);
    if (status == JN_ERR_NOMEM) goto cleanup;
    int ok = status == JN_OK && (dot(L, tau, tau1) > 0.985 || h <= 4 * hmin);
    if (!ok) {
      h *= 0.5;
      if (h < hmin) {
        snprintf(f->stop, sizeof f->stop, "the step fell below %g at %s %.9g%s%s", hmin, pname,
                 u[N], status != JN_OK ? ": " : "", status != JN_OK ? jn_ctx_errmsg(ctx) : "");
        status = JN_OK;
        goto cleanup;
      }
      continue;
    }
    double ds = 0.0;
    for (int i = 0; i < L; i++)
      ds += (un[i] - u[i]) * (un[i] - u[i]) / (c.sc[i] * c.sc[i]);
    ds = sqrt(ds);
    int beyond = (un[N] - o->to) * dir > 0, before = (un[N] - o->from) * dir < 0;
    if (beyond) {
      /* end exactly at `to`: Newton at fixed parameter from the chord's point there */
      double s = (o->to - u[N]) / (un[N] - u[N]);
      for (int i = 0; i < N; i++)
        un[i] = u[i] + s * (un[i] - u[i]);
      un[N] = o->to;
      int it2;
      if ((status = set_param(&c, un[N])) != JN_OK ||
          (status = jn_shooter_newton(c.sh, 0.0, period_at(&c, un[N]), un, Phi, &it2)) != JN_OK) {
        snprintf(f->stop, sizeof f->stop, "no orbit at the end of the range: %s",
                 jn_ctx_errmsg(ctx));
        status = JN_OK;
        goto cleanup;
      }
    }
    double fold_p = NAN, fold_amp = NAN;
    if (tau[N] * tau1[N] < 0 &&
        (status = fold_point(&c, u, tau, h, tau1[N], &fold_p, &fold_amp)) != JN_OK)
      goto cleanup;
    if ((status = push_point(f, &c, un, Phi)) != JN_OK) goto cleanup;
    if (c.rom && c.defect > dmax) {
      /* the orbit is the ROM's, not the model's: it is not kept */
      f->count--;
      snprintf(f->stop, sizeof f->stop, ROM_DOMAIN, pname, un[N], c.defect, dmax);
      break;
    }
    if ((status = detect(f, &c, tau, tau1, ds, fold_p, fold_amp)) != JN_OK) goto cleanup;
    if (o->progress) o->progress(f, o->progress_user);
    if (beyond) break;
    if (before) {
      snprintf(f->stop, sizeof f->stop, "the curve turned back out of the range at %.9g", un[N]);
      break;
    }
    memcpy(u, un, (size_t)L * sizeof *u);
    memcpy(tau, tau1, (size_t)L * sizeof *tau);
    arc += ds - arcs[steps % JN_FRC_STALL_POINTS];
    arcs[steps++ % JN_FRC_STALL_POINTS] = ds;
    if (steps >= JN_FRC_STALL_POINTS && arc < JN_FRC_STALL_ARC) {
      snprintf(f->stop, sizeof f->stop,
               "no progress: the last %d points covered %.3g of scaled arclength (less than %g) "
               "at %s %.9g",
               JN_FRC_STALL_POINTS, arc, JN_FRC_STALL_ARC, pname, u[N]);
      break;
    }
    if (iters <= 3)
      h = fmin(o->ds_max, 1.5 * h);
    else if (iters >= 6 && (h *= 0.7) < hmin) {
      /* the corrector needs many iterations however short the step: a floor, not a crawl */
      snprintf(f->stop, sizeof f->stop,
               "the step fell below %g at %s %.9g (the corrector took %d iterations)", hmin, pname,
               u[N], iters);
      break;
    }
  }
  if (f->count >= o->max_points && !f->stop[0])
    snprintf(f->stop, sizeof f->stop, "the point budget (%d) ran out at %.9g", o->max_points, u[N]);
  status = JN_OK;

cleanup:
  jn_dealloc(ctx, w);
  jn_shooter_free(c.sh);
  jn_from_free(c.rom);
  family_free(&c.F);
  if (status != JN_OK) {
    jn_frc_free(f);
    return status;
  }
  *out = f;
  return JN_OK;
}

int jn_frc_create(jn_ctx *ctx, const jn_mech *m, const jn_forcing *f, const jn_frc_opts *o,
                  jn_frc **out) {
  return run(ctx, m, f, o, NULL, NULL, NULL, out);
}

int jn_frc_create_from(jn_ctx *ctx, const jn_mech *m, const jn_forcing *f, const jn_frc_opts *o,
                       const double *y0, const double *dir, jn_frc **out) {
  *out = NULL;
  if (!y0) return jn_fail(ctx, JN_ERR_INPUT, "frc: the start needs a state");
  return run(ctx, m, f, o, NULL, y0, dir, out);
}

int jn_frc_rom_create(jn_ctx *ctx, const jn_mech *m, const jn_forcing *f, const jn_frc_opts *o,
                      const jn_frc_rom_opts *r, jn_frc **out) {
  jn_frc_rom_opts d;
  if (!r) jn_frc_rom_opts_default(&d);
  return run(ctx, m, f, o, r ? r : &d, NULL, NULL, out);
}

/* ---- subharmonic starts ------------------------------------------------------------------ */

int jn_frc_seed_long(jn_ctx *ctx, const jn_mech *m, const jn_forcing *f, int periods,
                     const jn_shoot_opts *so, double *y) {
  int status;
  family F;
  jn_shooter *sh = NULL;
  memset(y, 0, (size_t)(2 * jn_mech_ndof(m)) * sizeof *y);
  if (periods < 1) return jn_fail(ctx, JN_ERR_INPUT, "frc: a long-run seed needs periods >= 1");
  if ((status = family_create(ctx, m, f, &F)) == JN_OK &&
      (status = jn_shooter_create(ctx, F.sys, so, &sh)) == JN_OK)
    status = jn_shooter_map(sh, 0.0, periods / f->frequency, y, y, NULL);
  jn_shooter_free(sh);
  family_free(&F);
  return status;
}

/* The real multiplier nearest -1 of the period-k orbit at parameter q (Newton from y, which
 * becomes the orbit), its eigenvector in dir when asked; mu is NAN when none is real. */
typedef struct {
  jn_ctx *ctx;
  family *F;
  jn_shooter *sh;
  const jn_frc_opts *o;
  int N;
  double *Phi, *A, *VR, *re, *im;
} pd_probe;

static int pd_at(pd_probe *P, double q, double *y, double *mu, double *dir) {
  int status, N = P->N, iters, fr = P->o->param == JN_FRC_FREQUENCY;
  size_t NN = (size_t)N * (size_t)N;
  double freq = fr ? q : P->F->f.frequency;
  if ((status = family_set(P->F, fr ? P->F->f.amplitude : q, freq)) != JN_OK ||
      (status = jn_shooter_newton(P->sh, 0.0, P->o->period / freq, y, P->Phi, &iters)) != JN_OK)
    return status;
  memcpy(P->A, P->Phi, NN * sizeof *P->A);
  lapack_int info = LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', dir ? 'V' : 'N', N, P->A, N, P->re, P->im,
                                  NULL, 1, P->VR, N);
  if (info != 0)
    return jn_fail(P->ctx, JN_ERR_SOLVER, "frc: the multipliers at %.9g (dgeev info %d)", q,
                   (int)info);
  int k = -1;
  for (int i = 0; i < N; i++)
    if (P->im[i] == 0.0 && (k < 0 || fabs(P->re[i] + 1) < fabs(P->re[k] + 1))) k = i;
  *mu = k < 0 ? NAN : P->re[k];
  if (dir && k >= 0) memcpy(dir, P->VR + (size_t)k * N, (size_t)N * sizeof *dir);
  return JN_OK;
}

int jn_frc_period_doubling(jn_ctx *ctx, const jn_mech *m, const jn_forcing *fo,
                           const jn_frc_opts *o, const jn_frc *base, int b, double *p, double *y0,
                           double *dir) {
  int status, N = 2 * jn_mech_ndof(m), after;
  size_t NN = (size_t)N * (size_t)N;
  jn_bif_kind kind;
  double fr, fa, mu;
  family F;
  jn_shooter *sh = NULL;
  double *w = NULL;
  if (!base || jn_frc_dim(base) != N || jn_frc_n_multipliers(base) != N)
    return jn_fail(ctx, JN_ERR_INPUT, "frc: the period-doubling start needs a shooting curve");
  if (jn_frc_bifurcation(base, b, &kind, &fr, &fa, NULL, &after) != JN_OK ||
      kind != JN_BIF_PERIOD_DOUBLING || after < 1)
    return jn_fail(ctx, JN_ERR_INPUT, "frc: bifurcation %d of the curve is no period doubling", b);
  jn_forcing at = *fo;
  at.frequency = fr;
  at.amplitude = fa;
  int byf = o->param == JN_FRC_FREQUENCY;
  if ((status = family_create(ctx, m, &at, &F)) != JN_OK) goto cleanup;
  if ((status = jn_shooter_create(ctx, F.sys, &o->shoot, &sh)) != JN_OK) goto cleanup;
  if (!(w = jn_calloc(ctx, 3 * NN + 5 * (size_t)N, sizeof *w))) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  pd_probe P = {ctx, &F, sh, o, N, w, w + NN, w + 2 * NN, w + 3 * NN, w + 3 * NN + N};
  double *ya = P.im + N, *yb = ya + N;
  /* the multiplier through -1 between the curve's points either side: Illinois on mu + 1, each
   * trial orbit by Newton from the nearer side's; where no multiplier is real (a complex pair
   * inside the circle, before it splits) mu + 1 counts as 1, the side before the doubling */
  double qa = byf ? jn_frc_frequency(base, after - 1) : jn_frc_forcing_amplitude(base, after - 1);
  double qb = byf ? jn_frc_frequency(base, after) : jn_frc_forcing_amplitude(base, after);
  memcpy(ya, jn_frc_y0(base, after - 1), (size_t)N * sizeof *ya);
  memcpy(yb, jn_frc_y0(base, after), (size_t)N * sizeof *yb);
  double ga, gb, q = byf ? fr : fa;
  if ((status = pd_at(&P, qa, ya, &mu, NULL)) != JN_OK) goto cleanup;
  ga = isfinite(mu) ? mu + 1 : 1.0;
  if ((status = pd_at(&P, qb, yb, &mu, NULL)) != JN_OK) goto cleanup;
  gb = isfinite(mu) ? mu + 1 : 1.0;
  if (ga * gb < 0) {
    int side = 0;
    for (int it = 0; it < 60 && fabs(qb - qa) > 1e-12 * fabs(q); it++) {
      q = (qa * gb - qb * ga) / (gb - ga);
      double *y = fabs(q - qa) < fabs(q - qb) ? ya : yb;
      memcpy(y0, y, (size_t)N * sizeof *y0);
      if ((status = pd_at(&P, q, y0, &mu, NULL)) != JN_OK) goto cleanup;
      double g = isfinite(mu) ? mu + 1 : 1.0;
      if (g == 0.0) break;
      if (g * ga > 0) {
        qa = q, ga = g, memcpy(ya, y0, (size_t)N * sizeof *ya);
        if (side == -1) gb *= 0.5;
        side = -1;
      } else {
        qb = q, gb = g, memcpy(yb, y0, (size_t)N * sizeof *yb);
        if (side == 1) ga *= 0.5;
        side = 1;
      }
    }
  }
  /* the orbit and its eigenvector at the located point (the curve's own where the multiplier
   * was not bracketed) */
  memcpy(y0, fabs(q - qa) < fabs(q - qb) ? ya : yb, (size_t)N * sizeof *y0);
  if ((status = pd_at(&P, q, y0, &mu, dir)) != JN_OK) goto cleanup;
  if (!(fabs(mu + 1) < 0.2)) {
    status = jn_fail(ctx, JN_ERR_SOLVER,
                     "frc: no real multiplier near -1 at the period doubling located at %.9g", q);
    goto cleanup;
  }
  *p = q;

cleanup:
  jn_dealloc(ctx, w);
  jn_shooter_free(sh);
  family_free(&F);
  return status;
}
