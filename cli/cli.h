/* Shared pieces of the jounce program: the error line and exit statuses, the model options
 * every command takes, initial conditions, and output files that appear under their final
 * name only when complete. */
#ifndef JOUNCE_CLI_H
#define JOUNCE_CLI_H

#include <getopt.h>
#include <stdio.h>

#include "jounce/jounce.h"

/* Exit statuses, as documented in `jounce --help` and docs/errors.md. */
enum { EXIT_OK = 0, EXIT_OTHER = 1, EXIT_INPUT = 2, EXIT_SOLVER = 3, EXIT_SIGNAL = 130 };

/* Prints "jounce: error: <message>" to stderr and returns the exit status for `status`. Every
 * error and warning line goes through these: control characters in it (a newline in a file
 * name) are printed as escapes, so that it stays one line. */
int cli_fail_status(int status, const char *msg);
int cli_fail(jn_ctx *ctx); /* the context's message and status */
#if defined(__GNUC__)
#define CLI_PRINTF(i, j) __attribute__((format(printf, i, j)))
#else
#define CLI_PRINTF(i, j)
#endif
int cli_usage_error(const char *cmd, const char *fmt, ...) CLI_PRINTF(2, 3);
void cli_error(const char *fmt, ...) CLI_PRINTF(1, 2);   /* "jounce: error: ..." */
void cli_warning(const char *fmt, ...) CLI_PRINTF(1, 2); /* "jounce: warning: ..." */

/* The bound on what one run writes: at most max_rows rows on the output grid t0, t0 + dt, ...,
 * t_end (CLI_MAX_ROWS unless --max-rows), refused before anything runs (exit 2, with the
 * number it would write); dt = 0 (no grid) passes. */
#define CLI_MAX_ROWS 1e7
int cli_check_rows(const char *cmd, double t0, double t_end, double dt, double max_rows);
int cli_max_rows_opt(const char *arg, double *out); /* parses --max-rows N */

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
/* Fills y0 (zeros, then --ic name=value) for system `sys` of `model`; a value is SI or has a
 * unit of its state: m, mm, cm for a length, rad, deg for an angle, m/s, mm/s, cm/s or
 * rad/s, deg/s for their velocities. */
int cli_initial_state(jn_ctx *ctx, const jn_model *model, const jn_system *sys,
                      const cli_model_args *a, double *y0);
/* The number `text` as a quantity of `unit`, in SI; otherwise a JN_ERR_INPUT that names the
 * option (`what`, e.g. "--amp 3deg"), what the number is for (`subject`, e.g. "z") and what
 * is allowed. */
int cli_quantity(jn_ctx *ctx, const char *what, const char *subject, const char *text, jn_unit unit,
                 double *out);
/* The amplitude `text` of option `opt` for master coordinate `master` of `model`. */
int cli_amplitude(jn_ctx *ctx, const char *opt, const char *text, const jn_model *model, int master,
                  double *out);
/* "cvode-bdf-klu, cvode-bdf-dense, ...": every integrator name, for messages. */
const char *cli_integrator_list(void);
/* A number option: the value must parse, be finite and lie in [lo, hi]. */
int cli_number(const char *opt, const char *arg, double lo, double hi, double *out);

/* An output file (cli/output.c). `-`, or the file that already is stdout, is written on
 * stdout; a character device or a FIFO in place; anything else (a regular file, a link to
 * one, a new name) under a temporary name beside the link's target, renamed over it at
 * commit. The file a commit replaced is kept until the command ends: cli_finish() drops it
 * when the command succeeded and otherwise puts every output of the run back as it was (as
 * does a fatal signal), so that the outputs of a run appear together or not at all. */
typedef struct cli_out cli_out;
cli_out *cli_out_open(jn_ctx *ctx, const char *path);
FILE *cli_out_file(cli_out *o);
int cli_out_commit(jn_ctx *ctx, cli_out *o); /* flush, check, rename; frees o */
void cli_out_abort(cli_out *o);              /* removes the temporary; frees o; NULL ok */
/* 1 when `path` is written through a temporary and a rename (a regular file or a new name),
 * 0 for stdout, a device, a FIFO: a sweep keeps its journal only beside such a file. */
