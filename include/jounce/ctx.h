/* The context: status codes, the error message of the last failure, and the allocator every
 * library object is made with. A context belongs to one thread at a time; run many
 * simulations at once by giving each thread its own context. Nothing in libjounce is global. */
#ifndef JOUNCE_CTX_H
#define JOUNCE_CTX_H

#include <stddef.h>

#include "jounce/export.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes: 0 is success, every failure is negative. */
enum {
  JN_OK = 0,
  JN_ERR_NOMEM = -1,    /* an allocation failed */
  JN_ERR_INPUT = -2,    /* bad input: a model file, a key, a value, an option */
  JN_ERR_SOLVER = -3,   /* the integrator failed (message names its flag and the time) */
  JN_ERR_CALLBACK = -4, /* a user callback returned non-zero or produced a non-finite value */
  JN_ERR_ZENO = -5,     /* too many events in too short a window (chattering) */
  JN_ERR_IO = -6,       /* a file could not be read or written */
  JN_ERR_INTERNAL = -7  /* a bug: please report it */
};

typedef struct jn_ctx jn_ctx;

/* Allocator hooks; all four must be given together. The defaults are the C library's. */
typedef struct {
  void *(*malloc_fn)(size_t size, void *user_data);
  void *(*realloc_fn)(void *ptr, size_t size, void *user_data);
  void (*free_fn)(void *ptr, void *user_data);
  void *user_data;
} jn_allocator;

/* Creates a context with the default allocator, or with `alloc` when it is not NULL.
 * Returns NULL only when the allocation of the context itself fails. */
JN_API jn_ctx *jn_ctx_create(const jn_allocator *alloc);
JN_API void jn_ctx_free(jn_ctx *ctx);

/* The message of the last failure ("" when none). Valid until the next failing call. */
JN_API const char *jn_ctx_errmsg(const jn_ctx *ctx);
/* The status of the last failure (JN_OK when none). */
JN_API int jn_ctx_status(const jn_ctx *ctx);
JN_API void jn_ctx_clear(jn_ctx *ctx);

/* Records a failure: formats the message into the context and returns `status`, so that
 * callers can write `return jn_fail(ctx, JN_ERR_INPUT, "...", ...)`. */
JN_API int jn_fail(jn_ctx *ctx, int status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Allocation through the context's allocator; jn_alloc records JN_ERR_NOMEM on failure.
 * jn_calloc zeroes and checks n * size for overflow. */
JN_API void *jn_alloc(jn_ctx *ctx, size_t size);
JN_API void *jn_calloc(jn_ctx *ctx, size_t n, size_t size);
JN_API void *jn_realloc(jn_ctx *ctx, void *ptr, size_t size);
JN_API void jn_dealloc(jn_ctx *ctx, void *ptr);
JN_API char *jn_strdup(jn_ctx *ctx, const char *s);

/* Library version, "MAJOR.MINOR.PATCH". */
JN_API const char *jn_version(void);

#ifdef __cplusplus
}
#endif
#endif
