/* Linear modes against closed forms: the quarter car's two undamped frequencies from the
 * quadratic in w^2 of its 2x2 eigenproblem and its shapes from the first row; the damped
 * eigenvalues of each branch as roots of det(lambda^2 M + lambda C + K), written out by hand,
 * with the shape ratio from the first row; the full car's shapes M-orthogonal, solving the
 * eigenproblem, and its left/right wheel-hop pairs flagged near-degenerate. */
#include <complex.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "jounce/modes.h"
#include "nnm_models.h"
#include "testutil.h"

#define PI 3.14159265358979323846
static const double QM = 592.25, Qm = 108.5, Qk = 55000, Qct = 258000;

static void test_quarter_undamped(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *m = tm_quarter_car(ctx, 0, JN_DAMPER_LINEAR, 2000, 2000, 0, 0);
  jn_modes *md = NULL;
  assert_int_equal(jn_modes_undamped(ctx, m, &md), JN_OK);
  assert_int_equal(jn_modes_count(md), 2);
  /* M m w^4 - (M (k + ct) + m k) w^2 + k ct = 0 */
  double a = QM * Qm, b = -(QM * (Qk + Qct) + Qm * Qk), c = Qk * Qct;
  double disc = sqrt(b * b - 4 * a * c);
  double w2[2] = {(-b - disc) / (2 * a), (-b + disc) / (2 * a)};
  for (int j = 0; j < 2; j++) {
    assert_close(jn_modes_omega(md, j), sqrt(w2[j]), 1e-12 * sqrt(w2[j]));
    assert_close(jn_modes_frequency_hz(md, j), sqrt(w2[j]) / (2 * PI), 1e-12 * sqrt(w2[j]));
    assert_close(jn_modes_damping_ratio(md, j), 0.0, 0.0);
    const double *phi = jn_modes_shape_re(md, j);
    assert_close(hypot(phi[0], phi[1]), 1.0, 1e-14);
    /* (k - M w^2) phi1 - k phi2 = 0 */
    double ratio = (Qk - QM * w2[j]) / Qk;
    int big = fabs(ratio) > 1 ? 1 : 0;
    assert_true(phi[big] > 0);
    assert_int_equal(jn_modes_dominant(md, j), big);
    assert_close(phi[1], ratio * phi[0], 1e-12);
  }
  /* 1.39 Hz body, 8.57 Hz wheel hop: no pair flagged */
  assert_int_equal(jn_modes_n_pairs(md), 0);
  jn_modes_free(md);
  jn_mech_free(m);
}

static double complex qc_det(double complex l, double c) {
  return (QM * l * l + c * l + Qk) * (Qm * l * l + c * l + Qk + Qct) - (c * l + Qk) * (c * l + Qk);
}

static void test_quarter_damped(void **state) {
  jn_ctx *ctx = *state;
  const double cb[2] = {1000, 3000};
  jn_mech *m = tm_quarter_car(ctx, 0, JN_DAMPER_PIECEWISE_LINEAR, cb[0], cb[1], 0, 0);
  double zeta1[2];
  for (int branch = 0; branch < 2; branch++) {
    jn_modes *md = NULL;
    assert_int_equal(jn_modes_damped(ctx, m, branch, &md), JN_OK);
    assert_int_equal(jn_modes_count(md), 2);
    assert_true(jn_modes_is_damped(md));
    double c = cb[branch];
    for (int j = 0; j < 2; j++) {
      double re, im;
      jn_modes_eigenvalue(md, j, &re, &im);
      double complex l = re + I * im;
      assert_true(jn_modes_oscillatory(md, j));
      assert_true(im > 0 && re < 0);
      double scale = QM * Qm * pow(cabs(l), 4);
      assert_true(cabs(qc_det(l, c)) < 1e-11 * scale);
      assert_close(jn_modes_omega(md, j), cabs(l), 1e-12 * cabs(l));
      assert_close(jn_modes_damping_ratio(md, j), -re / cabs(l), 1e-15);
      /* first row: (M l^2 + c l + k) phi1 = (c l + k) phi2 */
      const double *pr = jn_modes_shape_re(md, j), *pi = jn_modes_shape_im(md, j);
      double complex p1 = pr[0] + I * pi[0], p2 = pr[1] + I * pi[1];
      assert_true(cabs((QM * l * l + c * l + Qk) * p1 - (c * l + Qk) * p2) <
                  1e-10 * (QM * cabs(l) * cabs(l) + Qk));
      assert_close(cabs(p1) * cabs(p1) + cabs(p2) * cabs(p2), 1.0, 1e-13);
      if (j == 1) assert_true(jn_modes_omega(md, 1) > jn_modes_omega(md, 0));
    }
    zeta1[branch] = jn_modes_damping_ratio(md, 0);
    jn_modes_free(md);
  }
  assert_true(zeta1[1] > 2 * zeta1[0]); /* rebound damps three times as hard */
  jn_modes *md = NULL;
  assert_int_equal(jn_modes_damped(ctx, m, 2, &md), JN_ERR_INPUT);
  assert_null(md);
  jn_mech_free(m);
}

