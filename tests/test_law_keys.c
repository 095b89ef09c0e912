/* The keys every element law declares (jn_damper_law_key), read by the one generic reader of
 * model files: for every registered law, a file that gives its required keys loads; an unknown
 * key is refused naming the key, the laws a file may choose and the keys of the law chosen; each
 * key below its range (and beyond it, where bounded) is refused naming the key and the range; a
 * key that must exceed another is refused where it does not; a key that follows another is no
 * key of the law without that one, and a required one is missing once that one is given. The
 * laws this test knows by name must all be registered; a law added to the table is checked
 * here without a line of this file. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"

#define TEXT_MAX 4096

/* The quarter car with [damper] law = `law` and the given lines (a network element for "none",
 * which the quarter car does not take). */
static void model_text(const char *law, const char *lines, char *out, size_t cap) {
  if (strcmp(law, "none") == 0)
    snprintf(out, cap,
             "[model]\ntype = network\n[mass.a]\nmass = 1\n[element.e]\nbetween = a ground\n"
             "k1 = 1000\ndamper = none\n%s",
             lines);
  else
    snprintf(
        out, cap,
        "[model]\ntype = quarter-car\n[body]\nmass = 592.25\n[wheel]\nmass = 108.5\n"
        "[tyre]\nstiffness = 258000\n[spring]\nlaw = linear\nk1 = 55000\n[damper]\nlaw = %s\n%s",
        law, lines);
}

static const char *section_of(const char *law) {
  return strcmp(law, "none") == 0 ? "element.e" : "damper";
}

/* Loads the model; returns the status and leaves the message in msg. */
static int load(const char *law, const char *lines, char *msg, size_t cap) {
  char text[TEXT_MAX];
  jn_ctx *ctx = NULL;
  jn_model *model = NULL;
  model_text(law, lines, text, sizeof text);
  assert_non_null(ctx = jn_ctx_create(NULL));
  int status = jn_model_load_text(ctx, text, "keys.ini", NULL, 0, 0, &model);
  snprintf(msg, cap, "%s", jn_ctx_errmsg(ctx));
  jn_model_free(model);
  jn_ctx_free(ctx);
  return status;
}

static int key_index(jn_damper_law law, const char *name) {
  for (int i = 0; i < jn_damper_law_n_keys(law); i++)
    if (strcmp(jn_damper_law_key(law, i)->name, name) == 0) return i;
  return -1;
}

/* The value every key gets in a valid file: increasing with its position, so that a key that
 * must exceed an earlier one does (c_max > c_min, knee2 > knee1). */
static double valid_value(int i) { return 1.0 + i; }

/* Lines giving key `skip`'s prerequisites and every key needed with them: the keys that follow
 * no other (required ones), the chain of `after` keys leading to `want` (given, -1: none), and
 * the required keys that follow a given one; key `skip` left out and key `want` itself given
 * as `value` (when want >= 0). */
static void lines_for(jn_damper_law law, int want, double value, int skip, char *out, size_t cap) {
  int n = jn_damper_law_n_keys(law), given[64] = {0};
  assert_true(n <= 64);
  for (int k = want; k >= 0;) { /* want and the keys it follows */
    given[k] = 1;
    const char *after = jn_damper_law_key(law, k)->after;
    k = after ? key_index(law, after) : -1;
  }
  for (int i = 0; i < n; i++) {
    const jn_law_key *k = jn_damper_law_key(law, i);
    int a = k->after ? key_index(law, k->after) : -1;
    if (k->required && (a < 0 || given[a])) given[i] = 1;
  }
  size_t len = 0;
  out[0] = '\0';
  for (int i = 0; i < n; i++)
    if (given[i] && i != skip) {
      double v = i == want ? value : valid_value(i);
      len += (size_t)snprintf(out + len, cap - len, "%s = %.17g\n", jn_damper_law_key(law, i)->name,
                              v);
      assert_true(len < cap);
    }
}

static void expect_refused(const char *law, const char *lines, const char *what1,
                           const char *what2) {
  char msg[2048];
  int status = load(law, lines, msg, sizeof msg);
  if (status != JN_ERR_INPUT || !strstr(msg, what1) || (what2 && !strstr(msg, what2))) {
    print_error("law %s with\n%swant refused with '%s' and '%s'; got status %d: %s\n", law, lines,
                what1, what2 ? what2 : "", status, msg);
    fail();
  }
}

/* Every law this test knows is registered, and every registered law has a name that round-trips
 * and keys with a unit, a doc string and a sane range. */
