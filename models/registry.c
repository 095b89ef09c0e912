/* Model resolution: a preset name or a file path, then --set overrides, dispatched on
 * [model] type to the builder of that type, optionally linearised. Presets are INI texts, so
 * they go through the same parser and checks as users' files, and `jounce show` writes back
 * exactly the entries the builder used. */
#include "models/builders.h"
#include "models/kernel.h"

#include <math.h>

#include "jounce/outputs.h"
#include "jounce/road.h"
#include <stdlib.h>
#include <string.h>

struct jn_model {
  jn_ctx *ctx;
  char *name;
  const jn_model_kind *type;
  jn_kv kv;
  jn_mech *mech;
  unsigned flags;
  /* the [road] section: its profiles (values of the kv, in the file's order), the speed */
  const char **road_specs;
  int n_road_specs;
  double road_speed;
  jn_road *road;
};

typedef struct {
  const char *name, *summary, *ini;
} preset;

#define QC_COMMON                                                                                  \
  "[model]\ntype = quarter-car\n\n[body]\nmass = 592.25\n\n[wheel]\nmass = 108.5\n\n"              \
  "[tyre]\nstiffness = 258000\n\n"

/* The full car, Table 1; springs and the piecewise dampers as assumed in the design notes. */
#define FC_BODY                                                                                    \
  "[model]\ntype = full-car\n\n[body]\nmass = 2369\npitch_inertia = 4108\nroll_inertia = 938\n\n"  \
  "[geometry]\nl1 = 1.459\nl2 = 1.486\nd1 = 0.868\nd2 = 0.837\n\n"
#define FC_FRONT "[front]\nunsprung_mass = 77\nk1 = 55000\nk3 = 1.0e6\nk5 = 0\nk7 = 1.0e10\n"
#define FC_REAR "\n[rear]\nunsprung_mass = 108.5\nk1 = 60000\nk3 = 1.2e6\nk5 = 0\nk7 = 1.2e10\n"
#define FC_TYRE "\n[tyre]\nstiffness = 258000\ncontact = bilateral\n"

static const preset presets[] = {
    {"quarter-car-linear", "quarter car, Table 2, linear spring, linear damper 2000 N s/m",
     QC_COMMON "[spring]\nlaw = linear\nk1 = 55000\n\n[damper]\nlaw = linear\nc = 2000\n"},
    {"quarter-car-pwl",
     "quarter car, Table 2, linear spring, piecewise-linear damper 1000 / 3000 N s/m",
     QC_COMMON "[spring]\nlaw = linear\nk1 = 55000\n\n[damper]\nlaw = piecewise-linear\n"
               "c1_compression = 1000\nc1_rebound = 3000\n"},
    {"quarter-car-pwc", "quarter car, cubic spring 55000 U + 5.5e6 U^3, piecewise-cubic damper",
     QC_COMMON "[spring]\nlaw = cubic\nk1 = 55000\nk3 = 5.5e6\n\n[damper]\nlaw = piecewise-cubic\n"
               "c1_compression = 1000\nc3_compression = 4000\nc1_rebound = 3000\n"
               "c3_rebound = 12000\n"},
    {"full-car", "full car, Table 1, 7th-degree springs, linear dampers 700 / 900 N s/m",
     FC_BODY FC_FRONT "damper = linear\nc = 700\n" FC_REAR "damper = linear\nc = 900\n" FC_TYRE},
    {"full-car-pwl",
     "full car, piecewise-linear dampers front 700 / 2100, rear 900 / 2700 N s/m (16 branches)",
     FC_BODY FC_FRONT
     "damper = piecewise-linear\nc1_compression = 700\nc1_rebound = 2100\n" FC_REAR
     "damper = piecewise-linear\nc1_compression = 900\nc1_rebound = 2700\n" FC_TYRE},
    {"full-car-pwc", "full car, piecewise-cubic dampers (16 branches)",
     FC_BODY FC_FRONT "damper = piecewise-cubic\nc1_compression = 700\nc3_compression = 2800\n"
                      "c1_rebound = 2100\nc3_rebound = 8400\n" FC_REAR
                      "damper = piecewise-cubic\nc1_compression = 900\nc3_compression = 3600\n"
                      "c1_rebound = 2700\nc3_rebound = 10800\n" FC_TYRE},
};

