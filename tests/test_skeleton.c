/* Skeleton curves against the exact backbone of a Duffing oscillator: in the in-phase mode of
 * the symmetric two-mass chain the coupling spring never deflects, so each mass obeys
 * x'' + k x + g x^3 = 0, whose frequency at amplitude A is exactly
 * w = sqrt(k + g A^2) AGM(1, sqrt(1 - m)), m = g A^2 / (2 (k + g A^2)) (the complete elliptic
 * integral by the arithmetic-geometric mean), and whose first-harmonic balance is exactly
 * w^2 = k + 3/4 g A^2. Shooting must match the first, harmonic linearisation the second, and
 * the NNM's reduced dynamics the first at small amplitude; on the full car the three agree at
 * small amplitude and the shooting orbits are neutrally stable. Across a soft stop (a linear
 * oscillator that meets a linear stop spring beyond a gap, on one side or both) the shooting
 * gives the piecewise-linear oscillator's period in closed form, while harmonic linearisation
 * and the NNM stop at the gap and say so. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "jounce/skeleton.h"
#include "nnm_models.h"
#include "testutil.h"

#define PI 3.14159265358979323846

static double duffing_hz(double k, double g, double A) {
  return tm_duffing_omega(k, g, A) / (2 * PI);
}

static jn_skeleton *curve(jn_ctx *ctx, const jn_mech *m, jn_skel_method meth, int nnm, double amp,
                          int points) {
  jn_skel_opts o;
  jn_skel_opts_default(&o);
  o.nnm = nnm;
  o.master = 0;
  o.amp_max = amp;
  o.n_points = points;
  jn_skeleton *s = NULL;
  int st = jn_skeleton_create(ctx, m, meth, &o, &s);
  if (st) print_error("%s\n", jn_ctx_errmsg(ctx));
  assert_int_equal(st, JN_OK);
  return s;
}

static void test_duffing(void **state) {
  jn_ctx *ctx = *state;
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
}

static void test_full_car(void **state) {
  jn_ctx *ctx = *state;
  jn_mech *m = tm_full_car(ctx);
  jn_skel_opts o;
  jn_skel_opts_default(&o);
  o.n_points = 20;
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
}

/* The orbits are integrated by the simulator with whichever integrator is asked for: each of
 * the explicit and implicit families gives the exact Duffing backbone to within its tolerance
 * (the implicit ones through the Jacobian of the augmented system, whose Newton iteration
 * leaves out the sensitivities' dependence on the state), and so does the NNM method's
 * reduced dynamics (through the master Jacobian). The clock it reports is the wall time of the
 * whole computation: never negative, never more than the caller saw elapse around it. */
static void test_integrators(void **state) {
  jn_ctx *ctx = *state;
  const double k = 1.0, g = 0.5;
  jn_mech *m = tm_sym_chain(ctx, k, g, 0.3, 0.2, 0.3);
  static const jn_integrator integ[] = {
      JN_INT_DOP853,        JN_INT_ARKODE_ERK,      JN_INT_ARKODE_ERK8, JN_INT_CVODE_ADAMS,
      JN_INT_CVODE_BDF_KLU, JN_INT_CVODE_BDF_DENSE, JN_INT_ARKODE_DIRK};
  for (size_t q = 0; q < sizeof integ / sizeof *integ; q++) {
    int implicit = integ[q] == JN_INT_CVODE_BDF_KLU || integ[q] == JN_INT_CVODE_BDF_DENSE ||
                   integ[q] == JN_INT_ARKODE_DIRK;
    jn_skel_opts o;
    jn_skel_opts_default(&o);
    o.master = 0;
    o.amp_max = 0.3; /* within the reach of the order-9 NNM series */
    o.n_points = 3;
    o.integrator = integ[q];
    o.rtol = implicit ? 1e-9 : 1e-10; /* BDF and SDIRK at 1e-11 take many small steps */
    o.atol = 1e-12;
    for (int meth = JN_SKEL_SHOOTING; meth <= JN_SKEL_NNM; meth++) {
      jn_skeleton *s = NULL;
      struct timespec a, b;
      clock_gettime(CLOCK_MONOTONIC, &a);
      int st = jn_skeleton_create(ctx, m, (jn_skel_method)meth, &o, &s);
      clock_gettime(CLOCK_MONOTONIC, &b);
      if (st) print_error("%s: %s\n", jn_integrator_name(integ[q]), jn_ctx_errmsg(ctx));
      assert_int_equal(st, JN_OK);
      assert_string_equal(jn_skeleton_stop(s), "");
      for (int i = 0; i < jn_skeleton_n_points(s); i++) {
        double A = jn_skeleton_amp(s, i), want = duffing_hz(k, g, A);
        /* the period's error follows the tolerance; 100 rtol allows for its growth over an
         * orbit and Newton's stopping rule */
        assert_close(jn_skeleton_freq_hz(s, i), want, 100 * o.rtol * want);
      }
      double outer = (double)(b.tv_sec - a.tv_sec) + 1e-9 * (double)(b.tv_nsec - a.tv_nsec);
      assert_true(jn_skeleton_seconds(s) > 0 && jn_skeleton_seconds(s) <= outer);
      jn_skeleton_free(s);
    }
  }
  /* tolerances the simulator does not accept are refused, naming them */
  jn_skel_opts o;
  jn_skel_opts_default(&o);
  o.master = 0;
  o.amp_max = 0.5;
  o.rtol = 1.0;
  jn_skeleton *s = NULL;
  assert_int_equal(jn_skeleton_create(ctx, m, JN_SKEL_SHOOTING, &o, &s), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "rtol"));
  assert_null(s);
  jn_mech_free(m);
}

