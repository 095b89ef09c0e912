/* `jounce rom`: the reduced-order model on an NNM against the full model. The reduced
 * automaton (one manifold per branch, the master pair as its state) and the full model are run
 * by the same simulator from the same manifold point on the same output grid; every coordinate
 * is rebuilt from the master pair and the error is printed per coordinate. */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/modes_cli.h"
#include "jounce/limits.h"

static const char rom_help[] =
    "usage: jounce rom --model M --nnm J --amp A --t-end T [--order K] [--master NAME]\n"
    "                  [--dt-out H] [--out FILE.csv] [--plot FILE.svg|png|pdf]\n"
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
    "  --max-rows N   refuse a grid (--t-end / --dt-out) of more than N points (default 1e7)\n"
    "  --integrator I, --rtol R, --atol A   for both runs, as in simulate (defaults auto, 1e-10,\n"
    "                 1e-12)\n";

typedef struct {
  cli_model_args m;
  int nnm, order, have_amp, have_t;
  double amp, t_end, dt;
  const char *amp_text; /* its unit is checked against the master's once that is known */
  const char *master, *out, *plot;
  char plot_data[4200];
  double max_rows;
  jn_sim_opts sim; /* --integrator, --rtol, --atol: both runs */
  FILE *report;    /* the table: stdout, or stderr when --out is stdout */
} rom_args;

enum {
  OPT_SET = 256,
  OPT_NNM,
  OPT_AMP,
  OPT_TEND,
  OPT_ORDER,
  OPT_MASTER,
  OPT_DT,
  OPT_OUT,
  OPT_PLOT,
  OPT_MAXROWS,
  OPT_INT,
  OPT_RTOL,
  OPT_ATOL,
  OPT_HELP
};

static int parse(int argc, char **argv, rom_args *a) {
  static const struct option longopts[] = {{"model", required_argument, 0, 'm'},
                                           {"set", required_argument, 0, OPT_SET},
                                           {"nnm", required_argument, 0, OPT_NNM},
                                           {"amp", required_argument, 0, OPT_AMP},
                                           {"t-end", required_argument, 0, OPT_TEND},
                                           {"order", required_argument, 0, OPT_ORDER},
                                           {"master", required_argument, 0, OPT_MASTER},
                                           {"dt-out", required_argument, 0, OPT_DT},
                                           {"out", required_argument, 0, OPT_OUT},
                                           {"plot", required_argument, 0, OPT_PLOT},
                                           {"help", no_argument, 0, OPT_HELP},
                                           {"max-rows", required_argument, 0, OPT_MAXROWS},
                                           {"integrator", required_argument, 0, OPT_INT},
                                           {"rtol", required_argument, 0, OPT_RTOL},
                                           {"atol", required_argument, 0, OPT_ATOL},
                                           {0, 0, 0, 0}};
  int c, rc = EXIT_OK;
  opterr = 0;
  optind = 1;
  while (rc == EXIT_OK && (c = getopt_long(argc, argv, "m:h", longopts, NULL)) != -1) {
    switch (c) {
    case 'm': a->m.model = optarg; break;
    case OPT_SET: rc = cli_push(&a->m.sets, &a->m.n_sets, optarg) ? EXIT_OTHER : EXIT_OK; break;
    case OPT_NNM: rc = cli_int_opt("--nnm", optarg, 1, 1000, &a->nnm); break;
    case OPT_AMP:
      if (jn_parse_quantity(optarg, &a->amp) != JN_OK || !(fabs(a->amp) > 0))
        rc = cli_usage_error("rom", "--amp %s: not a non-zero number (SI, mm, cm, deg)", optarg);
      a->have_amp = 1;
      a->amp_text = optarg;
      break;
    case OPT_TEND:
      rc = cli_number("--t-end", optarg, 1e-9, 1e9, &a->t_end);
      a->have_t = 1;
      break;
    case OPT_ORDER: rc = cli_int_opt("--order", optarg, 1, JN_NNM_MAX_ORDER, &a->order); break;
    case OPT_MASTER: a->master = optarg; break;
    case OPT_DT: rc = cli_number("--dt-out", optarg, 1e-9, 1e9, &a->dt); break;
    case OPT_OUT: a->out = optarg; break;
    case OPT_PLOT: a->plot = optarg; break;
    case OPT_MAXROWS: rc = cli_max_rows_opt(optarg, &a->max_rows); break;
    case OPT_INT:
      if (jn_integrator_from_name(optarg, &a->sim.integrator) != JN_OK)
        rc = cli_usage_error("rom", "--integrator %s: unknown; allowed: %s", optarg,
                             cli_integrator_list());
      break;
    case OPT_RTOL: rc = cli_number("--rtol", optarg, 1e-14, 0.1, &a->sim.rtol); break;
    case OPT_ATOL: rc = cli_number("--atol", optarg, 1e-300, 1.0, &a->sim.atol); break;
    case OPT_HELP:
    case 'h': fputs(rom_help, stdout); return -1;
    default: return cli_usage_error("rom", "unknown or incomplete option '%s'", argv[optind - 1]);
    }
  }
  if (rc == EXIT_OK && optind < argc)
    rc = cli_usage_error("rom", "unexpected argument '%s'", argv[optind]);
  if (rc == EXIT_OK && (!a->m.model || !a->nnm || !a->have_amp || !a->have_t))
    rc = cli_usage_error("rom", "--model, --nnm, --amp and --t-end are required");
  if (rc == EXIT_OK)
    rc = cli_plot_with_data("rom", a->plot, &a->out, a->plot_data, sizeof a->plot_data);
  if (rc == EXIT_OK && a->dt > 0) rc = cli_check_rows("rom", 0, a->t_end, a->dt, a->max_rows);
  if (rc == EXIT_OK) {
    cli_files fs = {0};
    cli_files_model(&fs, a->m.model);
    cli_files_output(&fs, a->out == a->plot_data ? "--plot's data" : "--out", a->out);
    cli_files_plot(&fs, "--plot", a->plot, NULL);
    rc = cli_files_check("rom", &fs);
    a->report = cli_files_report(&fs);
  }
  return rc;
}

