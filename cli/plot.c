/* Figures through gnuplot, for every command that plots: a figure of stacked panels drawn
 * from a CSV data file (one header line, columns found by name), the terminal chosen by the
 * image's extension, and the gnuplot script kept beside the image (FILE.gp) so that the
 * figure can be remade or restyled with `gnuplot FILE.gp` in that folder. The script and the
 * image go through cli_out, so they appear under their names only when gnuplot succeeded;
 * gnuplot reads the script on its standard input and writes the image to its standard
 * output, which is the image's temporary file. */
#include "cli/cli.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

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

/* The 1-based column of `name` in the header line of the CSV file `data`; 0 if absent. */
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

/* gnuplot single-quoted strings: a quote is doubled. */
static void put_quoted(FILE *f, const char *s) {
  fputc('\'', f);
  for (; *s; s++) {
    if (*s == '\'') fputc('\'', f);
    fputc(*s, f);
  }
  fputc('\'', f);
}

/* The script's preamble: the terminal for the image's format at height h, and the output. */
static void write_preamble(FILE *f, const char *image, const char *gp, const char *title, int h) {
  const char *fmt = cli_plot_format(image);
  fprintf(f, "# %s\n# Written by jounce; remake the figure with `gnuplot %s` in this folder.\n",
          title ? title : "jounce figure", base_name(gp));
  fprintf(f, "set datafile separator ','\n");
  if (strcmp(fmt, "svg") == 0)
    fprintf(f,
            "set terminal svg size 900,%d dynamic enhanced font 'Sans,12' background "
            "rgb 'white'\n",
            h);
  else if (strcmp(fmt, "png") == 0)
    fprintf(f,
            "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) set terminal pngcairo size 1000,%d "
            "enhanced font 'Sans,11' background rgb 'white'; else set terminal png size 1000,%d\n",
            h + h / 10, h + h / 10);
  else
    fprintf(f, "set terminal pdfcairo size 7in,%.2fin enhanced font 'Sans,9'\n", h / 130.0);
  fprintf(f, "# jounce runs this with to_stdout set and keeps the image only when it succeeds\n");
  fprintf(f, "if (!exists('to_stdout')) set output ");
  put_quoted(f, base_name(image));
  fprintf(f, "\n");
}

static int write_script(jn_ctx *ctx, FILE *f, const char *image, const char *gp, const char *data,
                        const char *header, const void *arg) {
  const cli_plot_spec *spec = arg;
  int xcol = find_column(header, spec->xcolumn);
  if (!xcol) return jn_fail(ctx, JN_ERR_INPUT, "plot: %s has no column %s", data, spec->xcolumn);
  write_preamble(f, image, gp, spec->title, 260 * spec->n_panels + 80);
  fprintf(f, "set grid\nset key top right\nset multiplot layout %d,1", spec->n_panels);
  if (spec->title) {
    fprintf(f, " title ");
    put_quoted(f, spec->title);
  }
  fprintf(f, "\n");
  for (int p = 0; p < spec->n_panels; p++) {
    const cli_plot_panel *pn = &spec->panels[p];
    if (p == spec->n_panels - 1) { /* the panels share the time axis: label it once */
      fprintf(f, "set xlabel ");
      put_quoted(f, spec->xlabel ? spec->xlabel : spec->xcolumn);
      fprintf(f, "\n");
    }
    fprintf(f, "set ylabel ");
    put_quoted(f, pn->ylabel);
    fprintf(f, "\nplot ");
    for (int l = 0; l < pn->n_lines; l++) {
      const cli_plot_line *ln = &pn->lines[l];
      int col = find_column(header, ln->column);
      if (!col) return jn_fail(ctx, JN_ERR_INPUT, "plot: %s has no column %s", data, ln->column);
      fprintf(f, "%s", l ? ", \\\n     " : "");
      put_quoted(f, data);
      if (pn->scale == 1.0)
        fprintf(f, " skip 1 using %d:%d", xcol, col);
      else
        fprintf(f, " skip 1 using %d:($%d*%.17g)", xcol, col, pn->scale);
      static const char *const palette[] = {"#1f4e9c", "#2ca02c", "#ff7f0e", "#9467bd",
                                            "#8c564b", "#17becf", "#7f7f7f"};
      fprintf(f, " with lines lw %s lc rgb '%s' dt %d title ", ln->dashed ? "1.5" : "2",
              ln->dashed ? "#d62728" : palette[l % 7], ln->dashed ? 2 : 1);
      put_quoted(f, ln->title);
    }
    fprintf(f, "\n");
  }
  fprintf(f, "unset multiplot\n");
  return ferror(f) ? jn_fail(ctx, JN_ERR_IO, "plot: could not write the script") : JN_OK;
}

