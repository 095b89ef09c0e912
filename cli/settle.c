/* `jounce settle`: the paper's Section 4 as a measurement. The run starts on NNM J of a
 * self-consistent branch at u = A, v = 0, every damper switch is located, and for every switch
 * the command reports delta just after it, the time-to-settle onto NNM J of the new branch and
 * delta just before the next switch (definitions in the design notes); delta(t) goes to a CSV
 * and a figure (log delta with the switches marked, the motion against the manifold of the
 * active branch, as in Figs. 13, 14 and 19). Where the series cannot resolve delta down to the
 * tolerance at the amplitude reached, the command says so with the measured invariance
 * residual. With --sweep it runs a sweep of the `settle` job through the sweep engine
 * (sweep_execute), as jounce sweep --job settle would. */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/modes_cli.h"
#include "cli/settle_cli.h"
#include "cli/sweep.h"
#include "jounce/limits.h"

static const char settle_help[] =
    "usage: jounce settle --model M --nnm J --amp A [--order K] [--tol T] [--t-end T]\n"
    "                     [--branch B] [--master NAME] [--out FILE.csv] [--json [FILE]]\n"
    "                     [--plot FILE.svg|png|pdf [--plot-vars NAME]]\n"
    "       jounce settle --model M --nnm J --amp A ... --sweep KEY=FROM:TO:N ... --out MAP.csv\n"
    "\n"
    "Starts model M on its nonlinear normal mode J at master amplitude A (u = A, v = 0), runs it\n"
    "with every damper switch located, and for every switch reports the time, the branches, the\n"
    "deviation delta just after the switch from NNM J of the new branch, the time-to-settle\n"
    "tau (the smallest tau >= 0 with delta <= T from t_s + tau to the next switch; null when\n"
    "delta does not stay below T before it) and delta just before the next switch.\n"
    "delta = |r| / |s|: r the slave residuals x_i - X_i(u, v), (x_i' - Y_i(u, v)) / w, s the "
    "state\n"
    "with velocities / w, w = |lambda| of NNM J in the branch (see docs/settle.md).\n"
    "\n"
    "  --model M, --set S.K=V  the model, as for simulate\n"
    "  --nnm J          the mode (1-based, numbered by |lambda| in each branch; required)\n"
    "  --amp A          master amplitude at the start, SI or with a unit of the master\n"
    "                   (m, mm, cm for a length, rad, deg for an angle; required)\n"
    "  --order K        NNM series order, 1 .. 40 (default 7)\n"
    "  --master NAME    the master coordinate (default: the one that dominates mode J in\n"
    "                   branch 0; the same master in every branch)\n"
    "  --tol T          settle tolerance on delta (default 1e-3)\n"
    "  --t-end T        end of the run, s (default: five periods of NNM J in the start branch)\n"
    "  --branch B       start branch; it must be self-consistent: the start rule puts the\n"
    "                   manifold point at (A, 0) of B's NNM in B (default: the lowest such)\n"
    "  --dt-out H       output grid, s (default 1e-3); tau is located between grid points\n"
    "  --max-rows N     refuse a grid (--t-end / --dt-out) of more than N points (default 1e7)\n"
    "  --rtol R --atol A --integrator I   as in simulate (defaults 1e-10, 1e-12, auto)\n"
    "  --h-fixed H, --max-steps N, --zeno-events N, --zeno-window W   as in simulate\n"
    "  --out FILE       delta(t) as CSV: t,mode,kind,delta,u,v, then per slave coordinate c:\n"
    "                   c,c_nnm,c_dot,c_dot_nnm (the state and the manifold point of the branch\n"
    "                   in column mode at (u, v)); kind 0 grid point, 1 just after a switch,\n"
    "                   2 just before it (SI units); '-' for stdout (the table then goes to\n"
    "                   stderr)\n"
    "  --json [FILE]    the analysis as one JSON object, on stdout or into FILE\n"
    "  --plot FILE      delta(t) on a log scale with the switches and T marked, and the motion\n"
    "                   of coordinate --plot-vars (default: the slave that moves most in the "
    "mode)\n"
    "                   against the manifold of the active branch; the data is FILE's sibling\n"
    "                   .csv, the gnuplot script its sibling .gp\n"
    "  --plot-vars NAME the coordinate --plot draws (the old spelling --show still works)\n"
    "  --sweep KEY=...  a map: one row per combination (KEY = amp or set.SECTION.KEY, as in\n"
    "                   jounce sweep); --out is then the map, --threads N (default: all\n"
    "                   cores), --quiet (no progress line) and --timing (a wall_time column,\n"
    "                   s) apply\n"
    "\n"
    "For every branch visited the invariance residual of eq. (3.3) is measured over the disc\n"
    "|(u, v / w)| <= the largest amplitude reached there; where residual / amplitude exceeds T,\n"
    "delta cannot be resolved down to T, the settle times depend on the order, and a warning\n"
    "says so. Exit status: 0 done, 2 bad input (none self-consistent, ...), 3 solver failure.\n";

