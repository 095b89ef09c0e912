/* Writes a road profile as CSV for the peer checks (tests/peer/road_psd.py): the heights of
 * both tracks at n equally spaced distances s = j * length / n, j = 0 .. n - 1, read through
 * the public API at speed 1 m/s (so that t = s).
 * usage: road_dump SPEC LENGTH N */
#include <stdio.h>
#include <stdlib.h>

#include "jounce/jounce.h"

int main(int argc, char **argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: road_dump SPEC LENGTH N\n");
    return 2;
  }
  double L = atof(argv[2]);
  long n = atol(argv[3]);
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_road *r = NULL;
  int rc = 1;
  if (!ctx || jn_road_create(ctx, &r) || jn_road_add(r, argv[1]) ||
      jn_road_set_motion(r, 1.0, 0.0) || !(L > 0) || n < 2) {
    fprintf(stderr, "road_dump: %s\n", ctx ? jn_ctx_errmsg(ctx) : "no context");
    goto cleanup;
  }
  printf("s,left,right\n");
  for (long j = 0; j < n; j++) {
    double s = L * (double)j / (double)n, hl, hr, d;
    jn_road_at(r, JN_TRACK_LEFT, 0.0, s, &hl, &d);
    jn_road_at(r, JN_TRACK_RIGHT, 0.0, s, &hr, &d);
    if (printf("%.17g,%.17g,%.17g\n", s, hl, hr) < 0) goto cleanup;
  }
  rc = fflush(stdout) == 0 ? 0 : 1;
cleanup:
  jn_road_free(r);
  jn_ctx_free(ctx);
  return rc;
}
