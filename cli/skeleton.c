/* `jounce skeleton`: backbone curves of one NNM of the conservative model by harmonic
 * linearisation, shooting (the reference) and the reduced dynamics on the NNM, written as one
 * CSV in long form (a method column) and drawn as frequency against the master's amplitude and
 * against a second coordinate's (the paper's Fig. 5 a, b), with each method's deviation from
 * shooting printed. */
#include <cjson/cJSON.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/modes_cli.h"
#include "jounce/skeleton.h"

static const char skel_help[] =
    "usage: jounce skeleton --model M --nnm J --amp A [--method harmonic|shooting|nnm|all]\n"
    "                       [--master NAME] [--plot-vars NAME] [--points N] [--order K]\n"
    "                       [--out FILE.csv] [--plot FILE.svg|png|pdf] [--json [FILE]]\n"
    "\n"
    "Frequency against amplitude of NNM J of the conservative model (every damper removed),\n"
    "the master's amplitude continued from 0 to A:\n"
    "  harmonic   each spring replaced by its first-harmonic equivalent stiffness at its\n"
    "             deflection amplitude; the amplitude-dependent eigenproblem followed from the\n"
    "             linear mode by mode-shape correlation (MAC), stopping where it is lost\n"
    "  shooting   exact periodic orbits from rest (velocities zero at 0 and T/2), Newton with\n"
    "             the variational equations, pseudo-arclength continuation, Floquet multipliers\n"
    "  nnm        the period of the reduced dynamics on the conservative NNM of order K (9)\n"
    "  all        the three (default), each compared with shooting\n"
    "\n"
    "  --model M, --set S.K=V   the model, as for simulate\n"
    "  --nnm J         the mode (1-based, numbered by |lambda|; required)\n"
    "  --amp A         largest amplitude of the master coordinate, SI or with its unit\n"
    "                  (m, mm, cm for a length, rad, deg for an angle; required; the old\n"
    "                  spelling --amp-max still works)\n"
    "  --method M      harmonic, shooting, nnm or all (default all)\n"
    "  --order K       NNM series order for the nnm method, 1 .. 40 (default 9)\n"
    "  --master NAME   the amplitude coordinate (default: the one dominating the linear mode)\n"
    "  --plot-vars NAME  the coordinate of the figure's second panel (default: the largest\n"
    "                  other one)\n"
    "  --points N      points per curve (default 200)\n"
    "  --out FILE      CSV method,amp,frequency_hz,floquet_max,stable,amp_<coordinate>...\n"
    "                  (amplitudes in m or rad, frequency in Hz); '-' for stdout (the table\n"
    "                  then goes to stderr)\n"
    "  --plot FILE     frequency against the master's and the second coordinate's amplitude\n"
    "                  (svg, png, pdf; the gnuplot script is kept as FILE's sibling .gp)\n"
    "  --json [FILE]   the methods' summaries and their differences from shooting as one JSON\n"
    "                  object, on stdout or into FILE\n"
    "  --integrator I, --rtol R, --atol A   how shooting integrates the orbits with their\n"
    "                  variational equations and nnm its reduced dynamics, as in simulate\n"
    "                  (defaults auto, 1e-11, 1e-13; harmonic integrates nothing)\n";

typedef struct {
  cli_common c; /* --model --set, the integrator and its tolerances, --out --plot --json,
                 * --nnm --order --master --amp (or --amp-max) --plot-vars */
  int points;
  const char *method;
  char data[4200]; /* --plot's data when there is no --out */
} skel_args;

/* --amp A > 0: the unit is checked against the master's once that is known */
static const cli_amp_rule skel_amp = {0, INFINITY, 1, "not a positive number"};

enum { OPT_AMP_MAX = CLI_OWN, OPT_METHOD, OPT_POINTS };

static const struct option own_options[] = {{"amp-max", required_argument, 0, OPT_AMP_MAX},
                                            {"method", required_argument, 0, OPT_METHOD},
                                            {"points", required_argument, 0, OPT_POINTS},
                                            {0, 0, 0, 0}};

