/* The program's shared plumbing: one error line per failure with a documented exit status
 * (user text in it escaped, so that it stays one line), model loading from the common
 * options, initial conditions by state name, the bound on output rows, and the CSV rows.
 * Output files are cli/output.c's. */
#include "cli/cli.h"
#include "cli/numfmt.h"

#include <cjson/cJSON.h>

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

void cli_put_escaped(FILE *f, const char *s, int quote) {
  for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
    if (quote && *p == quote)
      fprintf(f, "%c%c", quote, quote);
    else if (*p == '\n')
      fputs("\\n", f);
    else if (*p == '\r')
      fputs("\\r", f);
    else if (*p == '\t')
      fputs("\\t", f);
    else if (*p < 0x20 || *p == 0x7f)
      fprintf(f, "\\x%02x", *p);
    else
      fputc(*p, f);
  }
}

/* Prints "jounce: KIND: MSG" as one line: a newline, a tab or another control character in
 * the message (a file name, a value given by the user) is written as an escape. */
static void put_line(const char *kind, const char *msg) {
  fprintf(stderr, "jounce: %s: ", kind);
  cli_put_escaped(stderr, msg, 0);
  fputc('\n', stderr);
}

static void put_linev(const char *kind, const char *fmt, va_list ap) {
  char msg[2048];
  vsnprintf(msg, sizeof msg, fmt, ap);
  put_line(kind, msg);
}

void cli_error(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  put_linev("error", fmt, ap);
  va_end(ap);
}

void cli_warning(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  put_linev("warning", fmt, ap);
  va_end(ap);
}

int cli_fail_status(int status, const char *msg) {
  put_line("error", msg);
  switch (status) {
  case JN_ERR_INPUT: return EXIT_INPUT;
  case JN_ERR_SOLVER:
  case JN_ERR_ZENO:
  case JN_ERR_CALLBACK: return EXIT_SOLVER;
  default: return EXIT_OTHER;
  }
}

int cli_fail(jn_ctx *ctx) { return cli_fail_status(jn_ctx_status(ctx), jn_ctx_errmsg(ctx)); }

int cli_usage_error(const char *cmd, const char *fmt, ...) {
  char msg[2048];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  cli_error("%s (see jounce %s --help)", msg, cmd);
  return EXIT_INPUT;
}

int cli_push(const char ***list, int *n, const char *arg) {
  const char **l = realloc((void *)*list, (size_t)(*n + 1) * sizeof *l);
  if (!l) return -1;
  l[(*n)++] = arg;
  *list = l;
  return 0;
}

void cli_model_args_free(cli_model_args *a) {
  free((void *)a->sets);
  free((void *)a->ics);
  a->sets = a->ics = NULL;
  a->n_sets = a->n_ics = 0;
}

int cli_load_model(jn_ctx *ctx, const cli_model_args *a, jn_model **out) {
  if (!a->model)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "--model is required (a preset, see `jounce models`, or FILE.ini)");
  return jn_model_load(ctx, a->model, a->sets, a->n_sets, a->linearized ? JN_MODEL_LINEARIZED : 0,
                       out);
}

int cli_quantity(jn_ctx *ctx, const char *what, const char *subject, const char *text, jn_unit unit,
                 double *out) {
  static const char *const kind[] = {"a plain number", "a length", "an angle", "a velocity",
                                     "an angular velocity"};
  if (jn_parse_quantity_as(text, unit, out) == JN_OK) return JN_OK;
  double v;
  for (int u = JN_UNIT_LENGTH; u <= JN_UNIT_ANGULAR_VELOCITY; u++)
    if (u != (int)unit && jn_parse_quantity_as(text, (jn_unit)u, &v) == JN_OK)
      return jn_fail(ctx, JN_ERR_INPUT, "%s: '%s' is %s, but %s is %s: give it in SI%s%s", what,
                     text, kind[u], subject, kind[unit], unit == JN_UNIT_NONE ? "" : " or with ",
                     jn_unit_suffixes(unit));
  return jn_fail(ctx, JN_ERR_INPUT, "%s: '%s' is not a finite number (%s: in SI%s%s)", what, text,
                 kind[unit], unit == JN_UNIT_NONE ? "" : " or with ", jn_unit_suffixes(unit));
}