static void test_table(void **state) {
  (void)state;
  static const char *const known[] = {
      "none",    "linear",     "piecewise-linear", "piecewise-cubic",    "stiffening",
      "skyhook", "groundhook", "clipped-skyhook",  "clipped-groundhook", "valve"};
  for (size_t i = 0; i < sizeof known / sizeof *known; i++) {
    jn_damper_law id;
    assert_int_equal(jn_damper_law_from_name(known[i], &id), JN_OK);
    assert_true((int)id < jn_damper_law_count());
  }
  assert_null(jn_damper_law_key((jn_damper_law)jn_damper_law_count(), 0));
  assert_int_equal(jn_damper_law_n_keys((jn_damper_law)-1), 0);
  for (int l = 0; l < jn_damper_law_count(); l++) {
    jn_damper_law id;
    assert_int_equal(jn_damper_law_from_name(jn_damper_law_name(l), &id), JN_OK);
    assert_int_equal((int)id, l);
    assert_null(jn_damper_law_key(l, -1));
    assert_null(jn_damper_law_key(l, jn_damper_law_n_keys(l)));
    for (int i = 0; i < jn_damper_law_n_keys(l); i++) {
      const jn_law_key *k = jn_damper_law_key(l, i);
      assert_non_null(k->name);
      assert_true(k->unit && k->unit[0] && k->doc && k->doc[0]);
      assert_true(k->lo < k->hi);
      assert_true(!k->after || key_index(l, k->after) >= 0);
      assert_true(!k->above || key_index(l, k->above) >= 0);
      assert_int_equal(key_index(l, k->name), i); /* no key twice */
    }
  }
}

/* A file with the required keys loads, for every law. */
static void test_valid(void **state) {
  (void)state;
  char lines[TEXT_MAX], msg[2048];
  for (int l = 0; l < jn_damper_law_count(); l++) {
    lines_for(l, -1, 0, -1, lines, sizeof lines);
    int status = load(jn_damper_law_name(l), lines, msg, sizeof msg);
    if (status != JN_OK) {
      print_error("law %s with\n%s: %s\n", jn_damper_law_name(l), lines, msg);
      fail();
    }
  }
}

/* An unknown key is refused for every law, naming the key, every law and the chosen law. */
static void test_unknown_key(void **state) {
  (void)state;
  char lines[TEXT_MAX], what[128], chosen[128];
  for (int l = 0; l < jn_damper_law_count(); l++) {
    const char *law = jn_damper_law_name(l);
    lines_for(l, -1, 0, -1, lines, sizeof lines);
    strcat(lines, "bogus_key = 1\n");
    snprintf(what, sizeof what, "%s.bogus_key: unknown key", section_of(law));
    snprintf(chosen, sizeof chosen, " = %s: ", law);
    expect_refused(law, lines, what, chosen);
    for (int m = 1; m < jn_damper_law_count(); m++) { /* every law a file may choose */
      snprintf(what, sizeof what, "|%s", jn_damper_law_name(m));
      expect_refused(law, lines, "bogus_key", m > 1 ? what : jn_damper_law_name(m));
    }
  }
}

/* Each key below its range, beyond it where bounded, not beyond the key it must exceed, given
 * without the key it follows, and (required) missing: refused, naming the key. */
static void test_out_of_range(void **state) {
  (void)state;
  char lines[TEXT_MAX], what[128];
  int checked = 0;
  for (int l = 0; l < jn_damper_law_count(); l++) {
    const char *law = jn_damper_law_name(l), *sec = section_of(law);
    for (int i = 0; i < jn_damper_law_n_keys(l); i++) {
      const jn_law_key *k = jn_damper_law_key(l, i);
      snprintf(what, sizeof what, "%s.%s: ", sec, k->name);
      if (isfinite(k->lo)) {
        lines_for(l, i, k->lo_open ? k->lo : k->lo - 1.0, -1, lines, sizeof lines);
        expect_refused(law, lines, what, "out of range: allowed");
        checked++;
      }
      if (isfinite(k->hi)) {
        lines_for(l, i, k->hi + fabs(k->hi) + 1.0, -1, lines, sizeof lines);
        expect_refused(law, lines, what, "out of range: allowed");
      }
      if (k->above) {
        int a = key_index(l, k->above);
        double v = valid_value(a) - (k->strictly ? 0.0 : 0.5);
        lines_for(l, i, v, -1, lines, sizeof lines);
        expect_refused(law, lines, what, k->above);
      }
      if (k->after) { /* without the key it follows: no key of the law */
        lines_for(l, -1, 0, -1, lines, sizeof lines);
        snprintf(lines + strlen(lines), sizeof lines - strlen(lines), "%s = %.17g\n", k->name,
                 valid_value(i));
        expect_refused(law, lines, what, "unknown key");
      }
      if (k->required) { /* left out where it is needed */
        lines_for(l, i, valid_value(i), i, lines, sizeof lines);
        snprintf(what, sizeof what, "%s.%s: missing", sec, k->name);
        expect_refused(law, lines, what, NULL);
      }
    }
  }
  assert_true(checked >= 20); /* the laws above have at least this many keys */
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_table),
      cmocka_unit_test(test_valid),
      cmocka_unit_test(test_unknown_key),
      cmocka_unit_test(test_out_of_range),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
