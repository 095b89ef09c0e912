/* Output quantities of the mechanical form (jounce/outputs.h): the parser of the output list,
 * the static loads of the tyres from the linear statics, and the evaluation at a point, which
 * goes through the element kernel with the road's shift exactly as the flow does, so that an
 * acceleration column is the flow's right-hand side and not a difference quotient of the
 * trajectory. */
#include "jounce/outputs.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/dense.h"
#include "jounce/road.h"
#include "jounce/sim.h"
#include "models/hybrid.h"
#include "models/kernel.h"
#include "models/slide.h"

/* Coordinates whose linear statics are solved (a dense LU, n^3 / 3 operations: 3e8 at this
 * size, a fraction of a second); loads of bigger models are refused. */
#define STATICS_MAX_DOF 1000

enum { Q_ACC, Q_U, Q_V, Q_F, Q_LOAD, Q_ROAD, Q_KIND };

typedef struct {
  int what, index;
  char *name;
} quantity;

struct jn_outputs {
  jn_ctx *ctx;
  const jn_mech *m;
  int n, cap;
  quantity *q;
  double *static_load; /* ne */
  double *work;        /* 2 ne shift + ne U + ne V + n accelerations + the constraint forces */
  int need_acc, need_uv;
};

/* An element is a tyre when it rides on the road or can leave what it stands on. */
static int is_tyre(const jn_mech *m, int e) {
  return jn_mech_element_road(m, e, NULL, NULL, NULL) || jn_mech_element_law(m, e)->contact;
}

static int add(jn_outputs *o, int what, int index, const char *prefix, const char *base,
               const char *suffix) {
  for (int i = 0; i < o->n; i++) /* "U,all" names U_* twice: keep the first */
    if (o->q[i].what == what && o->q[i].index == index) return JN_OK;
  if (o->n == o->cap) {
    int nc = o->cap ? 2 * o->cap : 16;
    quantity *nq = jn_realloc(o->ctx, o->q, (size_t)nc * sizeof *nq);
    if (!nq) return JN_ERR_NOMEM;
    o->q = nq;
    o->cap = nc;
  }
  size_t len = strlen(prefix) + strlen(base) + strlen(suffix) + 1;
  char *name = jn_alloc(o->ctx, len);
  if (!name) return JN_ERR_NOMEM;
  snprintf(name, len, "%s%s%s", prefix, base, suffix);
  o->q[o->n].what = what;
  o->q[o->n].index = index;
  o->q[o->n++].name = name;
  return JN_OK;
}

static int add_element(jn_outputs *o, int what, int e) {
  static const char *const prefix[] = {
      [Q_U] = "U_", [Q_V] = "V_", [Q_F] = "F_", [Q_LOAD] = "load_", [Q_ROAD] = "r_"};
  return add(o, what, e, prefix[what], jn_mech_element_name(o->m, e), "");
}

/* Every element of `what` that it applies to (loads: tyres; road heights: road elements). */
static int add_group(jn_outputs *o, int what) {
  const jn_mech *m = o->m;
  int status = JN_OK;
  if (what == Q_ACC) {
    for (int i = 0; i < jn_mech_ndof(m) && status == JN_OK; i++)
      status = add(o, Q_ACC, i, "", jn_mech_coord_name(m, i), "_ddot");
    return status;
  }
  for (int e = 0; e < jn_mech_n_elements(m) && status == JN_OK; e++) {
    if (what == Q_LOAD && !is_tyre(m, e)) continue;
    if (what == Q_ROAD && !jn_mech_element_road(m, e, NULL, NULL, NULL)) continue;
    status = add_element(o, what, e);
  }
  return status;
}

static int find_element(const jn_mech *m, const char *name) {
  for (int e = 0; e < jn_mech_n_elements(m); e++)
    if (strcmp(jn_mech_element_name(m, e), name) == 0) return e;
  return -1;
}

