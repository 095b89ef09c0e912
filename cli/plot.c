/* Figures through gnuplot, for every command that draws: the one gnuplot runner and the
 * figure style. A command writes the body of a gnuplot script (what to draw) with the text and
 * path writers below, which are the only way user text (titles, model and coordinate names,
 * file names) gets into a script: text is a single-quoted literal with its control characters
 * shown as \n, \t or \xHH, and a path that gnuplot cannot be given literally (one with a
 * control character) is refused, so no user text is ever executed. The runner adds the terminal
 * (from the image's extension, text set noenhanced), keeps the script beside the image
 * (FILE.gp, so that the figure can be remade or restyled with `gnuplot FILE.gp` in that
 * folder), feeds it to gnuplot on its standard input with gnuplot's standard output on the
 * image's temporary file, and commits script and image together only when gnuplot finished in
 * time with status 0 and wrote something. Line panels over time and heat maps over two sweep
 * keys are built here too, from a CSV data file whose header names the columns. */
#include "cli/cli.h"

#include <errno.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* A gnuplot that has not finished after this long is killed (JOUNCE_PLOT_TIMEOUT overrides):
 * the largest figures jounce draws take about a second. */
#define PLOT_TIMEOUT_DEFAULT 60.0

const char *cli_plot_format(const char *image) {
  static const char *const formats[] = {"svg", "png", "pdf"};
  const char *ext = cli_path_extension(image);
  for (size_t i = 0; ext && i < sizeof formats / sizeof formats[0]; i++)
    if (strcmp(ext, formats[i]) == 0) return formats[i];
  return NULL;
}

static const char *base_name(const char *path) {
  const char *slash = strrchr(path, '/');
  return slash ? slash + 1 : path;
}

/* ---- user text and paths in a script ---------------------------------------------------- */

static int is_control(unsigned char c) { return c < 0x20 || c == 0x7f; }

static int nameable(const char *path) {
  for (const unsigned char *p = (const unsigned char *)path; *p; p++)
    if (is_control(*p)) return 0;
  return 1;
}

void cli_gp_text(FILE *f, const char *s) {
  /* gnuplot substitutes `...` and @macros outside single quotes and in double quotes, never in
   * single quotes, where only the quote itself is special; a newline would end the command */
  fputc('\'', f);
  cli_put_escaped(f, s, '\'');
  fputc('\'', f);
}

static int gp_path(jn_ctx *ctx, FILE *f, const char *path) {
  if (!nameable(path))
    return jn_fail(ctx, JN_ERR_INPUT,
                   "plot: a file name with a control character (newline, tab, ...) cannot be "
                   "given to gnuplot; rename it");
  cli_gp_text(f, path);
  return JN_OK;
}

int cli_plot_arg(const char *cmd, const char *opt, const char *path) {
  if (!path) return EXIT_OK;
  if (!nameable(path))
    return cli_usage_error(cmd,
                           "%s: the path has a control character (newline, tab, ...), which a "
                           "gnuplot script cannot name",
                           opt);
  if (!cli_plot_format(path))
    return cli_usage_error(cmd, "%s %s: unknown image format; use .svg, .png or .pdf", opt, path);
  return EXIT_OK;
}

int cli_plot_data_arg(const char *cmd, const char *opt, const char *path) {
  if (path && !nameable(path))
    return cli_usage_error(cmd,
                           "%s: the path has a control character (newline, tab, ...), which the "
                           "figure's gnuplot script cannot name",
                           opt);
  return EXIT_OK;
}

int cli_plot_with_data(const char *cmd, const char *plot, const char **out, char *buf,
                       size_t size) {
  if (!plot) return EXIT_OK;
  int rc = cli_plot_arg(cmd, "--plot", plot);
  if (rc == EXIT_OK) rc = cli_plot_data_arg(cmd, "--out", *out);
  if (rc == EXIT_OK && !*out) {
    if (cli_plot_sibling(plot, "csv", buf, size) != 0)
      return cli_usage_error(cmd, "--plot %s: path too long", plot);
    *out = buf;
  }
  if (rc == EXIT_OK && !cli_output_is_file(*out))
    rc = cli_usage_error(cmd,
                         "--plot %s: gnuplot reads the data from --out %s, which must then "
                         "be a file",
                         plot, *out);
  return rc;
}

