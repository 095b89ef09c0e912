/* The jounce program: one subcommand per job. This file dispatches, and holds the small
 * commands that only read models (models, show) and the top-level help. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"

static const char main_help[] =
    "usage: jounce <command> [options]      (jounce <command> --help for each)\n"
    "\n"
    "Event-driven simulation and nonlinear-mode analysis of piecewise-smooth suspensions.\n"
    "\n"
    "commands:\n"
    "  demo       quarter-car transient across absorber switches, written to files\n"
    "  simulate   one run of a model with every damper switch located\n"
    "  compare    a model against its linearised twin from one start, as data and a figure\n"
    "  sweep      families of runs over parameters, on threads or MPI ranks, resumable\n"
    "  modes      linear modes, undamped or damped per branch, as a table, JSON or figure\n"
    "  nnm        a nonlinear normal mode (Shaw-Pierre series), its accuracy and surfaces\n"
    "  rom        the reduced-order model on an NNM against the full model\n"
    "  skeleton   backbone curves of an NNM: harmonic linearisation, shooting, the NNM\n"
    "  frc        forced response: periodic orbits continued in frequency, stability, folds\n"
    "  settle     per damper switch: deviation from the new branch's NNM, time to settle\n"
    "  ride       ride comfort (ISO 2631-1 a_w, VDV) and road holding over a road\n"
    "  models     list the built-in presets\n"
    "  show       print a resolved model as an INI file that loads back to it\n"
    "  version    print the version (also --version)\n"
    "\n"
    "Units are SI (m, rad, s, N, kg) in every file; --ic and --amp also take a unit of\n"
    "their quantity: m, mm, cm; rad, deg; m/s, mm/s, cm/s; rad/s, deg/s.\n"
    "Exit status: 0 done, 1 other failure, 2 bad input, 3 solver failure or chattering.\n";

static const char models_help[] =
    "usage: jounce models [--laws]\n\nLists the built-in presets; use one with --model NAME, see "
    "its "
    "keys with jounce show --model NAME.\n\n"
    "  --laws    list the element laws instead: each key a damper law reads from a model file,\n"
    "            its unit, the values allowed, when it is needed and what it sets\n";

typedef struct {
  cli_common c;
  int laws;
} models_args;

enum { OPT_LAWS = CLI_OWN };
static const struct option models_options[] = {{"laws", no_argument, 0, OPT_LAWS}, {0, 0, 0, 0}};

static int models_option(void *args, int code, const char *arg) {
  (void)arg;
  if (code != OPT_LAWS) return EXIT_FAILURE;
  ((models_args *)args)->laws = 1;
  return EXIT_OK;
}

/* The values key k allows: its range, and the key it must reach or exceed. */
static void key_allowed(const jn_law_key *k, char *buf, size_t cap) {
  int w = k->hi < HUGE_VAL ? snprintf(buf, cap, "%g .. %g", k->lo, k->hi)
                           : snprintf(buf, cap, "%s %g", k->lo_open ? ">" : ">=", k->lo);
  if (k->above && w >= 0 && (size_t)w < cap)
    snprintf(buf + w, cap - (size_t)w, ", %s %s", k->strictly ? ">" : ">=", k->above);
}

/* When key k is read: always (required, or optional with its default), or once `after` is
 * given. */
static void key_when(const jn_law_key *k, char *buf, size_t cap) {
  if (k->after)
    snprintf(buf, cap, "%s %s", k->required ? "with" : "after", k->after);
  else if (k->required)
    snprintf(buf, cap, "required");
  else
    snprintf(buf, cap, "optional (%g)", k->dflt);
}

/* One line per key of every registered law, from the law table (docs/models.md quotes it). */
static int list_laws(void) {
  printf("%-19s %-19s %-10s %-28s %-25s %s\n", "law", "key", "unit", "allowed", "given", "sets");
  for (int l = 0; l < jn_damper_law_count(); l++) {
    const char *name = jn_damper_law_name((jn_damper_law)l);
    if (jn_damper_law_n_keys((jn_damper_law)l) == 0) printf("%-19s (no keys)\n", name);
    for (int i = 0; i < jn_damper_law_n_keys((jn_damper_law)l); i++) {
      const jn_law_key *k = jn_damper_law_key((jn_damper_law)l, i);
      char allowed[96], when[96];
      key_allowed(k, allowed, sizeof allowed);
      key_when(k, when, sizeof when);
      printf("%-19s %-19s %-10s %-28s %-25s %s\n", name, k->name, k->unit, allowed, when, k->doc);
    }
  }
  return JN_OK;
}