static const jn_model_kind *const types[] = {&jn_type_quarter_car, &jn_type_full_car,
                                             &jn_type_network};

int jn_model_n_presets(void) { return (int)(sizeof presets / sizeof presets[0]); }
const char *jn_model_preset_name(int i) { return presets[i].name; }
const char *jn_model_preset_summary(int i) { return presets[i].summary; }

void jn_model_free(jn_model *model) {
  if (!model) return;
  jn_ctx *ctx = model->ctx;
  jn_kv_free(&model->kv);
  jn_mech_free(model->mech);
  jn_road_free(model->road);
  jn_dealloc(ctx, (void *)model->road_specs);
  jn_dealloc(ctx, model->name);
  jn_dealloc(ctx, model);
}

/* The [road] section, read before the type's builder so that its keys count as used: `speed`
 * (m/s or kmh) and any number of keys named profile, profile2, profile_left, ... each one
 * --road SPEC, applied in the file's order. */
static int road_read(jn_model *model) {
  jn_kv *kv = &model->kv;
  int first = jn_kv_section_first(kv, "road");
  if (first < 0) return JN_OK;
  model->road_specs = jn_calloc(model->ctx, (size_t)kv->n, sizeof *model->road_specs);
  if (!model->road_specs) return JN_ERR_NOMEM;
  for (int i = first; i < kv->n; i++) {
    jn_kv_entry *e = &kv->e[i];
    if (strcmp(e->section, "road") != 0) continue;
    if (strcmp(e->key, "speed") == 0) {
      if (jn_parse_speed(e->value, &model->road_speed) != JN_OK || !(model->road_speed >= 0))
        return jn_kv_fail(kv, e, "'%s': expected a speed >= 0 in m/s, or with kmh", e->value);
    } else if (strncmp(e->key, "profile", 7) == 0) {
      model->road_specs[model->n_road_specs++] = e->value;
    } else {
      return jn_kv_fail(kv, e,
                        "unknown key; allowed here: speed (m/s, or kmh), profile, profile2, ... "
                        "(each a --road SPEC: KIND:KEY=VALUE,...)");
    }
    e->used = 1;
  }
  if (model->n_road_specs == 0)
    return jn_kv_fail(kv, &kv->e[first], "[road] has no profile (profile = KIND:KEY=VALUE,...)");
  return JN_OK;
}

/* The road of [road] under the model's road elements; messages name the file and line. */
static int road_attach(jn_model *model) {
  jn_kv *kv = &model->kv;
  int status;
  if (model->n_road_specs == 0) return JN_OK;
  if ((status = jn_road_create(model->ctx, &model->road)) != JN_OK) return status;
  for (int i = 0; i < model->n_road_specs; i++)
    if ((status = jn_road_add(model->road, model->road_specs[i])) != JN_OK) {
      char msg[512];
      snprintf(msg, sizeof msg, "%s", jn_ctx_errmsg(model->ctx));
      for (int k = 0; k < kv->n; k++) /* the entry of this spec */
        if (kv->e[k].value == model->road_specs[i]) return jn_kv_fail(kv, &kv->e[k], "%s", msg);
      return status;
    }
  if ((status = jn_road_set_motion(model->road, model->road_speed, 0.0)) != JN_OK) {
    char msg[512];
    snprintf(msg, sizeof msg, "%s", jn_ctx_errmsg(model->ctx));
    jn_kv_entry *e = jn_kv_find(kv, "road", "speed");
    return jn_kv_fail(kv, e ? e : &kv->e[jn_kv_section_first(kv, "road")], "%s%s", msg,
                      e ? "" : " (road.speed is missing)");
  }
  if (jn_mech_n_road_elements(model->mech) == 0)
    return jn_kv_fail(kv, &kv->e[jn_kv_section_first(kv, "road")],
                      "[road]: the model has no element on the road (a network says between = "
                      "MASS road)");
  jn_mech_set_road(model->mech, model->road);
  return JN_OK;
}

