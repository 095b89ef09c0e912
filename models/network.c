/* The general lumped network read from a model file: point masses ([mass.NAME], key mass)
 * and elements ([element.NAME]) between two masses or a mass and the ground, each a spring
 * k1 U + ... + k9 U^9 in parallel with a damper (none, linear, piecewise-linear or
 * piecewise-cubic in V). An element "between = a b" has U = x_a - x_b. Each piecewise damper
 * adds a guard and a branch bit, in the order the elements appear. */
#include "jounce/limits.h"
#include "jounce/road.h"
#include "models/builders.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *net_known(jn_kv *kv, const char *section, char *buf, size_t cap) {
  if (strcmp(section, "model") == 0) return "type";
  if (strncmp(section, "mass.", 5) == 0) return "mass";
  if (strncmp(section, "element.", 8) == 0)
    return jn_kv_damper_known(kv, section, "damper", 1, "none",
                              "between (two mass names, or a mass name and 'ground' or 'road') or "
                              "combination (coefficient and mass pairs), k1 .. k9",
                              "reference (a semi-active damper's: a mass name, or coefficients "
                              "and mass names), " JN_KV_STOP_KEYS ", " JN_KV_HYBRID_KEYS,
                              buf, cap);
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

/* Every name the outputs make of a mass, beside the fixed column names, must be unique: a
 * mass x1_dot beside a mass x1 would give two columns x1_dot and set the wrong state with
 * --ic x1_dot=. The made names are the state names (NAME, NAME_dot: --ic, CSV, JSON) and
 * settle's columns (NAME_nnm, NAME_dot_nnm); the fixed ones are the columns beside them. */
static const char *const net_reserved[] = {"t", "mode", "kind",       "delta",  "u",
                                           "v", "case", "dissipated", "ground", "road"};
static const char *const net_made[] = {"%s", "%s_dot", "%s_nnm", "%s_dot_nnm"};

typedef struct {
  char name[JN_NAME_MAX + 16];
  int mass; /* index of the mass entry, -1 for a fixed name */
  int form;
} made_name;

/* By name; among equal names the fixed one first, then the made one (NAME_dot of x1 before
 * the mass called x1_dot), so that a message names the mass that is in the way. */
static int cmp_made(const void *pa, const void *pb) {
  const made_name *a = pa, *b = pb;
  int c = strcmp(a->name, b->name);
  if (c) return c;
  if ((a->mass < 0) != (b->mass < 0)) return a->mass < 0 ? -1 : 1;
  if (a->form != b->form) return a->form > b->form ? -1 : 1;
  return (a->mass > b->mass) - (a->mass < b->mass);
}

static int check_names(jn_kv *kv, const int *mass_entry, int n) {
  size_t nf = sizeof net_made / sizeof net_made[0];
  size_t nr = sizeof net_reserved / sizeof net_reserved[0], total = (size_t)n * nf + nr, k = 0;
  made_name *all = jn_alloc(kv->ctx, total * sizeof *all);
  int status = JN_OK;
  if (!all) return JN_ERR_NOMEM;
  for (size_t r = 0; r < nr; r++, k++) {
    snprintf(all[k].name, sizeof all[k].name, "%s", net_reserved[r]);
    all[k].mass = -1, all[k].form = 0;
  }
  for (int i = 0; i < n; i++)
    for (size_t f = 0; f < nf; f++, k++) {
      snprintf(all[k].name, sizeof all[k].name, net_made[f], kv->e[mass_entry[i]].section + 5);
      all[k].mass = mass_entry[i], all[k].form = (int)f;
    }
  qsort(all, total, sizeof *all, cmp_made);
  for (k = 1; k < total && status == JN_OK; k++) {
    if (strcmp(all[k - 1].name, all[k].name) != 0) continue;
    const made_name *a = &all[k - 1], *b = &all[k]; /* a: the fixed or the made name */
    const jn_kv_entry *eb = &kv->e[b->mass];
    const char *what[] = {"", "the velocity of", "settle's manifold column of",
                          "settle's manifold velocity column of"};
    if (a->mass < 0)
      status =
          jn_kv_fail(kv, eb, "mass '%s' makes the name %s, which is %s", eb->section + 5, b->name,
                     strcmp(a->name, "ground") == 0 ? "reserved for the fixed frame"
                                                    : "a column of jounce's outputs");
    else
      status = jn_kv_fail(kv, eb, "mass '%s' makes the name %s, which is also %s mass '%s'%s",
                          eb->section + 5, b->name, what[a->form], kv->e[a->mass].section + 5,
                          "; rename one of them");
  }
  jn_dealloc(kv->ctx, all);
  return status;
}

