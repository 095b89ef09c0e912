/* `jounce nnm`: one Shaw-Pierre NNM (or a two-mode manifold) of one branch: the per-degree
 * conditioning and nearest internal resonance with warnings, the coefficients as the JSON of
 * the design notes, the accuracy check order by order (invariance residual over a disc and
 * drift of a trajectory started on the manifold), and the surfaces X_i(u, v), Y_i(u, v) on a
 * grid with a trajectory of the full model, as CSV and as a figure in the manner of Fig. 4. */
#include <cjson/cJSON.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/branch.h"
#include "cli/modes_cli.h"
#include "cli/nnm_param_cli.h"
#include "cli/settle_cli.h"
#include "jounce/limits.h"

static const char nnm_help[] =
    "usage: jounce nnm --model M --nnm J [--branch B] [--order K] [--master NAME]\n"
    "                  [--pair J2 [--master2 NAME]] [--json FILE] [--check AMP [--periods P]]\n"
    "                  [--surface FILE.csv [--amp A] [--plot FILE.svg|png|pdf]]\n"
    "       jounce nnm --model M [--nnm J] --all-branches [--branches LIST] --json FILE\n"
    "\n"
    "The nonlinear normal mode J (1-based, numbered by |lambda| in the branch) of model M by the\n"
    "Shaw-Pierre method: x_i = X_i(u, v), x_i' = Y_i(u, v) as power series to total degree K in\n"
    "the master pair u = x_k, v = x_k', one linear system per degree.\n"
    "\n"
    "  --model M, --set S.K=V   the model, as for simulate\n"
    "  --nnm J           the mode (required)\n"
    "  --branch B        the damper branch (default 0); each branch has its own manifold\n"
    "  --order K         total degree, 1 .. 40 (default 7)\n"
    "  --master NAME     the master coordinate (default: the one that dominates the linear mode)\n"
    "  --pair J2         a two-mode (4-D) manifold of NNMs J and J2 over (u1, v1, u2, v2), for\n"
    "                    modes in internal resonance; --master2 names the second master\n"
    "  --json [FILE]     write the coefficients (design-notes format), on stdout without FILE\n"
    "                    or with '-' (the tables then go to stderr)\n"
    "  --check AMP       (AMP in the master's SI unit) for every order 1 .. K: (a) the max\n"
    "                    invariance residual of eq. (3.3)\n"
    "                    over the disc |(u, v / w)| <= AMP, |(r_x / w, r_y / w^2)| in m, and\n"
    "                    (b) the drift: max |deviation| (m; velocities / w) of the branch's flow\n"
    "                    started on the manifold at u = AMP, v = 0, over P periods (default 10)\n"
    "  --surface FILE    X_i, Y_i on a 41 x 41 grid over |u| <= A, |v| <= A w (default A 0.05),\n"
    "                    and FILE's sibling .traj.csv: the full model's trajectory from u = A\n"
    "  --amp A           with --surface: the half-width A, in the master's SI unit (m or rad;\n"
    "                    default 0.05)\n"
    "  --plot FILE       with --surface: four surfaces with the trajectory on them (Fig. 4)\n"
    "  --all-branches    with --json FILE: the manifold table, NNM J (or, without --nnm, every\n"
    "                    NNM) of every branch, each over one master, as a list of the NNM\n"
    "                    objects above (jounce settle uses the same table); every branch\n"
    "                    for at most 12 guards, beyond only those of --branches\n"
    "  --branches LIST   with --all-branches: only these branches, B1,B2,... each as --branch\n"
    "                    takes it (decimal, or 0x and hex digits), for any number of guards\n"
    "  --method M        graph (default): the Shaw-Pierre graph over (u, v) above;\n"
    "                    parametrisation: the manifold y = W(z, conj z) and its reduced dynamics\n"
    "                    z' = R(z, conj z) both as series in a complex normal coordinate z\n"
    "                    (docs/theory.md, section 9); takes --branch, --order, --master (which\n"
    "                    only normalises z), --json (keys: model, method, style, branch, nnm,\n"
    "                    master, order, frequency_hz, omega, damping_ratio, lambda_re,\n"
    "                    lambda_im, terms, W [{name, X, Y}] and R as [p, q, re, im] terms of\n"
    "                    z^p conj(z)^q, degrees) and --check AMP (the same measures at the same\n"
    "                    master values, plus the residual with R and the backbone frequency)\n"
    "  --style S         with --method parametrisation: normal-form (default; R keeps only\n"
    "                    z^(q+1) conj(z)^q, so the backbone is R / z) or graph (R keeps every\n"
    "                    monomial, W nothing along the linear eigenvectors)\n"
    "\n"
    "A degree whose linear system has rcond < 1e-10, or a near internal resonance\n"
    "|p lambda + q conj(lambda) - mu| / |lambda| < 0.05 with a slave eigenvalue mu, is warned\n"
    "about on stderr; a two-mode manifold (--pair) removes a resonance between the pair.\n"
    "For a piecewise model the check and the trajectory run the branch's own smooth flow.\n";

