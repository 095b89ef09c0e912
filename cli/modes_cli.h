/* Shared pieces of the mode-analysis commands (modes, nnm, rom, skeleton): a small gnuplot
 * runner for figures that are not line panels (bars, surfaces), and the lookup of a
 * coordinate by name. */
#ifndef JOUNCE_CLI_MODES_CLI_H
#define JOUNCE_CLI_MODES_CLI_H

#include "cli/cli.h"

/* Writes `script` (gnuplot commands after the terminal set-up) to IMAGE's sibling .gp and runs
 * gnuplot on it; the image appears under its name only when gnuplot succeeded. The terminal
 * comes from the extension: .svg, .png or .pdf; width and height in pixels. */
int mcli_gnuplot(jn_ctx *ctx, const char *image, const char *script, int width, int height);
/* The index of coordinate `name` of the model, or a JN_ERR_INPUT naming the coordinates. */
int mcli_coord(jn_ctx *ctx, const jn_mech *m, const char *opt, const char *name, int *out);

#endif
