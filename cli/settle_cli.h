/* Shared pieces of the switching-analysis commands: the manifold table as JSON (jounce nnm
 * --all-branches, cli/settle_table.c), and one settle analysis as a summary and a row of
 * scalars (the `settle` job of jounce sweep and jounce settle --sweep, cli/settle_summary.c). */
#ifndef JOUNCE_CLI_SETTLE_CLI_H
#define JOUNCE_CLI_SETTLE_CLI_H

#include <cjson/cJSON.h>

#include "cli/branch.h"
#include "cli/cli.h"
#include "jounce/settle.h"

/* One NNM as the JSON object of the design notes ("model", "branch", "nnm", "master",
 * "order", "frequency_hz", "slaves"), plus omega, lambda and the damping ratio. */
cJSON *settle_nnm_json(const char *model, const jn_mech *m, const jn_nnm *nn);
/* The "slaves" array of an NNM object: for each coordinate that is not a master, its name and
 * the series X (position) and Y (velocity) as [exponents of the 2 dim master variables...,
 * coefficient] terms, zero terms left out. `jounce nnm --json` and the table share it. */
cJSON *settle_nnm_slaves_json(const jn_mech *m, const jn_nnm *nn);

/* The manifold table of model m: NNM `nnm` of every branch (nnm = 0: every NNM of every
 * branch), or of the n_branches `branches` (resolved) where n_branches > 0, each NNM number
 * over one master (`master`, -1 for the dominant one of branch 0), to `order`, written to
 * `path` ('-' for stdout). A branch without that NNM is listed with its error. Every branch
 * is written for at most JN_TABLE_MAX_ENUM_GUARDS guards; beyond, only listed ones. */
int settle_write_table(jn_ctx *ctx, const char *model, const jn_mech *m, int nnm, int master,
                       int order, const cli_branch *branches, int n_branches, const char *path);

/* The switches of one analysis, summed up; a quantity with no value is NAN. */
typedef struct {
  int n_switches, n_settled;
  double first_t, first_tau, mean_tau, delta_after_first;
} settle_summary;
void settle_summarise(const jn_settle *s, settle_summary *o);

/* The sweep row of one analysis: the columns of SETTLE_ROW_HEADER, the last the number of the
 * run's warnings (jn_sim_warning). A tau that is null is an empty field. */
#define SETTLE_ROW_HEADER                                                                          \
  "initial_branch,n_consistent,n_switches,first_switch_t,first_tau,mean_tau,n_settled,"            \
  "delta_after_first_switch,max_relative_residual,reliable,warnings"
#define SETTLE_ROW_MAX 512 /* eleven numbers of at most 20 characters */
int settle_row(jn_ctx *ctx, const jn_mech *m, const jn_settle_opts *o, char *row, size_t cap);

#endif