typedef struct {
  cli_common c; /* --model --set --plot --json, --nnm --order --master --amp */
  int pair, periods_given, all_branches, param;
  cli_branch br;
  const char *branches; /* --branches LIST, for --all-branches */
  jn_param_style style;
  const char *master2, *surface, *style_name;
  double check, periods;
} nnm_args;

/* --amp: the surface's half-width, a number in the master's SI unit */
static const cli_amp_rule nnm_amp = {1e-9, 10, 0, NULL};

enum {
  OPT_BRANCH = CLI_OWN,
  OPT_PAIR,
  OPT_MASTER2,
  OPT_CHECK,
  OPT_PERIODS,
  OPT_SURFACE,
  OPT_METHOD,
  OPT_STYLE,
  OPT_ALL,
  OPT_BRANCHES
};

static const struct option own_options[] = {{"branch", required_argument, 0, OPT_BRANCH},
                                            {"pair", required_argument, 0, OPT_PAIR},
                                            {"master2", required_argument, 0, OPT_MASTER2},
                                            {"check", required_argument, 0, OPT_CHECK},
                                            {"periods", required_argument, 0, OPT_PERIODS},
                                            {"surface", required_argument, 0, OPT_SURFACE},
                                            {"method", required_argument, 0, OPT_METHOD},
                                            {"style", required_argument, 0, OPT_STYLE},
                                            {"all-branches", no_argument, 0, OPT_ALL},
                                            {"branches", required_argument, 0, OPT_BRANCHES},
                                            {0, 0, 0, 0}};

/* The trajectory file beside the --surface file: FILE.traj.csv for FILE.csv. */
static int traj_name(const char *surface, char *buf, size_t cap) {
  size_t stem = strlen(surface);
  if (stem > 4 && strcmp(surface + stem - 4, ".csv") == 0) stem -= 4;
  return snprintf(buf, cap, "%.*s.traj.csv", (int)stem, surface) >= (int)cap ? -1 : 0;
}

static int own_option(void *args, int code, const char *arg) {
  nnm_args *a = args;
  switch (code) {
  case OPT_BRANCH: a->br.text = arg; break; /* read against the model: cli/branch.c */
  case OPT_PAIR: return cli_int_opt("--pair", arg, 1, 1000, &a->pair);
  case OPT_MASTER2: a->master2 = arg; break;
  case OPT_CHECK: return cli_number("--check", arg, 1e-9, 10, &a->check);
  case OPT_PERIODS: return cli_number("--periods", arg, 0.1, 1e4, &a->periods);
  case OPT_SURFACE: a->surface = arg; break;
  case OPT_METHOD:
    if (strcmp(arg, "parametrisation") == 0)
      a->param = 1;
    else if (strcmp(arg, "graph") == 0)
      a->param = 0;
    else
      return cli_usage_error("nnm", "--method %s: allowed graph, parametrisation", arg);
    break;
  case OPT_STYLE:
    a->style_name = arg;
    if (jn_param_style_from_name(arg, &a->style) != JN_OK)
      return cli_usage_error("nnm", "--style %s: allowed normal-form, graph", arg);
    break;
  case OPT_BRANCHES: a->branches = arg; break; /* read against the model below */
  default: a->all_branches = 1; break;         /* cli/settle_table.c */
  }
  return EXIT_OK;
}

