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
   * after the guards' own: `bits` and `branch` are then the guards' part, `full` the whole
   * branch and `held` non-zero where it holds an element (a stop held, friction stuck). */
  int full, held;
} cli_branch;

/* Reads b->text against the guards of m; a status with the message (naming --branch) in ctx. */
int cli_branch_resolve(jn_ctx *ctx, const jn_mech *m, cli_branch *b);
void cli_branch_free(cli_branch *b);
/* "branch": the int form as a number, or the hexadecimal text for a wide mask. */
void cli_branch_json(struct cJSON *obj, const cli_branch *b);

#endif