typedef struct {
  cli_common c;     /* --model --set --t-end --dt-out --max-rows, the integrator, --out --plot
                     * --json, --nnm --order --master --amp --plot-vars, --threads --quiet --timing */
  jn_settle_opts o; /* the mode's options are copied in by the body */
  cli_branch br;    /* --branch (any width), resolved against the model by the body */
  const char **sweeps;
  int n_sweeps;
} settle_args;

/* --amp: its unit is checked against the master's once that is known */
static const cli_amp_rule settle_amp = {
    -10, 10, 1, "expected a non-zero amplitude, |A| <= 10 (SI, or with mm, cm, deg)"};

enum { OPT_TOL = CLI_OWN, OPT_BRANCH, OPT_SHOW, OPT_SWEEP };

static const struct option own_options[] = {{"tol", required_argument, 0, OPT_TOL},
                                            {"branch", required_argument, 0, OPT_BRANCH},
                                            {"show", required_argument, 0, OPT_SHOW}, /* old */
                                            {"sweep", required_argument, 0, OPT_SWEEP},
                                            {0, 0, 0, 0}};

static int own_option(void *args, int code, const char *arg) {
  settle_args *a = args;
  switch (code) {
  case OPT_TOL: return cli_number("--tol", arg, 1e-14, 1, &a->o.tol);
  case OPT_BRANCH: a->br.text = arg; break;
  case OPT_SHOW: a->c.plot_vars = arg; break; /* --plot-vars */
  default: return cli_push(&a->sweeps, &a->n_sweeps, arg) ? EXIT_OTHER : EXIT_OK;
  }
  return EXIT_OK;
}

static int check(void *args) {
  settle_args *a = args;
  cli_common *c = &a->c;
  if (!c->nnm_given) return cli_usage_error("settle", "--nnm J is required");
  if (!c->amp_text) return cli_usage_error("settle", "--amp A is required");
  if (!(c->sim.dt_out > 0))
    return cli_usage_error("settle", "--dt-out %g: the grid of delta needs a spacing > 0",
                           c->sim.dt_out);
  if (c->plot_vars && !c->plot)
    return cli_usage_error("settle", "--plot-vars chooses what --plot draws");
  if (a->n_sweeps) {
    if (!c->out) return cli_usage_error("settle", "--sweep needs --out MAP.csv for the map");
    if (c->json || c->plot || c->master)
      return cli_usage_error("settle", "--sweep writes a map: drop --json, --plot and --master");
    return EXIT_OK; /* a map's files are the sweep's to check */
  }
  if (c->threads || c->quiet || c->timing)
    return cli_usage_error("settle", "--threads, --quiet and --timing go with --sweep");
  return cli_files_out_and_plot(&c->files, "settle", c->out, c->plot);
}

/* ---- the delta(t) file ------------------------------------------------------------------ */

typedef struct {
  FILE *f[2];
  const jn_mech *m;
  int n, master;
} sink;

static int on_delta(double t, const double *y, int branch, const jn_bits *bits, int kind,
                    const double *w, const double *ym, double delta, void *ud) {
  sink *s = ud;
  char bn[CLI_BRANCH_NAME_MAX];
  (void)branch; /* the bits name it for every width (the int form where it fits) */
  cli_bits_name(bits, jn_mech_n_guards(s->m), bn, sizeof bn);
  for (int k = 0; k < 2; k++) {
    FILE *f = s->f[k];
    if (!f) continue;
    /* the file's precision: t, u, v at 15 digits, delta at 11, the slaves at 12 */
    cli_csv_lead(f, t);
    fprintf(f, ",%s,%d", bn, kind);
    cli_csv_values(f, &delta, 1, 11);
    cli_csv_values(f, w, 2, 15);
    for (int i = 0; i < s->n; i++)
      if (i != s->master)
        cli_csv_values(f, (const double[4]){y[i], ym[i], y[s->n + i], ym[s->n + i]}, 4, 12);
    fputc('\n', f);
    if (ferror(f)) return 1;
  }
  return 0;
}

