/* The benchmark cases: the quarter cars started on their first nonlinear normal mode, the full
 * car from a heave and from a roll displacement, the smooth full car as the control, and the
 * two families of network chains that show how the cost grows with the number of masses
 * (family a: the linear algebra grows, four guards) and with the number of guards (family b:
 * one piecewise damper per mass). Every case is a model in the mechanical form; the chains are
 * built here with jn_mech_create / jn_mech_add_element. */
#include "bench/bench.h"
#include "jounce/limits.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The chains discretise one continuous bar, so that every N simulates the same physics: total
 * mass CH_MASS, stiffness CH_STIFF of the whole bar (fixed at one end, free at the other; the
 * lowest frequency is close to pi/2 sqrt(K/M) = 15.7 rad/s for every N), Kelvin-Voigt link
 * damping CH_LINK_C (of the whole bar), and dampers to ground. The highest frequencies grow
 * like N (springs) and N^2 (link dampers): the large chains are stiff. */
#define CH_MASS 100.0
#define CH_STIFF 1e4
#define CH_LINK_C 2.0
/* family a: four piecewise-linear dampers to ground (at 1/4, 1/2, 3/4 of the bar and its
 * free end), like four shock absorbers; family b: one at every mass, the total the same as
 * a uniform distributed damper. */
#define CH_A_COMP 50.0
#define CH_A_REB 150.0
#define CH_B_COMP 100.0
#define CH_B_REB 300.0
#define CH_AMP 0.02

void bench_case_close(bench_case *c) {
  if (!c) return;
  jn_system_free(c->sys);
  jn_model_free(c->model);
  jn_mech_free(c->own);
  free(c->y0);
  free(c->obs);
  memset(c, 0, sizeof *c);
}

static int build_chain(jn_ctx *ctx, char family, int N, jn_mech **out) {
  jn_mech *m = NULL;
  int status = jn_mech_create(ctx, N, &m);
  char name[32];
  double mass = CH_MASS / N, k = CH_STIFF * N, c = CH_LINK_C * N;
  for (int i = 0; status == JN_OK && i < N; i++) {
    snprintf(name, sizeof name, "m%d", i);
    status = jn_mech_set_coord(m, i, name, mass);
  }
  /* link i joins mass i to mass i - 1 (mass 0 to the ground) */
  jn_law link = {0};
  link.k[1] = k;
  link.damper = JN_DAMPER_LINEAR;
  link.c1[0] = link.c1[1] = c;
  for (int i = 0; status == JN_OK && i < N; i++) {
    int coord[2] = {i, i - 1};
    double coef[2] = {1.0, -1.0};
    snprintf(name, sizeof name, "link%d", i);
    status = jn_mech_add_element(m, name, i == 0 ? 1 : 2, coord, coef, &link);
  }
  jn_law shock = {0};
  shock.damper = JN_DAMPER_PIECEWISE_LINEAR;
  for (int i = 0; status == JN_OK && i < N; i++) {
    if (family == 'a') {
      int at = 0;
      for (int q = 1; q <= 4; q++)
        at |= i == (q * N) / 4 - 1;
      if (!at) continue;
      shock.c1[0] = CH_A_COMP;
      shock.c1[1] = CH_A_REB;
    } else {
      shock.c1[0] = CH_B_COMP / N;
      shock.c1[1] = CH_B_REB / N;
    }
    int coord[1] = {i};
    double coef[1] = {1.0};
    snprintf(name, sizeof name, "shock%d", i);
    status = jn_mech_add_element(m, name, 1, coord, coef, &shock);
  }
  if (status != JN_OK) {
    jn_mech_free(m);
    m = NULL;
  }
  *out = m;
  return status;
}

/* The state on NNM 1 at body amplitude `amp` with the master at rest, (u, v) = (amp, 0). On
 * the damped manifold the wheel still moves there, so the damper's V = -x2' decides the
 * branch: the point of branch b is a consistent start when the start rule puts it in b. When
 * neither branch's point is (the piecewise-cubic car at 50 mm), the point nearer the switching
 * surface (smaller |V|) is taken and the start rule picks its branch. */
