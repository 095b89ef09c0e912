/* The model-file store: INI text parsed by libinih through a line reader of ours, which
 * counts lines (Debian's libinih reports none to the handler), rejects lines longer than the
 * parser's buffer instead of letting it split them, and stops at binary data. Entries keep
 * their source and line so that every message points at the offending line. */
#include "models/kv.h"
#include "jounce/limits.h"

#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define KV_MAX_LINE JN_MODEL_LINE_MAX
#define KV_MAX_FILE JN_MODEL_FILE_MAX_BYTES

void jn_kv_init(jn_kv *kv, jn_ctx *ctx) {
  memset(kv, 0, sizeof *kv);
  kv->ctx = ctx;
}

void jn_kv_free(jn_kv *kv) {
  for (int i = 0; i < kv->n; i++) {
    jn_dealloc(kv->ctx, kv->e[i].section);
    jn_dealloc(kv->ctx, kv->e[i].key);
    jn_dealloc(kv->ctx, kv->e[i].value);
    jn_dealloc(kv->ctx, kv->e[i].source);
  }
  jn_dealloc(kv->ctx, kv->e);
  kv->e = NULL;
  kv->n = kv->cap = 0;
}

jn_kv_entry *jn_kv_find(jn_kv *kv, const char *section, const char *key) {
  for (int i = 0; i < kv->n; i++)
    if (strcmp(kv->e[i].section, section) == 0 && strcmp(kv->e[i].key, key) == 0) return &kv->e[i];
  return NULL;
}

int jn_kv_fail(jn_kv *kv, const jn_kv_entry *e, const char *fmt, ...) {
  char msg[768];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  if (!e) return jn_fail(kv->ctx, JN_ERR_INPUT, "%s", msg);
  if (e->source)
    return jn_fail(kv->ctx, JN_ERR_INPUT, "%s:%d: %s.%s: %s", e->source, e->line, e->section,
                   e->key, msg);
  return jn_fail(kv->ctx, JN_ERR_INPUT, "--set %s.%s=%s: %s", e->section, e->key, e->value, msg);
}

static int add_entry(jn_kv *kv, const char *section, const char *key, const char *value,
                     const char *source, int line) {
  if (kv->n == kv->cap) {
    int cap = kv->cap ? 2 * kv->cap : 32;
    jn_kv_entry *e = jn_realloc(kv->ctx, kv->e, (size_t)cap * sizeof *e);
    if (!e) return JN_ERR_NOMEM;
    kv->e = e;
    kv->cap = cap;
  }
  jn_kv_entry *e = &kv->e[kv->n];
  memset(e, 0, sizeof *e);
  e->section = jn_strdup(kv->ctx, section);
  e->key = jn_strdup(kv->ctx, key);
  e->value = jn_strdup(kv->ctx, value);
  e->source = source ? jn_strdup(kv->ctx, source) : NULL;
  e->line = line;
  kv->n++; /* counted even when incomplete, so that jn_kv_free releases it */
  if (!e->section || !e->key || !e->value || (source && !e->source)) return JN_ERR_NOMEM;
  return JN_OK;
}

typedef struct {
  jn_kv *kv;
  const char *pos, *source;
  int line;
  int status; /* the first failure */
} parse_state;

/* fgets over the in-memory text, with our checks. */
static char *reader(char *str, int num, void *stream) {
  parse_state *ps = stream;
  if (ps->status != JN_OK || *ps->pos == '\0') return NULL;
  const char *end = strchr(ps->pos, '\n');
  size_t len = end ? (size_t)(end - ps->pos) + 1 : strlen(ps->pos);
  ps->line++;
  size_t content = len - (end ? 1 : 0);
  if (content > 0 && ps->pos[content - 1] == '\r') content--;
  for (size_t i = 0; i < content; i++) {
    unsigned char c = (unsigned char)ps->pos[i];
    if (c < 0x20 && c != '\t') {
      ps->status = jn_fail(ps->kv->ctx, JN_ERR_INPUT,
                           "%s:%d: binary data (byte 0x%02x); a model file is INI text", ps->source,
                           ps->line, c);
      return NULL;
    }
  }
  if (content > KV_MAX_LINE || len + 1 > (size_t)num) {
    ps->status = jn_fail(ps->kv->ctx, JN_ERR_INPUT,
                         "%s:%d: line is %zu characters long; at most %d are allowed", ps->source,
                         ps->line, content, KV_MAX_LINE);
    return NULL;
  }
  size_t lead = 0;
  while (lead < content && (ps->pos[lead] == ' ' || ps->pos[lead] == '\t'))
    lead++;
  if (lead < content && ps->pos[lead] == '[' && !memchr(ps->pos + lead, ']', content - lead)) {
    /* libinih would report it but go on in the previous section; stop here instead */
    ps->status =
        jn_fail(ps->kv->ctx, JN_ERR_INPUT, "%s:%d: not an INI line: unterminated [section] header",
                ps->source, ps->line);
    return NULL;
  }
  memcpy(str, ps->pos, len);
  str[len] = '\0';
  ps->pos += len;
  return str;
}