int cli_plot_beside(cli_files *fs, const char *cmd, const char *plot, const char *out, char *buf,
                    size_t size) {
  const char *data = out;
  int rc = cli_plot_with_data(cmd, plot, &data, buf, size);
  if (rc != EXIT_OK) return rc;
  cli_files_output(fs, "--out", out);
  cli_files_plot(fs, "--plot", plot, plot && !out ? buf : NULL);
  return EXIT_OK;
}

/* The folder gnuplot runs in: the image's. */
static void image_dir(const char *image, char *dir, size_t size) {
  const char *slash = strrchr(image, '/');
  if (slash)
    snprintf(dir, size, "%.*s", (int)(slash - image + 1), image);
  else
    snprintf(dir, size, ".");
}

int cli_gp_data(jn_ctx *ctx, FILE *f, const char *image, const char *data) {
  /* gnuplot runs in the image's folder: the data is named by its base name when it lies
   * there, else by its absolute path */
  const char *slash = strrchr(image, '/'), *dslash = strrchr(data, '/');
  size_t dlen = dslash ? (size_t)(dslash - data + 1) : 0;
  int same =
      slash ? dlen == (size_t)(slash - image + 1) && strncmp(data, image, dlen) == 0 : dlen == 0;
  if (same) return gp_path(ctx, f, base_name(data));
  if (data[0] == '/') return gp_path(ctx, f, data);
  char cwd[4096], abs[8192];
  if (!getcwd(cwd, sizeof cwd) || snprintf(abs, sizeof abs, "%s/%s", cwd, data) >= (int)sizeof abs)
    return jn_fail(ctx, JN_ERR_IO, "plot: cannot name %s from the image's folder", data);
  return gp_path(ctx, f, abs);
}

/* ---- the runner ------------------------------------------------------------------------- */

static double now_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int plot_timeout(jn_ctx *ctx, double *out) {
  const char *env = getenv("JOUNCE_PLOT_TIMEOUT");
  *out = PLOT_TIMEOUT_DEFAULT;
  if (!env || !*env) return JN_OK;
  if (jn_parse_number(env, out) != JN_OK || !(*out > 0) || *out > 1e6)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "JOUNCE_PLOT_TIMEOUT: not a number of seconds in (0, 1e6]; unset it for the "
                   "default %g s",
                   PLOT_TIMEOUT_DEFAULT);
  return JN_OK;
}

/* Keeps the tail of gnuplot's messages: the last one is the cause. */
static void keep_tail(char *msg, size_t size, size_t *used, const char *chunk, size_t n) {
  for (size_t i = 0; i < n; i++) {
    if (*used + 1 >= size) {
      memmove(msg, msg + size / 2, size / 2);
      *used -= size / 2;
    }
    msg[(*used)++] = chunk[i];
  }
  msg[*used] = '\0';
}

/* The last non-empty line of gnuplot's messages, squeezed to one line. */
static const char *last_line(char *msg) {
  size_t used = strlen(msg);
  while (used > 0 && (msg[used - 1] == '\n' || msg[used - 1] == ' ' || msg[used - 1] == '\r'))
    msg[--used] = '\0';
  char *last = strrchr(msg, '\n');
  last = last ? last + 1 : msg;
  while (*last == ' ' || *last == '\t' || *last == '^')
    last++;
  for (char *p = last; *p; p++)
    if (is_control((unsigned char)*p)) *p = ' ';
  return *last ? last : "no message";
}

/* Runs gnuplot in `dir` on `script` (fed on its standard input), its standard output going to
 * `out_fd`, for at most `timeout` seconds. On failure the context holds the cause. */
