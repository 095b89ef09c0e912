/* `jounce modes`: the linear modes of a model, undamped (K phi = w^2 M phi) or damped in one
 * branch (the state matrix), as a table, one JSON object, and a figure of the shapes as bars
 * per coordinate in the manner of the paper's Fig. 3; near-degenerate and near-resonant pairs
 * are listed under the table. */
#include <cjson/cJSON.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/branch.h"
#include "cli/modes_cli.h"
#include "jounce/limits.h"

static const char modes_help[] =
    "usage: jounce modes --model M [--set S.K=V]... [--branch B] [--damped] [--json]\n"
    "                    [--plot FILE.svg|png|pdf]\n"
    "\n"
    "Linear modes of model M, numbered 1, 2, ... by increasing frequency.\n"
    "\n"
    "  --model M        a preset (jounce models) or a model file FILE.ini\n"
    "  --set S.K=V      override a model key (repeatable)\n"
    "  --damped         damped modes of one branch: eigenvalues lambda of the state matrix\n"
    "                   [[0, I], [-M^-1 K, -M^-1 C_B]]; frequency |lambda| / 2 pi (Hz), damping\n"
    "                   ratio -Re(lambda) / |lambda|, complex shapes (magnitude and phase)\n"
    "  --branch B       the branch (damper mask) for --damped (default 0: all in compression);\n"
    "                   where on-off dampers slide on their switching surfaces, the modes of\n"
    "                   the sliding flow on R x = 0, R x' = 0 (one degree of freedom fewer\n"
    "                   per sliding damper, listed as \"sliding\" in JSON)\n"
    "  --json [FILE]    one JSON object instead of the table, on stdout or into FILE\n"
    "  --plot FILE      draw the shapes as bars per coordinate, one panel per mode (Fig. 3);\n"
    "                   the gnuplot script is kept as FILE's sibling .gp\n"
    "\n"
    "Without --damped: K phi = w^2 M phi, K = B^T diag(k1) B from each spring's linear term;\n"
    "shapes of unit Euclidean length (m and rad mixed, as in the paper), the largest component\n"
    "positive. Pairs whose frequencies differ by less than 5% are flagged near-degenerate, pairs\n"
    "within 2% of an integer ratio 2..9 near-resonant (small divisors for the NNM series).\n";

typedef struct {
  cli_common c; /* --model --set --plot --json */
  int damped;
  cli_branch br;
} modes_args;

enum { OPT_BRANCH = CLI_OWN, OPT_DAMPED };

static const struct option own_options[] = {{"branch", required_argument, 0, OPT_BRANCH},
                                            {"damped", no_argument, 0, OPT_DAMPED},
                                            {0, 0, 0, 0}};

static int own_option(void *args, int code, const char *arg) {
  modes_args *a = args;
  if (code == OPT_DAMPED) {
    a->damped = 1;
    return EXIT_OK;
  }
  a->br.text = arg; /* read against the model: cli/branch.c */
  return EXIT_OK;
}

static int check(void *args) {
  modes_args *a = args;
  cli_files_plot(&a->c.files, "--plot", a->c.plot, NULL);
  return EXIT_OK;
}

static const char *pair_kind(const jn_mode_pair *p) {
  return p->ratio == 1 ? "near-degenerate" : "near-resonant";
}