int cli_output_is_file(const char *path);
void cli_install_signal_handlers(void);
void cli_guard_std_streams(void); /* a closed 0, 1 or 2 is never reused for a file */
/* The end of every command: checks that stdout was written (exit 1 if not), then keeps or
 * undoes the run's outputs by the final status. Returns the final status. */
int cli_finish(int rc);

/* The files one command names, checked before anything runs (cli_files_check, exit 2): no
 * two outputs and no output and input may be the same file (same device and inode, or the
 * same resolved path for a file not yet there; stdout counts, a character device such as
 * /dev/null does not), and no output may be a directory or a socket. */
#define CLI_MAX_FILES 16
enum { CLI_FILE_OUTPUT, CLI_FILE_INPUT, CLI_FILE_RESULT };
typedef struct {
  int n;
  struct {
    char label[96], path[4096];
    int role;
  } f[CLI_MAX_FILES];
} cli_files;
void cli_files_output(cli_files *fs, const char *opt, const char *path); /* NULL: none */
void cli_files_result(cli_files *fs, const char *opt);  /* the command's result on stdout */
void cli_files_model(cli_files *fs, const char *model); /* an input unless a preset */
/* A figure: the image, its script (the image's sibling .gp) and, when given, its data file. */
void cli_files_plot(cli_files *fs, const char *opt, const char *image, const char *data);
/* --out and a --plot whose data is the image's sibling .csv, written beside --out unless it is
 * that very file (compare, settle); an exit status. */
int cli_files_out_and_plot(cli_files *fs, const char *cmd, const char *out, const char *plot);
int cli_files_check(const char *cmd, const cli_files *fs);
/* Where the command's text summary goes: stderr when an output is on stdout, else stdout. */
FILE *cli_files_report(const cli_files *fs);
int cli_same_file(const char *a, const char *b);

/* CSV rows as every command writes them: t,<states>,mode and t,guard,direction,from,to. */
void cli_csv_header(FILE *f, const jn_system_desc *d);
/* The same header over `names`, each followed by its twin NAME<twin> when twin is not NULL
 * (compare's t,x1,x1_lin,...,mode). */
void cli_csv_header_names(FILE *f, int n, const char *const *names, const char *twin);
void cli_csv_row(FILE *f, double t, const double *y, int n, int branch);
/* The same with n_more further columns after mode (--outputs); the column kind_col (-1: none)
 * is the row's kind, written grid (0) or switch (non-zero). */
void cli_csv_header_more(FILE *f, const jn_system_desc *d, int n_more, const char *const *more);
void cli_csv_row_more(FILE *f, double t, const double *y, int n, int branch, int n_more,
                      const double *more, int kind_col);
void cli_csv_event(FILE *f, double t, const char *guard, int dir, int from, int to);
/* For the files of a shape of their own (rom, skeleton, the NNM surface): the numbers of a row
 * after its leading fields, ",v0,v1,...", at `digits` significant digits (the file's
 * precision); and the header fields ",x1,...,x1_dot,..." of the 2 ndof states of `m`, without
 * coordinate `skip` and its velocity (-1: none). */
void cli_csv_values(FILE *f, const double *v, int n, int digits);
void cli_csv_state_names(FILE *f, const jn_mech *m, int skip);
/* A row's leading number, as %.15g (t), without a comma before it. */
void cli_csv_lead(FILE *f, double v);
/* Header fields per coordinate of `m` but `skip`: ",<name><suffix>" for each of the nsuf
 * suffixes in turn (settle's x2,x2_nnm,x2_dot,x2_dot_nnm). */
void cli_csv_coord_names(FILE *f, const jn_mech *m, int skip, int nsuf,
                         const char *const *suffixes);
/* A plain table: a header of n names, rows of n numbers. */
void cli_csv_table_header(FILE *f, int n, const char *const *names);
void cli_csv_table_row(FILE *f, int n, const double *v);

/* Figures (cli/plot.c), the one gnuplot runner. User text reaches a script only through
 * cli_gp_text (a literal: quotes doubled, control characters shown as \n, \xHH) and paths only
 * through cli_gp_data (refused when gnuplot cannot name them), and the terminal sets text
 * noenhanced, so an underscore is an underscore. */