int cli_amplitude(jn_ctx *ctx, const char *opt, const char *text, const jn_model *model, int master,
                  double *out) {
  char what[96], subject[96];
  snprintf(what, sizeof what, "%s %.60s", opt, text);
  snprintf(subject, sizeof subject, "the master %.60s",
           jn_mech_coord_name(jn_model_mech(model), master));
  return cli_quantity(ctx, what, subject, text, jn_model_coord_unit(model, master), out);
}

/* The quantity of state i of a mechanical system: positions, then velocities, then any
 * extra state (the dissipated energy), which takes bare numbers. */
static jn_unit state_unit(const jn_model *model, int i) {
  int n = jn_mech_ndof(jn_model_mech(model));
  if (i < n) return jn_model_coord_unit(model, i);
  if (i < 2 * n) return jn_unit_rate(jn_model_coord_unit(model, i - n));
  return JN_UNIT_NONE;
}

int cli_initial_state(jn_ctx *ctx, const jn_model *model, const jn_system *sys,
                      const cli_model_args *a, double *y0) {
  const jn_system_desc *d = jn_system_get_desc(sys);
  memset(y0, 0, (size_t)d->n * sizeof *y0);
  for (int i = 0; i < a->n_ics; i++) {
    const char *eq = strchr(a->ics[i], '=');
    size_t len = eq ? (size_t)(eq - a->ics[i]) : 0;
    if (!eq || len == 0)
      return jn_fail(ctx, JN_ERR_INPUT,
                     "--ic %s: expected name=value, e.g. --ic x1=0.05 or --ic z=100mm", a->ics[i]);
    char *name = strndup(a->ics[i], len);
    if (!name) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    int idx = jn_system_state_index(sys, name);
    free(name);
    if (idx < 0) {
      char list[512] = "";
      size_t used = 0;
      int k = 0;
      for (; k < d->n && used + strlen(d->names[k]) + 2 < sizeof list - 32; k++)
        used +=
            (size_t)snprintf(list + used, sizeof list - used, "%s%s", k ? ", " : "", d->names[k]);
      if (k < d->n) snprintf(list + used, sizeof list - used, " ... (%d states)", d->n);
      return jn_fail(ctx, JN_ERR_INPUT, "--ic %s: '%.*s' names no state; the states are %s",
                     a->ics[i], (int)len, a->ics[i], list);
    }
    char what[96];
    snprintf(what, sizeof what, "--ic %.80s", a->ics[i]);
    int status = cli_quantity(ctx, what, d->names[idx], eq + 1, state_unit(model, idx), &y0[idx]);
    if (status != JN_OK) return status;
  }
  if (jn_mech_hybrid_check_state(ctx, jn_model_mech(model), y0) != JN_OK) { /* a rigid stop */
    char msg[400];
    snprintf(msg, sizeof msg, "%s", jn_ctx_errmsg(ctx));
    return jn_fail(ctx, JN_ERR_INPUT, "--ic: %s", msg);
  }
  return JN_OK;
}

const char *cli_integrator_list(void) {
  static char list[256]; /* built once; the same text every time */
  if (!list[0])
    for (int i = 0; i < JN_INT_COUNT; i++) {
      if (i) strcat(list, ", ");
      strcat(list, jn_integrator_name((jn_integrator)i));
    }
  return list;
}

/* The shortest text that reads back as v: a stated limit is the limit (%g would print
 * 9007199254740992 as 9.0072e+15, a larger number, and 1048576 as 1.04858e+06); a whole
 * number whose digits are no longer is written out (40, not 4e+01). */
static const char *shortest(char *buf, size_t cap, double v) {
  for (int prec = 1; prec <= 17; prec++) {
    snprintf(buf, cap, "%.*g", prec, v);
    if (strtod(buf, NULL) == v) break;
  }
  char whole[32];
  if (v == floor(v) && fabs(v) < 1e15 && strchr(buf, 'e') &&
      (size_t)snprintf(whole, sizeof whole, "%.0f", v) <= strlen(buf))
    snprintf(buf, cap, "%s", whole);
  return buf;
}

