/* Whole-file reads of inputs: open without blocking (a FIFO without a writer would hang a
 * plain open), fstat the open descriptor (not the path, which could change in between),
 * refuse anything that is not a regular file with what it is, then read one byte more than
 * the size so that a file that grew is noticed rather than cut. */
#include "core/readfile.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *file_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO (pipe)";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

int jn_read_file(jn_ctx *ctx, const char *path, long max_bytes, const char *what, char **text,
                 size_t *size) {
  int status = JN_OK;
  struct stat st;
  FILE *f = NULL;
  *text = NULL;
  *size = 0;
  int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return jn_fail(ctx, JN_ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
  if (fstat(fd, &st) != 0) {
    status = jn_fail(ctx, JN_ERR_INPUT, "%s: cannot read: %s", path, strerror(errno));
  } else if (!S_ISREG(st.st_mode)) {
    status = jn_fail(ctx, JN_ERR_INPUT, "%s: is %s; %s is read from a regular file", path,
                     file_kind(st.st_mode), what);
  } else if (st.st_size > max_bytes) {
    status = jn_fail(ctx, JN_ERR_INPUT, "%s: %lld bytes; %s may have at most %ld", path,
                     (long long)st.st_size, what, max_bytes);
  } else if (st.st_size == 0) {
    status = jn_fail(ctx, JN_ERR_INPUT, "%s: is empty", path);
  } else if (!(f = fdopen(fd, "rb"))) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "%s: cannot read: %s", path, strerror(errno));
  }
  if (status != JN_OK) {
    if (!f)
      close(fd);
    else
      fclose(f);
    return status;
  }
  size_t n = (size_t)st.st_size;
  char *buf = jn_alloc(ctx, n + 2);
  if (!buf) {
    fclose(f);
    return JN_ERR_NOMEM;
  }
  size_t got = fread(buf, 1, n + 1, f);
  if (ferror(f) || got != n) {
    status = jn_fail(ctx, JN_ERR_INPUT, "%s: read error%s", path,
                     ferror(f) ? "" : " (the file changed while it was read)");
    jn_dealloc(ctx, buf);
  } else {
    buf[n] = '\0';
    *text = buf;
    *size = n;
  }
  fclose(f);
  return status;
}
