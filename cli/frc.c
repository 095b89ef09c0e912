/* `jounce frc`: the forced response of a model under a sine road (in phase, or with the
 * wheelbase delay at a speed) or a harmonic force on one mass: periodic orbits by shooting
 * continued in frequency or amplitude (stable and unstable, bifurcations marked), or the
 * linearised twin's exact response, written as CSV and JSON and drawn with the backbone of
 * `jounce skeleton` over it. */
#include <cjson/cJSON.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/cli.h"
#include "cli/modes_cli.h"
#include "cli/road_cli.h"
#include "jounce/figures.h"
#include "jounce/frc.h"
#include "jounce/limits.h"
#include "jounce/nnm.h"
#include "jounce/skeleton.h"

static const char frc_help[] =
    "usage: jounce frc --model M (--road sine:amplitude=A | --force mass=NAME,amplitude=F)\n"
    "                  --freq F0:F1 [options]\n"
    "       jounce frc ... --freq F --amp A0:A1     (continued in the forcing amplitude)\n"
    "\n"
    "Steady periodic response to harmonic forcing: periodic orbits by shooting (Newton on the\n"
    "period map, the monodromy from the variational equations and the saltation matrix at\n"
    "every switch), continued by pseudo-arclength through folds; Floquet multipliers give\n"
    "stability and mark folds, branch points, period doublings and Neimark-Sacker points.\n"
    "\n"
    "  --model M, --set S.K=V   the model, as for simulate\n"
    "  --road sine:amplitude=A   the road r = A sin(2 pi f t) under every road element (A in\n"
    "                      m, or with mm, cm); the frequency is --freq's\n"
    "  --speed V           with --road: each wheel sees the sine offset / V later (the full\n"
    "                      car's rear wheels (l1 + l2) / V); without it every wheel is in phase\n"
    "  --force mass=NAME,amplitude=F   a force F sin(2 pi f t) (N) on coordinate NAME\n"
    "  --freq F0:F1        continue the frequency from F0 to F1 (Hz); or one frequency F\n"
    "                      with --amp\n"
    "  --amp A0:A1         continue the forcing amplitude from A0 to A1 (m or N) at --freq F\n"
    "  --period K          orbits of period K / f (subharmonics; default 1)\n"
    "  --start S           shooting: where the first orbit comes from: linear (default; Newton\n"
    "                      from the linear response), long[:N] (from the state after N forcing\n"
    "                      periods of the motion from rest, default 500: an attractor, a\n"
    "                      subharmonic one too), pd (K even: the first period doubling of the\n"
    "                      period-K/2 curve over the range -- started from the linear\n"
    "                      response, else from long's seed -- and the period-K branch that\n"
    "                      leaves it)\n"
    "  --coord NAME        the state measured (default: the first coordinate)\n"
    "  --measure M         ptp (peak-to-peak, default) or rms of that state\n"
    "  --method M          shooting (default) | linear (the linearised twin, exact) | rom\n"
    "                      (the forced single-mode ROM on the branch manifolds, drawn and\n"
    "                      written beside the shooting curve, its error against it printed)\n"
    "  --nnm J --order K   with --method rom: the mode (default 1) and the manifolds' series\n"
    "                      order (default 7)\n"
    "  --defect-max D      rom: stop before an orbit whose manifold defect exceeds D (0.1)\n"
    "  --points N          linear: frequencies on the grid (default 400); shooting: at most N\n"
    "                      points on the curve (default 3000)\n"
    "  --ds-max S          shooting: largest continuation step, scaled (default 0.2)\n"
    "  --ds-min S          stop where the step falls below S (1e-7) or 100 points cover\n"
    "                      less than 1e-3 of arclength\n"
    "  --backbone J        with --plot: draw the shooting skeleton of NNM J (default 1; 0 none)\n"
    "  --integrator I      dop853 (default for shooting; auto is taken as dop853) or another\n"
    "                      of simulate's, for the state and its variational equations\n"
    "  --rtol R --atol A   integration tolerances (default 1e-10, 1e-12)\n"
    "  --out FILE          CSV frequency_hz,forcing_amplitude,amplitude,stable,floquet_max,\n"
    "                      bifurcation,ptp_<state>...,y0_<state>...,method (SI; y0 = the orbit\n"
    "                      at t = 0; method shooting, linear or rom); '-' for stdout (the\n"
    "                      summary then goes to stderr)\n"
    "  --json [FILE]       the curve and its bifurcations as JSON, on stdout or into FILE\n"
    "  --plot FILE         amplitude against the parameter, stable solid, unstable dashed,\n"
    "                      bifurcations marked (svg, png, pdf; script kept as FILE.gp)\n"
    "\n"
    "A curve that stops early is written as far as it got; a terminal sees a progress line.\n"
    "\n"
    "Exit status: 0 done (a curve that stops early says why), 2 bad input, 3 solver failure,\n"
    "1 other.\n";

