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
  opterr = 0;
  optind = 1;
  while (rc == EXIT_OK && (c = getopt_long(argc, argv, "m:h", longopts, NULL)) != -1) {
    switch (c) {
    case 'm': a->m.model = optarg; break;
    case OPT_SET: rc = cli_push(&a->m.sets, &a->m.n_sets, optarg) ? EXIT_OTHER : EXIT_OK; break;
    case OPT_NNM: rc = cli_int_opt("--nnm", optarg, 1, 1000, &a->nnm); break;
    case OPT_AMP:
      if (jn_parse_quantity(optarg, &a->amp_max) != JN_OK || !(a->amp_max > 0))
        rc = cli_usage_error("skeleton", "--amp-max %s: not a positive number", optarg);
      a->have_amp = 1;
      a->amp_text = optarg;
      break;
    case OPT_METHOD: a->method = optarg; break;
    case OPT_MASTER: a->master = optarg; break;
    case OPT_SECOND: a->second = optarg; break;
    case OPT_POINTS: rc = cli_int_opt("--points", optarg, 2, 100000, &a->points); break;
    case OPT_ORDER: rc = cli_int_opt("--order", optarg, 1, JN_NNM_MAX_ORDER, &a->order); break;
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
  char *script = NULL;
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
  jn_skel_opts o = {a.nnm, master, a.amp_max, a.points, a.order};
  int want[3];
  for (int k = 0; k < 3; k++)
    want[k] = !a.method || strcmp(a.method, "all") == 0 ||
              strcmp(a.method, jn_skel_method_name((jn_skel_method)k)) == 0;
  for (int k = 0; k < 3; k++)
    if (want[k] && (status = jn_skeleton_create(ctx, m, (jn_skel_method)k, &o, &sk[k])))
      goto cleanup;
  const jn_skeleton *any = sk[0] ? sk[0] : (sk[1] ? sk[1] : sk[2]);
  master = jn_skeleton_master(any);
  /* the default master is known only now: a suffix of the wrong quantity still fails */
  if (!a.master &&
      (status = cli_amplitude(ctx, "--amp-max", a.amp_text, model, master, &a.amp_max)))
    goto cleanup;
  if (second < 0) { /* the coordinate that moves most, after the master, at the first point */
    double best = -1;
    for (int i = 0; i < n; i++)
      if (i != master && jn_skeleton_amps(any, 0)[i] > best)
        best = jn_skeleton_amps(any, 0)[i], second = i;
  }
  fprintf(a.report, "%s NNM %d (conservative: dampers removed), master %s, amplitude 0 .. %g\n",
          a.m.model, a.nnm, jn_mech_coord_name(m, master), a.amp_max);
  fprintf(a.report, "%-9s %7s %10s %12s %12s %10s  %s\n", "method", "points", "time[s]",
          "f(0+)[Hz]", "f(end)[Hz]", "a(end)", "note");
  for (int k = 0; k < 3; k++) {
    if (!sk[k]) continue;
    int np = jn_skeleton_n_points(sk[k]);
    fprintf(a.report, "%-9s %7d %10.3f %12.6f %12.6f %10.4g  %s\n",
            jn_skel_method_name((jn_skel_method)k), np, jn_skeleton_seconds(sk[k]),
            np ? jn_skeleton_freq_hz(sk[k], 0) : NAN, np ? jn_skeleton_freq_hz(sk[k], np - 1) : NAN,
            np ? jn_skeleton_amp(sk[k], np - 1) : NAN,
            *jn_skeleton_stop(sk[k]) ? jn_skeleton_stop(sk[k]) : "reached the end");
  }
  if (sk[JN_SKEL_SHOOTING]) {
    const jn_skeleton *ref = sk[JN_SKEL_SHOOTING];
    int unstable = 0;
    for (int i = 0; i < jn_skeleton_n_points(ref); i++)
      unstable += jn_skeleton_stable(ref, i) == 0;
    fprintf(
        a.report,
        "shooting: %d of %d orbits with a Floquet multiplier off the unit circle (> 1 + 1e-6)\n",
        unstable, jn_skeleton_n_points(ref));
    for (int k = 0; k < 3; k++) {
      if (!sk[k] || k == JN_SKEL_SHOOTING) continue;
      double worst = 0.0, at = 0.0;
      for (int i = 0; i < jn_skeleton_n_points(sk[k]); i++) {
        double f = freq_at(ref, jn_skeleton_amp(sk[k], i));
        if (isnan(f)) continue;
        double d = fabs(jn_skeleton_freq_hz(sk[k], i) - f) / f;
        if (d > worst) worst = d, at = jn_skeleton_amp(sk[k], i);
      }
      fprintf(a.report,
              "%s against shooting: max relative frequency difference %.3e (at amplitude %g)\n",
              jn_skel_method_name((jn_skel_method)k), worst, at);
    }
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
  if (a.plot) {
    size_t len = 0;
    FILE *g = open_memstream(&script, &len);
    if (!g) {
      status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
      goto cleanup;
    }
    const char *cb = strrchr(csv, '/') ? strrchr(csv, '/') + 1 : csv;
    static const char *const style[3] = {"lw 2 dt 2 lc rgb '#d62728'", "lw 2 lc rgb '#1f4e9c'",
                                         "lw 2 dt 3 lc rgb '#2ca02c'"};
    fprintf(g,
            "set datafile separator ','\nset grid\nset key bottom right\n"
            "set multiplot layout 1,2 title '%s NNM %d: skeleton curves (conservative)' "
            "noenhanced\nset ylabel 'frequency [Hz]'\n",
            a.m.model, a.nnm);
    for (int panel = 0; panel < 2; panel++) {
      int col = 6 + (panel ? second : master);
      fprintf(g, "set xlabel 'amplitude of %s' noenhanced\nplot ",
              jn_mech_coord_name(m, panel ? second : master));
      int first = 1;
      for (int k = 0; k < 3; k++) {
        if (!sk[k]) continue;
        fprintf(g, "%s'%s' skip 1 using (strcol(1) eq '%s' ? $%d : NaN):3 with lines %s title '%s'",
                first ? "" : ", \\\n     ", cb, jn_skel_method_name((jn_skel_method)k), col,
                style[k], jn_skel_method_name((jn_skel_method)k));
        first = 0;
      }
      fprintf(g, "\n");
    }
    fprintf(g, "unset multiplot\n");
    fclose(g);
    status = mcli_gnuplot(ctx, a.plot, script, 1200, 520);
  }

cleanup:
  if (status != JN_OK) rc = cli_fail(ctx);
  free(script);
  cli_out_abort(out);
  for (int k = 0; k < 3; k++)
    jn_skeleton_free(sk[k]);
  jn_model_free(model);
  jn_ctx_free(ctx);
  cli_model_args_free(&a.m);
  return rc;
}
