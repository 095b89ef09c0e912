/* The element kernel with a law added to the library as one file and one table line: the
 * "stiffening" law (models/law_stiffening.c, a piecewise-linear damper whose element stiffens
 * by p0 U^3), taken through every analysis. Each check stands on something outside jounce's
 * own output: the flow's Jacobian against central differences of the flow; a simulation
 * against the energy balance E(t) + dissipated(t) = E(0); the damped modes of each branch
 * against the characteristic polynomial det(lambda^2 M + lambda C + K) = 0 written out here;
 * the NNM against its invariance residual, which must fall as amplitude^(order + 1); and the
 * settle analysis against the same model written with the built-in laws it decodes to (a
 * piecewise-linear damper and a k3 spring), which must give the very same segments. */
#include <complex.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "energy_check.h"
#include "jacobian_fd.h"
#include "jounce/jounce.h"
#include "sim_run.h"
#include "testutil.h"

enum { BODY, WHEEL };
static const double MB = 300.0, MW = 40.0, KS = 20000.0, KT = 180000.0, P0 = 4e6;
static const double CC = 800.0, CR = 2400.0;

/* A quarter car whose suspension is one "stiffening" element, or (builtin = 1) the same
 * element as a piecewise-linear damper with the cubic in its spring. */
static jn_mech *quarter(jn_ctx *ctx, int builtin) {
  jn_mech *m = NULL;
  jn_law susp = {0}, tyre = {0};
  susp.k[1] = KS;
  susp.c1[0] = CC;
  susp.c1[1] = CR;
  if (builtin) {
    susp.damper = JN_DAMPER_PIECEWISE_LINEAR;
    susp.k[3] = P0;
  } else {
    assert_int_equal(jn_damper_law_from_name("stiffening", &susp.damper), JN_OK);
    susp.p[0] = P0;
  }
  tyre.k[1] = KT;
  int cs[2] = {BODY, WHEEL}, ct[1] = {WHEEL};
  double bs[2] = {1.0, -1.0}, bt[1] = {1.0};
  assert_int_equal(jn_mech_create(ctx, 2, &m), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, BODY, "x1", MB), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, WHEEL, "x2", MW), JN_OK);
  assert_int_equal(jn_mech_add_element(m, "susp", 2, cs, bs, &susp), JN_OK);
  assert_int_equal(jn_mech_add_element(m, "tyre", 1, ct, bt, &tyre), JN_OK);
  return m;
}

/* The quarter car on the toy law as the model of the test's fixture (freed with it), and the
 * fixture's context in *ctx. */
static jn_mech *toy(void **state, jn_ctx **ctx) {
  jn_test_fix *fx = *state;
  *ctx = fx->ctx;
  return fx->m = quarter(fx->ctx, 0);
}

static void test_registered(void **state) {
  (void)state;
  jn_damper_law id;
  assert_int_equal(jn_damper_law_from_name("stiffening", &id), JN_OK);
  assert_string_equal(jn_damper_law_name(id), "stiffening");
  jn_law law = {0};
  law.damper = id;
  law.k[1] = KS;
  law.c1[0] = CC, law.c1[1] = CR, law.p[0] = P0;
  assert_true(jn_law_is_piecewise(&law));
  double U = 0.03, V = -0.4;
  assert_close(jn_law_force(&law, U, V, 0), KS * U + P0 * U * U * U + CC * V, 1e-9);
  assert_close(jn_law_force(&law, U, -V, 1), KS * U + P0 * U * U * U - CR * V, 1e-9);
  assert_close(jn_law_potential(&law, U), KS * U * U / 2 + P0 * pow(U, 4) / 4, 1e-12);
  /* its coefficients are checked by its own rule: no cubic damper term */
  jn_ctx *ctx = jn_ctx_create(NULL);
  law.c3[0] = 1.0;
  assert_int_equal(jn_test_one_mass_status(ctx, &law), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "stiffening"));
  jn_ctx_free(ctx);
}

/* The Jacobian of both branches against central differences of the flow. */
static void test_jacobian(void **state) {
  jn_ctx *ctx;
  jn_mech *m = toy(state, &ctx);
  jn_test_fix *fx = *state;
  fx->run = jn_test_run_mech(ctx, m, 0, NULL, 0);
  const jn_system_desc *d = jn_system_get_desc(fx->run.sys);
  double y[4] = {0.04, -0.01, 0.3, -0.5};
  for (int branch = 0; branch < 2; branch++)
    jn_test_jacobian_fd(d, y, branch, 1e-6, 1e-6);
}

