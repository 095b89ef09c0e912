/* The program's shared plumbing: one error line per failure with a documented exit status,
 * model loading from the common options, initial conditions by state name, and output files
 * that are written under a temporary name in the same directory and renamed only when
 * complete. The temporary names are the program's only global state: the signal handler
 * needs them to remove partial files on SIGINT or SIGTERM. */
#include "cli/cli.h"

#include <cjson/cJSON.h>

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int cli_fail_status(int status, const char *msg) {
  fprintf(stderr, "jounce: error: %s\n", msg);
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
  char msg[512];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  fprintf(stderr, "jounce: error: %s (see jounce %s --help)\n", msg, cmd);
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
 * 9007199254740992 as 9.0072e+15, a larger number, and 1048576 as 1.04858e+06). */
static const char *shortest(char *buf, size_t cap, double v) {
  for (int prec = 1; prec <= 17; prec++) {
    snprintf(buf, cap, "%.*g", prec, v);
    if (strtod(buf, NULL) == v) break;
  }
  return buf;
}

int cli_number(const char *opt, const char *arg, double lo, double hi, double *out) {
  double v;
  if (jn_parse_number(arg, &v) != JN_OK) {
    fprintf(stderr, "jounce: error: %s %s: not a finite number\n", opt, arg);
    return EXIT_INPUT;
  }
  if (v < lo || v > hi) {
    char l[32], h[32];
    fprintf(stderr, "jounce: error: %s %s: out of range, allowed %s .. %s\n", opt, arg,
            shortest(l, sizeof l, lo), shortest(h, sizeof h, hi));
    return EXIT_INPUT;
  }
  *out = v;
  return EXIT_OK;
}

void cli_csv_header(FILE *f, const jn_system_desc *d) {
  fprintf(f, "t");
  for (int i = 0; i < d->n; i++)
    fprintf(f, ",%s", d->names[i]);
  fprintf(f, ",mode\n");
}

void cli_csv_row(FILE *f, double t, const double *y, int n, int branch) {
  fprintf(f, "%.15g", t);
  for (int i = 0; i < n; i++)
    fprintf(f, ",%.15g", y[i]);
  fprintf(f, ",%d\n", branch);
}

void cli_csv_event(FILE *f, double t, const char *guard, int dir, int from, int to) {
  fprintf(f, "%.15g,%s,%s,%d,%d\n", t, guard, dir > 0 ? "rising" : "falling", from, to);
}

/* ---- output files ----------------------------------------------------------------------- */

#define MAX_PENDING 16
#define PATH_LEN 4096

static char pending[MAX_PENDING][PATH_LEN];
static volatile sig_atomic_t pending_used[MAX_PENDING];

struct cli_out {
  FILE *f;
  int slot;
  char *final;
};

static void on_signal(int sig) {
  for (int i = 0; i < MAX_PENDING; i++)
    if (pending_used[i]) unlink(pending[i]);
  signal(sig, SIG_DFL);
  raise(sig);
}

void cli_install_signal_handlers(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGHUP, &sa, NULL);
}

cli_out *cli_out_open(jn_ctx *ctx, const char *path) {
  struct stat sb;
  if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode)) {
    /* a device or a pipe (/dev/stdout, /dev/full, a FIFO) is written in place: renaming a
     * temporary over it would replace it */
    cli_out *o = calloc(1, sizeof *o);
    if (!o || !(o->final = strdup(path)) || !(o->f = fopen(path, "w"))) {
      jn_fail(ctx, JN_ERR_IO, "%s: cannot write: %s", path, o ? strerror(errno) : "out of memory");
      if (o) free(o->final);
      free(o);
      return NULL;
    }
    o->slot = -1;
    return o;
  }
  int slot = -1;
  for (int i = 0; i < MAX_PENDING && slot < 0; i++)
    if (!pending_used[i]) slot = i;
  if (slot < 0 || strlen(path) + 16 >= PATH_LEN) {
    jn_fail(ctx, JN_ERR_IO, "%s: too many outputs or too long a path", path);
    return NULL;
  }
  cli_out *o = calloc(1, sizeof *o);
  if (!o || !(o->final = strdup(path))) {
    free(o);
    jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    return NULL;
  }
  snprintf(pending[slot], PATH_LEN, "%s.tmp.XXXXXX", path);
  int fd = mkstemp(pending[slot]);
  if (fd < 0) {
    jn_fail(ctx, JN_ERR_IO, "%s: cannot create a file here: %s", path, strerror(errno));
    free(o->final);
    free(o);
    return NULL;
  }
  pending_used[slot] = 1;
  o->slot = slot;
  mode_t mask = umask(0); /* mkstemp makes 0600; the final file gets the usual mode */
  umask(mask);
  fchmod(fd, 0666 & ~mask);
  o->f = fdopen(fd, "w");
  if (!o->f) {
    jn_fail(ctx, JN_ERR_IO, "%s: %s", path, strerror(errno));
    close(fd);
    cli_out_abort(o);
    return NULL;
  }
  return o;
}

FILE *cli_out_file(cli_out *o) { return o->f; }

void cli_out_abort(cli_out *o) {
  if (!o) return;
  if (o->f) fclose(o->f);
  if (o->slot >= 0) {
    unlink(pending[o->slot]);
    pending_used[o->slot] = 0;
  }
  free(o->final);
  free(o);
}

int cli_out_commit(jn_ctx *ctx, cli_out *o) {
  int status = JN_OK;
  if (fflush(o->f) != 0 || ferror(o->f) || (o->slot >= 0 && fsync(fileno(o->f)) != 0)) {
    status = jn_fail(ctx, JN_ERR_IO, "%s: write failed: %s", o->final, strerror(errno));
  }
  if (fclose(o->f) != 0 && status == JN_OK)
    status = jn_fail(ctx, JN_ERR_IO, "%s: write failed: %s", o->final, strerror(errno));
  o->f = NULL;
  if (status == JN_OK && o->slot >= 0 && rename(pending[o->slot], o->final) != 0)
    status = jn_fail(ctx, JN_ERR_IO, "%s: cannot rename the finished file: %s", o->final,
                     strerror(errno));
  if (status == JN_OK) {
    if (o->slot >= 0) pending_used[o->slot] = 0;
    free(o->final);
    free(o);
  } else {
    cli_out_abort(o);
  }
  return status;
}

int cli_write_json(jn_ctx *ctx, const char *path, cJSON *root) {
  char *txt = cJSON_Print(root);
  int status = JN_OK;
  cJSON_Delete(root);
  if (!txt) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory writing the JSON");
  if (strcmp(path, "-") == 0) {
    puts(txt);
  } else {
    cli_out *o = cli_out_open(ctx, path);
    if (!o) {
      status = jn_ctx_status(ctx);
    } else {
      fprintf(cli_out_file(o), "%s\n", txt);
      status = cli_out_commit(ctx, o);
    }
  }
  free(txt);
  return status;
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