static int check_args(void *args) {
  nnm_args *a = args;
  int rc = EXIT_OK;
  if (rc == EXIT_OK && !a->c.nnm && !a->all_branches)
    rc = cli_usage_error("nnm", "--nnm J is required");
  if (rc == EXIT_OK && a->all_branches && (!a->c.json || a->pair || a->check > 0 || a->surface))
    rc = cli_usage_error("nnm", "--all-branches writes the table with --json FILE; it takes no "
                                "--pair, --check or --surface");
  if (rc == EXIT_OK && a->branches && !a->all_branches)
    rc = cli_usage_error("nnm", "--branches lists the branches of --all-branches; for one NNM use "
                                "--branch B");
  if (rc == EXIT_OK && a->branches && !a->branches[0])
    rc = cli_usage_error("nnm", "--branches: empty; give B1,B2,... (each as --branch takes it)");
  if (rc == EXIT_OK && a->master2 && !a->pair)
    rc = cli_usage_error("nnm", "--master2 needs --pair");
  if (rc == EXIT_OK && a->c.plot && !a->surface)
    rc = cli_usage_error("nnm", "--plot draws the surfaces: it needs --surface FILE.csv");
  if (rc == EXIT_OK) rc = cli_plot_arg("nnm", "--plot", a->c.plot);
  if (rc == EXIT_OK && a->c.plot) rc = cli_plot_data_arg("nnm", "--surface", a->surface);
  if (rc == EXIT_OK && a->surface && a->pair)
    rc = cli_usage_error("nnm", "--surface draws a two-dimensional manifold; drop --pair");
  if (rc == EXIT_OK && a->style_name && !a->param)
    rc = cli_usage_error("nnm", "--style needs --method parametrisation");
  if (rc == EXIT_OK && a->param && (a->pair || a->surface || a->all_branches))
    rc = cli_usage_error("nnm", "--method parametrisation takes no --pair, --surface or "
                                "--all-branches (one mode; use --method graph for those)");
  char traj[4096] = "";
  if (rc == EXIT_OK && a->surface &&
      (!cli_output_is_file(a->surface) || traj_name(a->surface, traj, sizeof traj) != 0))
    rc = cli_usage_error("nnm",
                         "--surface %s: must be a file (the trajectory is written "
                         "beside it, the figure reads both)",
                         a->surface);
  if (rc == EXIT_OK) {
    cli_files_output(&a->c.files, "--surface", a->surface);
    cli_files_output(&a->c.files, "--surface's trajectory", traj[0] ? traj : NULL);
    cli_files_plot(&a->c.files, "--plot", a->c.plot, NULL);
  }
  return rc;
}

/* --all-branches: the manifold table of every branch, or of the --branches list (each item
 * read as --branch reads it), which any number of guards takes. */
static int write_table(jn_ctx *ctx, const nnm_args *a, const jn_mech *m, int master) {
  int status = JN_OK, n = 0, cap = 1;
  for (const char *p = a->branches; p && *p; p++)
    cap += *p == ',';
  char *text = a->branches ? strdup(a->branches) : NULL;
  cli_branch *list = a->branches ? calloc((size_t)cap, sizeof *list) : NULL;
  if (a->branches && (!text || !list)) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  for (char *item = text, *next; item && status == JN_OK; item = next) {
    next = strchr(item, ',');
    if (next) *next++ = '\0';
    list[n].text = item;
    if (!*item)
      status = jn_fail(ctx, JN_ERR_INPUT, "--branches %s: an empty item", a->branches);
    else if ((status = cli_branch_resolve(ctx, m, &list[n])) == JN_OK)
      n++;
    else { /* the item's message, said of --branches */
      char msg[512];
      snprintf(msg, sizeof msg, "%s", jn_ctx_errmsg(ctx));
      cli_branch_free(&list[n]);
      status = jn_fail(ctx, status, "--branches %s: item %d: %s", a->branches, n + 1, msg);
    }
  }
  if (status == JN_OK)
    status =
        settle_write_table(ctx, a->c.m.model, m, a->c.nnm, master, a->c.order, list, n, a->c.json);

cleanup:
  for (int i = 0; i < n; i++)
    cli_branch_free(&list[i]);
  free(list);
  free(text);
  return status;
}

static int build(jn_ctx *ctx, const nnm_args *a, const jn_mech *m, const int *masters, int order,
                 jn_nnm **out) {
  if (a->pair) {
    const int nums[2] = {a->c.nnm, a->pair};
    return jn_nnm_create_pair_bits(ctx, m, a->br.bits, nums, masters, order, out);
  }
  return jn_nnm_create_bits(ctx, m, a->br.bits, a->c.nnm, masters[0], order, out);
}

