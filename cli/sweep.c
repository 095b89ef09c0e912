/* `jounce sweep`: families of runs. The command parses its options into a sweep (cli/sweep.h)
 * and runs it through sweep_execute, the entry that jounce settle --sweep calls too: the job's
 * header from a first case, the cases on OpenMP threads or MPI ranks (cli/sweep_mpi.c), each
 * finished case flushed to a journal beside the results file (cli/sweep_store.c) so that a
 * killed sweep started again skips what it finished, the results file written in case order
 * at the end, under a temporary name, byte-identical whatever the parallelism, and the
 * figure. */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/sweep.h"

static const char sweep_help[] =
    "usage: jounce sweep --job JOB --model M [--sweep KEY=FROM:TO:N | --sweep KEY=v1,v2,...]...\n"
    "                    [--random KEY=normal:MEAN:SD | KEY=uniform:LO:HI --samples N --seed S]\n"
    "                    --out results.csv [options]\n"
    "\n"
    "Runs JOB for every case and writes one row per case, in case order.\n"
    "\n"
    "  --job JOB           simulate, settle, ride, transmissibility, skeleton, nnm\n"
    "  --model M           a preset or FILE.ini; --set, --ic, --linearized apply to every case\n"
    "  --sweep KEY=...     a grid: FROM:TO:N (N points, ends included) or a list v1,v2,...\n"
    "                      KEY is set.SECTION.KEY (a model value), ic.NAME (an initial state,\n"
    "                      SI) or a job parameter (amp, speed)\n"
    "  --random KEY=DIST   normal:MEAN:SD or uniform:LO:HI, drawn per sample\n"
    "  --samples N         random samples per grid point (default 1); --seed S (default 1)\n"
    "  --t-end T           end time, s (required, except by transmissibility, skeleton, nnm);\n"
    "                      --t0 T start\n"
    "  --rtol R --atol A   tolerances (default 1e-10, 1e-12)\n"
    "  --integrator I      as in simulate (default auto)\n"
    "  --dt-out H          output grid of each run, s (default 1e-3)\n"
    "  --max-rows N        refuse a grid (--t-end / --dt-out) of more than N points per case\n"
    "                      (default 1e7)\n"
    "  --amp A             the job parameter amp for every case: settle's master amplitude,\n"
    "                      the skeleton's end, nnm's --check; SI (default 0.05)\n"
    "  --road SPEC, --speed V   every case drives over this road (as in simulate; the model's\n"
    "                      [road] without --road); --sweep speed=... sweeps the speed (m/s)\n"
    "  --nnm J, --order K, --tol T, --branch B   settle's parameters, as in jounce settle\n"
    "                      (defaults 1, 7, 1e-3, the lowest self-consistent branch), and\n"
    "                      the skeleton's (no B) and nnm's (B default 0); B of any width\n"
    "  --threads N         OpenMP threads (default: all cores)\n"
    "  --timing            add a wall_time column (then files differ from run to run)\n"
    "  --quiet             no progress line (it is shown only when stderr is a terminal)\n"
    "  --out FILE          results CSV: case,<keys>,status,<results>,error; simulate's\n"
    "                      results: events, final_state_norm (2-norm of the whole state at\n"
    "                      t_end, SI), max_abs_<coordinate> (m or rad), steps, wall_time (s);\n"
    "                      settle's: initial_branch, n_consistent, n_switches, first_switch_t,\n"
    "                      first_tau, mean_tau (s; a null tau is empty), n_settled,\n"
    "                      delta_after_first_switch, max_relative_residual, reliable (0 or 1),\n"
    "                      warnings; ride's (jounce ride at the body's centre): aw, rms, vdv, "
    "peak,\n"
    "                      crest (m/s^2, m/s^1.75), max_working_space (m, over the suspensions),\n"
    "                      max_load_ratio, max_off_fraction (over the tyres); skeleton's:\n"
    "                      f_linear_hz, f_hz (at amp), relative_shift, floquet_max, n_unstable;\n"
    "                      nnm's: frequency_hz, zeta, master, residual, drift, max_delta; a\n"
    "                      sweep whose cases warned ends with a warning naming them\n"
    "  --plot FILE         a figure of the results (svg, png, pdf; script kept as FILE.gp):\n"
    "                      a heat map over two swept keys, a curve over one\n"
    "  --plot-vars COL     the result column drawn (default: final_state_norm for simulate,\n"
    "                      mean_tau for settle, aw for ride, f_hz for skeleton, residual for\n"
    "                      nnm; the old spelling --plot-value still "
    "works)\n"
    "  --json [FILE]       the summary (job, cases, failed, the cases that warned) as one JSON\n"
    "                      object, on stdout or into FILE, once the results file is written\n"
    "\n"
    "Each finished case is flushed to FILE.journal; run the same command again after an\n"
    "interruption and the finished cases are skipped. A failed case is recorded with its\n"
    "error and never stops the sweep. Exit status: 0 done (even with failed cases), 2 bad\n"
    "input, 1 other. With -DJOUNCE_MPI=ON: mpirun -n P jounce sweep ... spreads the cases.\n";

