/* `jounce ride`: a model driven over its road (--road or the model file's [road]) and the
 * ride figures of the run (jn_ride_run): ISO 2631-1 comfort at a body point, the working space
 * of every suspension and the road holding of every tyre, as a table or one JSON object; the
 * sampled body acceleration (raw and Wk-weighted) as CSV; and two figures, the time histories
 * and the acceleration's PSD (Welch), the second beside the first as FILE.psd.EXT. */
#include <cjson/cJSON.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/road_cli.h"

static const char ride_help[] =
    "usage: jounce ride --model M --t-end T (--road SPEC --speed V | a model with [road])\n"
    "\n"
    "Drives model M over the road and reports ride comfort and road holding: the ISO 2631-1\n"
    "frequency-weighted (Wk) RMS a_w of the vertical acceleration of a body point, its RMS,\n"
    "vibration dose value, peak and crest factor; the working space (extreme deflections) of\n"
    "every suspension; per tyre the static load, the smallest load, the RMS dynamic load over\n"
    "the static one, and the fraction of the samples off the road (load <= 0). The samples are\n"
    "the --dt-out grid (default 1e-3 s), from t0 to --t-end.\n"
    "\n"
    "  --model M           a preset (jounce models) or a model file FILE.ini ([road] is used\n"
    "                      when no --road is given)\n"
    "  --set S.K=V         override key K of section S (repeatable)\n"
    "  --linearized        run the linearised twin\n"
    "  --ic NAME=VALUE     initial state (repeatable; others 0), as for simulate\n"
    "  --t0 T, --t-end T   the run, s (--t-end required)\n"
    "  --dt-out H          sampling step, s (default 1e-3)\n" CLI_ROAD_HELP
    "  --at X,Y            the body point, m ahead of and to the left of the centre of\n"
    "                      gravity (full car; default 0,0, the centre; other models: 0,0 only)\n"
    "  --integrator I, --rtol R, --atol A, --h-fixed H, --max-steps N, --zeno-events N,\n"
    "  --zeno-window W, --max-rows N   as for simulate\n"
    "  --json [FILE]       the figures as one JSON object, on stdout or into FILE\n"
    "  --out FILE          the samples as CSV: t,a,a_w (m/s^2); '-' for stdout\n"
    "  --plot FILE         time histories of a and a_w (svg, png, pdf; data as --out or\n"
    "                      FILE.csv), and beside it FILE.psd.EXT: the PSD of a and a_w\n"
    "                      ((m/s^2)^2/Hz, Welch, Hann) with its data FILE.psd.csv\n"
    "\n"
    "Exit status: 0 done, 2 bad input (no road, a bad profile, --at off the body), 3 solver\n"
    "failure, 1 other. docs/road.md has the worked examples.\n";

typedef struct {
  cli_common c;
  cli_road road;
  double at[2];
  int at_given;
  char psd_image[4096], psd_data[4096];
} ride_args;

static const struct option own_options[] = {{"at", required_argument, 0, CLI_OWN}, {0, 0, 0, 0}};

static int own_option(void *args, int code, const char *arg) {
  ride_args *a = args;
  (void)code; /* --at X,Y */
  const char *comma = strchr(arg, ',');
  char x[64];
  if (!comma || (size_t)(comma - arg) >= sizeof x)
    return cli_usage_error("ride", "--at %s: expected X,Y in m (e.g. --at 1.2,0.5)", arg);
  memcpy(x, arg, (size_t)(comma - arg));
  x[comma - arg] = '\0';
  int rc = cli_number("--at", x, -1e6, 1e6, &a->at[0]);
  if (rc == EXIT_OK) rc = cli_number("--at", comma + 1, -1e6, 1e6, &a->at[1]);
  a->at_given = 1;
  return rc;
}

static int check(void *args) {
  ride_args *a = args;
  cli_common *c = &a->c;
  if (c->plot) {
    char ext[16];
    snprintf(ext, sizeof ext, "psd.%s", cli_plot_format(c->plot));
    if (cli_plot_sibling(c->plot, ext, a->psd_image, sizeof a->psd_image) != 0 ||
        cli_plot_sibling(c->plot, "psd.csv", a->psd_data, sizeof a->psd_data) != 0)
      return cli_usage_error("ride", "--plot %s: the path is too long", c->plot);
  }
  cli_files_plot(&c->files, "--plot", c->plot, NULL);
  if (c->plot) {
    cli_files_output(&c->files, "--plot's PSD data", a->psd_data);
    cli_files_plot(&c->files, "--plot's PSD", a->psd_image, NULL);
  }
  return EXIT_OK;
}

static void defaults(void *args) {
  ride_args *a = args;
  a->c.road = &a->road;
}

/* The figures as JSON, or as a table on the report stream. */
/* One named record of the JSON report, {"name": name, keys[i]: v[i]...}, appended to arr. */
static void add_record(cJSON *arr, const char *name, const char *const *keys, const double *v,
                       int n) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "name", name);
  for (int i = 0; i < n; i++)
    cJSON_AddNumberToObject(o, keys[i], v[i]);
  cJSON_AddItemToArray(arr, o);
}

