/* Where the program's results go, and how they arrive there whole. An output path is one of:
 * `-` or the file that is already the standard output (written in place on stdout); a
 * character device or a FIFO (written in place: it cannot be replaced); a regular file, a
 * link to one, or a new name (written to a temporary beside the link's target and renamed
 * over the target, so the link stays a link). Every renamed output of a run is part of one
 * commit: the file it replaced is kept as a hard link until the command has finished, and if
 * the command fails (or is killed by a signal) every output is put back as it was, so a run
 * never leaves part of its results. The table of temporaries and backups is the program's
 * only global state: the signal handler needs it. The standard streams are guarded too: a
 * closed stdout is never reused for a file, and a failed write on it fails the command. */
#define _DEFAULT_SOURCE /* realpath, SIGPWR */
#include "cli/cli.h"

#include <cjson/cJSON.h>

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define MAX_SLOTS 32
#define PATH_LEN 4096
#define TMP_SUFFIX ".tmp.XXXXXX"

const char *cli_path_extension(const char *path) {
  const char *slash = strrchr(path, '/'), *dot = strrchr(path, '.');
  return dot && (!slash || dot > slash) && dot[1] ? dot + 1 : NULL;
}

int cli_plot_sibling(const char *image, const char *ext, char *buf, size_t size) {
  const char *e = cli_path_extension(image);
  size_t stem = e ? (size_t)(e - 1 - image) : strlen(image);
  int len = snprintf(buf, size, "%.*s.%s", (int)stem, image, ext);
  return len < 0 || (size_t)len >= size ? -1 : 0;
}

/* ---- the commit table --------------------------------------------------------------------- */

enum { SLOT_FREE, SLOT_WRITING, SLOT_PUBLISHED };

typedef struct {
  volatile sig_atomic_t state, has_backup;
  char tmp[PATH_LEN], target[PATH_LEN], backup[PATH_LEN];
} slot;

static slot slots[MAX_SLOTS];

/* dst = src + TMP_SUFFIX; the length was checked when the slot was taken */
static void tmp_name(char *dst, const char *src) {
  size_t n = strlen(src);
  memcpy(dst, src, n);
  memcpy(dst + n, TMP_SUFFIX, sizeof TMP_SUFFIX);
}
static pid_t owner; /* a forked child (gnuplot before its exec) must not touch the table */

/* Puts one output back as it was before the run: async-signal-safe (unlink and rename only),
 * and safe at any point of publish(), whose steps it undoes in any state they reached. */
static void undo(slot *s) {
  if (s->state == SLOT_WRITING) {
    unlink(s->tmp);
  } else if (s->state == SLOT_PUBLISHED) {
    unlink(s->tmp); /* still there if the rename had not happened */
    if (s->has_backup) {
      rename(s->backup, s->target); /* a no-op if both still name the old file ... */
      unlink(s->backup);            /* ... whose extra name goes */
    } else {
      unlink(s->target);
    }
  }
  s->has_backup = 0;
  s->state = SLOT_FREE;
}

static void on_signal(int sig) {
  if (getpid() == owner)
    for (int i = 0; i < MAX_SLOTS; i++)
      undo(&slots[i]);
  signal(sig, SIG_DFL);
  raise(sig);
}

/* Every signal whose default action ends the process, so that none can leave a temporary or
 * half a commit behind. SIGXFSZ (a file over `ulimit -f`) is ignored instead: the write then
 * fails with EFBIG and the run reports it like a full disk. Crashes (SIGSEGV, SIGABRT, ...)
 * are left to their default action and to the sanitizers. */
void cli_install_signal_handlers(void) {
  static const int fatal[] = {SIGHUP,  SIGINT,    SIGQUIT, SIGTERM, SIGPIPE, SIGALRM, SIGUSR1,
                              SIGUSR2, SIGVTALRM, SIGPROF, SIGXCPU, SIGPOLL, SIGPWR};
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  owner = getpid();
  sa.sa_handler = on_signal;
  sigfillset(&sa.sa_mask);
  for (size_t i = 0; i < sizeof fatal / sizeof fatal[0]; i++)
    sigaction(fatal[i], &sa, NULL);
  signal(SIGXFSZ, SIG_IGN);
}

