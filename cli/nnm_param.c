/* `jounce nnm --method parametrisation`: one NNM by the parametrisation method
 * (jounce/nnm_param.h): the per-degree conditioning and nearest outer resonance, the reduced
 * dynamics and, in the normal-form style, the backbone it gives; the coefficients of W and R
 * as JSON (the design-notes keys where they mean the same, plus "method", "style", "W", "R");
 * and the check order by order with the graph method's two measures, so that the two tables
 * can be read side by side. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/nnm_param_cli.h"
#include "jounce/limits.h"

static void print_summary(const nnm_param_args *a, const jn_mech *m, const jn_nnm_param *p,
                          FILE *f) {
  double re, im, w = jn_nnm_param_omega(p);
  jn_nnm_param_lambda(p, &re, &im);
  fprintf(f,
          "%s, branch %s: NNM %d lambda = %.6g %+.6gi (%.6g Hz, zeta %.4g); parametrisation, %s "
          "style, order %d, %d terms per component; z normalised by master %s (u = Re z + "
          "O(|z|^2))\n",
          a->model, a->br->name, a->nnm, re, im, w / (2 * JN_PI), -re / w,
          jn_param_style_name(jn_nnm_param_style(p)), jn_nnm_param_order(p),
          jn_nnm_param_n_terms(p), jn_mech_coord_name(m, jn_nnm_param_master(p)));
  fprintf(f, "%-7s %9s %10s   %s\n", "degree", "unknowns", "rcond",
          "nearest outer resonance |p lambda + q conj lambda - mu| / |lambda|");
  for (int d = 2; d <= jn_nnm_param_order(p); d++) {
    const jn_nnm_order_info *in = jn_nnm_param_info(p, d);
    fprintf(f, "%-7d %9d %10.3e   %d*lambda + %d*conj(lambda) ~ %slambda_%d: %.4f%s\n", d,
            in->n_unknowns, in->rcond, in->p, in->q, in->resonance_conj ? "conj " : "",
            in->resonance_nnm, in->resonance, in->warn ? "  << small divisor" : "");
  }
  if (jn_nnm_param_style(p) != JN_PARAM_NORMAL_FORM) return;
  fprintf(f, "reduced dynamics z' = z (lambda + sum_q r_q |z|^(2q)), r_q in 1/(s m^(2q)):\n");
  for (int t = 0; t < jn_nnm_param_n_terms(p); t++) {
    int e[2];
    double rr, ri;
    jn_nnm_param_term_exps(p, t, e);
    jn_nnm_param_r_coef(p, t, &rr, &ri);
    if (e[0] == e[1] + 1 && e[1] > 0 && (rr != 0.0 || ri != 0.0))
      fprintf(f, "  q = %-2d r_q = %.6e %+.6ei\n", e[1], rr, ri);
  }
}

static void warn_small_divisors(const jn_nnm_param *p) {
  for (int d = 2; d <= jn_nnm_param_order(p); d++) {
    const jn_nnm_order_info *in = jn_nnm_param_info(p, d);
    if (!in->warn) continue;
    cli_warning("degree %d: rcond %.2e, %d*lambda + %d*conj(lambda) within %.3g of the "
                "eigenvalue of mode %d: a small divisor; the series may lose accuracy from here",
                d, in->rcond, in->p, in->q, in->resonance, in->resonance_nnm);
  }
}

/* The backbone at five master amplitudes up to amax (normal-form style only). */
static int print_backbone(jn_ctx *ctx, const jn_nnm_param *p, double amax, FILE *f) {
  fprintf(f, "backbone of the normal form (frequency Im g / 2 pi, damping -Re g / |g|):\n");
  fprintf(f, "  %-10s %10s %12s %10s\n", "amp[m]", "|z|[m]", "f[Hz]", "zeta");
  for (int k = 0; k <= 5; k++) {
    jn_nnm_param_backbone_point b;
    int st = k == 0 ? jn_nnm_param_backbone(ctx, p, 0.0, &b)
                    : jn_nnm_param_backbone_at(ctx, p, amax * k / 5, &b);
    if (st == JN_ERR_SOLVER) {
      fprintf(f, "  %-10.4g (not reached: %s)\n", amax * k / 5, jn_ctx_errmsg(ctx));
      jn_ctx_clear(ctx);
      break;
    }
    if (st != JN_OK) return st;
    fprintf(f, "  %-10.4g %10.4g %12.6f %10.5f\n", b.amp, b.rho, b.frequency_hz, b.damping);
  }
  return JN_OK;
}