static int run_gnuplot(jn_ctx *ctx, const char *dir, const char *script, size_t len, int out_fd,
                       double timeout) {
  int in[2] = {-1, -1}, err[2] = {-1, -1}, status = JN_OK, ws = 0, timed_out = 0;
  char msg[2048] = "";
  size_t used = 0;
  struct sigaction ign, old_pipe;
  memset(&ign, 0, sizeof ign);
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  /* a gnuplot that exits before reading the whole script must not kill jounce by SIGPIPE */
  sigaction(SIGPIPE, &ign, &old_pipe);
  if (pipe(in) != 0 || pipe(err) != 0) {
    status = jn_fail(ctx, JN_ERR_IO, "plot: pipe failed: %s", strerror(errno));
    goto cleanup;
  }
  fflush(NULL);
  pid_t pid = fork();
  if (pid < 0) {
    status = jn_fail(ctx, JN_ERR_IO, "plot: fork failed: %s", strerror(errno));
    goto cleanup;
  }
  if (pid == 0) {
    /* its own process group, so that a time-out kills whatever it started too */
    setpgid(0, 0);
    signal(SIGPIPE, SIG_DFL);
    if (chdir(dir) != 0 || dup2(in[0], 0) < 0 || dup2(out_fd, 1) < 0 || dup2(err[1], 2) < 0)
      _exit(126);
    close(in[0]);
    close(in[1]);
    close(err[0]);
    close(err[1]);
    execlp("gnuplot", "gnuplot", "-e", "to_stdout=1", "-", (char *)NULL);
    _exit(127);
  }
  setpgid(pid, pid);
  close(in[0]);
  close(err[1]);
  in[0] = err[1] = -1;
  double deadline = now_seconds() + timeout;
  const char *p = script;
  while (in[1] >= 0 || err[0] >= 0) {
    struct pollfd fds[2] = {{in[1], POLLOUT, 0}, {err[0], POLLIN, 0}};
    double left = deadline - now_seconds();
    if (left <= 0) {
      timed_out = 1;
      break;
    }
    int r = poll(fds, 2, (int)ceil(left * 1e3));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) break;
    if (in[1] >= 0 && fds[0].revents) {
      ssize_t w = (fds[0].revents & POLLOUT) ? write(in[1], p, len) : -1;
      if (w > 0) p += w, len -= (size_t)w;
      if (len == 0 || (w < 0 && errno != EINTR && errno != EAGAIN)) { /* done, or gnuplot left */
        close(in[1]);
        in[1] = -1;
      }
    }
    if (err[0] >= 0 && fds[1].revents) {
      char chunk[512];
      ssize_t n = read(err[0], chunk, sizeof chunk);
      if (n > 0)
        keep_tail(msg, sizeof msg, &used, chunk, (size_t)n);
      else if (n == 0 || (errno != EINTR && errno != EAGAIN)) {
        close(err[0]);
        err[0] = -1;
      }
    }
  }
  for (;;) { /* its streams are closed; give it the rest of the time to exit */
    pid_t w = timed_out ? 0 : waitpid(pid, &ws, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) break;
    if (timed_out || now_seconds() >= deadline) {
      timed_out = 1;
      kill(-pid, SIGKILL);
      kill(pid, SIGKILL);
      while (waitpid(pid, &ws, 0) < 0 && errno == EINTR) {
      }
      break;
    }
    struct timespec nap = {0, 5000000};
    nanosleep(&nap, NULL);
  }
  if (timed_out)
    status = jn_fail(ctx, JN_ERR_IO,
                     "plot: gnuplot did not finish within %g s and was stopped "
                     "(JOUNCE_PLOT_TIMEOUT sets the limit); no figure written",
                     timeout);
  else if (WIFEXITED(ws) && WEXITSTATUS(ws) == 127)
    status = jn_fail(ctx, JN_ERR_IO,
                     "plot: gnuplot could not be run (is it installed? "
                     "apt-get install gnuplot-nox)");
  else if (!WIFEXITED(ws) || WEXITSTATUS(ws) != 0)
    status = jn_fail(ctx, JN_ERR_IO, "plot: gnuplot failed: %s", last_line(msg));