typedef struct {
  cli_common c; /* --model --set, --integrator --rtol --atol, --out --plot --json, --nnm --order */
  const char *road, *force, *freq, *amp, *coord, *measure, *method, *speed_text, *start;
  double speed, ds_max, ds_min, defect_max;
  int period, points, backbone, backbone_given, seed_periods;
  char data[4200]; /* --plot's data when there is no --out */
} frc_args;

enum {
  OPT_ROAD = CLI_OWN,
  OPT_SPEED,
  OPT_FORCE,
  OPT_FREQ,
  OPT_AMP,
  OPT_PERIOD,
  OPT_COORD,
  OPT_MEASURE,
  OPT_METHOD,
  OPT_POINTS,
  OPT_DS,
  OPT_BACKBONE,
  OPT_START,
  OPT_DS_MIN,
  OPT_DEFECT
};

static const struct option own_options[] = {{"road", required_argument, 0, OPT_ROAD},
                                            {"speed", required_argument, 0, OPT_SPEED},
                                            {"force", required_argument, 0, OPT_FORCE},
                                            {"freq", required_argument, 0, OPT_FREQ},
                                            {"amp", required_argument, 0, OPT_AMP},
                                            {"period", required_argument, 0, OPT_PERIOD},
                                            {"coord", required_argument, 0, OPT_COORD},
                                            {"measure", required_argument, 0, OPT_MEASURE},
                                            {"method", required_argument, 0, OPT_METHOD},
                                            {"points", required_argument, 0, OPT_POINTS},
                                            {"ds-max", required_argument, 0, OPT_DS},
                                            {"backbone", required_argument, 0, OPT_BACKBONE},
                                            {"start", required_argument, 0, OPT_START},
                                            {"ds-min", required_argument, 0, OPT_DS_MIN},
                                            {"defect-max", required_argument, 0, OPT_DEFECT},
                                            {0, 0, 0, 0}};

static int once(const char **slot, const char *opt, const char *arg) {
  if (*slot) return cli_usage_error("frc", "%s given twice", opt);
  *slot = arg;
  return EXIT_OK;
}

static int own_option(void *args, int code, const char *arg) {
  frc_args *a = args;
  switch (code) {
  case OPT_ROAD: return once(&a->road, "--road", arg);
  case OPT_FORCE: return once(&a->force, "--force", arg);
  case OPT_SPEED:
    a->speed_text = arg;
    if (jn_parse_speed(arg, &a->speed) != JN_OK || !(a->speed > 0))
      return cli_usage_error("frc", "--speed %s: expected a speed > 0 in m/s, or with kmh", arg);
    return EXIT_OK;
  case OPT_FREQ: return once(&a->freq, "--freq", arg);
  case OPT_AMP: return once(&a->amp, "--amp", arg);
  case OPT_PERIOD: return cli_int_opt("--period", arg, 1, 1000, &a->period);
  case OPT_COORD: a->coord = arg; return EXIT_OK;
  case OPT_MEASURE: a->measure = arg; return EXIT_OK;
  case OPT_METHOD: a->method = arg; return EXIT_OK;
  case OPT_POINTS: return cli_int_opt("--points", arg, 2, 1000000, &a->points);
  case OPT_DS: return cli_number("--ds-max", arg, 1e-6, 10, &a->ds_max);
  case OPT_DS_MIN: return cli_number("--ds-min", arg, 1e-12, 10, &a->ds_min);
  case OPT_DEFECT: return cli_number("--defect-max", arg, 1e-9, 1e9, &a->defect_max);
  case OPT_START: return once(&a->start, "--start", arg);
  default: a->backbone_given = 1; return cli_int_opt("--backbone", arg, 0, 1000, &a->backbone);
  }
}

