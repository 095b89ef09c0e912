/* The model-file store: INI text parsed by libinih through a line reader of ours, which
 * counts lines (Debian's libinih reports none to the handler), rejects lines longer than the
 * parser's buffer instead of letting it split them, drops indentation (which libinih would
 * take for a continued value) and stops at binary data. Entries keep their source and line
 * so that every message points at the offending line; a hash index over them makes every
 * lookup O(1). */
#include "models/kv.h"
#include "core/readfile.h"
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
#define KV_MAX_SECTION JN_MODEL_SECTION_MAX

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
  jn_dealloc(kv->ctx, kv->slot);
  jn_dealloc(kv->ctx, kv->sec_slot);
  kv->e = NULL;
  kv->slot = kv->sec_slot = NULL;
  kv->n = kv->cap = kv->n_slots = 0;
}

/* FNV-1a over the section and, when given, the key */
static unsigned hash(const char *section, const char *key) {
  unsigned h = 2166136261u;
  for (const char *p = section; *p; p++)
    h = (h ^ (unsigned char)*p) * 16777619u;
  if (key) {
    h = (h ^ 0xffu) * 16777619u; /* a separator no name holds */
    for (const char *p = key; *p; p++)
      h = (h ^ (unsigned char)*p) * 16777619u;
  }
  /* FNV's low bits, which pick the slot, are poorly mixed for names that differ only in
   * their last digits (m1 .. m16000): a final avalanche keeps the probe chains short */
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  return h ^ (h >> 16);
}

/* The slot of (section, key) in the entry index, or of section in the section index (key
 * NULL): where it is, or the free slot where it goes. */
static int probe(const jn_kv *kv, const char *section, const char *key) {
  const int *slots = key ? kv->slot : kv->sec_slot;
  unsigned mask = (unsigned)kv->n_slots - 1;
  for (unsigned s = hash(section, key) & mask;; s = (s + 1) & mask) {
    int i = slots[s];
    if (i < 0 ||
        (strcmp(kv->e[i].section, section) == 0 && (!key || strcmp(kv->e[i].key, key) == 0)))
      return (int)s;
  }
}

/* Adds entry i to both indexes, growing (and rebuilding) them at half full. */
static int index_entry(jn_kv *kv, int i) {
  if (2 * (i + 1) > kv->n_slots) {
    int n_slots = kv->n_slots ? 2 * kv->n_slots : 64;
    int *slot = jn_alloc(kv->ctx, (size_t)n_slots * sizeof *slot);
    int *sec = jn_alloc(kv->ctx, (size_t)n_slots * sizeof *sec);
    if (!slot || !sec) {
      jn_dealloc(kv->ctx, slot);
      jn_dealloc(kv->ctx, sec);
      return JN_ERR_NOMEM;
    }
    jn_dealloc(kv->ctx, kv->slot);
    jn_dealloc(kv->ctx, kv->sec_slot);
    kv->slot = slot;
    kv->sec_slot = sec;
    kv->n_slots = n_slots;
    for (int s = 0; s < n_slots; s++)
      slot[s] = sec[s] = -1;
    for (int k = 0; k < i; k++) /* in order, so that a section keeps its first entry */
      if (index_entry(kv, k) != JN_OK) return JN_ERR_INTERNAL;
  }
  kv->slot[probe(kv, kv->e[i].section, kv->e[i].key)] = i;
  int s = probe(kv, kv->e[i].section, NULL);
  if (kv->sec_slot[s] < 0) kv->sec_slot[s] = i;
  return JN_OK;
}

jn_kv_entry *jn_kv_find(jn_kv *kv, const char *section, const char *key) {
  if (kv->n_slots == 0) return NULL;
  int i = kv->slot[probe(kv, section, key)];
  return i < 0 ? NULL : &kv->e[i];
}

