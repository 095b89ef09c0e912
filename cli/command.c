/* The command layer: the options the commands share (the model, the initial state, the run's
 * time grid, the integrator and its tolerances, the output file, the figure and the JSON, the
 * mode, its order, master and amplitude, what a figure draws, how a sweep runs its cases),
 * declared and parsed once; one parser for integers and one for numbers; and one command
 * skeleton that parses, checks the files the command names, owns the context and the model,
 * runs the command's body and cleans up. A command declares its own options and a handler
 * for them; the rest is here, so that an option means the same thing, with the same name and
 * the same range, in every command. */
#include "cli/cli.h"

#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

enum {
  O_MODEL = 256,
  O_SET,
  O_LIN,
  O_IC,
  O_T0,
  O_TEND,
  O_DT,
  O_MAXROWS,
  O_INT,
  O_RTOL,
  O_ATOL,
  O_HFIXED,
  O_MAXSTEPS,
  O_ZENO_N,
  O_ZENO_W,
  O_OUT,
  O_PLOT,
  O_JSON,
  O_NNM,
  O_ORDER,
  O_MASTER,
  O_AMP,
  O_PLOT_VARS,
  O_THREADS,
  O_QUIET,
  O_TIMING,
  O_HELP
};

/* The shared options by group; a command takes the groups it names. */
static const struct {
  unsigned group;
  struct option opt;
} shared[] = {
    {CLI_G_MODEL, {"model", required_argument, 0, O_MODEL}},
    {CLI_G_MODEL, {"set", required_argument, 0, O_SET}},
    {CLI_G_LINEARIZED, {"linearized", no_argument, 0, O_LIN}},
    {CLI_G_IC, {"ic", required_argument, 0, O_IC}},
    {CLI_G_T0, {"t0", required_argument, 0, O_T0}},
    {CLI_G_GRID, {"t-end", required_argument, 0, O_TEND}},
    {CLI_G_GRID, {"dt-out", required_argument, 0, O_DT}},
    {CLI_G_GRID, {"max-rows", required_argument, 0, O_MAXROWS}},
    {CLI_G_INTEGRATOR, {"integrator", required_argument, 0, O_INT}},
    {CLI_G_INTEGRATOR, {"rtol", required_argument, 0, O_RTOL}},
    {CLI_G_INTEGRATOR, {"atol", required_argument, 0, O_ATOL}},
    {CLI_G_SOLVER, {"h-fixed", required_argument, 0, O_HFIXED}},
    {CLI_G_SOLVER, {"max-steps", required_argument, 0, O_MAXSTEPS}},
    {CLI_G_SOLVER, {"zeno-events", required_argument, 0, O_ZENO_N}},
    {CLI_G_SOLVER, {"zeno-window", required_argument, 0, O_ZENO_W}},
    {CLI_G_OUT, {"out", required_argument, 0, O_OUT}},
    {CLI_G_PLOT, {"plot", required_argument, 0, O_PLOT}},
    {CLI_G_JSON, {"json", optional_argument, 0, O_JSON}},
    {CLI_G_NNM, {"nnm", required_argument, 0, O_NNM}},
    {CLI_G_NNM, {"order", required_argument, 0, O_ORDER}},
    {CLI_G_MASTER, {"master", required_argument, 0, O_MASTER}},
    {CLI_G_AMP, {"amp", required_argument, 0, O_AMP}},
    {CLI_G_PLOT_VARS, {"plot-vars", required_argument, 0, O_PLOT_VARS}},
    {CLI_G_CASES, {"threads", required_argument, 0, O_THREADS}},
    {CLI_G_CASES, {"quiet", no_argument, 0, O_QUIET}},
    {CLI_G_CASES, {"timing", no_argument, 0, O_TIMING}},
};

int cli_int(const char *opt, const char *arg, long lo, long hi, long *out) {
  double v;
  int rc = cli_number(opt, arg, (double)lo, (double)hi, &v);
  if (rc == EXIT_OK && v != floor(v)) {
    cli_error("%s %s: not an integer", opt, arg);
    rc = EXIT_INPUT;
  }
  if (rc == EXIT_OK) *out = (long)v;
  return rc;
}

int cli_int_opt(const char *opt, const char *arg, int lo, int hi, int *out) {
  long v;
  int rc = cli_int(opt, arg, lo, hi, &v);
  if (rc == EXIT_OK) *out = (int)v;
  return rc;
}