void cli_guard_std_streams(void) {
  /* a closed descriptor 0, 1 or 2 would be handed to the first file opened, and stdout text
   * would land in it: occupy it with /dev/null opened read-only, so that writes to it fail
   * (EBADF) and are reported like any failed write */
  for (int fd = 0; fd <= 2; fd++) {
    if (fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    int nfd = open("/dev/null", O_RDONLY);
    if (nfd >= 0 && nfd != fd) {
      dup2(nfd, fd);
      close(nfd);
    }
  }
}

/* The file replaced is kept under a temporary name (a hard link, so the file stays in place
 * meanwhile; a rename where links are not possible) until the whole command is done. */
static int publish(slot *s) {
  struct stat sb;
  s->has_backup = 0;
  if (lstat(s->target, &sb) == 0 && S_ISREG(sb.st_mode)) {
    tmp_name(s->backup, s->target);
    int fd = mkstemp(s->backup);
    if (fd < 0) return -1;
    close(fd);
    s->has_backup = 1;
    s->state = SLOT_PUBLISHED;
    if (unlink(s->backup) != 0 || link(s->target, s->backup) != 0) {
      if (rename(s->target, s->backup) != 0) {
        int e = errno;
        unlink(s->backup);
        s->has_backup = 0;
        s->state = SLOT_WRITING;
        errno = e;
        return -1;
      }
    }
  } else {
    s->state = SLOT_PUBLISHED;
  }
  if (rename(s->tmp, s->target) != 0) {
    int e = errno;
    undo(s);
    errno = e;
    return -1;
  }
  return 0;
}

int cli_finish(int rc) {
  int bad = fflush(stdout) != 0, e = errno;
  if (!bad && ferror(stdout)) bad = 1, e = 0;
  if (bad && rc == EXIT_OK) {
    cli_error("stdout: write failed%s%s", e ? ": " : "", e ? strerror(e) : "");
    rc = EXIT_OTHER;
  }
  for (int i = 0; i < MAX_SLOTS; i++) {
    slot *s = &slots[i];
    if (rc == EXIT_OK && s->state == SLOT_PUBLISHED) {
      if (s->has_backup) unlink(s->backup);
      s->has_backup = 0;
      s->state = SLOT_FREE;
    } else {
      undo(s);
    }
  }
  return rc;
}

/* ---- what a path names -------------------------------------------------------------------- */

/* Follows the links of the last component of `path` (up to 40): the file a write replaces. */
static int resolve_links(const char *path, char *out, size_t cap) {
  char cur[PATH_LEN], link[PATH_LEN];
  if (snprintf(cur, sizeof cur, "%s", path) >= (int)sizeof cur) return errno = ENAMETOOLONG, -1;
  for (int hop = 0; hop < 40; hop++) {
    struct stat sb;
    if (lstat(cur, &sb) != 0 || !S_ISLNK(sb.st_mode)) {
      if (snprintf(out, cap, "%s", cur) >= (int)cap) return errno = ENAMETOOLONG, -1;
      return 0;
    }
    ssize_t n = readlink(cur, link, sizeof link - 1);
    if (n < 0) return -1;
    link[n] = '\0';
    const char *slash = strrchr(cur, '/');
    int dir = link[0] == '/' || !slash ? 0 : (int)(slash - cur + 1);
    char next[PATH_LEN];
    if (snprintf(next, sizeof next, "%.*s%s", dir, cur, link) >= (int)sizeof next)
      return errno = ENAMETOOLONG, -1;
    memcpy(cur, next, sizeof cur);
  }
  return errno = ELOOP, -1;
}

typedef enum {
  K_STDOUT,   /* "-", or the regular file or socket that is stdout: written on stdout */
  K_INPLACE,  /* a character device or a FIFO */
  K_RENAMED,  /* a regular file, a link to one, a new name: temporary + rename */
  K_DIRECTORY /* and other things that cannot take an output */
} out_kind;

static int same_as_stdout(const struct stat *sb) {
  struct stat so;
  return fstat(STDOUT_FILENO, &so) == 0 && so.st_dev == sb->st_dev && so.st_ino == sb->st_ino;
}

/* What writing to `path` means; `why` says why not for K_DIRECTORY. */
static out_kind classify(const char *path, const char **why) {
  struct stat sb;
  if (strcmp(path, "-") == 0) return K_STDOUT;
  if (stat(path, &sb) != 0) return K_RENAMED;
  if (S_ISREG(sb.st_mode)) return same_as_stdout(&sb) ? K_STDOUT : K_RENAMED;
  if (S_ISCHR(sb.st_mode) || S_ISFIFO(sb.st_mode)) return K_INPLACE;
  if (S_ISSOCK(sb.st_mode) && same_as_stdout(&sb)) return K_STDOUT;
  *why = S_ISDIR(sb.st_mode)    ? "is a directory"
         : S_ISSOCK(sb.st_mode) ? "is a socket, which can only be written as stdout ('-')"
                                : "is a block device";
  return K_DIRECTORY;
}

int cli_output_is_file(const char *path) {
  const char *why;
  return classify(path, &why) == K_RENAMED;
}

/* ---- output files ------------------------------------------------------------------------- */

struct cli_out {
  FILE *f;
  int slot;      /* -1 when written in place */
  int is_stdout; /* f is stdout: flushed, never closed */
  char *name;    /* as given, for messages */
};

cli_out *cli_out_open(jn_ctx *ctx, const char *path) {
  const char *why = "";
  out_kind kind = classify(path, &why);
  cli_out *o = calloc(1, sizeof *o);
  if (!o || !(o->name = strdup(strcmp(path, "-") == 0 ? "stdout" : path))) {
    free(o);
    jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    return NULL;
  }
  o->slot = -1;
  if (kind == K_DIRECTORY) {
    jn_fail(ctx, JN_ERR_INPUT, "%s: %s; an output must be a file", path, why);
    goto fail;
  }
  if (kind == K_STDOUT) {
    o->f = stdout;
    o->is_stdout = 1;
    return o;
  }
  if (kind == K_INPLACE) {
    int fd = open(path, O_WRONLY | O_NOCTTY);
    if (fd < 0 || !(o->f = fdopen(fd, "w"))) {
      jn_fail(ctx, JN_ERR_IO, "%s: cannot write: %s", path, strerror(errno));
      if (fd >= 0) close(fd);
      goto fail;
    }
    return o;
  }
  int k = -1;
  for (int i = 0; i < MAX_SLOTS && k < 0; i++)
    if (slots[i].state == SLOT_FREE) k = i;
  slot *s = k >= 0 ? &slots[k] : NULL;
  if (!s) {
    jn_fail(ctx, JN_ERR_INTERNAL, "%s: more than %d outputs at once", path, MAX_SLOTS);
    goto fail;
  }
  if (resolve_links(path, s->target, PATH_LEN) != 0 ||
      strlen(s->target) + sizeof TMP_SUFFIX >= PATH_LEN) {
    jn_fail(ctx, JN_ERR_INPUT, "%s: cannot follow the link: %s", path,
            strerror(errno ? errno : ENAMETOOLONG));
    goto fail;
  }
  tmp_name(s->tmp, s->target);
  int fd = mkstemp(s->tmp);
  if (fd < 0) {
    jn_fail(ctx, JN_ERR_IO, "%s: cannot create a file here: %s", path, strerror(errno));
    goto fail;
  }
  s->state = SLOT_WRITING;
  o->slot = k;
  /* mkstemp makes 0600: a replaced file keeps its permissions, a new one gets the umask's */
  struct stat sb;
  mode_t mask = umask(0);
  umask(mask);
  fchmod(fd, stat(s->target, &sb) == 0 ? (sb.st_mode & 07777) : (0666 & ~mask));
  if (!(o->f = fdopen(fd, "w"))) {
    jn_fail(ctx, JN_ERR_IO, "%s: %s", path, strerror(errno));
    close(fd);
    goto fail;
  }
  return o;

fail:
  cli_out_abort(o);
  return NULL;
}

FILE *cli_out_file(cli_out *o) { return o->f; }

void cli_out_abort(cli_out *o) {
  if (!o) return;
  if (o->f && !o->is_stdout) fclose(o->f);
  if (o->slot >= 0) undo(&slots[o->slot]);
  free(o->name);
  free(o);
}

int cli_out_commit(jn_ctx *ctx, cli_out *o) {
  int status = JN_OK;
  if (fflush(o->f) != 0 || ferror(o->f) || (o->slot >= 0 && fsync(fileno(o->f)) != 0))
    status = jn_fail(ctx, JN_ERR_IO, "%s: write failed: %s", o->name, strerror(errno));
  if (!o->is_stdout && fclose(o->f) != 0 && status == JN_OK)
    status = jn_fail(ctx, JN_ERR_IO, "%s: write failed: %s", o->name, strerror(errno));
  o->f = NULL;
  if (status == JN_OK && o->slot >= 0) {
    if (publish(&slots[o->slot]) != 0)
      status = jn_fail(ctx, JN_ERR_IO, "%s: cannot rename the finished file: %s", o->name,
                       strerror(errno));
    o->slot = -1; /* published: finished or undone by cli_finish */
  }
  cli_out_abort(o);
  return status;
}

int cli_write_json(jn_ctx *ctx, const char *path, cJSON *root) {
  char *txt = cJSON_Print(root);
  cJSON_Delete(root);
  if (!txt) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory writing the JSON");
  cli_out *o = cli_out_open(ctx, path);
  int status = jn_ctx_status(ctx);
  if (o) {
    fprintf(cli_out_file(o), "%s\n", txt);
    status = cli_out_commit(ctx, o);
  }
  free(txt);
  return status;
}

/* ---- the files of one command ------------------------------------------------------------- */

/* What makes two paths the same file: the device and inode where the file exists, the
 * resolved path where it does not yet; stdout by its descriptor; a character device never
 * collides (several outputs may go to /dev/null). */
typedef struct {
  enum { ID_INODE, ID_PATH, ID_SINK, ID_NONE } kind;
  int is_stdout;
  dev_t dev;
  ino_t ino;
  char path[PATH_LEN];
} file_id;

static void identify(const char *path, file_id *id) {
  struct stat sb;
  memset(id, 0, sizeof *id);
  if (strcmp(path, "-") == 0) {
    id->is_stdout = 1;
    if (fstat(STDOUT_FILENO, &sb) != 0) {
      id->kind = ID_NONE;
      return;
    }
  } else if (stat(path, &sb) != 0) {
    char target[PATH_LEN], dir[PATH_LEN];
    id->kind = ID_PATH;
    if (resolve_links(path, target, sizeof target) != 0) {
      snprintf(id->path, sizeof id->path, "%s", path);
      return;
    }
    const char *slash = strrchr(target, '/');
    snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - target) + (slash == target) : 1,
             slash ? target : ".");
    char *real = realpath(dir, NULL);
    if (!real || snprintf(id->path, sizeof id->path, "%s/%s", real, slash ? slash + 1 : target) >=
                     (int)sizeof id->path)
      snprintf(id->path, sizeof id->path, "%s", target);
    free(real);
    return;
  }
  id->kind = S_ISCHR(sb.st_mode) && !id->is_stdout ? ID_SINK : ID_INODE;
  id->dev = sb.st_dev;
  id->ino = sb.st_ino;
}