/* The common path: `text` is INI text named `source`, or NULL to read the preset or file
 * `name`; then the overrides, the type's builder and the optional linearisation. */
static int load(jn_ctx *ctx, const char *name, const char *text, const char *const *sets,
                int n_sets, unsigned flags, jn_model **out) {
  int status = JN_OK;
  jn_model *model = NULL;
  *out = NULL;
  if (!name || !*name) return jn_fail(ctx, JN_ERR_INPUT, "no model given (--model NAME|FILE.ini)");
  model = jn_calloc(ctx, 1, sizeof *model);
  if (!model) return JN_ERR_NOMEM;
  model->ctx = ctx;
  model->flags = flags;
  jn_kv_init(&model->kv, ctx);
  if (!(model->name = jn_strdup(ctx, name))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  const preset *p = NULL;
  for (int i = 0; !text && i < jn_model_n_presets(); i++)
    if (strcmp(presets[i].name, name) == 0) p = &presets[i];
  if (text) {
    status = jn_kv_parse(&model->kv, text, name);
  } else if (p) {
    char source[96];
    snprintf(source, sizeof source, "preset:%s", p->name);
    status = jn_kv_parse(&model->kv, p->ini, source);
  } else if (strchr(name, '/') || strchr(name, '.')) {
    status = jn_kv_parse_file(&model->kv, name);
  } else {
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "unknown model '%s': not a preset (`jounce models` lists them) and not a "
                     "file path (a model file ends in .ini)",
                     name);
  }
  for (int i = 0; status == JN_OK && i < n_sets; i++)
    status = jn_kv_set(&model->kv, sets[i]);
  if (status != JN_OK) goto cleanup;
  const char *type;
  if ((status =
           jn_kv_word(&model->kv, "model", "type", "quarter-car|full-car|network", NULL, &type)))
    goto cleanup;
  for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
    if (strcmp(types[i]->type, type) == 0) model->type = types[i];
  if ((status = road_read(model)) || (status = model->type->build(&model->kv, &model->mech)) ||
      (status = road_attach(model)))
    goto cleanup;
  if (flags & JN_MODEL_LINEARIZED) {
    jn_mech *lin = NULL;
    if ((status = jn_mech_linearize(ctx, model->mech, &lin))) goto cleanup;
    jn_mech_free(model->mech);
    model->mech = lin;
  }
  *out = model;
  return JN_OK;

cleanup:
  jn_model_free(model);
  return status;
}

int jn_model_load(jn_ctx *ctx, const char *name, const char *const *sets, int n_sets,
                  unsigned flags, jn_model **out) {
  return load(ctx, name, NULL, sets, n_sets, flags, out);
}

int jn_model_load_text(jn_ctx *ctx, const char *text, const char *source, const char *const *sets,
                       int n_sets, unsigned flags, jn_model **out) {
  *out = NULL;
  if (!text) return jn_fail(ctx, JN_ERR_INPUT, "no model text given");
  return load(ctx, source ? source : "text", text, sets, n_sets, flags, out);
}

const char *jn_model_name(const jn_model *model) { return model->name; }
const char *jn_model_type(const jn_model *model) { return model->type->type; }
const jn_mech *jn_model_mech(const jn_model *model) { return model->mech; }
int jn_model_n_road_profiles(const jn_model *model) { return model->n_road_specs; }
const char *jn_model_road_profile(const jn_model *model, int i) {
  return i >= 0 && i < model->n_road_specs ? model->road_specs[i] : NULL;
}
double jn_model_road_speed(const jn_model *model) { return model->road_speed; }