/* "svg", "png" or "pdf" from the image's extension; NULL for anything else. */
const char *cli_plot_format(const char *image);
/* The path beside `image` with its extension replaced by `ext` ("gp", "csv"); -1 if too long. */
int cli_plot_sibling(const char *image, const char *ext, char *buf, size_t size);
/* The extension of the last component of path (after its last dot), or NULL. */
const char *cli_path_extension(const char *path);
/* Option checks before anything runs: EXIT_OK, or a usage error (exit 2) naming `opt` when an
 * image path has a control character or no .svg/.png/.pdf extension (cli_plot_arg), or when
 * a data file a figure reads has a control character (cli_plot_data_arg). NULL paths pass. */
int cli_plot_arg(const char *cmd, const char *opt, const char *path);
int cli_plot_data_arg(const char *cmd, const char *opt, const char *path);
/* --plot with the data file it reads: the checks above, then *out = the image's sibling .csv
 * (in buf) when no --out was given; --out must be a file. EXIT_OK or a usage error. */
int cli_plot_with_data(const char *cmd, const char *plot, const char **out, char *buf, size_t size);
/* `s` as a gnuplot string literal, shown as written. */
void cli_gp_text(FILE *f, const char *s);
/* The data file `data` as a gnuplot file name seen from the image's folder (where gnuplot
 * runs); JN_ERR_INPUT when the name has a control character. */
int cli_gp_data(jn_ctx *ctx, FILE *f, const char *image, const char *data);
/* The legend above each panel (margins fixed, so stacked panels line up). */
void cli_gp_key_outside(FILE *f);
/* Draws `body` (gnuplot commands after the terminal) into `image` (width x height pixels),
 * keeping the script as the image's sibling .gp; both appear only when gnuplot finished
 * within the time limit (JOUNCE_PLOT_TIMEOUT seconds, default 60), exited 0 and wrote a
 * non-empty image (else JN_ERR_IO with the cause, and neither file). */
int cli_gnuplot(jn_ctx *ctx, const char *image, int width, int height, const char *body,
                size_t body_len);

/* The unit a figure draws coordinate `name` in (a state name; `_dot` for a velocity) and the
 * factor from SI: lengths in "m" (and "m/s"), angles in "deg" (and "deg/s") in every figure. */
const char *cli_coord_unit(const jn_model *model, const char *name, double *scale);

/* The tick spacing of a branch axis of a model with n_guards piecewise elements. */
int cli_branch_ticks(int n_guards);

/* Stacked panels of lines over a shared x column, from a CSV data file with one header line,
 * columns named by their header. */
typedef struct {
  const char *column; /* header name in the data file */
  const char *title;  /* legend entry */
  int dashed;
} cli_plot_line;
typedef struct {
  const char *ylabel; /* the quantity and its unit: "z [m]" */
  double scale;       /* what is drawn is the column times scale (180/pi for deg) */
  int n_lines;
  const cli_plot_line *lines;
  int steps; /* 0: lines; k > 0: an integer (a branch) drawn as steps, ticks every k */
} cli_plot_panel;
typedef struct {
  const char *title; /* NULL for none */
  const char *xcolumn, *xlabel;
  int n_panels;
  const cli_plot_panel *panels;
  double xscale; /* the x column times this (0: 1) */
} cli_plot_spec;
/* A panel of a state against its twin column (`name` + suffix: "_lin", "_rom"), dashed, in
 * the state's unit; panel.lines points into the struct. */
typedef struct {
  char label[300], column[300];
  cli_plot_line lines[2];
  cli_plot_panel panel;
} cli_plot_twin_panel;
void cli_plot_twin(const jn_model *model, const char *name, const char *suffix, const char *title,
                   const char *twin_title, cli_plot_twin_panel *tw);
/* Draws `spec` from the CSV file `data` into `image` through cli_gnuplot. */
int cli_plot(jn_ctx *ctx, const char *image, const char *data, const cli_plot_spec *spec);
/* The same on logarithmic axes, x and y (a spectrum). */
int cli_plot_loglog(jn_ctx *ctx, const char *image, const char *data, const cli_plot_spec *spec);
/* A heat map of column z over the grid of columns x and y (rows whose status column is not
 * "ok" are left blank), for sweeps over two keys; labels default to the column names; cells
 * whose mark_column is 0 are marked (a ring) and named mark_title in the legend. */
