/* Shared pieces of the jounce program: the error line and exit statuses, the model options
 * every command takes, initial conditions, and output files that appear under their final
 * name only when complete. */
#ifndef JOUNCE_CLI_H
#define JOUNCE_CLI_H

#include <stdio.h>

#include "jounce/jounce.h"

/* Exit statuses, as documented in `jounce --help` and docs/errors.md. */
enum { EXIT_OK = 0, EXIT_OTHER = 1, EXIT_INPUT = 2, EXIT_SOLVER = 3, EXIT_SIGNAL = 130 };

/* Prints "jounce: error: <message>" to stderr and returns the exit status for `status`. */
int cli_fail_status(int status, const char *msg);
int cli_fail(jn_ctx *ctx); /* the context's message and status */
int cli_usage_error(const char *cmd, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Options common to the model commands, collected by cli_model_opt. */
typedef struct {
  const char *model;
  const char **sets;
  int n_sets;
  const char **ics;
  int n_ics;
  int linearized;
} cli_model_args;

void cli_model_args_free(cli_model_args *a);
/* Appends an argument to a growable list; returns 0, or -1 when out of memory. */
int cli_push(const char ***list, int *n, const char *arg);
int cli_load_model(jn_ctx *ctx, const cli_model_args *a, jn_model **out);
/* Fills y0 (zeros, then --ic name=value, with mm/cm/deg suffixes) for system `sys`. */
int cli_initial_state(jn_ctx *ctx, const jn_system *sys, const cli_model_args *a, double *y0);
/* "cvode-bdf-klu, cvode-bdf-dense, ...": every integrator name, for messages. */
const char *cli_integrator_list(void);
/* A number option: the value must parse, be finite and lie in [lo, hi]. */
int cli_number(const char *opt, const char *arg, double lo, double hi, double *out);

/* An output file written under a temporary name and renamed at commit. A run that fails, or
 * is stopped by SIGINT or SIGTERM, never leaves a file under the final name. */
typedef struct cli_out cli_out;
cli_out *cli_out_open(jn_ctx *ctx, const char *path);
FILE *cli_out_file(cli_out *o);
int cli_out_commit(jn_ctx *ctx, cli_out *o); /* flush, check, rename; frees o */
void cli_out_abort(cli_out *o);              /* removes the temporary; frees o; NULL ok */
void cli_install_signal_handlers(void);

/* CSV rows as every command writes them: t,<states>,mode and t,guard,direction,from,to. */
void cli_csv_header(FILE *f, const jn_system_desc *d);
void cli_csv_row(FILE *f, double t, const double *y, int n, int branch);
void cli_csv_event(FILE *f, double t, const char *guard, int dir, int from, int to);

int cmd_simulate(int argc, char **argv);
int cmd_demo(int argc, char **argv);

#endif