int cli_number(const char *opt, const char *arg, double lo, double hi, double *out) {
  double v;
  if (jn_parse_number(arg, &v) != JN_OK) {
    cli_error("%s %s: not a finite number", opt, arg);
    return EXIT_INPUT;
  }
  if (v < lo || v > hi) {
    char l[32], h[32];
    cli_error("%s %s: out of range, allowed %s .. %s", opt, arg, shortest(l, sizeof l, lo),
              shortest(h, sizeof h, hi));
    return EXIT_INPUT;
  }
  *out = v;
  return EXIT_OK;
}

int cli_check_rows(const char *cmd, double t0, double t_end, double dt, double max_rows) {
  if (!(dt > 0)) return EXIT_OK; /* no grid: the start, the end and the switches only */
  double rows = ceil((t_end - t0) / dt - 1e-9) + 1; /* as jn_sim_run lays out the grid */
  if (rows <= max_rows) return EXIT_OK;
  return cli_usage_error(cmd,
                         "--t-end %g with --dt-out %g is %.0f output rows, more than the %.0f "
                         "allowed; raise --max-rows or use a coarser --dt-out",
                         t_end, dt, rows, max_rows);
}

int cli_max_rows_opt(const char *arg, double *out) {
  int rc = cli_number("--max-rows", arg, 1, 1e15, out);
  if (rc == EXIT_OK && *out != floor(*out)) {
    cli_error("--max-rows %s: not a whole number", arg);
    rc = EXIT_INPUT;
  }
  return rc;
}

/* The header without its line end, so that further columns can follow. */
static void header_names(FILE *f, int n, const char *const *names, const char *twin) {
  fprintf(f, "t");
  for (int i = 0; i < n; i++) {
    fprintf(f, ",%s", names[i]);
    if (twin) fprintf(f, ",%s%s", names[i], twin);
  }
  fprintf(f, ",mode");
}

void cli_csv_header_names(FILE *f, int n, const char *const *names, const char *twin) {
  header_names(f, n, names, twin);
  fprintf(f, "\n");
}

void cli_csv_header(FILE *f, const jn_system_desc *d) {
  cli_csv_header_names(f, d->n, d->names, NULL);
}

void cli_csv_header_more(FILE *f, const jn_system_desc *d, int n_more, const char *const *more) {
  header_names(f, d->n, d->names, NULL);
  for (int i = 0; i < n_more; i++)
    fprintf(f, ",%s", more[i]);
  fprintf(f, "\n");
}

/* A CSV row is put together here and handed to stdio in pieces of a few KiB: one fwrite per
 * number (16 per row of the full car) cost more than the numbers' conversion (cli/numfmt.c,
 * which writes what printf("%.15g") would). A row wider than the buffer goes out in pieces. */
typedef struct {
  FILE *f;
  size_t len;
  char buf[4096];
} csv_row;

enum { CSV_ROOM = 48 }; /* a comma, a number (at most 31 characters, numfmt.h) and the NUL */

/* (not an initialiser: that would clear the 4 KiB buffer for every row) */
static void row_start(csv_row *r, FILE *f) {
  r->f = f;
  r->len = 0;
}

static void row_flush(csv_row *r) {
  if (r->len) fwrite(r->buf, 1, r->len, r->f);
  r->len = 0;
}

static void row_num(csv_row *r, double v, int comma) {
  if (r->len > sizeof r->buf - CSV_ROOM) row_flush(r);
  if (comma) r->buf[r->len++] = ',';
  r->len += (size_t)cli_fmt_g15(v, r->buf + r->len);
}

/* text: a few characters of the program's own (a separator, an integer, a row kind) */
static void row_text(csv_row *r, const char *text) {
  size_t n = strlen(text);
  if (r->len + n > sizeof r->buf) row_flush(r);
  memcpy(r->buf + r->len, text, n);
  r->len += n;
}

/* ",%d" without printf's format machinery (a third of a row's own cost) */
static void row_int(csv_row *r, int v) {
  char text[16];
  int at = (int)sizeof text - 1;
  unsigned u = v < 0 ? 0u - (unsigned)v : (unsigned)v;
  text[at] = '\0';
  do
    text[--at] = (char)('0' + u % 10);
  while ((u /= 10) != 0);
  if (v < 0) text[--at] = '-';
  text[--at] = ',';
  row_text(r, text + at);
}

