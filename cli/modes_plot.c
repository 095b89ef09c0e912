/* What the mode-analysis commands (modes, nnm, rom, skeleton, settle) share beside the figure
 * runner of cli/plot.c: the lookup of a coordinate by name. */
#include <string.h>

#include "cli/modes_cli.h"

int mcli_coord(jn_ctx *ctx, const jn_mech *m, const char *opt, const char *name, int *out) {
  char list[512] = "";
  for (int i = 0; i < jn_mech_ndof(m); i++) {
    if (strcmp(jn_mech_coord_name(m, i), name) == 0) {
      *out = i;
      return JN_OK;
    }
    if (strlen(list) < sizeof list - 80) {
      strcat(list, i ? ", " : "");
      strcat(list, jn_mech_coord_name(m, i));
    }
  }
  return jn_fail(ctx, JN_ERR_INPUT, "%s %s: no such coordinate; the coordinates are %s", opt, name,
                 list);
}