static int nnm_start(jn_ctx *ctx, bench_case *c, double amp) {
  double y[2][4], best = HUGE_VAL;
  int pick = -1;
  for (int b = 0; b < 2; b++) {
    jn_nnm *nnm = NULL;
    int status = jn_nnm_create(ctx, c->mech, b, 1, 0, JN_NNM_DEFAULT_ORDER, &nnm);
    if (status != JN_OK) return status;
    double w[2] = {amp, 0.0};
    jn_nnm_eval(nnm, w, y[b]);
    jn_nnm_free(nnm);
    double V = fabs(y[b][2] - y[b][3]);
    if (jn_mech_initial_branch(c->mech, y[b]) == b) V = -1.0; /* consistent: preferred */
    if (V < best) {
      best = V;
      pick = b;
    }
  }
  memcpy(c->y0, y[pick], sizeof y[pick]);
  int start = jn_mech_initial_branch(c->mech, c->y0);
  snprintf(c->start, sizeof c->start,
           "NNM 1 of branch %d (Shaw-Pierre order %d, master x1) at x1 = %g m, x1_dot = 0: x2 = "
           "%.6g m, x2_dot = %.6g m/s; starts in branch %d%s",
           pick, JN_NNM_DEFAULT_ORDER, amp, c->y0[1], c->y0[3], start,
           start == pick ? "" : " (neither branch's point lies in its own branch)");
  return JN_OK;
}

static int parse_chain(const char *name, char *family, int *N) {
  char f, extra;
  if (sscanf(name, "chain-%c-%d%c", &f, N, &extra) != 2) return 0;
  *family = f;
  return (f == 'a' || f == 'b') && *N >= 4 && *N <= 1000000;
}

int bench_case_open(jn_ctx *ctx, const char *name, bench_case *c) {
  int status = JN_OK;
  const char *preset = NULL;
  char family = 0;
  int N = 0;
  memset(c, 0, sizeof *c);
  snprintf(c->name, sizeof c->name, "%s", name);
  c->atol_scale = 1e-3;
  c->t_end = 5.0;
  if (strcmp(name, "qc-pwl") == 0)
    preset = "quarter-car-pwl";
  else if (strcmp(name, "qc-pwc") == 0)
    preset = "quarter-car-pwc";
  else if (strcmp(name, "fc-pwl-heave") == 0 || strcmp(name, "fc-pwl-roll") == 0)
    preset = "full-car-pwl";
  else if (strcmp(name, "fc-smooth") == 0)
    preset = "full-car";
  else if (!parse_chain(name, &family, &N))
    return jn_fail(ctx, JN_ERR_INPUT, "unknown case '%s'", name);
  if (preset) {
    if ((status = jn_model_load(ctx, preset, NULL, 0, 0, &c->model)) != JN_OK) goto cleanup;
    c->mech = jn_model_mech(c->model);
    snprintf(c->what, sizeof c->what, "%s, %g s", preset, c->t_end);
  } else {
    if ((status = build_chain(ctx, family, N, &c->own)) != JN_OK) goto cleanup;
    c->mech = c->own;
    c->t_end = 1.0;
    c->stiff = 1;
    snprintf(c->what, sizeof c->what, "chain (%c), N = %d masses, %d piecewise dampers, %g s",
             family, N, family == 'a' ? 4 : N, c->t_end);
  }
  c->ndof = jn_mech_ndof(c->mech);
  c->n = 2 * c->ndof;
  c->n_guards = jn_mech_n_guards(c->mech);
  c->y0 = calloc((size_t)c->n, sizeof *c->y0);
  c->n_obs = c->ndof <= BENCH_MAX_OBS ? c->ndof : BENCH_MAX_OBS;
  c->obs = calloc((size_t)c->n_obs, sizeof *c->obs);
  if (!c->y0 || !c->obs) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  for (int k = 0; k < c->n_obs; k++)
    c->obs[k] = c->n_obs == c->ndof ? k : (int)lround((double)k * (c->ndof - 1) / (c->n_obs - 1));
  if (strncmp(name, "qc-", 3) == 0) {
    if ((status = nnm_start(ctx, c, 0.05)) != JN_OK) goto cleanup;
  } else if (strcmp(name, "fc-pwl-roll") == 0) {
    c->y0[2] = 6.0 * JN_PI / 180.0;
    snprintf(c->start, sizeof c->start, "beta = 6 deg, at rest");
  } else if (preset) {
    c->y0[0] = 0.1;
    snprintf(c->start, sizeof c->start, "z = 100 mm, at rest");
  } else {
    /* three modes of the bar, so that the guards switch at spread-out instants */
    for (int i = 0; i < N; i++) {
      double s = (double)(i + 1) / N;
      c->y0[i] = CH_AMP *
                 (sin(0.5 * JN_PI * s) + 0.5 * sin(1.5 * JN_PI * s) + 0.25 * sin(2.5 * JN_PI * s));
    }
    snprintf(c->start, sizeof c->start,
             "x_i = %g m (sin(pi s/2) + sin(3 pi s/2)/2 + sin(5 pi s/2)/4), s = (i+1)/N, at rest",
             CH_AMP);
  }
  if ((status = jn_mech_system(ctx, c->mech, 0, &c->sys)) != JN_OK) goto cleanup;
  return JN_OK;

cleanup:
  bench_case_close(c);
  return status;
}