static void csv_header(FILE *f, const jn_mech *m, int master) {
  static const char *const fixed[] = {"t", "mode", "kind", "delta", "u", "v"};
  static const char *const per_slave[] = {"", "_nnm", "_dot", "_dot_nnm"};
  for (int k = 0; k < 6; k++)
    fprintf(f, "%s%s", k ? "," : "", fixed[k]);
  cli_csv_coord_names(f, m, master, 4, per_slave);
  fputc('\n', f);
}

/* ---- output ----------------------------------------------------------------------------- */

static cJSON *num_or_null(double v) {
  return isnan(v) ? cJSON_CreateNull() : cJSON_CreateNumber(v);
}

static int print_json(jn_ctx *ctx, const settle_args *a, const jn_settle *s,
                      const jn_settle_residual *res, int nres, const char *warning) {
  jn_nnm_table *t = jn_settle_table(s);
  const jn_mech *m = jn_nnm_table_mech(t);
  settle_summary su;
  settle_summarise(s, &su);
  cJSON *root = cJSON_CreateObject();
  cJSON_AddStringToObject(root, "model", a->c.m.model);
  cJSON_AddNumberToObject(root, "nnm", a->o.nnm);
  cJSON_AddNumberToObject(root, "order", a->o.order);
  cJSON_AddStringToObject(root, "master", jn_mech_coord_name(m, jn_nnm_table_master(t)));
  cJSON_AddNumberToObject(root, "amp", a->o.amp);
  cJSON_AddNumberToObject(root, "tol", a->o.tol);
  cJSON_AddNumberToObject(root, "t_end", jn_settle_t_end(s));
  cJSON_AddNumberToObject(root, "dt_out", a->o.sim.dt_out);
  cJSON_AddNumberToObject(root, "rtol", a->o.sim.rtol);
  cJSON_AddNumberToObject(root, "atol", a->o.sim.atol);
  int ng = jn_mech_n_guards(m);
  cJSON *cons = cJSON_AddArrayToObject(root, "consistent_branches");
  for (int i = 0; i < jn_settle_n_consistent(s); i++)
    cJSON_AddItemToArray(cons, cli_bits_json(jn_settle_consistent_bits(s, i), ng));
  cJSON_AddItemToObject(root, "initial_branch", cli_bits_json(jn_settle_initial_bits(s), ng));
  cJSON_AddStringToObject(root, "initial_branch_choice",
                          a->br.text                       ? "--branch"
                          : ng <= JN_TABLE_MAX_ENUM_GUARDS ? "lowest self-consistent"
                                                           : "start rule from branch 0");
  const jn_settle_segment *g0 = jn_settle_segment_at(s, 0);
  if (g0) {
    cJSON *st = cJSON_AddObjectToObject(root, "start");
    cJSON_AddNumberToObject(st, "t", g0->t);
    cJSON_AddItemToObject(st, "branch", cli_bits_json(g0->to_bits, ng));
    cJSON_AddNumberToObject(st, "delta", g0->delta_after);
    cJSON_AddItemToObject(st, "tau", num_or_null(g0->tau));
    cJSON_AddNumberToObject(st, "t_next", g0->t_next);
    cJSON_AddNumberToObject(st, "delta_before_next", g0->delta_before_next);
    cJSON_AddNumberToObject(st, "delta_max", g0->delta_max);
  }
  cJSON *sw = cJSON_AddArrayToObject(root, "switches");
  for (int i = 1; i < jn_settle_n_segments(s); i++) {
    const jn_settle_segment *g = jn_settle_segment_at(s, i);
    cJSON *e = cJSON_CreateObject();
    cJSON_AddNumberToObject(e, "t", g->t);
    cJSON_AddItemToObject(e, "from", cli_bits_json(g->from_bits, ng));
    cJSON_AddItemToObject(e, "to", cli_bits_json(g->to_bits, ng));
    cJSON_AddNumberToObject(e, "delta_after", g->delta_after);
    cJSON_AddItemToObject(e, "tau", num_or_null(g->tau));
    cJSON_AddNumberToObject(e, "t_next", g->t_next);
    cJSON_AddStringToObject(e, "next", g->next_is_switch ? "switch" : "end");
    cJSON_AddNumberToObject(e, "delta_before_next", g->delta_before_next);
    cJSON_AddNumberToObject(e, "delta_max", g->delta_max);
    cJSON_AddNumberToObject(e, "amp_max", g->amp_max);
    cJSON_AddItemToArray(sw, e);
  }
  cJSON *sm = cJSON_AddObjectToObject(root, "summary");
  cJSON_AddNumberToObject(sm, "n_switches", su.n_switches);
  cJSON_AddItemToObject(sm, "first_tau", num_or_null(su.first_tau));
  cJSON_AddItemToObject(sm, "mean_tau", num_or_null(su.mean_tau));
  cJSON_AddNumberToObject(sm, "n_settled", su.n_settled);
  cJSON_AddItemToObject(sm, "delta_after_first_switch", num_or_null(su.delta_after_first));
  cJSON *rel = cJSON_AddObjectToObject(root, "series_check");
  cJSON_AddBoolToObject(rel, "reliable", jn_settle_reliable(res, nres, a->o.tol));
  cJSON *br = cJSON_AddArrayToObject(rel, "branches");
  for (int i = 0; i < nres; i++) {
    cJSON *e = cJSON_CreateObject();
    cJSON_AddItemToObject(e, "branch", cli_bits_json(res[i].bits, ng));
    cJSON_AddNumberToObject(e, "amp", res[i].amp);
    cJSON_AddNumberToObject(e, "residual", res[i].residual);
    cJSON_AddNumberToObject(e, "relative_residual", res[i].relative);
    cJSON_AddItemToArray(br, e);
  }
  if (warning) cJSON_AddStringToObject(rel, "warning", warning);
  const jn_sim_stats *st = jn_settle_stats(s);
  cJSON_AddNumberToObject(root, "steps", (double)st->steps);
  cJSON_AddNumberToObject(root, "nnms_computed", jn_nnm_table_n_computed(t));
  cli_json_warnings(cJSON_AddArrayToObject(root, "warnings"), jn_settle_sim(s), NULL);
  return cli_write_json(ctx, a->c.json, root);
}

