/* `jounce rom`: the reduced-order model on an NNM against the full model. The reduced
 * automaton (one manifold per branch, the master pair as its state) and the full model are run
 * by the same simulator from the same manifold point on the same output grid; every coordinate
 * is rebuilt from the master pair and the error is printed per coordinate. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/branch.h"
#include "cli/modes_cli.h"
#include "jounce/limits.h"

static const char rom_help[] =
    "usage: jounce rom --model M --nnm J --amp A --t-end T [--order K] [--master NAME]\n"
    "                  [--dt-out H] [--out FILE.csv] [--plot FILE.svg|png|pdf] [--json [FILE]]\n"
    "\n"
    "Integrates the one-degree-of-freedom dynamics u' = v, v' = f_k(X(u, v), Y(u, v)) on NNM J\n"
    "(the forces of the full model evaluated on the manifold), switching manifold at every\n"
    "damper switch of a piecewise model (guards V_e = 0 on the manifold, master pair kept),\n"
    "rebuilds every coordinate x_i = X_i(u, v), x_i' = Y_i(u, v), and compares with the full\n"
    "simulation from the same start (u = A, v = 0 on the manifold).\n"
    "\n"
    "  --model M, --set S.K=V   the model\n"
    "  --nnm J        the mode (1-based, by |lambda|; required)\n"
    "  --amp A        the master's initial displacement (SI, or m, mm, cm / rad, deg as the "
    "master; required)\n"
    "  --t-end T      end time, s (required; the runs start at 0)\n"
    "  --order K      series order of the manifolds (default 7)\n"
    "  --master NAME  master coordinate (default: the dominant one of the mode in branch 0)\n"
    "  --dt-out H     comparison grid, s (default T / 2000)\n"
    "  --out FILE     CSV t,u,v,rom_mode,mode, then <name>_rom,<name> per state (SI); '-' for\n"
    "                 stdout (the table then goes to stderr)\n"
    "  --plot FILE    the master, the slave that moves most and the branch, reduced against\n"
    "                 full (svg, png, pdf; script FILE.gp, data --out or FILE.csv beside it)\n"
    "  --plot-vars NAME  the slave coordinate --plot draws beside the master (default: the\n"
    "                 one that moves most in the start branch's mode)\n"
    "  --json [FILE]  the comparison as one JSON object, on stdout or into FILE\n"
    "  --max-rows N   refuse a grid (--t-end / --dt-out) of more than N points (default 1e7)\n"
    "  --integrator I, --rtol R, --atol A   for both runs, as in simulate (defaults auto, 1e-10,\n"
    "                 1e-12)\n"
    "  --h-fixed H, --max-steps N, --zeno-events N, --zeno-window W   as in simulate\n"
    "\n"
    "A run's warnings (loose tolerances, an unstable fixed step, energy rising in a passive\n"
    "model) are printed as 'jounce: warning: reduced model: ...' or '... full model: ...'.\n"
    "Exit status: 0 done, 2 bad input, 3 solver failure, 1 other.\n";

typedef struct {
  cli_common c; /* --model --set --t-end --dt-out --max-rows, the integrator, --out --plot
                 * --json, --nnm --order --master --amp --plot-vars */
  char plot_data[4200];
} rom_args;

/* --amp: its unit is checked against the master's once that is known */
static const cli_amp_rule rom_amp = {-INFINITY, INFINITY, 1,
                                     "not a non-zero number (SI, mm, cm, deg)"};

