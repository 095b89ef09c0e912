/* Small helpers shared by the tests: a double-precision closeness assertion that reports the
 * numbers (cmocka 1.1's float assertion rounds to float), a counting allocator that fails on
 * demand, and the main() of a test program. */
#ifndef JOUNCE_TESTUTIL_H
#define JOUNCE_TESTUTIL_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define assert_close(a, b, tol)                                                                    \
  do {                                                                                             \
    double a_ = (a), b_ = (b), t_ = (tol);                                                         \
    if (!(fabs(a_ - b_) <= t_)) {                                                                  \
      print_error("%s = %.17g, %s = %.17g, differ by %.3g > %.3g\n", #a, a_, #b, b_,               \
                  fabs(a_ - b_), t_);                                                              \
      fail();                                                                                      \
    }                                                                                              \
  } while (0)

/* A counting allocator for allocation-failure tests: every allocation from the fail_at-th on
 * fails, and `live` counts the blocks not yet freed. Use it as
 * jn_allocator a = {jn_test_malloc, jn_test_realloc, jn_test_free, &counter}. */
typedef struct {
  long count, fail_at, live;
} jn_test_counter;

static inline void *jn_test_malloc(size_t size, void *ud) {
  jn_test_counter *c = ud;
  if (++c->count >= c->fail_at) return NULL;
  size_t *p = malloc(size + sizeof(size_t) * 2);
  if (!p) return NULL;
  c->live++;
  return p + 2;
}
static inline void jn_test_free(void *ptr, void *ud) {
  jn_test_counter *c = ud;
  if (!ptr) return;
  c->live--;
  free((size_t *)ptr - 2);
}
static inline void *jn_test_realloc(void *ptr, size_t size, void *ud) {
  jn_test_counter *c = ud;
  if (!ptr) return jn_test_malloc(size, ud);
  if (++c->count >= c->fail_at) return NULL;
  size_t *p = realloc((size_t *)ptr - 2, size + sizeof(size_t) * 2);
  return p ? p + 2 : NULL;
}

/* The main() of a test program: runs the tests listed (cmocka_unit_test(...) or sim_run.h's
 * JN_TEST(...)) as one group, its status the number that failed. */
#define JN_TEST_MAIN(...)                                                                          \
  int main(void) {                                                                                 \
    const struct CMUnitTest tests[] = {__VA_ARGS__};                                               \
    return cmocka_run_group_tests(tests, NULL, NULL);                                              \
  }

#endif
