/* Reading an input file whole (a model file, an NNM file): only a regular file is read, so
 * that a directory, a device such as /dev/zero or a FIFO is refused by name instead of being
 * taken for a huge or an empty file, or blocking the open. Library-internal. */
#ifndef JOUNCE_CORE_READFILE_H
#define JOUNCE_CORE_READFILE_H

#include <stddef.h>

#include "jounce/ctx.h"

/* The contents of regular file `path` of at most max_bytes bytes, NUL-terminated, in *text
 * (jn_dealloc it) and its length in *size. `what` names the input in messages ("a model").
 * JN_ERR_INPUT for a file that cannot be opened, is not a regular file, is empty, is larger,
 * or changed while it was read. */
int jn_read_file(jn_ctx *ctx, const char *path, long max_bytes, const char *what, char **text,
                 size_t *size);

#endif
