/* `jounce nnm --method parametrisation`: the part of the nnm command that builds, prints,
 * writes and checks an NNM by the parametrisation method (cli/nnm_param.c); cli/nnm.c parses
 * the options and hands them over in this block. The check's heading and last line, which
 * both methods print, are here too. */
#ifndef JOUNCE_CLI_NNM_PARAM_CLI_H
#define JOUNCE_CLI_NNM_PARAM_CLI_H

#include <stdio.h>

#include "cli/branch.h"
#include "cli/cli.h"
#include "jounce/nnm_param.h"

typedef struct {
  const char *model;    /* as the user named it, for the output */
  const cli_branch *br; /* resolved against the model */
  int nnm, master, order;
  jn_param_style style;
  const char *json; /* NULL, a path, or "-" */
  double check, periods;
} nnm_param_args;

/* Builds the NNM, prints the summary (to `out`), writes the JSON and runs the check order by
 * order; returns a library status (the context holds the message). */
int nnm_param_command(jn_ctx *ctx, const nnm_param_args *a, const jn_mech *m, FILE *out);

/* The check's heading, for both methods (`how` the residual is measured: "" or a note in
 * parentheses after the disc), and its last line: order K against the linear mode. */
void nnm_check_heading(FILE *f, const jn_mech *m, double amp, double periods, const char *how);
void nnm_check_gain(FILE *f, int order, double r1, double r, double d1, double d);

#endif