/* One item of the list: a group or one quantity. */
static int parse_item(jn_outputs *o, const char *item) {
  static const struct {
    const char *name;
    int what;
  } groups[] = {{"accel", Q_ACC}, {"U", Q_U},       {"V", Q_V},
                {"F", Q_F},       {"load", Q_LOAD}, {"road", Q_ROAD}};
  static const struct {
    const char *prefix;
    int what;
  } per[] = {{"U_", Q_U}, {"V_", Q_V}, {"F_", Q_F}, {"load_", Q_LOAD}, {"r_", Q_ROAD}};
  const jn_mech *m = o->m;
  int status = JN_OK;
  if (strcmp(item, "kind") == 0) return add(o, Q_KIND, 0, "kind", "", "");
  if (strcmp(item, "all") == 0) {
    for (size_t g = 0; g < sizeof groups / sizeof *groups && status == JN_OK; g++)
      status = add_group(o, groups[g].what);
    return status == JN_OK ? add(o, Q_KIND, 0, "kind", "", "") : status;
  }
  for (size_t g = 0; g < sizeof groups / sizeof *groups; g++)
    if (strcmp(item, groups[g].name) == 0) return add_group(o, groups[g].what);
  size_t len = strlen(item);
  if (len > 5 && strcmp(item + len - 5, "_ddot") == 0)
    for (int i = 0; i < jn_mech_ndof(m); i++) {
      const char *c = jn_mech_coord_name(m, i);
      if (strlen(c) == len - 5 && strncmp(item, c, len - 5) == 0)
        return add(o, Q_ACC, i, "", c, "_ddot");
    }
  for (size_t p = 0; p < sizeof per / sizeof *per; p++) {
    size_t lp = strlen(per[p].prefix);
    if (strncmp(item, per[p].prefix, lp) != 0) continue;
    int e = find_element(m, item + lp);
    if (e < 0) continue;
    if (per[p].what == Q_LOAD && !is_tyre(m, e))
      return jn_fail(o->ctx, JN_ERR_INPUT,
                     "outputs: '%s': element %s is not a tyre (not on the road, no contact)", item,
                     item + lp);
    if (per[p].what == Q_ROAD && !jn_mech_element_road(m, e, NULL, NULL, NULL))
      return jn_fail(o->ctx, JN_ERR_INPUT, "outputs: '%s': element %s is not on the road", item,
                     item + lp);
    return add_element(o, per[p].what, e);
  }
  return jn_fail(o->ctx, JN_ERR_INPUT,
                 "outputs: '%s' is not an output (NAME_ddot, U_EL, V_EL, F_EL, load_EL, r_EL, "
                 "kind, or a group: accel, U, V, F, load, road, all; e.g. %s_ddot, U_%s)",
                 item, jn_mech_coord_name(m, 0),
                 jn_mech_n_elements(m) > 0 ? jn_mech_element_name(m, 0) : "EL");
}

/* Solves A x = b in place (A n x n column-major, destroyed; core/dense.c); JN_ERR_INPUT when a
 * pivot is negligible against the largest entry. */
static int dense_solve(jn_ctx *ctx, double *A, double *b, int n) {
  int k = jn_dense_solve(A, JN_DENSE_COL_MAJOR, n, b, 1, JN_DENSE_TOL, JN_DENSE_STRICT);
  if (k > 0)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "outputs: the static loads need a model that rests on its springs (the "
                   "linear stiffness is singular at coordinate %d)",
                   k - 1);
  return JN_OK;
}

/* The tyres' static loads: a contact's preload; otherwise -k1_e (B x)_e with x the linear
 * static deflection under gravity, K x = -M g, K = B^T diag(k1) B (gravity pulls every
 * coordinate down by g_i; the force of an element in equilibrium then carries it). */
static int static_loads(jn_outputs *o, const double *gravity) {
  const jn_mech *m = o->m;
  int n = jn_mech_ndof(m), ne = jn_mech_n_elements(m), status = JN_OK;
  if (n > STATICS_MAX_DOF)
    return jn_fail(o->ctx, JN_ERR_INPUT,
                   "outputs: tyre loads need the linear statics, solved for at most %d "
                   "coordinates (the model has %d)",
                   STATICS_MAX_DOF, n);
  double *K = jn_calloc(o->ctx, (size_t)n * (size_t)n + (size_t)n, sizeof *K);
  if (!K) return JN_ERR_NOMEM;
  double *x = K + (size_t)n * (size_t)n;
  for (int e = 0; e < ne; e++) {
    const int *c;
    const double *v;
    int len = jn_mech_element_row(m, e, &c, &v);
    double k1 = jn_mech_element_law(m, e)->k[1];
    for (int a = 0; a < len; a++)
      for (int b = 0; b < len; b++)
        K[(size_t)c[b] * (size_t)n + (size_t)c[a]] += k1 * v[a] * v[b];
  }
  for (int i = 0; i < n; i++)
    x[i] = -jn_mech_mass(m, i) * (gravity ? gravity[i] : JN_GRAVITY);
  if ((status = dense_solve(o->ctx, K, x, n)) != JN_OK) goto cleanup;
  for (int e = 0; e < ne; e++) {
    const jn_law *law = jn_mech_element_law(m, e);
    if (!is_tyre(m, e)) continue;
    o->static_load[e] = law->contact ? law->preload : -law->k[1] * jn_kernel_row_dot(m, e, x);
  }
cleanup:
  jn_dealloc(o->ctx, K);
  return status;
}