static int check(void *args) {
  rom_args *a = args;
  cli_common *c = &a->c;
  if (!c->nnm_given || !c->amp_text)
    return cli_usage_error("rom", "--model, --nnm, --amp and --t-end are required");
  if (c->dt_out_given && !(c->sim.dt_out > 0))
    return cli_usage_error("rom",
                           "--dt-out %g: the comparison grid needs a spacing > 0 (leave "
                           "it out for T / 2000)",
                           c->sim.dt_out);
  if (!c->dt_out_given) c->sim.dt_out = 0; /* T / 2000, once T is known */
  if (c->plot_vars && !c->plot) return cli_usage_error("rom", "--plot-vars needs --plot FILE");
  int rc = cli_plot_with_data("rom", c->plot, &c->out, a->plot_data, sizeof a->plot_data);
  if (rc != EXIT_OK) return rc;
  cli_files_output(&c->files, c->out == a->plot_data ? "--plot's data" : "--out", c->out);
  cli_files_plot(&c->files, "--plot", c->plot, NULL);
  return EXIT_OK;
}

/* The comparison grid must resolve the fastest motion of the full model: a grid coarser than
 * a 20th of its shortest period aliases it (a run of 1e6 s compared every 500 s reported an
 * error of 1e-21), and at a 20th the grid's maximum of an oscillation at that period is
 * within 1.3 % of the true one. */
static int check_grid(jn_ctx *ctx, const rom_args *a, const jn_system *full, double dt) {
  double period = jn_system_get_desc(full)->min_period, limit = period / 20;
  if (dt <= limit) return JN_OK;
  if (a->c.dt_out_given)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "--dt-out %g: the comparison grid would alias the motion (the full model's "
                   "shortest period is %.4g s); at most a 20th of it, %.4g s",
                   dt, period, limit);
  return jn_fail(ctx, JN_ERR_INPUT,
                 "--t-end %g: the default comparison grid, T/2000 = %g s, would alias the motion "
                 "(the full model's shortest period is %.4g s); give --dt-out %.4g or less, or a "
                 "shorter --t-end",
                 a->c.sim.t_end, dt, period, limit);
}

/* No branch's manifold point at (A, 0) starts in that branch: the message names where each
 * one's start rule goes, as jounce settle does. */
static int no_start(jn_ctx *ctx, const rom_args *a, const jn_mech *m, const jn_rom *rom,
                    int master) {
  char list[1024] = "";
  size_t len = 0;
  int ng = jn_mech_n_guards(m), nb = ng <= JN_TABLE_MAX_ENUM_GUARDS ? 1 << ng : 0;
  double w0[2] = {a->c.amp, 0.0}, y[JN_NNM_MAX_STATES];
  if (!nb)
    snprintf(list, sizeof list,
             "%d guards, too many to try each branch: none on the start rule's path from "
             "branch 0",
             ng);
  for (int b = 0; b < nb && len + 48 < sizeof list; b++) {
    jn_rom_rebuild(rom, w0, b, y);
    len += (size_t)snprintf(list + len, sizeof list - len, "%sbranch %d's point enters %d",
                            b ? "; " : "", b, jn_mech_initial_branch(m, y));
  }
  const char *mn = jn_mech_coord_name(m, master);
  return jn_fail(ctx, JN_ERR_INPUT,
                 "--amp %g: no branch is self-consistent for NNM %d at %s = %g, %s_dot = 0 "
                 "(%s): the reduced model would start on a manifold the full model leaves at "
                 "once; try another amplitude or sign (jounce settle shows the branches)",
                 a->c.amp, a->c.nnm, mn, a->c.amp, mn, list);
}

/* The two switch sequences side by side: how many, how many agree in order (the same branch
 * change), the largest time difference among those, and where they part. */
typedef struct {
  long n_rom, n_full, same;
  double worst;         /* the largest time difference among the agreeing ones, s */
  int part;             /* 0: no parting; 1: switch same + 1 differs; 2: the full goes on; 3: the
                         * reduced goes on */
  double t_rom, t_full; /* the parting switches' times */
  int from_rom, to_rom, from_full, to_full;
  /* beyond 30 guards the full model's branches are bit vectors and the reduced model's the
   * numbers of visited branches: the switches are compared guard by guard instead */
  const jn_system *full; /* NULL, or the full model whose guards are named */
  int g_rom, d_rom, g_full, d_full;
} switch_cmp;

