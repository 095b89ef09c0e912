/* --branch for any number of guards (cli/branch.h): the one parser behind modes, nnm and
 * settle, so that a model with 200 piecewise dampers is addressed the way the quarter car is,
 * and the one writer of a branch into JSON. */
#include "cli/branch.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

/* The int form of a branch of `words` words: below 2^30 (jn_bits_format writes it as a
 * number), else -1. */
static int int_form(const jn_bits *bits, int words) {
  int fits = bits[0] < ((jn_bits)1 << JN_BRANCH_MAX_BITS);
  for (int w = 1; w < words; w++)
    fits &= bits[w] == 0;
  return fits ? (int)bits[0] : -1;
}

/* A branch of a model with stops or friction, for the analyses of one branch: the guards'
 * bits, then two per item (jounce/hybrid.h), any number of them. */
static int resolve_hybrid(jn_ctx *ctx, const jn_mech *m, cli_branch *b) {
  int ng = jn_mech_n_guards(m), nbits = jn_mech_hybrid_n_bits(m);
  int words = JN_BITS_WORDS(nbits), gw = ng > 0 ? JN_BITS_WORDS(ng) : 1;
  const char *text = b->text ? b->text : "0";
  b->all = calloc((size_t)words, sizeof *b->all);
  b->bits = calloc((size_t)gw, sizeof *b->bits);
  if (!b->all || !b->bits) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  if (jn_bits_parse(text, nbits, b->all) != JN_OK) { /* the range where it fits a long */
    if (nbits < 62)
      return jn_fail(ctx, JN_ERR_INPUT,
                     "--branch %s: not a branch of this model (0 .. %ld: bit j = guard j for the "
                     "%d guards, then two bits per stop or friction element)",
                     text, (1L << nbits) - 1, ng);
    return jn_fail(ctx, JN_ERR_INPUT,
                   "--branch %s: not a branch of this model (a decimal mask or 0x and hex digits "
                   "of %d bits: bit j = guard j for the %d guards, then two bits per stop or "
                   "friction element)",
                   text, nbits, ng);
  }
  for (int j = 0; j < ng; j++)
    if (JN_BITS_GET(b->all, j)) b->bits[j >> 6] |= (jn_bits)1 << (j & 63);
  b->nbits = nbits;
  b->branch = int_form(b->bits, gw);
  b->full = int_form(b->all, words);
  b->held = jn_mech_hybrid_constrained_bits(m, b->all);
  jn_bits_format(b->all, nbits, b->name, sizeof b->name);
  return JN_OK;
}

int cli_branch_resolve(jn_ctx *ctx, const jn_mech *m, cli_branch *b) {
  int ng = jn_mech_n_guards(m), words = ng > 0 ? JN_BITS_WORDS(ng) : 1;
  const char *text = b->text ? b->text : "0";
  b->full = -1, b->held = 0, b->all = NULL, b->nbits = ng;
  if (jn_mech_n_hybrid(m) > 0) return resolve_hybrid(ctx, m, b);
  if (!(b->bits = calloc((size_t)words, sizeof *b->bits)))
    return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  /* a decimal branch beyond the guards of a narrow model keeps the library's message */
  char *end;
  long v = strtol(text, &end, 10);
  if (*text != '-' && *end == '\0' && end != text && v <= INT_MAX && ng <= JN_BRANCH_MAX_BITS &&
      v >= 1L << ng)
    return jn_fail(ctx, JN_ERR_INPUT, "branch %ld: out of range, the model has branches 0 .. %d", v,
                   (1 << ng) - 1);
  if (jn_bits_parse(text, ng, b->bits) != JN_OK)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "--branch %s: not a branch of this model (a decimal mask or 0x and hex "
                   "digits, bit j = guard j, %d guards)",
                   text, ng);
  b->branch = int_form(b->bits, words);
  jn_bits_format(b->bits, ng, b->name, sizeof b->name);
  return JN_OK;
}

void cli_branch_free(cli_branch *b) {
  free(b->bits);
  free(b->all);
  b->bits = b->all = NULL;
}

const char *cli_bits_name(const jn_bits *bits, int n_guards, char *buf, size_t len) {
  jn_bits_format(bits, n_guards, buf, len);
  return buf;
}

cJSON *cli_bits_json(const jn_bits *bits, int n_guards) {
  size_t len = (size_t)jn_bits_format(bits, n_guards, NULL, 0) + 1;
  char *name = malloc(len);
  cJSON *j = NULL;
  if (!name) return NULL;
  jn_bits_format(bits, n_guards, name, len);
  j = strncmp(name, "0x", 2) == 0 ? cJSON_CreateString(name) : cJSON_CreateNumber((double)bits[0]);
  free(name);
  return j;
}

void cli_branch_json(struct cJSON *obj, const cli_branch *b) {
  cJSON_AddItemToObject(obj, "branch", cli_bits_json(b->all ? b->all : b->bits, b->nbits));
}