static int check(void *args) {
  frc_args *a = args;
  cli_common *c = &a->c;
  if (!a->road == !a->force)
    return cli_usage_error("frc", "give one of --road sine:amplitude=A and --force SPEC");
  if (a->speed_text && !a->road)
    return cli_usage_error("frc", "--speed %s: only with --road", a->speed_text);
  if (!a->freq) return cli_usage_error("frc", "--freq is required");
  if (a->measure && strcmp(a->measure, "ptp") && strcmp(a->measure, "rms"))
    return cli_usage_error("frc", "--measure %s: allowed ptp, rms", a->measure);
  if (a->method && strcmp(a->method, "shooting") && strcmp(a->method, "linear") &&
      strcmp(a->method, "rom"))
    return cli_usage_error("frc", "--method %s: allowed shooting, linear, rom", a->method);
  int rom = a->method && strcmp(a->method, "rom") == 0;
  if ((c->nnm_given || c->order_given) && !rom)
    return cli_usage_error("frc", "--nnm and --order need --method rom");
  if (a->defect_max > 0 && !rom) return cli_usage_error("frc", "--defect-max needs --method rom");
  if (a->ds_min > 0 && a->ds_min > (a->ds_max > 0 ? a->ds_max : 0.2))
    return cli_usage_error("frc", "--ds-min %g: larger than the largest step (--ds-max %g)",
                           a->ds_min, a->ds_max > 0 ? a->ds_max : 0.2);
  if (a->start) {
    if (a->method && strcmp(a->method, "shooting"))
      return cli_usage_error("frc", "--start %s: only with shooting (--method %s starts itself)",
                             a->start, a->method);
    const char *s = a->start;
    if (strcmp(s, "linear") && strcmp(s, "pd") && strcmp(s, "long") && strncmp(s, "long:", 5))
      return cli_usage_error("frc", "--start %s: allowed linear, long[:N], pd", s);
    int rc = !strncmp(s, "long:", 5)
                 ? cli_int_opt("--start long:N", s + 5, 1, 1000000, &a->seed_periods)
                 : EXIT_OK;
    if (rc != EXIT_OK) return rc;
    if (!strcmp(s, "pd") && (a->period < 2 || a->period % 2))
      return cli_usage_error("frc", "--start pd: needs an even --period K (the period-K/2 curve "
                                    "doubles onto it)");
  }
  if (a->backbone_given && !c->plot) return cli_usage_error("frc", "--backbone needs --plot FILE");
  const char *data = c->out;
  int rc = cli_plot_with_data("frc", c->plot, &data, a->data, sizeof a->data);
  if (rc != EXIT_OK) return rc;
  cli_files_output(&c->files, "--out", c->out);
  cli_files_plot(&c->files, "--plot", c->plot, c->plot && !c->out ? a->data : NULL);
  return EXIT_OK;
}

/* "X" or "X0:X1" (numbers, or lengths with a unit when `length`): *two says which. */
static int range(jn_ctx *ctx, const char *opt, const char *text, int length, double *x0, double *x1,
                 int *two) {
  char buf[256];
  if (strlen(text) >= sizeof buf) return jn_fail(ctx, JN_ERR_INPUT, "%s: too long", opt);
  strcpy(buf, text);
  char *colon = strchr(buf, ':');
  *two = colon != NULL;
  if (colon) *colon = '\0';
  for (int k = 0; k < 1 + *two; k++) {
    const char *s = k ? colon + 1 : buf;
    double *out = k ? x1 : x0;
    int st = length ? jn_parse_quantity_as(s, JN_UNIT_LENGTH, out) : jn_parse_number(s, out);
    if (st != JN_OK || !isfinite(*out))
      return jn_fail(ctx, JN_ERR_INPUT, "%s %s: '%s' is not a finite %s", opt, text, s,
                     length ? "length (m, mm, cm)" : "number");
  }
  if (!*two) *x1 = *x0;
  return JN_OK;
}

/* --road sine:amplitude=A: the amplitude in m. */
static int road_amplitude(jn_ctx *ctx, const char *spec, double *amp) {
  static const char prefix[] = "sine:amplitude=";
  size_t len = strlen(prefix);
  if (strncmp(spec, prefix, len) != 0 || strchr(spec + len, ','))
    return jn_fail(ctx, JN_ERR_INPUT,
                   "--road %s: frc takes sine:amplitude=A (the frequency comes from --freq)", spec);
  if (jn_parse_quantity_as(spec + len, JN_UNIT_LENGTH, amp) != JN_OK || !isfinite(*amp))
    return jn_fail(ctx, JN_ERR_INPUT, "--road %s: amplitude: not a length (m, mm, cm)", spec);
  return JN_OK;
}

typedef struct {
  int n; /* points */
  double *freq, *famp, *amp, *fmax;
  int *stable;
  const jn_frc *curve; /* shooting or rom; NULL for linear (then ptp in lin_ptp) */
  double *lin_ptp;
  const char *method; /* the CSV's and JSON's method field */
} table;

static void table_free(table *t) {
  free(t->freq);
  free(t->stable);
  free(t->lin_ptp);
}

static int table_alloc(jn_ctx *ctx, int n, table *t) {
  t->n = n;
  t->freq = calloc((size_t)(n > 0 ? n : 1) * 4, sizeof *t->freq);
  t->stable = calloc((size_t)(n > 0 ? n : 1), sizeof *t->stable);
  if (!t->freq || !t->stable) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  t->famp = t->freq + n, t->amp = t->famp + n, t->fmax = t->amp + n;
  return JN_OK;
}

/* The linear twin's response on a grid of the parameter. */
static int linear_table(jn_ctx *ctx, const jn_mech *m, const jn_forcing *f0, int by_freq, double x0,
                        double x1, int points, int coord, int rms, int N, table *t) {
  int status = table_alloc(ctx, points, t);
  t->method = "linear";
  if (status != JN_OK) return status;
  t->lin_ptp = calloc((size_t)points * (size_t)(3 * N), sizeof *t->lin_ptp);
  if (!t->lin_ptp) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  for (int i = 0; i < points && status == JN_OK; i++) {
    jn_forcing f = *f0;
    double x = x0 + (x1 - x0) * i / (points - 1);
    if (by_freq)
      f.frequency = x;
    else
      f.amplitude = x;
    double *re = t->lin_ptp + (size_t)i * 3 * N, *im = re + N, *ptp = im + N;
    if ((status = jn_frc_linear(ctx, m, &f, re, im)) != JN_OK) break;
    for (int k = 0; k < N; k++)
      ptp[k] = 2 * hypot(re[k], im[k]);
    t->freq[i] = f.frequency;
    t->famp[i] = f.amplitude;
    t->amp[i] = rms ? hypot(re[coord], im[coord]) / sqrt(2.0) : ptp[coord];
    t->fmax[i] = NAN;
    t->stable[i] = 1;
  }
  return status;
}

