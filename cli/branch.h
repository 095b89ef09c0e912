/* The --branch option of every command, for any number of guards: the text as given, and the
 * branch it names once the model is known (a decimal mask, or 0x and hexadecimal digits; bit
 * j = guard j; jounce/system.h), with its int form where the mask fits an int and its name for
 * messages, tables and JSON. */
#ifndef JOUNCE_CLI_BRANCH_H
#define JOUNCE_CLI_BRANCH_H

#include "cli/cli.h"

typedef struct {
  const char *text; /* as given; NULL for the default, branch 0 */
  jn_bits *bits;    /* after cli_branch_resolve: JN_BITS_WORDS(guards) words, at least one */
  int branch;       /* its int form (below 2^30), or -1 for a wider mask */
  char name[72];    /* decimal, or 0x... (cut to fit) */
  /* A model with rigid stops or dry friction (jounce/hybrid.h) has two more bits per item
   * after the guards' own: `bits` and `branch` are then the guards' part, `all` the whole
   * branch (JN_BITS_WORDS(jn_mech_hybrid_n_bits) words; NULL without stops or friction), `full`
   * its int form (-1 beyond 2^30, and without stops or friction) and `held` non-zero where it
   * holds an element (a stop held, friction stuck). */
  jn_bits *all;
  int full, held;
  int nbits; /* the bits `name` and the JSON are written over: the guards, then the items' */
} cli_branch;

/* Reads b->text against the guards of m; a status with the message (naming --branch) in ctx. */
int cli_branch_resolve(jn_ctx *ctx, const jn_mech *m, cli_branch *b);
void cli_branch_free(cli_branch *b);
/* "branch": the whole branch (with the items' bits) as cli_bits_json writes it: its int form as a
 * number, or the hexadecimal text for a wide mask. */
void cli_branch_json(struct cJSON *obj, const cli_branch *b);
/* A branch given as bits (jounce/system.h) for a table or a CSV cell: decimal below 2^30, else
 * 0x... (cut to fit len); and as JSON, the number or that text. */
const char *cli_bits_name(const jn_bits *bits, int n_guards, char *buf, size_t len);
/* Room for a name in tables and CSV cells: 0x and 1024 hex digits, 4096 guards. */
#define CLI_BRANCH_NAME_MAX 1032
struct cJSON *cli_bits_json(const jn_bits *bits, int n_guards);

#endif