/* Runs gnuplot in `dir` on `script`, its output going to `out_fd`. On failure the context
 * holds gnuplot's last message. */
static int run_gnuplot(jn_ctx *ctx, const char *dir, const char *script, size_t len, int out_fd) {
  int in[2] = {-1, -1}, err[2] = {-1, -1}, status = JN_OK;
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
    if (chdir(dir) != 0 || dup2(in[0], 0) < 0 || dup2(out_fd, 1) < 0 || dup2(err[1], 2) < 0)
      _exit(126);
    close(in[1]);
    close(err[0]);
    execlp("gnuplot", "gnuplot", "-e", "to_stdout=1", "-", (char *)NULL);
    _exit(127);
  }
  close(in[0]);
  close(err[1]);
  in[0] = err[1] = -1;
  /* the script is small (a few kB), far below a pipe's buffer, so this cannot block on
   * gnuplot's stderr */
  const char *p = script;
  while (len > 0) {
    ssize_t w = write(in[1], p, len);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) break; /* gnuplot went away; its exit status says why */
    p += w;
    len -= (size_t)w;
  }
  close(in[1]);
  in[1] = -1;
  char msg[2048] = "";
  size_t used = 0;
  for (;;) {
    char chunk[512];
    ssize_t r = read(err[0], chunk, sizeof chunk);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    for (ssize_t i = 0; i < r; i++) { /* keep the tail: the last message is the cause */
      if (used + 1 >= sizeof msg) {
        memmove(msg, msg + sizeof msg / 2, sizeof msg / 2);
        used -= sizeof msg / 2;
      }
      msg[used++] = chunk[i];
    }
  }
  msg[used] = '\0';
  int ws = 0;
  while (waitpid(pid, &ws, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(ws) && WEXITSTATUS(ws) == 0) goto cleanup;
  /* the last non-empty line, squeezed to one line */
  while (used > 0 && (msg[used - 1] == '\n' || msg[used - 1] == ' '))
    msg[--used] = '\0';
  char *last = strrchr(msg, '\n');
  last = last ? last + 1 : msg;
  while (*last == ' ' || *last == '\t')
    last++;
  if (WIFEXITED(ws) && WEXITSTATUS(ws) == 127)
    status = jn_fail(ctx, JN_ERR_IO,
                     "plot: gnuplot could not be run (is it installed? "
                     "apt-get install gnuplot-nox)");
  else
    status = jn_fail(ctx, JN_ERR_IO, "plot: gnuplot failed: %s", *last ? last : "no message");

cleanup:
  for (int i = 0; i < 2; i++) {
    if (in[i] >= 0) close(in[i]);
    if (err[i] >= 0) close(err[i]);
  }
  return status;
}

typedef int (*script_writer)(jn_ctx *ctx, FILE *f, const char *image, const char *gp,
                             const char *data, const char *header, const void *arg);

