/* The general lumped network read from a model file: point masses ([mass.NAME], key mass)
 * and elements ([element.NAME]) between two masses or a mass and the ground, each a spring
 * k1 U + ... + k9 U^9 in parallel with a damper (none, linear, piecewise-linear or
 * piecewise-cubic in V). An element "between = a b" has U = x_a - x_b. Each piecewise damper
 * adds a guard and a branch bit, in the order the elements appear. */
#include "jounce/limits.h"
#include "models/builders.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *net_known(const char *section) {
  if (strcmp(section, "model") == 0) return "type";
  if (strncmp(section, "mass.", 5) == 0) return "mass";
  if (strncmp(section, "element.", 8) == 0)
    return "between (two mass names, or a mass name and 'ground'), k1 .. k9, damper "
           "(none|linear|piecewise-linear|piecewise-cubic), c (linear), c1_compression, "
           "c1_rebound, c3_compression, c3_rebound (piecewise-cubic)";
  return NULL;
}

static int is_identifier(const char *s) {
  if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || *s == '_')) return 0;
  for (const char *p = s + 1; *p; p++)
    if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') ||
          *p == '_'))
      return 0;
  return strlen(s) <= JN_NAME_MAX;
}

/* The coordinate index of mass `name` among the [mass.*] sections, in order; -1 if none. */
static int mass_index(const jn_kv *kv, const char *name) {
  int idx = 0;
  for (int i = 0; i < kv->n; i++) {
    const jn_kv_entry *e = &kv->e[i];
    if (strncmp(e->section, "mass.", 5) != 0 || strcmp(e->key, "mass") != 0) continue;
    if (strcmp(e->section + 5, name) == 0) return idx;
    idx++;
  }
  return -1;
}

static int parse_between(jn_kv *kv, jn_kv_entry *e, int *coord, double *coef, int *nterms) {
  char a[64], b[64], extra[2];
  int got = sscanf(e->value, "%63s %63s %1s", a, b, extra);
  if (got != 2)
    return jn_kv_fail(kv, e, "'%s': expected two names, e.g. 'body wheel' or 'wheel ground'",
                      e->value);
  *nterms = 0;
  const char *names[2] = {a, b};
  for (int k = 0; k < 2; k++) {
    if (strcmp(names[k], "ground") == 0) continue;
    int idx = mass_index(kv, names[k]);
    if (idx < 0)
      return jn_kv_fail(kv, e, "no mass called '%s' (define [mass.%s])", names[k], names[k]);
    coord[*nterms] = idx;
    coef[*nterms] = k == 0 ? 1.0 : -1.0;
    (*nterms)++;
  }
  if (*nterms == 0) return jn_kv_fail(kv, e, "an element cannot join ground to ground");
  if (*nterms == 2 && coord[0] == coord[1])
    return jn_kv_fail(kv, e, "an element cannot join a mass to itself");
  return JN_OK;
}

static int net_build(jn_kv *kv, jn_mech **out) {
  int status = JN_OK, n = 0;
  jn_mech *mech = NULL;
  *out = NULL;
  for (int i = 0; i < kv->n; i++) {
    jn_kv_entry *e = &kv->e[i];
    if (strncmp(e->section, "mass.", 5) == 0 && strcmp(e->key, "mass") == 0) {
      if (!is_identifier(e->section + 5))
        return jn_kv_fail(kv, e, "mass name '%s' must be an identifier (letters, digits, _)",
                          e->section + 5);
      if (strcmp(e->section + 5, "ground") == 0)
        return jn_kv_fail(kv, e, "'ground' is reserved for the fixed frame");
      n++;
    }
  }
  if (n == 0)
    return jn_fail(kv->ctx, JN_ERR_INPUT, "a network needs at least one [mass.NAME] section");
  if ((status = jn_mech_create(kv->ctx, n, &mech))) return status;
  int idx = 0;
  for (int i = 0; i < kv->n && status == JN_OK; i++) {
    jn_kv_entry *e = &kv->e[i];
    if (strncmp(e->section, "mass.", 5) != 0 || strcmp(e->key, "mass") != 0) continue;
    double mass;
    status = jn_kv_number(kv, e->section, "mass", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &mass);
    if (status == JN_OK) status = jn_mech_set_coord(mech, idx++, e->section + 5, mass);
  }
  int n_el = 0;
  for (int i = 0; i < kv->n && status == JN_OK; i++) {
    jn_kv_entry *e = &kv->e[i];
    if (strncmp(e->section, "element.", 8) != 0) continue;
    int first = 1; /* handle each element section once, at its first key */
    for (int k = 0; k < i; k++)
      if (strcmp(kv->e[k].section, e->section) == 0) first = 0;
    if (!first) continue;
    char sec[160];
    snprintf(sec, sizeof sec, "%s", e->section);
    jn_kv_entry *between = jn_kv_find(kv, sec, "between");
    if (!between) {
      status = jn_fail(kv->ctx, JN_ERR_INPUT, "[%s]: missing key 'between'", sec);
      break;
    }
    between->used = 1;
    int coord[2] = {0, 0}, nterms = 0;
    double coef[2];
    jn_law law = {0};
    if ((status = parse_between(kv, between, coord, coef, &nterms))) break;
    for (int p = 1; p <= JN_SPRING_MAX_DEGREE && status == JN_OK; p++) {
      char key[4];
      snprintf(key, sizeof key, "k%d", p);
      status = jn_kv_number(kv, sec, key, -HUGE_VAL, HUGE_VAL, 0, 0.0, &law.k[p]);
    }
    if (status == JN_OK)
      status = jn_kv_damper(kv, sec, "damper", "none|linear|piecewise-linear|piecewise-cubic",
                            "none", &law);
    if (status == JN_OK) status = jn_mech_add_element(mech, sec + 8, nterms, coord, coef, &law);
    n_el++;
  }
  if (status == JN_OK && n_el == 0)
    status = jn_fail(kv->ctx, JN_ERR_INPUT, "a network needs at least one [element.NAME] section");
  if (status == JN_OK) status = jn_kv_check_unused(kv, net_known);
  if (status != JN_OK) {
    jn_mech_free(mech);
    return status;
  }
  *out = mech;
  return JN_OK;
}

const jn_model_kind jn_type_network = {"network", net_build, net_known};