cleanup:
  for (int i = 0; i < 2; i++) {
    if (in[i] >= 0) close(in[i]);
    if (err[i] >= 0) close(err[i]);
  }
  sigaction(SIGPIPE, &old_pipe, NULL);
  return status;
}

/* The script's preamble: one style for every figure (the terminal for the image's format,
 * text set literally, white background), and the output when the script is run by hand. */
static void write_preamble(FILE *f, const char *image, const char *gp, int width, int height) {
  const char *fmt = cli_plot_format(image);
  fprintf(f, "# Written by jounce; remake the figure with `gnuplot ");
  for (const char *c = base_name(gp); *c; c++) /* a comment ends at a newline: none here */
    fputc(is_control((unsigned char)*c) ? '?' : *c, f);
  fprintf(f, "` in this folder.\n");
  if (strcmp(fmt, "svg") == 0)
    fprintf(f,
            "set terminal svg size %d,%d dynamic noenhanced font 'Sans,12' background "
            "rgb 'white'\n",
            width, height);
  else if (strcmp(fmt, "png") == 0)
    fprintf(f,
            "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) set terminal pngcairo size %d,%d "
            "noenhanced font 'Sans,11' background rgb 'white'; else set terminal png size "
            "%d,%d noenhanced\n",
            width, height, width, height);
  else
    fprintf(f, "set terminal pdfcairo size %.2fin,%.2fin noenhanced font 'Sans,9'\n", width / 110.0,
            height / 110.0);
  fprintf(f, "set encoding utf8\nset datafile separator ','\n");
  fprintf(f, "# jounce runs this with to_stdout set and keeps the image only when it succeeds\n");
  fprintf(f, "if (!exists('to_stdout')) set output ");
  cli_gp_text(f, base_name(image));
  fprintf(f, "\n");
}

int cli_gnuplot(jn_ctx *ctx, const char *image, int width, int height, const char *body,
                size_t body_len) {
  int status = JN_OK;
  char gp[4096], dir[4096];
  char *text = NULL;
  size_t text_len = 0;
  double timeout;
  FILE *mem = NULL;
  cli_out *script = NULL, *img = NULL;
  if (!cli_plot_format(image))
    return jn_fail(ctx, JN_ERR_INPUT, "%s: unknown image format; use .svg, .png or .pdf", image);
  if (!nameable(image))
    return jn_fail(ctx, JN_ERR_INPUT,
                   "plot: an image path with a control character (newline, tab, ...) cannot be "
                   "given to gnuplot");
  if (cli_plot_sibling(image, "gp", gp, sizeof gp) != 0 || strlen(image) >= sizeof dir)
    return jn_fail(ctx, JN_ERR_INPUT, "%s: path too long", image);
  if ((status = plot_timeout(ctx, &timeout)) != JN_OK) return status;
  image_dir(image, dir, sizeof dir);
  if (!(mem = open_memstream(&text, &text_len))) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  write_preamble(mem, image, gp, width, height);
  fwrite(body, 1, body_len, mem);
  if (fclose(mem) != 0) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  if (!(script = cli_out_open(ctx, gp)) || !(img = cli_out_open(ctx, image))) {
    status = jn_ctx_status(ctx);
    goto cleanup;
  }
  fwrite(text, 1, text_len, cli_out_file(script));
  fflush(cli_out_file(img));
  int fd = fileno(cli_out_file(img));
  if ((status = run_gnuplot(ctx, dir, text, text_len, fd, timeout)) != JN_OK) goto cleanup;
  struct stat sb;
  if (fstat(fd, &sb) == 0 && S_ISREG(sb.st_mode) && sb.st_size == 0) {
    status = jn_fail(ctx, JN_ERR_IO, "plot: gnuplot exited without writing %s; no figure written",
                     image);
    goto cleanup;
  }
  status = cli_out_commit(ctx, script);
  script = NULL;
  if (status == JN_OK) status = cli_out_commit(ctx, img);
  img = NULL;

cleanup:
  free(text);
  cli_out_abort(script);
  cli_out_abort(img);
  return status;
}