/* A continued curve (shooting or rom) as a table. */
static int curve_table(jn_ctx *ctx, const jn_frc *curve, const char *method, table *t) {
  int status = table_alloc(ctx, jn_frc_n_points(curve), t);
  t->curve = curve;
  t->method = method;
  for (int i = 0; status == JN_OK && i < t->n; i++) {
    t->freq[i] = jn_frc_frequency(curve, i);
    t->famp[i] = jn_frc_forcing_amplitude(curve, i);
    t->amp[i] = jn_frc_amplitude(curve, i);
    t->fmax[i] = jn_frc_floquet_max(curve, i);
    t->stable[i] = jn_frc_stable(curve, i);
  }
  return status;
}

static const double *row_ptp(const table *t, int i, int N) {
  return t->curve ? jn_frc_peak_to_peak(t->curve, i) : t->lin_ptp + (size_t)i * 3 * N + 2 * N;
}

static const char *bif_at(const jn_frc *c, int i) {
  for (int k = 0; c && k < jn_frc_n_bifurcations(c); k++) {
    jn_bif_kind kind;
    int after;
    jn_frc_bifurcation(c, k, &kind, NULL, NULL, NULL, &after);
    if (after == i) return jn_bif_name(kind);
  }
  return "";
}

/* Every table's rows under one header (the tables are all curves, or one linear grid). */
static void write_csv(FILE *f, const table *ts, int nt, const jn_system_desc *d) {
  int N = d->n;
  fprintf(f, "frequency_hz,forcing_amplitude,amplitude,stable,floquet_max,bifurcation");
  for (int k = 0; k < N; k++)
    fprintf(f, ",ptp_%s", d->names[k]);
  if (ts[0].curve)
    for (int k = 0; k < N; k++)
      fprintf(f, ",y0_%s", d->names[k]);
  fprintf(f, ",method\n");
  for (int c = 0; c < nt; c++) {
    const table *t = &ts[c];
    for (int i = 0; i < t->n; i++) {
      fprintf(f, "%.17g,%.17g,%.17g,%d,%.10g,%s", t->freq[i], t->famp[i], t->amp[i], t->stable[i],
              t->fmax[i], bif_at(t->curve, i));
      const double *ptp = row_ptp(t, i, N);
      for (int k = 0; k < N; k++)
        fprintf(f, ",%.17g", ptp[k]);
      for (int k = 0; t->curve && k < N; k++)
        fprintf(f, ",%.17g", jn_frc_y0(t->curve, i)[k]);
      fprintf(f, ",%s\n", t->method);
    }
  }
}

static int peak_of(const table *t) {
  int k = 0;
  for (int i = 1; i < t->n; i++)
    if (t->amp[i] > t->amp[k]) k = i;
  return k;
}

static void json_table(cJSON *pts, cJSON *bifs, const table *t) {
  for (int i = 0; i < t->n; i++) {
    cJSON *p = cJSON_CreateObject();
    cJSON_AddStringToObject(p, "method", t->method);
    cJSON_AddNumberToObject(p, "frequency_hz", t->freq[i]);
    cJSON_AddNumberToObject(p, "forcing_amplitude", t->famp[i]);
    cJSON_AddNumberToObject(p, "amplitude", t->amp[i]);
    cJSON_AddBoolToObject(p, "stable", t->stable[i]);
    if (isfinite(t->fmax[i])) cJSON_AddNumberToObject(p, "floquet_max", t->fmax[i]);
    /* every multiplier, [re, im] by decreasing modulus: stability checkable against a
     * monodromy of one's own */
    cJSON *mu = t->curve ? cJSON_AddArrayToObject(p, "multipliers") : NULL;
    for (int k = 0; mu && k < jn_frc_n_multipliers(t->curve); k++) {
      double re, im;
      jn_frc_multiplier(t->curve, i, k, &re, &im);
      cJSON *z = cJSON_CreateArray();
      cJSON_AddItemToArray(z, cJSON_CreateNumber(re));
      cJSON_AddItemToArray(z, cJSON_CreateNumber(im));
      cJSON_AddItemToArray(mu, z);
    }
    cJSON_AddItemToArray(pts, p);
  }
  for (int k = 0; t->curve && k < jn_frc_n_bifurcations(t->curve); k++) {
    jn_bif_kind kind;
    double fr, fa, am;
    int after;
    jn_frc_bifurcation(t->curve, k, &kind, &fr, &fa, &am, &after);
    cJSON *b = cJSON_CreateObject();
    cJSON_AddStringToObject(b, "method", t->method);
    cJSON_AddStringToObject(b, "kind", jn_bif_name(kind));
    cJSON_AddNumberToObject(b, "frequency_hz", fr);
    cJSON_AddNumberToObject(b, "forcing_amplitude", fa);
    cJSON_AddNumberToObject(b, "amplitude", am);
    cJSON_AddNumberToObject(b, "after_point", after);
    cJSON_AddItemToArray(bifs, b);
  }
}

