/* `jounce skeleton`: backbone curves of one NNM of the conservative model by harmonic
 * linearisation, shooting (the reference) and the reduced dynamics on the NNM, written as one
 * CSV in long form (a method column) and drawn as frequency against the master's amplitude and
 * against a second coordinate's (the paper's Fig. 5 a, b), with each method's deviation from
 * shooting printed. */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/modes_cli.h"
#include "jounce/skeleton.h"

static const char skel_help[] =
    "usage: jounce skeleton --model M --nnm J --amp-max A [--method harmonic|shooting|nnm|all]\n"
    "                       [--master NAME] [--second NAME] [--points N] [--order K]\n"
    "                       [--out FILE.csv] [--plot FILE.svg|png|pdf]\n"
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
    "  --amp-max A     largest amplitude of the master coordinate, SI or with its unit\n"
    "                  (m, mm, cm for a length, rad, deg for an angle)\n"
    "                  (required)\n"
    "  --method M      harmonic, shooting, nnm or all (default all)\n"
    "  --order K       NNM series order for the nnm method, 1 .. 40 (default 9)\n"
    "  --master NAME   the amplitude coordinate (default: the one dominating the linear mode)\n"
    "  --second NAME   the coordinate of the second panel (default: the largest other one)\n"
    "  --points N      points per curve (default 200)\n"
    "  --out FILE      CSV method,amp,frequency_hz,floquet_max,stable,amp_<coordinate>...\n"
    "                  (amplitudes in m or rad, frequency in Hz); '-' for stdout (the table\n"
    "                  then goes to stderr)\n"
    "  --plot FILE     frequency against the master's and the second coordinate's amplitude\n"
    "                  (svg, png, pdf; the gnuplot script is kept as FILE's sibling .gp)\n";

typedef struct {
  cli_model_args m;
  int nnm, points, order, have_amp;
  double amp_max;
  const char *amp_text; /* its unit is checked against the master's */
  const char *method, *master, *second, *out, *plot;
  FILE *report; /* the table: stdout, or stderr when --out is stdout */
} skel_args;

enum {
  OPT_SET = 256,
  OPT_NNM,
  OPT_AMP,
  OPT_METHOD,
  OPT_MASTER,
  OPT_SECOND,
  OPT_POINTS,
  OPT_ORDER,
  OPT_OUT,
  OPT_PLOT,
  OPT_HELP
};

static int parse(int argc, char **argv, skel_args *a) {
  static const struct option longopts[] = {{"model", required_argument, 0, 'm'},
                                           {"set", required_argument, 0, OPT_SET},
                                           {"nnm", required_argument, 0, OPT_NNM},
                                           {"amp-max", required_argument, 0, OPT_AMP},
                                           {"method", required_argument, 0, OPT_METHOD},
                                           {"master", required_argument, 0, OPT_MASTER},
                                           {"second", required_argument, 0, OPT_SECOND},
                                           {"points", required_argument, 0, OPT_POINTS},
                                           {"order", required_argument, 0, OPT_ORDER},
                                           {"out", required_argument, 0, OPT_OUT},
                                           {"plot", required_argument, 0, OPT_PLOT},
                                           {"help", no_argument, 0, OPT_HELP},
                                           {0, 0, 0, 0}};
  int c, rc = EXIT_OK;
  double v;
  opterr = 0;
  optind = 1;
  while (rc == EXIT_OK && (c = getopt_long(argc, argv, "m:h", longopts, NULL)) != -1) {
    switch (c) {
    case 'm': a->m.model = optarg; break;
    case OPT_SET: rc = cli_push(&a->m.sets, &a->m.n_sets, optarg) ? EXIT_OTHER : EXIT_OK; break;
    case OPT_NNM:
      rc = cli_number("--nnm", optarg, 1, 1000, &v);
      a->nnm = (int)v;
      break;
    case OPT_AMP:
      if (jn_parse_quantity(optarg, &a->amp_max) != JN_OK || !(a->amp_max > 0))
        rc = cli_usage_error("skeleton", "--amp-max %s: not a positive number", optarg);
      a->have_amp = 1;
      a->amp_text = optarg;
      break;
    case OPT_METHOD: a->method = optarg; break;
    case OPT_MASTER: a->master = optarg; break;
    case OPT_SECOND: a->second = optarg; break;
    case OPT_POINTS:
      rc = cli_number("--points", optarg, 2, 100000, &v);
      a->points = (int)v;
      break;
    case OPT_ORDER:
      rc = cli_number("--order", optarg, 1, JN_NNM_MAX_ORDER, &v);
      a->order = (int)v;
      break;
    case OPT_OUT: a->out = optarg; break;
    case OPT_PLOT: a->plot = optarg; break;
    case OPT_HELP:
    case 'h': fputs(skel_help, stdout); return -1;
    default:
      return cli_usage_error("skeleton", "unknown or incomplete option '%s'", argv[optind - 1]);
    }
  }
  if (rc == EXIT_OK && optind < argc)
    rc = cli_usage_error("skeleton", "unexpected argument '%s'", argv[optind]);
  if (rc == EXIT_OK && (!a->m.model || !a->nnm || !a->have_amp))
    rc = cli_usage_error("skeleton", "--model, --nnm and --amp-max are required");
  if (rc == EXIT_OK) rc = cli_plot_arg("skeleton", "--plot", a->plot);
  if (rc == EXIT_OK && a->plot) rc = cli_plot_data_arg("skeleton", "--out", a->out);
  if (rc == EXIT_OK && a->method && strcmp(a->method, "all") && strcmp(a->method, "harmonic") &&
      strcmp(a->method, "shooting") && strcmp(a->method, "nnm"))
    rc =
        cli_usage_error("skeleton", "--method %s: allowed harmonic, shooting, nnm, all", a->method);
  if (rc == EXIT_OK && a->plot && a->out && !cli_output_is_file(a->out))
    rc = cli_usage_error("skeleton",
                         "--plot %s: gnuplot reads the curves from --out %s, which "
                         "must then be a file",
                         a->plot, a->out);
  if (rc == EXIT_OK) {
    cli_files fs = {0};
    char data[4200] = "";
    if (a->plot && !a->out && cli_plot_sibling(a->plot, "csv", data, sizeof data) != 0)
      return cli_usage_error("skeleton", "--plot %s: path too long", a->plot);
    cli_files_model(&fs, a->m.model);
    cli_files_output(&fs, "--out", a->out);
    cli_files_plot(&fs, "--plot", a->plot, data[0] ? data : NULL);
    rc = cli_files_check("skeleton", &fs);
    a->report = cli_files_report(&fs);
  }
  return rc;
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
           a->m.model, a->nnm);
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
      status = cli_gp_data(ctx, g, a->plot, csv);
      fprintf(g, " skip 1 using (strcol(1) eq '%s' ? $%d * %.17g : NaN):3 with lines %s title '%s'",
              jn_skel_method_name((jn_skel_method)k), col, scale, style[k],
              jn_skel_method_name((jn_skel_method)k));
      first = 0;
    }
    fprintf(g, "\nunset key\n");
  }
  fprintf(g, "unset multiplot\n");
  if (fclose(g) != 0 && status == JN_OK) status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  if (status == JN_OK) status = cli_gnuplot(ctx, a->plot, 1200, 560, body, len);
  free(body);
  return status;
}

