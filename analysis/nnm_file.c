/* The reader of NNM coefficient tables (JSON, design notes' form). cJSON parses; every field
 * is then checked here — types, integer exponents with 1 <= p + q <= order, finite
 * coefficients, unique slave names, bounded sizes — so that nothing malformed reaches the
 * evaluation, and each message names the path of the offending field. */
#include "jounce/nnm_file.h"
#include "core/readfile.h"
#include "jounce/limits.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

typedef struct {
  char *name;
  int nx, ny;
  int *px, *qx, *py, *qy;
  double *ax, *ay;
} slave;

typedef struct {
  int branch, nnm, order, n_slaves;
  char *master;
  double freq_hz;
  slave *slaves;
} entry;

struct jn_nnm_file {
  jn_ctx *ctx;
  int n;
  entry *e;
};

static void free_entry(jn_ctx *ctx, entry *en) {
  for (int s = 0; s < en->n_slaves; s++) {
    slave *sl = &en->slaves[s];
    jn_dealloc(ctx, sl->name);
    jn_dealloc(ctx, sl->px);
    jn_dealloc(ctx, sl->qx);
    jn_dealloc(ctx, sl->py);
    jn_dealloc(ctx, sl->qy);
    jn_dealloc(ctx, sl->ax);
    jn_dealloc(ctx, sl->ay);
  }
  jn_dealloc(ctx, en->slaves);
  jn_dealloc(ctx, en->master);
}

void jn_nnm_file_free(jn_nnm_file *t) {
  if (!t) return;
  for (int i = 0; i < t->n; i++)
    free_entry(t->ctx, &t->e[i]);
  jn_dealloc(t->ctx, t->e);
  jn_dealloc(t->ctx, t);
}

/* An integer field in [lo, hi]. */
static int get_int(jn_ctx *ctx, const cJSON *obj, const char *key, int lo, int hi, int *out,
                   const char *src, const char *path) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
  if (!cJSON_IsNumber(v) || v->valuedouble != floor(v->valuedouble) || v->valuedouble < lo ||
      v->valuedouble > hi)
    return jn_fail(ctx, JN_ERR_INPUT, "%s: %s%s: needs an integer %d .. %d", src, path, key, lo,
                   hi);
  *out = (int)v->valuedouble;
  return JN_OK;
}

/* A list of [p, q, a] terms. */
static int get_terms(jn_ctx *ctx, const cJSON *arr, int order, int *n, int **p, int **q, double **a,
                     const char *src, const char *path) {
  if (!cJSON_IsArray(arr))
    return jn_fail(ctx, JN_ERR_INPUT, "%s: %s: needs an array of [p, q, coefficient]", src, path);
  int len = cJSON_GetArraySize(arr);
  if (len > JN_NNM_FILE_MAX_TERMS)
    return jn_fail(ctx, JN_ERR_INPUT, "%s: %s: %d terms, at most %d", src, path, len,
                   JN_NNM_FILE_MAX_TERMS);
  *p = jn_calloc(ctx, (size_t)len + 1, sizeof **p);
  *q = jn_calloc(ctx, (size_t)len + 1, sizeof **q);
  *a = jn_calloc(ctx, (size_t)len + 1, sizeof **a);
  if (!*p || !*q || !*a) return JN_ERR_NOMEM;
  int k = 0;
  const cJSON *term;
  cJSON_ArrayForEach(term, arr) {
    const cJSON *e0 = cJSON_GetArrayItem(term, 0), *e1 = cJSON_GetArrayItem(term, 1);
    const cJSON *e2 = cJSON_GetArrayItem(term, 2);
    if (!cJSON_IsArray(term) || cJSON_GetArraySize(term) != 3 || !cJSON_IsNumber(e0) ||
        !cJSON_IsNumber(e1) || !cJSON_IsNumber(e2) || e0->valuedouble != floor(e0->valuedouble) ||
        e1->valuedouble != floor(e1->valuedouble) || e0->valuedouble < 0 || e1->valuedouble < 0 ||
        e0->valuedouble + e1->valuedouble < 1 || e0->valuedouble + e1->valuedouble > order ||
        !isfinite(e2->valuedouble))
      return jn_fail(ctx, JN_ERR_INPUT,
                     "%s: %s[%d]: needs [p, q, a] with integers p, q >= 0, 1 <= p + q <= order "
                     "%d and a finite",
                     src, path, k, order);
    (*p)[k] = (int)e0->valuedouble;
    (*q)[k] = (int)e1->valuedouble;
    (*a)[k] = e2->valuedouble;
    k++;
  }
  *n = k;
  return JN_OK;
}

