/* The constrained-flow layer (models/constraint.c) through the public interface: the output
 * quantities of elements with dry friction and rigid stops (sliding: the spring plus F sign V;
 * stuck or held: whatever balances the spring, so that nothing moves) against closed forms; a
 * payload whose friction mount sticks while the skyhook under the body slides, both forces
 * solved together, against the closed form of that state (the payload and the body at rest
 * with every force on them zero, the wheel on its tyre alone); and the Jacobian of that joint
 * branch against central differences of the flow. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "testutil.h"

/* One mass m on an element "s" to the ground with spring k. */
static jn_mech *one_mass(jn_ctx *ctx, double m, double k) {
  jn_mech *mech = NULL;
  assert_int_equal(jn_mech_create(ctx, 1, &mech), JN_OK);
  assert_int_equal(jn_mech_set_coord(mech, 0, "x", m), JN_OK);
  jn_law law = {0};
  law.k[1] = k;
  int c = 0;
  double coef = 1.0;
  assert_int_equal(jn_mech_add_element(mech, "s", 1, &c, &coef, &law), JN_OK);
  return mech;
}

/* F_s and x_ddot of `mech` at (x, v) in `branch`. */
static void outputs_at(jn_ctx *ctx, const jn_mech *mech, double x, double v, int branch, double *F,
                       double *a) {
  jn_outputs *o = NULL;
  assert_int_equal(jn_outputs_create(ctx, mech, "F_s,x_ddot", NULL, &o), JN_OK);
  double y[2] = {x, v}, vals[2];
  jn_bits bits = (jn_bits)branch;
  jn_outputs_eval(o, 0.0, y, &bits, JN_OUT_GRID, vals);
  *F = vals[0];
  *a = vals[1];
  jn_outputs_free(o);
}

static void test_friction_outputs(void **st) {
  (void)st;
  jn_ctx *ctx = jn_ctx_create(NULL);
  const double m = 2.0, k = 4.0, Fc = 1.0, x = 0.3;
  jn_mech *mech = one_mass(ctx, m, k);
  assert_int_equal(jn_mech_set_element_friction(mech, 0, Fc, 1.5), JN_OK);
  double F, a;
  outputs_at(ctx, mech, x, 0.2, JN_FRICTION_SLIDE_POS, &F,
             &a); /* no guards: the code is bits 0-1 */
  assert_close(F, k * x + Fc, 1e-15);
  assert_close(a, -(k * x + Fc) / m, 1e-15);
  outputs_at(ctx, mech, x, -0.2, JN_FRICTION_SLIDE_NEG, &F, &a);
  assert_close(F, k * x - Fc, 1e-15);
  assert_close(a, -(k * x - Fc) / m, 1e-15);
  outputs_at(ctx, mech, x, 0.0, JN_FRICTION_STUCK, &F, &a); /* the friction holds the spring */
  assert_close(F, 0.0, 1e-15);
  assert_close(a, 0.0, 1e-15);
  jn_mech_free(mech);
  jn_ctx_free(ctx);
}

static void test_stop_outputs(void **st) {
  (void)st;
  jn_ctx *ctx = jn_ctx_create(NULL);
  const double m = 2.0, k = 10.0, gap = 0.05;
  jn_mech *mech = one_mass(ctx, m, k);
  jn_stop stop = {gap, HUGE_VAL, 0.5, 0.0};
  assert_int_equal(jn_mech_set_element_stop(mech, 0, &stop), JN_OK);
  double F, a;
  outputs_at(ctx, mech, -0.02, -0.1, JN_STOP_FREE, &F, &a);
  assert_close(F, -0.02 * k, 1e-15);
  assert_close(a, 0.02 * k / m, 1e-15);
  outputs_at(ctx, mech, -gap, 0.0, JN_STOP_HELD, &F, &a); /* the stop carries the spring */
  assert_close(F, 0.0, 1e-15);
  assert_close(a, 0.0, 1e-15);
  jn_mech_free(mech);
  jn_ctx_free(ctx);
}

/* A stop or dry friction on a unilateral contact stays refused, with its reason. */
static void test_contact_refused(void **st) {
  (void)st;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *mech = NULL;
  assert_int_equal(jn_mech_create(ctx, 1, &mech), JN_OK);
  assert_int_equal(jn_mech_set_coord(mech, 0, "w", 50.0), JN_OK);
  jn_law law = {0};
  law.k[1] = 2.5e5;
  law.contact = 1;
  law.preload = 500.0;
  int c = 0;
  double coef = 1.0;
  assert_int_equal(jn_mech_add_element(mech, "tyre", 1, &c, &coef, &law), JN_OK);
  assert_int_equal(jn_mech_set_element_friction(mech, 0, 10.0, 10.0), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "element tyre: a stop or dry friction on a "
                                             "unilateral contact is not there yet (a contact "
                                             "that lifts off is a constraint of its own)"));
  jn_stop stop = {0.01, HUGE_VAL, 0.0, 0.0};
  assert_int_equal(jn_mech_set_element_stop(mech, 0, &stop), JN_ERR_INPUT);
  assert_int_equal(jn_mech_n_hybrid(mech), 0);
  jn_mech_free(mech);
  jn_ctx_free(ctx);
}