static int same_switch(const switch_cmp *c) {
  if (c->full) return c->g_rom == c->g_full && c->d_rom == c->d_full;
  return c->from_rom == c->from_full && c->to_rom == c->to_full;
}

static void compare_switches(const jn_traj *r, const jn_traj *f, const jn_system *wide,
                             switch_cmp *c) {
  memset(c, 0, sizeof *c);
  c->full = wide;
  c->n_rom = jn_traj_n_events(r), c->n_full = jn_traj_n_events(f);
  for (; c->same < c->n_rom && c->same < c->n_full; c->same++) {
    jn_traj_event(r, c->same, &c->t_rom, &c->g_rom, &c->d_rom, &c->from_rom, &c->to_rom);
    jn_traj_event(f, c->same, &c->t_full, &c->g_full, &c->d_full, &c->from_full, &c->to_full);
    if (!same_switch(c)) break;
    c->worst = fmax(c->worst, fabs(c->t_rom - c->t_full));
  }
  if (c->same < c->n_rom && c->same < c->n_full) {
    c->part = 1;
  } else if (c->same < c->n_full) {
    c->part = 2;
    jn_traj_event(f, c->same, &c->t_full, &c->g_full, &c->d_full, &c->from_full, &c->to_full);
  } else if (c->same < c->n_rom) {
    c->part = 3;
    jn_traj_event(r, c->same, &c->t_rom, &c->g_rom, &c->d_rom, &c->from_rom, &c->to_rom);
  }
}

/* A switch as text: "3 -> 1", or "d5 rising" guard by guard. */
static const char *switch_text(const switch_cmp *c, int full, char *buf, size_t len) {
  if (c->full) {
    int g = full ? c->g_full : c->g_rom, d = full ? c->d_full : c->d_rom;
    snprintf(buf, len, "%s %s", jn_system_get_desc(c->full)->guard_names[g],
             d == JN_DIR_RISING ? "rising" : "falling");
  } else {
    snprintf(buf, len, "%d -> %d", full ? c->from_full : c->from_rom,
             full ? c->to_full : c->to_rom);
  }
  return buf;
}

static void print_switches(FILE *out, const switch_cmp *c) {
  char r[160], f[160];
  fprintf(out, "switches: reduced %ld, full %ld; the first %ld agree in order", c->n_rom, c->n_full,
          c->same);
  if (c->same) fprintf(out, " (largest time difference %.3g s)", c->worst);
  if (c->part == 1)
    fprintf(out, "; switch %ld differs: reduced %s at %.6g s, full %s at %.6g s", c->same + 1,
            switch_text(c, 0, r, sizeof r), c->t_rom, switch_text(c, 1, f, sizeof f), c->t_full);
  else if (c->part == 2)
    fprintf(out, "; the full model goes on: %s at %.6g s", switch_text(c, 1, f, sizeof f),
            c->t_full);
  else if (c->part == 3)
    fprintf(out, "; the reduced model goes on: %s at %.6g s", switch_text(c, 0, r, sizeof r),
            c->t_rom);
  fprintf(out, "\n");
}

/* One switch of a parting, as JSON: its time and branches (or guard and direction). */
static void add_switch(cJSON *o, const char *key, const switch_cmp *c, int full) {
  cJSON *s = cJSON_AddObjectToObject(o, key);
  cJSON_AddNumberToObject(s, "t", full ? c->t_full : c->t_rom);
  if (c->full) {
    int g = full ? c->g_full : c->g_rom, d = full ? c->d_full : c->d_rom;
    cJSON_AddStringToObject(s, "guard", jn_system_get_desc(c->full)->guard_names[g]);
    cJSON_AddStringToObject(s, "direction", d == JN_DIR_RISING ? "rising" : "falling");
    return;
  }
  cJSON_AddNumberToObject(s, "from", full ? c->from_full : c->from_rom);
  cJSON_AddNumberToObject(s, "to", full ? c->to_full : c->to_rom);
}