/* The comparison grid must resolve the fastest motion of the full model: a grid coarser than
 * a 20th of its shortest period aliases it (a run of 1e6 s compared every 500 s reported an
 * error of 1e-21), and at a 20th the grid's maximum of an oscillation at that period is
 * within 1.3 % of the true one. */
static int check_grid(jn_ctx *ctx, const rom_args *a, const jn_system *full, double dt) {
  double period = jn_system_get_desc(full)->min_period, limit = period / 20;
  if (dt <= limit) return JN_OK;
  if (a->dt > 0)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "--dt-out %g: the comparison grid would alias the motion (the full model's "
                   "shortest period is %.4g s); at most a 20th of it, %.4g s",
                   dt, period, limit);
  return jn_fail(ctx, JN_ERR_INPUT,
                 "--t-end %g: the default comparison grid, T/2000 = %g s, would alias the motion "
                 "(the full model's shortest period is %.4g s); give --dt-out %.4g or less, or a "
                 "shorter --t-end",
                 a->t_end, dt, period, limit);
}

/* No branch's manifold point at (A, 0) starts in that branch: the message names where each
 * one's start rule goes, as jounce settle does. */
static int no_start(jn_ctx *ctx, const rom_args *a, const jn_mech *m, const jn_rom *rom,
                    int master) {
  char list[1024] = "";
  size_t len = 0;
  int nb = 1 << jn_mech_n_guards(m);
  double w0[2] = {a->amp, 0.0}, y[JN_NNM_MAX_STATES];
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
                 a->amp, a->nnm, mn, a->amp, mn, list);
}

/* The two switch sequences side by side: how many, how many agree in order (the same branch
 * change), the largest time difference among those, and where they part. */