static const double MS = 300.0, MB = 592.25, MW = 108.5, KM = 20000.0, KS = 55000.0, KT = 258000.0;

/* The payload s on a mount (spring, friction) to the body b, on the skyhook suspension to the
 * wheel w (reference: b), on the tyre to the ground; *slide_bit, *code_shift: where the
 * skyhook's sliding bit and the mount's friction code sit in a branch. */
static jn_mech *payload(jn_ctx *ctx, int *slide_bit, int *code_shift) {
  jn_mech *m = NULL;
  assert_int_equal(jn_mech_create(ctx, 3, &m), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 0, "s", MS), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 1, "b", MB), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 2, "w", MW), JN_OK);
  jn_law mount = {0}, susp = {0}, tyre = {0};
  mount.k[1] = KM;
  tyre.k[1] = KT;
  assert_int_equal(jn_damper_law_from_name("skyhook", &susp.damper), JN_OK);
  susp.k[1] = KS;
  susp.p[0] = 300.0, susp.p[1] = 3000.0;
  const int cm[2] = {0, 1}, cs[2] = {1, 2}, cr[1] = {1}, ct[1] = {2};
  const double vm[2] = {1, -1}, vs[2] = {1, -1}, vr[1] = {1}, vt[1] = {1};
  assert_int_equal(jn_mech_add_element(m, "mount", 2, cm, vm, &mount), JN_OK);
  const int nt[2] = {2, 1}, *co[2] = {cs, cr};
  const double *cf[2] = {vs, vr};
  assert_int_equal(jn_mech_add_element_rows(m, "suspension", 2, nt, co, cf, &susp), JN_OK);
  assert_int_equal(jn_mech_add_element(m, "tyre", 1, ct, vt, &tyre), JN_OK);
  assert_int_equal(jn_mech_set_element_friction(m, 0, 100.0, 1000.0), JN_OK);
  int first = -1;
  assert_int_equal(jn_mech_element_guards(m, 1, &first), 3); /* V, W, sliding */
  *slide_bit = first + 2;
  *code_shift = jn_mech_n_guards(m);
  return m;
}

static void test_payload_joint(void **st) {
  (void)st;
  jn_ctx *ctx = jn_ctx_create(NULL);
  int sb, cs;
  jn_mech *m = payload(ctx, &sb, &cs);
  int branch = (1 << sb) | (JN_FRICTION_STUCK << cs);
  /* the mount and the body at rest (their constraints), the wheel moving */
  const double y[6] = {0.013, -0.004, 0.002, 0.0, 0.0, 0.3};
  jn_outputs *o = NULL;
  assert_int_equal(jn_outputs_create(ctx, m, "F_mount,F_suspension,F_tyre,accel", NULL, &o), JN_OK);
  double vals[6];
  jn_bits bits = (jn_bits)branch;
  jn_outputs_eval(o, 0.0, y, &bits, JN_OUT_GRID, vals);
  /* s'' = b'' = 0 needs no net force on either: the friction takes the mount's spring, the
   * sliding damper the suspension's; the wheel feels the tyre alone */
  assert_close(vals[0], 0.0, 1e-9);
  assert_close(vals[1], 0.0, 1e-9);
  assert_close(vals[2], KT * y[2], 1e-9);
  assert_close(vals[3], 0.0, 1e-12);
  assert_close(vals[4], 0.0, 1e-12);
  assert_close(vals[5], -KT * y[2] / MW, 1e-12);
  jn_outputs_free(o);
  /* the automaton's flow in the same branch: the same accelerations */
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_system(ctx, m, 0, &sys), JN_OK);
  const jn_system_desc *d = jn_system_get_desc(sys);
  double f[6];
  assert_int_equal(d->flow(0.0, y, f, branch, d->user_data), 0);
  assert_close(f[3], 0.0, 1e-12);
  assert_close(f[4], 0.0, 1e-12);
  assert_close(f[5], -KT * y[2] / MW, 1e-12);
  /* its Jacobian (the projector applied to the smooth one) against central differences */
  double *val = calloc((size_t)d->nnz, sizeof *val), yp[6], fp[6], fm[6];
  assert_non_null(val);
  assert_int_equal(d->jac(0.0, y, val, branch, d->user_data), 0);
  for (int c = 0; c < 6; c++) {
    memcpy(yp, y, sizeof yp);
    double h = 1e-6;
    yp[c] = y[c] + h;
    assert_int_equal(d->flow(0.0, yp, fp, branch, d->user_data), 0);
    yp[c] = y[c] - h;
    assert_int_equal(d->flow(0.0, yp, fm, branch, d->user_data), 0);
    for (int r = 0; r < 6; r++) {
      double fd = (fp[r] - fm[r]) / (2 * h), an = 0.0;
      for (int q = d->colptr[c]; q < d->colptr[c + 1]; q++)
        if (d->rowind[q] == r) an = val[q];
      assert_close(an, fd, 1e-6 * (1.0 + fabs(fd)));
    }
  }
  free(val);
  jn_system_free(sys);
  jn_mech_free(m);
  jn_ctx_free(ctx);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_friction_outputs),
      cmocka_unit_test(test_stop_outputs),
      cmocka_unit_test(test_contact_refused),
      cmocka_unit_test(test_payload_joint),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