static int same_id(const file_id *a, const file_id *b) {
  if (a->is_stdout && b->is_stdout) return 1;
  if (a->kind == ID_INODE && b->kind == ID_INODE) return a->dev == b->dev && a->ino == b->ino;
  if (a->kind == ID_PATH && b->kind == ID_PATH) return strcmp(a->path, b->path) == 0;
  return 0;
}

int cli_same_file(const char *a, const char *b) {
  file_id ia, ib;
  identify(a, &ia);
  identify(b, &ib);
  return same_id(&ia, &ib);
}

static void add(cli_files *fs, const char *label, const char *path, int role) {
  if (!path || fs->n >= CLI_MAX_FILES) return;
  snprintf(fs->f[fs->n].label, sizeof fs->f[fs->n].label, "%s", label);
  snprintf(fs->f[fs->n].path, sizeof fs->f[fs->n].path, "%s", path);
  fs->f[fs->n++].role = role;
}

void cli_files_output(cli_files *fs, const char *opt, const char *path) {
  add(fs, opt, path, CLI_FILE_OUTPUT);
}

void cli_files_result(cli_files *fs, const char *opt) { add(fs, opt, "-", CLI_FILE_RESULT); }

void cli_files_model(cli_files *fs, const char *model) {
  if (!model) return;
  for (int i = 0; i < jn_model_n_presets(); i++)
    if (strcmp(model, jn_model_preset_name(i)) == 0) return; /* a preset is read from memory */
  add(fs, "--model", model, CLI_FILE_INPUT);
}

