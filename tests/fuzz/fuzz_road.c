/* libFuzzer harness: arbitrary bytes as a road. The first line is a --road spec; the rest is
 * written to a file and read as a `file:` profile. Every input is accepted or refused with
 * JN_ERR_INPUT (JN_ERR_NOMEM for a road too long for memory); a road that loads is evaluated
 * at a few times on both tracks and its stop times listed, under the sanitizers. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "jounce/jounce.h"

static void add(jn_road *r, const char *spec) {
  int status = jn_road_add(r, spec);
  if (status != JN_OK && status != JN_ERR_INPUT && status != JN_ERR_NOMEM) abort();
}

volatile double sink;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static char path[64];
  if (!path[0]) snprintf(path, sizeof path, "/tmp/jn_fuzz_road_%ld.csv", (long)getpid());
  const uint8_t *nl = memchr(data, '\n', size);
  size_t len = nl ? (size_t)(nl - data) : size;
  char *spec = malloc(len + 1);
  if (!spec) return 0;
  memcpy(spec, data, len);
  spec[len] = '\0';
  FILE *f = fopen(path, "wb");
  if (f) {
    if (nl) fwrite(nl + 1, 1, size - len - 1, f);
    fclose(f);
  }
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_road *r = NULL;
  if (jn_road_create(ctx, &r) == JN_OK) {
    char fspec[96];
    snprintf(fspec, sizeof fspec, "file:path=%s", path);
    add(r, spec);
    add(r, fspec);
    if (jn_road_set_motion(r, 7.0, 0.5) == JN_OK) {
      for (int i = 0; i < 16; i++) {
        double h, d;
        jn_road_at(r, i & 1, i < 8 ? 0.0 : 2.9, 0.37 * i - 0.5, &h, &d);
        sink += h + d; /* huge heights may overflow to inf: garbage in, not a bug */
      }
      double t[16];
      long n;
      if (jn_road_stop_times(r, 0, 2.9, -1.0, 5.0, t, 16, &n) == JN_OK)
        for (long i = 1; i < n && i < 16; i++)
          if (!(t[i] > t[i - 1])) abort(); /* ascending, no repeats */
    }
  }
  jn_road_free(r);
  jn_ctx_free(ctx);
  free(spec);
  return 0;
}