void jn_model_gravity(const jn_model *model, double *g) {
  for (int i = 0; i < jn_mech_ndof(model->mech); i++)
    g[i] = jn_model_coord_unit(model, i) == JN_UNIT_LENGTH ? JN_GRAVITY : 0.0;
}

int jn_model_body_point(const jn_model *model, double x, double y, double *row) {
  int n = jn_mech_ndof(model->mech);
  for (int i = 0; i < n; i++)
    row[i] = 0.0;
  row[0] = 1.0;
  if (strcmp(model->type->type, "full-car") == 0) {
    /* a point x ahead of and y left of the centre of gravity moves with z - x alpha + y beta,
     * as the corners of eq. (2.1) do (front left: x = l1, y = d1) */
    row[1] = -x;
    row[2] = y;
    return JN_OK;
  }
  if (x != 0.0 || y != 0.0)
    return jn_fail(model->ctx, JN_ERR_INPUT,
                   "a body point (%g, %g) needs a body that pitches and rolls (a full-car "
                   "model); this %s model's body is the point %s",
                   x, y, model->type->type, jn_mech_coord_name(model->mech, 0));
  return JN_OK;
}

jn_unit jn_model_coord_unit(const jn_model *model, int i) {
  return model->type->coord_unit ? model->type->coord_unit(i) : JN_UNIT_LENGTH;
}

/* Entry indices ordered by the first appearance of their section, then by their own. */
typedef struct {
  int first, i;
} ini_order;

static int cmp_order(const void *pa, const void *pb) {
  const ini_order *a = pa, *b = pb;
  if (a->first != b->first) return a->first < b->first ? -1 : 1;
  return (a->i > b->i) - (a->i < b->i);
}

int jn_model_write_ini(const jn_model *model, FILE *f) {
  const jn_kv *kv = &model->kv;
  ini_order *order = jn_alloc(model->ctx, ((size_t)kv->n + 1) * sizeof *order);
  if (!order) return JN_ERR_NOMEM;
  fprintf(f, "; jounce model, resolved from %s%s\n", model->name,
          (model->flags & JN_MODEL_LINEARIZED) ? " (the file describes the nonlinear model; "
                                                 "--linearized was given)"
                                               : "");
  for (int i = 0; i < kv->n; i++) {
    order[i].first = jn_kv_section_first(kv, kv->e[i].section);
    order[i].i = i;
  }
  qsort(order, (size_t)kv->n, sizeof *order, cmp_order); /* sections in order of appearance */
  for (int k = 0; k < kv->n; k++) {
    const jn_kv_entry *e = &kv->e[order[k].i];
    if (order[k].i == order[k].first) fprintf(f, "\n[%s]\n", e->section);
    if (e->used) fprintf(f, "%s = %s\n", e->key, e->value);
  }
  jn_dealloc(model->ctx, order);
  return ferror(f) ? JN_ERR_IO : JN_OK;
}
/* ---- element laws' keys, from the law table ---------------------------------------------
 * Every law declares its keys in its jn_law_kind (models/kernel.h); these read them, list the
 * law names and list the keys, so that a law added to the table needs nothing here. */

int jn_law_names(char *buf, size_t cap, int with_none) {
  size_t len = 0;
  buf[0] = '\0';
  for (int i = with_none ? 0 : 1; i < jn_damper_law_count(); i++) {
    int w = snprintf(buf + len, cap - len, "%s%s", len ? "|" : "", jn_damper_law_name(i));
    if (w < 0 || (size_t)w >= cap - len) return JN_ERR_INTERNAL;
    len += (size_t)w;
  }
  return JN_OK;
}

