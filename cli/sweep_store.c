/* The sweep's store and journal. The journal's first line names the format and the sweep's
 * signature: a hash of the program version, one of the resolved model (the canonical INI of
 * a first case, so an edited model file counts, its name does not) and one of every option
 * that determines a row (not --threads, --quiet, --out or --plot). Each finished case is one
 * line "INDEX<TAB>CHECK<TAB>ROW", CHECK a hash of the signature, the index and the row,
 * flushed at once (and synced at most once a second), so a kill loses at most the case being
 * written. On resume a row is taken only when its check, its index, its input columns and its
 * number of columns are right; any other row (edited, truncated, from another sweep) is
 * computed again. A journal of another version or model is stale: it is started afresh, with
 * a warning. A journal of other options is refused: it belongs to a different sweep. The final
 * file is written under a temporary name and renamed; only then is the journal removed. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli/sweep_store.h"

#include <cjson/cJSON.h>

#define JOURNAL_MAGIC "# jounce sweep journal 2"

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* FNV-1a, 64 bits */
static unsigned long long fnv(unsigned long long h, const char *s) {
  for (const char *p = s; *p; p++)
    h = (h ^ (unsigned char)*p) * 1099511628211ULL;
  return (h ^ 0xff) * 1099511628211ULL; /* a terminator, so that "ab","c" != "a","bc" */
}
#define FNV_START 1469598103934665603ULL

/* Every option that determines a row, as text. A new field of jn_sim_opts must be added
 * here: the assertion below makes the build say so. */
_Static_assert(sizeof(jn_sim_opts) == 128, "a jn_sim_opts field changed: update the sweep "
                                           "signature in cli/sweep_store.c, then this size");
static unsigned long long options_hash(const sweep_args *a) {
  sweep_text t = {0};
  const jn_sim_opts *o = &a->opts;
  sweep_text_printf(&t, "job=%s\nmodel=%s\nlinearized=%d\n", a->job, a->model, a->base.linearized);
  for (int i = 0; i < a->base.n_sets; i++)
    sweep_text_printf(&t, "set=%s\n", a->base.sets[i]);
  for (int i = 0; i < a->base.n_ics; i++)
    sweep_text_printf(&t, "ic=%s\n", a->base.ics[i]);
  for (int k = 0; k < a->n_axes; k++) {
    const sweep_axis *ax = &a->axes[k];
    sweep_text_printf(&t, "axis=%s %d %d %a %a:", ax->key, ax->random, ax->n, ax->a, ax->b);
    for (int i = 0; !ax->random && i < ax->n; i++)
      sweep_text_printf(&t, " %a", ax->values[i]);
    sweep_text_printf(&t, "\n");
  }
  sweep_text_printf(&t, "samples=%ld seed=%llu timing=%d\n", a->samples, a->seed, a->timing);
  /* -1: the default, as the int option wrote it, so that those journals keep their signature */
  sweep_text_printf(&t, "amp=%a tol=%a nnm=%d order=%d branch=%s\n", a->amp, a->tol, a->nnm,
                    a->order, a->branch ? a->branch : "-1");
  sweep_text_printf(&t, "t0=%a t_end=%a rtol=%a atol=%a dt_out=%a integrator=%s\n", o->t0, o->t_end,
                    o->rtol, o->atol, o->dt_out, jn_integrator_name(o->integrator));
  sweep_text_printf(&t,
                    "initial_branch=%d max_steps=%ld zeno_events=%d zeno_window=%a "
                    "max_events=%ld h_fixed=%a restart=%d stock_kernels=%d\n",
                    o->initial_branch, o->max_steps, o->zeno_events, o->zeno_window, o->max_events,
                    o->h_fixed, (int)o->restart, o->stock_kernels);
  /* only when set, so that the journals of runs without them keep their signature */
  if (o->h_max > 0) sweep_text_printf(&t, "h_max=%a\n", o->h_max);
  if (o->no_warnings) sweep_text_printf(&t, "no_warnings=1\n"); /* rows count the warnings */
  for (long i = 0; i < o->n_stop_times; i++)
    sweep_text_printf(&t, "stop=%a\n", o->stop_times[i]);
  for (int i = 0; i < a->road.n_specs; i++)
    sweep_text_printf(&t, "road=%s\n", a->road.specs[i]);
  if (a->road.speed_given) sweep_text_printf(&t, "speed=%a\n", a->road.speed);
  /* out of memory: a hash no journal has, so nothing is resumed */
  unsigned long long h = t.failed ? 0 : fnv(FNV_START, t.s);
  sweep_text_free(&t);
  return h;
}