void cli_files_plot(cli_files *fs, const char *opt, const char *image, const char *data) {
  char gp[PATH_LEN], label[96];
  if (!image) return;
  add(fs, opt, image, CLI_FILE_OUTPUT);
  if (cli_plot_sibling(image, "gp", gp, sizeof gp) == 0) {
    snprintf(label, sizeof label, "%s's script", opt);
    add(fs, label, gp, CLI_FILE_OUTPUT);
  }
  if (data) {
    snprintf(label, sizeof label, "%s's data", opt);
    add(fs, label, data, CLI_FILE_OUTPUT);
  }
}

int cli_files_out_and_plot(cli_files *fs, const char *cmd, const char *out, const char *plot) {
  char data[PATH_LEN];
  cli_files_output(fs, "--out", out);
  if (!plot) return EXIT_OK;
  if (cli_plot_sibling(plot, "csv", data, sizeof data) != 0)
    return cli_usage_error(cmd, "--plot %s: path too long", plot);
  cli_files_plot(fs, "--plot", plot, !out || !cli_same_file(out, data) ? data : NULL);
  return EXIT_OK;
}

int cli_files_check(const char *cmd, const cli_files *fs) {
  file_id *ids = calloc((size_t)fs->n + 1, sizeof *ids);
  int rc = EXIT_OK;
  if (!ids) return cli_fail_status(JN_ERR_NOMEM, "out of memory");
  for (int i = 0; i < fs->n && rc == EXIT_OK; i++) {
    const char *why = "";
    if (fs->f[i].role == CLI_FILE_OUTPUT && classify(fs->f[i].path, &why) == K_DIRECTORY)
      rc = cli_usage_error(cmd, "%s %s: %s; an output must be a file", fs->f[i].label,
                           fs->f[i].path, why);
    identify(fs->f[i].path, &ids[i]);
    for (int k = 0; k < i && rc == EXIT_OK; k++) {
      if (fs->f[i].role == CLI_FILE_INPUT && fs->f[k].role == CLI_FILE_INPUT) continue;
      if (!same_id(&ids[i], &ids[k])) continue;
      const char *what = fs->f[i].role == CLI_FILE_INPUT || fs->f[k].role == CLI_FILE_INPUT
                             ? "an output would replace an input"
                             : "give each output a file of its own";
      rc = cli_usage_error(cmd, "%s %s and %s %s are the same file; %s", fs->f[k].label,
                           fs->f[k].role == CLI_FILE_RESULT ? "(stdout)" : fs->f[k].path,
                           fs->f[i].label,
                           fs->f[i].role == CLI_FILE_RESULT ? "(stdout)" : fs->f[i].path, what);
    }
  }
  free(ids);
  return rc;
}

FILE *cli_files_report(const cli_files *fs) {
  for (int i = 0; i < fs->n; i++) {
    const char *why;
    if (fs->f[i].role == CLI_FILE_OUTPUT && classify(fs->f[i].path, &why) == K_STDOUT)
      return stderr;
  }
  return stdout;
}
