/* libFuzzer harness: arbitrary bytes as a model file. The loader must answer every input
 * with JN_OK or JN_ERR_INPUT and a message, never crash, leak or read out of bounds; a model
 * that loads must build its automaton and give finite forces at rest. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "jounce/jounce.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size > (1 << 20)) return 0;
  char *text = malloc(size + 1);
  if (!text) return 0;
  memcpy(text, data, size);
  text[size] = '\0';
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  jn_system *sys = NULL;
  int status = jn_model_load_text(ctx, text, "fuzz.ini", NULL, 0, 0, &model);
  if (status != JN_OK && status != JN_ERR_INPUT) abort();
  if (status != JN_OK && !jn_ctx_errmsg(ctx)[0]) abort();
  if (status == JN_OK && jn_mech_ndof(jn_model_mech(model)) <= 64 &&
      jn_mech_system(ctx, jn_model_mech(model), 0, &sys) == JN_OK) {
    const jn_system_desc *d = jn_system_get_desc(sys);
    double *y = calloc((size_t)d->n, sizeof *y), *f = calloc((size_t)d->n, sizeof *f);
    if (y && f && d->flow(0.0, y, f, 0, d->user_data) == 0)
      for (int i = 0; i < d->n; i++)
        if (f[i] != f[i]) abort(); /* NaN at rest */
    free(y);
    free(f);
  }
  jn_system_free(sys);
  jn_model_free(model);
  jn_ctx_free(ctx);
  free(text);
  return 0;
}
