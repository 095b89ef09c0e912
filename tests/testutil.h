/* Small helpers shared by the tests: a double-precision closeness assertion that reports the
 * numbers (cmocka 1.1's float assertion rounds to float). */
#ifndef JOUNCE_TESTUTIL_H
#define JOUNCE_TESTUTIL_H

#include <math.h>
#include <stdio.h>

#define assert_close(a, b, tol)                                                                    \
  do {                                                                                             \
    double a_ = (a), b_ = (b), t_ = (tol);                                                         \
    if (!(fabs(a_ - b_) <= t_)) {                                                                  \
      print_error("%s = %.17g, %s = %.17g, differ by %.3g > %.3g\n", #a, a_, #b, b_,               \
                  fabs(a_ - b_), t_);                                                              \
      fail();                                                                                      \
    }                                                                                              \
  } while (0)

#endif
