/* The sweep's store and journal. The journal starts with a line naming the sweep's signature;
 * each finished case is one line "INDEX<TAB>ROW", flushed at once (and synced at most once a
 * second), so a kill loses at most the case being written, whose partial line is ignored on
 * resume. The final file is written under a temporary name and renamed; only then is the
 * journal removed. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli/sweep_store.h"

#define JOURNAL_MAGIC "# jounce sweep journal 1 "

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

unsigned long long sweep_signature(int argc, char **argv) {
  unsigned long long h = 1469598103934665603ULL; /* FNV-1a */
  for (int i = 0; i < argc; i++) {
    if (strcmp(argv[i], "--quiet") == 0) continue;
    if (strcmp(argv[i], "--threads") == 0) {
      i++;
      continue;
    }
    if (strncmp(argv[i], "--threads=", 10) == 0) continue;
    for (const char *p = argv[i]; *p; p++)
      h = (h ^ (unsigned char)*p) * 1099511628211ULL;
    h = (h ^ 0xff) * 1099511628211ULL;
  }
  return h;
}

static int load_journal(sweep_store *st, unsigned long long signature) {
  FILE *f = fopen(st->journal_path, "r");
  if (!f) return EXIT_OK; /* a new sweep */
  char *line = NULL;
  size_t cap = 0;
  ssize_t len = getline(&line, &cap, f);
  char want[64];
  snprintf(want, sizeof want, JOURNAL_MAGIC "%016llx\n", signature);
  if (len <= 0 || strcmp(line, want) != 0) {
    cli_error("%s belongs to a different sweep (other arguments); remove it, or run the command "
              "that made it",
              st->journal_path);
    free(line);
    fclose(f);
    return EXIT_INPUT;
  }
  while ((len = getline(&line, &cap, f)) > 0) {
    if (line[len - 1] != '\n') break; /* the partial last line of a killed run */
    line[len - 1] = '\0';
    char *tab = strchr(line, '\t'), *end;
    long i = tab ? strtol(line, &end, 10) : -1;
    if (!tab || end != tab || i < 0 || i >= st->n_cases || st->rows[i]) continue;
    st->rows[i] = strdup(tab + 1);
    if (!st->rows[i]) break;
    st->done++;
    if (strstr(tab + 1, ",failed,")) st->failed++;
  }
  free(line);
  fclose(f);
  return EXIT_OK;
}

int sweep_store_open(sweep_store *st, const sweep_args *a, const char *job_header,
                     unsigned long long signature) {
  memset(st, 0, sizeof *st);
  st->n_cases = a->n_cases;
  st->rows = calloc((size_t)a->n_cases, sizeof *st->rows);
  size_t hlen = strlen(job_header) + 64;
  for (int k = 0; k < a->n_axes; k++)
    hlen += strlen(a->axes[k].key) + 1;
  st->header = malloc(hlen);
  st->journal_path = malloc(strlen(a->out) + 16);
  if (!st->rows || !st->header || !st->journal_path) {
    cli_error("out of memory for %ld cases", a->n_cases);
    return EXIT_OTHER;
  }
  size_t len = (size_t)sprintf(st->header, "case");
  for (int k = 0; k < a->n_axes; k++)
    len += (size_t)sprintf(st->header + len, ",%s", a->axes[k].key);
  sprintf(st->header + len, ",status,%s,error", job_header);
  sprintf(st->journal_path, "%s.journal", a->out);
  st->show_progress = !a->quiet && isatty(STDERR_FILENO);
  st->t_start = st->last_sync = now();
  /* results on stdout, a device or a FIFO have no folder to keep a journal in: no resume */
  if (!cli_output_is_file(a->out) || !cli_output_is_file(st->journal_path)) {
    st->journal_path[0] = '\0';
    return EXIT_OK;
  }
  int rc = load_journal(st, signature);
  if (rc != EXIT_OK) return rc;
  int fresh = st->done == 0 && access(st->journal_path, F_OK) != 0;
  st->journal = fopen(st->journal_path, fresh ? "w" : "a");
  if (!st->journal) {
    cli_error("%s: cannot write the journal: %s", st->journal_path, strerror(errno));
    return EXIT_OTHER;
  }
  if (fresh) fprintf(st->journal, JOURNAL_MAGIC "%016llx\n", signature);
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
  if (fprintf(st->journal, "%ld\t%s\n", i, row) < 0 || fflush(st->journal) != 0) st->io_error = 1;
  double t = now();
  if (t - st->last_sync > 1.0) {
    fdatasync(fileno(st->journal));
    st->last_sync = t;
  }
}

int sweep_store_finish(sweep_store *st, const sweep_args *a) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  int rc = EXIT_OK;
  if (!ctx) return EXIT_OTHER;
  if (st->io_error) {
    cli_error("%s: writing the journal failed; the finished cases are kept there, run again to "
              "resume",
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