static cJSON *json_of(const frc_args *a, const table *ts, int nt, const jn_fig_curve_error *e,
                      const char *coord, int by_freq) {
  cJSON *root = cJSON_CreateObject(), *pts = cJSON_CreateArray(), *bifs = cJSON_CreateArray();
  cJSON_AddStringToObject(root, "model", a->c.m.model);
  cJSON_AddStringToObject(root, "method", a->method ? a->method : "shooting");
  cJSON_AddStringToObject(root, "forcing", a->road ? "road" : "force");
  cJSON_AddStringToObject(root, "parameter", by_freq ? "frequency" : "amplitude");
  cJSON_AddStringToObject(root, "coordinate", coord);
  cJSON_AddStringToObject(root, "measure", a->measure ? a->measure : "ptp");
  cJSON_AddNumberToObject(root, "period", a->period ? a->period : 1);
  cJSON_AddStringToObject(root, "stop", ts[0].curve ? jn_frc_stop(ts[0].curve) : "");
  if (e) {
    cJSON *r = cJSON_CreateObject();
    cJSON_AddStringToObject(r, "stop", jn_frc_stop(ts[1].curve));
    cJSON_AddNumberToObject(r, "nnm", a->c.nnm);
    cJSON_AddNumberToObject(r, "order", a->c.order);
    cJSON_AddNumberToObject(r, "points_compared", e->compared);
    if (e->compared) {
      cJSON_AddNumberToObject(r, "worst_relative_error", e->worst);
      cJSON_AddNumberToObject(r, "worst_at", e->at);
    }
    if (e->compared_near) {
      cJSON_AddNumberToObject(r, "worst_relative_error_resonance", e->near);
      cJSON_AddNumberToObject(r, "worst_resonance_at", e->at_near);
    }
    cJSON_AddItemToObject(root, "rom", r);
  }
  for (int c = 0; c < nt; c++)
    json_table(pts, bifs, &ts[c]);
  cJSON_AddItemToObject(root, "points", pts);
  cJSON_AddItemToObject(root, "bifurcations", bifs);
  return root;
}

/* One curve of the CSV (its rows picked by the method column K), stable solid, unstable
 * dashed. */
static int draw_curve(jn_ctx *ctx, FILE *g, const frc_args *a, const char *csv, int xc, int K,
                      double scale, const char *method, const char *colour, const char *label) {
  int status = JN_OK;
  for (int st = 1; st >= 0 && status == JN_OK; st--) {
    status = cli_gp_data(ctx, g, a->c.plot, csv);
    fprintf(g,
            " skip 1 using %d:(strcol(%d) eq '%s' && $4 == %d ? $3 * %.17g : NaN) with lines lw 2 "
            "%s lc rgb '%s' title '%s%s'%s",
            xc, K, method, st, scale, st ? "" : "dt 2", colour, label, st ? "stable" : "unstable",
            st ? ", \\\n     " : "");
  }
  return status;
}

/* Amplitude against the parameter: stable solid, unstable dashed (the ROM's beside the
 * shooting curve), bifurcations as points and the backbone (frequency against amplitude of the
 * measured coordinate) over it. */