static void print_text(const settle_args *a, const jn_settle *s, const jn_settle_residual *res,
                       int nres, int reliable) {
  jn_nnm_table *t = jn_settle_table(s);
  const jn_mech *m = jn_nnm_table_mech(t);
  const char *mn = jn_mech_coord_name(m, jn_nnm_table_master(t));
  settle_summary su;
  settle_summarise(s, &su);
  fprintf(a->c.report, "%s: NNM %d over %s (order %d), tol %g, t = 0 .. %g s, output every %g s\n",
          a->c.m.model, a->o.nnm, mn, a->o.order, a->o.tol, jn_settle_t_end(s), a->o.sim.dt_out);
  fprintf(a->c.report, "start: %s = %g, %s_dot = 0 on the manifold; self-consistent branches:", mn,
          a->o.amp, mn);
  int ng = jn_mech_n_guards(m);
  char b0[CLI_BRANCH_NAME_MAX], b1[CLI_BRANCH_NAME_MAX];
  for (int i = 0; i < jn_settle_n_consistent(s); i++)
    fprintf(a->c.report, "%s %s", i ? "," : "",
            cli_bits_name(jn_settle_consistent_bits(s, i), ng, b0, sizeof b0));
  fprintf(a->c.report, "; starting in branch %s (%s)\n",
          cli_bits_name(jn_settle_initial_bits(s), ng, b0, sizeof b0),
          a->br.text                       ? "--branch"
          : ng <= JN_TABLE_MAX_ENUM_GUARDS ? "the lowest; --branch B for another"
                                           : "where the start rule leads from branch 0; "
                                             "--branch B for another");
  fprintf(a->c.report, "%-4s %-12s %-10s %-12s %-12s %-12s %s\n", "#", "t [s]", "branches",
          "delta after", "tau [s]", "delta before", "next at [s]");
  for (int i = 0; i < jn_settle_n_segments(s); i++) {
    const jn_settle_segment *g = jn_settle_segment_at(s, i);
    char br[2 * CLI_BRANCH_NAME_MAX + 8], tau[32];
    cli_bits_name(g->to_bits, ng, b1, sizeof b1);
    if (!g->from_bits)
      snprintf(br, sizeof br, "start %s", b1);
    else
      snprintf(br, sizeof br, "%s -> %s", cli_bits_name(g->from_bits, ng, b0, sizeof b0), b1);
    if (isnan(g->tau))
      snprintf(tau, sizeof tau, "null");
    else
      snprintf(tau, sizeof tau, "%.6f%s", g->tau, reliable ? "" : "?");
    fprintf(a->c.report, "%-4d %-12.6f %-10s %-12.4e %-12s %-12.4e %.6f%s\n", i, g->t, br,
            g->delta_after, tau, g->delta_before_next, g->t_next,
            g->next_is_switch ? "" : " (end)");
  }
  fprintf(a->c.report, "%d switches; first tau ", su.n_switches);
  if (isnan(su.first_tau))
    fprintf(a->c.report, "null");
  else
    fprintf(a->c.report, "%.6f s", su.first_tau);
  fprintf(a->c.report, "; %d settled", su.n_settled);
  if (su.n_settled) fprintf(a->c.report, ", mean tau %.6f s", su.mean_tau);
  fprintf(a->c.report,
          "\nseries check (invariance residual over the disc reached, relative to its radius):");
  for (int i = 0; i < nres; i++)
    fprintf(a->c.report, "%s branch %s %.3g (amp %.4g)", i ? ";" : "",
            cli_bits_name(res[i].bits, ng, b0, sizeof b0), res[i].relative, res[i].amp);
  fprintf(a->c.report, " -> %s\n",
          reliable ? "below tol, the taus resolve"
                   : "ABOVE tol, taus marked ? are order-dependent");
}

