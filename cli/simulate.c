/* `jounce simulate` and `jounce demo`: one run of a model with every switch located, the
 * trajectory and the event log streamed to CSV files that appear only when complete, and a
 * summary on stdout (one JSON object with --json). */
#include <cjson/cJSON.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/cli.h"
#include "cli/numfmt.h"
#include "cli/road_cli.h"

static const char simulate_help[] =
    "usage: jounce simulate --model M [options]\n"
    "\n"
    "Integrates model M from t0 with every damper switch located by CVODE's root-finding.\n"
    "\n"
    "  --model M           a preset (jounce models) or a model file FILE.ini\n"
    "  --set S.K=V         override key K of section S (repeatable), e.g. damper.c1_rebound=3500\n"
    "  --linearized        run the linearised twin (linear springs, mean linear dampers)\n"
    "  --ic NAME=VALUE     initial state (repeatable; others 0), SI or with a unit of the state:\n"
    "                      m, mm, cm (lengths), rad, deg (angles), m/s, mm/s, cm/s, rad/s, deg/s:\n"
    "                      --ic x1=0.05  --ic z=100mm  --ic beta=6deg  --ic x1_dot=100mm/s\n"
    "  --t0 T              start time, s (default 0)\n"
    "  --t-end T           end time, s (required)\n"
    "  --dt-out H          output grid spacing, s (default 1e-3; dense output, no forced steps)\n"
    "  --out FILE          trajectory CSV: t,<states>,mode (SI units; mode = damper branch mask);\n"
    "                      '-' for stdout (the summary then goes to stderr)\n"
    "  --events FILE       events CSV: t,guard,direction,from,to (one row per guard); '-' "
    "too\n" CLI_ROAD_HELP CLI_OUTPUTS_HELP
    "  --integrator I      auto (default: dop853, handed to cvode-bdf-klu if the run turns\n"
    "                      out stiff) | dop853 | cvode-bdf-klu | cvode-bdf-dense | cvode-adams |\n"
    "                      arkode-erk | arkode-erk8 | arkode-dirk, with root-finding; the naive\n"
    "                      baselines cvode-bdf-noroot | rk4-fixed pick the branch by sign\n"
    "  --h-fixed H         step of rk4-fixed, s (default 1e-4)\n"
    "  --rtol R --atol A   tolerances (default 1e-10, 1e-12)\n"
    "  --max-steps N       steps per segment between switches (default 100000)\n"
    "  --zeno-events N     chattering: stop after more than N switches ... (default 50)\n"
    "  --zeno-window W     ... within W seconds (default 1e-3 of the shortest period)\n"
    "  --json [FILE]       the run summary as one JSON object, on stdout or into FILE\n"
    "  --max-rows N        at most N rows on the --dt-out grid (refused before the run) and N\n"
    "                      rows at switches (the run stops there); default 1e7\n"
    "  --plot FILE         figure of the positions and the branch (svg, png, pdf); the script\n"
    "                      is kept as FILE.gp, the data as --out or FILE.csv\n"
    "\n"
    "Branch (mode) b of a model with k piecewise dampers is a k-bit mask: bit j set = damper j\n"
    "in rebound (V >= 0). A start from rest takes the branch the motion enters; no event is\n"
    "recorded at t0. Exit status: 0 done, 2 bad input, 3 solver failure or chattering, 1 other.\n";

typedef struct {
  FILE *traj, *events;
  const jn_system_desc *d;
  long n_events;
  double switch_rows, max_rows; /* the grid was checked up front, the switch rows here */
  cli_outputs *outs;            /* --outputs */
  const jn_sim *sim;
  char *from, *to; /* a branch name each, for any number of guards (name_len bytes) */
  size_t name_len;
} sink;

/* The branch's name in the buffer: the text --branch takes (jounce/system.h), for any width. */
static const char *branch_name(const sink *s, const jn_bits *bits, char *buf) {
  jn_bits_format(bits, s->d->n_guards, buf, s->name_len);
  return buf;
}