enum { O_JOB = CLI_OWN, O_SWEEP, O_RANDOM, O_SAMPLES, O_SEED, O_TOL, O_BRANCH, O_PLOTVAL };

/* jounce sweep on the command layer: the shared options (model, --ic, the grid, the
 * integrator, --out, --plot) come in c and are handed to the sweep's own arguments. */
typedef struct {
  cli_common c;
  sweep_args s;
} sweep_cli;

static const struct option own_options[] = {
    {"job", required_argument, 0, O_JOB},
    {"sweep", required_argument, 0, O_SWEEP},
    {"random", required_argument, 0, O_RANDOM},
    {"samples", required_argument, 0, O_SAMPLES},
    {"seed", required_argument, 0, O_SEED},
    {"tol", required_argument, 0, O_TOL},
    {"branch", required_argument, 0, O_BRANCH},
    {"plot-value", required_argument, 0, O_PLOTVAL}, /* old: --plot-vars */
    {0, 0, 0, 0}};

/* --amp: the settle job's amplitude, a number in the master's SI unit */
static const cli_amp_rule sweep_amp = {-1e3, 1e3, 0, NULL};

static int own_option(void *args, int c, const char *optarg) {
  sweep_args *a = &((sweep_cli *)args)->s;
  int rc = EXIT_OK;
  double v;
  switch (c) {
  case O_JOB: a->job = optarg; break;
  case O_SWEEP:
  case O_RANDOM: rc = sweep_add_axis(a, optarg, c == O_RANDOM); break;
  case O_SAMPLES: rc = cli_int("--samples", optarg, 1, 1000000000L, &a->samples); break;
  case O_SEED:
    rc = cli_number("--seed", optarg, 0, 9007199254740992.0, &v);
    if (rc == EXIT_OK && v != floor(v))
      rc = cli_usage_error("sweep", "--seed %s: not an integer", optarg);
    a->seed = (unsigned long long)v;
    break;
  case O_PLOTVAL: ((sweep_cli *)args)->c.plot_vars = optarg; break;
  case O_TOL: rc = cli_number("--tol", optarg, 1e-14, 1, &a->tol); break;
  default: a->branch = optarg; break; /* --branch: read against each case's model */
  }
  return rc;
}

static int check(void *args) {
  sweep_cli *x = args;
  sweep_args *a = &x->s;
  a->model = x->c.m.model;
  a->base = x->c.m; /* borrowed: freed by the skeleton, not by sweep_args_free */
  a->opts = x->c.sim;
  a->out = x->c.out;
  a->plot = x->c.plot;
  a->json = x->c.json;
  a->max_rows = x->c.max_rows;
  a->plot_value = x->c.plot_vars;
  a->nnm = x->c.nnm; /* the jobs' parameters: settle's, skeleton's, nnm's */
  a->order = x->c.order;
  a->amp = x->c.amp;
  a->threads = x->c.threads;
  a->quiet = x->c.quiet;
  a->timing = x->c.timing;
  if (!a->job) return cli_usage_error("sweep", "--job is required (%s)", sweep_job_names());
  if (!a->out) return cli_usage_error("sweep", "--out is required");
  /* the transmissibility is exact (no run), the skeleton and nnm jobs set their own spans:
   * they take no time span, every other job needs one */
  const sweep_job *job = sweep_find_job(a->job);
  if (job && job->no_time_span) {
    if (x->c.t_end_given)
      return cli_usage_error("sweep", "--t-end: --job %s %s; drop it", a->job, job->no_time_span);
    a->opts.t_end = a->opts.t0 + 1.0;
    a->opts.dt_out = 0.0;
  } else if (!x->c.t_end_given) {
    return cli_usage_error("sweep", "--t-end is required");
  }
  if (job && job->no_branch && a->branch)
    return cli_usage_error("sweep", "--branch: --job %s takes no branch (%s); drop it", a->job,
                           job->no_branch);
  return sweep_check(a);
}