static unsigned long long row_check(const sweep_store *st, long i, const char *row) {
  char idx[32];
  snprintf(idx, sizeof idx, "%ld", i);
  unsigned long long h = FNV_START;
  for (int k = 0; k < 3; k++) {
    char s[24];
    snprintf(s, sizeof s, "%016llx", st->sig[k]);
    h = fnv(h, s);
  }
  return fnv(fnv(h, idx), row);
}

/* A journal row is taken only when everything about it is right. */
static int row_valid(const sweep_store *st, const sweep_args *a, long i, const char *row) {
  sweep_text in = {0};
  sweep_case_inputs(a, i, &in);
  size_t n = in.failed ? 0 : in.len;
  int ok = n > 0 && strncmp(row, in.s, n) == 0 &&
           (strncmp(row + n, ",ok,", 4) == 0 || strncmp(row + n, ",failed,", 8) == 0) &&
           sweep_csv_fields(row) == st->n_fields;
  sweep_text_free(&in);
  return ok;
}

/* The journal's rows that are valid for this sweep; how many others there were. */
static int load_rows(sweep_store *st, const sweep_args *a, FILE *f, long *invalid) {
  char *line = NULL;
  size_t cap = 0;
  ssize_t len;
  while ((len = getline(&line, &cap, f)) > 0) {
    if (line[len - 1] != '\n') break; /* the partial last line of a killed run */
    line[len - 1] = '\0';
    char *tab = strchr(line, '\t'), *tab2 = tab ? strchr(tab + 1, '\t') : NULL, *end;
    errno = 0;
    long i = tab2 ? strtol(line, &end, 10) : -1;
    unsigned long long check = tab2 ? strtoull(tab + 1, &end, 16) : 0;
    if (!tab2 || errno || end != tab2 || i < 0 || i >= st->n_cases || st->rows[i] ||
        check != row_check(st, i, tab2 + 1) || !row_valid(st, a, i, tab2 + 1)) {
      (*invalid)++;
      continue;
    }
    if (!(st->rows[i] = strdup(tab2 + 1))) {
      free(line);
      return cli_fail_status(JN_ERR_NOMEM, "out of memory");
    }
    st->done++;
    if (strstr(tab2 + 1, ",failed,")) st->failed++;
  }
  free(line);
  return EXIT_OK;
}

/* Reads the journal if there is one: *fresh = 1 when it is to be started afresh. */
static int load_journal(sweep_store *st, const sweep_args *a, int *fresh) {
  FILE *f = fopen(st->journal_path, "r");
  *fresh = 1;
  if (!f) return EXIT_OK; /* a new sweep */
  char *line = NULL;
  size_t cap = 0;
  unsigned long long sig[3];
  int rc = EXIT_OK, n = 0;
  ssize_t len = getline(&line, &cap, f);
  if (len > 0 &&
      sscanf(line, JOURNAL_MAGIC " version=%16llx model=%16llx options=%16llx\n%n", &sig[0],
             &sig[1], &sig[2], &n) == 3 &&
      n == len) {
    if (sig[2] != st->sig[2]) {
      cli_error("%s belongs to a different sweep (other options); remove it, or run the command "
                "that made it",
                st->journal_path);
      rc = EXIT_INPUT;
    } else if (sig[0] != st->sig[0] || sig[1] != st->sig[1]) {
      cli_warning("%s was written %s; its cases are computed again", st->journal_path,
                  sig[0] != st->sig[0] ? "by another version of jounce"
                                       : "for other model contents (the model changed)");
    } else {
      long invalid = 0;
      *fresh = 0;
      rc = load_rows(st, a, f, &invalid);
      if (rc == EXIT_OK && invalid)
        cli_warning("%s: %ld %s not valid for this sweep (changed, cut or from another "
                    "sweep); %s computed again",
                    st->journal_path, invalid, invalid == 1 ? "row is" : "rows are",
                    invalid == 1 ? "its case is" : "those cases are");
    }
  } else if (len > 0 && strncmp(line, "# jounce sweep journal ", 23) == 0) {
    cli_warning("%s was written by another version of jounce; its cases are computed again",
                st->journal_path);
  } else {
    cli_error("%s exists and is not a jounce sweep journal; remove it or choose another --out",
              st->journal_path);
    rc = EXIT_INPUT;
  }
  free(line);
  fclose(f);
  return rc;
}