static int on_output(double t, const double *y, int branch, int kind, void *ud) {
  sink *s = ud;
  if (!s->traj) return 0;
  if (kind != JN_OUT_GRID && ++s->switch_rows > s->max_rows) return 1;
  const jn_bits *bits = jn_sim_branch_bits(s->sim);
  cli_outputs_eval(s->outs, t, y, bits, kind);
  /* the int form as ever, else the bits' name; in the sink's buffer, not a local array, which
   * would cost every call a stack guard before the early return above */
  if (branch >= 0)
    cli_fmt_int(branch, s->to);
  else
    branch_name(s, bits, s->to);
  cli_csv_row_more(s->traj, t, y, s->d->n, s->to, s->outs->n, s->outs->vals, s->outs->kind_col);
  return ferror(s->traj) ? 1 : 0;
}

static int on_event(const jn_event *ev, void *ud) {
  sink *s = ud;
  s->n_events += ev->n_fired;
  if (!s->events) return 0;
  branch_name(s, ev->from_bits, s->from);
  branch_name(s, ev->to_bits, s->to);
  for (int i = 0; i < ev->n_fired; i++)
    cli_csv_event(s->events, ev->t, s->d->guard_names[ev->guard[i]], ev->dir[i], s->from, s->to);
  return ferror(s->events) ? 1 : 0;
}

typedef struct {
  cli_common c;     /* --model --set --linearized --ic --t0 --t-end --dt-out --max-rows, the
                     * integrator and solver options, --out --plot --json */
  cli_road road;    /* --road, --speed */
  cli_outputs outs; /* --outputs */
  const char *events;
} sim_args;

enum { OPT_EVENTS = CLI_OWN, OPT_FORCE, OPT_OUTPUTS };

static const struct option own_options[] = {{"events", required_argument, 0, OPT_EVENTS},
                                            {"force", required_argument, 0, OPT_FORCE},
                                            {"outputs", required_argument, 0, OPT_OUTPUTS},
                                            {0, 0, 0, 0}};

static int own_option(void *args, int code, const char *arg) {
  sim_args *a = args;
  if (code == OPT_FORCE) return cli_force_option(&a->road, arg);
  if (code == OPT_OUTPUTS) {
    a->outs.list = arg;
    return EXIT_OK;
  }
  a->events = arg;
  return EXIT_OK;
}

static int check(void *args) {
  sim_args *a = args;
  cli_common *c = &a->c;
  cli_files_output(&c->files, "--events", a->events);
  cli_files_plot(&c->files, "--plot", c->plot, NULL);
  return EXIT_OK;
}

static void defaults(void *args) {
  sim_args *a = args;
  a->c.road = &a->road;
}

/* A branch for the summary: the int, or for wide branches their text (jounce/system.h). */
static void branch_text(int b, const jn_bits *bits, int n_guards, char *buf, size_t len) {
  if (b >= 0 || !bits)
    snprintf(buf, len, "%d", b);
  else
    jn_bits_format(bits, n_guards, buf, len);
}

/* A number where the text is one (an int branch, or a wide one below 2^30), else 0x... */
static void add_branch(cJSON *root, const char *key, const char *text) {
  if (strncmp(text, "0x", 2) != 0)
    cJSON_AddNumberToObject(root, key, atof(text));
  else
    cJSON_AddStringToObject(root, key, text);
}

/* The summary as text on the report stream, or as JSON (--json): JN_OK or the JSON's failure.
 * The JSON is written for a failed run too (status "failed" and the error). */