/* The index of key `name` among the first n keys of a law, or -1. */
static int key_index(const jn_law_keydef *keys, int n, const char *name) {
  for (int i = 0; i < n; i++)
    if (strcmp(keys[i].k.name, name) == 0) return i;
  return -1;
}

/* The keys of law `kind` from [section], in their order: each in its range (a missing
 * required key and one out of range name the key and the range), one that follows another
 * read only where that one is given, one that must reach another checked against it. */
static int read_law_keys(jn_kv *kv, const char *section, const jn_law_kind *kind, jn_law *law) {
  const jn_law_keydef *keys = kind->keys;
  double val[JN_LAW_MAX_KEYS];
  int given[JN_LAW_MAX_KEYS], status;
  for (int i = 0; keys && keys[i].k.name; i++) {
    const jn_law_key *k = &keys[i].k;
    if (i == JN_LAW_MAX_KEYS)
      return jn_fail(kv->ctx, JN_ERR_INTERNAL, "law %s: too many keys", kind->name);
    given[i] = 0;
    val[i] = k->dflt;
    int after = k->after ? key_index(keys, i, k->after) : -1;
    if (k->after && (after < 0 || !given[after])) continue; /* no key of the law here */
    jn_kv_entry *e = jn_kv_find(kv, section, k->name);
    double lo = !k->lo_open ? k->lo : k->lo == 0 ? JN_KV_POSITIVE : nextafter(k->lo, HUGE_VAL);
    if ((status = jn_kv_number(kv, section, k->name, lo, k->hi, k->required, k->dflt, &val[i])))
      return status;
    given[i] = e != NULL;
    int above = k->above ? key_index(keys, i, k->above) : -1;
    if (e && above >= 0 && (k->strictly ? !(val[i] > val[above]) : !(val[i] >= val[above])))
      return jn_kv_fail(kv, e, k->strictly ? "must lie beyond %s (%g)" : "must be at least %s (%g)",
                        k->above, val[above]);
    double *slot = (double *)(void *)((char *)law + keys[i].off);
    slot[0] = val[i];
    if (keys[i].both) slot[1] = val[i];
  }
  return JN_OK;
}

int jn_kv_damper(jn_kv *kv, const char *section, const char *lawkey, int with_none,
                 const char *dflt, jn_law *law) {
  char laws[512];
  const char *name;
  int status = jn_law_names(laws, sizeof laws, with_none);
  if (status != JN_OK || (status = jn_kv_word(kv, section, lawkey, laws, dflt, &name)))
    return status;
  jn_damper_law_from_name(name, &law->damper);
  law->c1[0] = law->c1[1] = law->c3[0] = law->c3[1] = 0.0;
  return read_law_keys(kv, section, jn_law_kind_get(law->damper), law);
}

/* Appends printf-formatted text at *len of buf (cap bytes), truncating at the end. */
static void append(char *buf, size_t cap, size_t *len, const char *fmt, const char *a,
                   const char *b) {
  if (*len + 1 >= cap) return;
  int w = snprintf(buf + *len, cap - *len, fmt, a, b);
  if (w > 0) *len = *len + (size_t)w < cap ? *len + (size_t)w : cap - 1;
}

const char *jn_kv_damper_known(jn_kv *kv, const char *section, const char *lawkey, int with_none,
                               const char *dflt, const char *before, const char *after, char *buf,
                               size_t cap) {
  char laws[512];
  jn_kv_entry *e = jn_kv_find(kv, section, lawkey);
  const char *chosen = e ? e->value : dflt;
  jn_damper_law id;
  size_t len = 0;
  buf[0] = '\0';
  if (before) append(buf, cap, &len, "%s%s, ", before, "");
  if (jn_law_names(laws, sizeof laws, with_none) != JN_OK) laws[0] = '\0';
  append(buf, cap, &len, "%s (%s)", lawkey, laws);
  if (chosen && jn_damper_law_from_name(chosen, &id) == JN_OK) {
    append(buf, cap, &len, ", and for %s = %s: ", lawkey, chosen);
    for (int i = 0; i < jn_damper_law_n_keys(id); i++)
      append(buf, cap, &len, "%s%s", i ? ", " : "", jn_damper_law_key(id, i)->name);
    if (jn_damper_law_n_keys(id) == 0) append(buf, cap, &len, "%s%s", "no keys", "");
  }
  append(buf, cap, &len, " (every law's keys: jounce models --laws)%s%s", after ? ", " : "",
         after ? after : "");
  return buf;
}