static void print_summary(const nnm_args *a, const jn_mech *m, const jn_nnm *nn, FILE *f) {
  int dim = jn_nnm_dim(nn);
  fprintf(f, "%s, branch %s: ", a->c.m.model, a->br.name);
  for (int k = 0; k < dim; k++) {
    double re, im;
    jn_nnm_lambda(nn, k, &re, &im);
    double w = jn_nnm_omega(nn, k);
    fprintf(f, "%sNNM %d lambda = %.6g %+.6gi (%.6g Hz, zeta %.4g), master %s", k ? "; " : "",
            jn_nnm_number(nn, k), re, im, w / (2 * JN_PI), -re / w + 0.0,
            jn_mech_coord_name(m, jn_nnm_master(nn, k)));
  }
  fprintf(f, "; order %d, %d terms per component\n", jn_nnm_order(nn), jn_nnm_n_terms(nn));
  fprintf(f, "%-7s %9s %10s   %s\n", "degree", "unknowns", "rcond",
          "nearest internal resonance |sum p lambda + q conj lambda - mu| / |lambda|");
  for (int d = 2; d <= jn_nnm_order(nn); d++) {
    const jn_nnm_order_info *in = jn_nnm_info(nn, d);
    if (in->n_unknowns == 0) { /* a sliding branch whose motion the masters span */
      fprintf(f, "%-7d %9d %10s   none: no slave motion is left\n", d, 0, "-");
      continue;
    }
    fprintf(f, "%-7d %9d %10.3e   %d*lambda + %d*conj(lambda) ~ %slambda_%d: %.4f%s\n", d,
            in->n_unknowns, in->rcond, in->p, in->q, in->resonance_conj ? "conj " : "",
            in->resonance_nnm, in->resonance, in->warn ? "  << small divisor" : "");
  }
  if (jn_nnm_order(nn) == 1) fprintf(f, "(order 1: the linear invariant plane only)\n");
}

static void warn_small_divisors(const jn_nnm *nn) {
  for (int d = 2; d <= jn_nnm_order(nn); d++) {
    const jn_nnm_order_info *in = jn_nnm_info(nn, d);
    if (!in->warn) continue;
    cli_warning("degree %d: rcond %.2e, %d*lambda + %d*conj(lambda) within %.3g of the "
                "eigenvalue of mode %d: a small divisor; the series may lose accuracy from here "
                "(consider --pair %d for a two-mode manifold)",
                d, in->rcond, in->p, in->q, in->resonance, in->resonance_nnm, in->resonance_nnm);
  }
}

static int write_json(jn_ctx *ctx, const nnm_args *a, const jn_mech *m, const jn_nnm *nn) {
  int dim = jn_nnm_dim(nn);
  cJSON *root = cJSON_CreateObject();
  char vname[80];
  cJSON_AddStringToObject(root, "model", a->c.m.model);
  cli_branch_json(root, &a->br);
  cJSON_AddNumberToObject(root, "nnm", a->c.nnm);
  cJSON_AddStringToObject(root, "master", jn_mech_coord_name(m, jn_nnm_master(nn, 0)));
  cJSON_AddNumberToObject(root, "order", jn_nnm_order(nn));
  cJSON_AddNumberToObject(root, "frequency_hz", jn_nnm_omega(nn, 0) / (2 * JN_PI));
  cJSON_AddItemToObject(root, "slaves", settle_nnm_slaves_json(m, nn));
  /* beyond the design-notes keys: what a reader needs to trust or reuse the series */
  double re, im;
  jn_nnm_lambda(nn, 0, &re, &im);
  cJSON_AddNumberToObject(root, "omega", jn_nnm_omega(nn, 0));
  cJSON_AddNumberToObject(root, "damping_ratio", -re / jn_nnm_omega(nn, 0));
  cJSON_AddNumberToObject(root, "lambda_re", re);
  cJSON_AddNumberToObject(root, "lambda_im", im);
  if (dim == 2) {
    cJSON *ms = cJSON_CreateArray(), *nums = cJSON_CreateArray();
    for (int k = 0; k < 2; k++) {
      snprintf(vname, sizeof vname, "%s", jn_mech_coord_name(m, jn_nnm_master(nn, k)));
      cJSON_AddItemToArray(ms, cJSON_CreateString(vname));
      cJSON_AddItemToArray(nums, cJSON_CreateNumber(jn_nnm_number(nn, k)));
    }
    cJSON_AddItemToObject(root, "masters", ms);
    cJSON_AddItemToObject(root, "nnms", nums);
    cJSON_AddStringToObject(root, "terms",
                            "[p1, q1, p2, q2, coefficient] on u1^p1 v1^q1 u2^p2 v2^q2");
  }
  cJSON *deg = cJSON_CreateArray();
  for (int d = 2; d <= jn_nnm_order(nn); d++) {
    cJSON_AddItemToArray(deg, cli_json_degree(d, jn_nnm_info(nn, d)));
  }
  cJSON_AddItemToObject(root, "degrees", deg);
  return cli_write_json(ctx, a->c.json, root);
}