static int draw(jn_ctx *ctx, const frc_args *a, const jn_model *model, const table *ts, int nt,
                const jn_skeleton *bb, const char *csv, const char *coord, int cidx, int by_freq,
                int N) {
  char *body = NULL;
  size_t len = 0;
  int status = JN_OK;
  double scale;
  const char *unit = cli_coord_unit(model, coord, &scale);
  FILE *g = open_memstream(&body, &len);
  if (!g) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  char title[700], yl[300];
  snprintf(title, sizeof title, "%s: forced response (%s), %s", a->c.m.model,
           a->method ? a->method : "shooting", a->road ? a->road : a->force);
  snprintf(yl, sizeof yl, "%s of %s [%s]",
           a->measure && !strcmp(a->measure, "rms") ? "RMS" : "peak-to-peak", coord, unit);
  fprintf(g, "set grid\nset key outside right top\nset title ");
  cli_gp_text(g, title);
  fprintf(g, "\nset ylabel ");
  cli_gp_text(g, yl);
  fprintf(g, "\nset xlabel '%s'\n", by_freq ? "forcing frequency [Hz]" : "forcing amplitude");
  int nb = 0;
  for (int c = 0; c < nt; c++) {
    int n = ts[c].curve ? jn_frc_n_bifurcations(ts[c].curve) : 0;
    if (n > 0 && nb == 0) fprintf(g, "$bif << EOD\n");
    for (int k = 0; k < n; k++) {
      jn_bif_kind kind;
      double fr, fa, am;
      jn_frc_bifurcation(ts[c].curve, k, &kind, &fr, &fa, &am, NULL);
      fprintf(g, "%.10g,%.10g,%d\n", by_freq ? fr : fa, am * scale, (int)kind);
    }
    nb += n;
  }
  if (nb > 0) fprintf(g, "EOD\n");
  int nbb = bb && by_freq ? jn_skeleton_n_points(bb) : 0;
  if (nbb > 0) {
    fprintf(g, "$backbone << EOD\n");
    int rms = a->measure && !strcmp(a->measure, "rms");
    for (int i = 0; i < nbb; i++)
      fprintf(g, "%.10g,%.10g\n", jn_skeleton_freq_hz(bb, i),
              jn_skeleton_amps(bb, i)[cidx] * scale * (rms ? 1 / sqrt(2.0) : 2.0));
    fprintf(g, "EOD\n");
  }
  int xc = by_freq ? 1 : 2, K = 7 + N + (ts[0].curve ? N : 0);
  fprintf(g, "plot ");
  status =
      draw_curve(ctx, g, a, csv, xc, K, scale, ts[0].method, "#1f4e9c", nt > 1 ? "shooting, " : "");
  if (nt > 1 && status == JN_OK) {
    char label[80];
    snprintf(label, sizeof label, "rom (NNM %d), ", a->c.nnm);
    fprintf(g, ", \\\n     ");
    status = draw_curve(ctx, g, a, csv, xc, K, scale, ts[1].method, "#ff7f0e", label);
  }
  if (nb > 0)
    fprintf(g, ", \\\n     $bif using 1:2 with points pt 7 ps 1.3 lc rgb 'black' title "
               "'bifurcations'");
  if (nbb > 0)
    fprintf(g, ", \\\n     $backbone using 1:2 with lines lw 1.5 dt 3 lc rgb '#2ca02c' title "
               "'backbone (skeleton, shooting)'");
  fprintf(g, "\n");
  if (fclose(g) != 0 && status == JN_OK) status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  if (status == JN_OK) status = cli_gnuplot(ctx, a->c.plot, 1000, 600, body, len);
  free(body);
  return status;
}

static void summary(FILE *r, const frc_args *a, const table *t, const char *coord) {
  int ipk = peak_of(t), unstable = 0;
  for (int i = 0; i < t->n; i++)
    unstable += !t->stable[i];
  fprintf(r, "%s, %s: %d points, %d unstable; %s of %s peaks at %.6g (f %.6g Hz)\n", a->c.m.model,
          t->method, t->n, unstable,
          a->measure && !strcmp(a->measure, "rms") ? "RMS" : "peak-to-peak", coord,
          t->n ? t->amp[ipk] : NAN, t->n ? t->freq[ipk] : NAN);
  for (int k = 0; t->curve && k < jn_frc_n_bifurcations(t->curve); k++) {
    jn_bif_kind kind;
    double fr, fa, am;
    jn_frc_bifurcation(t->curve, k, &kind, &fr, &fa, &am, NULL);
    fprintf(r, "  %-15s at f %.9g Hz, forcing amplitude %.6g, amplitude %.6g\n", jn_bif_name(kind),
            fr, fa, am);
  }
  if (t->curve && jn_frc_stop(t->curve)[0]) fprintf(r, "  stopped: %s\n", jn_frc_stop(t->curve));
}

static void summary_rom(FILE *r, const jn_fig_curve_error *e, int by_freq) {
  const char *x = by_freq ? "f" : "forcing amplitude", *u = by_freq ? " Hz" : "";
  if (e->compared == 0) {
    fprintf(r, "  rom against shooting: no rom point inside the shooting curve's range\n");
    return;
  }
  fprintf(
      r, "  rom against shooting: worst amplitude error %.3g (relative, at %s %.6g%s, %d points)\n",
      e->worst, x, e->at, u, e->compared);
  if (e->compared_near == 0) /* a rom curve that stopped before the resonance */
    fprintf(r, "    in the resonance (shooting >= its peak / sqrt 2): no rom point\n");
  else
    fprintf(
        r, "    in the resonance (shooting >= its peak / sqrt 2): %.3g (at %s %.6g%s, %d points)\n",
        e->near, x, e->at_near, u, e->compared_near);
  fprintf(r, "    peak %.6g at %.6g%s against %.6g at %.6g%s (%.3g relative)\n", e->peak,
          e->at_peak, u, e->peak_ref, e->at_peak_ref, u, e->peak / e->peak_ref - 1);
}

/* The shooting curve from the start --start asks for (jn_frc_create_start), its messages
 * worded around the option. */
