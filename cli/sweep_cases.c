/* The cases of a sweep and their rows: the swept axes as parsed from --sweep and --random,
 * the inputs of case i (the Cartesian product of the grids, last axis fastest, times the
 * random samples, each draw a pure function of the seed, the sample and the axis), and the
 * finished row of a case, which has the header's number of columns whether the case
 * succeeded or failed. Rows and headers are growable texts: a 1000-mass model has more than
 * a thousand result columns. */
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "cli/sweep.h"

void sweep_text_printf(sweep_text *t, const char *fmt, ...) {
  if (t->failed) return;
  for (;;) {
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(t->s ? t->s + t->len : NULL, t->s ? t->cap - t->len : 0, fmt, ap);
    va_end(ap);
    if (n < 0) {
      t->failed = 1;
      return;
    }
    if (t->s && t->len + (size_t)n < t->cap) {
      t->len += (size_t)n;
      return;
    }
    size_t cap = t->cap ? t->cap : 256;
    while (cap <= t->len + (size_t)n)
      cap *= 2;
    char *s = realloc(t->s, cap);
    if (!s) {
      t->failed = 1;
      return;
    }
    if (!t->s) s[0] = '\0';
    t->s = s;
    t->cap = cap;
  }
}

void sweep_text_free(sweep_text *t) {
  free(t->s);
  memset(t, 0, sizeof *t);
}

int sweep_csv_fields(const char *line) {
  int n = 1, quoted = 0;
  for (const char *p = line; *p; p++) {
    if (*p == '"')
      quoted = !quoted; /* a doubled quote inside a field toggles twice */
    else if (*p == ',' && !quoted)
      n++;
  }
  return n;
}

/* splitmix64: a tiny, well-mixed generator; seeding it from (seed, sample, axis) makes every
 * draw a pure function of the case, whatever order the cases run in. */