/* The warning, or NULL when every visited branch's series resolves delta down to tol. */
static char *warning_text(const settle_args *a, const jn_settle *s, const jn_settle_residual *res,
                          int nres) {
  if (jn_settle_reliable(res, nres, a->o.tol)) return NULL;
  int ng = jn_nnm_table_n_guards(jn_settle_table(s));
  char bn[CLI_BRANCH_NAME_MAX];
  size_t cap = 2048, len = 0;
  char *w = malloc(cap);
  if (!w) return NULL;
  len +=
      (size_t)snprintf(w + len, cap - len,
                       "the NNM series of order %d is unreliable at this amplitude:", a->o.order);
  for (int i = 0; i < nres && len + 200 < cap; i++)
    if (!(res[i].relative <= a->o.tol))
      len += (size_t)snprintf(w + len, cap - len,
                              " branch %s: invariance residual %.3g m over |(u, v/w)| <= %.4g m "
                              "(relative %.3g > tol %g);",
                              cli_bits_name(res[i].bits, ng, bn, sizeof bn), res[i].residual,
                              res[i].amp, res[i].relative, a->o.tol);
  snprintf(w + len, cap - len,
           " delta cannot be resolved down to tol there, so the settle times depend on the order "
           "(lower --amp, or compare orders with jounce nnm --check)");
  return w;
}

/* ---- the figure ------------------------------------------------------------------------- */

