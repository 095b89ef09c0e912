/* --branch for any number of guards (cli/branch.h): the one parser behind modes, nnm and
 * settle, so that a model with 200 piecewise dampers is addressed the way the quarter car is,
 * and the one writer of a branch into JSON. */
#include "cli/branch.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

/* A branch of a model with stops or friction, for the analyses of one branch: up to
 * JN_BRANCH_MAX_BITS bits in all, an int (the held-branch analyses take one). Beyond, the
 * automaton runs (models/hybrid.c, wide branches) but its branches are not taken here yet. */
static int resolve_hybrid(jn_ctx *ctx, const jn_mech *m, cli_branch *b) {
  int ng = jn_mech_n_guards(m), nbits = ng + 2 * jn_mech_n_hybrid(m);
  const char *text = b->text ? b->text : "0";
  jn_bits w = 0;
  if (!(b->bits = calloc(1, sizeof *b->bits))) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  if (nbits > JN_BRANCH_MAX_BITS)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "--branch %s: %d guards and %d stops or frictions make %d branch bits: the "
                   "branches of a model with stops or dry friction beyond %d bits are not yet "
                   "taken by modes, nnm and settle (simulate, compare and sweep run the model)",
                   text, ng, jn_mech_n_hybrid(m), nbits, JN_BRANCH_MAX_BITS);
  if (jn_bits_parse(text, nbits, &w) != JN_OK)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "--branch %s: not a branch of this model (0 .. %ld: bit j = guard j for the "
                   "%d guards, then two bits per stop or friction element)",
                   text, (1L << (nbits < 62 ? nbits : 62)) - 1, ng);
  b->full = (int)w;
  b->bits[0] = w & (((jn_bits)1 << ng) - 1);
  b->branch = (int)b->bits[0];
  b->held = jn_mech_hybrid_constrained(m, b->full);
  jn_bits_format(&w, nbits, b->name, sizeof b->name);
  return JN_OK;
}

int cli_branch_resolve(jn_ctx *ctx, const jn_mech *m, cli_branch *b) {
  int ng = jn_mech_n_guards(m), words = ng > 0 ? JN_BITS_WORDS(ng) : 1;
  const char *text = b->text ? b->text : "0";
  b->full = -1, b->held = 0;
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
  int fits = 1;
  for (int w = 1; w < words; w++)
    fits &= b->bits[w] == 0;
  /* the int form where jn_bits_format writes it as a number */
  b->branch = fits && b->bits[0] < ((jn_bits)1 << JN_BRANCH_MAX_BITS) ? (int)b->bits[0] : -1;
  jn_bits_format(b->bits, ng, b->name, sizeof b->name);
  return JN_OK;
}

void cli_branch_free(cli_branch *b) {
  free(b->bits);
  b->bits = NULL;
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
  if (b->full >= 0)
    cJSON_AddNumberToObject(obj, "branch", b->full);
  else if (b->branch >= 0)
    cJSON_AddNumberToObject(obj, "branch", b->branch);
  else
    cJSON_AddStringToObject(obj, "branch", b->name);
}