/* ---- units ------------------------------------------------------------------------------ */

const char *cli_coord_unit(const jn_model *model, const char *name, double *scale) {
  /* the full car's pitch and roll are its only rotations; every other coordinate is a length */
  size_t len = strlen(name);
  int rate = len > 4 && strcmp(name + len - 4, "_dot") == 0;
  size_t stem = rate ? len - 4 : len;
  int angle = model && strcmp(jn_model_type(model), "full-car") == 0 &&
              ((stem == 5 && strncmp(name, "alpha", 5) == 0) ||
               (stem == 4 && strncmp(name, "beta", 4) == 0));
  if (scale) *scale = angle ? 180.0 / JN_PI : 1.0;
  if (angle) return rate ? "deg/s" : "deg";
  return rate ? "m/s" : "m";
}

int cli_branch_ticks(int n_guards) {
  /* about eight ticks at most */
  return n_guards <= 3 ? 1 : 1 << (n_guards > 23 ? 20 : n_guards - 3);
}

/* The unit of a model key (the last part of set.SECTION.KEY), by the key's name. */
static const char *key_unit(const char *key) {
  static const struct {
    const char *prefix, *unit;
  } units[] = {{"c1_", "N s/m"},
               {"c3_", "N s^3/m^3"},
               {"pitch_inertia", "kg m^2"},
               {"roll_inertia", "kg m^2"},
               {"mass", "kg"},
               {"unsprung_mass", "kg"},
               {"stiffness", "N/m"},
               {"k1", "N/m"},
               {"l1", "m"},
               {"l2", "m"},
               {"d1", "m"},
               {"d2", "m"},
               {"c", "N s/m"}};
  for (size_t i = 0; i < sizeof units / sizeof units[0]; i++) {
    size_t n = strlen(units[i].prefix);
    if (strncmp(key, units[i].prefix, n) == 0 && (units[i].prefix[n - 1] == '_' || !key[n]))
      return units[i].unit;
  }
  if (key[0] == 'k' && key[1] >= '2' && key[1] <= '9' && !key[2]) {
    static const char *const kn[] = {"N/m^2", "N/m^3", "N/m^4", "N/m^5",
                                     "N/m^6", "N/m^7", "N/m^8", "N/m^9"};
    return kn[key[1] - '2'];
  }
  return "as in the model file, SI";
}

void cli_sweep_label(const jn_model *model, const char *master, const char *col, char *buf,
                     size_t size, double *scale) {
  static const struct {
    const char *col, *label;
  } results[] = {{"events", "switches [-]"},
                 {"final_state_norm", "|state| at the end, positions in m, velocities in m/s [-]"},
                 {"steps", "integrator steps [-]"},
                 {"initial_branch", "initial branch [-]"},
                 {"n_consistent", "self-consistent start branches [-]"},
                 {"n_switches", "switches [-]"},
                 {"first_switch_t", "time of the first switch [s]"},
                 {"first_tau", "tau after the first switch [s]"},
                 {"mean_tau", "mean tau [s]"},
                 {"n_settled", "switches that settle [-]"},
                 {"delta_after_first_switch", "delta after the first switch [-]"},
                 {"max_relative_residual", "largest relative series residual [-]"},
                 {"reliable", "series reliable (1) or not (0) [-]"},
                 {"wall_time", "wall time [s]"}};
  *scale = 1.0;
  for (size_t i = 0; i < sizeof results / sizeof results[0]; i++)
    if (strcmp(col, results[i].col) == 0) {
      snprintf(buf, size, "%s", results[i].label);
      return;
    }
  if (strncmp(col, "ic.", 3) == 0) {
    snprintf(buf, size, "%s at t = 0 [%s]", col + 3, cli_coord_unit(model, col + 3, scale));
  } else if (strncmp(col, "max_abs_", 8) == 0) {
    snprintf(buf, size, "max |%s| [%s]", col + 8, cli_coord_unit(model, col + 8, scale));
  } else if (strcmp(col, "amp") == 0) {
    snprintf(buf, size, "start amplitude of %s [%s]", master ? master : "the master",
             master ? cli_coord_unit(model, master, scale) : "m");
  } else if (strncmp(col, "set.", 4) == 0) {
    const char *key = strrchr(col, '.') + 1;
    snprintf(buf, size, "%s [%s]", col + 4, key_unit(key));
  } else {
    snprintf(buf, size, "%s", col);
  }
}