static cJSON *switches_json(const switch_cmp *c) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddNumberToObject(o, "reduced", (double)c->n_rom);
  cJSON_AddNumberToObject(o, "full", (double)c->n_full);
  cJSON_AddNumberToObject(o, "agree", (double)c->same);
  if (c->same)
    cJSON_AddNumberToObject(o, "largest_time_difference", c->worst);
  else
    cJSON_AddNullToObject(o, "largest_time_difference");
  if (c->part == 1 || c->part == 3) add_switch(o, "reduced_next", c, 0);
  if (c->part == 1 || c->part == 2) add_switch(o, "full_next", c, 1);
  return o;
}

/* The master and a slave (--plot-vars, else the one that moves most in the start branch's
 * mode), reduced dashed against full, and both branches as steps, from the CSV the command
 * wrote. */
static int draw(jn_ctx *ctx, const rom_args *a, const jn_model *model, const jn_rom *rom, int b0,
                int slave) {
  const jn_mech *m = jn_model_mech(model);
  const jn_nnm *nn = jn_rom_manifold(rom, b0);
  int n = jn_mech_ndof(m), master = jn_nnm_master(nn, 0);
  int most = -1;
  double best = -1.0;
  for (int c = 0; c < n; c++) /* the largest linear coefficient on u */
    if (c != master && fabs(jn_nnm_coef(nn, c, 1)) > best)
      best = fabs(jn_nnm_coef(nn, c, 1)), most = c;
  if (slave < 0) slave = most;
  int shown[2] = {master, slave}, np = 0;
  cli_plot_twin_panel tw[2];
  cli_plot_panel panels[3];
  for (int p = 0; p < 2; p++) {
    if (shown[p] < 0) continue;
    cli_plot_twin(model, jn_mech_coord_name(m, shown[p]), "_rom", "full model",
                  "reduced (on the NNM)", &tw[p]);
    panels[np++] = tw[p].panel;
  }
  const cli_plot_line br[2] = {{"mode", "full model", 0}, {"rom_mode", "reduced", 1}};
  int ng = jn_mech_n_guards(m);
  /* beyond 30 guards the CSV names the branches as 0x... text, not numbers to draw */
  if (ng > 0 && ng <= JN_BRANCH_MAX_BITS)
    panels[np++] = (cli_plot_panel){"branch [-]", 1.0, 2, br, cli_branch_ticks(ng)};
  char title[600];
  snprintf(title, sizeof title, "jounce rom --model %s --nnm %d --amp %g (order %d)", a->c.m.model,
           a->c.nnm, a->c.amp, a->c.order);
  const cli_plot_spec spec = {title, "t", "t [s]", np, panels, 1.0};
  return cli_plot(ctx, a->c.plot, a->c.out, &spec);
}

/* What the two runs measured, for the table or the JSON. */
typedef struct {
  int master, b0;
  char b0_name[CLI_BRANCH_NAME_MAX];
  long rows;
  double err[JN_NNM_MAX_STATES], amp[JN_NNM_MAX_STATES], worst;
  jn_sim_stats st_rom, st_full;
  switch_cmp sw;
} rom_result;

/* The relative error of state c: a coordinate the mode leaves at rest (by symmetry) is judged
 * against the master's scale. */
static double rel_error(const rom_args *a, const rom_result *r, int c) {
  return r->err[c] / fmax(r->amp[c], 1e-3 * fabs(a->c.amp));
}

static void state_name(const jn_mech *m, int c, char *nm, size_t size) {
  int n = jn_mech_ndof(m);
  snprintf(nm, size, "%s%s", jn_mech_coord_name(m, c % n), c >= n ? "_dot" : "");
}

