/* Models for the modes and NNM tests, built here through the mechanical-form API from the
 * numbers of the design notes' tables (not from the presets), so that the tests do not depend
 * on the model files they would otherwise share a bug with. */
#ifndef JOUNCE_TESTS_NNM_MODELS_H
#define JOUNCE_TESTS_NNM_MODELS_H

#include <math.h>
#include <string.h>

#include "jounce/jounce.h"

/* Quarter car of Table 2: body x1 (M), wheel x2 (m); spring k1 U + k3 U^3 and damper
 * (c1 V + c3 V^3 compression, rebound given separately) between them; tyre ct on x2. */
static inline jn_mech *tm_quarter_car(jn_ctx *ctx, double k3, jn_damper_law law, double c_comp,
                                      double c_reb, double c3_comp, double c3_reb) {
  jn_mech *m = NULL;
  jn_law susp = {0}, tyre = {0};
  susp.k[1] = 55000;
  susp.k[3] = k3;
  susp.damper = law;
  susp.c1[0] = c_comp;
  susp.c1[1] = c_reb;
  susp.c3[0] = c3_comp;
  susp.c3[1] = c3_reb;
  tyre.k[1] = 258000;
  const int sc[2] = {0, 1}, tc[1] = {1};
  const double sk[2] = {1, -1}, tk[1] = {1};
  if (jn_mech_create(ctx, 2, &m) || jn_mech_set_coord(m, 0, "x1", 592.25) ||
      jn_mech_set_coord(m, 1, "x2", 108.5) ||
      jn_mech_add_element(m, "suspension", 2, sc, sk, &susp) ||
      jn_mech_add_element(m, "tyre", 1, tc, tk, &tyre)) {
    jn_mech_free(m);
    return NULL;
  }
  return m;
}

/* The quarter car of Table 2 (spring k1 55000 plus k3, tyre 258000) with the semi-active law
 * `law` (jounce/model.h names) on the suspension: c_min 300, c_max 3000 and, for a clipped
 * law, c_ref 2500; its reference row the body's velocity (ref 0) or the wheel's (ref 1). */
static inline jn_mech *tm_semiactive_quarter(jn_ctx *ctx, const char *law, int ref, double k3) {
  jn_mech *m = NULL;
  jn_law susp = {0}, tyre = {0};
  if (jn_damper_law_from_name(law, &susp.damper) != JN_OK) return NULL;
  susp.k[1] = 55000, susp.k[3] = k3;
  susp.p[0] = 300, susp.p[1] = 3000;
  if (strncmp(law, "clipped", 7) == 0) susp.p[2] = 2500;
  tyre.k[1] = 258000;
  const int c0[2] = {0, 1}, c1[1] = {ref}, ct[1] = {1};
  const double v0[2] = {1, -1}, v1[1] = {1}, vt[1] = {1};
  const int nt[2] = {2, 1}, *co[2] = {c0, c1};
  const double *cf[2] = {v0, v1};
  if (jn_mech_create(ctx, 2, &m) || jn_mech_set_coord(m, 0, "x1", 592.25) ||
      jn_mech_set_coord(m, 1, "x2", 108.5) ||
      jn_mech_add_element_rows(m, "suspension", 2, nt, co, cf, &susp) ||
      jn_mech_add_element(m, "tyre", 1, ct, vt, &tyre)) {
    jn_mech_free(m);
    return NULL;
  }
  return m;
}

/* The full car of Table 1 with the assumed 7th-degree springs and linear dampers 700 / 900. */
static inline jn_mech *tm_full_car(jn_ctx *ctx) {
  const double l1 = 1.459, l2 = 1.486, d1 = 0.868, d2 = 0.837;
  const double H[4][3] = {{1, -l1, d1}, {1, -l1, -d1}, {1, l2, d2}, {1, l2, -d2}};
  const char *names[7] = {"z", "alpha", "beta", "x1", "x2", "x3", "x4"};
  const double mass[7] = {2369, 4108, 938, 77, 77, 108.5, 108.5};
  jn_law axle[2], tyre;
  memset(axle, 0, sizeof axle);
  memset(&tyre, 0, sizeof tyre);
  axle[0].k[1] = 55000, axle[0].k[3] = 1.0e6, axle[0].k[7] = 1.0e10;
  axle[1].k[1] = 60000, axle[1].k[3] = 1.2e6, axle[1].k[7] = 1.2e10;
  axle[0].damper = axle[1].damper = JN_DAMPER_LINEAR;
  axle[0].c1[0] = axle[0].c1[1] = 700;
  axle[1].c1[0] = axle[1].c1[1] = 900;
  tyre.k[1] = 258000;
  jn_mech *m = NULL;
  int st = jn_mech_create(ctx, 7, &m);
  for (int i = 0; i < 7 && !st; i++)
    st = jn_mech_set_coord(m, i, names[i], mass[i]);
  for (int c = 0; c < 4 && !st; c++) {
    const int coord[4] = {0, 1, 2, 3 + c};
    const double coef[4] = {H[c][0], H[c][1], H[c][2], -1.0};
    const char *en[4] = {"suspension1", "suspension2", "suspension3", "suspension4"};
    st = jn_mech_add_element(m, en[c], 4, coord, coef, &axle[c / 2]);
  }
  for (int c = 0; c < 4 && !st; c++) {
    const int coord[1] = {3 + c};
    const double coef[1] = {1.0};
    const char *en[4] = {"tyre1", "tyre2", "tyre3", "tyre4"};
    st = jn_mech_add_element(m, en[c], 1, coord, coef, &tyre);
  }
  if (st) {
    jn_mech_free(m);
    return NULL;
  }
  return m;
}