/* "A B" or "A ground": the two names of a `between`, each an identifier. */
static int split_between(jn_kv *kv, jn_kv_entry *e, char names[2][JN_NAME_MAX + 1]) {
  const char *p = e->value;
  int got = 0;
  while (*p) {
    while (*p == ' ' || *p == '\t')
      p++;
    if (!*p) break;
    size_t len = strcspn(p, " \t");
    if (got == 2 || len > JN_NAME_MAX) {
      got = 3;
      break;
    }
    memcpy(names[got], p, len);
    names[got++][len] = '\0';
    p += len;
  }
  if (got != 2)
    return jn_kv_fail(kv, e, "'%s': expected two names, e.g. 'body wheel' or 'wheel ground'",
                      e->value);
  return JN_OK;
}

/* "road" (the left track, which is the road's both tracks unless a profile says otherwise),
 * "road.left" or "road.right": the track, or -1 for a name that is not a road's. */
static int road_track(const char *name) {
  if (strcmp(name, "road") == 0 || strcmp(name, "road.left") == 0) return JN_TRACK_LEFT;
  if (strcmp(name, "road.right") == 0) return JN_TRACK_RIGHT;
  return -1;
}

/* mass_coord: the coordinate of each entry that is a [mass.NAME] mass, -1 for the others.
 * An end on the road adds -r (second name) or +r (first name) to U: *rcoef and *track. */
static int parse_between(jn_kv *kv, jn_kv_entry *e, const int *mass_coord, int *coord, double *coef,
                         int *nterms, double *rcoef, int *track) {
  char names[2][JN_NAME_MAX + 1];
  int status = split_between(kv, e, names);
  if (status != JN_OK) return status;
  *nterms = 0;
  *rcoef = 0.0;
  *track = JN_TRACK_LEFT;
  for (int k = 0; k < 2; k++) {
    if (strcmp(names[k], "ground") == 0) continue;
    if (road_track(names[k]) >= 0) {
      if (*rcoef != 0) return jn_kv_fail(kv, e, "an element cannot join the road to the road");
      *rcoef = k == 0 ? 1.0 : -1.0;
      *track = road_track(names[k]);
      continue;
    }
    if (strncmp(names[k], "road.", 5) == 0)
      return jn_kv_fail(kv, e, "'%s': a road track is road, road.left or road.right", names[k]);
    char sec[JN_NAME_MAX + 8];
    snprintf(sec, sizeof sec, "mass.%s", names[k]);
    jn_kv_entry *m = jn_kv_find(kv, sec, "mass");
    int idx = m ? mass_coord[m - kv->e] : -1;
    if (idx < 0)
      return jn_kv_fail(kv, e, "no mass called '%s' (define [mass.%s])", names[k], names[k]);
    coord[*nterms] = idx;
    coef[*nterms] = k == 0 ? 1.0 : -1.0;
    (*nterms)++;
  }
  if (*nterms == 0)
    return jn_kv_fail(kv, e, "an element cannot join ground or the road to ground or the road");
  if (*nterms == 2 && coord[0] == coord[1])
    return jn_kv_fail(kv, e, "an element cannot join a mass to itself");
  return JN_OK;
}

/* A mass name's coordinate, for a semi-active damper's `reference`. */
typedef struct {
  jn_kv *kv;
  const int *mass_coord;
} coord_lookup;