/* Writes the script with `writer`, runs gnuplot, and commits script and image together. */
static int render(jn_ctx *ctx, const char *image, const char *data, script_writer writer,
                  const void *spec) {
  int status = JN_OK;
  char gp[4096], dir[4096], header[4096] = "";
  char *text = NULL;
  size_t text_len = 0;
  FILE *mem = NULL, *df = NULL;
  cli_out *script = NULL, *img = NULL;
  if (!cli_plot_format(image))
    return jn_fail(ctx, JN_ERR_INPUT, "%s: unknown image format; use .svg, .png or .pdf", image);
  if (cli_plot_sibling(image, "gp", gp, sizeof gp) != 0 || strlen(image) >= sizeof dir)
    return jn_fail(ctx, JN_ERR_INPUT, "%s: path too long", image);
  const char *slash = strrchr(image, '/');
  if (slash)
    snprintf(dir, sizeof dir, "%.*s", (int)(slash - image + 1), image);
  else
    snprintf(dir, sizeof dir, ".");
  if (!(df = fopen(data, "r")) || !fgets(header, sizeof header, df)) {
    status = jn_fail(ctx, JN_ERR_IO, "plot: cannot read the data file %s", data);
    goto cleanup;
  }
  /* gnuplot runs in the image's folder: the data is named relative to it when it lies there */
  const char *dslash = strrchr(data, '/');
  size_t dlen = dslash ? (size_t)(dslash - data + 1) : 0;
  int same =
      slash ? dlen == (size_t)(slash - image + 1) && strncmp(data, image, dlen) == 0 : dlen == 0;
  char abs[8192];
  const char *data_ref = base_name(data);
  if (!same && data[0] == '/') data_ref = data;
  if (!same && data[0] != '/') {
    char cwd[4096];
    if (!getcwd(cwd, sizeof cwd) ||
        snprintf(abs, sizeof abs, "%s/%s", cwd, data) >= (int)sizeof abs) {
      status = jn_fail(ctx, JN_ERR_IO, "plot: cannot name %s from the image's folder", data);
      goto cleanup;
    }
    data_ref = abs;
  }
  if (!(mem = open_memstream(&text, &text_len))) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  status = writer(ctx, mem, image, gp, data_ref, header, spec);
  if (fclose(mem) != 0 && status == JN_OK) status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  mem = NULL;
  if (status != JN_OK) goto cleanup;
  if (!(script = cli_out_open(ctx, gp)) || !(img = cli_out_open(ctx, image))) {
    status = jn_ctx_status(ctx);
    goto cleanup;
  }
  fwrite(text, 1, text_len, cli_out_file(script));
  fflush(cli_out_file(img));
  if ((status = run_gnuplot(ctx, dir, text, text_len, fileno(cli_out_file(img)))) != JN_OK)
    goto cleanup;
  status = cli_out_commit(ctx, script);
  script = NULL;
  if (status == JN_OK) status = cli_out_commit(ctx, img);
  img = NULL;

cleanup:
  if (df) fclose(df);
  if (mem) fclose(mem);
  free(text);
  cli_out_abort(script);
  cli_out_abort(img);
  return status;
}

int cli_plot(jn_ctx *ctx, const char *image, const char *data, const cli_plot_spec *spec) {
  return render(ctx, image, data, write_script, spec);
}

static int write_heatmap(jn_ctx *ctx, FILE *f, const char *image, const char *gp, const char *data,
                         const char *header, const void *arg) {
  const cli_heatmap_spec *hm = arg;
  int x = find_column(header, hm->xcolumn), y = find_column(header, hm->ycolumn);
  int z = find_column(header, hm->zcolumn), st = find_column(header, "status");
  if (!x || !y || !z)
    return jn_fail(ctx, JN_ERR_INPUT, "plot: %s lacks column %s, %s or %s", data, hm->xcolumn,
                   hm->ycolumn, hm->zcolumn);
  write_preamble(f, image, gp, hm->title, 620);
  fprintf(f, "set xlabel ");
  put_quoted(f, hm->xcolumn);
  fprintf(f, " noenhanced\nset ylabel ");
  put_quoted(f, hm->ycolumn);
  fprintf(f, " noenhanced\nset cblabel ");
  put_quoted(f, hm->zcolumn);
  fprintf(f, " noenhanced\n");
  if (hm->title) {
    fprintf(f, "set title ");
    put_quoted(f, hm->title);
    fprintf(f, " noenhanced\n");
  }
  /* viridis; failed cases (status not ok) and empty values (a null tau) left blank: an
   * empty field read as a number would drop the row and break the image's grid */
  fprintf(f, "set palette defined (0 '#440154', 1 '#3b528b', 2 '#21918c', 3 '#5ec962', "
             "4 '#fde725')\nset autoscale fix\nset tics out\n");
  fprintf(f, "plot ");
  put_quoted(f, data);
  if (st)
    fprintf(f,
            " skip 1 using %d:%d:((strcol(%d) eq 'ok' && strcol(%d) ne '') ? real(strcol(%d)) : "
            "NaN) with image notitle\n",
            x, y, st, z, z);
  else
    fprintf(f,
            " skip 1 using %d:%d:(strcol(%d) ne '' ? real(strcol(%d)) : NaN) with image notitle\n",
            x, y, z, z);
  return ferror(f) ? jn_fail(ctx, JN_ERR_IO, "plot: could not write the script") : JN_OK;
}

int cli_plot_heatmap(jn_ctx *ctx, const char *image, const char *data,
                     const cli_heatmap_spec *spec) {
  return render(ctx, image, data, write_heatmap, spec);
}