static int print_summary(const sim_args *a, const jn_system_desc *d, const jn_sim *sim,
                         const double *y, int b, int status, jn_ctx *ctx, const jn_bits *bits0) {
  const jn_sim_stats *st = jn_sim_get_stats(sim);
  int b0 = jn_sim_initial_branch(sim);
  const jn_bits *bits = jn_sim_branch_bits(sim);
  char t0[72], t1[72];
  branch_text(b0, bits0, d->n_guards, t0, sizeof t0);
  branch_text(b, bits, d->n_guards, t1, sizeof t1);
  /* what the run's own diagnostics say is wrong with an answer that came out, one line each
   * (a failed run has its one error line; --json keeps the warnings either way) */
  if (status == JN_OK) cli_warn_sim(sim, NULL);
  if (a->c.json) {
    cJSON *root = cJSON_CreateObject(), *fs = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "model", a->c.m.model);
    cJSON_AddBoolToObject(root, "linearized", a->c.m.linearized);
    cJSON_AddStringToObject(root, "integrator", jn_integrator_name(a->c.sim.integrator));
    /* what ran: for auto dop853, or cvode-bdf-klu from stiff_from on */
    cJSON_AddStringToObject(root, "integrator_used", jn_integrator_name(st->integrator));
    if (isnan(st->t_stiff))
      cJSON_AddNullToObject(root, "stiff_from");
    else
      cJSON_AddNumberToObject(root, "stiff_from", st->t_stiff);
    cJSON_AddStringToObject(root, "status", status == JN_OK ? "ok" : "failed");
    if (status != JN_OK) cJSON_AddStringToObject(root, "error", jn_ctx_errmsg(ctx));
    cJSON_AddNumberToObject(root, "steps", (double)st->steps);
    cJSON_AddNumberToObject(root, "rhs_evals", (double)st->rhs_evals);
    cJSON_AddNumberToObject(root, "jac_evals", (double)st->jac_evals);
    cJSON_AddNumberToObject(root, "events", (double)st->events);
    add_branch(root, "initial_branch", t0);
    add_branch(root, "final_branch", t1);
    cJSON_AddNumberToObject(root, "t_final", st->t_final);
    for (int i = 0; i < d->n; i++)
      cJSON_AddNumberToObject(fs, d->names[i], y[i]);
    cJSON_AddItemToObject(root, "final_state", fs);
    cJSON_AddNumberToObject(root, "wall_time", st->wall_time);
    cli_json_warnings(cJSON_AddArrayToObject(root, "warnings"), sim, NULL);
    return cli_write_json(ctx, a->c.json, root);
  }
  if (status != JN_OK) return JN_OK;
  FILE *f = a->c.report;
  fprintf(f,
          "%s%s: t = %g .. %g s, %ld switches, %ld steps, %ld RHS and %ld Jacobian "
          "evaluations, %.3g ms\n",
          a->c.m.model, a->c.m.linearized ? " (linearised)" : "", a->c.sim.t0, st->t_final,
          st->events, st->steps, st->rhs_evals, st->jac_evals, 1e3 * st->wall_time);
  if (a->c.sim.integrator == JN_INT_AUTO) {
    if (isnan(st->t_stiff))
      fprintf(f, "integrator auto: dop853 (not stiff)\n");
    else
      fprintf(f, "integrator auto: dop853, then cvode-bdf-klu from t = %.9g (stiff)\n",
              st->t_stiff);
  }
  fprintf(f, "branch %s at t0, %s at the end; final state:", t0, t1);
  for (int i = 0; i < d->n; i++)
    fprintf(f, " %s=%.6g", d->names[i], y[i]);
  fprintf(f, "\n");
  return JN_OK;
}

/* Lengths in one panel (m), angles in another (deg) and, for a piecewise model, the branch. */
static int plot(jn_ctx *ctx, const sim_args *a, const jn_model *model, int n_guards) {
  const jn_mech *m = jn_model_mech(model);
  int n = jn_mech_ndof(m), nl = 0, na = 0, np = 0;
  cli_plot_line *lines = calloc((size_t)n, sizeof *lines);
  if (!lines) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  for (int pass = 0; pass < 2; pass++) /* the lengths first, then the angles */
    for (int i = 0; i < n; i++) {
      int angle = strcmp(cli_coord_unit(model, jn_mech_coord_name(m, i), NULL), "deg") == 0;
      if (angle != pass) continue;
      lines[nl + na] = (cli_plot_line){jn_mech_coord_name(m, i), jn_mech_coord_name(m, i), 0};
      *(pass ? &na : &nl) += 1;
    }
  const cli_plot_line br = {"mode", "branch: bit j set while damper j is in rebound", 0};
  cli_plot_panel panels[3];
  if (nl) panels[np++] = (cli_plot_panel){"position [m]", 1.0, nl, lines, 0};
  if (na) panels[np++] = (cli_plot_panel){"angle [deg]", 180.0 / JN_PI, na, lines + nl, 0};
  if (n_guards > 0)
    panels[np++] = (cli_plot_panel){"branch [-]", 1.0, 1, &br, cli_branch_ticks(n_guards)};
  char title[512];
  snprintf(title, sizeof title, "jounce simulate --model %s%s", a->c.m.model,
           a->c.m.linearized ? " --linearized" : "");
  const cli_plot_spec spec = {title, "t", "t [s]", np, panels, 1.0};
  int status = cli_plot(ctx, a->c.plot, a->c.out, &spec);
  free(lines);
  return status;
}

