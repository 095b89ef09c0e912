/* `jounce sweep`: families of runs. The cases are the Cartesian product of the swept inputs
 * (last axis fastest) times the random samples; each runs in its own context on an OpenMP
 * thread (or an MPI rank, cli/sweep_mpi.c). Every finished case is appended and flushed to a
 * journal beside the results file, so a killed sweep started again with the same arguments
 * skips what it finished; the results file is written in case order at the end, under a
 * temporary name, and is byte-identical whatever the parallelism. */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "cli/sweep.h"
#include "cli/sweep_store.h"

static const char sweep_help[] =
    "usage: jounce sweep --job JOB --model M [--sweep KEY=FROM:TO:N | --sweep KEY=v1,v2,...]...\n"
    "                    [--random KEY=normal:MEAN:SD | KEY=uniform:LO:HI --samples N --seed S]\n"
    "                    --out results.csv [options]\n"
    "\n"
    "Runs JOB for every case and writes one row per case, in case order.\n"
    "\n"
    "  --job JOB           simulate, settle (skeleton, nnm: not yet)\n"
    "  --model M           a preset or FILE.ini; --set, --ic, --linearized apply to every case\n"
    "  --sweep KEY=...     a grid: FROM:TO:N (N points, ends included) or a list v1,v2,...\n"
    "                      KEY is set.SECTION.KEY (a model value), ic.NAME (an initial state,\n"
    "                      SI) or a job parameter (amp)\n"
    "  --random KEY=DIST   normal:MEAN:SD or uniform:LO:HI, drawn per sample\n"
    "  --samples N         random samples per grid point (default 1); --seed S (default 1)\n"
    "  --t-end T           end time, s (required); --t0 T start, s (default 0)\n"
    "  --rtol R --atol A   tolerances (default 1e-10, 1e-12)\n"
    "  --integrator I      as in simulate (default auto)\n"
    "  --dt-out H          output grid of each run, s (default 1e-3)\n"
    "  --max-rows N        refuse a grid (--t-end / --dt-out) of more than N points per case\n"
    "                      (default 1e7)\n"
    "  --amp A             the job parameter amp for every case: settle's master amplitude,\n"
    "                      SI (default 0.05; unused by simulate)\n"
    "  --nnm J, --order K, --tol T, --branch B   settle's parameters, as in jounce settle\n"
    "                      (defaults 1, 7, 1e-3, the lowest self-consistent branch)\n"
    "  --threads N         OpenMP threads (default: all cores)\n"
    "  --timing            add a wall_time column (then files differ from run to run)\n"
    "  --quiet             no progress line (it is shown only when stderr is a terminal)\n"
    "  --out FILE          results CSV: case,<keys>,status,<results>,error; simulate's\n"
    "                      results: events, final_state_norm (2-norm of the whole state at\n"
    "                      t_end, SI), max_abs_<coordinate> (m or rad), steps, wall_time (s);\n"
    "                      settle's: initial_branch, n_consistent, n_switches, first_switch_t,\n"
    "                      first_tau, mean_tau (s; a null tau is empty), n_settled,\n"
    "                      delta_after_first_switch, max_relative_residual, reliable (0 or 1)\n"
    "  --plot FILE         a figure of the results (svg, png, pdf; script kept as FILE.gp):\n"
    "                      a heat map over two swept keys, a curve over one\n"
    "  --plot-value COL    the result column drawn (default: final_state_norm for simulate,\n"
    "                      mean_tau for settle)\n"
    "\n"
    "Each finished case is flushed to FILE.journal; run the same command again after an\n"
    "interruption and the finished cases are skipped. A failed case is recorded with its\n"
    "error and never stops the sweep. Exit status: 0 done (even with failed cases), 2 bad\n"
    "input, 1 other. With -DJOUNCE_MPI=ON: mpirun -n P jounce sweep ... spreads the cases.\n";

/* splitmix64: a tiny, well-mixed generator; seeding it from (seed, sample, axis) makes every
 * draw a pure function of the case, whatever order the cases run in. */