static void print_table(const modes_args *a, const jn_mech *m, const jn_modes *md) {
  int n = jn_mech_ndof(m);
  if (a->damped)
    printf("%s: damped linear modes of branch %s (state matrix; frequency |lambda| / 2 pi)\n",
           a->c.m.model, a->br.name);
  else if (a->br.held)
    printf("%s: undamped linear modes of branch %s, held elements fixed (K phi = w^2 M phi on "
           "the free motions; damping ignored)\n",
           a->c.m.model, a->br.name);
  else
    printf("%s: undamped linear modes (K phi = w^2 M phi; damping ignored)\n", a->c.m.model);
  for (int i = 0; i < jn_modes_n_sliding(md); i++)
    printf("damper %s slides on its switching surface W = R x' = 0 (Filippov): modes of the "
           "sliding flow on R x = 0, R x' = 0, one degree of freedom fewer; the reference "
           "position R x is constant while sliding (a zero eigenvalue, not listed)\n",
           jn_mech_element_name(m, jn_modes_sliding_element(md, i)));
  printf("%-5s %11s %11s", "mode", "f [Hz]", "w [rad/s]");
  if (a->damped) printf(" %8s %12s %12s", "zeta", "Re lambda", "Im lambda");
  printf("   shape:");
  for (int i = 0; i < n; i++)
    printf(a->damped ? " %16s" : " %9s", jn_mech_coord_name(m, i));
  printf("\n");
  for (int j = 0; j < jn_modes_count(md); j++) {
    printf("%-5d %11.6f %11.5f", j + 1, jn_modes_frequency_hz(md, j), jn_modes_omega(md, j));
    if (a->damped) {
      double re, im;
      jn_modes_eigenvalue(md, j, &re, &im);
      double z = jn_modes_damping_ratio(md, j);
      printf(" %8.5f %12.5f %12.5f", fabs(z) < 5e-6 ? 0.0 : z, fabs(re) < 5e-6 ? 0.0 : re, im);
    }
    printf("         ");
    const double *pr = jn_modes_shape_re(md, j), *pi = jn_modes_shape_im(md, j);
    for (int i = 0; i < n; i++) {
      if (a->damped)
        printf(" %8.5f@%6.1f", hypot(pr[i], pi[i]), atan2(pi[i], pr[i]) * 180 / JN_PI);
      else
        printf(" %9.5f", fabs(pr[i]) < 5e-6 ? 0.0 : pr[i]); /* no "-0.00000" */
    }
    printf("%s\n", jn_modes_oscillatory(md, j)    ? ""
                   : jn_modes_omega(md, j) == 0.0 ? "   (zero eigenvalue: no restoring force)"
                                                  : "   (overdamped: a real eigenvalue)");
  }
  if (a->damped) printf("(complex shapes as magnitude@phase in degrees)\n");
  for (int i = 0; i < jn_modes_n_pairs(md); i++) {
    const jn_mode_pair *p = jn_modes_pair(md, i);
    if (p->ratio == 1)
      printf("modes %d and %d: near-degenerate (frequencies %.3g%% apart)\n", p->a + 1, p->b + 1,
             100 * p->detuning);
    else
      printf("modes %d and %d: near-resonant %d:1 (detuning %.3g%%)\n", p->a + 1, p->b + 1,
             p->ratio, 100 * p->detuning);
  }
}

static int print_json(jn_ctx *ctx, const modes_args *a, const jn_mech *m, const jn_modes *md) {
  cJSON *root = cJSON_CreateObject(), *arr = cJSON_CreateArray(), *pairs = cJSON_CreateArray();
  int n = jn_mech_ndof(m);
  cJSON_AddStringToObject(root, "model", a->c.m.model);
  cJSON_AddBoolToObject(root, "damped", a->damped);
  if (a->damped || a->br.held) cli_branch_json(root, &a->br);
  if (jn_modes_n_sliding(md) > 0) {
    cJSON *sl = cJSON_AddArrayToObject(root, "sliding");
    for (int i = 0; i < jn_modes_n_sliding(md); i++)
      cJSON_AddItemToArray(
          sl, cJSON_CreateString(jn_mech_element_name(m, jn_modes_sliding_element(md, i))));
  }
  for (int j = 0; j < jn_modes_count(md); j++) {
    cJSON *o = cJSON_CreateObject(), *sr = cJSON_CreateObject(), *si = cJSON_CreateObject();
    double re, im;
    jn_modes_eigenvalue(md, j, &re, &im);
    cJSON_AddNumberToObject(o, "mode", j + 1);
    cJSON_AddNumberToObject(o, "frequency_hz", jn_modes_frequency_hz(md, j));
    cJSON_AddNumberToObject(o, "omega", jn_modes_omega(md, j));
    cJSON_AddNumberToObject(o, "damping_ratio", jn_modes_damping_ratio(md, j));
    cJSON_AddBoolToObject(o, "oscillatory", jn_modes_oscillatory(md, j));
    if (a->damped) {
      cJSON_AddNumberToObject(o, "lambda_re", re);
      cJSON_AddNumberToObject(o, "lambda_im", im);
    }
    cJSON_AddStringToObject(o, "dominant", jn_mech_coord_name(m, jn_modes_dominant(md, j)));
    for (int i = 0; i < n; i++) {
      cJSON_AddNumberToObject(sr, jn_mech_coord_name(m, i), jn_modes_shape_re(md, j)[i]);
      cJSON_AddNumberToObject(si, jn_mech_coord_name(m, i), jn_modes_shape_im(md, j)[i]);
    }
    cJSON_AddItemToObject(o, "shape", sr);
    if (a->damped)
      cJSON_AddItemToObject(o, "shape_im", si);
    else
      cJSON_Delete(si);
    cJSON_AddItemToArray(arr, o);
  }
  cJSON_AddItemToObject(root, "modes", arr);
  for (int i = 0; i < jn_modes_n_pairs(md); i++) {
    const jn_mode_pair *p = jn_modes_pair(md, i);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddNumberToObject(o, "a", p->a + 1);
    cJSON_AddNumberToObject(o, "b", p->b + 1);
    cJSON_AddStringToObject(o, "kind", pair_kind(p));
    cJSON_AddNumberToObject(o, "ratio", p->ratio);
    cJSON_AddNumberToObject(o, "detuning", p->detuning);
    cJSON_AddItemToArray(pairs, o);
  }
  cJSON_AddItemToObject(root, "pairs", pairs);
  return cli_write_json(ctx, a->c.json, root);
}