static int handler(void *user, const char *section, const char *name, const char *value) {
  parse_state *ps = user;
  jn_kv *kv = ps->kv;
  if (ps->status != JN_OK) return 0;
  if (!*section) {
    ps->status = jn_fail(kv->ctx, JN_ERR_INPUT, "%s:%d: %s: key outside any [section]", ps->source,
                         ps->line, name);
    return 0;
  }
  jn_kv_entry *old = jn_kv_find(kv, section, name);
  if (old && old->source && strcmp(old->source, ps->source) == 0) {
    ps->status =
        jn_fail(kv->ctx, JN_ERR_INPUT, "%s:%d: %s.%s: duplicate key (first set on line %d)",
                ps->source, ps->line, section, name, old->line);
    return 0;
  }
  if (!*value) {
    ps->status = jn_fail(kv->ctx, JN_ERR_INPUT, "%s:%d: %s.%s: missing value", ps->source, ps->line,
                         section, name);
    return 0;
  }
  ps->status = add_entry(kv, section, name, value, ps->source, ps->line);
  return ps->status == JN_OK;
}

int jn_kv_parse(jn_kv *kv, const char *text, const char *source) {
  parse_state ps = {kv, text, source, 0, JN_OK};
  int rc = ini_parse_stream(reader, &ps, handler, &ps);
  if (ps.status != JN_OK) return ps.status;
  if (rc > 0)
    return jn_fail(kv->ctx, JN_ERR_INPUT,
                   "%s:%d: not an INI line: expected [section], key = value or a comment", source,
                   rc);
  if (rc < 0) return jn_fail(kv->ctx, JN_ERR_NOMEM, "%s: the INI parser ran out of memory", source);
  return JN_OK;
}

int jn_kv_parse_file(jn_kv *kv, const char *path) {
  int status = JN_OK;
  char *text = NULL;
  FILE *f = fopen(path, "rb");
  if (!f) return jn_fail(kv->ctx, JN_ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
  if (fseek(f, 0, SEEK_END) != 0) {
    status = jn_fail(kv->ctx, JN_ERR_INPUT, "%s: not a regular file", path);
    goto cleanup;
  }
  long size = ftell(f);
  if (size < 0 || size > KV_MAX_FILE) {
    status = jn_fail(kv->ctx, JN_ERR_INPUT, "%s: %ld bytes; a model file may have at most %ld",
                     path, size, KV_MAX_FILE);
    goto cleanup;
  }
  rewind(f);
  if (!(text = jn_alloc(kv->ctx, (size_t)size + 1))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  if (fread(text, 1, (size_t)size, f) != (size_t)size) {
    status = jn_fail(kv->ctx, JN_ERR_INPUT, "%s: read error", path);
    goto cleanup;
  }
  text[size] = '\0';
  if (memchr(text, '\0', (size_t)size)) {
    const char *nul = memchr(text, '\0', (size_t)size);
    int line = 1;
    for (const char *p = text; p < nul; p++)
      line += *p == '\n';
    status = jn_fail(kv->ctx, JN_ERR_INPUT,
                     "%s:%d: binary data (byte 0x00); a model file is INI text", path, line);
    goto cleanup;
  }
  status = jn_kv_parse(kv, text, path);

cleanup:
  jn_dealloc(kv->ctx, text);
  fclose(f);
  return status;
}

int jn_kv_set(jn_kv *kv, const char *assignment) {
  const char *eq = strchr(assignment, '=');
  const char *dot = NULL;
  for (const char *p = assignment; eq && p < eq; p++)
    if (*p == '.') dot = p;
  if (!eq || !dot || dot == assignment || dot + 1 == eq || eq[1] == '\0')
    return jn_fail(kv->ctx, JN_ERR_INPUT,
                   "--set %s: expected section.key=value, e.g. --set damper.c1_rebound=3000",
                   assignment);
  char section[128], key[128];
  size_t ls = (size_t)(dot - assignment), lk = (size_t)(eq - dot - 1);
  if (ls >= sizeof section || lk >= sizeof key)
    return jn_fail(kv->ctx, JN_ERR_INPUT, "--set %.40s...: section or key too long", assignment);
  memcpy(section, assignment, ls);
  section[ls] = '\0';
  memcpy(key, dot + 1, lk);
  key[lk] = '\0';
  jn_kv_entry *e = jn_kv_find(kv, section, key);
  if (e) {
    char *v = jn_strdup(kv->ctx, eq + 1);
    if (!v) return JN_ERR_NOMEM;
    jn_dealloc(kv->ctx, e->value);
    jn_dealloc(kv->ctx, e->source);
    e->value = v;
    e->source = NULL;
    e->line = 0;
    return JN_OK;
  }
  return add_entry(kv, section, key, eq + 1, NULL, 0);
}

int jn_parse_number(const char *s, double *out) {
  char *end;
  errno = 0;
  while (*s == ' ' || *s == '\t')
    s++;
  if (!*s) return JN_ERR_INPUT;
  double v = strtod(s, &end);
  while (*end == ' ' || *end == '\t')
    end++;
  if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v)) return JN_ERR_INPUT;
  /* strtod also takes hexadecimal and "infinity"; only plain decimals are numbers here */
  for (const char *p = s; p < end; p++)
    if (*p == 'x' || *p == 'X' || *p == 'n' || *p == 'N' || *p == 'i' || *p == 'I')
      return JN_ERR_INPUT;
  *out = v;
  return JN_OK;
}