static cJSON *term(int p, int q, double re, double im) {
  cJSON *t = cJSON_CreateArray();
  cJSON_AddItemToArray(t, cJSON_CreateNumber(p));
  cJSON_AddItemToArray(t, cJSON_CreateNumber(q));
  cJSON_AddItemToArray(t, cJSON_CreateNumber(re));
  cJSON_AddItemToArray(t, cJSON_CreateNumber(im));
  return t;
}

static int write_json(jn_ctx *ctx, const nnm_param_args *a, const jn_mech *m,
                      const jn_nnm_param *p) {
  int n = jn_mech_ndof(m);
  double re, im, w = jn_nnm_param_omega(p);
  jn_nnm_param_lambda(p, &re, &im);
  cJSON *root = cJSON_CreateObject(), *W = cJSON_CreateArray(), *R = cJSON_CreateArray();
  cJSON_AddStringToObject(root, "model", a->model);
  cJSON_AddStringToObject(root, "method", "parametrisation");
  cJSON_AddStringToObject(root, "style", jn_param_style_name(jn_nnm_param_style(p)));
  cli_branch_json(root, a->br);
  cJSON_AddNumberToObject(root, "nnm", a->nnm);
  cJSON_AddStringToObject(root, "master", jn_mech_coord_name(m, jn_nnm_param_master(p)));
  cJSON_AddNumberToObject(root, "order", jn_nnm_param_order(p));
  cJSON_AddNumberToObject(root, "frequency_hz", w / (2 * JN_PI));
  cJSON_AddNumberToObject(root, "omega", w);
  cJSON_AddNumberToObject(root, "damping_ratio", -re / w);
  cJSON_AddNumberToObject(root, "lambda_re", re);
  cJSON_AddNumberToObject(root, "lambda_im", im);
  cJSON_AddStringToObject(root, "terms",
                          "[p, q, re, im]: the complex coefficient of z^p conj(z)^q; z in the "
                          "master's unit, its degree-1 part u = Re z; W is real (the (q, p) "
                          "term is the conjugate of the (p, q) term)");
  for (int i = 0; i < n; i++) {
    cJSON *s = cJSON_CreateObject(), *X = cJSON_CreateArray(), *Y = cJSON_CreateArray();
    cJSON_AddStringToObject(s, "name", jn_mech_coord_name(m, i));
    for (int t = 0; t < jn_nnm_param_n_terms(p); t++) {
      int e[2];
      jn_nnm_param_term_exps(p, t, e);
      for (int pass = 0; pass < 2; pass++) {
        jn_nnm_param_w_coef(p, pass ? n + i : i, t, &re, &im);
        if (re != 0.0 || im != 0.0) cJSON_AddItemToArray(pass ? Y : X, term(e[0], e[1], re, im));
      }
    }
    cJSON_AddItemToObject(s, "X", X);
    cJSON_AddItemToObject(s, "Y", Y);
    cJSON_AddItemToArray(W, s);
  }
  cJSON_AddItemToObject(root, "W", W);
  for (int t = 0; t < jn_nnm_param_n_terms(p); t++) {
    int e[2];
    jn_nnm_param_term_exps(p, t, e);
    jn_nnm_param_r_coef(p, t, &re, &im);
    if (re != 0.0 || im != 0.0) cJSON_AddItemToArray(R, term(e[0], e[1], re, im));
  }
  cJSON_AddItemToObject(root, "R", R);
  cJSON *deg = cJSON_CreateArray();
  for (int d = 2; d <= jn_nnm_param_order(p); d++) {
    cJSON_AddItemToArray(deg, cli_json_degree(d, jn_nnm_param_info(p, d)));
  }
  cJSON_AddItemToObject(root, "degrees", deg);
  return cli_write_json(ctx, a->json, root);
}

