/* The semi-active damper laws in model files (models/law_onoff.c, models/law_clipped.c; their
 * keys are declared in the law table): what their reference velocity is (the body's velocity
 * where the damper is attached for the skyhook laws, the wheel's for the groundhook laws, as
 * the law's table entry says), and the reference row of a network element, `reference = MASS`
 * or a linear combination `reference = 1 body -0.5 frame`. Shared by the quarter car, the full
 * car and the network builders. */
#include "models/builders.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jounce/limits.h"
#include "models/kernel.h"

int jn_law_semiactive_ref(const jn_law *law) {
  const jn_law_kind *k = jn_law_kind_get(law->damper);
  return k ? k->ref : JN_REF_NONE;
}

/* "NAME" or "c1 NAME1 c2 NAME2 ...": mass names through `coord_of` (-1: no such mass). */
int jn_kv_reference(jn_kv *kv, const char *section, int (*coord_of)(void *, const char *), void *ud,
                    int cap, int *coord, double *coef, int *nterms) {
  jn_kv_entry *e = jn_kv_find(kv, section, "reference");
  if (!e)
    return jn_fail(kv->ctx, JN_ERR_INPUT,
                   "[%s]: a semi-active damper needs 'reference' (a mass name, or coefficients "
                   "and mass names: 1 body -0.5 frame)",
                   section);
  e->used = 1;
  char word[JN_NAME_MAX + 2];
  const char *p = e->value;
  int n = 0, want_coef = 0;
  double c = 1.0;
  *nterms = 0;
  while (*p) {
    while (*p == ' ' || *p == '\t')
      p++;
    if (!*p) break;
    size_t len = strcspn(p, " \t");
    if (len > JN_NAME_MAX) return jn_kv_fail(kv, e, "'%.*s' is too long", (int)len, p);
    memcpy(word, p, len);
    word[len] = '\0';
    p += len;
    char *end;
    double v = strtod(word, &end);
    if (*end == '\0' && end != word) { /* a coefficient: the next word must be a mass */
      if (want_coef || !isfinite(v)) return jn_kv_fail(kv, e, "'%s': expected a mass name", word);
      c = v, want_coef = 1;
      continue;
    }
    int idx = coord_of(ud, word);
    if (idx < 0) return jn_kv_fail(kv, e, "no mass called '%s'", word);
    for (int k = 0; k < n; k++)
      if (coord[k] == idx) return jn_kv_fail(kv, e, "names mass '%s' twice", word);
    if (n == cap) return jn_kv_fail(kv, e, "at most %d terms", cap);
    coord[n] = idx, coef[n++] = c;
    c = 1.0, want_coef = 0;
  }
  if (want_coef || n == 0)
    return jn_kv_fail(kv, e, "'%s': expected a mass name, or coefficients and mass names",
                      e->value);
  *nterms = n;
  return JN_OK;
}