static int draw(jn_ctx *ctx, const settle_args *a, const jn_model *model, const jn_settle *s,
                const char *data, int show) {
  jn_nnm_table *t = jn_settle_table(s);
  const jn_mech *m = jn_nnm_table_mech(t);
  int master = jn_nnm_table_master(t), col = 7, status = JN_OK;
  for (int i = 0; i < show; i++)
    if (i != master) col += 4;
  const char *sn = jn_mech_coord_name(m, show), *mn = jn_mech_coord_name(m, master);
  char *buf = NULL, text[700 + CLI_BRANCH_NAME_MAX], vn[300], bn[CLI_BRANCH_NAME_MAX];
  size_t len = 0;
  double xs, vs;
  snprintf(vn, sizeof vn, "%s_dot", sn);
  const char *xu = cli_coord_unit(model, sn, &xs), *vu = cli_coord_unit(model, vn, &vs);
  FILE *g = open_memstream(&buf, &len);
  if (!g) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  fprintf(g, "set grid\n");
  cli_gp_key_outside(g);
  snprintf(text, sizeof text, "%s: NNM %d (u = %s), start %s = %g in branch %s, order %d",
           a->c.m.model, a->o.nnm, mn, mn, a->o.amp,
           cli_bits_name(jn_settle_initial_bits(s), jn_mech_n_guards(m), bn, sizeof bn),
           a->o.order);
  fprintf(g, "set multiplot layout 3,1 title ");
  cli_gp_text(g, text);
  fprintf(g, "\n");
  /* the switches as vertical lines in every panel */
  for (int i = 1; i < jn_settle_n_segments(s); i++)
    fprintf(g, "set arrow %d from %.15g, graph 0 to %.15g, graph 1 nohead lc rgb '#999999' dt 3\n",
            i, jn_settle_segment_at(s, i)->t, jn_settle_segment_at(s, i)->t);
  if (jn_settle_n_segments(s) > 0)
    fprintf(g, "set xrange [%.17g:%.17g]\n", jn_settle_segment_at(s, 0)->t, jn_settle_t_end(s));
  /* below tol / 1000 is the series' and the integrator's floor, not the story */
  fprintf(g,
          "set logscale y\nset format y '1e%%L'\nset yrange [%.17g:*]\n"
          "set ylabel 'deviation delta [-]'\nset xlabel ''\n",
          a->o.tol / 1000);
  fprintf(g, "plot ");
  status = cli_gp_data(ctx, g, a->c.plot, data);
  fprintf(g,
          " skip 1 using 1:($4 > 0 ? $4 : NaN) with lines lw 2 lc rgb '#1f4e9c' title "
          "'delta from NNM %d of the active branch', \\\n"
          "     %.17g with lines lc rgb '#d62728' dt 2 title 'tol %g', \\\n     ",
          a->o.nnm, a->o.tol, a->o.tol);
  if (status == JN_OK) status = cli_gp_data(ctx, g, a->c.plot, data);
  fprintf(g, " skip 1 using 1:(($3 == 1) && $4 > 0 ? $4 : NaN) with points pt 7 ps 0.6 "
             "lc rgb '#d62728' title 'just after a switch'\n");
  fprintf(g, "unset logscale y\nset format y '%%g'\nset yrange [*:*]\n");
  for (int p = 0; p < 2 && status == JN_OK; p++) {
    const char *nm = p ? vn : sn, *unit = p ? vu : xu;
    double sc = p ? vs : xs;
    snprintf(text, sizeof text, "%s [%s]", nm, unit);
    fprintf(g, "set ylabel ");
    cli_gp_text(g, text);
    if (p) fprintf(g, "\nset xlabel 't [s]'");
    fprintf(g, "\nplot ");
    status = cli_gp_data(ctx, g, a->c.plot, data);
    snprintf(text, sizeof text, "motion %s", nm);
    fprintf(g, " skip 1 using 1:($%d*%.17g) with lines lw 2 lc rgb '#1f4e9c' title ", col + 2 * p,
            sc);
    cli_gp_text(g, text);
    fprintf(g, ", \\\n     ");
    if (status == JN_OK) status = cli_gp_data(ctx, g, a->c.plot, data);
    fprintf(g,
            " skip 1 using 1:($%d*%.17g) with lines lw 1.5 lc rgb '#d62728' dt 2 title "
            "'manifold %s(u, v) of the active branch'\n",
            col + 2 * p + 1, sc, p ? "Y" : "X");
  }
  fprintf(g, "unset multiplot\n");
  if (fclose(g) != 0 && status == JN_OK) status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  if (status == JN_OK) status = cli_gnuplot(ctx, a->c.plot, 1000, 1000, buf, len);
  free(buf);
  return status;
}

/* The slave with the largest linear coefficient on u in the start branch. */
static int default_show(const jn_settle *s) {
  jn_nnm_table *t = jn_settle_table(s);
  const jn_nnm *nn = NULL;
  jn_nnm_table_get_bits(t, jn_settle_initial_bits(s), &nn); /* computed: the run started there */
  int n = jn_mech_ndof(jn_nnm_table_mech(t)), best = -1, lin = -1;
  double bmax = -1.0;
  for (int k = 0; k < jn_nnm_n_terms(nn); k++) {
    int e[4];
    jn_nnm_term_exps(nn, k, e);
    if (e[0] == 1 && e[1] == 0) lin = k;
  }
  for (int i = 0; i < n; i++) {
    double c = lin >= 0 ? fabs(jn_nnm_coef(nn, i, lin)) : 0.0;
    if (i != jn_nnm_table_master(t) && c > bmax) bmax = c, best = i;
  }
  return best;
}

/* ---- the map ---------------------------------------------------------------------------- */