static void print_table(const rom_args *a, const jn_mech *m, const rom_result *r) {
  FILE *f = a->c.report;
  int n = jn_mech_ndof(m);
  fprintf(f,
          "%s NNM %d, order %d, master %s = %g from rest on the manifold of branch %s, "
          "t = 0 .. %g s\n",
          a->c.m.model, a->c.nnm, a->c.order, jn_mech_coord_name(m, r->master), a->c.amp,
          r->b0_name, a->c.sim.t_end);
  fprintf(f,
          "reduced model: %ld switches, %.3g ms; full model: %ld switches, %.3g ms; %ld grid "
          "points compared\n",
          r->st_rom.events, 1e3 * r->st_rom.wall_time, r->st_full.events,
          1e3 * r->st_full.wall_time, r->rows);
  fprintf(f, "%-12s %14s %14s %12s\n", "state", "max |error|", "max |full|",
          "error/max(|full|, A/1000)");
  for (int c = 0; c < 2 * n; c++) {
    char nm[80];
    state_name(m, c, nm, sizeof nm);
    fprintf(f, "%-12s %14.4e %14.4e %12.4e\n", nm, r->err[c], r->amp[c], rel_error(a, r, c));
  }
  fprintf(f, "worst position error relative to its own amplitude: %.3e\n", r->worst);
  print_switches(f, &r->sw);
}

static int print_json(jn_ctx *ctx, const rom_args *a, const jn_mech *m, const rom_result *r,
                      const jn_sim *s_rom, const jn_sim *s_full, double dt) {
  cJSON *root = cJSON_CreateObject(), *states = cJSON_CreateArray();
  int n = jn_mech_ndof(m);
  cJSON_AddStringToObject(root, "model", a->c.m.model);
  cJSON_AddNumberToObject(root, "nnm", a->c.nnm);
  cJSON_AddNumberToObject(root, "order", a->c.order);
  cJSON_AddStringToObject(root, "master", jn_mech_coord_name(m, r->master));
  cJSON_AddNumberToObject(root, "amp", a->c.amp);
  /* as every branch in JSON: the number below 2^30, else the 0x text */
  if (strncmp(r->b0_name, "0x", 2) != 0)
    cJSON_AddNumberToObject(root, "start_branch", strtod(r->b0_name, NULL));
  else
    cJSON_AddStringToObject(root, "start_branch", r->b0_name);
  cJSON_AddNumberToObject(root, "t_end", a->c.sim.t_end);
  cJSON_AddNumberToObject(root, "dt_out", dt);
  cJSON_AddStringToObject(root, "integrator", jn_integrator_name(a->c.sim.integrator));
  cJSON_AddNumberToObject(root, "rtol", a->c.sim.rtol);
  cJSON_AddNumberToObject(root, "atol", a->c.sim.atol);
  cJSON_AddNumberToObject(root, "grid_points", (double)r->rows);
  const jn_sim_stats *st[2] = {&r->st_rom, &r->st_full};
  for (int k = 0; k < 2; k++) {
    cJSON *o = cJSON_AddObjectToObject(root, k ? "full" : "reduced");
    cJSON_AddNumberToObject(o, "switches", (double)st[k]->events);
    cJSON_AddNumberToObject(o, "steps", (double)st[k]->steps);
    cJSON_AddStringToObject(o, "integrator_used", jn_integrator_name(st[k]->integrator));
    cJSON_AddNumberToObject(o, "wall_time", st[k]->wall_time);
  }
  for (int c = 0; c < 2 * n; c++) {
    char nm[80];
    state_name(m, c, nm, sizeof nm);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "state", nm);
    cJSON_AddNumberToObject(o, "max_error", r->err[c]);
    cJSON_AddNumberToObject(o, "max_full", r->amp[c]);
    cJSON_AddNumberToObject(o, "relative_error", rel_error(a, r, c));
    cJSON_AddItemToArray(states, o);
  }
  cJSON_AddItemToObject(root, "states", states);
  cJSON_AddNumberToObject(root, "worst_relative_position_error", r->worst);
  cJSON_AddItemToObject(root, "switches", switches_json(&r->sw));
  cJSON *w = cJSON_AddArrayToObject(root, "warnings");
  cli_json_warnings(w, s_rom, "reduced model");
  cli_json_warnings(w, s_full, "full model");
  return cli_write_json(ctx, a->c.json, root);
}