static int report(jn_ctx *ctx, const ride_args *a, const jn_ride_report *r) {
  const jn_ride_comfort *cf = jn_ride_report_comfort(r);
  const char *name;
  double st;
  for (int i = 0; !a->c.json && i < jn_ride_report_n_warnings(r); i++)
    cli_warning("%s", jn_ride_report_warning(r, i));
  if (a->c.json) {
    cJSON *root = cJSON_CreateObject(), *c = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "model", a->c.m.model);
    cJSON_AddNumberToObject(root, "samples", (double)jn_ride_report_len(r));
    cJSON_AddNumberToObject(root, "dt", jn_ride_report_dt(r));
    cJSON *at = cJSON_AddArrayToObject(root, "at");
    cJSON_AddItemToArray(at, cJSON_CreateNumber(a->at[0]));
    cJSON_AddItemToArray(at, cJSON_CreateNumber(a->at[1]));
    cJSON_AddNumberToObject(c, "rms", cf->rms);
    cJSON_AddNumberToObject(c, "aw", cf->aw);
    cJSON_AddNumberToObject(c, "vdv", cf->vdv);
    cJSON_AddNumberToObject(c, "peak", cf->peak);
    cJSON_AddNumberToObject(c, "crest", cf->crest);
    cJSON_AddNumberToObject(c, "duration", cf->duration);
    cJSON_AddItemToObject(root, "comfort", c);
    cJSON *sus = cJSON_AddArrayToObject(root, "suspensions");
    static const char *const travel_keys[] = {"min", "max", "working_space"};
    static const char *const tyre_keys[] = {"static_load", "min_load", "rms_ratio", "off_fraction"};
    for (int i = 0; i < jn_ride_report_n_travel(r); i++) {
      const jn_ride_travel *t = jn_ride_report_travel(r, i, &name);
      const double v[] = {t->min, t->max, t->max_abs};
      add_record(sus, name, travel_keys, v, 3);
    }
    cJSON *ty = cJSON_AddArrayToObject(root, "tyres");
    for (int i = 0; i < jn_ride_report_n_wheels(r); i++) {
      const jn_ride_wheel *w = jn_ride_report_wheel(r, i, &name, &st);
      const double v[] = {st, w->min_load, w->rms_ratio, w->off_fraction};
      add_record(ty, name, tyre_keys, v, 4);
    }
    cJSON *w = cJSON_AddArrayToObject(root, "warnings");
    for (int i = 0; i < jn_ride_report_n_warnings(r); i++)
      cJSON_AddItemToArray(w, cJSON_CreateString(jn_ride_report_warning(r, i)));
    return cli_write_json(ctx, a->c.json, root);
  }
  FILE *f = a->c.report;
  long n = jn_ride_report_len(r);
  double dt = jn_ride_report_dt(r);
  fprintf(f, "ride: %s%s, t = %g .. %g s, %ld samples every %g s\n", a->c.m.model,
          a->c.m.linearized ? " (linearised)" : "", a->c.sim.t0, a->c.sim.t0 + (double)(n - 1) * dt,
          n, dt);
  fprintf(f,
          "body point (%g, %g) m, vertical acceleration: rms %.4g m/s^2, a_w %.4g m/s^2 (ISO "
          "2631-1 Wk), VDV %.4g m/s^1.75, peak %.4g m/s^2, crest factor %.3g\n",
          a->at[0], a->at[1], cf->rms, cf->aw, cf->vdv, cf->peak, cf->crest);
  fprintf(f, "%-16s %10s %10s %16s\n", "working space", "min [mm]", "max [mm]", "max |U| [mm]");
  for (int i = 0; i < jn_ride_report_n_travel(r); i++) {
    const jn_ride_travel *t = jn_ride_report_travel(r, i, &name);
    fprintf(f, "%-16s %10.2f %10.2f %16.2f\n", name, 1e3 * t->min, 1e3 * t->max, 1e3 * t->max_abs);
  }
  fprintf(f, "%-16s %12s %14s %16s %10s\n", "road holding", "static [N]", "min load [N]",
          "rms dyn/static", "off road");
  for (int i = 0; i < jn_ride_report_n_wheels(r); i++) {
    const jn_ride_wheel *w = jn_ride_report_wheel(r, i, &name, &st);
    fprintf(f, "%-16s %12.1f %14.1f %16.4f %9.2f%%\n", name, st, w->min_load, w->rms_ratio,
            100 * w->off_fraction);
  }
  return ferror(f) ? jn_fail(ctx, JN_ERR_IO, "the report could not be written") : JN_OK;
}