/* Order by order: the NNM to each order 1 .. K with the same masters, checked at AMP. */
static int check(jn_ctx *ctx, const nnm_args *a, const jn_mech *m, const int *masters, FILE *f) {
  int K = a->c.order, status = JN_OK;
  double prev_r = HUGE_VAL, prev_d = HUGE_VAL, r1 = 0, d1 = 0;
  nnm_check_heading(f, m, a->check, a->periods, "");
  fprintf(f, "%-6s %12s %12s %12s %12s %10s  %s\n", "order", "residual[m]", "residual/A",
          "drift[m]", "drift/A", "max delta", "still improving?");
  for (int k = 1; k <= K && status == JN_OK; k++) {
    jn_nnm *nn = NULL;
    jn_nnm_check_result r;
    if ((status = build(ctx, a, m, masters, k, &nn)) == JN_OK &&
        (status = jn_nnm_check(ctx, nn, a->check, a->periods, &r)) == JN_OK) {
      if (k == 1) r1 = r.residual, d1 = r.drift;
      const char *imp = "no";
      if (k == 1)
        imp = "-";
      else if (r.residual == prev_r && r.drift == prev_d)
        imp = jn_nnm_info(nn, k)->n_unknowns == 0 ? "unchanged (no slave motion is left)"
                                                  : "unchanged (no terms of this degree: odd laws)";
      else if (r.residual < prev_r && r.drift < prev_d)
        imp = "yes";
      else if (r.residual < prev_r)
        imp = "residual only";
      else if (r.drift < prev_d)
        imp = "drift only";
      fprintf(f, "%-6d %12.4e %12.4e %12.4e %12.4e %10.3e  %s\n", k, r.residual,
              r.residual / a->check, r.drift, r.drift / a->check, r.max_delta, imp);
      prev_r = r.residual;
      prev_d = r.drift;
      if (k == K) nnm_check_gain(f, K, r1, r.residual, d1, r.drift);
    }
    jn_nnm_free(nn);
  }
  return status;
}

