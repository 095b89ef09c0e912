/* cli_fmt_g15 against the C library's printf("%.15g"), character for character: random bit
 * patterns over the whole range of doubles, random values in the range it handles itself
 * (1e-17 .. 1e15, where the rounding is its own), decimal ties and near-ties (integers and
 * halves around 15 and 16 digits), powers of two and ten and their neighbours, and the values
 * it hands back to printf (zeros, subnormals, infinities, NaN); and cli_fmt_int against
 * printf("%d") over the int range's ends, powers of ten and their neighbours, and a sweep. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "cli/numfmt.h"

static long checked, failed;

static void check(double x) {
  char ref[64], got[32]; /* the size numfmt.h asks for: under ASan a write past it fails */
  snprintf(ref, sizeof ref, "%.15g", x);
  int len = cli_fmt_g15(x, got);
  checked++;
  if (strcmp(ref, got) != 0 || len != (int)strlen(ref)) {
    if (failed++ < 10) print_message("%a: printf \"%s\", cli_fmt_g15 \"%s\"\n", x, ref, got);
  }
}

/* xorshift64*: a fixed sequence, so that a failure is reproducible */
static uint64_t rnd(uint64_t *st) {
  *st ^= *st >> 12, *st ^= *st << 25, *st ^= *st >> 27;
  return *st * 2685821657736338717ull;
}

static void test_against_printf(void **state) {
  (void)state;
  uint64_t st = 0x9e3779b97f4a7c15ull;
  for (int i = 0; i < 300000; i++) { /* any bit pattern */
    uint64_t b = rnd(&st);
    double x;
    memcpy(&x, &b, sizeof x);
    check(x);
  }
  for (int i = 0; i < 700000; i++) { /* log-uniform in 1e-18 .. 1e16, both signs */
    double u = (double)(rnd(&st) >> 11) / 9007199254740992.0;
    double x = pow(10.0, -18.0 + 34.0 * u);
    check(rnd(&st) & 1 ? -x : x);
  }
  for (int e = -17; e <= 15; e++) /* powers of ten and their neighbours */
    for (int k = -3; k <= 3; k++) {
      double x = pow(10.0, e);
      for (int j = 0; j < (k < 0 ? -k : k); j++)
        x = nextafter(x, k < 0 ? 0.0 : INFINITY);
      check(x);
    }
  for (int e = -60; e <= 52; e++) /* powers of two and their neighbours */
    for (int k = -2; k <= 2; k++)
      check(nextafter(ldexp(1.0, e), k < 0 ? 0.0 : k > 0 ? INFINITY : ldexp(1.0, e)));
  for (double base = 1e14; base < 1e16; base *= 3.7) /* integers and halves near 15-16 digits */
    for (int k = 0; k < 200; k++) {
      double x = floor(base) + k;
      check(x);
      check(x + 0.5);
      check(x - 0.5);
      check((x + 0.5) / 1e6);
    }
  const double special[] = {0.0,
                            -0.0,
                            INFINITY,
                            -INFINITY,
                            NAN,
                            4.9e-324,
                            2.2250738585072014e-308,
                            1e-17,
                            9.99999999999999e14,
                            999999999999999.5,
                            1e15,
                            0.0001,
                            0.00001,
                            123456789012345.6,
                            0.1,
                            0.3,
                            2.0 / 3.0,
                            1.0 / 3.0,
                            5e-5};
  for (size_t i = 0; i < sizeof special / sizeof *special; i++)
    check(special[i]);
  print_message("%ld values, %ld differ\n", checked, failed);
  assert_int_equal(failed, 0);
}

static void test_int_against_printf(void **state) {
  (void)state;
  long bad = 0, ints = 0;
  char want[16], got[16];
  int ends[] = {0, 1, -1, 9, 10, -10, INT32_MAX, INT32_MIN, INT32_MAX - 1, INT32_MIN + 1};
  for (int k = 0; k < 100000 + (int)(sizeof ends / sizeof *ends); k++) {
    /* the ends, then a sweep through the range's orders of magnitude, each sign */
    int v = k < (int)(sizeof ends / sizeof *ends) ? ends[k]
                                                  : (int)((uint32_t)k * 2654435761u >> (k % 31));
    snprintf(want, sizeof want, "%d", v);
    int len = cli_fmt_int(v, got);
    bad += strcmp(want, got) != 0 || len != (int)strlen(want);
    ints++;
  }
  /* around each power of ten (p is wider than int: the last step past 10^9 would overflow) */
  long long p = 1;
  for (int e = 0; e < 10; e++, p *= 10)
    for (int d = -1; d <= 1; d++) {
      int v = (int)(p + d);
      snprintf(want, sizeof want, "%d", v);
      bad += cli_fmt_int(v, got) != (int)strlen(want) || strcmp(want, got) != 0;
      ints++;
    }
  print_message("%ld ints, %ld differ\n", ints, bad);
  assert_int_equal(bad, 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_against_printf),
                                     cmocka_unit_test(test_int_against_printf)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