/* The reduced and the full run from the same manifold point, compared on the grid. */
static int rom_body(jn_ctx *ctx, const jn_model *model, void *args) {
  rom_args *a = args;
  int status = JN_OK;
  jn_rom *rom = NULL;
  jn_system *full = NULL;
  jn_sim *s_rom = NULL, *s_full = NULL;
  jn_traj *t_rom = NULL, *t_full = NULL;
  cli_out *out = NULL;
  jn_bits *fbits = NULL;
  rom_result r;
  memset(&r, 0, sizeof r);
  const jn_mech *m = jn_model_mech(model);
  int n = jn_mech_ndof(m), master = -1, slave = -1;
  if (a->c.master && (status = mcli_coord(ctx, m, "--master", a->c.master, &master))) goto cleanup;
  if (a->c.plot_vars && (status = mcli_coord(ctx, m, "--plot-vars", a->c.plot_vars, &slave)))
    goto cleanup;
  if ((status = jn_rom_create(ctx, m, a->c.nnm, master, a->c.order, &rom)) ||
      (status = jn_mech_system(ctx, m, 0, &full)))
    goto cleanup;
  master = r.master = jn_nnm_master(jn_rom_manifold(rom, 0), 0);
  if (slave >= 0 && slave == master) {
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "--plot-vars %s is the master, drawn anyway; choose a slave coordinate",
                     a->c.plot_vars);
    goto cleanup;
  }
  if ((status = cli_amplitude(ctx, "--amp", a->c.amp_text, model, master, &a->c.amp))) goto cleanup;
  jn_sim_opts o = a->c.sim;
  o.dt_out = a->c.dt_out_given ? a->c.sim.dt_out : a->c.sim.t_end / 2000;
  if ((status = check_grid(ctx, a, full, o.dt_out))) goto cleanup;
  double w0[2] = {a->c.amp, 0.0}, y0[JN_NNM_MAX_STATES];
  jn_rom_start(rom, w0, y0, &r.b0);
  if (r.b0 < 0) {
    status = no_start(ctx, a, m, rom, master);
    goto cleanup;
  }
  jn_rom_branch_name(rom, r.b0, r.b0_name, sizeof r.b0_name);
  int ng = jn_mech_n_guards(m), wide = ng > JN_BRANCH_MAX_BITS;
  /* wide: the full model's branch, from its start rule and the guards it reports crossing */
  if (wide && (!(fbits = calloc((size_t)JN_BITS_WORDS(ng), sizeof *fbits)) ||
               jn_mech_initial_bits(m, y0, fbits) != JN_OK)) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  if ((status = jn_sim_create(ctx, jn_rom_system(rom), &o, &s_rom)) ||
      (status = jn_sim_create(ctx, full, &o, &s_full)) ||
      (status = jn_traj_create(ctx, 2, &t_rom)) || (status = jn_traj_create(ctx, 2 * n, &t_full)))
    goto cleanup;
  jn_traj_attach(t_rom, s_rom);
  jn_traj_attach(t_full, s_full);
  if ((status = jn_sim_run(s_rom, w0, NULL, NULL))) goto cleanup;
  r.st_rom = *jn_sim_get_stats(s_rom);
  if ((status = jn_sim_run(s_full, y0, NULL, NULL))) goto cleanup;
  r.st_full = *jn_sim_get_stats(s_full);
  if (a->c.out) {
    if (!(out = cli_out_open(ctx, a->c.out))) {
      status = jn_ctx_status(ctx);
      goto cleanup;
    }
    fprintf(cli_out_file(out), "t,u,v,rom_mode,mode");
    for (int c = 0; c < 2 * n; c++)
      fprintf(cli_out_file(out), ",%s%s_rom,%s%s", jn_mech_coord_name(m, c % n),
              c >= n ? "_dot" : "", jn_mech_coord_name(m, c % n), c >= n ? "_dot" : "");
    fprintf(cli_out_file(out), "\n");
  }
  double y[JN_NNM_MAX_STATES], pair[2 * JN_NNM_MAX_STATES];
  long i = 0, k = 0, fe = 0;
  char rn[CLI_BRANCH_NAME_MAX], fn[CLI_BRANCH_NAME_MAX];
  /* walk both grids together (event rows differ between the two runs) */
  while (i < jn_traj_len(t_rom) && k < jn_traj_len(t_full)) {
    if (jn_traj_kind(t_rom, i) != JN_OUT_GRID) {
      i++;
      continue;
    }
    if (jn_traj_kind(t_full, k) != JN_OUT_GRID) {
      k++;
      continue;
    }
    const double *w = jn_traj_y(t_rom, i), *yf = jn_traj_y(t_full, k);
    jn_rom_rebuild(rom, w, jn_traj_branch(t_rom, i), y);
    for (int c = 0; c < 2 * n; c++) {
      r.err[c] = fmax(r.err[c], fabs(y[c] - yf[c]));
      r.amp[c] = fmax(r.amp[c], fabs(yf[c]));
    }
    if (out) {
      FILE *f = cli_out_file(out);
      jn_rom_branch_name(rom, jn_traj_branch(t_rom, i), rn, sizeof rn);
      if (wide) {
        /* the crossings before this row (one at the row's own time is handled after it) */
        for (double te; fe < jn_traj_n_events(t_full); fe++) {
          int g, d;
          jn_traj_event(t_full, fe, &te, &g, &d, NULL, NULL);
          if (!(te < jn_traj_t(t_full, k))) break;
          if (d == JN_DIR_RISING)
            fbits[g >> 6] |= (jn_bits)1 << (g & 63);
          else
            fbits[g >> 6] &= ~((jn_bits)1 << (g & 63));
        }
        cli_bits_name(fbits, ng, fn, sizeof fn);
      } else {
        snprintf(fn, sizeof fn, "%d", jn_traj_branch(t_full, k));
      }
      fprintf(f, "%.10g,%.10g,%.10g,%s,%s", jn_traj_t(t_rom, i), w[0], w[1], rn, fn);
      for (int c = 0; c < 2 * n; c++) /* each state reduced beside full */
        pair[2 * c] = y[c], pair[2 * c + 1] = yf[c];
      cli_csv_values(f, pair, 4 * n, 10);
      fprintf(f, "\n");
    }
    i++, k++, r.rows++;
  }
  for (int c = 0; c < n; c++)
    r.worst = fmax(r.worst, rel_error(a, &r, c));
  compare_switches(t_rom, t_full, wide ? full : NULL, &r.sw);
  cli_warn_sim(s_rom, "reduced model");
  cli_warn_sim(s_full, "full model");
  if (a->c.json)
    status = print_json(ctx, a, m, &r, s_rom, s_full, o.dt_out);
  else
    print_table(a, m, &r);
  if (status == JN_OK && out) {
    status = cli_out_commit(ctx, out);
    out = NULL;
  }
  if (status == JN_OK && a->c.plot) status = draw(ctx, a, model, rom, r.b0, slave);

cleanup:
  free(fbits);
  cli_out_abort(out);
  jn_traj_free(t_rom);
  jn_traj_free(t_full);
  jn_sim_free(s_rom);
  jn_sim_free(s_full);
  jn_system_free(full);
  jn_rom_free(rom);
  return status;
}

CLI_COMMAND(cmd_rom, rom_args, .name = "rom", .help = rom_help,
            .groups = CLI_G_MODEL | CLI_G_RUN | CLI_G_SOLVER | CLI_G_TEND_REQUIRED | CLI_G_OUT |
                      CLI_G_PLOT | CLI_G_JSON | CLI_G_NNM | CLI_G_MASTER | CLI_G_AMP |
                      CLI_G_PLOT_VARS,
            .check = check, .body = rom_body, .amp = &rom_amp);