static int own_option(void *args, int code, const char *arg) {
  skel_args *a = args;
  switch (code) {
  case OPT_AMP_MAX: return cli_amp_opt("skeleton", &skel_amp, &a->c, "--amp-max", arg);
  case OPT_METHOD: a->method = arg; break;
  default: return cli_int_opt("--points", arg, 2, 100000, &a->points);
  }
  return EXIT_OK;
}

/* The skeleton's own integration defaults (tighter than a simulation's: the Floquet
 * multipliers come from the integrated monodromy). */
static void defaults(void *args) {
  skel_args *a = args;
  jn_skel_opts o;
  jn_skel_opts_default(&o);
  a->c.sim.integrator = o.integrator;
  a->c.sim.rtol = o.rtol;
  a->c.sim.atol = o.atol;
  a->c.order = o.order;
}

static int check(void *args) {
  skel_args *a = args;
  cli_common *c = &a->c;
  if (!c->nnm_given || !c->amp_text)
    return cli_usage_error("skeleton", "--model, --nnm and --amp are required");
  if (a->method && strcmp(a->method, "all") && strcmp(a->method, "harmonic") &&
      strcmp(a->method, "shooting") && strcmp(a->method, "nnm"))
    return cli_usage_error("skeleton", "--method %s: allowed harmonic, shooting, nnm, all",
                           a->method);
  if (c->plot_vars && !c->plot) return cli_usage_error("skeleton", "--plot-vars needs --plot FILE");
  const char *data = c->out;
  int rc = cli_plot_with_data("skeleton", c->plot, &data, a->data, sizeof a->data);
  if (rc != EXIT_OK) return rc;
  cli_files_output(&c->files, "--out", c->out);
  cli_files_plot(&c->files, "--plot", c->plot, c->plot && !c->out ? a->data : NULL);
  return EXIT_OK;
}

#define SKEL_STR_(x) #x
#define SKEL_STR(x) SKEL_STR_(x) /* the tolerance as written: 1e-6 */

/* Frequency of curve s at master amplitude x, linear between points; NAN outside. */
static double freq_at(const jn_skeleton *s, double x) {
  int np = jn_skeleton_n_points(s);
  for (int i = 1; i < np; i++) {
    double a0 = jn_skeleton_amp(s, i - 1), a1 = jn_skeleton_amp(s, i);
    if (x >= a0 && x <= a1 && a1 > a0)
      return jn_skeleton_freq_hz(s, i - 1) +
             (x - a0) / (a1 - a0) * (jn_skeleton_freq_hz(s, i) - jn_skeleton_freq_hz(s, i - 1));
  }
  return NAN;
}

/* Frequency against the master's amplitude and against the second coordinate's (Fig. 5 a, b),
 * one line per method, from the CSV `csv`. */
static int draw(jn_ctx *ctx, const skel_args *a, const jn_model *model, jn_skeleton *const *sk,
                const char *csv, int master, int second) {
  const jn_mech *m = jn_model_mech(model);
  char *body = NULL;
  size_t len = 0;
  int status = JN_OK;
  FILE *g = open_memstream(&body, &len);
  if (!g) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  static const char *const style[3] = {"lw 2 dt 2 lc rgb '#d62728'", "lw 2 lc rgb '#1f4e9c'",
                                       "lw 2 dt 3 lc rgb '#2ca02c'"};
  char title[600];
  snprintf(title, sizeof title, "%s NNM %d: skeleton curves (conservative: dampers removed)",
           a->c.m.model, a->c.nnm);
  /* one legend for both panels, below them, off the data */
  fprintf(g, "set grid\nset bmargin at screen 0.16\nset key at screen 0.5, screen 0.02 center "
             "bottom horizontal\nset multiplot layout 1,2 title ");
  cli_gp_text(g, title);
  fprintf(g, "\nset ylabel 'frequency [Hz]'\n");
  for (int panel = 0; panel < 2 && status == JN_OK; panel++) {
    int c = panel ? second : master, col = 6 + c;
    double scale;
    const char *unit = cli_coord_unit(model, jn_mech_coord_name(m, c), &scale);
    char xl[300];
    snprintf(xl, sizeof xl, "amplitude of %s [%s]", jn_mech_coord_name(m, c), unit);
    fprintf(g, "set xlabel ");
    cli_gp_text(g, xl);
    fprintf(g, "\nplot ");
    int first = 1;
    for (int k = 0; k < 3 && status == JN_OK; k++) {
      if (!sk[k] || jn_skeleton_n_points(sk[k]) == 0) continue;
      fprintf(g, "%s", first ? "" : ", \\\n     ");
      status = cli_gp_data(ctx, g, a->c.plot, csv);
      fprintf(g, " skip 1 using (strcol(1) eq '%s' ? $%d * %.17g : NaN):3 with lines %s title '%s'",
              jn_skel_method_name((jn_skel_method)k), col, scale, style[k],
              jn_skel_method_name((jn_skel_method)k));
      first = 0;
    }
    fprintf(g, "\nunset key\n");
  }
  fprintf(g, "unset multiplot\n");
  if (fclose(g) != 0 && status == JN_OK) status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  if (status == JN_OK) status = cli_gnuplot(ctx, a->c.plot, 1200, 560, body, len);
  free(body);
  return status;
}