/* An exit status (> 0: sweep_execute printed its error line). */
static int sweep(jn_ctx *ctx, const jn_model *model, void *args) {
  (void)ctx, (void)model; /* each case loads its own model in its own context */
  return sweep_execute(&((sweep_cli *)args)->s);
}

static void defaults(void *args) {
  sweep_cli *x = args;
  sweep_args_init(&x->s);
  x->c.sim = x->s.opts;
  x->c.road = &x->s.road;
  x->c.nnm = x->s.nnm;
  x->c.order = x->s.order;
  x->c.amp = x->s.amp;
}

static void release(void *args) {
  sweep_args *a = &((sweep_cli *)args)->s;
  memset(&a->base, 0, sizeof a->base);
  sweep_args_free(a);
}

CLI_COMMAND(cmd_sweep, sweep_cli, .name = "sweep", .help = sweep_help,
            .groups = CLI_G_MODEL | CLI_G_LINEARIZED | CLI_G_IC | CLI_G_T0 | CLI_G_RUN | CLI_G_OUT |
                      CLI_G_PLOT | CLI_G_JSON | CLI_G_NNM | CLI_G_AMP | CLI_G_PLOT_VARS |
                      CLI_G_CASES | CLI_G_ROAD,
            .own = own_options, .opt = own_option, .check = check, .body = sweep,
            .defaults = defaults, .release = release, .amp = &sweep_amp);

/* The largest sweep: its rows are held in memory until the file is written. */
#define SWEEP_MAX_CASES 100000000L

void sweep_args_init(sweep_args *a) {
  memset(a, 0, sizeof *a);
  a->cmd = "sweep";
  jn_sim_opts_default(&a->opts);
  a->opts.t_end = 0.0;
  a->samples = 1;
  a->seed = 1;
  a->amp = 0.05;
  a->nnm = 1;
  a->order = 7;
  a->tol = 1e-3;
  a->max_rows = CLI_MAX_ROWS;
}

int sweep_check(sweep_args *a) {
  const char *cmd = a->cmd;
  if (!a->model) return cli_usage_error(cmd, "--model is required");
  if (!(a->opts.t_end > a->opts.t0))
    return cli_usage_error(cmd, "--t-end %g must be after --t0 %g", a->opts.t_end, a->opts.t0);
  /* every case evaluates its grid: the bound on one run's rows bounds each case's time */
  int rc = cli_check_rows(cmd, a->opts.t0, a->opts.t_end, a->opts.dt_out, a->max_rows);
  if (rc != EXIT_OK) return rc;
  int has_random = 0;
  a->n_cases = 1;
  for (int k = 0; k < a->n_axes; k++) {
    has_random |= a->axes[k].random != 0;
    if (!a->axes[k].random) a->n_cases *= a->axes[k].n;
    for (int l = 0; l < k; l++)
      if (strcmp(a->axes[l].key, a->axes[k].key) == 0)
        return cli_usage_error(cmd, "key %s is swept twice", a->axes[k].key);
    if (a->n_cases > SWEEP_MAX_CASES)
      return cli_usage_error(cmd, "more than %ld cases", SWEEP_MAX_CASES);
  }
  int grid_axes = 0;
  for (int k = 0; k < a->n_axes; k++)
    grid_axes += !a->axes[k].random;
  if (a->plot && (cli_plot_arg(cmd, "--plot", a->plot) != EXIT_OK ||
                  cli_plot_data_arg(cmd, "--out", a->out) != EXIT_OK))
    return EXIT_INPUT;
  if (a->plot && (grid_axes < 1 || grid_axes > 2 || has_random))
    return cli_usage_error(cmd, "--plot draws one or two swept grid keys (no --random)");
  if (a->samples > 1 && !has_random)
    return cli_usage_error(cmd, "--samples needs at least one --random key");
  if ((double)a->n_cases * (double)a->samples > (double)SWEEP_MAX_CASES)
    return cli_usage_error(cmd, "more than %ld cases", SWEEP_MAX_CASES);
  if (a->plot && !cli_output_is_file(a->out))
    return cli_usage_error(cmd,
                           "--plot %s: gnuplot reads the results from --out %s, which "
                           "must then be a file",
                           a->plot, a->out);
  char journal[4200];
  snprintf(journal, sizeof journal, "%s.journal", a->out);
  cli_files fs = {0};
  cli_files_model(&fs, a->model);
  cli_files_output(&fs, "--out", a->out);
  if (cli_output_is_file(a->out)) cli_files_output(&fs, "--out's journal", journal);
  cli_files_plot(&fs, "--plot", a->plot, NULL);
  cli_files_output(&fs, "--json", a->json);
  if ((rc = cli_files_check(cmd, &fs)) != EXIT_OK) return rc;
  a->n_cases *= a->samples;
  return EXIT_OK;
}

