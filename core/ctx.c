/* The context: the error message of the last failure, its status, and the allocator that
 * every library object uses, so that an allocation failure can be injected in tests and a
 * program can run many contexts in many threads without any shared state. */
#include "jounce/ctx.h"

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define JN_ERRMSG_SIZE 1024

struct jn_ctx {
  jn_allocator alloc;
  int status;
  char errmsg[JN_ERRMSG_SIZE];
};

static void *default_malloc(size_t size, void *ud) {
  (void)ud;
  return malloc(size);
}
static void *default_realloc(void *p, size_t size, void *ud) {
  (void)ud;
  return realloc(p, size);
}
static void default_free(void *p, void *ud) {
  (void)ud;
  free(p);
}

jn_ctx *jn_ctx_create(const jn_allocator *alloc) {
  jn_allocator a = {default_malloc, default_realloc, default_free, NULL};
  if (alloc && alloc->malloc_fn && alloc->realloc_fn && alloc->free_fn) a = *alloc;
  jn_ctx *ctx = a.malloc_fn(sizeof *ctx, a.user_data);
  if (!ctx) return NULL;
  ctx->alloc = a;
  ctx->status = JN_OK;
  ctx->errmsg[0] = '\0';
  return ctx;
}

void jn_ctx_free(jn_ctx *ctx) {
  if (!ctx) return;
  ctx->alloc.free_fn(ctx, ctx->alloc.user_data);
}

const char *jn_ctx_errmsg(const jn_ctx *ctx) { return ctx ? ctx->errmsg : "no context"; }
int jn_ctx_status(const jn_ctx *ctx) { return ctx ? ctx->status : JN_ERR_INTERNAL; }

void jn_ctx_clear(jn_ctx *ctx) {
  ctx->status = JN_OK;
  ctx->errmsg[0] = '\0';
}

int jn_fail(jn_ctx *ctx, int status, const char *fmt, ...) {
  if (!ctx) return status;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(ctx->errmsg, sizeof ctx->errmsg, fmt, ap);
  va_end(ap);
  ctx->status = status;
  return status;
}

void *jn_alloc(jn_ctx *ctx, size_t size) {
  void *p = ctx->alloc.malloc_fn(size ? size : 1, ctx->alloc.user_data);
  if (!p) jn_fail(ctx, JN_ERR_NOMEM, "out of memory (%zu bytes)", size);
  return p;
}

void *jn_calloc(jn_ctx *ctx, size_t n, size_t size) {
  if (size && n > SIZE_MAX / size) {
    jn_fail(ctx, JN_ERR_NOMEM, "allocation of %zu x %zu bytes overflows", n, size);
    return NULL;
  }
  void *p = jn_alloc(ctx, n * size);
  if (p) memset(p, 0, n * size > 0 ? n * size : 1);
  return p;
}

void *jn_realloc(jn_ctx *ctx, void *ptr, size_t size) {
  void *p = ctx->alloc.realloc_fn(ptr, size ? size : 1, ctx->alloc.user_data);
  if (!p) jn_fail(ctx, JN_ERR_NOMEM, "out of memory (%zu bytes)", size);
  return p;
}

void jn_dealloc(jn_ctx *ctx, void *ptr) {
  if (ptr) ctx->alloc.free_fn(ptr, ctx->alloc.user_data);
}

char *jn_strdup(jn_ctx *ctx, const char *s) {
  size_t len = strlen(s) + 1;
  char *d = jn_alloc(ctx, len);
  if (d) memcpy(d, s, len);
  return d;
}

const char *jn_version(void) { return JOUNCE_VERSION; }
