/* `jounce compare`: a model and its linearised twin run from the same initial state and
 * written side by side on one time grid (t,<name>,<name>_lin,...,mode), with a summary of how
 * far they part and, with --plot, a figure in the spirit of the paper's Figs. 6-8 (one panel
 * per plotted coordinate, nonlinear solid, linearised dashed). */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"

#define DEG_PER_RAD 57.295779513082321

static const char compare_help[] =
    "usage: jounce compare --model M --ic NAME=VALUE... --t-end T [options]\n"
    "\n"
    "Runs model M and its linearised twin (springs reduced to their linear term, piecewise\n"
    "dampers to the mean of their branches, tyres bilateral) from the same initial state and\n"
    "writes both on one time grid. The paper's cases (Figs. 6, 7, 8):\n"
    "  jounce compare --model full-car --ic z=100mm    --t-end 5 --plot heave.svg\n"
    "  jounce compare --model full-car --ic alpha=3.5deg --t-end 5 --plot pitch.svg\n"
    "  jounce compare --model full-car --ic beta=6deg  --t-end 5 --plot roll.svg\n"
    "\n"
    "  --model M           a preset (jounce models) or a model file FILE.ini\n"
    "  --set S.K=V         override key K of section S (repeatable)\n"
    "  --ic NAME=VALUE     initial state (repeatable; others 0), SI or with a unit of the state\n"
    "                      (m, mm, cm; rad, deg; m/s, mm/s, cm/s; rad/s, deg/s)\n"
    "  --t-end T           end time, s (required; the runs start at 0)\n"
    "  --dt-out H          time grid spacing, s (default 1e-3)\n"
    "  --out FILE          CSV: t, then <name>,<name>_lin for every state, then mode (the\n"
    "                      nonlinear model's branch); SI units (m, rad, m/s, rad/s)\n"
    "  --plot FILE         figure by extension: .svg, .png or .pdf; FILE.gp (the gnuplot\n"
    "                      script) and FILE.csv (its data) are written beside it\n"
    "  --plot-vars A,B     states to plot, one panel each (default: alpha,x1 after a heave\n"
    "                      start z; x1,x3 after a pitch start alpha; x1 after a roll start\n"
    "                      beta; otherwise the coordinates started away from 0)\n"
    "  --title TEXT        figure title (default: the model and the initial state)\n"
    "  --integrator I      as for simulate (default auto)\n"
    "  --rtol R --atol A   tolerances (default 1e-10, 1e-12)\n"
    "  --max-rows N        refuse a grid of more than N rows (default 1e7; both runs are held\n"
    "                      in memory, 16 (n + 1) bytes per row each for n states)\n"
    "\n"
    "Figures show lengths in m and angles in deg; files are SI. Exit status: 0 done, 2 bad\n"
    "input, 3 solver failure, 1 other (gnuplot missing or failing).\n";

typedef struct {
  cli_model_args m;
  jn_sim_opts o;
  const char *out, *plot, *plot_vars, *title;
  int t_end_given;
  double max_rows;
  FILE *report; /* the summary: stdout, or stderr when --out is stdout */
} cmp_args;

/* The grid rows of one run. */
typedef struct {
  int n;
  long len, cap;
  double *t, *y;
  int *branch;
} grid;

static int on_grid(double t, const double *y, int branch, int kind, void *ud) {
  grid *g = ud;
  if (kind != JN_OUT_GRID) return 0;
  if (g->len == g->cap) {
    long cap = g->cap ? 2 * g->cap : 1024;
    double *nt = realloc(g->t, (size_t)cap * sizeof *nt);
    if (nt) g->t = nt;
    double *ny = realloc(g->y, (size_t)cap * (size_t)g->n * sizeof *ny);
    if (ny) g->y = ny;
    int *nb = realloc(g->branch, (size_t)cap * sizeof *nb);
    if (nb) g->branch = nb;
    if (!nt || !ny || !nb) return 1;
    g->cap = cap;
  }
  g->t[g->len] = t;
  memcpy(g->y + g->len * g->n, y, (size_t)g->n * sizeof *y);
  g->branch[g->len++] = branch;
  return 0;
}