int cli_amp_opt(const char *cmd, const cli_amp_rule *rule, cli_common *c, const char *opt,
                const char *arg) {
  double v;
  c->amp_opt = opt;
  c->amp_text = arg;
  if (!rule->units) return cli_number(opt, arg, rule->lo, rule->hi, &c->amp);
  if (jn_parse_quantity(arg, &v) != JN_OK || v == 0.0 || !(v >= rule->lo && v <= rule->hi))
    return cli_usage_error(cmd, "%s %s: %s", opt, arg, rule->expect);
  c->amp = v;
  return EXIT_OK;
}

static int shared_opt(const cli_command *cmd, cli_common *c, int code, const char *arg) {
  long n = 0;
  int rc = EXIT_OK;
  switch (code) {
  case O_MODEL: c->m.model = arg; break;
  case O_SET: return cli_push(&c->m.sets, &c->m.n_sets, arg) ? EXIT_OTHER : EXIT_OK;
  case O_LIN: c->m.linearized = 1; break;
  case O_IC: return cli_push(&c->m.ics, &c->m.n_ics, arg) ? EXIT_OTHER : EXIT_OK;
  case O_T0: return cli_number("--t0", arg, -1e12, 1e12, &c->sim.t0);
  case O_TEND: c->t_end_given = 1; return cli_number("--t-end", arg, -1e12, 1e12, &c->sim.t_end);
  case O_DT: c->dt_out_given = 1; return cli_number("--dt-out", arg, 0, 1e12, &c->sim.dt_out);
  case O_MAXROWS: return cli_max_rows_opt(arg, &c->max_rows);
  case O_INT:
    if (jn_integrator_from_name(arg, &c->sim.integrator) != JN_OK)
      rc = cli_usage_error(cmd->name, "--integrator %s: unknown; allowed: %s", arg,
                           cli_integrator_list());
    break;
  case O_RTOL: return cli_number("--rtol", arg, 1e-14, 0.1, &c->sim.rtol);
  case O_ATOL: return cli_number("--atol", arg, 1e-300, 1.0, &c->sim.atol);
  case O_HFIXED: return cli_number("--h-fixed", arg, 1e-12, 1e12, &c->sim.h_fixed);
  case O_MAXSTEPS:
    rc = cli_int("--max-steps", arg, 1, 1000000000000L, &n);
    c->sim.max_steps = n;
    break;
  case O_ZENO_N: return cli_int_opt("--zeno-events", arg, 1, 1000000000, &c->sim.zeno_events);
  case O_ZENO_W: return cli_number("--zeno-window", arg, 0, 1e12, &c->sim.zeno_window);
  case O_OUT: c->out = arg; break;
  case O_PLOT: c->plot = arg; return cli_plot_arg(cmd->name, "--plot", arg);
  case O_JSON: c->json = arg; break;
  case O_NNM: c->nnm_given = 1; return cli_int_opt("--nnm", arg, 1, 1000, &c->nnm);
  case O_ORDER:
    c->order_given = 1;
    return cli_int_opt("--order", arg, 1, JN_NNM_MAX_ORDER, &c->order);
  case O_MASTER: c->master = arg; break;
  case O_AMP: return cli_amp_opt(cmd->name, cmd->amp, c, "--amp", arg);
  case O_PLOT_VARS: c->plot_vars = arg; break;
  case O_THREADS: return cli_int_opt("--threads", arg, 1, 1024, &c->threads);
  case O_QUIET: c->quiet = 1; break;
  case O_TIMING: c->timing = 1; break;
  default: rc = EXIT_OTHER;
  }
  return rc;
}

/* Parses argv into the command's arguments: the shared groups here, the command's own options
 * through its handler. Returns an exit status, or -1 after --help. */