void sweep_args_free(sweep_args *a) {
  for (int k = 0; k < a->n_axes; k++) {
    free(a->axes[k].key);
    free(a->axes[k].values);
  }
  free(a->axes);
  a->axes = NULL;
  a->n_axes = 0;
  cli_model_args_free(&a->base);
}

/* The figure of a finished sweep: a heat map over two keys, a curve over one. */
static int plot_results(const sweep_args *a, const sweep_job *job) {
  const char *keys[2] = {NULL, NULL};
  int n = 0;
  for (int k = 0; k < a->n_axes; k++)
    if (!a->axes[k].random) keys[n++] = a->axes[k].key;
  const char *z = a->plot_value ? a->plot_value : job->plot_value;
  jn_ctx *ctx = jn_ctx_create(NULL);
  sweep_text title = {0}; /* a model path of any length */
  sweep_text_printf(&title, "jounce sweep --job %s --model %s", a->job, a->model);
  if (!ctx || title.failed) {
    jn_ctx_free(ctx);
    sweep_text_free(&title);
    return cli_fail_status(JN_ERR_NOMEM, "out of memory");
  }
  /* the units of the axes come from the model (its angles) and, for an amplitude, the NNM's
   * master; a model that does not load for the base case leaves them SI */
  jn_model *model = NULL;
  jn_nnm *nn = NULL;
  const char *master = NULL;
  cli_model_args base = a->base;
  base.model = a->model;
  if (cli_load_model(ctx, &base, &model) == JN_OK && strcmp(a->job, "settle") == 0 &&
      jn_nnm_create(ctx, jn_model_mech(model), 0, a->nnm, -1, 1, &nn) == JN_OK) /* the table's */
    master = jn_mech_coord_name(jn_model_mech(model), jn_nnm_master(nn, 0));
  char lx[300], ly[300], lz[300];
  double sx, sy, sz;
  cli_sweep_label(model, master, keys[0], lx, sizeof lx, &sx);
  cli_sweep_label(model, master, z, lz, sizeof lz, &sz);
  int status;
  if (n == 2) {
    cli_sweep_label(model, master, keys[1], ly, sizeof ly, &sy);
    int settle = strcmp(a->job, "settle") == 0;
    cli_heatmap_spec hm = {title.s,
                           keys[0],
                           keys[1],
                           z,
                           lx,
                           ly,
                           lz,
                           settle ? "reliable" : NULL,
                           "series not reliable at the tolerance (reliable = 0)",
                           sx,
                           sy,
                           sz};
    status = cli_plot_heatmap(ctx, a->plot, a->out, &hm);
  } else {
    cli_plot_line line = {z, z, 0};
    cli_plot_panel panel = {lz, sz, 1, &line, 0};
    cli_plot_spec spec = {title.s, keys[0], lx, 1, &panel, sx};
    status = cli_plot(ctx, a->plot, a->out, &spec);
  }
  jn_nnm_free(nn);
  jn_model_free(model);
  int rc = status == JN_OK ? EXIT_OK : cli_fail(ctx);
  sweep_text_free(&title);
  jn_ctx_free(ctx);
  return rc;
}

int sweep_execute(sweep_args *a) {
  const sweep_job *job = sweep_find_job(a->job);
  sweep_text header = {0}, model_ini = {0};
  char err[1024] = "";
  int rc;
  if (!job) {
    rc = cli_usage_error(a->cmd, "--job %s: unknown; available: %s", a->job, sweep_job_names());
  } else if (job->prepare(a, &header, &model_ini, err, sizeof err) != JN_OK) {
    cli_error("%s", err);
    rc = EXIT_INPUT;
  } else if (header.failed || model_ini.failed) {
    rc = cli_fail_status(JN_ERR_NOMEM, "out of memory");
  } else {
    rc = sweep_run_all(a, job, header.s, model_ini.s, a->plot ? plot_results : NULL);
  }
  sweep_text_free(&header);
  sweep_text_free(&model_ini);
  return rc;
}