typedef struct {
  const char *title, *xcolumn, *ycolumn, *zcolumn;
  const char *xlabel, *ylabel, *zlabel;
  const char *mark_column, *mark_title;
  double xscale, yscale, zscale; /* the columns times these (0: 1) */
} cli_heatmap_spec;
/* The axis label of a sweep column (an input key or a result) with its quantity and unit,
 * and the factor from the file's SI value; `model` (may be NULL) and `master` (the NNM's
 * master coordinate, NULL if unknown) decide the units of coordinates. */
void cli_sweep_label(const jn_model *model, const char *master, const char *col, char *buf,
                     size_t size, double *scale);
int cli_plot_heatmap(jn_ctx *ctx, const char *image, const char *data,
                     const cli_heatmap_spec *spec);

/* The run warnings (jn_sim_warning: what a run's own diagnostics show to be wrong with an
 * answer that came out), one way for every command that integrates: cli_warn_sim prints each
 * as one "jounce: warning: [WHO: ]TEXT" line, cli_json_warnings appends the same texts to a
 * JSON array. `who` names the run when a command has several ("full model"); NULL for none. */
struct cJSON;
void cli_warn_sim(const jn_sim *sim, const char *who);
void cli_json_warnings(struct cJSON *array, const jn_sim *sim, const char *who);

/* Writes `root` (then freed) as indented JSON to `path`, or to stdout when path is "-";
 * through cli_out, so a failed write leaves no file. */
int cli_write_json(jn_ctx *ctx, const char *path, struct cJSON *root);
/* The JSON object of one degree of an NNM series: degree, rcond, resonance, resonance_nnm,
 * warn. */
struct cJSON *cli_json_degree(int degree, const jn_nnm_order_info *info);

/* ---- the command layer (cli/command.c) ---------------------------------------------------- */

/* Integer options: the value must be a whole number (1.5 is refused, 1e3 is 1000) in [lo, hi]. */
int cli_int(const char *opt, const char *arg, long lo, long hi, long *out);
int cli_int_opt(const char *opt, const char *arg, int lo, int hi, int *out);

/* The groups of shared options a command takes. */
enum {
  CLI_G_MODEL = 1u << 0,         /* --model M (required), --set S.K=V ... */
  CLI_G_LINEARIZED = 1u << 1,    /* --linearized */
  CLI_G_IC = 1u << 2,            /* --ic NAME=VALUE ... */
  CLI_G_T0 = 1u << 3,            /* --t0 T (else the run starts at 0) */
  CLI_G_GRID = 1u << 4,          /* --t-end T, --dt-out H, --max-rows N */
  CLI_G_TEND_REQUIRED = 1u << 5, /* ... and --t-end must be given */
  CLI_G_INTEGRATOR = 1u << 6,    /* --integrator I, --rtol R, --atol A */
  CLI_G_SOLVER = 1u << 7,        /* --h-fixed, --max-steps, --zeno-events, --zeno-window */
  CLI_G_OUT = 1u << 8,           /* --out FILE */
  CLI_G_PLOT = 1u << 9,          /* --plot FILE.svg|png|pdf */
  CLI_G_JSON = 1u << 10,         /* --json [FILE] (stdout without FILE or with '-') */
  CLI_G_NNM = 1u << 11,          /* --nnm J (1 .. 1000), --order K (1 .. JN_NNM_MAX_ORDER) */
  CLI_G_MASTER = 1u << 12,       /* --master NAME */
  CLI_G_AMP = 1u << 13,          /* --amp A, read by the command's cli_amp_rule */
  CLI_G_PLOT_VARS = 1u << 14,    /* --plot-vars NAME (what the figure draws) */
  CLI_G_CASES = 1u << 15         /* --threads N (1 .. 1024), --quiet, --timing (the sweeps) */
};
#define CLI_G_RUN (CLI_G_GRID | CLI_G_INTEGRATOR)