static int shoot_curve(jn_ctx *ctx, const frc_args *a, const jn_mech *m, const jn_forcing *f,
                       const jn_frc_opts *o, jn_frc **out) {
  const char *s = a->start ? a->start : "linear";
  jn_frc_start start = !strcmp(s, "linear") ? JN_FRC_START_LINEAR
                       : !strcmp(s, "pd")   ? JN_FRC_START_PD
                                            : JN_FRC_START_LONG;
  double p;
  int status = jn_frc_create_start(ctx, m, f, o, start, a->seed_periods, out, &p);
  if (status == JN_ERR_INPUT && start == JN_FRC_START_PD) { /* "start pd: ..." */
    char msg[512];
    snprintf(msg, sizeof msg, "%s", jn_ctx_errmsg(ctx));
    return jn_fail(ctx, status, "--%s", msg);
  }
  if (status == JN_OK && start == JN_FRC_START_PD)
    fprintf(a->c.report,
            "--start pd: the period-%d branch from the period doubling of the period-%d curve at "
            "%.9g\n",
            o->period, o->period / 2, p);
  return status;
}

/* The progress line on a terminal: the curve's points so far and where it is. A failed write
 * to the terminal ends the line for good (the run itself does not depend on it). */
typedef struct {
  const char *label;
  int by_freq, shown, broken;
} progress;

static void show_progress(const jn_frc *c, void *user) {
  progress *p = user;
  int n = jn_frc_n_points(c);
  if (p->broken || n < 1) return;
  double q = p->by_freq ? jn_frc_frequency(c, n - 1) : jn_frc_forcing_amplitude(c, n - 1);
  if (fprintf(stderr, "\rfrc %s: %d points, at %s %.6g   ", p->label, n,
              p->by_freq ? "f" : "amplitude", q) < 0)
    p->broken = 1;
  p->shown = 1;
}

static void progress_end(progress *p) {
  if (p->shown && !p->broken && fputc('\n', stderr) == EOF) p->broken = 1;
  p->shown = 0;
}

