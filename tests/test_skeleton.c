/* Skeleton curves against the exact backbone of a Duffing oscillator: in the in-phase mode of
 * the symmetric two-mass chain the coupling spring never deflects, so each mass obeys
 * x'' + k x + g x^3 = 0, whose frequency at amplitude A is exactly
 * w = sqrt(k + g A^2) AGM(1, sqrt(1 - m)), m = g A^2 / (2 (k + g A^2)) (the complete elliptic
 * integral by the arithmetic-geometric mean), and whose first-harmonic balance is exactly
 * w^2 = k + 3/4 g A^2. Shooting must match the first, harmonic linearisation the second, and
 * the NNM's reduced dynamics the first at small amplitude; on the full car the three agree at
 * small amplitude and the shooting orbits are neutrally stable. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "jounce/skeleton.h"
#include "nnm_models.h"
#include "testutil.h"

#define PI 3.14159265358979323846

static double agm(double a, double b) {
  for (int i = 0; i < 60 && fabs(a - b) > 1e-16 * a; i++) {
    double t = 0.5 * (a + b);
    b = sqrt(a * b);
    a = t;
  }
  return a;
}

static double duffing_hz(double k, double g, double A) {
  double m = g * A * A / (2 * (k + g * A * A));
  return sqrt(k + g * A * A) * agm(1.0, sqrt(1 - m)) / (2 * PI);
}

static jn_skeleton *curve(jn_ctx *ctx, const jn_mech *m, jn_skel_method meth, int nnm, double amp,
                          int points) {
  jn_skel_opts o = {nnm, 0, amp, points, 9};
  jn_skeleton *s = NULL;
  int st = jn_skeleton_create(ctx, m, meth, &o, &s);
  if (st) print_error("%s\n", jn_ctx_errmsg(ctx));
  assert_int_equal(st, JN_OK);
  return s;
}

static void test_duffing(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  const double k = 1.0, g = 0.5;
  jn_mech *m = tm_sym_chain(ctx, k, g, 0.3, 0.2, 0.3); /* damping is removed by the skeleton */
  jn_skeleton *sh = curve(ctx, m, JN_SKEL_SHOOTING, 1, 1.0, 40);
  jn_skeleton *hb = curve(ctx, m, JN_SKEL_HARMONIC, 1, 1.0, 40);
  jn_skeleton *nn = curve(ctx, m, JN_SKEL_NNM, 1, 0.3, 30);
  assert_string_equal(jn_skeleton_stop(sh), "");
  assert_close(jn_skeleton_amp(sh, jn_skeleton_n_points(sh) - 1), 1.0, 1e-9);
  for (int i = 0; i < jn_skeleton_n_points(sh); i++) {
    double A = jn_skeleton_amp(sh, i);
    assert_close(jn_skeleton_freq_hz(sh, i), duffing_hz(k, g, A), 1e-8);
    assert_close(jn_skeleton_amps(sh, i)[1], A, 1e-8); /* x2 = x1 */
    /* a conservative orbit's multipliers include the pair at 1: none inside the circle */
    assert_true(jn_skeleton_floquet_max(sh, i) >= 1 - 1e-6);
  }
  for (int i = 0; i < jn_skeleton_n_points(hb); i++) {
    double A = jn_skeleton_amp(hb, i);
    assert_close(jn_skeleton_freq_hz(hb, i), sqrt(k + 0.75 * g * A * A) / (2 * PI), 1e-9);
  }
  /* the NNM is exact (x2 = x1), its reduced dynamics the Duffing oscillator itself */
  for (int i = 0; i < jn_skeleton_n_points(nn); i++) {
    double A = jn_skeleton_amp(nn, i);
    assert_close(jn_skeleton_freq_hz(nn, i), duffing_hz(k, g, A), 1e-9);
  }
  jn_skeleton_free(sh);
  jn_skeleton_free(hb);
  jn_skeleton_free(nn);
  jn_mech_free(m);
  jn_ctx_free(ctx);
}

static void test_full_car(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *m = tm_full_car(ctx);
  jn_skel_opts o = {1, -1, 0.05, 20, 9};
  jn_skeleton *s[3];
  for (int k = 0; k < 3; k++)
    assert_int_equal(jn_skeleton_create(ctx, m, (jn_skel_method)k, &o, &s[k]), JN_OK);
  /* amplitude 0.05: shooting is the reference; harmonic balance within 0.1 %, the order-9 NNM
   * within 0.05 % */
  int last = jn_skeleton_n_points(s[1]) - 1;
  assert_close(jn_skeleton_amp(s[1], last), 0.05, 1e-9);
  double f = jn_skeleton_freq_hz(s[1], last);
  assert_close(jn_skeleton_freq_hz(s[0], jn_skeleton_n_points(s[0]) - 1), f, 1e-3 * f);
  assert_close(jn_skeleton_freq_hz(s[2], jn_skeleton_n_points(s[2]) - 1), f, 5e-4 * f);
  assert_true(f > jn_skeleton_freq_hz(s[1], 0)); /* stiffening springs */
  for (int i = 0; i <= last; i++)
    assert_true(jn_skeleton_stable(s[1], i) == 1);
  for (int k = 0; k < 3; k++)
    jn_skeleton_free(s[k]);
  jn_mech_free(m);
  jn_ctx_free(ctx);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_duffing),
                                     cmocka_unit_test(test_full_car)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