int jn_kv_section_first(const jn_kv *kv, const char *section) {
  if (kv->n_slots == 0) return -1;
  return kv->sec_slot[probe(kv, section, NULL)];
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
  if (!e->section || !e->key || !e->value || (source && !e->source)) {
    kv->n--; /* but never indexed: the index holds complete entries only */
    jn_dealloc(kv->ctx, e->section);
    jn_dealloc(kv->ctx, e->key);
    jn_dealloc(kv->ctx, e->value);
    jn_dealloc(kv->ctx, e->source);
    return JN_ERR_NOMEM;
  }
  return index_entry(kv, kv->n - 1);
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
  const char *close =
      lead < content && ps->pos[lead] == '[' ? memchr(ps->pos + lead, ']', content - lead) : NULL;
  if (close && (size_t)(close - (ps->pos + lead) - 1) > KV_MAX_SECTION) {
    /* libinih would cut the name silently, and two long names could merge into one */
    ps->status =
        jn_fail(ps->kv->ctx, JN_ERR_INPUT,
                "%s:%d: section name is %zu characters long; at most %d are allowed", ps->source,
                ps->line, (size_t)(close - (ps->pos + lead) - 1), KV_MAX_SECTION);
    return NULL;
  }
  if (lead < content && ps->pos[lead] == '[' && !close) {
    /* libinih would report it but go on in the previous section; stop here instead */
    ps->status =
        jn_fail(ps->kv->ctx, JN_ERR_INPUT, "%s:%d: not an INI line: unterminated [section] header",
                ps->source, ps->line);
    return NULL;
  }
  /* Without its indentation: Debian's libinih takes an indented line as the continuation of
   * the previous key's value, so "  k3 = 5" would be reported as that key, on its line. */
  memcpy(str, ps->pos + lead, len - lead);
  str[len - lead] = '\0';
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
  /* a [section] given twice would merge silently into one (two elements into one) */
  int first = jn_kv_section_first(kv, section);
  const jn_kv_entry *last = kv->n ? &kv->e[kv->n - 1] : NULL;
  if (first >= 0 && kv->e[first].source && strcmp(kv->e[first].source, ps->source) == 0 &&
      !(last && strcmp(last->section, section) == 0)) {
    ps->status = jn_fail(kv->ctx, JN_ERR_INPUT,
                         "%s:%d: [%s] appears a second time (its first key is on line %d); give "
                         "each section once",
                         ps->source, ps->line, section, kv->e[first].line);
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
  char *text = NULL;
  size_t size = 0;
  int status = jn_read_file(kv->ctx, path, KV_MAX_FILE, "a model", &text, &size);
  if (status != JN_OK) return status;
  const char *nul = memchr(text, '\0', size);
  if (nul) {
    int line = 1;
    for (const char *p = text; p < nul; p++)
      line += *p == '\n';
    status = jn_fail(kv->ctx, JN_ERR_INPUT,
                     "%s:%d: binary data (byte 0x00); a model file is INI text", path, line);
  } else {
    status = jn_kv_parse(kv, text, path);
  }
  jn_dealloc(kv->ctx, text);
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

static const struct {
  const char *suffix;
  double scale;
  jn_unit unit;
} units[] = {
    {"m", 1.0, JN_UNIT_LENGTH},
    {"mm", 1e-3, JN_UNIT_LENGTH},
    {"cm", 1e-2, JN_UNIT_LENGTH},
    {"rad", 1.0, JN_UNIT_ANGLE},
    {"deg", 0.017453292519943295, JN_UNIT_ANGLE},
    {"m/s", 1.0, JN_UNIT_VELOCITY},
    {"mm/s", 1e-3, JN_UNIT_VELOCITY},
    {"cm/s", 1e-2, JN_UNIT_VELOCITY},
    {"rad/s", 1.0, JN_UNIT_ANGULAR_VELOCITY},
    {"deg/s", 0.017453292519943295, JN_UNIT_ANGULAR_VELOCITY},
};
#define N_UNITS (sizeof units / sizeof units[0])

/* The number before the suffix of unit u; JN_ERR_INPUT unless s is NUMBER SUFFIX. */
static int parse_with(const char *s, size_t u, double *out) {
  size_t len = strlen(s), ls = strlen(units[u].suffix);
  if (len <= ls || strcmp(s + len - ls, units[u].suffix) != 0) return JN_ERR_INPUT;
  char *num = strndup(s, len - ls); /* any length: a long number is still a number */
  double v;
  int status = num && jn_parse_number(num, &v) == JN_OK && isfinite(v * units[u].scale)
                   ? JN_OK
                   : JN_ERR_INPUT;
  free(num);
  if (status == JN_OK) *out = v * units[u].scale;
  return status;
}

int jn_parse_quantity(const char *s, double *out) {
  for (size_t u = 0; u < N_UNITS; u++)
    if ((units[u].unit == JN_UNIT_LENGTH || units[u].unit == JN_UNIT_ANGLE) &&
        parse_with(s, u, out) == JN_OK)
      return JN_OK;
  return jn_parse_number(s, out);
}

int jn_parse_quantity_as(const char *s, jn_unit unit, double *out) {
  if (jn_parse_number(s, out) == JN_OK) return JN_OK;
  for (size_t u = 0; u < N_UNITS; u++)
    if (unit != JN_UNIT_NONE && units[u].unit == unit && parse_with(s, u, out) == JN_OK)
      return JN_OK;
  return JN_ERR_INPUT;
}

const char *jn_unit_suffixes(jn_unit unit) {
  switch (unit) {
  case JN_UNIT_LENGTH: return "m, mm, cm";
  case JN_UNIT_ANGLE: return "rad, deg";
  case JN_UNIT_VELOCITY: return "m/s, mm/s, cm/s";
  case JN_UNIT_ANGULAR_VELOCITY: return "rad/s, deg/s";
  case JN_UNIT_NONE: break;
  }
  return "";
}

jn_unit jn_unit_rate(jn_unit position) {
  return position == JN_UNIT_ANGLE    ? JN_UNIT_ANGULAR_VELOCITY
         : position == JN_UNIT_LENGTH ? JN_UNIT_VELOCITY
                                      : JN_UNIT_NONE;
}

/* "FILE:LINE: " of the first key of [section] when a file gave it, else "": a missing key is
 * reported where its section is. */
static const char *section_at(const jn_kv *kv, const char *section, char *buf, size_t cap) {
  int first = jn_kv_section_first(kv, section);
  buf[0] = '\0';
  if (first >= 0 && kv->e[first].source)
    snprintf(buf, cap, "%s:%d: ", kv->e[first].source, kv->e[first].line);
  return buf;
}

int jn_kv_number(jn_kv *kv, const char *section, const char *key, double lo, double hi,
                 int required, double dflt, double *out) {
  jn_kv_entry *e = jn_kv_find(kv, section, key);
  if (!e) {
    if (!required) {
      *out = dflt;
      return JN_OK;
    }
    char at[320];
    section_at(kv, section, at, sizeof at); /* before the arguments that read it */
    return jn_fail(kv->ctx, JN_ERR_INPUT,
                   "%s%s.%s: missing; give it in [%s]%s or with --set %s.%s=...", at, section, key,
                   section, at[0] ? " (its first key is on this line)" : "", section, key);
  }
  e->used = 1;
  double v;
  if (jn_parse_number(e->value, &v) != JN_OK)
    return jn_kv_fail(kv, e, "'%s' is not a finite number", e->value);
  if (v < lo || v > hi) { /* the value as given: %g would round what it reports */
    if (lo == JN_KV_POSITIVE && hi == HUGE_VAL)
      return jn_kv_fail(kv, e, "%s is out of range: allowed > 0", e->value);
    if (hi == HUGE_VAL)
      return jn_kv_fail(kv, e, "%s is out of range: allowed >= %.17g", e->value, lo);
    return jn_kv_fail(kv, e, "%s is out of range: allowed %.17g .. %.17g", e->value, lo, hi);
  }
  *out = v;
  return JN_OK;
}

int jn_kv_word(jn_kv *kv, const char *section, const char *key, const char *allowed,
               const char *dflt, const char **out) {
  jn_kv_entry *e = jn_kv_find(kv, section, key);
  if (!e) {
    char at[320];
    if (!dflt)
      return jn_fail(kv->ctx, JN_ERR_INPUT, "%s%s.%s: missing; allowed: %s",
                     section_at(kv, section, at, sizeof at), section, key, allowed);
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

int jn_kv_check_unused(jn_kv *kv, const char *(*known)(jn_kv *kv, const char *section, char *buf,
                                                       size_t cap)) {
  char buf[JN_KV_KNOWN_MAX];
  for (int i = 0; i < kv->n; i++) {
    jn_kv_entry *e = &kv->e[i];
    if (e->used) continue;
    const char *allowed = known(kv, e->section, buf, sizeof buf);
    if (!allowed) return jn_kv_fail(kv, e, "unknown section [%s]", e->section);
    return jn_kv_fail(kv, e, "unknown key, or not used by the laws chosen; allowed here: %s",
                      allowed);
  }
  return JN_OK;
}