static int compare_switches(FILE *out, const jn_traj *r, const jn_traj *f) {
  long nr = jn_traj_n_events(r), nf = jn_traj_n_events(f), same = 0;
  double worst = 0.0, tr = 0.0, tf = 0.0;
  int fr = 0, tor = 0, ff = 0, tof = 0;
  for (; same < nr && same < nf; same++) {
    jn_traj_event(r, same, &tr, NULL, NULL, &fr, &tor);
    jn_traj_event(f, same, &tf, NULL, NULL, &ff, &tof);
    if (fr != ff || tor != tof) break;
    worst = fmax(worst, fabs(tr - tf));
  }
  fprintf(out, "switches: reduced %ld, full %ld; the first %ld agree in order", nr, nf, same);
  if (same) fprintf(out, " (largest time difference %.3g s)", worst);
  if (same < nr && same < nf) {
    fprintf(out, "; switch %ld differs: reduced %d -> %d at %.6g s, full %d -> %d at %.6g s",
            same + 1, fr, tor, tr, ff, tof, tf);
  } else if (same < nf) {
    jn_traj_event(f, same, &tf, NULL, NULL, &ff, &tof);
    fprintf(out, "; the full model goes on: %d -> %d at %.6g s", ff, tof, tf);
  } else if (same < nr) {
    jn_traj_event(r, same, &tr, NULL, NULL, &fr, &tor);
    fprintf(out, "; the reduced model goes on: %d -> %d at %.6g s", fr, tor, tr);
  }
  return fprintf(out, "\n") < 0 ? -1 : 0;
}

/* The master and the slave that moves most in the start branch's mode (reduced dashed against
 * full), and both branches as steps, from the CSV the command wrote. */
static int draw(jn_ctx *ctx, const rom_args *a, const jn_model *model, const jn_rom *rom, int b0) {
  const jn_mech *m = jn_model_mech(model);
  const jn_nnm *nn = jn_rom_manifold(rom, b0);
  int n = jn_mech_ndof(m), master = jn_nnm_master(nn, 0), slave = -1;
  double best = -1.0;
  for (int c = 0; c < n; c++) /* the largest linear coefficient on u */
    if (c != master && fabs(jn_nnm_coef(nn, c, 1)) > best)
      best = fabs(jn_nnm_coef(nn, c, 1)), slave = c;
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
  if (ng > 0) panels[np++] = (cli_plot_panel){"branch [-]", 1.0, 2, br, cli_branch_ticks(ng)};
  char title[600];
  snprintf(title, sizeof title, "jounce rom --model %s --nnm %d --amp %g (order %d)", a->m.model,
           a->nnm, a->amp, a->order);
  const cli_plot_spec spec = {title, "t", "t [s]", np, panels, 1.0};
  return cli_plot(ctx, a->plot, a->out, &spec);
}