/* Bars per coordinate, one panel per mode; a damped shape is drawn as its magnitude signed by
 * the cosine of its phase (the real shape up to the mode's own phase). */
static int plot(jn_ctx *ctx, const modes_args *a, const jn_mech *m, const jn_modes *md) {
  int n = jn_mech_ndof(m), nm = jn_modes_count(md), status;
  if (nm == 0)
    return jn_fail(ctx, JN_ERR_INPUT, "--plot %s: the model has no mode to draw", a->c.plot);
  int cols = nm <= 2 ? nm : (nm <= 4 ? 2 : (nm <= 9 ? 3 : 4)), rows = (nm + cols - 1) / cols;
  char *buf = NULL, text[600];
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f) return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  /* the coordinate names are tick labels, written as gnuplot strings, never as data text */
  fprintf(f, "$shapes << EOD\n");
  for (int i = 0; i < n; i++) {
    fprintf(f, "%d", i);
    for (int j = 0; j < nm; j++) {
      double re = jn_modes_shape_re(md, j)[i], im = jn_modes_shape_im(md, j)[i];
      double v = a->damped ? (re >= 0 ? 1 : -1) * hypot(re, im) : re;
      fprintf(f, ",%.10g", v); /* the preamble sets the datafile separator to ',' */
    }
    fprintf(f, "\n");
  }
  fprintf(f, "EOD\nset xtics (");
  for (int i = 0; i < n; i++) {
    fprintf(f, "%s", i ? ", " : "");
    cli_gp_text(f, jn_mech_coord_name(m, i));
    fprintf(f, " %d", i);
  }
  fprintf(f,
          ") font ',8'\nset style fill solid 0.8 border -1\nset boxwidth 0.6\nset grid ytics\n"
          "set yrange [-1.05:1.05]\nset xrange [-0.6:%g]\nset xzeroaxis lt -1\nset key off\n"
          "set ylabel 'component [-]'\n",
          n - 0.4);
  snprintf(text, sizeof text, "%s: %s linear modes%s", a->c.m.model,
           a->damped ? "damped" : "undamped", a->damped ? " (|phi| signed by cos phase)" : "");
  fprintf(f, "set multiplot layout %d,%d title ", rows, cols);
  cli_gp_text(f, text);
  fprintf(f, "\n");
  for (int j = 0; j < nm; j++) {
    fprintf(f, "set title 'mode %d: %.4g Hz'\n", j + 1, jn_modes_frequency_hz(md, j));
    fprintf(f, "plot $shapes using 1:%d with boxes lc rgb '#1f4e9c' notitle\n", j + 2);
  }
  fprintf(f, "unset multiplot\n");
  if (fclose(f) != 0) {
    free(buf);
    return jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  }
  status = cli_gnuplot(ctx, a->c.plot, 300 * cols + 60, 230 * rows + 60, buf, len);
  free(buf);
  return status;
}

static int modes(jn_ctx *ctx, const jn_model *model, void *args) {
  modes_args *a = args;
  jn_modes *md = NULL;
  const jn_mech *m = jn_model_mech(model);
  int status = cli_branch_resolve(ctx, m, &a->br);
  /* a branch that holds a stop or a stuck friction element has modes of its own, damped or not */
  if (status == JN_OK && !a->damped && !a->br.held && a->br.text && strcmp(a->br.text, "0") != 0)
    status = jn_fail(ctx, JN_ERR_INPUT,
                     "--branch needs --damped (undamped modes have no branch, except one that "
                     "holds a rigid stop or stuck dry friction)");
  if (status == JN_OK && a->br.held)
    status = jn_modes_held_bits(ctx, m, a->br.all, a->damped, &md);
  else if (status == JN_OK)
    status =
        a->damped ? jn_modes_damped_bits(ctx, m, a->br.bits, &md) : jn_modes_undamped(ctx, m, &md);
  if (status == JN_OK && a->c.json)
    status = print_json(ctx, a, m, md);
  else if (status == JN_OK)
    print_table(a, m, md);
  if (status == JN_OK && a->c.plot) status = plot(ctx, a, m, md);
  jn_modes_free(md);
  cli_branch_free(&a->br);
  return status;
}

CLI_COMMAND(cmd_modes, modes_args, .name = "modes", .help = modes_help,
            .groups = CLI_G_MODEL | CLI_G_PLOT | CLI_G_JSON, .own = own_options, .opt = own_option,
            .check = check, .body = modes);