/* Without dampers the damped solver must give back the undamped modes. */
static void test_undamped_limit(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *m = tm_quarter_car(ctx, 0, JN_DAMPER_NONE, 0, 0, 0, 0);
  jn_modes *u = NULL, *d = NULL;
  assert_int_equal(jn_modes_undamped(ctx, m, &u), JN_OK);
  assert_int_equal(jn_modes_damped(ctx, m, 0, &d), JN_OK);
  for (int j = 0; j < 2; j++) {
    assert_close(jn_modes_omega(d, j), jn_modes_omega(u, j), 1e-10 * jn_modes_omega(u, j));
    assert_close(jn_modes_damping_ratio(d, j), 0.0, 1e-12);
    for (int i = 0; i < 2; i++) {
      assert_close(jn_modes_shape_re(d, j)[i], jn_modes_shape_re(u, j)[i], 1e-10);
      assert_close(jn_modes_shape_im(d, j)[i], 0.0, 1e-10);
    }
  }
  jn_modes_free(u);
  jn_modes_free(d);
  jn_mech_free(m);
}

static void test_full_car(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *m = tm_full_car(ctx);
  assert_non_null(m);
  jn_modes *md = NULL;
  assert_int_equal(jn_modes_undamped(ctx, m, &md), JN_OK);
  assert_int_equal(jn_modes_count(md), 7);
  double K[49];
  jn_mech_linear_matrices(m, 0, K, NULL);
  for (int j = 0; j < 7; j++) {
    const double *p = jn_modes_shape_re(md, j);
    double w2 = jn_modes_omega(md, j) * jn_modes_omega(md, j), norm = 0;
    for (int i = 0; i < 7; i++) {
      double Kp = 0;
      for (int k = 0; k < 7; k++)
        Kp += K[k * 7 + i] * p[k];
      assert_close(Kp, w2 * jn_mech_mass(m, i) * p[i], 1e-9 * w2 * 2369);
      norm += p[i] * p[i];
    }
    assert_close(norm, 1.0, 1e-13);
    if (j > 0) assert_true(jn_modes_omega(md, j) >= jn_modes_omega(md, j - 1));
    for (int k = 0; k < j; k++) { /* M-orthogonal */
      const double *q = jn_modes_shape_re(md, k);
      double s = 0, sa = 0;
      for (int i = 0; i < 7; i++) {
        s += p[i] * jn_mech_mass(m, i) * q[i];
        sa += fabs(p[i] * jn_mech_mass(m, i) * q[i]);
      }
      assert_true(fabs(s) < 1e-9 * (sa + 1));
    }
  }
  /* three body modes near 1-2 Hz, then rear and front wheel hop in left/right pairs */
  assert_true(jn_modes_frequency_hz(md, 2) < 3 && jn_modes_frequency_hz(md, 3) > 5);
  int rear = 0, front = 0;
  for (int i = 0; i < jn_modes_n_pairs(md); i++) {
    const jn_mode_pair *pr = jn_modes_pair(md, i);
    if (pr->ratio == 1 && pr->a == 3 && pr->b == 4) rear = 1;
    if (pr->ratio == 1 && pr->a == 5 && pr->b == 6) front = 1;
    assert_true(pr->detuning < JN_MODES_DEGENERATE_TOL);
  }
  assert_true(rear && front);
  jn_modes_free(md);
  /* damped: seven oscillatory modes, numbered by |lambda| */
  assert_int_equal(jn_modes_damped(ctx, m, 0, &md), JN_OK);
  assert_int_equal(jn_modes_count(md), 7);
  for (int j = 1; j < 7; j++)
    assert_true(jn_modes_omega(md, j) >= jn_modes_omega(md, j - 1));
  jn_modes_free(md);
  jn_mech_free(m);
}

JN_TEST_MAIN(TM_TEST(test_quarter_undamped), TM_TEST(test_quarter_damped),
             TM_TEST(test_undamped_limit), TM_TEST(test_full_car))