/* A method's curve against shooting's: the largest relative frequency difference over the
 * amplitudes that lie on the shooting curve, where, and how many were compared. */
typedef struct {
  double worst, at;
  int compared;
} skel_diff;

static skel_diff against_shooting(const jn_skeleton *ref, const jn_skeleton *s) {
  skel_diff d = {0.0, 0.0, 0};
  for (int i = 0; i < jn_skeleton_n_points(s); i++) {
    double f = freq_at(ref, jn_skeleton_amp(s, i));
    if (isnan(f)) continue;
    double rel = fabs(jn_skeleton_freq_hz(s, i) - f) / f;
    d.compared++;
    if (rel >= d.worst) d.worst = rel, d.at = jn_skeleton_amp(s, i);
  }
  return d;
}

static int n_unstable(const jn_skeleton *ref) {
  int unstable = 0;
  for (int i = 0; i < jn_skeleton_n_points(ref); i++)
    unstable += jn_skeleton_stable(ref, i) == 0;
  return unstable;
}

static void print_table(const skel_args *a, const jn_mech *m, jn_skeleton *const *sk, int master) {
  FILE *f = a->c.report;
  fprintf(f, "%s NNM %d (conservative: dampers removed), master %s, amplitude 0 .. %g\n",
          a->c.m.model, a->c.nnm, jn_mech_coord_name(m, master), a->c.amp);
  fprintf(f, "%-9s %7s %10s %12s %12s %10s  %s\n", "method", "points", "time[s]", "f(0+)[Hz]",
          "f(end)[Hz]", "a(end)", "note");
  for (int k = 0; k < 3; k++) {
    if (!sk[k]) continue;
    int np = jn_skeleton_n_points(sk[k]);
    const char *stop = jn_skeleton_stop(sk[k]), *name = jn_skel_method_name((jn_skel_method)k);
    if (np == 0)
      fprintf(f, "%-9s %7d %10.3f %12s %12s %10s  %s\n", name, np, jn_skeleton_seconds(sk[k]), "-",
              "-", "-", *stop ? stop : "no point computed");
    else
      fprintf(f, "%-9s %7d %10.3f %12.6f %12.6f %10.4g  %s\n", name, np, jn_skeleton_seconds(sk[k]),
              jn_skeleton_freq_hz(sk[k], 0), jn_skeleton_freq_hz(sk[k], np - 1),
              jn_skeleton_amp(sk[k], np - 1), *stop ? stop : "reached the end");
  }
  const jn_skeleton *ref = sk[JN_SKEL_SHOOTING];
  if (!ref) return;
  int nref = jn_skeleton_n_points(ref);
  fprintf(f, "shooting: %d of %d orbits with a Floquet multiplier off the unit circle (> 1 + %s)\n",
          n_unstable(ref), nref, SKEL_STR(JN_SKEL_FLOQUET_TOL));
  for (int k = 0; k < 3; k++) {
    if (!sk[k] || k == JN_SKEL_SHOOTING) continue;
    const char *name = jn_skel_method_name((jn_skel_method)k);
    skel_diff d = against_shooting(ref, sk[k]);
    if (d.compared == 0)
      fprintf(f,
              "%s against shooting: nothing compared (no amplitude of %s lies on the shooting "
              "curve, which has %d point%s)\n",
              name, name, nref, nref == 1 ? "" : "s");
    else
      fprintf(f,
              "%s against shooting: max relative frequency difference %.3e (at amplitude %g; "
              "%d points compared)\n",
              name, d.worst, d.at, d.compared);
  }
}