/* Whether the journal ends in the middle of a line (a killed run's partial row). */
static int ends_mid_line(FILE *f) {
  if (fseek(f, -1, SEEK_END) != 0) return 0;
  int c = fgetc(f);
  fseek(f, 0, SEEK_END);
  return c != '\n' && c != EOF;
}

int sweep_store_open(sweep_store *st, const sweep_args *a, const char *job_header,
                     const char *model_ini) {
  memset(st, 0, sizeof *st);
  st->n_cases = a->n_cases;
  st->rows = calloc((size_t)a->n_cases, sizeof *st->rows);
  sweep_text header = {0};
  sweep_text_printf(&header, "case");
  for (int k = 0; k < a->n_axes; k++)
    sweep_text_printf(&header, ",%s", a->axes[k].key);
  sweep_text_printf(&header, ",status,%s,error", job_header);
  st->header = header.s;
  st->journal_path = malloc(strlen(a->out) + 16);
  if (!st->rows || header.failed || !st->journal_path) {
    cli_error("out of memory for %ld cases", a->n_cases);
    return EXIT_OTHER;
  }
  st->n_fields = sweep_csv_fields(st->header);
  st->sig[0] = fnv(FNV_START, jn_version());
  st->sig[1] = fnv(FNV_START, model_ini);
  st->sig[2] = options_hash(a);
  sprintf(st->journal_path, "%s.journal", a->out);
  st->show_progress = !a->quiet && isatty(STDERR_FILENO);
  st->t_start = st->last_sync = now();
  /* results on stdout, a device or a FIFO have no folder to keep a journal in: no resume */
  if (!cli_output_is_file(a->out) || !cli_output_is_file(st->journal_path)) {
    st->journal_path[0] = '\0';
    return EXIT_OK;
  }
  int fresh;
  int rc = load_journal(st, a, &fresh);
  if (rc != EXIT_OK) return rc;
  st->journal = fopen(st->journal_path, fresh ? "w" : "a+");
  if (!st->journal) {
    cli_error("%s: cannot write the journal: %s", st->journal_path, strerror(errno));
    return EXIT_OTHER;
  }
  if (fresh)
    fprintf(st->journal, JOURNAL_MAGIC " version=%016llx model=%016llx options=%016llx\n",
            st->sig[0], st->sig[1], st->sig[2]);
  else if (ends_mid_line(st->journal))
    fputc('\n', st->journal); /* so that the next row starts a line of its own */
  if (fflush(st->journal) != 0) {
    cli_error("%s: %s", st->journal_path, strerror(errno));
    return EXIT_OTHER;
  }
  if (st->done > 0 && !a->quiet)
    fprintf(stderr, "jounce: resuming %s: %ld of %ld cases already done\n", a->out, st->done,
            st->n_cases);
  return EXIT_OK;
}

int sweep_store_is_done(const sweep_store *st, long i) { return st->rows[i] != NULL; }

void sweep_store_put(sweep_store *st, long i, char *row, int failed) {
  if (!row) {
    st->io_error = 1;
    return;
  }
  st->rows[i] = row;
  st->done++;
  st->done_now++;
  st->failed += failed;
  if (!st->journal) return;
  if (fprintf(st->journal, "%ld\t%016llx\t%s\n", i, row_check(st, i, row), row) < 0 ||
      fflush(st->journal) != 0)
    st->io_error = 1;
  double t = now();
  if (t - st->last_sync > 1.0) {
    fdatasync(fileno(st->journal));
    st->last_sync = t;
  }
}

void sweep_progress(sweep_store *st, int force) {
  double t = now();
  if (!st->show_progress || (!force && t - st->last_print < 0.25)) return;
  st->last_print = t;
  double rate = (double)st->done_now / fmax(t - st->t_start, 1e-9);
  long left = st->n_cases - st->done;
  fprintf(stderr, "\rsweep: %ld/%ld done, %ld failed, %.3g cases/s, ~%.0f s left   ", st->done,
          st->n_cases, st->failed, rate, rate > 0 ? (double)left / rate : 0.0);
  if (force) fputc('\n', stderr);
}