/* jounce settle --sweep: the sweep engine with the `settle` job and these parameters. The base
 * case gives the master (whose unit --amp must have) and the default end time, so that every
 * cell of the map is observed over the same window. */
static int run_sweep(jn_ctx *ctx, const jn_model *model, settle_args *a) {
  int rc = EXIT_OK, status = JN_OK;
  jn_nnm_table *t = NULL;
  const jn_nnm *nn = NULL;
  int cons[1 << 10], ncons = 0;
  if (status == JN_OK)
    status = jn_nnm_table_create(ctx, jn_model_mech(model), a->o.nnm, -1, a->o.order, &t);
  if (status == JN_OK)
    status = cli_amplitude(ctx, "--amp", a->c.amp_text, model, jn_nnm_table_master(t), &a->o.amp);
  if (!a->c.t_end_given) {
    int nb = jn_nnm_table_n_branches(t); /* -1 beyond 30 guards: branch 0 */
    if (status == JN_OK && nb > 0 && nb <= (int)(sizeof cons / sizeof cons[0]))
      status = jn_nnm_table_consistent(t, a->o.amp, cons, &ncons, NULL);
    int b0 = a->o.branch >= 0 ? a->o.branch : ncons ? cons[0] : 0;
    if (status == JN_OK)
      status = a->o.branch_bits ? jn_nnm_table_get_bits(t, a->o.branch_bits, &nn)
                                : jn_nnm_table_get(t, b0, &nn);
    if (status == JN_OK) {
      double re, im;
      jn_nnm_lambda(nn, 0, &re, &im);
      a->c.sim.t_end = 5 * 2 * JN_PI / im;
    }
  }
  jn_nnm_table_free(t);
  if (status != JN_OK) return status;
  sweep_args sw;
  sweep_args_init(&sw);
  sw.cmd = "settle";
  sw.job = "settle";
  sw.model = a->c.m.model;
  sw.out = a->c.out;
  sw.base.linearized = a->c.m.linearized;
  for (int i = 0; rc == EXIT_OK && i < a->c.m.n_sets; i++)
    if (cli_push(&sw.base.sets, &sw.base.n_sets, a->c.m.sets[i]))
      rc = cli_fail_status(JN_ERR_NOMEM, "out of memory");
  for (int i = 0; rc == EXIT_OK && i < a->n_sweeps; i++)
    rc = sweep_add_axis(&sw, a->sweeps[i], 0);
  sw.opts = a->c.sim;
  sw.nnm = a->o.nnm;
  sw.order = a->o.order;
  sw.tol = a->o.tol;
  sw.amp = a->o.amp;
  sw.branch = a->br.text;
  sw.threads = a->c.threads;
  sw.quiet = a->c.quiet;
  sw.timing = a->c.timing;
  if (rc == EXIT_OK) rc = sweep_check(&sw);
  if (rc == EXIT_OK) rc = sweep_execute(&sw);
  sweep_args_free(&sw);
  /* the sweep has printed its own error line: a status whose message says nothing more */
  return rc; /* an exit status (> 0): the sweep printed its own error line */
}

/* ---- the command ------------------------------------------------------------------------ */

