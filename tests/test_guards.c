/* Elements with several guards (models/kernel.h): the layout of guards in element order, their
 * names, kinds and values, and the law an element takes in a branch from the states of its own
 * guards, including an element whose guards straddle two words of the bit vector. Each check
 * stands on the element laws written out here by hand (F = k U + c_side V in contact, the
 * preload when lifted) and the accelerations they give, -F / m, never on jounce's output. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "testutil.h"

/* N masses on the ground; a "lead" piecewise damper on mass 0 first (one guard), then on every
 * mass i an element "d<i>" with a piecewise damper and a unilateral contact (two guards), so
 * that element d31 owns guards 63 and 64, across the first word boundary. */
enum { N = 40 };
static const double K = 1000.0, CC = 10.0, CR = 30.0, P = 50.0, KL = 200.0, CL0 = 5, CL1 = 7;

static double mass_of(int i) { return 1.0 + 0.25 * i; }

static jn_mech *chain(jn_ctx *ctx) {
  jn_mech *m = NULL;
  assert_int_equal(jn_mech_create(ctx, N, &m), JN_OK);
  for (int i = 0; i < N; i++) {
    char name[16];
    snprintf(name, sizeof name, "x%d", i);
    assert_int_equal(jn_mech_set_coord(m, i, name, mass_of(i)), JN_OK);
  }
  jn_law lead = {0}, d = {0};
  lead.k[1] = KL;
  lead.damper = JN_DAMPER_PIECEWISE_LINEAR;
  lead.c1[0] = CL0, lead.c1[1] = CL1;
  d.k[1] = K;
  d.damper = JN_DAMPER_PIECEWISE_LINEAR;
  d.c1[0] = CC, d.c1[1] = CR;
  d.contact = 1;
  d.preload = P;
  int c0 = 0;
  double one = 1.0;
  assert_int_equal(jn_mech_add_element(m, "lead", 1, &c0, &one, &lead), JN_OK);
  for (int i = 0; i < N; i++) {
    char name[16];
    snprintf(name, sizeof name, "d%d", i);
    assert_int_equal(jn_mech_add_element(m, name, 1, &i, &one, &d), JN_OK);
  }
  return m;
}

static void test_layout(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *m = chain(ctx);
  assert_int_equal(jn_mech_n_guards(m), 1 + 2 * N);
  int first;
  assert_int_equal(jn_mech_element_guards(m, 0, &first), 1);
  assert_int_equal(first, 0);
  for (int i = 0; i < N; i++) {
    assert_int_equal(jn_mech_element_guards(m, 1 + i, &first), 2);
    assert_int_equal(first, 1 + 2 * i);
    assert_int_equal(jn_mech_guard_element(m, first), 1 + i);
    assert_int_equal(jn_mech_guard_element(m, first + 1), 1 + i);
    assert_int_equal(jn_mech_guard_kind(m, first), JN_GUARD_DAMPER);
    assert_int_equal(jn_mech_guard_kind(m, first + 1), JN_GUARD_CONTACT);
    assert_false(jn_mech_guard_is_contact(m, first));
    assert_true(jn_mech_guard_is_contact(m, first + 1));
    assert_string_equal(jn_mech_guard_label(m, first), "rebound");
    assert_string_equal(jn_mech_guard_label(m, first + 1), "lifted");
  }
  /* guard names: the element's for its first guard, <element>_contact for the contact */
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_system(ctx, m, 0, &sys), JN_OK);
  const jn_system_desc *dsc = jn_system_get_desc(sys);
  assert_string_equal(dsc->guard_names[0], "lead");
  assert_string_equal(dsc->guard_names[63], "d31");
  assert_string_equal(dsc->guard_names[64], "d31_contact");
  jn_system_free(sys);
  jn_mech_free(m);
  jn_ctx_free(ctx);
}

/* The guards' values against their definitions: V for a damper, spring(U) - preload for a
 * contact. */
static void test_values(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *m = chain(ctx);
  double y[2 * N];
  for (int i = 0; i < N; i++) {
    y[i] = 0.01 * sin(1.0 + i);
    y[N + i] = 0.3 * cos(2.0 + 0.5 * i);
  }
  assert_close(jn_mech_guard_value(m, 0, 0.0, y), y[N], 0.0);
  for (int i = 0; i < N; i++) {
    assert_close(jn_mech_guard_value(m, 1 + 2 * i, 0.0, y), y[N + i], 0.0);
    assert_close(jn_mech_guard_value(m, 2 + 2 * i, 0.0, y), K * y[i] - P, 1e-12);
  }
  jn_mech_free(m);
  jn_ctx_free(ctx);
}

/* The accelerations of a branch (bits from a pattern that sets bits on both sides of the word
 * boundary, in every combination an element may have) against the laws by hand. */
static void test_branch_laws(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *m = chain(ctx);
  double y[2 * N], ydot[2 * N];
  for (int i = 0; i < N; i++) {
    y[i] = 0.02 * cos(0.7 * i);
    y[N + i] = 0.5 * sin(1.3 * i + 0.2);
  }
  for (int pattern = 0; pattern < 8; pattern++) {
    jn_bits bits[JN_BITS_WORDS(1 + 2 * N)] = {0};
    int lead_side = pattern & 1;
    if (lead_side) bits[0] |= 1;
    for (int i = 0; i < N; i++) {
      int side = ((i + pattern) >> 1) & 1, lifted = ((i * 3 + pattern) >> 2) & 1;
      if (i == 31) side = pattern & 1, lifted = (pattern >> 1) & 1; /* guards 63 and 64 */
      int g = 1 + 2 * i;
      if (side) bits[g >> 6] |= (jn_bits)1 << (g & 63);
      if (lifted) bits[(g + 1) >> 6] |= (jn_bits)1 << ((g + 1) & 63);
    }
    jn_mech_flow_bits(m, y, bits, ydot);
    for (int i = 0; i < N; i++) {
      int g = 1 + 2 * i;
      int side = JN_BITS_GET(bits, g), lifted = JN_BITS_GET(bits, g + 1);
      double F = lifted ? P : K * y[i] + (side ? CR : CC) * y[N + i];
      if (i == 0) F += KL * y[0] + (lead_side ? CL1 : CL0) * y[N];
      assert_close(ydot[i], y[N + i], 0.0);
      assert_close(ydot[N + i], -F / mass_of(i), 1e-12 * (1 + fabs(F)));
    }
  }
  jn_mech_free(m);
  jn_ctx_free(ctx);
}

JN_TEST_MAIN(cmocka_unit_test(test_layout), cmocka_unit_test(test_values),
             cmocka_unit_test(test_branch_laws))