/* The period of m x'' = -k x - ks (|x| - g) sign(x) [|x| > g] (stops on both sides, or beyond
 * +g only) from rest at x = A: past the gap the motion is harmonic at w1 = sqrt((k + ks) / m)
 * about x_e = ks g / (k + ks), reaching the gap after t1 = acos((g - x_e) / (A - x_e)) / w1
 * with speed v1 = (A - x_e) w1 sin(w1 t1); inside it harmonic at w0 = sqrt(k / m) with
 * amplitude B = sqrt(g^2 + (v1 / w0)^2), reaching 0 after t2 = asin(g / B) / w0. A quarter
 * period is t1 + t2 on a stop's side; a side without a stop takes a half period pi / w0. */
static double stop_period(double m, double k, double ks, double g, double A, int both) {
  double w0 = sqrt(k / m), w1 = sqrt((k + ks) / m);
  if (A <= g) return 2 * PI / w0;
  double xe = ks * g / (k + ks), t1 = acos((g - xe) / (A - xe)) / w1;
  double v1 = (A - xe) * w1 * sin(w1 * t1), B = sqrt(g * g + v1 * v1 / (w0 * w0));
  double quarter = t1 + asin(g / B) / w0;
  return both ? 4 * quarter : 2 * quarter + PI / w0;
}

/* Two oscillators a and b of mass `mass`, each on the ground element `l`, joined by a spring
 * 30 U: in their in-phase mode the joint never deflects, so each is the one-mass oscillator
 * (and the NNM method has a slave to solve for). */
static jn_mech *twin_oscillators(jn_ctx *ctx, double mass, const jn_law *l) {
  jn_mech *m = NULL;
  jn_law joint = {0};
  joint.k[1] = 30.0;
  const int ca[1] = {0}, cb[1] = {1}, cab[2] = {0, 1};
  const double v[1] = {1}, vab[2] = {1, -1};
  assert_int_equal(jn_mech_create(ctx, 2, &m), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 0, "a", mass), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 1, "b", mass), JN_OK);
  assert_int_equal(jn_mech_add_element(m, "s", 1, ca, v, l), JN_OK);
  assert_int_equal(jn_mech_add_element(m, "t", 1, cb, v, l), JN_OK);
  assert_int_equal(jn_mech_add_element(m, "joint", 2, cab, vab, &joint), JN_OK);
  return m;
}

static void test_soft_stop(void **state) {
  jn_ctx *ctx = *state;
  const double mass = 2.0, k = 50.0, ks = 150.0, g = 0.01;
  for (int both = 0; both < 2; both++) {
    /* two such oscillators (twin_oscillators), each the oscillator above */
    jn_law l = {0};
    l.k[1] = k;
    l.stop_k[1] = ks;
    l.gap[1] = g;
    if (both) l.gap[0] = g;
    jn_mech *m = twin_oscillators(ctx, mass, &l);
    jn_skeleton *sh = curve(ctx, m, JN_SKEL_SHOOTING, 1, 4 * g, 40);
    assert_string_equal(jn_skeleton_stop(sh), "");
    assert_close(jn_skeleton_amp(sh, jn_skeleton_n_points(sh) - 1), 4 * g, 1e-12);
    int past = 0;
    for (int i = 0; i < jn_skeleton_n_points(sh); i++) {
      double A = jn_skeleton_amp(sh, i), f = 1.0 / stop_period(mass, k, ks, g, A, both);
      assert_close(jn_skeleton_freq_hz(sh, i), f, 1e-9 * f);
      assert_close(jn_skeleton_amps(sh, i)[1], jn_skeleton_amps(sh, i)[0], 1e-9); /* b = a */
      past += A > g;
    }
    assert_true(past > 20);
    /* the one-branch methods: exact up to the gap, then a stop naming the element */
    for (int meth = JN_SKEL_HARMONIC; meth <= JN_SKEL_NNM; meth += 2) {
      jn_skeleton *s = curve(ctx, m, (jn_skel_method)meth, 1, 4 * g, 40);
      int last = jn_skeleton_n_points(s) - 1;
      assert_true(last >= 0 && jn_skeleton_amp(s, last) <= g);
      assert_true(jn_skeleton_amp(s, last) > g - 4 * g / 40);
      assert_close(jn_skeleton_freq_hz(s, last), sqrt(k / mass) / (2 * PI), 1e-9);
      assert_non_null(strstr(jn_skeleton_stop(s), "element s reaches its"));
      jn_skeleton_free(s);
    }
    jn_skeleton_free(sh);
    jn_mech_free(m);
  }
}