int cmd_rom(int argc, char **argv) {
  rom_args a;
  memset(&a, 0, sizeof a);
  a.order = JN_NNM_DEFAULT_ORDER;
  a.max_rows = CLI_MAX_ROWS;
  jn_sim_opts_default(&a.sim);
  a.report = stdout;
  int rc = parse(argc, argv, &a), status = JN_OK;
  if (rc != EXIT_OK) {
    cli_model_args_free(&a.m);
    return rc < 0 ? EXIT_OK : rc;
  }
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  jn_rom *rom = NULL;
  jn_system *full = NULL;
  jn_sim *s_rom = NULL, *s_full = NULL;
  jn_traj *t_rom = NULL, *t_full = NULL;
  cli_out *out = NULL;
  if (!ctx) return cli_fail_status(JN_ERR_NOMEM, "out of memory");
  if ((status = cli_load_model(ctx, &a.m, &model))) goto cleanup;
  const jn_mech *m = jn_model_mech(model);
  int n = jn_mech_ndof(m), master = -1, b0;
  if (a.master && (status = mcli_coord(ctx, m, "--master", a.master, &master))) goto cleanup;
  if ((status = jn_rom_create(ctx, m, a.nnm, master, a.order, &rom)) ||
      (status = jn_mech_system(ctx, m, 0, &full)))
    goto cleanup;
  master = jn_nnm_master(jn_rom_manifold(rom, 0), 0);
  if ((status = cli_amplitude(ctx, "--amp", a.amp_text, model, master, &a.amp))) goto cleanup;
  jn_sim_opts o = a.sim;
  o.t_end = a.t_end;
  o.dt_out = a.dt > 0 ? a.dt : a.t_end / 2000;
  if ((status = check_grid(ctx, &a, full, o.dt_out))) goto cleanup;
  double w0[2] = {a.amp, 0.0}, y0[JN_NNM_MAX_STATES];
  jn_rom_start(rom, w0, y0, &b0);
  if (b0 < 0) {
    status = no_start(ctx, &a, m, rom, master);
    goto cleanup;
  }
  if ((status = jn_sim_create(ctx, jn_rom_system(rom), &o, &s_rom)) ||
      (status = jn_sim_create(ctx, full, &o, &s_full)) ||
      (status = jn_traj_create(ctx, 2, &t_rom)) || (status = jn_traj_create(ctx, 2 * n, &t_full)))
    goto cleanup;
  jn_traj_attach(t_rom, s_rom);
  jn_traj_attach(t_full, s_full);
  const jn_sim_stats *st;
  if ((status = jn_sim_run(s_rom, w0, NULL, NULL))) goto cleanup;
  st = jn_sim_get_stats(s_rom);
  double wall_rom = st->wall_time;
  long ev_rom = st->events;
  if ((status = jn_sim_run(s_full, y0, NULL, NULL))) goto cleanup;
  st = jn_sim_get_stats(s_full);
  if (a.out) {
    if (!(out = cli_out_open(ctx, a.out))) {
      status = jn_ctx_status(ctx);
      goto cleanup;
    }
    fprintf(cli_out_file(out), "t,u,v,rom_mode,mode");
    for (int c = 0; c < 2 * n; c++)
      fprintf(cli_out_file(out), ",%s%s_rom,%s%s", jn_mech_coord_name(m, c % n),
              c >= n ? "_dot" : "", jn_mech_coord_name(m, c % n), c >= n ? "_dot" : "");
    fprintf(cli_out_file(out), "\n");
  }
  double err[JN_NNM_MAX_STATES] = {0}, amp[JN_NNM_MAX_STATES] = {0}, y[JN_NNM_MAX_STATES];
  long i = 0, k = 0, rows = 0;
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
      err[c] = fmax(err[c], fabs(y[c] - yf[c]));
      amp[c] = fmax(amp[c], fabs(yf[c]));
    }
    if (out) {
      FILE *f = cli_out_file(out);
      fprintf(f, "%.10g,%.10g,%.10g,%d,%d", jn_traj_t(t_rom, i), w[0], w[1],
              jn_traj_branch(t_rom, i), jn_traj_branch(t_full, k));
      for (int c = 0; c < 2 * n; c++)
        fprintf(f, ",%.10g,%.10g", y[c], yf[c]);
      fprintf(f, "\n");
    }
    i++, k++, rows++;
  }
  fprintf(a.report,
          "%s NNM %d, order %d, master %s = %g from rest on the manifold of branch %d, "
          "t = 0 .. %g s\n",
          a.m.model, a.nnm, a.order, jn_mech_coord_name(m, master), a.amp, b0, a.t_end);
  fprintf(a.report,
          "reduced model: %ld switches, %.3g ms; full model: %ld switches, %.3g ms; %ld grid "
          "points compared\n",
          ev_rom, 1e3 * wall_rom, st->events, 1e3 * st->wall_time, rows);
  fprintf(a.report, "%-12s %14s %14s %12s\n", "state", "max |error|", "max |full|",
          "error/max(|full|, A/1000)");
  double worst = 0.0;
  for (int c = 0; c < 2 * n; c++) {
    /* a coordinate the mode leaves at rest (by symmetry) is judged against the master's scale */
    double rel = err[c] / fmax(amp[c], 1e-3 * fabs(a.amp));
    char nm[80];
    snprintf(nm, sizeof nm, "%s%s", jn_mech_coord_name(m, c % n), c >= n ? "_dot" : "");
    fprintf(a.report, "%-12s %14.4e %14.4e %12.4e\n", nm, err[c], amp[c], rel);
    worst = fmax(worst, c < n ? rel : 0.0);
  }
  fprintf(a.report, "worst position error relative to its own amplitude: %.3e\n", worst);
  compare_switches(a.report, t_rom, t_full);
  if (out) {
    status = cli_out_commit(ctx, out);
    out = NULL;
  }
  if (status == JN_OK && a.plot) status = draw(ctx, &a, model, rom, b0);

cleanup:
  if (status != JN_OK) rc = cli_fail(ctx);
  cli_out_abort(out);
  jn_traj_free(t_rom);
  jn_traj_free(t_full);
  jn_sim_free(s_rom);
  jn_sim_free(s_full);
  jn_system_free(full);
  jn_rom_free(rom);
  jn_model_free(model);
  jn_ctx_free(ctx);
  cli_model_args_free(&a.m);
  return rc;
}