static int parse(const cli_command *cmd, cli_common *c, void *args, int argc, char **argv) {
  size_t n_shared = sizeof shared / sizeof shared[0], n_own = 0, n = 0;
  while (cmd->own && cmd->own[n_own].name)
    n_own++;
  struct option *lo = calloc(n_shared + n_own + 2, sizeof *lo);
  if (!lo) return cli_fail_status(JN_ERR_NOMEM, "out of memory");
  for (size_t i = 0; i < n_shared; i++)
    if (cmd->groups & shared[i].group) lo[n++] = shared[i].opt;
  for (size_t i = 0; i < n_own; i++)
    lo[n++] = cmd->own[i];
  lo[n++] = (struct option){"help", no_argument, 0, O_HELP};
  int code, rc = EXIT_OK;
  opterr = 0;
  optind = 1;
  while (rc == EXIT_OK && (code = getopt_long(argc, argv, "h", lo, NULL)) != -1) {
    if (code == O_HELP || code == 'h') {
      rc = fputs(cmd->help, stdout) < 0 ? EXIT_OTHER : -1;
    } else if (code == O_JSON && !optarg) {
      /* --json [FILE]: a following word that is not an option is the file */
      const char *next = optind < argc ? argv[optind] : NULL;
      int file = next && (next[0] != '-' || strcmp(next, "-") == 0);
      rc = shared_opt(cmd, c, code, file ? argv[optind++] : "-");
    } else if (code >= CLI_OWN) {
      rc = cmd->opt(args, code, optarg);
    } else if (code >= O_MODEL && code < O_HELP) {
      rc = shared_opt(cmd, c, code, optarg);
    } else {
      rc = cli_usage_error(cmd->name, "unknown or incomplete option '%s'", argv[optind - 1]);
    }
  }
  free(lo);
  if (rc != EXIT_OK) return rc;
  if (optind < argc) return cli_usage_error(cmd->name, "unexpected argument '%s'", argv[optind]);
  if ((cmd->groups & CLI_G_MODEL) && !c->m.model)
    return cli_usage_error(cmd->name, "--model is required");
  if ((cmd->groups & CLI_G_TEND_REQUIRED) && !c->t_end_given)
    return cli_usage_error(cmd->name, "--t-end is required");
  if ((cmd->groups & CLI_G_T0) && c->t_end_given && !(c->sim.t_end > c->sim.t0))
    return cli_usage_error(cmd->name, "--t-end %g must be after --t0 %g", c->sim.t_end, c->sim.t0);
  if (!(cmd->groups & CLI_G_T0) && c->t_end_given && !(c->sim.t_end > 0))
    return cli_usage_error(cmd->name, "--t-end %g must be after the start, 0", c->sim.t_end);
  return EXIT_OK;
}

void cli_common_init(cli_common *c) {
  memset(c, 0, sizeof *c);
  jn_sim_opts_default(&c->sim);
  c->max_rows = CLI_MAX_ROWS;
  c->order = JN_NNM_DEFAULT_ORDER;
  c->report = stdout;
}

int cli_command_main(const cli_command *cmd, void *args, size_t size, int argc, char **argv) {
  cli_common *c = args; /* every command's arguments begin with the shared ones */
  jn_ctx *ctx = NULL;
  jn_model *model = NULL;
  memset(args, 0, size);
  cli_common_init(c);
  if (cmd->defaults) cmd->defaults(args);
  int rc = parse(cmd, c, args, argc, argv);
  if (rc == EXIT_OK) { /* the model and the JSON first, the command's own files after them */
    cli_files_model(&c->files, c->m.model);
    cli_files_output(&c->files, "--json", c->json); /* "-": the text report moves to stderr */
  }
  if (rc == EXIT_OK && cmd->check) rc = cmd->check(args);
  if (rc == EXIT_OK && (cmd->groups & CLI_G_GRID) && c->t_end_given)
    rc = cli_check_rows(cmd->name, c->sim.t0, c->sim.t_end, c->sim.dt_out, c->max_rows);
  if (rc == EXIT_OK) {
    rc = cli_files_check(cmd->name, &c->files);
    c->report = cli_files_report(&c->files);
  }
  if (rc == EXIT_OK && !(ctx = jn_ctx_create(NULL)))
    rc = cli_fail_status(JN_ERR_NOMEM, "out of memory");
  if (rc == EXIT_OK) {
    int status = (cmd->groups & CLI_G_MODEL) ? cli_load_model(ctx, &c->m, &model) : JN_OK;
    if (status == JN_OK) status = cmd->body(ctx, model, args);
    if (status > 0)
      rc = status; /* already reported */
    else if (status != JN_OK)
      rc = cli_fail(ctx);
  }
  jn_model_free(model);
  jn_ctx_free(ctx);
  if (cmd->release) cmd->release(args);
  cli_model_args_free(&c->m);
  return rc < 0 ? EXIT_OK : rc;
}