static int frc(jn_ctx *ctx, const jn_model *model, void *args) {
  frc_args *ap = args, a = *ap;
  int status = JN_OK, nt = 1;
  jn_system *sys = NULL;
  jn_frc *curve = NULL, *rcurve = NULL;
  jn_skeleton *bb = NULL;
  cli_out *out = NULL;
  table t[2] = {{0}, {0}};
  jn_fig_curve_error err;
  const jn_mech *m = jn_model_mech(model);
  if ((status = jn_mech_system(ctx, m, 0, &sys))) goto cleanup;
  const jn_system_desc *d = jn_system_get_desc(sys);
  jn_forcing f = {JN_FORCING_ROAD, 0.0, 1.0, 0, a.speed};
  if (a.road && (status = road_amplitude(ctx, a.road, &f.amplitude))) goto cleanup;
  if (a.force) {
    double ph;
    f.kind = JN_FORCING_MASS;
    if ((status = cli_force_parse(ctx, m, a.force, 1, &f.coord, &f.amplitude, &f.frequency, &ph)))
      goto cleanup;
    if (isnan(f.frequency)) f.frequency = 1.0;
    if (ph != 0.0) {
      status = jn_fail(ctx, JN_ERR_INPUT, "--force %s: frc takes no phase (the orbit has its own)",
                       a.force);
      goto cleanup;
    }
  }
  double f0, f1, a0 = f.amplitude, a1 = f.amplitude;
  int two_f, two_a = 0;
  if ((status = range(ctx, "--freq", a.freq, 0, &f0, &f1, &two_f))) goto cleanup;
  if (a.amp && (status = range(ctx, "--amp", a.amp, 0, &a0, &a1, &two_a))) goto cleanup;
  if (!(fmin(f0, f1) > 0) || (two_f && f0 == f1)) {
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "--freq %s: frequencies must be positive and the ends differ", a.freq);
    goto cleanup;
  }
  if (two_f == two_a) {
    status = jn_fail(ctx, JN_ERR_INPUT,
                     two_f ? "--freq %s with --amp %s: continue one of them, not both"
                           : "--freq %s: give a range F0:F1, or --amp A0:A1 at this frequency%s",
                     a.freq, two_f ? a.amp : "");
    goto cleanup;
  }
  if (two_a && a0 == a1) {
    status = jn_fail(ctx, JN_ERR_INPUT, "--amp %s: the ends must differ", a.amp);
    goto cleanup;
  }
  int by_freq = two_f, coord = 0;
  if (a.coord && (coord = jn_system_state_index(sys, a.coord)) < 0) {
    status = jn_fail(ctx, JN_ERR_INPUT, "--coord %s: the model has no state of that name", a.coord);
    goto cleanup;
  }
  f.frequency = f0;
  f.amplitude = a0;
  int rms = a.measure && !strcmp(a.measure, "rms");
  int rom = a.method && strcmp(a.method, "rom") == 0;
  if (a.method && strcmp(a.method, "linear") == 0) {
    if ((status = linear_table(ctx, m, &f, by_freq, by_freq ? f0 : a0, by_freq ? f1 : a1,
                               a.points ? a.points : 400, coord, rms, d->n, &t[0])))
      goto cleanup;
  } else {
    jn_frc_opts o;
    jn_frc_opts_default(&o);
    o.param = by_freq ? JN_FRC_FREQUENCY : JN_FRC_AMPLITUDE;
    o.from = by_freq ? f0 : a0;
    o.to = by_freq ? f1 : a1;
    o.period = a.period ? a.period : 1;
    o.coord = coord;
    o.measure = rms ? JN_FRC_RMS : JN_FRC_PEAK_TO_PEAK;
    if (a.points) o.max_points = a.points;
    if (a.ds_max > 0) o.ds_max = a.ds_max;
    if (a.ds_min > 0) o.ds_min = a.ds_min;
    progress pr = {"shooting", by_freq, 0, 0};
    if (isatty(STDERR_FILENO)) {
      o.progress = show_progress;
      o.progress_user = &pr;
    }
    o.shoot.rtol = a.c.sim.rtol;
    o.shoot.atol = a.c.sim.atol;
    /* auto would hand the augmented system to BDF with its approximate Jacobian: the
     * variational equations are not stiff where the model is not, so DOP853 unless asked */
    if (a.c.sim.integrator != JN_INT_AUTO) o.shoot.integrator = a.c.sim.integrator;
    if (rom) {
      /* the ROM first: a model it refuses is refused before the long shooting run */
      jn_frc_rom_opts ro;
      jn_frc_rom_opts_default(&ro);
      ro.nnm = a.c.nnm;
      ro.order = a.c.order;
      if (a.defect_max > 0) ro.defect_max = a.defect_max;
      progress prr = {"rom", by_freq, 0, 0};
      o.progress_user = &prr;
      status = jn_frc_rom_create(ctx, m, &f, &o, &ro, &rcurve);
      progress_end(&prr);
      o.progress_user = &pr;
      if (status) goto cleanup;
    }
    status = shoot_curve(ctx, &a, m, &f, &o, &curve);
    progress_end(&pr);
    if (status || (status = curve_table(ctx, curve, "shooting", &t[0]))) goto cleanup;
    if (rom) {
      if ((status = curve_table(ctx, rcurve, "rom", &t[1]))) goto cleanup;
      nt = 2;
      jn_fig_curve_compare(curve, rcurve, o.param, &err);
    }
  }
  for (int c = 0; c < nt; c++)
    summary(a.c.report, &a, &t[c], d->names[coord]);
  if (nt > 1) summary_rom(a.c.report, &err, by_freq);
  if (a.c.plot && t[0].n + t[1].n == 0) {
    status =
        jn_fail(ctx, JN_ERR_SOLVER, "--plot %s: the curve has no point; nothing to draw", a.c.plot);
    goto cleanup;
  }
  if (a.c.plot && by_freq && a.backbone > 0 && coord < jn_mech_ndof(m)) {
    double top = 0.0;
    for (int i = 0; i < t[0].n; i++)
      top = fmax(top, row_ptp(&t[0], i, d->n)[coord]);
    jn_skel_opts so;
    jn_skel_opts_default(&so);
    so.nnm = a.backbone;
    so.master = coord;
    so.amp_max = 0.55 * top;
    so.n_points = 60;
    so.order = 9;
    /* no backbone is no reason to fail the curve: the figure lacks it, and says why */
    if (top > 0 && jn_skeleton_create(ctx, m, JN_SKEL_SHOOTING, &so, &bb) != JN_OK) {
      cli_warning("--plot: no backbone of NNM %d drawn: %s", a.backbone, jn_ctx_errmsg(ctx));
      bb = NULL;
    }
  }
  const char *csv = a.c.out ? a.c.out : a.c.plot ? ap->data : NULL;
  if (csv) {
    if (!(out = cli_out_open(ctx, csv))) {
      status = jn_ctx_status(ctx);
      goto cleanup;
    }
    write_csv(cli_out_file(out), t, nt, d);
    status = cli_out_commit(ctx, out);
    out = NULL;
    if (status) goto cleanup;
  }
  if (a.c.json &&
      (status = cli_write_json(ctx, a.c.json,
                               json_of(&a, t, nt, nt > 1 ? &err : NULL, d->names[coord], by_freq))))
    goto cleanup;
  if (a.c.plot)
    status = draw(ctx, &a, model, t, nt, bb, csv, d->names[coord], coord, by_freq, d->n);

cleanup:
  cli_out_abort(out);
  table_free(&t[0]);
  table_free(&t[1]);
  jn_skeleton_free(bb);
  jn_frc_free(curve);
  jn_frc_free(rcurve);
  jn_system_free(sys);
  return status;
}

static void defaults(void *args) {
  frc_args *a = args;
  a->backbone = 1;
  a->c.nnm = 1;
}

CLI_COMMAND(cmd_frc, frc_args, .name = "frc", .help = frc_help,
            .groups = CLI_G_MODEL | CLI_G_INTEGRATOR | CLI_G_OUT | CLI_G_PLOT | CLI_G_JSON |
                      CLI_G_NNM,
            .own = own_options, .opt = own_option, .check = check, .body = frc,
            .defaults = defaults);
