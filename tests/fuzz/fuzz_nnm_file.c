/* libFuzzer harness: arbitrary bytes as an NNM coefficient file (JSON). Every input is
 * accepted or refused with JN_ERR_INPUT; one that parses is evaluated (slaves and deviation
 * against the quarter car) under the sanitizers. */
#include <stdint.h>
#include <stdlib.h>

#include "jounce/jounce.h"
#include "jounce/nnm_file.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_nnm_file *t = NULL;
  jn_model *model = NULL;
  int status = jn_nnm_file_parse(ctx, (const char *)data, size, "fuzz.json", &t);
  if (status != JN_OK && status != JN_ERR_INPUT) abort();
  if (status == JN_OK && jn_model_load(ctx, "quarter-car-pwl", NULL, 0, 0, &model) == JN_OK) {
    double y[4] = {0.01, 0.002, -0.03, 0.01}, x, v;
    for (int i = 0; i < jn_nnm_file_count(t); i++) {
      jn_nnm_file_deviation(t, i, jn_model_mech(model), y);
      jn_nnm_file_slave(t, i, "x2", 1e-3, 1e-3, &x, &v);
    }
  }
  jn_model_free(model);
  jn_nnm_file_free(t);
  jn_ctx_free(ctx);
  return 0;
}
