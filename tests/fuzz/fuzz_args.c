/* libFuzzer harness: the command-line value parsers. Each line of the input is tried as a
 * --set override of two presets, as a quantity (--ic values with their units, checked against
 * each quantity), and as a --sweep and a --random specification. Every input is accepted or refused
 * cleanly. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/sweep.h"

static void try_line(const char *line) {
  static const char *const presets[] = {"quarter-car-pwc", "full-car-pwl"};
  for (int p = 0; p < 2; p++) {
    jn_ctx *ctx = jn_ctx_create(NULL);
    jn_model *model = NULL;
    const char *sets[1] = {line};
    int status = jn_model_load(ctx, presets[p], sets, 1, 0, &model);
    if (status != JN_OK && status != JN_ERR_INPUT) abort();
    jn_model_free(model);
    jn_ctx_free(ctx);
  }
  double v;
  if (jn_parse_quantity(line, &v) == JN_OK && v != v) abort();
  for (int u = JN_UNIT_NONE; u <= JN_UNIT_ANGULAR_VELOCITY; u++)
    if (jn_parse_quantity_as(line, (jn_unit)u, &v) == JN_OK && !(v - v == 0)) abort();
  for (int random = 0; random < 2; random++) {
    sweep_args a;
    sweep_args_init(&a);
    int rc = sweep_add_axis(&a, line, random);
    if (rc == EXIT_OK && !random)
      for (int i = 0; i < a.axes[0].n; i++)
        if (a.axes[0].values[i] != a.axes[0].values[i]) abort();
    sweep_args_free(&a);
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size > 4096) return 0;
  char *text = malloc(size + 1);
  if (!text) return 0;
  memcpy(text, data, size);
  text[size] = '\0';
  char *save = NULL;
  for (char *line = strtok_r(text, "\n", &save); line; line = strtok_r(NULL, "\n", &save))
    try_line(line);
  free(text);
  return 0;
}