/* The same as one JSON object: per method its points' count, time, end points and stop note,
 * and against shooting its largest difference (null when nothing was compared). */
static int print_json(jn_ctx *ctx, const skel_args *a, const jn_mech *m, jn_skeleton *const *sk,
                      int master) {
  cJSON *root = cJSON_CreateObject(), *methods = cJSON_CreateObject();
  const jn_skeleton *ref = sk[JN_SKEL_SHOOTING];
  cJSON_AddStringToObject(root, "model", a->c.m.model);
  cJSON_AddNumberToObject(root, "nnm", a->c.nnm);
  cJSON_AddStringToObject(root, "master", jn_mech_coord_name(m, master));
  cJSON_AddNumberToObject(root, "amp", a->c.amp);
  for (int k = 0; k < 3; k++) {
    if (!sk[k]) continue;
    int np = jn_skeleton_n_points(sk[k]);
    cJSON *o = cJSON_AddObjectToObject(methods, jn_skel_method_name((jn_skel_method)k));
    cJSON_AddNumberToObject(o, "points", np);
    cJSON_AddNumberToObject(o, "seconds", jn_skeleton_seconds(sk[k]));
    if (np > 0) {
      cJSON_AddNumberToObject(o, "frequency_hz_first", jn_skeleton_freq_hz(sk[k], 0));
      cJSON_AddNumberToObject(o, "frequency_hz_last", jn_skeleton_freq_hz(sk[k], np - 1));
      cJSON_AddNumberToObject(o, "amp_last", jn_skeleton_amp(sk[k], np - 1));
    }
    cJSON_AddStringToObject(o, "stop", jn_skeleton_stop(sk[k]));
    if (k == JN_SKEL_SHOOTING) {
      cJSON_AddNumberToObject(o, "unstable", n_unstable(sk[k]));
    } else if (ref) {
      skel_diff d = against_shooting(ref, sk[k]);
      cJSON *v = cJSON_AddObjectToObject(o, "against_shooting");
      cJSON_AddNumberToObject(v, "compared", d.compared);
      if (d.compared) {
        cJSON_AddNumberToObject(v, "max_relative_difference", d.worst);
        cJSON_AddNumberToObject(v, "at_amp", d.at);
      } else {
        cJSON_AddNullToObject(v, "max_relative_difference");
      }
    }
  }
  cJSON_AddItemToObject(root, "methods", methods);
  return cli_write_json(ctx, a->c.json, root);
}

static void write_csv(FILE *f, const jn_mech *m, jn_skeleton *const *sk) {
  int n = jn_mech_ndof(m);
  fprintf(f, "method,amp,frequency_hz,floquet_max,stable");
  for (int i = 0; i < n; i++)
    fprintf(f, ",amp_%s", jn_mech_coord_name(m, i));
  fprintf(f, "\n");
  for (int k = 0; k < 3; k++)
    for (int i = 0; sk[k] && i < jn_skeleton_n_points(sk[k]); i++) {
      fprintf(f, "%s,%.10g,%.10g,%.10g,%d", jn_skel_method_name((jn_skel_method)k),
              jn_skeleton_amp(sk[k], i), jn_skeleton_freq_hz(sk[k], i),
              jn_skeleton_floquet_max(sk[k], i), jn_skeleton_stable(sk[k], i));
      cli_csv_values(f, jn_skeleton_amps(sk[k], i), n, 10);
      fprintf(f, "\n");
    }
}