int jn_outputs_create(jn_ctx *ctx, const jn_mech *m, const char *list, const double *gravity,
                      jn_outputs **out) {
  int status = JN_OK, ne = jn_mech_n_elements(m), n = jn_mech_ndof(m);
  char *buf = NULL;
  *out = NULL;
  jn_outputs *o = jn_calloc(ctx, 1, sizeof *o);
  if (!o) return JN_ERR_NOMEM;
  o->ctx = ctx;
  o->m = m;
  o->static_load = jn_calloc(ctx, (size_t)ne + 1, sizeof *o->static_load);
  size_t ncons = 2 * (size_t)jn_mech_n_hybrid(m) + (size_t)m->nslide;
  o->work = jn_calloc(ctx, 4 * (size_t)ne + (size_t)n + ncons + 1, sizeof *o->work);
  if (!o->static_load || !o->work || (list && !(buf = jn_strdup(ctx, list)))) {
    status = JN_ERR_NOMEM;
    goto cleanup;
  }
  for (char *item = buf; item && *item;) {
    char *next = strchr(item, ',');
    if (next) *next++ = '\0';
    while (*item == ' ')
      item++;
    size_t l = strlen(item);
    while (l > 0 && item[l - 1] == ' ')
      item[--l] = '\0';
    if (*item == '\0') {
      status = jn_fail(ctx, JN_ERR_INPUT, "outputs: an empty name in the list '%s'", list);
      goto cleanup;
    }
    if ((status = parse_item(o, item)) != JN_OK) goto cleanup;
    item = next;
  }
  int need_load = 0;
  for (int i = 0; i < o->n; i++) {
    int w = o->q[i].what;
    need_load |= w == Q_LOAD;
    o->need_acc |= w == Q_ACC;
    o->need_uv |= w == Q_U || w == Q_V || w == Q_F || w == Q_LOAD;
  }
  if (need_load && (status = static_loads(o, gravity)) != JN_OK) goto cleanup;
  *out = o;
  o = NULL;
cleanup:
  jn_dealloc(ctx, buf);
  jn_outputs_free(o);
  return status;
}

void jn_outputs_free(jn_outputs *o) {
  if (!o) return;
  for (int i = 0; i < o->n; i++)
    jn_dealloc(o->ctx, o->q[i].name);
  jn_dealloc(o->ctx, o->q);
  jn_dealloc(o->ctx, o->static_load);
  jn_dealloc(o->ctx, o->work);
  jn_dealloc(o->ctx, o);
}

int jn_outputs_n(const jn_outputs *o) { return o->n; }
const char *jn_outputs_name(const jn_outputs *o, int i) {
  return i >= 0 && i < o->n ? o->q[i].name : NULL;
}
int jn_outputs_is_kind(const jn_outputs *o, int i) {
  return i >= 0 && i < o->n && o->q[i].what == Q_KIND;
}
double jn_outputs_static_load(const jn_outputs *o, int e) {
  return e >= 0 && e < jn_mech_n_elements(o->m) ? o->static_load[e] : NAN;
}

/* Element e's whole force, with the constraint forces where the model has constraints. */
static double element_force(const jn_outputs *o, int e, const jn_bits *bits, double U, double V,
                            const double *y, int cons, const double *lam, const double *force) {
  const jn_mech *m = o->m;
  return jn_element_force_total(m, e, bits, U, V, y, cons ? lam + jn_mech_n_hybrid(m) : NULL,
                                cons ? force : NULL);
}

void jn_outputs_eval(jn_outputs *o, double t, const double *y, const jn_bits *bits, int kind,
                     double *vals) {
  const jn_mech *m = o->m;
  int ne = jn_mech_n_elements(m);
  double *sh = o->work, *U = sh + 2 * ne, *V = U + ne, *acc = V + ne;
  /* sliding dampers, held stops and stuck friction (models/constraint.c): their forces come
   * with the accelerations, solved together as the automaton does (models/hybrid.c) */
  int nh = jn_mech_n_hybrid(m);
  int cons = (m->nslide || nh) && m->ng + 2 * nh <= JN_BRANCH_MAX_BITS;
  double *lam = acc + jn_mech_ndof(m), *force = lam + nh + m->nslide;
  if (o->need_acc || cons)
    jn_mech_accel_at(m, t, y, bits, sh, acc); /* leaves the road's shift in sh */
  else
    jn_mech_road_shift(m, t, sh); /* zero without a road */
  if (cons) jn_hybrid_constrain(m, t, y, bits, acc, NULL, lam, force);
  if (o->need_uv)
    for (int e = 0; e < ne; e++) {
      jn_kernel_uv_of(m, e, y, &U[e], &V[e]);
      U[e] += sh[e], V[e] += sh[ne + e];
    }
  for (int i = 0; i < o->n; i++) {
    int e = o->q[i].index;
    switch (o->q[i].what) {
    case Q_ACC: vals[i] = acc[e]; break;
    case Q_U: vals[i] = U[e]; break;
    case Q_V: vals[i] = V[e]; break;
    case Q_F: vals[i] = element_force(o, e, bits, U[e], V[e], y, cons, lam, force); break;
    case Q_LOAD:
      vals[i] = o->static_load[e] - element_force(o, e, bits, U[e], V[e], y, cons, lam, force);
      break;
    case Q_ROAD: {
      double coef, off, r = 0.0, rdot;
      int track;
      jn_mech_element_road(m, e, &coef, &track, &off);
      if (jn_mech_road(m)) jn_road_at(jn_mech_road(m), track, off, t, &r, &rdot);
      vals[i] = r;
      break;
    }
    default: vals[i] = kind == JN_OUT_EVENT; break;
    }
  }
}