void cli_csv_row_more(FILE *f, double t, const double *y, int n, int branch, int n_more,
                      const double *more, int kind_col) {
  csv_row r;
  row_start(&r, f);
  row_num(&r, t, 0);
  for (int i = 0; i < n; i++)
    row_num(&r, y[i], 1);
  row_int(&r, branch);
  for (int i = 0; i < n_more; i++)
    if (i == kind_col)
      row_text(&r, more[i] != 0 ? ",switch" : ",grid");
    else
      row_num(&r, more[i], 1);
  row_text(&r, "\n");
  row_flush(&r);
}

void cli_csv_row(FILE *f, double t, const double *y, int n, int branch) {
  cli_csv_row_more(f, t, y, n, branch, 0, NULL, -1);
}

void cli_csv_table_header(FILE *f, int n, const char *const *names) {
  for (int i = 0; i < n; i++)
    fprintf(f, "%s%s", i ? "," : "", names[i]);
  fprintf(f, "\n");
}

void cli_csv_table_row(FILE *f, int n, const double *v) {
  csv_row r;
  row_start(&r, f);
  for (int i = 0; i < n; i++)
    row_num(&r, v[i], i > 0);
  row_text(&r, "\n");
  row_flush(&r);
}

void cli_csv_event(FILE *f, double t, const char *guard, int dir, int from, int to) {
  fprintf(f, "%.15g,%s,%s,%d,%d\n", t, guard, dir > 0 ? "rising" : "falling", from, to);
}

void cli_warn_sim(const jn_sim *sim, const char *who) {
  for (int i = 0; sim && i < jn_sim_n_warnings(sim); i++)
    cli_warning("%s%s%s", who ? who : "", who ? ": " : "", jn_sim_warning(sim, i));
}

void cli_json_warnings(cJSON *array, const jn_sim *sim, const char *who) {
  char text[1024];
  for (int i = 0; array && sim && i < jn_sim_n_warnings(sim); i++) {
    snprintf(text, sizeof text, "%s%s%s", who ? who : "", who ? ": " : "", jn_sim_warning(sim, i));
    cJSON_AddItemToArray(array, cJSON_CreateString(text));
  }
}

void cli_csv_values(FILE *f, const double *v, int n, int digits) {
  for (int i = 0; i < n; i++)
    fprintf(f, ",%.*g", digits, v[i]);
}

void cli_csv_lead(FILE *f, double v) {
  csv_row r;
  row_start(&r, f);
  row_num(&r, v, 0);
  row_flush(&r);
}

void cli_csv_coord_names(FILE *f, const jn_mech *m, int skip, int nsuf,
                         const char *const *suffixes) {
  for (int i = 0; i < jn_mech_ndof(m); i++)
    for (int k = 0; i != skip && k < nsuf; k++)
      fprintf(f, ",%s%s", jn_mech_coord_name(m, i), suffixes[k]);
}

void cli_csv_state_names(FILE *f, const jn_mech *m, int skip) {
  int n = jn_mech_ndof(m);
  for (int c = 0; c < 2 * n; c++)
    if (c % n != skip) fprintf(f, ",%s%s", jn_mech_coord_name(m, c % n), c >= n ? "_dot" : "");
}

cJSON *cli_json_coord_series(const jn_mech *m, int i, int n_terms, cli_json_term_fn term,
                             const void *series) {
  cJSON *s = cJSON_CreateObject(), *X = cJSON_CreateArray(), *Y = cJSON_CreateArray();
  cJSON_AddStringToObject(s, "name", jn_mech_coord_name(m, i));
  for (int t = 0; t < n_terms; t++)
    for (int pass = 0; pass < 2; pass++) {
      cJSON *item = term(series, pass ? jn_mech_ndof(m) + i : i, t);
      if (item) cJSON_AddItemToArray(pass ? Y : X, item);
    }
  cJSON_AddItemToObject(s, "X", X);
  cJSON_AddItemToObject(s, "Y", Y);
  return s;
}

cJSON *cli_json_degree(int degree, const jn_nnm_order_info *in) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddNumberToObject(o, "degree", degree);
  cJSON_AddNumberToObject(o, "rcond", in->rcond);
  cJSON_AddNumberToObject(o, "resonance", in->resonance);
  cJSON_AddNumberToObject(o, "resonance_nnm", in->resonance_nnm);
  cJSON_AddBoolToObject(o, "warn", in->warn);
  return o;
}