static int settle(jn_ctx *ctx, const jn_model *model, void *args) {
  settle_args a = *(settle_args *)args; /* a copy; release() frees the sweeps list */
  int status = JN_OK, nres = 0;
  a.o.sim = a.c.sim;
  a.o.nnm = a.c.nnm;
  a.o.order = a.c.order;
  a.o.amp = a.c.amp;
  /* --branch of any width: its int form where it fits (as before), else its bits */
  if (a.br.text && (status = cli_branch_resolve(ctx, jn_model_mech(model), &a.br)) == JN_OK) {
    a.o.branch = a.br.branch;
    a.o.branch_bits = a.br.branch < 0 ? a.br.bits : NULL;
  }
  if (status != JN_OK || a.n_sweeps) {
    if (status == JN_OK) status = run_sweep(ctx, model, &a);
    cli_branch_free(&a.br);
    return status;
  }
  jn_nnm_table *table = NULL;
  jn_settle *s = NULL;
  jn_settle_residual *res = NULL;
  cli_out *out = NULL, *pdata = NULL;
  char *warning = NULL, data[4096] = "";
  int show = -1;
  const jn_mech *m = jn_model_mech(model);
  if (a.c.master && (status = mcli_coord(ctx, m, "--master", a.c.master, &a.o.master)))
    goto cleanup;
  if (a.c.plot_vars && (status = mcli_coord(ctx, m, "--plot-vars", a.c.plot_vars, &show)))
    goto cleanup;
  if (jn_mech_n_guards(m) == 0 && jn_mech_n_hybrid(m) == 0) /* those refuse settle below */
    cli_warning("%s has no piecewise element: one branch, no switches", a.c.m.model);
  if ((status = jn_nnm_table_create(ctx, m, a.o.nnm, a.o.master, a.o.order, &table))) goto cleanup;
  int master = jn_nnm_table_master(table);
  if ((status = cli_amplitude(ctx, "--amp", a.c.amp_text, model, master, &a.o.amp))) goto cleanup;
  if (show == master) {
    status = jn_fail(ctx, JN_ERR_INPUT, "--plot-vars %s is the master; choose a slave coordinate",
                     a.c.plot_vars);
    goto cleanup;
  }
  sink sk = {{NULL, NULL}, m, jn_mech_ndof(m), master};
  if (a.c.out) {
    if (!(out = cli_out_open(ctx, a.c.out))) {
      status = jn_ctx_status(ctx);
      goto cleanup;
    }
    sk.f[0] = cli_out_file(out);
    csv_header(sk.f[0], m, master);
  }
  if (a.c.plot) {
    if (cli_plot_sibling(a.c.plot, "csv", data, sizeof data) != 0) {
      status = jn_fail(ctx, JN_ERR_INPUT, "%s: path too long", a.c.plot);
      goto cleanup;
    }
    if (!a.c.out || !cli_same_file(a.c.out, data)) {
      if (!(pdata = cli_out_open(ctx, data))) {
        status = jn_ctx_status(ctx);
        goto cleanup;
      }
      sk.f[1] = cli_out_file(pdata);
      csv_header(sk.f[1], m, master);
    }
  }
  status = jn_settle_run(ctx, m, &a.o, table, on_delta, &sk, &s);
  if (status == JN_ERR_CALLBACK && ((sk.f[0] && ferror(sk.f[0])) || (sk.f[1] && ferror(sk.f[1]))))
    status = jn_fail(ctx, JN_ERR_IO, "writing the delta file failed (disk full?)");
  if (status != JN_OK) goto cleanup;
  int nb = jn_nnm_table_n_visited(table);
  if (!(res = calloc((size_t)nb, sizeof *res))) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  if ((status = jn_settle_residuals(s, res, nb, &nres))) goto cleanup;
  int reliable = jn_settle_reliable(res, nres, a.o.tol);
  warning = warning_text(&a, s, res, nres);
  if (a.c.json)
    status = print_json(ctx, &a, s, res, nres, warning);
  else
    print_text(&a, s, res, nres, reliable);
  fflush(stdout); /* the warning after the table it qualifies */
  if (status) goto cleanup;
  cli_warn_sim(jn_settle_sim(s), NULL);
  if (warning) cli_warning("%s", warning);
  if (out) {
    status = cli_out_commit(ctx, out);
    out = NULL;
    if (status) goto cleanup;
  }
  if (pdata) {
    status = cli_out_commit(ctx, pdata);
    pdata = NULL;
    if (status) goto cleanup;
  }
  if (a.c.plot) status = draw(ctx, &a, model, s, data, show >= 0 ? show : default_show(s));

cleanup:
  cli_out_abort(out);
  cli_out_abort(pdata);
  free(warning);
  free(res);
  jn_settle_free(s);
  jn_nnm_table_free(table);
  cli_branch_free(&a.br);
  return status;
}

static void defaults(void *args) {
  settle_args *a = args;
  jn_settle_opts_default(&a->o);
  a->c.sim = a->o.sim; /* settle's own run defaults (t_end 0: five periods) */
  a->c.order = a->o.order;
}

static void release(void *args) { free((void *)((settle_args *)args)->sweeps); }

CLI_COMMAND(cmd_settle, settle_args, .name = "settle", .help = settle_help,
            .groups = CLI_G_MODEL | CLI_G_RUN | CLI_G_SOLVER | CLI_G_OUT | CLI_G_PLOT | CLI_G_JSON |
                      CLI_G_NNM | CLI_G_MASTER | CLI_G_AMP | CLI_G_PLOT_VARS | CLI_G_CASES,
            .own = own_options, .opt = own_option, .check = check, .body = settle,
            .defaults = defaults, .release = release, .amp = &settle_amp);