static int coord_of(void *ud, const char *name) {
  const coord_lookup *c = ud;
  char sec[JN_NAME_MAX + 8];
  snprintf(sec, sizeof sec, "mass.%s", name);
  jn_kv_entry *m = jn_kv_find(c->kv, sec, "mass");
  return m ? c->mass_coord[m - c->kv->e] : -1;
}

/* "c1 A c2 B ...": an element on the linear combination U = c1 x_A + c2 x_B + ... of masses
 * (an anti-roll bar between two corners, a lever): coefficients finite and non-zero, each mass
 * once, at most n terms. */
static int parse_combination(jn_kv *kv, jn_kv_entry *e, const int *mass_coord, int n, int *coord,
                             double *coef, int *nterms) {
  const char *p = e->value;
  *nterms = 0;
  for (;;) {
    char tok[2][JN_NAME_MAX + 1];
    int got = 0;
    for (; got < 2; got++) {
      while (*p == ' ' || *p == '\t')
        p++;
      size_t len = strcspn(p, " \t");
      if (!len) break;
      if (len > JN_NAME_MAX) return jn_kv_fail(kv, e, "'%.*s': too long", (int)len, p);
      memcpy(tok[got], p, len);
      tok[got][len] = '\0';
      p += len;
    }
    if (got == 0) break;
    char *end;
    double c = strtod(tok[0], &end);
    if (got == 1 || *end || end == tok[0] || !isfinite(c) || c == 0)
      return jn_kv_fail(kv, e,
                        "'%s': expected pairs of a non-zero coefficient and a mass name, e.g. "
                        "'1 left -1 right'",
                        e->value);
    char sec[JN_NAME_MAX + 8];
    snprintf(sec, sizeof sec, "mass.%s", tok[1]);
    jn_kv_entry *me = jn_kv_find(kv, sec, "mass");
    int idx = me ? mass_coord[me - kv->e] : -1;
    if (idx < 0) return jn_kv_fail(kv, e, "no mass called '%s' (define [mass.%s])", tok[1], tok[1]);
    for (int k = 0; k < *nterms; k++)
      if (coord[k] == idx) return jn_kv_fail(kv, e, "mass '%s' appears twice", tok[1]);
    if (*nterms == n) return jn_kv_fail(kv, e, "more terms than masses");
    coord[*nterms] = idx;
    coef[(*nterms)++] = c;
  }
  if (*nterms == 0)
    return jn_kv_fail(kv, e, "empty: expected pairs of a coefficient and a mass name");
  return JN_OK;
}