/* Two unit masses, each on a ground spring k U + k3 U^3 and a ground damper c V, joined by a
 * spring kc U + kc3 U^3: symmetric, so x2 = x1 (in phase) and x2 = -x1 (anti-phase) are exact
 * invariant manifolds of the damped nonlinear flow. */
static inline jn_mech *tm_sym_chain(jn_ctx *ctx, double k, double k3, double kc, double kc3,
                                    double c) {
  jn_law g = {0}, cp = {0};
  g.k[1] = k, g.k[3] = k3;
  g.damper = c > 0 ? JN_DAMPER_LINEAR : JN_DAMPER_NONE;
  g.c1[0] = g.c1[1] = c;
  cp.k[1] = kc, cp.k[3] = kc3;
  const int c0[1] = {0}, c1[1] = {1}, c01[2] = {0, 1};
  const double one[1] = {1}, pm[2] = {1, -1};
  jn_mech *m = NULL;
  if (jn_mech_create(ctx, 2, &m) || jn_mech_set_coord(m, 0, "x1", 1.0) ||
      jn_mech_set_coord(m, 1, "x2", 1.0) || jn_mech_add_element(m, "g1", 1, c0, one, &g) ||
      jn_mech_add_element(m, "g2", 1, c1, one, &g) ||
      jn_mech_add_element(m, "coupling", 2, c01, pm, &cp)) {
    jn_mech_free(m);
    return NULL;
  }
  return m;
}

/* The state matrix of the linear quarter car of Table 2 (no k3) with damper c, typed in from
 * the table: y' = A y, y = (x1, x2, x1', x2'), A column-major 4 x 4. */
static inline void tm_quarter_state_matrix(double c, double A[16]) {
  const double M1 = 592.25, M2 = 108.5, k = 55000, ct = 258000;
  memset(A, 0, 16 * sizeof *A);
  A[2 * 4 + 0] = 1, A[3 * 4 + 1] = 1;
  A[0 * 4 + 2] = -k / M1, A[1 * 4 + 2] = k / M1, A[2 * 4 + 2] = -c / M1, A[3 * 4 + 2] = c / M1;
  A[0 * 4 + 3] = k / M2, A[1 * 4 + 3] = -(k + ct) / M2, A[2 * 4 + 3] = c / M2,
            A[3 * 4 + 3] = -c / M2;
}

/* Which of n eigenvalues wr + i wi (LAPACK's, each pair's member with wi > 0 first) is
 * lr + i li (li > 0), to 1e-9 relative: its index (its eigenvector's real part in that
 * column of VR, the imaginary part in the next), or -1. */
static inline int tm_eig_column(const double *wr, const double *wi, int n, double lr, double li) {
  int col = -1;
  for (int i = 0; i < n; i++)
    if (wi[i] > 0 && hypot(wr[i] - lr, wi[i] - li) < 1e-9 * hypot(lr, li)) col = i;
  return col;
}

/* The largest scaled residual (jn_nnm_residual_scaled, jounce/nnm.h) over 64 points of the
 * master circle |(u, v / w)| = A, residual(uv, r, user_data) giving the residual r (2 n
 * entries, n <= 32) at the master pair uv = (u, v). */
static inline double tm_residual_on_circle(double A, double w, int n,
                                           void (*residual)(const double *uv, double *r,
                                                            void *user_data),
                                           void *user_data) {
  const double pi = 3.14159265358979323846;
  double mx = 0;
  for (int k = 0; k < 64; k++) {
    double th = 2 * pi * k / 64, uv[2] = {A * cos(th), A * w * sin(th)}, r[64];
    residual(uv, r, user_data);
    mx = fmax(mx, jn_nnm_residual_scaled(n, w, r));
  }
  return mx;
}

/* The exact angular frequency of the conservative Duffing oscillator x'' + w0sq x + g x^3 = 0
 * at amplitude A: sqrt(w0sq + g A^2) AGM(1, sqrt(1 - m)), m = g A^2 / (2 (w0sq + g A^2)) (the
 * period 4 K(m) / sqrt(w0sq + g A^2), the complete elliptic integral K = pi / (2 AGM)). */
static inline double tm_duffing_omega(double w0sq, double g, double A) {
  double s = w0sq + g * A * A, m = g * A * A / (2 * s), a = 1.0, b = sqrt(1 - m);
  for (int i = 0; i < 60 && fabs(a - b) > 1e-16 * a; i++) {
    double t = 0.5 * (a + b);
    b = sqrt(a * b);
    a = t;
  }
  return sqrt(s) * a;
}

/* The tests' fixture: each test gets a fresh context in *state and need not free it, also when
 * an assertion ends it early (register it with TM_TEST). */
static inline int tm_ctx_setup(void **state) {
  *state = jn_ctx_create(NULL);
  return *state ? 0 : -1;
}
static inline int tm_ctx_teardown(void **state) {
  jn_ctx_free(*state);
  return 0;
}
#define TM_TEST(f) cmocka_unit_test_setup_teardown(f, tm_ctx_setup, tm_ctx_teardown)

#endif