/* E(t) + dissipated(t) = E(0) along a run across switches. */
static void test_energy_balance(void **state) {
  jn_ctx *ctx;
  jn_mech *m = toy(state, &ctx);
  double y0[5] = {0.08, 0.0, 0.0, 0.0, 0.0};
  jn_energy_result r = jn_test_energy_run(
      ctx, m, y0,
      (jn_energy_opts){
          .dissipation = 1, .t_end = 2.0, .dt_out = 0.01, .rtol = 1e-11, .atol = 1e-13});
  assert_true(r.events >= 4);
  double E0 = r.E0, worst = r.worst;
  /* the cubic stiffening carries a sizeable share of the energy at this amplitude */
  assert_true(P0 * pow(0.08, 4) / 4 > 0.1 * E0);
  print_message("stiffening: energy balance off by %.2e J of %.3g J\n", worst, E0);
  assert_true(worst < 1e-7 * E0);
}

/* det(lambda^2 M + lambda C + K) = 0 for every damped eigenvalue, in each branch. */
static void test_modes(void **state) {
  jn_ctx *ctx;
  jn_mech *m = toy(state, &ctx);
  for (int branch = 0; branch < 2; branch++) {
    jn_modes *md = NULL;
    assert_int_equal(jn_modes_damped(ctx, m, branch, &md), JN_OK);
    assert_int_equal(jn_modes_count(md), 2);
    double c = branch ? CR : CC;
    for (int j = 0; j < 2; j++) {
      double re, im;
      jn_modes_eigenvalue(md, j, &re, &im);
      double complex l = re + I * im;
      double complex a = l * l * MB + l * c + KS, b = -l * c - KS;
      double complex e = l * l * MW + l * c + KS + KT;
      double complex det = a * e - b * b;
      double scale = cabs(l * l * MB) * cabs(l * l * MW) + 1.0;
      assert_true(cabs(det) < 1e-10 * scale);
      assert_true(im > 0);
    }
    jn_modes_free(md);
  }
}

/* The invariance residual of NNM 1 to odd order K falls like A^(K+2): the forces are odd in
 * the state (a cubic), so the series has no even terms and its first missing terms are of
 * degree K + 2; halving the amplitude divides the residual by about 2^(K+2). The stiffening
 * term is what makes it non-zero at all. */
static void test_nnm_residual(void **state) {
  jn_ctx *ctx;
  jn_mech *m = toy(state, &ctx);
  for (int branch = 0; branch < 2; branch++) {
    jn_nnm *nn = NULL;
    const int K = 5;
    assert_int_equal(jn_nnm_create(ctx, m, branch, 1, -1, K, &nn), JN_OK);
    double res[2];
    for (int s = 0; s < 2; s++) {
      double A = 0.02 / (1 << s), w = jn_nnm_omega(nn, 0), worst = 0.0;
      for (int k = 0; k < 16; k++) {
        double th = 2 * JN_PI * k / 16, wv[2] = {A * cos(th), A * w * sin(th)}, r[4];
        jn_nnm_residual(nn, wv, r);
        for (int c = 0; c < 4; c++)
          worst = fmax(worst, fabs(r[c]) / (c >= 2 ? w * w : w));
      }
      res[s] = worst;
    }
    double rate = log2(res[0] / res[1]);
    print_message("stiffening branch %d: residual %.3g -> %.3g, order %.2f (want %d)\n", branch,
                  res[0], res[1], rate, K + 2);
    assert_true(res[0] > 0 && rate > K + 1.5 && rate < K + 2.6);
    jn_nnm_param *p = NULL;
    assert_int_equal(jn_nnm_param_create(ctx, m, branch, 1, -1, K, JN_PARAM_NORMAL_FORM, &p),
                     JN_OK);
    jn_nnm_param_free(p);
    jn_nnm_free(nn);
  }
}

/* Settle on the toy law and on the built-in laws it decodes to: the same segments. */
static void test_settle(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_mech *toy = quarter(ctx, 0), *ref = quarter(ctx, 1);
  jn_settle_opts o;
  jn_settle_opts_default(&o);
  o.nnm = 1;
  o.amp = 0.03;
  o.order = 5;
  jn_settle *a = NULL, *b = NULL;
  assert_int_equal(jn_settle_run(ctx, toy, &o, NULL, NULL, NULL, &a), JN_OK);
  assert_int_equal(jn_settle_run(ctx, ref, &o, NULL, NULL, NULL, &b), JN_OK);
  assert_true(jn_settle_n_segments(a) >= 3);
  assert_int_equal(jn_settle_n_segments(a), jn_settle_n_segments(b));
  for (int i = 0; i < jn_settle_n_segments(a); i++) {
    const jn_settle_segment *sa = jn_settle_segment_at(a, i), *sb = jn_settle_segment_at(b, i);
    assert_true(sa->t == sb->t && sa->from == sb->from && sa->to == sb->to);
    assert_true(sa->delta_after == sb->delta_after);
    assert_true((isnan(sa->tau) && isnan(sb->tau)) || sa->tau == sb->tau);
  }
  jn_settle_free(a);
  jn_settle_free(b);
  jn_mech_free(toy);
  jn_mech_free(ref);
}

JN_TEST_MAIN(JN_TEST(test_registered), JN_TEST(test_jacobian), JN_TEST(test_energy_balance),
             JN_TEST(test_modes), JN_TEST(test_nnm_residual), JN_TEST(test_settle))
