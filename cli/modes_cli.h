/* Shared pieces of the mode-analysis commands (modes, nnm, rom, skeleton, settle): the lookup
 * of a coordinate by name. Their figures go through cli_gnuplot (cli/cli.h). */
#ifndef JOUNCE_CLI_MODES_CLI_H
#define JOUNCE_CLI_MODES_CLI_H

#include "cli/cli.h"

/* The index of coordinate `name` of the model, or a JN_ERR_INPUT naming the coordinates. */
int mcli_coord(jn_ctx *ctx, const jn_mech *m, const char *opt, const char *name, int *out);

#endif