/* What the shared options give; every command's arguments struct begins with one. */
typedef struct {
  cli_model_args m;
  jn_sim_opts sim;               /* t0, t_end, dt_out, integrator, tolerances, solver limits */
  const char *out, *plot, *json; /* json "-": stdout */
  double max_rows;
  int t_end_given, dt_out_given;
  /* the mode options: the command's defaults (set by its defaults()) until given */
  int nnm, order, nnm_given, order_given;
  const char *master, *plot_vars;
  const char *amp_text, *amp_opt; /* --amp as given (NULL: not given) and the option's name */
  double amp;
  int threads, quiet, timing;
  cli_files files; /* the model and --json are added by the skeleton; the rest by check() */
  FILE *report;    /* the text report: stdout, or stderr when an output is on stdout */
} cli_common;
void cli_common_init(cli_common *c); /* the library's defaults, CLI_MAX_ROWS, stdout */

/* What --amp A (CLI_G_AMP) takes differs by command: an amplitude that the master's unit
 * (cli_amplitude) checks later, or a plain number in the master's SI unit. */
typedef struct {
  double lo, hi;      /* A in [lo, hi] */
  int units;          /* 1: SI or with mm, cm, deg, never 0; 0: a plain number (cli_number) */
  const char *expect; /* units: the error line's text after "--amp TEXT: " */
} cli_amp_rule;
/* Reads --amp (or the command's other spelling `opt`) into c->amp, c->amp_text, c->amp_opt. */
int cli_amp_opt(const char *cmd, const cli_amp_rule *rule, cli_common *c, const char *opt,
                const char *arg);

/* A command: its help, its groups, its own options (codes from CLI_OWN) and their handler,
 * the checks across options once all are read (declaring its files in files), and the body,
 * which gets the context and the model (NULL without CLI_G_MODEL) and returns a JN_ status
 * with the message in the context (or an exit status > 0 whose error line it printed). */
#define CLI_OWN 1000
typedef struct {
  const char *name, *help;
  unsigned groups;
  const struct option *own;                          /* {0} terminated; NULL for none */
  int (*opt)(void *args, int code, const char *arg); /* an exit status */
  int (*check)(void *args);                          /* an exit status; NULL for none */
  int (*body)(jn_ctx *ctx, const jn_model *model, void *args);
  void (*defaults)(void *args); /* the command's own defaults; NULL for none */
  void (*release)(void *args);  /* frees what its options allocated, in every case; NULL ok */
  const cli_amp_rule *amp;      /* with CLI_G_AMP: how --amp is read */
} cli_command;
/* Sets `args` (size bytes, beginning with a cli_common) to the defaults, parses, checks,
 * refuses colliding files and too many rows, creates the context and loads the model, runs
 * the body and frees what it made: the whole life of a command. Returns the exit status. */
int cli_command_main(const cli_command *cmd, void *args, size_t size, int argc, char **argv);
/* The table of command FN and FN itself, int FN(int argc, char **argv), which runs it on an
 * arguments struct of type TYPE: CLI_COMMAND(cmd_x, x_args, .name = "x", ...); with the fields
 * of the cli_command after TYPE. The table is declared first so that the entry point, above
 * its initialiser, can name it: every command's tail is then this one line. */
#define CLI_COMMAND(FN, TYPE, ...)                                                                 \
  static const cli_command FN##_table;                                                             \
  int FN(int argc, char **argv) {                                                                  \
    TYPE a;                                                                                        \
    return cli_command_main(&FN##_table, &a, sizeof a, argc, argv);                                \
  }                                                                                                \
  static const cli_command FN##_table = {__VA_ARGS__}

int cmd_simulate(int argc, char **argv);
int cmd_demo(int argc, char **argv);
int cmd_sweep(int argc, char **argv);
int cmd_compare(int argc, char **argv);
int cmd_modes(int argc, char **argv);    /* cli/modes.c */
int cmd_nnm(int argc, char **argv);      /* cli/nnm.c */
int cmd_rom(int argc, char **argv);      /* cli/rom.c */
int cmd_skeleton(int argc, char **argv); /* cli/skeleton.c */
int cmd_settle(int argc, char **argv);   /* cli/settle.c */
int cmd_frc(int argc, char **argv);      /* cli/frc.c */
int cmd_ride(int argc, char **argv);     /* cli/ride.c */

#endif
