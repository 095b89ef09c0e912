/* `jounce compare`: a model and its linearised twin run from the same initial state and
 * written side by side on one time grid (t,<name>,<name>_lin,...,mode), with a summary of how
 * far they part and, with --plot, a figure in the spirit of the paper's Figs. 6-8 (one panel
 * per plotted coordinate, nonlinear solid, linearised dashed). */
#include <cjson/cJSON.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/road_cli.h"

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
    "  --title TEXT        figure title (default: the model and the initial state)\n" CLI_ROAD_HELP
    "  --json [FILE]       the largest differences (SI), the runs' counters and warnings as\n"
    "                      JSON, on stdout or into FILE\n"
    "  --integrator I      as for simulate (default auto)\n"
    "  --rtol R --atol A   tolerances (default 1e-10, 1e-12)\n"
    "  --h-fixed H, --max-steps N, --zeno-events N, --zeno-window W   as in simulate\n"
    "  --max-rows N        refuse a grid of more than N rows (default 1e7; both runs are held\n"
    "                      in memory, 16 (n + 1) bytes per row each for n states)\n"
    "\n"
    "A run's warnings (loose tolerances, an unstable fixed step, energy rising in a passive\n"
    "model) are printed as 'jounce: warning: nonlinear: ...' or '... linearised: ...'.\n"
    "Figures show lengths in m and angles in deg; files are SI. Exit status: 0 done, 2 bad\n"
    "input, 3 solver failure, 1 other (gnuplot missing or failing).\n";