static int list_models(jn_ctx *ctx, const jn_model *model, void *args) {
  (void)model;
  if (((models_args *)args)->laws)
    list_laws();
  else
    for (int i = 0; i < jn_model_n_presets(); i++)
      printf("%-20s %s\n", jn_model_preset_name(i), jn_model_preset_summary(i));
  return fflush(stdout) || ferror(stdout) ? jn_fail(ctx, JN_ERR_IO, "stdout: write failed") : JN_OK;
}

static const cli_command models_command = {.name = "models",
                                           .help = models_help,
                                           .own = models_options,
                                           .opt = models_option,
                                           .body = list_models};

static int cmd_models(int argc, char **argv) {
  models_args a;
  return cli_command_main(&models_command, &a, sizeof a, argc, argv);
}

static const char show_help[] =
    "usage: jounce show --model M [--set S.K=V]... [--linearized]\n\nPrints the resolved model "
    "as an INI file; `jounce simulate --model`\nthat file gives the same model.\n\n"
    "  --model M       a preset (jounce models) or a model file FILE.ini\n"
    "  --set S.K=V     override key K of section S (repeatable)\n"
    "  --linearized    only noted in the header comment: the file still describes the\n"
    "                  nonlinear model (simulate it with --linearized for the twin)\n";

static int show(jn_ctx *ctx, const jn_model *model, void *args) {
  (void)args;
  if (jn_model_write_ini(model, stdout) != JN_OK)
    return jn_fail(ctx, JN_ERR_IO, "stdout: write failed");
  return JN_OK;
}

static const cli_command show_command = {
    .name = "show", .help = show_help, .groups = CLI_G_MODEL | CLI_G_LINEARIZED, .body = show};

static int cmd_show(int argc, char **argv) {
  cli_common a;
  return cli_command_main(&show_command, &a, sizeof a, argc, argv);
}

int main(int argc, char **argv) {
  /* lapack: the command's analysis needs LAPACK, loaded before it starts so that a failure to
   * load is one clean error (simulate, compare and sweep never load it; a settle sweep loads it
   * in the case that needs it) */
  static const struct {
    const char *name;
    int (*fn)(int, char **);
    int lapack;
  } cmds[] = {{"simulate", cmd_simulate, 0}, {"demo", cmd_demo, 0},       {"models", cmd_models, 0},
              {"show", cmd_show, 0},         {"compare", cmd_compare, 0}, {"sweep", cmd_sweep, 0},
              {"modes", cmd_modes, 1},       {"nnm", cmd_nnm, 1},         {"rom", cmd_rom, 1},
              {"skeleton", cmd_skeleton, 1}, {"settle", cmd_settle, 1},   {"frc", cmd_frc, 1},
              {"ride", cmd_ride, 0}};
  /* BLAS on one thread (the matrices are small; sweeps are parallel across cases): set
   * before LAPACK is loaded, since OpenBLAS sizes its thread pool and buffers at load */
  setenv("OPENBLAS_NUM_THREADS", "1", 0);
  cli_guard_std_streams();
  cli_install_signal_handlers();
  if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
      strcmp(argv[1], "help") == 0) {
    fputs(main_help, stdout);
    return cli_finish(argc < 2 ? EXIT_INPUT : EXIT_OK);
  }
  if (strcmp(argv[1], "version") == 0 || strcmp(argv[1], "--version") == 0) {
    printf("jounce %s\n", jn_version());
    return cli_finish(EXIT_OK);
  }
  for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
    if (strcmp(argv[1], cmds[i].name) != 0) continue;
    int help = 0;
    for (int k = 2; k < argc; k++)
      help |= strcmp(argv[k], "--help") == 0 || strcmp(argv[k], "-h") == 0;
    if (cmds[i].lapack && !help) {
      jn_ctx *ctx = jn_ctx_create(NULL);
      int rc = !ctx                           ? cli_fail_status(JN_ERR_NOMEM, "out of memory")
               : jn_lapack_load(ctx) != JN_OK ? cli_fail(ctx)
                                              : EXIT_OK;
      jn_ctx_free(ctx);
      if (rc != EXIT_OK) return cli_finish(rc);
    }
    return cli_finish(cmds[i].fn(argc - 1, argv + 1));
  }
  cli_error("unknown command '%s' (jounce --help lists them)", argv[1]);
  return EXIT_INPUT;
}