static int net_build(jn_kv *kv, jn_mech **out) {
  int status = JN_OK, n = 0;
  jn_mech *mech = NULL;
  int *mass_coord = NULL, *mass_entry = NULL, *coord = NULL;
  double *coef = NULL;
  *out = NULL;
  if (!(mass_coord = jn_alloc(kv->ctx, ((size_t)kv->n + 1) * sizeof *mass_coord)) ||
      !(mass_entry = jn_alloc(kv->ctx, ((size_t)kv->n + 1) * sizeof *mass_entry))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  for (int i = 0; i < kv->n && status == JN_OK; i++) {
    jn_kv_entry *e = &kv->e[i];
    mass_coord[i] = -1;
    if (strncmp(e->section, "mass.", 5) == 0 && strcmp(e->key, "mass") == 0) {
      if (!is_identifier(e->section + 5))
        status = jn_kv_fail(kv, e,
                            "mass name '%s' must be an identifier (a letter or _, then letters, "
                            "digits, _; at most %d)",
                            e->section + 5, JN_NAME_MAX);
      mass_entry[n] = i;
      mass_coord[i] = n++;
    }
  }
  if (status != JN_OK) goto cleanup;
  if (n == 0) {
    status = jn_fail(kv->ctx, JN_ERR_INPUT, "a network needs at least one [mass.NAME] section");
    goto cleanup;
  }
  if ((status = check_names(kv, mass_entry, n)) || (status = jn_mech_create(kv->ctx, n, &mech)))
    goto cleanup;
  if (!(coord = jn_alloc(kv->ctx, ((size_t)n + 2) * sizeof *coord)) ||
      !(coef = jn_alloc(kv->ctx, ((size_t)n + 2) * sizeof *coef))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  for (int c = 0; c < n && status == JN_OK; c++) {
    const jn_kv_entry *e = &kv->e[mass_entry[c]];
    double mass;
    status = jn_kv_number(kv, e->section, "mass", JN_KV_POSITIVE, HUGE_VAL, 1, 0, &mass);
    if (status == JN_OK) status = jn_mech_set_coord(mech, c, e->section + 5, mass);
  }
  int n_el = 0;
  for (int i = 0; i < kv->n && status == JN_OK; i++) {
    jn_kv_entry *e = &kv->e[i];
    /* each element section once, at its first key */
    if (strncmp(e->section, "element.", 8) != 0 || jn_kv_section_first(kv, e->section) != i)
      continue;
    const char *sec = e->section;
    if (!is_identifier(sec + 8)) {
      status = jn_kv_fail(kv, e,
                          "element name '%s' must be an identifier (a letter or _, then letters, "
                          "digits, _; at most %d)",
                          sec + 8, JN_NAME_MAX);
      break;
    }
    jn_kv_entry *between = jn_kv_find(kv, sec, "between");
    jn_kv_entry *comb = jn_kv_find(kv, sec, "combination");
    if (!between == !comb) {
      status = jn_kv_fail(kv, between ? between : e,
                          between ? "give between or combination, not both"
                                  : "[%s] has no key 'between' (two mass names, or a mass name "
                                    "and 'ground') or 'combination' (coefficients and masses)",
                          sec);
      break;
    }
    int nterms = 0, track = JN_TRACK_LEFT;
    double rcoef = 0.0;
    jn_law law = {0};
    if (between) {
      between->used = 1;
      status = parse_between(kv, between, mass_coord, coord, coef, &nterms, &rcoef, &track);
    } else {
      comb->used = 1;
      status = parse_combination(kv, comb, mass_coord, n, coord, coef, &nterms);
    }
    if (status) break;
    for (int p = 1; p <= JN_SPRING_MAX_DEGREE && status == JN_OK; p++) {
      char key[4];
      snprintf(key, sizeof key, "k%d", p);
      status = jn_kv_number(kv, sec, key, -HUGE_VAL, HUGE_VAL, 0, 0.0, &law.k[p]);
    }
    if (status == JN_OK) status = jn_kv_stops(kv, sec, 1, &law);
    if (status == JN_OK) status = jn_kv_damper(kv, sec, "damper", 1, "none", &law);
    /* a semi-active damper's reference velocity is the element's row 1 */
    int rcoord[8], rn = 0;
    double rcf[8];
    coord_lookup look = {kv, mass_coord};
    if (status == JN_OK && jn_law_semiactive_ref(&law))
      status = jn_kv_reference(kv, sec, coord_of, &look, 8, rcoord, rcf, &rn);
    const int nt[2] = {nterms, rn}, *co[2] = {coord, rcoord};
    const double *cf[2] = {coef, rcf};
    if (status == JN_OK)
      status = jn_mech_add_element_rows(mech, sec + 8, rn ? 2 : 1, nt, co, cf, &law);
    if (status == JN_OK && rcoef != 0)
      status = jn_mech_set_element_road(mech, n_el, rcoef, track, 0.0);
    if (status == JN_OK) status = jn_kv_hybrid(kv, sec, mech, n_el);
    n_el++;
  }
  if (status == JN_OK && n_el == 0)
    status = jn_fail(kv->ctx, JN_ERR_INPUT, "a network needs at least one [element.NAME] section");
  if (status == JN_OK) status = jn_kv_check_unused(kv, net_known);

cleanup:
  jn_dealloc(kv->ctx, coord);
  jn_dealloc(kv->ctx, coef);
  jn_dealloc(kv->ctx, mass_coord);
  jn_dealloc(kv->ctx, mass_entry);
  if (status != JN_OK) {
    jn_mech_free(mech);
    return status;
  }
  *out = mech;
  return JN_OK;
}

const jn_model_kind jn_type_network = {"network", net_build, net_known, NULL};