typedef struct {
  cli_common c; /* --model --set --ic --t-end --dt-out --max-rows, the integrator, --out
                 * --plot --json --plot-vars */
  const char *title;
  cli_road road; /* --road, --speed: both runs drive over the same road */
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

enum { OPT_TITLE = CLI_OWN, OPT_ROAD, OPT_SPEED };

static const struct option own_options[] = {{"title", required_argument, 0, OPT_TITLE},
                                            {"road", required_argument, 0, OPT_ROAD},
                                            {"speed", required_argument, 0, OPT_SPEED},
                                            {0, 0, 0, 0}};

static int own_option(void *args, int code, const char *arg) {
  cmp_args *a = args;
  if (code == OPT_ROAD || code == OPT_SPEED)
    return cli_road_option(&a->road, "compare", code == OPT_SPEED, arg);
  a->title = arg;
  return EXIT_OK;
}

static int check(void *args) {
  cmp_args *a = args;
  if (a->c.plot_vars && !a->c.plot)
    return cli_usage_error("compare", "--plot-vars needs --plot FILE");
  return cli_files_out_and_plot(&a->c.files, "compare", a->c.out, a->c.plot);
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
  double *row = malloc(2 * (size_t)d->n * sizeof *row);
  if (!o || !row) {
    cli_out_abort(o);
    free(row);
    return o ? jn_fail(ctx, JN_ERR_NOMEM, "out of memory") : jn_ctx_status(ctx);
  }
  FILE *f = cli_out_file(o);
  cli_csv_header_names(f, d->n, d->names, "_lin");
  for (long r = 0; r < nl->len; r++) { /* each state beside its linearised twin */
    for (int i = 0; i < d->n; i++) {
      row[2 * i] = nl->y[r * nl->n + i];
      row[2 * i + 1] = lin->y[r * lin->n + i];
    }
    cli_csv_row(f, nl->t[r], row, 2 * d->n, nl->branch[r]);
  }
  free(row);
  return cli_out_commit(ctx, o);
}

static int make_plot(jn_ctx *ctx, const cmp_args *a, const jn_model *model, const jn_system_desc *d,
                     const int *vars, int n_vars, const char *data) {
  char title[512];
  cli_plot_twin_panel tw[MAX_VARS];
  cli_plot_panel panels[MAX_VARS];
  if (a->title) {
    snprintf(title, sizeof title, "%s", a->title);
  } else {
    size_t used =
        (size_t)snprintf(title, sizeof title, "%s: nonlinear and linearised", a->c.m.model);
    for (int i = 0; i < a->c.m.n_ics && used < sizeof title; i++)
      used += (size_t)snprintf(title + used, sizeof title - used, "%s%s", i ? ", " : "; ",
                               a->c.m.ics[i]);
  }
  for (int p = 0; p < n_vars; p++) {
    cli_plot_twin(model, d->names[vars[p]], "_lin", "nonlinear", "linearised", &tw[p]);
    panels[p] = tw[p].panel;
  }
  cli_plot_spec spec = {title, "t", "t [s]", n_vars, panels, 1.0};
  return cli_plot(ctx, a->c.plot, data, &spec);
}

/* ---- the command ------------------------------------------------------------------------- */

/* One of the two runs onto its grid; the run's warnings, named by `who`, are printed and kept
 * in `warnings` for the JSON. */
static int run_one(jn_ctx *ctx, const jn_system *sys, const jn_sim_opts *o, const double *y0,
                   grid *g, jn_sim_stats *st, const char *who, cJSON *warnings) {
  jn_sim *sim = NULL;
  int status = jn_sim_create(ctx, sys, o, &sim);
  if (status == JN_OK) {
    jn_sim_set_output(sim, on_grid, g);
    status = jn_sim_run(sim, y0, NULL, NULL);
    if (status == JN_ERR_CALLBACK && g->len == g->cap)
      status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory storing the trajectory");
    *st = *jn_sim_get_stats(sim);
  }
  if (status == JN_OK) {
    cli_warn_sim(sim, who);
    cli_json_warnings(warnings, sim, who);
  }
  jn_sim_free(sim);
  return status;
}

/* The largest |nonlinear - linearised| of every coordinate, and when; as text on the report
 * stream, or as JSON (--json; SI units there). */
static int print_summary(jn_ctx *ctx, const cmp_args *a, const jn_system_desc *d, int ndof,
                         const grid *nl, const grid *lin, const jn_sim_stats *snl,
                         const jn_sim_stats *slin, cJSON *warnings) {
  FILE *f = a->c.report;
  cJSON *root = a->c.json ? cJSON_CreateObject() : NULL, *largest = NULL;
  if (!root) cJSON_Delete(warnings); /* NULL without --json */
  if (root) {
    cJSON_AddStringToObject(root, "model", a->c.m.model);
    cJSON_AddNumberToObject(root, "t_end", a->c.sim.t_end);
    cJSON_AddNumberToObject(root, "grid_points", (double)nl->len);
    cJSON_AddNumberToObject(root, "events", (double)snl->events);
    cJSON_AddNumberToObject(root, "steps", (double)snl->steps);
    cJSON_AddNumberToObject(root, "steps_linearized", (double)slin->steps);
    largest = cJSON_AddObjectToObject(root, "largest_difference");
  } else {
    fprintf(f,
            "%s: nonlinear %ld switches, %ld steps, %.3g ms; linearised %ld steps, %.3g ms; "
            "%ld grid points to t = %g s\n",
            a->c.m.model, snl->events, snl->steps, 1e3 * snl->wall_time, slin->steps,
            1e3 * slin->wall_time, nl->len, a->c.sim.t_end);
    fprintf(f, "largest |nonlinear - linearised|:");
  }
  for (int i = 0; i < ndof; i++) {
    double worst = 0, at = 0;
    for (long r = 0; r < nl->len; r++) {
      double diff = fabs(nl->y[r * nl->n + i] - lin->y[r * lin->n + i]);
      if (diff > worst) worst = diff, at = nl->t[r];
    }
    if (largest) {
      cJSON *o = cJSON_AddObjectToObject(largest, d->names[i]);
      cJSON_AddNumberToObject(o, "value", worst);
      cJSON_AddNumberToObject(o, "t", at);
    } else if (is_angle(d->names[i])) {
      fprintf(f, " %s %.3g deg (t=%.3g)", d->names[i], worst * DEG_PER_RAD, at);
    } else {
      fprintf(f, " %s %.3g mm (t=%.3g)", d->names[i], worst * 1e3, at);
    }
  }
  if (root) {
    cJSON_AddItemToObject(root, "warnings", warnings);
    return cli_write_json(ctx, a->c.json, root);
  }
  fprintf(f, "\n");
  return JN_OK;
}

/* The --road list is argv's; only the list itself was allocated. */
static void release(void *args) {
  cmp_args *a = args;
  free((void *)a->road.specs);
}

static int compare(jn_ctx *ctx, const jn_model *model, void *args) {
  cmp_args *a = args;
  jn_model *twin = NULL;
  jn_system *sys = NULL, *sys_lin = NULL;
  double *y0 = NULL;
  grid nl = {0}, lin = {0};
  jn_sim_stats snl, slin;
  cJSON *warnings = NULL; /* for --json */
  int status, vars[MAX_VARS], n_vars = 0;
  cli_model_args twin_args = a->c.m;
  twin_args.linearized = 1;
  /* the twin on a road of its own (the same profiles and speed: its copy of the model) */
  cli_road twin_road = {.specs = a->road.specs,
                        .n_specs = a->road.n_specs,
                        .speed = a->road.speed,
                        .speed_given = a->road.speed_given};
  const jn_mech *m_nl = NULL, *m_lin = NULL;
  jn_sim_opts o = a->c.sim;
  if ((status = cli_load_model(ctx, &twin_args, &twin)) ||
      (status = cli_road_setup(ctx, &a->road, model, o.t0, o.t_end, &m_nl)) ||
      (status = cli_road_setup(ctx, &twin_road, twin, o.t0, o.t_end, &m_lin)) ||
      (status = jn_mech_system(ctx, m_nl, 0, &sys)) ||
      (status = jn_mech_system(ctx, m_lin, 0, &sys_lin)))
    goto cleanup;
  cli_road_opts(&a->road, &o);
  const jn_system_desc *d = jn_system_get_desc(sys);
  int ndof = jn_mech_ndof(jn_model_mech(model));
  if (!(y0 = calloc((size_t)d->n, sizeof *y0))) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  if ((status = cli_initial_state(ctx, model, sys, &a->c.m, y0))) goto cleanup;
  if (a->c.plot && a->c.plot_vars && (status = parse_vars(ctx, sys, a->c.plot_vars, vars, &n_vars)))
    goto cleanup;
  if (a->c.plot && !a->c.plot_vars) n_vars = default_vars(sys, y0, ndof, vars);
  nl.n = lin.n = d->n;
  if (a->c.json && !(warnings = cJSON_CreateArray())) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  if ((status = run_one(ctx, sys, &o, y0, &nl, &snl, "nonlinear", warnings)) ||
      (status = run_one(ctx, sys_lin, &o, y0, &lin, &slin, "linearised", warnings)))
    goto cleanup;
  if (nl.len != lin.len) {
    status =
        jn_fail(ctx, JN_ERR_INTERNAL, "the two runs gave %ld and %ld grid points", nl.len, lin.len);
    goto cleanup;
  }
  status = print_summary(ctx, a, d, ndof, &nl, &lin, &snl, &slin, warnings);
  warnings = NULL; /* the summary's JSON owns it */
  if (status) goto cleanup;
  if (a->c.out && (status = write_csv(ctx, a->c.out, d, &nl, &lin))) goto cleanup;
  if (a->c.plot) {
    char data[4096];
    if (cli_plot_sibling(a->c.plot, "csv", data, sizeof data) != 0) {
      status = jn_fail(ctx, JN_ERR_INPUT, "--plot %s: path too long", a->c.plot);
      goto cleanup;
    }
    if ((!a->c.out || !cli_same_file(a->c.out, data)) &&
        (status = write_csv(ctx, data, d, &nl, &lin)))
      goto cleanup;
    if ((status = make_plot(ctx, a, model, d, vars, n_vars, data))) goto cleanup;
    fprintf(a->c.report, "figure %s (script beside it, data %s)\n", a->c.plot, data);
  }

cleanup:
  cJSON_Delete(warnings);
  grid_free(&nl);
  grid_free(&lin);
  free(y0);
  jn_system_free(sys);
  jn_system_free(sys_lin);
  cli_road_free(ctx, &a->road);
  cli_road_free(ctx, &twin_road);
  jn_model_free(twin);
  return status;
}

CLI_COMMAND(cmd_compare, cmp_args, .name = "compare", .help = compare_help,
            .groups = CLI_G_MODEL | CLI_G_IC | CLI_G_RUN | CLI_G_SOLVER | CLI_G_TEND_REQUIRED |
                      CLI_G_OUT | CLI_G_PLOT | CLI_G_JSON | CLI_G_PLOT_VARS,
            .own = own_options, .opt = own_option, .check = check, .release = release,
            .body = compare);
