/* The key-value store behind model files, presets and --set overrides: entries with their
 * provenance (source and line), parsed by libinih, with the checks users need (duplicate keys,
 * overlong lines, binary data) and a typed, range-checked read that marks what was used. */
#ifndef JOUNCE_MODELS_KV_H
#define JOUNCE_MODELS_KV_H

#include "jounce/model.h"

typedef struct {
  char *section, *key, *value;
  char *source; /* NULL for --set */
  int line;     /* 0 for --set */
  int used;
} jn_kv_entry;

/* Entries in order of appearance, with two hash indexes over them (open addressing, sized
 * to at least twice the entries): (section, key) -> entry, and section -> its first entry.
 * Lookups are O(1), so loading is linear in the file (10^4 elements: issue 11 item 12). */
typedef struct {
  jn_ctx *ctx;
  int n, cap;
  jn_kv_entry *e;
  int *slot, *sec_slot; /* entry indices, -1 for a free slot */
  int n_slots;          /* a power of two, or 0 before the first entry */
} jn_kv;

void jn_kv_init(jn_kv *kv, jn_ctx *ctx);
void jn_kv_free(jn_kv *kv);
/* Parses INI text; `source` names it in messages. */
int jn_kv_parse(jn_kv *kv, const char *text, const char *source);
/* Reads a whole file (at most 16 MiB) and parses it. */
int jn_kv_parse_file(jn_kv *kv, const char *path);
/* "section.key=value": replaces the entry or adds one. */
int jn_kv_set(jn_kv *kv, const char *assignment);

jn_kv_entry *jn_kv_find(jn_kv *kv, const char *section, const char *key);
/* The index of the first entry of [section], or -1. */
int jn_kv_section_first(const jn_kv *kv, const char *section);
/* Fails with "SOURCE:LINE: section.key: <message>" for entry e. */
int jn_kv_fail(jn_kv *kv, const jn_kv_entry *e, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
#include <float.h>
/* lo for a value that must be strictly positive */
#define JN_KV_POSITIVE DBL_MIN

/* The number at section.key within [lo, hi] (or dflt when absent and !required). */
int jn_kv_number(jn_kv *kv, const char *section, const char *key, double lo, double hi,
                 int required, double dflt, double *out);
/* The string at section.key, which must be one of the '|'-separated `allowed` words. */
int jn_kv_word(jn_kv *kv, const char *section, const char *key, const char *allowed,
               const char *dflt, const char **out);
/* Any entry not used by the builder is an unknown key; `known` says what is allowed (a static
 * text, or written into buf, which has JN_KV_KNOWN_MAX bytes). */
#define JN_KV_KNOWN_MAX 2048
int jn_kv_check_unused(jn_kv *kv,
                       const char *(*known)(jn_kv *kv, const char *section, char *buf, size_t cap));

#endif