void nnm_check_heading(FILE *f, const jn_mech *m, double amp, double periods, const char *how) {
  fprintf(f,
          "\ncheck at amplitude %g: residual over |(u, v/w)| <= %g%s; drift over %g periods of the "
          "%s from u = %g, v = 0\n",
          amp, amp, how, periods,
          jn_mech_n_guards(m) > 0 ? "branch's own smooth flow (the model is piecewise)"
                                  : "full model",
          amp);
}

void nnm_check_gain(FILE *f, int order, double r1, double r, double d1, double d) {
  if (order > 1)
    fprintf(f,
            "order %d against the linear mode (order 1): residual %.3g times smaller, "
            "drift %.3g times smaller\n",
            order, r1 / r, d1 / d);
}

/* Order by order, as the graph method's check: the manifold to each order 1 .. K. */
static int check(jn_ctx *ctx, const nnm_param_args *a, const jn_mech *m, int master, FILE *f) {
  int status = JN_OK;
  double r1 = 0, d1 = 0;
  nnm_check_heading(f, m, a->check, a->periods,
                    " (z of each point by Newton on the master values)");
  fprintf(f, "%-6s %12s %12s %12s %12s %12s %10s %s\n", "order", "residual[m]", "residual/A",
          "with R[m]", "drift[m]", "drift/A", "max delta",
          a->style == JN_PARAM_NORMAL_FORM ? "   f(A)[Hz]" : "");
  for (int k = 1; k <= a->order && status == JN_OK; k++) {
    jn_nnm_param *p = NULL;
    jn_nnm_param_check_result r;
    if ((status = jn_nnm_param_create_bits(ctx, m, a->br->bits, a->nnm, master, k, a->style, &p)) ==
            JN_OK &&
        (status = jn_nnm_param_check(ctx, p, a->check, a->periods, &r)) == JN_OK) {
      if (k == 1) r1 = r.residual, d1 = r.drift;
      if (isnan(r.drift)) /* no start point: the series' manifold folds before u = AMP */
        fprintf(f, "%-6d %12.4e %12.4e %12.4e %12s %12s %10s", k, r.residual, r.residual / a->check,
                r.residual_r, "unreached", "-", "-");
      else
        fprintf(f, "%-6d %12.4e %12.4e %12.4e %12.4e %12.4e %10.3e", k, r.residual,
                r.residual / a->check, r.residual_r, r.drift, r.drift / a->check, r.max_delta);
      if (a->style == JN_PARAM_NORMAL_FORM) {
        jn_nnm_param_backbone_point b;
        int st = jn_nnm_param_backbone_at(ctx, p, a->check, &b);
        if (st == JN_OK) {
          fprintf(f, " %11.7f", b.frequency_hz);
        } else if (st == JN_ERR_SOLVER) { /* past the series' range: no frequency to give */
          fprintf(f, " %11s", "-");
          jn_ctx_clear(ctx);
        } else {
          status = st;
        }
      }
      if (r.unreached) fprintf(f, "  (%d points not reached)", r.unreached);
      fprintf(f, "\n");
      if (k == a->order) nnm_check_gain(f, k, r1, r.residual, d1, r.drift);
    }
    jn_nnm_param_free(p);
  }
  return status;
}

int nnm_param_command(jn_ctx *ctx, const nnm_param_args *a, const jn_mech *m, FILE *out) {
  jn_nnm_param *p = NULL;
  int status =
      jn_nnm_param_create_bits(ctx, m, a->br->bits, a->nnm, a->master, a->order, a->style, &p);
  if (status != JN_OK) return status;
  print_summary(a, m, p, out);
  warn_small_divisors(p);
  if (jn_nnm_param_style(p) == JN_PARAM_NORMAL_FORM &&
      (status = print_backbone(ctx, p, a->check > 0 ? a->check : 0.05, out)) != JN_OK)
    goto cleanup;
  if (a->json && (status = write_json(ctx, a, m, p)) != JN_OK) goto cleanup;
  if (a->check > 0) status = check(ctx, a, m, jn_nnm_param_master(p), out);

cleanup:
  jn_nnm_param_free(p);
  return status;
}