/* The samples (t, a, a_w) into --out, and the PSD of both beside the figure. */
static int write_series(jn_ctx *ctx, const ride_args *a, const jn_ride_report *r) {
  long n = jn_ride_report_len(r);
  const double *t = jn_ride_report_t(r), *acc = jn_ride_report_accel(r, 0),
               *aw = jn_ride_report_accel(r, 1);
  static const char *const cols[3] = {"t", "a", "a_w"}, *const pcols[3] = {"f", "a", "a_w"};
  int status = JN_OK;
  if (a->c.out) {
    cli_out *o = cli_out_open(ctx, a->c.out);
    if (!o) return jn_ctx_status(ctx);
    FILE *f = cli_out_file(o);
    cli_csv_table_header(f, 3, cols);
    for (long k = 0; k < n; k++)
      cli_csv_table_row(f, 3, (const double[3]){t[k], acc[k], aw[k]});
    if ((status = cli_out_commit(ctx, o)) != JN_OK) return status;
  }
  if (!a->c.plot) return JN_OK;
  long seg = 2;
  while (2 * seg <= n && 2 * seg <= (1L << 14))
    seg *= 2;
  double *p = calloc(2 * ((size_t)seg / 2 + 1), sizeof *p), *pw = p ? p + seg / 2 + 1 : NULL;
  if (!p) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  cli_out *o = NULL;
  if ((status = jn_ride_psd(ctx, acc, n, jn_ride_report_dt(r), seg, p, NULL)) != JN_OK ||
      (status = jn_ride_psd(ctx, aw, n, jn_ride_report_dt(r), seg, pw, NULL)) != JN_OK)
    goto cleanup;
  if (!(o = cli_out_open(ctx, a->psd_data))) {
    status = jn_ctx_status(ctx);
    goto cleanup;
  }
  FILE *f = cli_out_file(o);
  cli_csv_table_header(f, 3, pcols);
  for (long k = 1; k <= seg / 2; k++) /* from the first bin above 0 (a log axis) */
    cli_csv_table_row(
        f, 3, (const double[3]){(double)k / ((double)seg * jn_ride_report_dt(r)), p[k], pw[k]});
  status = cli_out_commit(ctx, o);
  o = NULL;
cleanup:
  cli_out_abort(o);
  free(p);
  return status;
}

static int plots(jn_ctx *ctx, const ride_args *a) {
  char title[512];
  snprintf(title, sizeof title, "jounce ride --model %s", a->c.m.model);
  const cli_plot_line acc[2] = {{"a", "a: vertical acceleration of the body point", 0},
                                {"a_w", "a_w: the same weighted by Wk (ISO 2631-1)", 1}};
  const cli_plot_panel panel = {"acceleration [m/s^2]", 1.0, 2, acc, 0};
  const cli_plot_spec spec = {title, "t", "t [s]", 1, &panel, 1.0};
  int status = cli_plot(ctx, a->c.plot, a->c.out, &spec);
  if (status != JN_OK) return status;
  const cli_plot_panel pp = {"PSD [(m/s^2)^2/Hz]", 1.0, 2, acc, 0};
  const cli_plot_spec ps = {title, "f", "f [Hz]", 1, &pp, 1.0};
  return cli_plot_loglog(ctx, a->psd_image, a->psd_data, &ps);
}

static int run(jn_ctx *ctx, const jn_model *model, void *args) {
  ride_args *a = args;
  const jn_mech *mech = NULL;
  jn_system *sys = NULL;
  jn_ride_report *rep = NULL;
  double *y0 = NULL, *row = NULL, *g = NULL;
  int status;
  if ((status = cli_road_setup(ctx, &a->road, model, a->c.sim.t0, a->c.sim.t_end, &mech)))
    goto cleanup;
  if (!jn_mech_road(mech)) {
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "ride: no road: give --road SPEC (and --speed V), or a model file with a "
                     "[road] section");
    goto cleanup;
  }
  cli_road_opts(&a->road, &a->c.sim);
  int n = jn_mech_ndof(mech);
  y0 = calloc(2 * (size_t)n + 1, sizeof *y0);
  row = calloc((size_t)n, sizeof *row);
  g = calloc((size_t)n, sizeof *g);
  if (!y0 || !row || !g) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  if ((status = jn_model_body_point(model, a->at[0], a->at[1], row)) != JN_OK) {
    char msg[512];
    snprintf(msg, sizeof msg, "%s", jn_ctx_errmsg(ctx));
    status = jn_fail(ctx, status, "--at %g,%g: %s", a->at[0], a->at[1], msg);
    goto cleanup;
  }
  jn_model_gravity(model, g);
  if ((status = jn_mech_system(ctx, mech, 0, &sys)) ||
      (status = cli_initial_state(ctx, model, sys, &a->c.m, y0)) ||
      (status = jn_ride_run(ctx, mech, &a->c.sim, y0, row, g, &rep)) ||
      (status = report(ctx, a, rep)) || (status = write_series(ctx, a, rep)))
    goto cleanup;
  if (a->c.plot) status = plots(ctx, a);
cleanup:
  jn_ride_report_free(rep);
  jn_system_free(sys);
  free(y0);
  free(row);
  free(g);
  cli_road_free(ctx, &a->road);
  return status;
}

CLI_COMMAND(cmd_ride, ride_args, .name = "ride", .help = ride_help, .groups = CLI_G_SIMULATE,
            .own = own_options, .opt = own_option, .check = check, .body = run,
            .defaults = defaults);