static void grid_free(grid *g) {
  free(g->t);
  free(g->y);
  free(g->branch);
}

enum {
  OPT_SET = 256,
  OPT_IC,
  OPT_TEND,
  OPT_DT,
  OPT_OUT,
  OPT_PLOT,
  OPT_VARS,
  OPT_TITLE,
  OPT_INT,
  OPT_RTOL,
  OPT_ATOL,
  OPT_MAXROWS,
  OPT_HELP
};

static int parse_args(int argc, char **argv, cmp_args *a) {
  static const struct option longopts[] = {{"model", required_argument, 0, 'm'},
                                           {"set", required_argument, 0, OPT_SET},
                                           {"ic", required_argument, 0, OPT_IC},
                                           {"t-end", required_argument, 0, OPT_TEND},
                                           {"dt-out", required_argument, 0, OPT_DT},
                                           {"out", required_argument, 0, OPT_OUT},
                                           {"plot", required_argument, 0, OPT_PLOT},
                                           {"plot-vars", required_argument, 0, OPT_VARS},
                                           {"title", required_argument, 0, OPT_TITLE},
                                           {"integrator", required_argument, 0, OPT_INT},
                                           {"rtol", required_argument, 0, OPT_RTOL},
                                           {"atol", required_argument, 0, OPT_ATOL},
                                           {"help", no_argument, 0, OPT_HELP},
                                           {"max-rows", required_argument, 0, OPT_MAXROWS},
                                           {0, 0, 0, 0}};
  int c, rc = EXIT_OK;
  opterr = 0;
  optind = 1;
  while (rc == EXIT_OK && (c = getopt_long(argc, argv, "m:h", longopts, NULL)) != -1) {
    switch (c) {
    case 'm': a->m.model = optarg; break;
    case OPT_SET: rc = cli_push(&a->m.sets, &a->m.n_sets, optarg) ? EXIT_OTHER : EXIT_OK; break;
    case OPT_IC: rc = cli_push(&a->m.ics, &a->m.n_ics, optarg) ? EXIT_OTHER : EXIT_OK; break;
    case OPT_TEND:
      rc = cli_number("--t-end", optarg, 0, 1e9, &a->o.t_end);
      a->t_end_given = 1;
      break;
    case OPT_DT: rc = cli_number("--dt-out", optarg, 1e-9, 1e9, &a->o.dt_out); break;
    case OPT_OUT: a->out = optarg; break;
    case OPT_PLOT: a->plot = optarg; break;
    case OPT_VARS: a->plot_vars = optarg; break;
    case OPT_TITLE: a->title = optarg; break;
    case OPT_INT:
      if (jn_integrator_from_name(optarg, &a->o.integrator) != JN_OK)
        rc = cli_usage_error("compare", "--integrator %s: unknown; allowed: %s", optarg,
                             cli_integrator_list());
      break;
    case OPT_RTOL: rc = cli_number("--rtol", optarg, 1e-14, 0.1, &a->o.rtol); break;
    case OPT_ATOL: rc = cli_number("--atol", optarg, 1e-300, 1.0, &a->o.atol); break;
    case OPT_MAXROWS: rc = cli_max_rows_opt(optarg, &a->max_rows); break;
    case OPT_HELP:
    case 'h': fputs(compare_help, stdout); return -1;
    default:
      return cli_usage_error("compare", "unknown or incomplete option '%s'", argv[optind - 1]);
    }
  }
  if (rc == EXIT_OK && optind < argc)
    rc = cli_usage_error("compare", "unexpected argument '%s'", argv[optind]);
  if (rc == EXIT_OK && !a->m.model) rc = cli_usage_error("compare", "--model is required");
  if (rc == EXIT_OK && !a->t_end_given) rc = cli_usage_error("compare", "--t-end is required");
  if (rc == EXIT_OK && !(a->o.t_end > 0))
    rc = cli_usage_error("compare", "--t-end %g must be positive", a->o.t_end);
  if (rc == EXIT_OK) rc = cli_plot_arg("compare", "--plot", a->plot);
  if (rc == EXIT_OK && a->plot_vars && !a->plot)
    rc = cli_usage_error("compare", "--plot-vars needs --plot FILE");
  if (rc == EXIT_OK) rc = cli_check_rows("compare", 0, a->o.t_end, a->o.dt_out, a->max_rows);
  if (rc == EXIT_OK) {
    cli_files fs = {0};
    cli_files_model(&fs, a->m.model);
    rc = cli_files_out_and_plot(&fs, "compare", a->out, a->plot);
    if (rc == EXIT_OK) rc = cli_files_check("compare", &fs);
    a->report = cli_files_report(&fs);
  }
  return rc;
}