static unsigned long long mix64(unsigned long long x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

static double uniform01(unsigned long long *state) {
  *state = mix64(*state);
  return ((double)(*state >> 11) + 0.5) / 9007199254740992.0;
}

void sweep_case_values(const sweep_args *a, long i, double *values) {
  long sample = i % a->samples, grid = i / a->samples;
  for (int k = a->n_axes - 1; k >= 0; k--) {
    const sweep_axis *ax = &a->axes[k];
    if (ax->random) continue;
    values[k] = ax->values[grid % ax->n];
    grid /= ax->n;
  }
  for (int k = 0; k < a->n_axes; k++) {
    const sweep_axis *ax = &a->axes[k];
    if (!ax->random) continue;
    unsigned long long st = mix64(a->seed ^ mix64((unsigned long long)sample * 131 + (unsigned)k));
    double u1 = uniform01(&st), u2 = uniform01(&st);
    if (ax->random == 1)
      values[k] = ax->a + ax->b * sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
    else
      values[k] = ax->a + (ax->b - ax->a) * u1;
  }
}

int sweep_parse_axis(const char *spec, int random, sweep_axis *ax) {
  const char *eq = strchr(spec, '=');
  memset(ax, 0, sizeof *ax);
  if (!eq || eq == spec || !eq[1]) {
    cli_error("--%s %s: expected KEY=%s", random ? "random" : "sweep", spec,
              random ? "normal:MEAN:SD" : "FROM:TO:N or KEY=v1,v2,...");
    return EXIT_INPUT;
  }
  ax->key = strndup(spec, (size_t)(eq - spec));
  char *body = strdup(eq + 1);
  int rc = EXIT_OK;
  if (!ax->key || !body) rc = EXIT_OTHER;
  if (rc == EXIT_OK && random) {
    char *save = NULL, *dist = strtok_r(body, ":", &save), *p1 = strtok_r(NULL, ":", &save);
    char *p2 = strtok_r(NULL, ":", &save);
    ax->random = dist && strcmp(dist, "normal") == 0    ? 1
                 : dist && strcmp(dist, "uniform") == 0 ? 2
                                                        : 0;
    ax->n = 1;
    if (!ax->random || !p1 || !p2 || strtok_r(NULL, ":", &save) || jn_parse_number(p1, &ax->a) ||
        jn_parse_number(p2, &ax->b) || (ax->random == 1 && !(ax->b >= 0)) ||
        (ax->random == 2 && !(ax->b > ax->a))) {
      cli_error("--random %s: expected KEY=normal:MEAN:SD (SD >= 0) or KEY=uniform:LO:HI (LO < HI)",
                spec);
      rc = EXIT_INPUT;
    }
  } else if (rc == EXIT_OK && strchr(body, ':')) {
    char *save = NULL, *p1 = strtok_r(body, ":", &save), *p2 = strtok_r(NULL, ":", &save);
    char *p3 = strtok_r(NULL, ":", &save);
    double from, to, n;
    if (!p1 || !p2 || !p3 || strtok_r(NULL, ":", &save) || jn_parse_number(p1, &from) ||
        jn_parse_number(p2, &to) || jn_parse_number(p3, &n) || n < 1 || n > 1e7 || n != floor(n) ||
        (n == 1 && from != to)) {
      cli_error("--sweep %s: expected KEY=FROM:TO:N with N a whole number >= 1 (N = 1 needs "
                "FROM = TO)",
                spec);
      rc = EXIT_INPUT;
    } else {
      ax->n = (int)n;
      ax->values = calloc((size_t)ax->n, sizeof *ax->values);
      if (!ax->values) rc = EXIT_OTHER;
      for (int i = 0; rc == EXIT_OK && i < ax->n; i++)
        ax->values[i] = ax->n == 1 ? from : from + (to - from) * i / (ax->n - 1);
    }
  } else if (rc == EXIT_OK) {
    for (const char *p = body; *p; p++)
      ax->n += *p == ',';
    ax->n++;
    ax->values = calloc((size_t)ax->n, sizeof *ax->values);
    char *save = NULL, *tok = strtok_r(body, ",", &save);
    for (int i = 0; rc == EXIT_OK && i < ax->n; i++, tok = strtok_r(NULL, ",", &save))
      if (!ax->values || !tok || jn_parse_number(tok, &ax->values[i])) {
        cli_error("--sweep %s: value %d is not a finite number", spec, i + 1);
        rc = EXIT_INPUT;
      }
  }
  if (rc == EXIT_OK && strncmp(ax->key, "set.", 4) != 0 && strncmp(ax->key, "ic.", 3) != 0 &&
      strcmp(ax->key, "amp") != 0) {
    cli_error("--%s %s: unknown key '%s'; allowed: set.SECTION.KEY, ic.NAME, amp",
              random ? "random" : "sweep", spec, ax->key);
    rc = EXIT_INPUT;
  }
  free(body);
  return rc;
}

enum {
  O_JOB = 256,
  O_MODEL,
  O_SET,
  O_IC,
  O_LIN,
  O_SWEEP,
  O_RANDOM,
  O_SAMPLES,
  O_SEED,
  O_OUT,
  O_THREADS,
  O_QUIET,
  O_TIMING,
  O_TEND,
  O_T0,
  O_RTOL,
  O_ATOL,
  O_INT,
  O_DT,
  O_AMP,
  O_NNM,
  O_ORDER,
  O_TOL,
  O_BRANCH,
  O_PLOT,
  O_PLOTVAL,
  O_MAXROWS,
  O_HELP
};

static int parse(int argc, char **argv, sweep_args *a) {
  static const struct option lo[] = {{"job", required_argument, 0, O_JOB},
                                     {"model", required_argument, 0, O_MODEL},
                                     {"set", required_argument, 0, O_SET},
                                     {"ic", required_argument, 0, O_IC},
                                     {"linearized", no_argument, 0, O_LIN},
                                     {"sweep", required_argument, 0, O_SWEEP},
                                     {"random", required_argument, 0, O_RANDOM},
                                     {"samples", required_argument, 0, O_SAMPLES},
                                     {"seed", required_argument, 0, O_SEED},
                                     {"out", required_argument, 0, O_OUT},
                                     {"threads", required_argument, 0, O_THREADS},
                                     {"quiet", no_argument, 0, O_QUIET},
                                     {"timing", no_argument, 0, O_TIMING},
                                     {"t-end", required_argument, 0, O_TEND},
                                     {"t0", required_argument, 0, O_T0},
                                     {"rtol", required_argument, 0, O_RTOL},
                                     {"atol", required_argument, 0, O_ATOL},
                                     {"integrator", required_argument, 0, O_INT},
                                     {"dt-out", required_argument, 0, O_DT},
                                     {"amp", required_argument, 0, O_AMP},
                                     {"nnm", required_argument, 0, O_NNM},
                                     {"order", required_argument, 0, O_ORDER},
                                     {"tol", required_argument, 0, O_TOL},
                                     {"branch", required_argument, 0, O_BRANCH},
                                     {"plot", required_argument, 0, O_PLOT},
                                     {"plot-value", required_argument, 0, O_PLOTVAL},
                                     {"help", no_argument, 0, O_HELP},
                                     {"max-rows", required_argument, 0, O_MAXROWS},
                                     {0, 0, 0, 0}};
  int c, rc = EXIT_OK;
  double v, max_rows = CLI_MAX_ROWS;
  opterr = 0;
  optind = 1;
  while (rc == EXIT_OK && (c = getopt_long(argc, argv, "h", lo, NULL)) != -1) {
    switch (c) {
    case O_JOB: a->job = optarg; break;
    case O_MODEL: a->model = optarg; break;
    case O_SET: rc = cli_push(&a->base.sets, &a->base.n_sets, optarg) ? EXIT_OTHER : EXIT_OK; break;
    case O_IC: rc = cli_push(&a->base.ics, &a->base.n_ics, optarg) ? EXIT_OTHER : EXIT_OK; break;
    case O_LIN: a->base.linearized = 1; break;
    case O_SWEEP:
    case O_RANDOM: {
      sweep_axis *ax = realloc(a->axes, (size_t)(a->n_axes + 1) * sizeof *ax);
      if (!ax) return EXIT_OTHER;
      a->axes = ax;
      rc = sweep_parse_axis(optarg, c == O_RANDOM, &a->axes[a->n_axes]);
      a->n_axes++;
      break;
    }
    case O_SAMPLES:
      rc = cli_number("--samples", optarg, 1, 1e9, &v);
      a->samples = (long)v;
      break;
    case O_SEED:
      rc = cli_number("--seed", optarg, 0, 9007199254740992.0, &v);
      a->seed = (unsigned long long)v;
      break;
    case O_OUT: a->out = optarg; break;
    case O_PLOT: a->plot = optarg; break;
    case O_PLOTVAL: a->plot_value = optarg; break;
    case O_MAXROWS: rc = cli_max_rows_opt(optarg, &max_rows); break;
    case O_THREADS:
      rc = cli_number("--threads", optarg, 1, 1024, &v);
      a->threads = (int)v;
      break;
    case O_QUIET: a->quiet = 1; break;
    case O_TIMING: a->timing = 1; break;
    case O_TEND: rc = cli_number("--t-end", optarg, -1e12, 1e12, &a->opts.t_end); break;
    case O_T0: rc = cli_number("--t0", optarg, -1e12, 1e12, &a->opts.t0); break;
    case O_RTOL: rc = cli_number("--rtol", optarg, 1e-14, 0.1, &a->opts.rtol); break;
    case O_ATOL: rc = cli_number("--atol", optarg, 1e-300, 1, &a->opts.atol); break;
    case O_DT: rc = cli_number("--dt-out", optarg, 0, 1e12, &a->opts.dt_out); break;
    case O_AMP: rc = cli_number("--amp", optarg, -1e3, 1e3, &a->amp); break;
    case O_NNM: /* the settle job's parameters (cli/sweep_jobs.c) */
      rc = cli_number("--nnm", optarg, 1, 1000, &v);
      a->nnm = (int)v;
      break;
    case O_ORDER:
      rc = cli_number("--order", optarg, 1, 40, &v);
      a->order = (int)v;
      break;
    case O_TOL: rc = cli_number("--tol", optarg, 1e-14, 1, &a->tol); break;
    case O_BRANCH:
      rc = cli_number("--branch", optarg, 0, 1 << 20, &v);
      a->branch = (int)v;
      break;
    case O_INT:
      if (jn_integrator_from_name(optarg, &a->opts.integrator) != JN_OK)
        rc = cli_usage_error("sweep", "--integrator %s: unknown; allowed: %s", optarg,
                             cli_integrator_list());
      break;
    case O_HELP:
    case 'h': fputs(sweep_help, stdout); return -1;
    default: return cli_usage_error("sweep", "unknown or incomplete option '%s'", argv[optind - 1]);
    }
  }
  if (rc != EXIT_OK) return rc;
  if (optind < argc) return cli_usage_error("sweep", "unexpected argument '%s'", argv[optind]);
  if (!a->job) return cli_usage_error("sweep", "--job is required (%s)", sweep_job_names());
  if (!a->model) return cli_usage_error("sweep", "--model is required");
  if (!a->out) return cli_usage_error("sweep", "--out is required");
  if (!(a->opts.t_end > a->opts.t0))
    return cli_usage_error("sweep", "--t-end %g must be after --t0 %g", a->opts.t_end, a->opts.t0);
  /* every case evaluates its grid: the bound on one run's rows bounds each case's time */
  if ((rc = cli_check_rows("sweep", a->opts.t0, a->opts.t_end, a->opts.dt_out, max_rows)))
    return rc;
  int has_random = 0;
  a->n_cases = 1;
  for (int k = 0; k < a->n_axes; k++) {
    has_random |= a->axes[k].random != 0;
    if (!a->axes[k].random) a->n_cases *= a->axes[k].n;
    for (int l = 0; l < k; l++)
      if (strcmp(a->axes[l].key, a->axes[k].key) == 0)
        return cli_usage_error("sweep", "key %s is swept twice", a->axes[k].key);
    if (a->n_cases > 100000000L) return cli_usage_error("sweep", "more than 1e8 cases");
  }
  int grid_axes = 0;
  for (int k = 0; k < a->n_axes; k++)
    grid_axes += !a->axes[k].random;
  if (a->plot && !cli_plot_format(a->plot))
    return cli_usage_error("sweep", "--plot %s: use a .svg, .png or .pdf file", a->plot);
  if (a->plot && (grid_axes < 1 || grid_axes > 2 || has_random))
    return cli_usage_error("sweep", "--plot draws one or two swept grid keys (no --random)");
  if (a->samples > 1 && !has_random)
    return cli_usage_error("sweep", "--samples needs at least one --random key");
  if (a->plot && !cli_output_is_file(a->out))
    return cli_usage_error("sweep",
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
  int rc_files = cli_files_check("sweep", &fs);
  if (rc_files != EXIT_OK) return rc_files;
  a->n_cases *= a->samples;
  if (a->n_cases > 100000000L) return cli_usage_error("sweep", "more than 1e8 cases");
  return EXIT_OK;
}

static void free_args(sweep_args *a) {
  for (int k = 0; k < a->n_axes; k++) {
    free(a->axes[k].key);
    free(a->axes[k].values);
  }
  free(a->axes);
  cli_model_args_free(&a->base);
}

char *sweep_run_case(const sweep_args *a, const sweep_job *job, long i, int *failed) {
  double *values = calloc((size_t)a->n_axes + 1, sizeof *values);
  size_t cap = 8192;
  char *row = malloc(cap), *res = malloc(cap), err[1024] = "";
  if (!values || !row || !res) {
    free(values), free(row), free(res);
    return NULL;
  }
  sweep_case_values(a, i, values);
  res[0] = '\0';
  int status = job->run(a, values, res, cap, err, sizeof err);
  *failed = status != JN_OK;
  size_t len = (size_t)snprintf(row, cap, "%ld", i);
  for (int k = 0; k < a->n_axes && len < cap; k++)
    len += (size_t)snprintf(row + len, cap - len, ",%.12g", values[k]);
  if (len < cap)
    len += (size_t)snprintf(row + len, cap - len, ",%s,%s,", *failed ? "failed" : "ok", res);
  if (*failed && len < cap) { /* the message quoted, CSV style */
    row[len++] = '"';
    for (const char *p = err; *p && len + 3 < cap; p++) {
      if (*p == '"') row[len++] = '"';
      row[len++] = *p == '\n' ? ' ' : *p;
    }
    row[len++] = '"';
    row[len] = '\0';
  }
  free(values);
  free(res);
  return row;
}

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void sweep_progress(sweep_store *st, int force) {
  double t = now();
  if (!st->show_progress || (!force && t - st->last_print < 0.25)) return;
  st->last_print = t;
  double rate = (double)st->done_now / fmax(t - st->t_start, 1e-9);
  long left = st->n_cases - st->done;
  fprintf(stderr, "\rsweep: %ld/%ld done, %ld failed, %.3g cases/s, ~%.0f s left   ", st->done,
          st->n_cases, st->failed, rate, rate > 0 ? (double)left / rate : 0.0);
  if (force) fputc('\n', stderr);
}

static int run_local(const sweep_args *a, const sweep_job *job, sweep_store *st) {
  int threads = a->threads;
#ifdef _OPENMP
  if (threads <= 0) threads = omp_get_num_procs();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
#endif
  for (long i = 0; i < a->n_cases; i++) {
    if (sweep_store_is_done(st, i)) continue;
    int failed = 0;
    char *row = sweep_run_case(a, job, i, &failed);
#ifdef _OPENMP
#pragma omp critical(sweep_store)
#endif
    {
      sweep_store_put(st, i, row, failed);
      sweep_progress(st, 0);
    }
  }
  (void)threads;
  return st->io_error ? EXIT_OTHER : EXIT_OK;
}

/* The figure of a finished sweep: a heat map over two keys, a curve over one. */
static int plot_results(const sweep_args *a, const sweep_job *job) {
  const char *keys[2] = {NULL, NULL};
  int n = 0;
  for (int k = 0; k < a->n_axes; k++)
    if (!a->axes[k].random) keys[n++] = a->axes[k].key;
  const char *z = a->plot_value ? a->plot_value : job->plot_value;
  jn_ctx *ctx = jn_ctx_create(NULL);
  if (!ctx) return EXIT_OTHER;
  char title[512];
  snprintf(title, sizeof title, "jounce sweep --job %s --model %s: %s", a->job, a->model, z);
  int status;
  if (n == 2) {
    cli_heatmap_spec hm = {title, keys[0], keys[1], z};
    status = cli_plot_heatmap(ctx, a->plot, a->out, &hm);
  } else {
    cli_plot_line line = {z, z, 0};
    cli_plot_panel panel = {z, 1.0, 1, &line};
    cli_plot_spec spec = {title, keys[0], keys[0], 1, &panel};
    status = cli_plot(ctx, a->plot, a->out, &spec);
  }
  int rc = status == JN_OK ? EXIT_OK : cli_fail(ctx);
  jn_ctx_free(ctx);
  return rc;
}

int cmd_sweep(int argc, char **argv) {
  sweep_args a;
  memset(&a, 0, sizeof a);
  jn_sim_opts_default(&a.opts);
  a.opts.t_end = 0.0;
  a.samples = 1;
  a.seed = 1;
  a.amp = 0.05;
  a.nnm = 1;
  a.order = 7;
  a.tol = 1e-3;
  a.branch = -1;
  int rc = parse(argc, argv, &a);
  if (rc != EXIT_OK) {
    free_args(&a);
    return rc < 0 ? EXIT_OK : rc;
  }
  const sweep_job *job = sweep_find_job(a.job);
  char header[8192] = "", err[1024] = "";
  sweep_store st;
  memset(&st, 0, sizeof st);
  if (!job) {
    rc = cli_usage_error("sweep", "--job %s: %s; available: %s", a.job,
                         strcmp(a.job, "settle") == 0 || strcmp(a.job, "skeleton") == 0 ||
                                 strcmp(a.job, "nnm") == 0
                             ? "not yet available in this version"
                             : "unknown",
                         sweep_job_names());
  } else if (job->prepare(&a, header, sizeof header, err, sizeof err) != JN_OK) {
    cli_error("%s", err);
    rc = EXIT_INPUT;
  } else {
    rc = sweep_mpi_or_local(argc, argv, &a, job, header, &st, run_local);
    if (rc == EXIT_OK && a.plot && st.header) rc = plot_results(&a, job);
    if (rc == EXIT_OK) sweep_store_drop_journal(&st);
  }
  sweep_store_close(&st);
  free_args(&a);
  return rc;
}