int cmd_skeleton(int argc, char **argv) {
  skel_args a;
  memset(&a, 0, sizeof a);
  a.report = stdout;
  int rc = parse(argc, argv, &a), status = JN_OK;
  if (rc != EXIT_OK) {
    cli_model_args_free(&a.m);
    return rc < 0 ? EXIT_OK : rc;
  }
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  jn_skeleton *sk[3] = {NULL, NULL, NULL};
  cli_out *out = NULL;
  char tmpcsv[4200] = "";
  if (!ctx) return cli_fail_status(JN_ERR_NOMEM, "out of memory");
  if ((status = cli_load_model(ctx, &a.m, &model))) goto cleanup;
  const jn_mech *m = jn_model_mech(model);
  int n = jn_mech_ndof(m), master = -1, second = -1;
  if ((a.master && (status = mcli_coord(ctx, m, "--master", a.master, &master))) ||
      (a.second && (status = mcli_coord(ctx, m, "--second", a.second, &second))))
    goto cleanup;
  if (master >= 0 &&
      (status = cli_amplitude(ctx, "--amp-max", a.amp_text, model, master, &a.amp_max)))
    goto cleanup;
  jn_skel_opts o;
  jn_skel_opts_default(&o);
  o.nnm = a.nnm;
  o.master = master;
  o.amp_max = a.amp_max;
  o.n_points = a.points;
  o.order = a.order;
  int want[3];
  for (int k = 0; k < 3; k++)
    want[k] = !a.method || strcmp(a.method, "all") == 0 ||
              strcmp(a.method, jn_skel_method_name((jn_skel_method)k)) == 0;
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
  if (!a.master &&
      (status = cli_amplitude(ctx, "--amp-max", a.amp_text, model, master, &a.amp_max)))
    goto cleanup;
  if (second < 0 &&
      any) { /* the coordinate that moves most, after the master, at the first point */
    double best = -1;
    for (int i = 0; i < n; i++)
      if (i != master && jn_skeleton_amps(any, 0)[i] > best)
        best = jn_skeleton_amps(any, 0)[i], second = i;
  }
  if (second < 0) second = master == 0 && n > 1 ? 1 : 0;
  fprintf(a.report, "%s NNM %d (conservative: dampers removed), master %s, amplitude 0 .. %g\n",
          a.m.model, a.nnm, jn_mech_coord_name(m, master), a.amp_max);
  fprintf(a.report, "%-9s %7s %10s %12s %12s %10s  %s\n", "method", "points", "time[s]",
          "f(0+)[Hz]", "f(end)[Hz]", "a(end)", "note");
  for (int k = 0; k < 3; k++) {
    if (!sk[k]) continue;
    int np = jn_skeleton_n_points(sk[k]);
    const char *stop = jn_skeleton_stop(sk[k]);
    if (np == 0)
      fprintf(a.report, "%-9s %7d %10.3f %12s %12s %10s  %s\n",
              jn_skel_method_name((jn_skel_method)k), np, jn_skeleton_seconds(sk[k]), "-", "-", "-",
              *stop ? stop : "no point computed");
    else
      fprintf(a.report, "%-9s %7d %10.3f %12.6f %12.6f %10.4g  %s\n",
              jn_skel_method_name((jn_skel_method)k), np, jn_skeleton_seconds(sk[k]),
              jn_skeleton_freq_hz(sk[k], 0), jn_skeleton_freq_hz(sk[k], np - 1),
              jn_skeleton_amp(sk[k], np - 1), *stop ? stop : "reached the end");
  }
  if (sk[JN_SKEL_SHOOTING]) {
    const jn_skeleton *ref = sk[JN_SKEL_SHOOTING];
    int unstable = 0, nref = jn_skeleton_n_points(ref);
    for (int i = 0; i < nref; i++)
      unstable += jn_skeleton_stable(ref, i) == 0;
    fprintf(a.report,
            "shooting: %d of %d orbits with a Floquet multiplier off the unit circle (> 1 + %s)\n",
            unstable, nref, SKEL_STR(JN_SKEL_FLOQUET_TOL));
    for (int k = 0; k < 3; k++) {
      if (!sk[k] || k == JN_SKEL_SHOOTING) continue;
      double worst = 0.0, at = 0.0;
      int compared = 0;
      for (int i = 0; i < jn_skeleton_n_points(sk[k]); i++) {
        double f = freq_at(ref, jn_skeleton_amp(sk[k], i));
        if (isnan(f)) continue;
        double d = fabs(jn_skeleton_freq_hz(sk[k], i) - f) / f;
        compared++;
        if (d >= worst) worst = d, at = jn_skeleton_amp(sk[k], i);
      }
      if (compared == 0)
        fprintf(a.report,
                "%s against shooting: nothing compared (no amplitude of %s lies on the shooting "
                "curve, which has %d point%s)\n",
                jn_skel_method_name((jn_skel_method)k), jn_skel_method_name((jn_skel_method)k),
                nref, nref == 1 ? "" : "s");
      else
        fprintf(a.report,
                "%s against shooting: max relative frequency difference %.3e (at amplitude %g; "
                "%d points compared)\n",
                jn_skel_method_name((jn_skel_method)k), worst, at, compared);
    }
  }
  if (a.plot && !any) { /* before any file is written */
    status = jn_fail(ctx, JN_ERR_INPUT, "--plot %s: no method computed a point; nothing to draw",
                     a.plot);
    goto cleanup;
  }
  const char *csv = a.out;
  if (!csv && a.plot) {
    if (cli_plot_sibling(a.plot, "csv", tmpcsv, sizeof tmpcsv) != 0) {
      status = jn_fail(ctx, JN_ERR_INPUT, "%s: path too long", a.plot);
      goto cleanup;
    }
    csv = tmpcsv;
  }
  if (csv) {
    if (!(out = cli_out_open(ctx, csv))) {
      status = jn_ctx_status(ctx);
      goto cleanup;
    }
    FILE *f = cli_out_file(out);
    fprintf(f, "method,amp,frequency_hz,floquet_max,stable");
    for (int i = 0; i < n; i++)
      fprintf(f, ",amp_%s", jn_mech_coord_name(m, i));
    fprintf(f, "\n");
    for (int k = 0; k < 3; k++)
      for (int i = 0; sk[k] && i < jn_skeleton_n_points(sk[k]); i++) {
        fprintf(f, "%s,%.10g,%.10g,%.10g,%d", jn_skel_method_name((jn_skel_method)k),
                jn_skeleton_amp(sk[k], i), jn_skeleton_freq_hz(sk[k], i),
                jn_skeleton_floquet_max(sk[k], i), jn_skeleton_stable(sk[k], i));
        for (int c = 0; c < n; c++)
          fprintf(f, ",%.10g", jn_skeleton_amps(sk[k], i)[c]);
        fprintf(f, "\n");
      }
    status = cli_out_commit(ctx, out);
    out = NULL;
    if (status) goto cleanup;
  }
  if (a.plot) status = draw(ctx, &a, model, sk, csv, master, second);

cleanup:
  if (status != JN_OK) rc = cli_fail(ctx);
  cli_out_abort(out);
  for (int k = 0; k < 3; k++)
    jn_skeleton_free(sk[k]);
  jn_model_free(model);
  jn_ctx_free(ctx);
  cli_model_args_free(&a.m);
  return rc;
}