void cli_plot_twin(const jn_model *model, const char *name, const char *suffix, const char *title,
                   const char *twin_title, cli_plot_twin_panel *tw) {
  double scale;
  const char *unit = cli_coord_unit(model, name, &scale);
  snprintf(tw->label, sizeof tw->label, "%s [%s]", name, unit);
  snprintf(tw->column, sizeof tw->column, "%s%s", name, suffix);
  tw->lines[0] = (cli_plot_line){name, title, 0};
  tw->lines[1] = (cli_plot_line){tw->column, twin_title, 1};
  tw->panel = (cli_plot_panel){tw->label, scale, 2, tw->lines, 0};
}

/* ---- the figures built here ------------------------------------------------------------- */

/* The 1-based column of `name` in the header line of a CSV file; 0 if absent. */
static int find_column(const char *header, const char *name) {
  int col = 1;
  size_t len = strlen(name);
  for (const char *p = header;; col++) {
    const char *end = p + strcspn(p, ",\r\n");
    if ((size_t)(end - p) == len && strncmp(p, name, len) == 0) return col;
    if (*end != ',') return 0;
    p = end + 1;
  }
}

typedef int (*body_writer)(jn_ctx *ctx, FILE *f, const char *image, const char *data,
                           const char *header, const void *arg, int *height);

/* Reads the data file's header, writes the body with `writer` and draws it. */
static int render(jn_ctx *ctx, const char *image, const char *data, body_writer writer,
                  const void *spec, int width) {
  int status = JN_OK, height = 600;
  char header[65536] = "";
  char *body = NULL;
  size_t body_len = 0;
  FILE *df = NULL, *mem = NULL;
  if (!(df = fopen(data, "r")) || !fgets(header, sizeof header, df)) {
    status = jn_fail(ctx, JN_ERR_IO, "plot: cannot read the data file %s", data);
    goto cleanup;
  }
  if (!(mem = open_memstream(&body, &body_len))) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  status = writer(ctx, mem, image, data, header, spec, &height);
  if (fclose(mem) != 0 && status == JN_OK) status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  mem = NULL;
  if (status == JN_OK) status = cli_gnuplot(ctx, image, width, height, body, body_len);

cleanup:
  if (df) fclose(df);
  if (mem) fclose(mem);
  free(body);
  return status;
}

void cli_gp_key_outside(FILE *f) {
  /* the legend above each panel, never over the data; the margins fixed so that stacked
   * panels share their x extent */
  fprintf(f, "set lmargin at screen 0.09\nset rmargin at screen 0.97\n"
             "set key outside top center horizontal Left reverse noautotitle\n");
}

/* The panels and their axes. */
typedef struct {
  const cli_plot_spec *spec;
  int loglog;
} panels_job;