/* The index of field `name` of the CSV line `line` (no quotes before it), or -1. */
static int field_index(const char *line, const char *name) {
  size_t len = strlen(name);
  for (int k = 0; line; k++) {
    if (strncmp(line, name, len) == 0 && (line[len] == ',' || line[len] == '\0')) return k;
    line = strchr(line, ',');
    if (line) line++;
  }
  return -1;
}

/* Field k of the CSV line as a number; 0 when the field is empty or missing (a failed case). */
static long field_long(const char *line, int k) {
  for (int i = 0; i < k && line; i++) {
    line = strchr(line, ',');
    if (line) line++;
  }
  return line ? strtol(line, NULL, 10) : 0;
}

/* The cases whose runs warned (the job's warnings column): in one warning line, how many, the
 * first few, and how to see the texts; every one in `warned` (a JSON array, may be NULL). */
static void warn_cases(const sweep_store *st, const sweep_args *a, cJSON *warned) {
  int k = field_index(st->header, "warnings");
  long n = 0;
  char list[160] = "";
  size_t used = 0;
  for (long i = 0; k >= 0 && i < st->n_cases; i++) {
    if (!st->rows[i] || field_long(st->rows[i], k) <= 0) continue;
    if (++n <= 5)
      used += (size_t)snprintf(list + used, sizeof list - used, "%s%ld", n > 1 ? ", " : "", i);
    if (warned) cJSON_AddItemToArray(warned, cJSON_CreateNumber((double)i));
  }
  if (n == 0) return;
  cli_warning("%s: %ld of %ld cases ran with warnings (case%s %s%s): their results may be wrong; "
              "the warnings column counts them, and jounce %s with a case's inputs prints them",
              a->out, n, st->n_cases, n > 1 ? "s" : "", list, n > 5 ? ", ..." : "", a->job);
}

int sweep_store_finish(sweep_store *st, const sweep_args *a) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  int rc = EXIT_OK;
  if (!ctx) return EXIT_OTHER;
  if (st->io_error) {
    cli_error(
        "%s: writing the journal failed; the finished cases are kept there, run again to resume",
        st->journal_path);
    jn_ctx_free(ctx);
    return EXIT_OTHER;
  }
  cli_out *o = cli_out_open(ctx, a->out);
  if (!o) {
    rc = cli_fail(ctx);
  } else {
    FILE *f = cli_out_file(o);
    fprintf(f, "%s\n", st->header);
    for (long i = 0; i < st->n_cases; i++)
      fprintf(f, "%s\n", st->rows[i] ? st->rows[i] : "");
    if (cli_out_commit(ctx, o) != JN_OK) rc = cli_fail(ctx);
  }
  if (rc == EXIT_OK) {
    st->finished = 1; /* the journal goes once the whole command has succeeded */
    if (!a->quiet)
      fprintf(stderr, "jounce: %s: %ld cases, %ld failed\n", a->out, st->n_cases, st->failed);
    /* the cases that warned: a warning line, with --quiet too (a warning is not progress) */
    cJSON *root = a->json ? cJSON_CreateObject() : NULL;
    if (root) {
      cJSON_AddStringToObject(root, "job", a->job);
      cJSON_AddStringToObject(root, "model", a->model);
      cJSON_AddStringToObject(root, "out", a->out);
      cJSON_AddNumberToObject(root, "cases", (double)st->n_cases);
      cJSON_AddNumberToObject(root, "failed", (double)st->failed);
      cJSON_AddNumberToObject(root, "computed_now", (double)st->done_now);
    }
    warn_cases(st, a, root ? cJSON_AddArrayToObject(root, "warned_cases") : NULL);
    if (root) {
      if (cli_write_json(ctx, a->json, root) != JN_OK) {
        rc = cli_fail(ctx);
        st->finished = 0; /* the journal stays: the run did not succeed */
      }
    }
  }
  jn_ctx_free(ctx);
  return rc;
}

void sweep_store_drop_journal(sweep_store *st) {
  if (!st->finished || !st->journal) return;
  fclose(st->journal);
  st->journal = NULL;
  unlink(st->journal_path);
}

void sweep_store_close(sweep_store *st) {
  if (st->rows)
    for (long i = 0; i < st->n_cases; i++)
      free(st->rows[i]);
  free(st->rows);
  free(st->header);
  free(st->journal_path);
  if (st->journal) fclose(st->journal);
  memset(st, 0, sizeof *st);
}