/* Runs one simulation as the arguments say. */
static int run(jn_ctx *ctx, const jn_model *model, void *args) {
  sim_args *a = args;
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  cli_out *traj = NULL, *events = NULL;
  double *y0 = NULL, *y = NULL;
  char *names = NULL;
  int status, b = 0;
  const jn_mech *mech = NULL;
  if ((status = cli_road_setup(ctx, &a->road, model, a->c.sim.t0, a->c.sim.t_end, &mech)) ||
      (status = cli_outputs_setup(ctx, &a->outs, model, mech)) ||
      (status = jn_mech_system(ctx, mech, 0, &sys)))
    goto cleanup;
  cli_road_opts(&a->road, &a->c.sim);
  const jn_system_desc *d = jn_system_get_desc(sys);
  y0 = calloc((size_t)d->n, sizeof *y0);
  y = calloc((size_t)d->n, sizeof *y);
  if (!y0 || !y) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  if ((status = cli_initial_state(ctx, model, sys, &a->c.m, y0)) ||
      (status = jn_sim_create(ctx, sys, &a->c.sim, &sim)))
    goto cleanup;
  /* "0x" and a hexadecimal digit per 4 guards, or a decimal int, and the nul */
  size_t name_len = (size_t)d->n_guards / 4 + 16;
  names = malloc(2 * name_len);
  if (!names) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  sink s = {NULL, NULL, d, 0, 0, a->c.max_rows, &a->outs, sim, names, names + name_len, name_len};
  if (a->c.out) {
    if (!(traj = cli_out_open(ctx, a->c.out))) {
      status = jn_ctx_status(ctx);
      goto cleanup;
    }
    s.traj = cli_out_file(traj);
    cli_csv_header_more(s.traj, d, a->outs.n, a->outs.names);
  }
  if (a->events) {
    if (!(events = cli_out_open(ctx, a->events))) {
      status = jn_ctx_status(ctx);
      goto cleanup;
    }
    s.events = cli_out_file(events);
    fprintf(s.events, "t,guard,direction,from,to\n");
  }
  jn_sim_set_output(sim, on_output, &s);
  jn_sim_set_event_handler(sim, on_event, &s);
  jn_bits *bits0 = NULL; /* the start rule's branch, for a model with wide branches */
  if (d->wide && (bits0 = calloc((size_t)JN_BITS_WORDS(d->n_guards), sizeof *bits0)) &&
      d->initial_bits && d->initial_bits(a->c.sim.t0, y0, bits0, d->user_data) != 0) {
    free(bits0);
    bits0 = NULL;
  }
  status = jn_sim_run(sim, y0, y, &b);
  if (status == JN_ERR_CALLBACK && ((s.traj && ferror(s.traj)) || (s.events && ferror(s.events))))
    status = jn_fail(ctx, JN_ERR_IO, "%s: write failed: %s",
                     s.traj && ferror(s.traj) ? a->c.out : a->events, strerror(errno));
  else if (status == JN_ERR_CALLBACK && s.switch_rows > s.max_rows)
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "more than %.0f rows at switches by t = %.9g; raise --max-rows (each of the "
                     "grid and the switch rows may have that many)",
                     s.max_rows, jn_sim_get_stats(sim)->t_final);
  int st_json = print_summary(a, d, sim, y, b, status, ctx, bits0);
  free(bits0);
  if (status == JN_OK) status = st_json;
  if (status == JN_OK && traj) {
    status = cli_out_commit(ctx, traj);
    traj = NULL;
  }
  if (status == JN_OK && events) {
    status = cli_out_commit(ctx, events);
    events = NULL;
  }
  if (status == JN_OK && a->c.plot) status = plot(ctx, a, model, d->n_guards);

cleanup:
  cli_out_abort(traj);
  cli_out_abort(events);
  free(y0);
  free(y);
  free(names);
  jn_sim_free(sim);
  jn_system_free(sys);
  cli_outputs_free(&a->outs);
  cli_road_free(ctx, &a->road);
  return status;
}

CLI_COMMAND(cmd_simulate, sim_args, .name = "simulate", .help = simulate_help,
            .groups = CLI_G_SIMULATE, .own = own_options, .opt = own_option, .check = check,
            .body = run, .defaults = defaults);