static int surface(jn_ctx *ctx, const nnm_args *a, const jn_model *model, const jn_nnm *nn) {
  const jn_mech *m = jn_model_mech(model);
  int n = jn_mech_ndof(m), status = JN_OK, ku = jn_nnm_master(nn, 0);
  double A = a->c.amp > 0 ? a->c.amp : 0.05, w = jn_nnm_omega(nn, 0), y[JN_NNM_MAX_STATES];
  char traj[4096], *tbuf = NULL;
  if (traj_name(a->surface, traj, sizeof traj) != 0)
    return jn_fail(ctx, JN_ERR_INPUT, "%s: path too long", a->surface);
  cli_out *so = cli_out_open(ctx, a->surface), *to = NULL;
  if (!so) return jn_ctx_status(ctx);
  FILE *f = cli_out_file(so);
  fprintf(f, "u,v");
  cli_csv_state_names(f, m, ku);
  fprintf(f, "\n");
  for (int i = 0; i <= 40; i++) {
    for (int j = 0; j <= 40; j++) {
      double wv[2] = {A * (i - 20) / 20.0, A * w * (j - 20) / 20.0};
      jn_nnm_eval(nn, wv, y);
      double slaves[JN_NNM_MAX_STATES];
      int ns = 0;
      for (int c = 0; c < 2 * n; c++)
        if (c % n != ku) slaves[ns++] = y[c];
      fprintf(f, "%.10g", wv[0]);
      cli_csv_values(f, wv + 1, 1, 10);
      cli_csv_values(f, slaves, ns, 10);
      fprintf(f, "\n");
    }
    fprintf(f, "\n"); /* gnuplot's grid format: a blank line after each u row */
  }
  if ((status = cli_out_commit(ctx, so)) != JN_OK) return status;
  /* the trajectory of the branch's flow from the manifold point (A, 0) */
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  jn_traj *tr = NULL;
  double re, im;
  jn_nnm_lambda(nn, 0, &re, &im);
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 10 * 2 * JN_PI / im;
  o.dt_out = o.t_end / 2000;
  double wv[2] = {A, 0};
  jn_nnm_eval(nn, wv, y);
  if ((status = jn_nnm_branch_system(ctx, nn, &sys)) ||
      (status = jn_sim_create(ctx, sys, &o, &sim)) || (status = jn_traj_create(ctx, 2 * n, &tr)))
    goto cleanup;
  jn_traj_attach(tr, sim);
  if ((status = jn_sim_run(sim, y, NULL, NULL))) goto cleanup;
  cli_warn_sim(sim, "--surface's trajectory");
  if (!(to = cli_out_open(ctx, traj))) {
    status = jn_ctx_status(ctx);
    goto cleanup;
  }
  f = cli_out_file(to);
  fprintf(f, "t");
  cli_csv_state_names(f, m, -1);
  fprintf(f, ",delta\n");
  for (long k = 0; k < jn_traj_len(tr); k++) {
    const double *yk = jn_traj_y(tr, k);
    double dev = jn_nnm_deviation(nn, yk, NULL);
    fprintf(f, "%.10g", jn_traj_t(tr, k));
    cli_csv_values(f, yk, 2 * n, 10);
    cli_csv_values(f, &dev, 1, 6);
    fprintf(f, "\n");
  }
  status = cli_out_commit(ctx, to);
  to = NULL;
  if (status != JN_OK || !a->c.plot) goto cleanup;
  /* Fig. 4: the two slave coordinates with the largest linear coefficient on u, and their
   * velocities, over (u, v), with the trajectory (u(t), v(t), x_i(t)) on each surface */
  int pick[2] = {-1, -1};
  for (int round = 0; round < 2; round++) {
    double best = -1.0;
    for (int c = 0; c < n; c++) {
      double lc = fabs(jn_nnm_coef(nn, c, 1));
      /* skip the master, the first pick and its mirror image (left/right twins) */
      if (c == ku || c == pick[0] ||
          (round == 1 && fabs(lc - fabs(jn_nnm_coef(nn, pick[0], 1))) <= 1e-9 * lc))
        continue;
      if (lc > best) best = lc, pick[round] = c;
    }
  }
  size_t tlen = 0;
  FILE *g = open_memstream(&tbuf, &tlen);
  if (!g) {
    status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
    goto cleanup;
  }
  const char *un = jn_mech_coord_name(m, ku);
  double us;
  const char *uu = cli_coord_unit(model, un, &us);
  char text[700], vname[300];
  snprintf(vname, sizeof vname, "%s_dot", un);
  double vs;
  const char *vu = cli_coord_unit(model, vname, &vs);
  snprintf(text, sizeof text,
           "%s NNM %d, branch %s, order %d: the manifold (mesh) and the full model's "
           "trajectory from %s = %g on it (red)",
           a->c.m.model, a->c.nnm, a->br.name, jn_nnm_order(nn), un, A);
  /* hidden lines: the mesh is opaque, so the trajectory shows where it runs on the surface
   * and disappears behind it */
  fprintf(g, "set hidden3d front\nset xyplane 0\nset key off\nset multiplot layout 2,2 title ");
  cli_gp_text(g, text);
  fprintf(g, "\nset xlabel ");
  snprintf(text, sizeof text, "%s [%s]", un, uu);
  cli_gp_text(g, text);
  fprintf(g, "\nset ylabel ");
  snprintf(text, sizeof text, "%s [%s]", vname, vu);
  cli_gp_text(g, text);
  fprintf(g, "\n");
  int sl = 3; /* column of the first slave in the surface file */
  for (int p = 0; p < 4 && status == JN_OK; p++) {
    int c = pick[p % 2] + (p >= 2 ? n : 0);
    if (pick[p % 2] < 0) continue;
    int col = sl, tcol = 2 + c;
    for (int k = 0; k < 2 * n; k++)
      if (k != ku && k != n + ku && k < c) col++;
    char nm[300];
    snprintf(nm, sizeof nm, "%s%s", jn_mech_coord_name(m, c % n), c >= n ? "_dot" : "");
    double zs;
    const char *zu = cli_coord_unit(model, nm, &zs);
    snprintf(text, sizeof text, "%s [%s]", nm, zu);
    /* a slave position follows u and a slave velocity v: each surface is seen across the
     * axis it rises along, so that it is never edge-on */
    fprintf(g, "set view 50, %d\nset zlabel ", p < 2 ? 20 : 110);
    cli_gp_text(g, text);
    fprintf(g, " rotate parallel\nsplot ");
    status = cli_gp_data(ctx, g, a->c.plot, a->surface);
    fprintf(
        g,
        " skip 1 using ($1*%.17g):($2*%.17g):($%d*%.17g) with lines lc rgb '#7f9cc8', \\\n      ",
        us, vs, col, zs);
    if (status == JN_OK) status = cli_gp_data(ctx, g, a->c.plot, traj);
    fprintf(g,
            " skip 1 using ($%d*%.17g):($%d*%.17g):($%d*%.17g) with lines lw 2.5 lc rgb '#d62728' "
            "nohidden3d\n",
            2 + ku, us, 2 + n + ku, vs, tcol, zs);
  }
  fprintf(g, "unset multiplot\n");
  if (fclose(g) != 0 && status == JN_OK) status = jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  if (status == JN_OK) status = cli_gnuplot(ctx, a->c.plot, 1100, 900, tbuf, tlen);

cleanup:
  free(tbuf);
  cli_out_abort(to);
  jn_traj_free(tr);
  jn_sim_free(sim);
  jn_system_free(sys);
  return status;
}