/* ---- what to plot ------------------------------------------------------------------------ */

#define MAX_VARS 8

static int is_angle(const char *name) {
  return strncmp(name, "alpha", 5) == 0 || strncmp(name, "beta", 4) == 0;
}

/* The paper's choice for the full car's three starts (Figs. 6-8), else every coordinate that
 * starts away from zero (at least the first). */
static int default_vars(const jn_system *sys, const double *y0, int ndof, int *vars) {
  int iz = jn_system_state_index(sys, "z"), ia = jn_system_state_index(sys, "alpha"),
      ib = jn_system_state_index(sys, "beta"), i1 = jn_system_state_index(sys, "x1"),
      i3 = jn_system_state_index(sys, "x3");
  if (iz >= 0 && ia >= 0 && ib >= 0 && i1 >= 0 && i3 >= 0) {
    /* the body coordinate that starts largest, lengths against angles by half a track */
    double sz = fabs(y0[iz]), sa = fabs(y0[ia]) * 1.5, sb = fabs(y0[ib]) * 0.85;
    if (sz > 0 && sz >= sa && sz >= sb) return vars[0] = ia, vars[1] = i1, 2;
    if (sa > 0 && sa >= sb) return vars[0] = i1, vars[1] = i3, 2;
    if (sb > 0) return vars[0] = i1, 1;
  }
  int n = 0;
  for (int i = 0; i < ndof && n < MAX_VARS; i++)
    if (y0[i] != 0) vars[n++] = i;
  if (n == 0) vars[n++] = 0;
  return n;
}

static int parse_vars(jn_ctx *ctx, const jn_system *sys, const char *list, int *vars, int *n_vars) {
  const jn_system_desc *d = jn_system_get_desc(sys);
  int n = 0;
  for (const char *p = list; *p;) {
    size_t len = strcspn(p, ",");
    char name[64];
    if (len == 0 || len >= sizeof name)
      return jn_fail(ctx, JN_ERR_INPUT,
                     "--plot-vars %s: expected names separated by commas, "
                     "e.g. alpha,x1",
                     list);
    memcpy(name, p, len);
    name[len] = '\0';
    int idx = jn_system_state_index(sys, name);
    if (idx < 0) {
      char states[512] = "";
      for (int k = 0; k < d->n && strlen(states) < sizeof states - 80; k++) {
        strcat(states, k ? ", " : "");
        strcat(states, d->names[k]);
      }
      return jn_fail(ctx, JN_ERR_INPUT, "--plot-vars: '%s' names no state; the states are %s", name,
                     states);
    }
    if (n == MAX_VARS)
      return jn_fail(ctx, JN_ERR_INPUT, "--plot-vars: at most %d panels", MAX_VARS);
    vars[n++] = idx;
    p += len;
    if (*p == ',') p++;
  }
  if (n == 0) return jn_fail(ctx, JN_ERR_INPUT, "--plot-vars: no state named");
  *n_vars = n;
  return JN_OK;
}

/* ---- output ------------------------------------------------------------------------------ */