static unsigned long long mix64(unsigned long long x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

static double uniform01(unsigned long long *state) {
  *state = mix64(*state);
  return ((double)(*state >> 11) + 0.5) / 9007199254740992.0;
}

void sweep_case_values(const sweep_args *a, long i, double *values) {
  long sample = i % a->samples, grid = i / a->samples;
  for (int k = a->n_axes - 1; k >= 0; k--) {
    const sweep_axis *ax = &a->axes[k];
    if (ax->random) continue;
    values[k] = ax->values[grid % ax->n];
    grid /= ax->n;
  }
  for (int k = 0; k < a->n_axes; k++) {
    const sweep_axis *ax = &a->axes[k];
    if (!ax->random) continue;
    unsigned long long st = mix64(a->seed ^ mix64((unsigned long long)sample * 131 + (unsigned)k));
    double u1 = uniform01(&st), u2 = uniform01(&st);
    if (ax->random == 1)
      values[k] = ax->a + ax->b * sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
    else
      values[k] = ax->a + (ax->b - ax->a) * u1;
  }
}

/* The largest grid of one axis; the number of cases has its own limit (cli/sweep.c). */
#define SWEEP_MAX_GRID 10000000

static int parse_axis(const char *cmd, const char *spec, int random, sweep_axis *ax) {
  const char *eq = strchr(spec, '=');
  const char *opt = random ? "--random" : "--sweep";
  memset(ax, 0, sizeof *ax);
  if (!eq || eq == spec || !eq[1])
    return cli_usage_error(cmd, "%s %s: expected KEY=%s", opt, spec,
                           random ? "normal:MEAN:SD" : "FROM:TO:N or KEY=v1,v2,...");
  ax->key = strndup(spec, (size_t)(eq - spec));
  char *body = strdup(eq + 1);
  int rc = EXIT_OK;
  if (!ax->key || !body) rc = cli_fail_status(JN_ERR_NOMEM, "out of memory");
  if (rc == EXIT_OK && random) {
    char *save = NULL, *dist = strtok_r(body, ":", &save), *p1 = strtok_r(NULL, ":", &save);
    char *p2 = strtok_r(NULL, ":", &save);
    ax->random = dist && strcmp(dist, "normal") == 0    ? 1
                 : dist && strcmp(dist, "uniform") == 0 ? 2
                                                        : 0;
    ax->n = 1;
    if (!ax->random || !p1 || !p2 || strtok_r(NULL, ":", &save) || jn_parse_number(p1, &ax->a) ||
        jn_parse_number(p2, &ax->b) || (ax->random == 1 && !(ax->b >= 0)) ||
        (ax->random == 2 && !(ax->b > ax->a)))
      rc = cli_usage_error(cmd,
                           "--random %s: expected KEY=normal:MEAN:SD (SD >= 0) or "
                           "KEY=uniform:LO:HI (LO < HI), numbers in SI units",
                           spec);
  } else if (rc == EXIT_OK && strchr(body, ':')) {
    char *save = NULL, *p1 = strtok_r(body, ":", &save), *p2 = strtok_r(NULL, ":", &save);
    char *p3 = strtok_r(NULL, ":", &save);
    double from, to, n;
    if (!p1 || !p2 || !p3 || strtok_r(NULL, ":", &save) || jn_parse_number(p1, &from) ||
        jn_parse_number(p2, &to) || jn_parse_number(p3, &n) || n < 1 || n > SWEEP_MAX_GRID ||
        n != floor(n) || (n == 1 && from != to)) {
      rc = cli_usage_error(cmd,
                           "%s %s: expected KEY=FROM:TO:N, FROM and TO numbers in SI units, N a "
                           "whole number from 1 to %d (N = 1 needs FROM = TO)",
                           opt, spec, SWEEP_MAX_GRID);
    } else {
      ax->n = (int)n;
      ax->values = calloc((size_t)ax->n, sizeof *ax->values);
      if (!ax->values) rc = cli_fail_status(JN_ERR_NOMEM, "out of memory");
      for (int i = 0; rc == EXIT_OK && i < ax->n; i++)
        ax->values[i] = ax->n == 1 ? from : from + (to - from) * i / (ax->n - 1);
    }
  } else if (rc == EXIT_OK) {
    for (const char *p = body; *p; p++)
      ax->n += *p == ',';
    ax->n++;
    if (ax->n > SWEEP_MAX_GRID)
      rc = cli_usage_error(cmd, "%s %.40s...: more than %d values", opt, spec, SWEEP_MAX_GRID);
    else if (!(ax->values = calloc((size_t)ax->n, sizeof *ax->values)))
      rc = cli_fail_status(JN_ERR_NOMEM, "out of memory");
    char *save = NULL, *tok = rc == EXIT_OK ? strtok_r(body, ",", &save) : NULL;
    for (int i = 0; rc == EXIT_OK && i < ax->n; i++, tok = strtok_r(NULL, ",", &save))
      if (!tok || jn_parse_number(tok, &ax->values[i]))
        rc = cli_usage_error(cmd, "%s %s: value %d is not a finite number in SI units", opt, spec,
                             i + 1);
  }
  if (rc == EXIT_OK && strncmp(ax->key, "set.", 4) != 0 && strncmp(ax->key, "ic.", 3) != 0 &&
      strcmp(ax->key, "amp") != 0 && strcmp(ax->key, "speed") != 0)
    rc = cli_usage_error(cmd,
                         "%s %s: unknown key '%s'; allowed: set.SECTION.KEY, ic.NAME, amp, speed",
                         opt, spec, ax->key);
  /* the key is a column name of the results: nothing that would break the CSV header (a comma,
   * a quote, a space, a control character) */
  size_t bad = rc == EXIT_OK
                   ? strspn(ax->key, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                     "0123456789_.-")
                   : 0;
  if (rc == EXIT_OK && ax->key[bad])
    rc = cli_usage_error(cmd,
                         "%s %s: the key may hold letters, digits, '_', '.' and '-' only (it "
                         "names a column of the results)",
                         opt, spec);
  free(body);
  return rc;
}

int sweep_add_axis(sweep_args *a, const char *spec, int random) {
  sweep_axis *ax = realloc(a->axes, (size_t)(a->n_axes + 1) * sizeof *ax);
  if (!ax) return cli_fail_status(JN_ERR_NOMEM, "out of memory");
  a->axes = ax;
  a->n_axes++; /* counted even when it fails, so that sweep_args_free releases it */
  return parse_axis(a->cmd, spec, random, &a->axes[a->n_axes - 1]);
}

void sweep_case_inputs(const sweep_args *a, long i, sweep_text *t) {
  double *values = calloc((size_t)a->n_axes + 1, sizeof *values);
  if (!values) {
    t->failed = 1;
    return;
  }
  sweep_case_values(a, i, values);
  sweep_text_printf(t, "%ld", i);
  for (int k = 0; k < a->n_axes; k++)
    sweep_text_printf(t, ",%.12g", values[k]);
  free(values);
}

char *sweep_run_case(const sweep_args *a, const sweep_job *job, int n_results, long i,
                     int *failed) {
  double *values = calloc((size_t)a->n_axes + 1, sizeof *values);
  sweep_text row = {0}, res = {0};
  char err[1024] = "";
  if (!values) return NULL;
  sweep_case_values(a, i, values);
  int status = job->run(a, values, &res, err, sizeof err);
  *failed = status != JN_OK || res.failed;
  if (status == JN_OK && res.failed) snprintf(err, sizeof err, "out of memory");
  sweep_case_inputs(a, i, &row);
  sweep_text_printf(&row, ",%s,", *failed ? "failed" : "ok");
  if (*failed) {
    /* a failed case has the columns of a finished one, all empty, then its message quoted,
     * CSV style, on one line */
    for (int k = 1; k < n_results; k++)
      sweep_text_printf(&row, ",");
    sweep_text_printf(&row, ",\"");
    for (const char *p = err; *p; p++)
      if (*p == '"')
        sweep_text_printf(&row, "\"\"");
      else
        sweep_text_printf(&row, "%c", *p == '\n' || *p == '\r' ? ' ' : *p);
    sweep_text_printf(&row, "\"");
  } else {
    sweep_text_printf(&row, "%s,", res.s ? res.s : "");
  }
  free(values);
  sweep_text_free(&res);
  if (row.failed) {
    sweep_text_free(&row);
    return NULL;
  }
  return row.s;
}