static int parse_entry(jn_ctx *ctx, const cJSON *o, entry *en, const char *src, const char *at) {
  int status;
  char path[160];
  memset(en, 0, sizeof *en);
  if (!cJSON_IsObject(o)) return jn_fail(ctx, JN_ERR_INPUT, "%s: %s: needs an object", src, at);
  if ((status = get_int(ctx, o, "branch", 0, 1 << 30, &en->branch, src, at)) ||
      (status = get_int(ctx, o, "nnm", 1, 1 << 20, &en->nnm, src, at)) ||
      (status = get_int(ctx, o, "order", 1, JN_NNM_MAX_ORDER, &en->order, src, at)))
    return status;
  const cJSON *master = cJSON_GetObjectItemCaseSensitive(o, "master");
  const cJSON *freq = cJSON_GetObjectItemCaseSensitive(o, "frequency_hz");
  const cJSON *slaves = cJSON_GetObjectItemCaseSensitive(o, "slaves");
  if (!cJSON_IsString(master) || !master->valuestring[0] || strlen(master->valuestring) > 63)
    return jn_fail(ctx, JN_ERR_INPUT, "%s: %smaster: needs a coordinate name", src, at);
  if (!cJSON_IsNumber(freq) || !(freq->valuedouble > 0) || !isfinite(freq->valuedouble))
    return jn_fail(ctx, JN_ERR_INPUT, "%s: %sfrequency_hz: needs a positive number", src, at);
  if (!cJSON_IsArray(slaves) || cJSON_GetArraySize(slaves) > JN_NNM_FILE_MAX_SLAVES)
    return jn_fail(ctx, JN_ERR_INPUT, "%s: %sslaves: needs an array (at most %d)", src, at,
                   JN_NNM_FILE_MAX_SLAVES);
  en->freq_hz = freq->valuedouble;
  if (!(en->master = jn_strdup(ctx, master->valuestring))) return JN_ERR_NOMEM;
  int ns = cJSON_GetArraySize(slaves);
  if (!(en->slaves = jn_calloc(ctx, (size_t)ns + 1, sizeof *en->slaves))) return JN_ERR_NOMEM;
  const cJSON *so;
  cJSON_ArrayForEach(so, slaves) {
    slave *sl = &en->slaves[en->n_slaves++];
    int s = en->n_slaves - 1;
    const cJSON *name = cJSON_GetObjectItemCaseSensitive(so, "name");
    if (!cJSON_IsObject(so) || !cJSON_IsString(name) || !name->valuestring[0] ||
        strlen(name->valuestring) > 63)
      return jn_fail(ctx, JN_ERR_INPUT, "%s: %sslaves[%d]: needs an object with a name", src, at,
                     s);
    if (strcmp(name->valuestring, en->master) == 0)
      return jn_fail(ctx, JN_ERR_INPUT, "%s: %sslaves[%d]: the master cannot be a slave", src, at,
                     s);
    for (int k = 0; k < s; k++)
      if (strcmp(en->slaves[k].name, name->valuestring) == 0)
        return jn_fail(ctx, JN_ERR_INPUT, "%s: %sslaves[%d]: slave %s given twice", src, at, s,
                       name->valuestring);
    if (!(sl->name = jn_strdup(ctx, name->valuestring))) return JN_ERR_NOMEM;
    snprintf(path, sizeof path, "%sslaves[%d].X", at, s);
    if ((status = get_terms(ctx, cJSON_GetObjectItemCaseSensitive(so, "X"), en->order, &sl->nx,
                            &sl->px, &sl->qx, &sl->ax, src, path)))
      return status;
    snprintf(path, sizeof path, "%sslaves[%d].Y", at, s);
    if ((status = get_terms(ctx, cJSON_GetObjectItemCaseSensitive(so, "Y"), en->order, &sl->ny,
                            &sl->py, &sl->qy, &sl->ay, src, path)))
      return status;
  }
  return JN_OK;
}

