/* The per-branch manifold table as one JSON file (`jounce nnm --all-branches --json FILE`):
 * every entry is the NNM object of the design notes, so a reader that understands one NNM file
 * understands the table; the table adds which NNM numbers and branches it covers. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/settle_cli.h"
#include "jounce/limits.h"
#include "jounce/modes.h"

/* The graph's term t of state component c: the exponents over the masters, then the SI
 * coefficient; NULL where it is zero. */
static cJSON *graph_term(const void *series, int c, int t) {
  const jn_nnm *nn = series;
  int e[4], nv = 2 * jn_nnm_dim(nn);
  double v[5], coef = jn_nnm_coef(nn, c, t);
  if (coef == 0.0) return NULL;
  jn_nnm_term_exps(nn, t, e);
  for (int k = 0; k < nv; k++)
    v[k] = e[k];
  v[nv] = coef;
  return cJSON_CreateDoubleArray(v, nv + 1);
}

cJSON *settle_nnm_slaves_json(const jn_mech *m, const jn_nnm *nn) {
  int n = jn_mech_ndof(m), dim = jn_nnm_dim(nn);
  cJSON *slaves = cJSON_CreateArray();
  for (int i = 0; i < n; i++) {
    int is_master = 0;
    for (int k = 0; k < dim; k++)
      is_master |= jn_nnm_master(nn, k) == i;
    if (is_master) continue;
    cJSON_AddItemToArray(slaves, cli_json_coord_series(m, i, jn_nnm_n_terms(nn), graph_term, nn));
  }
  return slaves;
}

cJSON *settle_nnm_json(const char *model, const jn_mech *m, const jn_nnm *nn) {
  int ku = jn_nnm_master(nn, 0);
  double re, im, w = jn_nnm_omega(nn, 0);
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "model", model);
  cJSON_AddItemToObject(o, "branch", cli_bits_json(jn_nnm_branch_bits(nn), jn_mech_n_guards(m)));
  cJSON_AddNumberToObject(o, "nnm", jn_nnm_number(nn, 0));
  cJSON_AddStringToObject(o, "master", jn_mech_coord_name(m, ku));
  cJSON_AddNumberToObject(o, "order", jn_nnm_order(nn));
  cJSON_AddNumberToObject(o, "frequency_hz", w / (2 * JN_PI));
  cJSON_AddItemToObject(o, "slaves", settle_nnm_slaves_json(m, nn));
  jn_nnm_lambda(nn, 0, &re, &im);
  cJSON_AddNumberToObject(o, "omega", w);
  cJSON_AddNumberToObject(o, "lambda_re", re);
  cJSON_AddNumberToObject(o, "lambda_im", im);
  cJSON_AddNumberToObject(o, "damping_ratio", -re / w);
  return o;
}

/* The entries of one NNM number: every branch (the listed ones where n_list > 0), or its
 * error. */
static int add_table(jn_ctx *ctx, const char *model, const jn_mech *m, int nnm, int master,
                     int order, const cli_branch *list, int n_list, cJSON *out, int *n_ok) {
  jn_nnm_table *t = NULL;
  int ng = jn_mech_n_guards(m);
  if (ng > JN_TABLE_MAX_ENUM_GUARDS && n_list == 0)
    return jn_fail(ctx, JN_ERR_INPUT,
                   "--all-branches: %d guards, 2^%d branches; the whole table is written for at "
                   "most %d guards: give the branches to write with --branches B1,B2,... (each as "
                   "--branch takes it), or --branch B for one",
                   ng, ng, JN_TABLE_MAX_ENUM_GUARDS);
  int status = jn_nnm_table_create(ctx, m, nnm, master, order, &t);
  if (status != JN_OK) return status;
  int count = n_list > 0 ? n_list : jn_nnm_table_n_branches(t);
  for (int b = 0; b < count; b++) {
    const jn_nnm *nn;
    const jn_bits *bits = n_list > 0 ? list[b].bits : NULL;
    status = bits ? jn_nnm_table_get_bits(t, bits, &nn) : jn_nnm_table_get(t, b, &nn);
    if (status == JN_ERR_NOMEM) break;
    if (status == JN_OK) {
      cJSON_AddItemToArray(out, settle_nnm_json(model, m, nn));
      (*n_ok)++;
    } else {
      cJSON *e = cJSON_CreateObject();
      if (bits)
        cJSON_AddItemToObject(e, "branch", cli_bits_json(bits, ng));
      else
        cJSON_AddNumberToObject(e, "branch", b);
      cJSON_AddNumberToObject(e, "nnm", nnm);
      cJSON_AddStringToObject(e, "error", jn_ctx_errmsg(ctx));
      cJSON_AddItemToArray(out, e);
      status = JN_OK;
    }
  }
  jn_nnm_table_free(t);
  return status;
}

int settle_write_table(jn_ctx *ctx, const char *model, const jn_mech *m, int nnm, int master,
                       int order, const cli_branch *branches, int n_branches, const char *path) {
  int status = JN_OK, n_ok = 0, first = nnm, last = nnm;
  jn_modes *md = NULL;
  if (nnm == 0) { /* every NNM of branch 0's numbering */
    if ((status = jn_modes_damped(ctx, m, 0, &md)) != JN_OK) return status;
    first = 1;
    last = jn_modes_count(md);
    jn_modes_free(md);
  }
  cJSON *root = cJSON_CreateObject(), *list = cJSON_CreateArray();
  cJSON_AddStringToObject(root, "model", model);
  cJSON_AddNumberToObject(root, "order", order);
  /* 2^guards as a number: beyond 30 guards no int holds it (the tables are refused below) */
  cJSON_AddNumberToObject(root, "n_branches", ldexp(1.0, jn_mech_n_guards(m)));
  cJSON *guards = cJSON_AddArrayToObject(root, "branch_bits");
  for (int j = 0; j < jn_mech_n_guards(m); j++) { /* bit j of a branch: element, kind */
    char name[160];
    snprintf(name, sizeof name, "%s %s", jn_mech_element_name(m, jn_mech_guard_element(m, j)),
             jn_mech_guard_label(m, j));
    cJSON_AddItemToArray(guards, cJSON_CreateString(name));
  }
  for (int j = first; j <= last && status == JN_OK; j++)
    status = add_table(ctx, model, m, j, master, order, branches, n_branches, list, &n_ok);
  cJSON_AddItemToObject(root, "nnms", list);
  if (status != JN_OK) {
    cJSON_Delete(root);
    return status;
  }
  status = cli_write_json(ctx, path, root);
  if (status == JN_OK && n_ok == 0)
    status = jn_fail(ctx, JN_ERR_INPUT, "no branch has NNM %d (the table lists the errors)", nnm);
  return status;
}