static int nnm(jn_ctx *ctx, const jn_model *model, void *args) {
  nnm_args *a = args;
  jn_nnm *nn = NULL;
  int status = JN_OK;
  const jn_mech *m = jn_model_mech(model);
  int masters[2] = {-1, -1};
  if ((a->c.master && (status = mcli_coord(ctx, m, "--master", a->c.master, &masters[0]))) ||
      (a->master2 && (status = mcli_coord(ctx, m, "--master2", a->master2, &masters[1]))) ||
      (status = cli_branch_resolve(ctx, m, &a->br)))
    goto cleanup;
  if (a->all_branches) { /* the per-branch manifold table, cli/settle_table.c */
    status = write_table(ctx, a, m, masters[0]);
    goto cleanup;
  }
  if (a->param) { /* cli/nnm_param.c */
    nnm_param_args pa = {a->c.m.model, &a->br,    a->c.nnm, masters[0], a->c.order,
                         a->style,     a->c.json, a->check, a->periods};
    status = nnm_param_command(ctx, &pa, m, a->c.report);
    goto cleanup;
  }
  if ((status = build(ctx, a, m, masters, a->c.order, &nn))) goto cleanup;
  FILE *out = a->c.report; /* the JSON alone on stdout when it goes there */
  print_summary(a, m, nn, out);
  warn_small_divisors(nn);
  if (a->c.json && (status = write_json(ctx, a, m, nn))) goto cleanup;
  for (int k = 0; k < jn_nnm_dim(nn); k++)
    masters[k] = jn_nnm_master(nn, k);
  if (a->check > 0 && (status = check(ctx, a, m, masters, out))) goto cleanup;
  if (a->surface && (status = surface(ctx, a, model, nn))) goto cleanup;

cleanup:
  jn_nnm_free(nn);
  cli_branch_free(&a->br);
  return status;
}

static void defaults(void *args) {
  nnm_args *a = args;
  a->periods = 10;
}

CLI_COMMAND(cmd_nnm, nnm_args, .name = "nnm", .help = nnm_help,
            .groups = CLI_G_MODEL | CLI_G_PLOT | CLI_G_JSON | CLI_G_NNM | CLI_G_MASTER | CLI_G_AMP,
            .own = own_options, .opt = own_option, .check = check_args, .body = nnm,
            .defaults = defaults, .amp = &nnm_amp);
