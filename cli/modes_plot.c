/* The figure runner of the mode-analysis commands: the script is kept beside the image
 * (FILE.gp, remake the figure with `gnuplot FILE.gp`), gnuplot writes the image to its
 * standard output, which is the image's temporary file, so a failed run leaves no image. */
#include <errno.h>
#include <limits.h>
#include <spawn.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli/modes_cli.h"

extern char **environ;

static const char *ext_of(const char *path) {
  const char *slash = strrchr(path, '/'), *dot = strrchr(path, '.');
  return dot && (!slash || dot > slash) ? dot + 1 : "";
}

int mcli_coord(jn_ctx *ctx, const jn_mech *m, const char *opt, const char *name, int *out) {
  char list[512] = "";
  for (int i = 0; i < jn_mech_ndof(m); i++) {
    if (strcmp(jn_mech_coord_name(m, i), name) == 0) {
      *out = i;
      return JN_OK;
    }
    if (strlen(list) < sizeof list - 80) {
      strcat(list, i ? ", " : "");
      strcat(list, jn_mech_coord_name(m, i));
    }
  }
  return jn_fail(ctx, JN_ERR_INPUT, "%s %s: no such coordinate; the coordinates are %s", opt, name,
                 list);
}

int mcli_gnuplot(jn_ctx *ctx, const char *image, const char *script, int width, int height) {
  const char *ext = ext_of(image), *term;
  char gp[4096], sizebuf[64];
  if (strcmp(ext, "svg") == 0)
    term = "svg dynamic enhanced font 'Sans,11' background rgb 'white' size";
  else if (strcmp(ext, "png") == 0)
    term = "pngcairo enhanced font 'Sans,10' background rgb 'white' size";
  else if (strcmp(ext, "pdf") == 0)
    term = "pdfcairo enhanced font 'Sans,8' size";
  else
    return jn_fail(ctx, JN_ERR_INPUT, "%s: unknown image format; use .svg, .png or .pdf", image);
  if (strcmp(ext, "pdf") == 0)
    snprintf(sizebuf, sizeof sizebuf, "%.2fin,%.2fin", width / 96.0, height / 96.0);
  else
    snprintf(sizebuf, sizeof sizebuf, "%d,%d", width, height);
  size_t stem = strlen(image) - strlen(ext) - (*ext ? 1 : 0);
  if (stem + 4 >= sizeof gp) return jn_fail(ctx, JN_ERR_INPUT, "%s: path too long", image);
  snprintf(gp, sizeof gp, "%.*s.gp", (int)stem, image);
  const char *base = strrchr(image, '/') ? strrchr(image, '/') + 1 : image;
  cli_out *so = cli_out_open(ctx, gp), *io = NULL;
  if (!so) return jn_ctx_status(ctx);
  FILE *f = cli_out_file(so);
  fprintf(f, "# Written by jounce; remake the figure with `gnuplot %s` in this folder.\n",
          strrchr(gp, '/') ? strrchr(gp, '/') + 1 : gp);
  fprintf(f, "set terminal %s %s\nif (!exists('to_stdout')) set output '%s'\n%s", term, sizebuf,
          base, script);
  int status = cli_out_commit(ctx, so);
  if (status != JN_OK) return status;
  if (!(io = cli_out_open(ctx, image))) return jn_ctx_status(ctx);
  fflush(cli_out_file(io));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fileno(cli_out_file(io)), 1);
  /* gnuplot runs in the image's folder, where the script names its data files */
  char gpabs[2 * PATH_MAX], dir[2 * PATH_MAX], pre[2 * PATH_MAX + 64];
  char cwd[PATH_MAX] = "";
  if (gp[0] != '/' && !getcwd(cwd, sizeof cwd)) {
    cli_out_abort(io);
    return jn_fail(ctx, JN_ERR_IO, "plot: cannot name the current folder: %s", strerror(errno));
  }
  if (snprintf(gpabs, sizeof gpabs, "%s%s%s", cwd, *cwd ? "/" : "", gp) >= (int)sizeof gpabs) {
    cli_out_abort(io);
    return jn_fail(ctx, JN_ERR_IO, "plot: %s: path too long", gp);
  }
  snprintf(dir, sizeof dir, "%s", gpabs);
  *strrchr(dir, '/') = '\0';
  snprintf(pre, sizeof pre, "to_stdout=1; cd '%s'", *dir ? dir : "/");
  char *argv[] = {"gnuplot", "-e", pre, gpabs, NULL};
  pid_t pid;
  int rc = posix_spawnp(&pid, "gnuplot", &fa, NULL, argv, environ), ws = 0;
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    cli_out_abort(io);
    return jn_fail(ctx, JN_ERR_IO, "plot: gnuplot could not be run (%s); install gnuplot",
                   strerror(rc));
  }
  while (waitpid(pid, &ws, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(ws) || WEXITSTATUS(ws) != 0) {
    cli_out_abort(io);
    return jn_fail(ctx, JN_ERR_IO, "plot: gnuplot failed on %s (its message is above)", gp);
  }
  return cli_out_commit(ctx, io);
}