/* A `stiffening` damper adds its cubic stiffness through the damper law, which the
 * conservative twin removes: the twin must keep it. One mass m on a spring k1 U + ka U^3 with
 * a stiffening damper (k3 on top, sides c1 30 / 80) is, undamped, the Duffing oscillator
 * x'' + (k1 / m) x + ((ka + k3) / m) x^3 = 0: shooting gives its exact frequency (AGM), the
 * harmonic method its first harmonic balance w^2 = k1 / m + 3/4 (ka + k3) A^2 / m, and the NNM
 * method, a series in the amplitude, the exact one at small amplitude. Without the stiffening
 * the frequency at the last point would be 40 % lower (0.796 Hz against 1.320 Hz). */
static void test_stiffening_law(void **state) {
  jn_ctx *ctx = *state;
  const double mass = 2.0, k1 = 50.0, ka = 1.0e5, k3 = 2.0e5, A = 0.02;
  jn_law l = {0};
  l.k[1] = k1;
  l.k[3] = ka;
  assert_int_equal(jn_damper_law_from_name("stiffening", &l.damper), JN_OK);
  l.c1[0] = 30.0;
  l.c1[1] = 80.0;
  l.p[0] = k3;
  const int c0[1] = {0};
  const double one[1] = {1.0};
  jn_mech *m = NULL;
  assert_int_equal(jn_mech_create(ctx, 1, &m), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 0, "x", mass), JN_OK);
  assert_int_equal(jn_mech_add_element(m, "strut", 1, c0, one, &l), JN_OK);
  const double w2 = k1 / mass, g = (ka + k3) / mass;
  jn_skeleton *sh = curve(ctx, m, JN_SKEL_SHOOTING, 1, A, 30);
  jn_skeleton *hb = curve(ctx, m, JN_SKEL_HARMONIC, 1, A, 30);
  assert_string_equal(jn_skeleton_stop(sh), "");
  int last = jn_skeleton_n_points(sh) - 1;
  assert_close(jn_skeleton_amp(sh, last), A, 1e-12);
  for (int i = 0; i <= last; i++) {
    double a = jn_skeleton_amp(sh, i), f = duffing_hz(w2, g, a);
    assert_close(jn_skeleton_freq_hz(sh, i), f, 1e-8 * f);
  }
  for (int i = 0; i < jn_skeleton_n_points(hb); i++) {
    double a = jn_skeleton_amp(hb, i), f = sqrt(w2 + 0.75 * g * a * a) / (2 * PI);
    assert_close(jn_skeleton_freq_hz(hb, i), f, 1e-9 * f);
  }
  /* The NNM method needs a slave: two such oscillators (twin_oscillators), each the
   * oscillator above; its series at g A^2 / w2 up to 0.045 as in test_duffing. */
  jn_mech *m2 = twin_oscillators(ctx, mass, &l);
  const double a_nnm = sqrt(0.045 * w2 / g);
  jn_skeleton *nn = curve(ctx, m2, JN_SKEL_NNM, 1, a_nnm, 20);
  assert_close(jn_skeleton_amp(nn, jn_skeleton_n_points(nn) - 1), a_nnm, 1e-12);
  for (int i = 0; i < jn_skeleton_n_points(nn); i++) {
    double a = jn_skeleton_amp(nn, i), f = duffing_hz(w2, g, a);
    assert_close(jn_skeleton_freq_hz(nn, i), f, 1e-9 * f);
  }
  jn_skeleton_free(sh);
  jn_skeleton_free(hb);
  jn_skeleton_free(nn);
  jn_mech_free(m2);
  jn_mech_free(m);
}

JN_TEST_MAIN(TM_TEST(test_duffing), TM_TEST(test_full_car), TM_TEST(test_integrators),
             TM_TEST(test_soft_stop), TM_TEST(test_stiffening_law))