int jn_parse_quantity(const char *s, double *out) {
  static const struct {
    const char *suffix;
    double scale;
  } units[] = {{"mm", 1e-3}, {"cm", 1e-2}, {"deg", 0.017453292519943295}};
  size_t len = strlen(s);
  for (size_t u = 0; u < sizeof units / sizeof units[0]; u++) {
    size_t ls = strlen(units[u].suffix);
    if (len > ls && strcmp(s + len - ls, units[u].suffix) == 0) {
      char buf[64];
      if (len - ls >= sizeof buf) return JN_ERR_INPUT;
      memcpy(buf, s, len - ls);
      buf[len - ls] = '\0';
      double v;
      if (jn_parse_number(buf, &v) != JN_OK) return JN_ERR_INPUT;
      *out = v * units[u].scale;
      return JN_OK;
    }
  }
  return jn_parse_number(s, out);
}

int jn_kv_number(jn_kv *kv, const char *section, const char *key, double lo, double hi,
                 int required, double dflt, double *out) {
  jn_kv_entry *e = jn_kv_find(kv, section, key);
  if (!e) {
    if (required)
      return jn_fail(kv->ctx, JN_ERR_INPUT,
                     "%s.%s: missing; give it in [%s] or with --set %s.%s=...", section, key,
                     section, section, key);
    *out = dflt;
    return JN_OK;
  }
  e->used = 1;
  double v;
  if (jn_parse_number(e->value, &v) != JN_OK)
    return jn_kv_fail(kv, e, "'%s' is not a finite number", e->value);
  if (v < lo || v > hi) {
    if (lo == JN_KV_POSITIVE && hi == HUGE_VAL)
      return jn_kv_fail(kv, e, "%g is out of range: allowed > 0", v);
    if (hi == HUGE_VAL) return jn_kv_fail(kv, e, "%g is out of range: allowed >= %g", v, lo);
    return jn_kv_fail(kv, e, "%g is out of range: allowed %g .. %g", v, lo, hi);
  }
  *out = v;
  return JN_OK;
}

int jn_kv_word(jn_kv *kv, const char *section, const char *key, const char *allowed,
               const char *dflt, const char **out) {
  jn_kv_entry *e = jn_kv_find(kv, section, key);
  if (!e) {
    if (!dflt)
      return jn_fail(kv->ctx, JN_ERR_INPUT, "%s.%s: missing; allowed: %s", section, key, allowed);
    *out = dflt;
    return JN_OK;
  }
  e->used = 1;
  size_t lv = strlen(e->value);
  for (const char *p = allowed; *p;) {
    const char *bar = strchr(p, '|');
    size_t lw = bar ? (size_t)(bar - p) : strlen(p);
    if (lw == lv && strncmp(p, e->value, lw) == 0) {
      *out = e->value;
      return JN_OK;
    }
    p += lw + (bar ? 1 : 0);
  }
  return jn_kv_fail(kv, e, "'%s' is not allowed; allowed: %s", e->value, allowed);
}

int jn_kv_check_unused(jn_kv *kv, const char *(*known)(const char *section)) {
  for (int i = 0; i < kv->n; i++) {
    jn_kv_entry *e = &kv->e[i];
    if (e->used) continue;
    const char *allowed = known(e->section);
    if (!allowed) return jn_kv_fail(kv, e, "unknown section [%s]", e->section);
    return jn_kv_fail(kv, e, "unknown key, or not used by the laws chosen; allowed here: %s",
                      allowed);
  }
  return JN_OK;
}