static int skeleton(jn_ctx *ctx, const jn_model *model, void *args) {
  skel_args *a = args;
  int status = JN_OK;
  jn_skeleton *sk[3] = {NULL, NULL, NULL};
  cli_out *out = NULL;
  const jn_mech *m = jn_model_mech(model);
  int n = jn_mech_ndof(m), master = -1, second = -1;
  if ((a->c.master && (status = mcli_coord(ctx, m, "--master", a->c.master, &master))) ||
      (a->c.plot_vars && (status = mcli_coord(ctx, m, "--plot-vars", a->c.plot_vars, &second))))
    goto cleanup;
  if (master >= 0 &&
      (status = cli_amplitude(ctx, a->c.amp_opt, a->c.amp_text, model, master, &a->c.amp)))
    goto cleanup;
  jn_skel_opts o;
  jn_skel_opts_default(&o);
  o.nnm = a->c.nnm;
  o.master = master;
  o.amp_max = a->c.amp;
  o.n_points = a->points;
  o.order = a->c.order;
  o.integrator = a->c.sim.integrator;
  o.rtol = a->c.sim.rtol;
  o.atol = a->c.sim.atol;
  int want[3];
  for (int k = 0; k < 3; k++)
    want[k] = !a->method || strcmp(a->method, "all") == 0 ||
              strcmp(a->method, jn_skel_method_name((jn_skel_method)k)) == 0;
  for (int k = 0; k < 3; k++)
    if (want[k] && (status = jn_skeleton_create(ctx, m, (jn_skel_method)k, &o, &sk[k])))
      goto cleanup;
  /* a method may return no points (its stop note says why): every use below is guarded */
  const jn_skeleton *any = NULL;
  for (int k = 0; k < 3 && !any; k++)
    if (sk[k] && jn_skeleton_n_points(sk[k]) > 0) any = sk[k];
  for (int k = 0; k < 3 && master < 0; k++)
    if (sk[k]) master = jn_skeleton_master(sk[k]);
  /* the default master is known only now: a suffix of the wrong quantity still fails */
  if (!a->c.master &&
      (status = cli_amplitude(ctx, a->c.amp_opt, a->c.amp_text, model, master, &a->c.amp)))
    goto cleanup;
  if (second < 0 && any) { /* the coordinate that moves most, after the master, at the first
                            * point */
    double best = -1;
    for (int i = 0; i < n; i++)
      if (i != master && jn_skeleton_amps(any, 0)[i] > best)
        best = jn_skeleton_amps(any, 0)[i], second = i;
  }
  if (second < 0) second = master == 0 && n > 1 ? 1 : 0;
  if (a->c.json)
    status = print_json(ctx, a, m, sk, master);
  else
    print_table(a, m, sk, master);
  if (status) goto cleanup;
  if (a->c.plot && !any) { /* before any file is written */
    status = jn_fail(ctx, JN_ERR_INPUT, "--plot %s: no method computed a point; nothing to draw",
                     a->c.plot);
    goto cleanup;
  }
  const char *csv = a->c.out ? a->c.out : a->c.plot ? a->data : NULL;
  if (csv) {
    if (!(out = cli_out_open(ctx, csv))) {
      status = jn_ctx_status(ctx);
      goto cleanup;
    }
    write_csv(cli_out_file(out), m, sk);
    status = cli_out_commit(ctx, out);
    out = NULL;
    if (status) goto cleanup;
  }
  if (a->c.plot) status = draw(ctx, a, model, sk, csv, master, second);

cleanup:
  cli_out_abort(out);
  for (int k = 0; k < 3; k++)
    jn_skeleton_free(sk[k]);
  return status;
}

CLI_COMMAND(cmd_skeleton, skel_args, .name = "skeleton", .help = skel_help,
            .groups = CLI_G_MODEL | CLI_G_INTEGRATOR | CLI_G_OUT | CLI_G_PLOT | CLI_G_JSON |
                      CLI_G_NNM | CLI_G_MASTER | CLI_G_AMP | CLI_G_PLOT_VARS,
            .own = own_options, .opt = own_option, .check = check, .body = skeleton,
            .defaults = defaults, .amp = &skel_amp);