int jn_nnm_file_parse(jn_ctx *ctx, const char *text, size_t len, const char *source,
                      jn_nnm_file **out) {
  int status = JN_OK;
  jn_nnm_file *t = NULL;
  cJSON *root = NULL;
  *out = NULL;
  if (!(root = cJSON_ParseWithLength(text, len))) {
    const char *where = cJSON_GetErrorPtr();
    long off = where && where >= text && where <= text + len ? (long)(where - text) : -1;
    return jn_fail(ctx, JN_ERR_INPUT, "%s: not valid JSON (near byte %ld)", source, off);
  }
  if (!(t = jn_calloc(ctx, 1, sizeof *t))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  t->ctx = ctx;
  const cJSON *list = cJSON_GetObjectItemCaseSensitive(root, "nnms");
  int n = list ? cJSON_GetArraySize(list) : 1;
  if (!cJSON_IsObject(root) || (list && !cJSON_IsArray(list)) || n < 1 ||
      n > JN_NNM_FILE_MAX_ENTRIES) {
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "%s: needs one NNM object or an object with an \"nnms\" array (1 .. %d)",
                     source, JN_NNM_FILE_MAX_ENTRIES);
    goto cleanup;
  }
  if (!(t->e = jn_calloc(ctx, (size_t)n, sizeof *t->e))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  for (int i = 0; i < n; i++) {
    char at[32] = "";
    if (list) snprintf(at, sizeof at, "nnms[%d].", i);
    status = parse_entry(ctx, list ? cJSON_GetArrayItem(list, i) : root, &t->e[i], source, at);
    t->n++; /* counted even when incomplete, so that jn_nnm_file_free releases it */
    if (status != JN_OK) goto cleanup;
    for (int k = 0; k < i; k++)
      if (t->e[k].branch == t->e[i].branch && t->e[k].nnm == t->e[i].nnm) {
        status = jn_fail(ctx, JN_ERR_INPUT, "%s: %s: branch %d, NNM %d given twice", source, at,
                         t->e[i].branch, t->e[i].nnm);
        goto cleanup;
      }
  }
  *out = t;
  t = NULL;

cleanup:
  if (status == JN_ERR_NOMEM && jn_ctx_status(ctx) != JN_ERR_NOMEM)
    jn_fail(ctx, JN_ERR_NOMEM, "%s: out of memory", source);
  jn_nnm_file_free(t);
  cJSON_Delete(root);
  return status;
}

int jn_nnm_file_read(jn_ctx *ctx, const char *path, jn_nnm_file **out) {
  char *text = NULL;
  size_t size = 0;
  *out = NULL;
  int status = jn_read_file(ctx, path, JN_NNM_FILE_MAX_BYTES, "an NNM file", &text, &size);
  if (status == JN_OK) status = jn_nnm_file_parse(ctx, text, size, path, out);
  jn_dealloc(ctx, text);
  return status;
}

int jn_nnm_file_count(const jn_nnm_file *t) { return t->n; }
int jn_nnm_file_branch(const jn_nnm_file *t, int i) { return t->e[i].branch; }
int jn_nnm_file_nnm(const jn_nnm_file *t, int i) { return t->e[i].nnm; }
int jn_nnm_file_order(const jn_nnm_file *t, int i) { return t->e[i].order; }
const char *jn_nnm_file_master(const jn_nnm_file *t, int i) { return t->e[i].master; }
double jn_nnm_file_frequency_hz(const jn_nnm_file *t, int i) { return t->e[i].freq_hz; }

int jn_nnm_file_find(const jn_nnm_file *t, int branch, int nnm) {
  for (int i = 0; i < t->n; i++)
    if (t->e[i].branch == branch && t->e[i].nnm == nnm) return i;
  return -1;
}

static double poly(int n, const int *p, const int *q, const double *a, double u, double v) {
  double s = 0.0;
  for (int k = 0; k < n; k++)
    s += a[k] * pow(u, p[k]) * pow(v, q[k]);
  return s;
}

static const slave *find_slave(const entry *en, const char *name) {
  for (int s = 0; s < en->n_slaves; s++)
    if (strcmp(en->slaves[s].name, name) == 0) return &en->slaves[s];
  return NULL;
}

int jn_nnm_file_slave(const jn_nnm_file *t, int i, const char *name, double u, double v, double *x,
                      double *y) {
  const slave *sl = find_slave(&t->e[i], name);
  if (!sl) return jn_fail(t->ctx, JN_ERR_INPUT, "NNM file: no slave %s", name);
  *x = poly(sl->nx, sl->px, sl->qx, sl->ax, u, v);
  *y = poly(sl->ny, sl->py, sl->qy, sl->ay, u, v);
  return JN_OK;
}

double jn_nnm_file_deviation(const jn_nnm_file *t, int i, const jn_mech *m, const double *y) {
  const entry *en = &t->e[i];
  int n = jn_mech_ndof(m), k = -1;
  double w = 2.0 * JN_PI * en->freq_hz, r2 = 0.0, s2 = 0.0;
  for (int c = 0; c < n; c++)
    if (strcmp(jn_mech_coord_name(m, c), en->master) == 0) k = c;
  if (k < 0)
    return jn_fail(t->ctx, JN_ERR_INPUT, "NNM file: master %s is no coordinate", en->master);
  for (int s = 0; s < en->n_slaves; s++) {
    int found = 0;
    for (int c = 0; c < n && !found; c++)
      found = strcmp(jn_mech_coord_name(m, c), en->slaves[s].name) == 0;
    if (!found)
      return jn_fail(t->ctx, JN_ERR_INPUT, "NNM file: slave %s is no coordinate",
                     en->slaves[s].name);
  }
  double u = y[k], v = y[n + k];
  for (int c = 0; c < n; c++) {
    s2 += y[c] * y[c] + (y[n + c] / w) * (y[n + c] / w);
    if (c == k) continue;
    const slave *sl = find_slave(en, jn_mech_coord_name(m, c));
    double X = sl ? poly(sl->nx, sl->px, sl->qx, sl->ax, u, v) : 0.0; /* absent: all zero */
    double Y = sl ? poly(sl->ny, sl->py, sl->qy, sl->ay, u, v) : 0.0;
    r2 += (y[c] - X) * (y[c] - X) + ((y[n + c] - Y) / w) * ((y[n + c] - Y) / w);
  }
  return s2 > 0 ? sqrt(r2 / s2) : 0.0;
}