static int write_panels(jn_ctx *ctx, FILE *f, const char *image, const char *data,
                        const char *header, const void *arg, int *height) {
  const panels_job *job = arg;
  const cli_plot_spec *spec = job->spec;
  int xcol = find_column(header, spec->xcolumn);
  if (!xcol) return jn_fail(ctx, JN_ERR_INPUT, "plot: %s has no column %s", data, spec->xcolumn);
  *height = 250 * spec->n_panels + 90;
  fprintf(f, "set grid\n");
  if (job->loglog) fprintf(f, "set logscale xy\nset format x '%%g'\n");
  cli_gp_key_outside(f);
  fprintf(f, "set multiplot layout %d,1", spec->n_panels);
  if (spec->title) {
    fprintf(f, " title ");
    cli_gp_text(f, spec->title);
  }
  fprintf(f, "\n");
  for (int p = 0; p < spec->n_panels; p++) {
    const cli_plot_panel *pn = &spec->panels[p];
    if (p == spec->n_panels - 1) { /* the panels share the time axis: label it once */
      fprintf(f, "set xlabel ");
      cli_gp_text(f, spec->xlabel ? spec->xlabel : spec->xcolumn);
      fprintf(f, "\n");
    }
    fprintf(f, "set ylabel ");
    cli_gp_text(f, pn->ylabel);
    /* a branch is an integer: drawn as steps, ticked at integers; its one line is named in
     * the panel's title rather than in a legend */
    if (pn->steps)
      fprintf(f, "\nset ytics %d\nset format y '%%.0f'\nset yrange [-0.5:*]\n", pn->steps);
    else
      fprintf(f, "\nset ytics autofreq\nset format y '%%g'\nset yrange [*:*]\n");
    if (pn->n_lines == 1 && pn->steps) { /* one line: named by the panel's title */
      fprintf(f, "set key off\nset title ");
      cli_gp_text(f, pn->lines[0].title);
      fprintf(f, " font ',10'\n");
    } else {
      fprintf(f, "set key on\nunset title\n");
    }
    fprintf(f, "plot ");
    for (int l = 0; l < pn->n_lines; l++) {
      const cli_plot_line *ln = &pn->lines[l];
      int col = find_column(header, ln->column);
      if (!col) return jn_fail(ctx, JN_ERR_INPUT, "plot: %s has no column %s", data, ln->column);
      fprintf(f, "%s", l ? ", \\\n     " : "");
      int status = cli_gp_data(ctx, f, image, data);
      if (status != JN_OK) return status;
      double sx = spec->xscale ? spec->xscale : 1.0;
      if (pn->scale == 1.0 && sx == 1.0)
        fprintf(f, " skip 1 using %d:%d", xcol, col);
      else
        fprintf(f, " skip 1 using ($%d*%.17g):($%d*%.17g)", xcol, sx, col, pn->scale);
      static const char *const palette[] = {"#1f4e9c", "#2ca02c", "#ff7f0e", "#9467bd",
                                            "#8c564b", "#17becf", "#7f7f7f"};
      fprintf(f, " with %s lw %s lc rgb '%s' dt %d title ", pn->steps ? "steps" : "lines",
              ln->dashed ? "1.5" : "2", ln->dashed ? "#d62728" : palette[l % 7],
              ln->dashed ? 2 : 1);
      cli_gp_text(f, ln->title);
    }
    fprintf(f, "\n");
  }
  fprintf(f, "unset multiplot\n");
  return ferror(f) ? jn_fail(ctx, JN_ERR_IO, "plot: could not write the script") : JN_OK;
}

int cli_plot(jn_ctx *ctx, const char *image, const char *data, const cli_plot_spec *spec) {
  const panels_job job = {spec, 0};
  return render(ctx, image, data, write_panels, &job, 1000);
}

int cli_plot_loglog(jn_ctx *ctx, const char *image, const char *data, const cli_plot_spec *spec) {
  const panels_job job = {spec, 1};
  return render(ctx, image, data, write_panels, &job, 1000);
}