/* The first stop_k<p> key of [section], or NULL. */
static jn_kv_entry *stop_spring_key(jn_kv *kv, const char *section) {
  for (int p = 1; p <= JN_SPRING_MAX_DEGREE; p++) {
    char key[16];
    snprintf(key, sizeof key, "stop_k%d", p);
    jn_kv_entry *e = jn_kv_find(kv, section, key);
    if (e) return e;
  }
  return NULL;
}

int jn_kv_has_stop_spring(jn_kv *kv, const char *section) {
  return stop_spring_key(kv, section) != NULL;
}

int jn_kv_stops(jn_kv *kv, const char *section, int rigid_here, jn_law *law) {
  static const char *const gap[2] = {"gap_compression", "gap_rebound"};
  jn_kv_entry *gap_key = jn_kv_find(kv, section, gap[0]), *spring = stop_spring_key(kv, section);
  jn_kv_entry *rigid = rigid_here ? jn_kv_find(kv, section, "restitution") : NULL;
  int status;
  if (!gap_key) gap_key = jn_kv_find(kv, section, gap[1]);
  if (!spring) {
    if (!gap_key || rigid) return JN_OK; /* no stop, or a rigid one (models/hybrid_keys.c) */
    return jn_kv_fail(kv, gap_key,
                      rigid_here ? "a stop needs a stop spring (stop_k1, stop_k3, ... > 0), or "
                                   "restitution for a rigid stop"
                                 : "a stop needs a stop spring (stop_k1, stop_k3, ... > 0)");
  }
  if (rigid)
    return jn_kv_fail(kv, rigid,
                      "a stop is compliant (stop_k1 .. stop_k9) or rigid (restitution), not both");
  if (!gap_key)
    return jn_kv_fail(kv, spring, "a stop spring needs gap_compression and/or gap_rebound");
  for (int b = 0; b < 2; b++)
    if ((status =
             jn_kv_number(kv, section, gap[b], JN_KV_POSITIVE, HUGE_VAL, 0, 0.0, &law->gap[b])))
      return status;
  int any = 0;
  for (int p = 1; p <= JN_SPRING_MAX_DEGREE; p++) {
    char key[16];
    snprintf(key, sizeof key, "stop_k%d", p);
    if ((status = jn_kv_number(kv, section, key, 0, HUGE_VAL, 0, 0.0, &law->stop_k[p])))
      return status;
    any |= law->stop_k[p] != 0;
  }
  if (!any) return jn_kv_fail(kv, spring, "a stop needs a stop spring (stop_k1, stop_k3, ... > 0)");
  return JN_OK;
}

int jn_kv_contact(jn_kv *kv, int *unilateral, double *g) {
  const char *contact;
  int status = jn_kv_word(kv, "tyre", "contact", "bilateral|unilateral", "bilateral", &contact);
  if (status != JN_OK) return status;
  *unilateral = strcmp(contact, "unilateral") == 0;
  *g = 9.81;
  if (!*unilateral) return JN_OK;
  /* the default gravity joins the model's keys, so that jounce show prints what was used */
  if (!jn_kv_find(kv, "tyre", "gravity") && (status = jn_kv_set(kv, "tyre.gravity=9.81")))
    return status;
  return jn_kv_number(kv, "tyre", "gravity", JN_KV_POSITIVE, HUGE_VAL, 0, 9.81, g);
}