static int write_csv(jn_ctx *ctx, const char *path, const jn_system_desc *d, const grid *nl,
                     const grid *lin) {
  cli_out *o = cli_out_open(ctx, path);
  if (!o) return jn_ctx_status(ctx);
  FILE *f = cli_out_file(o);
  fprintf(f, "t");
  for (int i = 0; i < d->n; i++)
    fprintf(f, ",%s,%s_lin", d->names[i], d->names[i]);
  fprintf(f, ",mode\n");
  for (long r = 0; r < nl->len; r++) {
    fprintf(f, "%.15g", nl->t[r]);
    for (int i = 0; i < d->n; i++)
      fprintf(f, ",%.15g,%.15g", nl->y[r * nl->n + i], lin->y[r * lin->n + i]);
    fprintf(f, ",%d\n", nl->branch[r]);
  }
  return cli_out_commit(ctx, o);
}

static int make_plot(jn_ctx *ctx, const cmp_args *a, const jn_model *model, const jn_system_desc *d,
                     const int *vars, int n_vars, const char *data) {
  char title[512], ylabel[MAX_VARS][80], lin_col[MAX_VARS][80];
  cli_plot_line lines[MAX_VARS][2];
  cli_plot_panel panels[MAX_VARS];
  if (a->title) {
    snprintf(title, sizeof title, "%s", a->title);
  } else {
    size_t used = (size_t)snprintf(title, sizeof title, "%s: nonlinear and linearised", a->m.model);
    for (int i = 0; i < a->m.n_ics && used < sizeof title; i++)
      used +=
          (size_t)snprintf(title + used, sizeof title - used, "%s%s", i ? ", " : "; ", a->m.ics[i]);
  }
  for (int p = 0; p < n_vars; p++) {
    const char *name = d->names[vars[p]];
    double scale;
    const char *unit = cli_coord_unit(model, name, &scale);
    snprintf(ylabel[p], sizeof ylabel[p], "%s [%s]", name, unit);
    snprintf(lin_col[p], sizeof lin_col[p], "%s_lin", name);
    lines[p][0] = (cli_plot_line){name, "nonlinear", 0};
    lines[p][1] = (cli_plot_line){lin_col[p], "linearised", 1};
    panels[p] = (cli_plot_panel){ylabel[p], scale, 2, lines[p], 0};
  }
  cli_plot_spec spec = {title, "t", "t [s]", n_vars, panels, 1.0};
  return cli_plot(ctx, a->plot, data, &spec);
}

/* ---- the command ------------------------------------------------------------------------- */

static int run_one(jn_ctx *ctx, const jn_system *sys, const jn_sim_opts *o, const double *y0,
                   grid *g, jn_sim_stats *st) {
  jn_sim *sim = NULL;
  int status = jn_sim_create(ctx, sys, o, &sim);
  if (status == JN_OK) {
    jn_sim_set_output(sim, on_grid, g);
    status = jn_sim_run(sim, y0, NULL, NULL);
    if (status == JN_ERR_CALLBACK && g->len == g->cap)
      status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory storing the trajectory");
    *st = *jn_sim_get_stats(sim);
  }
  jn_sim_free(sim);
  return status;
}

static void print_summary(const cmp_args *a, const jn_system_desc *d, int ndof, const grid *nl,
                          const grid *lin, const jn_sim_stats *snl, const jn_sim_stats *slin) {
  FILE *f = a->report;
  fprintf(f,
          "%s: nonlinear %ld switches, %ld steps, %.3g ms; linearised %ld steps, %.3g ms; "
          "%ld grid points to t = %g s\n",
          a->m.model, snl->events, snl->steps, 1e3 * snl->wall_time, slin->steps,
          1e3 * slin->wall_time, nl->len, a->o.t_end);
  fprintf(f, "largest |nonlinear - linearised|:");
  for (int i = 0; i < ndof; i++) {
    double worst = 0, at = 0;
    for (long r = 0; r < nl->len; r++) {
      double diff = fabs(nl->y[r * nl->n + i] - lin->y[r * lin->n + i]);
      if (diff > worst) worst = diff, at = nl->t[r];
    }
    if (is_angle(d->names[i]))
      fprintf(f, " %s %.3g deg (t=%.3g)", d->names[i], worst * DEG_PER_RAD, at);
    else
      fprintf(f, " %s %.3g mm (t=%.3g)", d->names[i], worst * 1e3, at);
  }
  fprintf(f, "\n");
}