static int write_heatmap(jn_ctx *ctx, FILE *f, const char *image, const char *data,
                         const char *header, const void *arg, int *height) {
  const cli_heatmap_spec *hm = arg;
  int x = find_column(header, hm->xcolumn), y = find_column(header, hm->ycolumn);
  int z = find_column(header, hm->zcolumn), st = find_column(header, "status");
  int rel = hm->mark_column ? find_column(header, hm->mark_column) : 0;
  if (!x || !y || !z)
    return jn_fail(ctx, JN_ERR_INPUT, "plot: %s lacks column %s, %s or %s", data, hm->xcolumn,
                   hm->ycolumn, hm->zcolumn);
  *height = 620;
  fprintf(f, "set xlabel ");
  cli_gp_text(f, hm->xlabel ? hm->xlabel : hm->xcolumn);
  fprintf(f, "\nset ylabel ");
  cli_gp_text(f, hm->ylabel ? hm->ylabel : hm->ycolumn);
  fprintf(f, "\nset cblabel ");
  cli_gp_text(f, hm->zlabel ? hm->zlabel : hm->zcolumn);
  fprintf(f, "\n");
  if (hm->title) {
    char t[1200];
    snprintf(t, sizeof t, "%s (blank: a failed case or no value)", hm->title);
    fprintf(f, "set title ");
    cli_gp_text(f, t);
    fprintf(f, "\n");
  }
  /* viridis; failed cases (status not ok) and empty values (a null tau) left blank: an
   * empty field read as a number would drop the row and break the image's grid */
  fprintf(f, "set palette defined (0 '#440154', 1 '#3b528b', 2 '#21918c', 3 '#5ec962', "
             "4 '#fde725')\nset autoscale fix\nset tics out\n");
  if (rel) /* the legend of the marks, below the map, off the data */
    fprintf(f, "set key outside center bottom horizontal noautotitle\n");
  else
    fprintf(f, "set key off\n");
  fprintf(f, "plot ");
  int status = cli_gp_data(ctx, f, image, data);
  if (status != JN_OK) return status;
  double sx = hm->xscale ? hm->xscale : 1.0, sy = hm->yscale ? hm->yscale : 1.0;
  double sz = hm->zscale ? hm->zscale : 1.0;
  if (st)
    fprintf(f,
            " skip 1 using ($%d*%.17g):($%d*%.17g):((strcol(%d) eq 'ok' && strcol(%d) ne '') ? "
            "real(strcol(%d))*%.17g : NaN) with image notitle",
            x, sx, y, sy, st, z, z, sz);
  else
    fprintf(f,
            " skip 1 using ($%d*%.17g):($%d*%.17g):(strcol(%d) ne '' ? real(strcol(%d))*%.17g : "
            "NaN) with image notitle",
            x, sx, y, sy, z, z, sz);
  if (rel) {
    /* the cells whose value is not to be trusted, marked on the map */
    fprintf(f, ", \\\n     ");
    if ((status = cli_gp_data(ctx, f, image, data)) != JN_OK) return status;
    /* a white ring on a black one: seen on every colour of the palette */
    for (int ring = 0; ring < 2 && status == JN_OK; ring++) {
      if (ring) {
        fprintf(f, ", \\\n     ");
        status = cli_gp_data(ctx, f, image, data);
      }
      fprintf(f,
              " skip 1 using ($%d*%.17g):(strcol(%d) eq '0' ? $%d*%.17g : NaN) with points pt 6 "
              "ps 1.4 lw %s lc rgb '%s' ",
              x, sx, rel, y, sy, ring ? "1.2" : "3.5", ring ? "white" : "black");
      if (!ring) { /* the legend shows the black ring; the white one only lightens it */
        fprintf(f, "title ");
        cli_gp_text(f, hm->mark_title ? hm->mark_title : "marked");
      } else {
        fprintf(f, "notitle");
      }
    }
    if (status != JN_OK) return status;
  }
  fprintf(f, "\n");
  return ferror(f) ? jn_fail(ctx, JN_ERR_IO, "plot: could not write the script") : JN_OK;
}

int cli_plot_heatmap(jn_ctx *ctx, const char *image, const char *data,
                     const cli_heatmap_spec *spec) {
  return render(ctx, image, data, write_heatmap, spec, 1000);
}