static int compare(cmp_args *a) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL, *twin = NULL;
  jn_system *sys = NULL, *sys_lin = NULL;
  double *y0 = NULL;
  grid nl = {0}, lin = {0};
  jn_sim_stats snl, slin;
  int status, rc = EXIT_OK, vars[MAX_VARS], n_vars = 0;
  if (!ctx) return cli_fail_status(JN_ERR_NOMEM, "out of memory");
  cli_model_args twin_args = a->m;
  twin_args.linearized = 1;
  if ((status = cli_load_model(ctx, &a->m, &model)) ||
      (status = cli_load_model(ctx, &twin_args, &twin)) ||
      (status = jn_mech_system(ctx, jn_model_mech(model), 0, &sys)) ||
      (status = jn_mech_system(ctx, jn_model_mech(twin), 0, &sys_lin)))
    goto cleanup;
  const jn_system_desc *d = jn_system_get_desc(sys);
  int ndof = jn_mech_ndof(jn_model_mech(model));
  if (!(y0 = calloc((size_t)d->n, sizeof *y0))) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  if ((status = cli_initial_state(ctx, model, sys, &a->m, y0))) goto cleanup;
  if (a->plot && a->plot_vars && (status = parse_vars(ctx, sys, a->plot_vars, vars, &n_vars)))
    goto cleanup;
  if (a->plot && !a->plot_vars) n_vars = default_vars(sys, y0, ndof, vars);
  nl.n = lin.n = d->n;
  if ((status = run_one(ctx, sys, &a->o, y0, &nl, &snl)) ||
      (status = run_one(ctx, sys_lin, &a->o, y0, &lin, &slin)))
    goto cleanup;
  if (nl.len != lin.len) {
    status =
        jn_fail(ctx, JN_ERR_INTERNAL, "the two runs gave %ld and %ld grid points", nl.len, lin.len);
    goto cleanup;
  }
  print_summary(a, d, ndof, &nl, &lin, &snl, &slin);
  if (a->out && (status = write_csv(ctx, a->out, d, &nl, &lin))) goto cleanup;
  if (a->plot) {
    char data[4096];
    if (cli_plot_sibling(a->plot, "csv", data, sizeof data) != 0) {
      status = jn_fail(ctx, JN_ERR_INPUT, "--plot %s: path too long", a->plot);
      goto cleanup;
    }
    if ((!a->out || !cli_same_file(a->out, data)) && (status = write_csv(ctx, data, d, &nl, &lin)))
      goto cleanup;
    if ((status = make_plot(ctx, a, model, d, vars, n_vars, data))) goto cleanup;
    fprintf(a->report, "figure %s (script beside it, data %s)\n", a->plot, data);
  }

cleanup:
  if (status != JN_OK) rc = cli_fail(ctx);
  grid_free(&nl);
  grid_free(&lin);
  free(y0);
  jn_system_free(sys);
  jn_system_free(sys_lin);
  jn_model_free(model);
  jn_model_free(twin);
  jn_ctx_free(ctx);
  return rc;
}

int cmd_compare(int argc, char **argv) {
  cmp_args a;
  memset(&a, 0, sizeof a);
  jn_sim_opts_default(&a.o);
  a.max_rows = CLI_MAX_ROWS;
  a.report = stdout;
  int rc = parse_args(argc, argv, &a);
  if (rc == EXIT_OK) rc = compare(&a);
  cli_model_args_free(&a.m);
  return rc < 0 ? EXIT_OK : rc;
}
