/* `jounce demo`: the README's main job. The piecewise-linear quarter car of the paper's
 * Section 4.2, released from a 50 mm body displacement, runs for 3 s across its absorber
 * switches; the trajectory and the event log go to files and a one-screen summary to stdout:
 * every switch, and the energy the two damper branches took out. */
#include <errno.h>
#include <getopt.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/cli.h"

static const char demo_help[] =
    "usage: jounce demo [--out-dir DIR]\n"
    "\n"
    "Runs the piecewise-linear quarter car (preset quarter-car-pwl) from x1 = 50 mm at rest\n"
    "for 3 s and writes DIR/trajectory.csv (t,x1,x2,x1_dot,x2_dot,dissipated,mode) and\n"
    "DIR/events.csv (t,guard,direction,from,to) and the figure DIR/demo.png (with its\n"
    "gnuplot script DIR/demo.gp). DIR defaults to jounce-demo.\n";

static int write_files(jn_ctx *ctx, const char *dir, const jn_system_desc *d, const jn_traj *tr) {
  char path[4096];
  cli_out *o = NULL;
  snprintf(path, sizeof path, "%s/trajectory.csv", dir);
  if (!(o = cli_out_open(ctx, path))) return jn_ctx_status(ctx);
  FILE *f = cli_out_file(o);
  cli_csv_header(f, d);
  for (long i = 0; i < jn_traj_len(tr); i++)
    cli_csv_row(f, jn_traj_t(tr, i), jn_traj_y(tr, i), d->n, jn_traj_branch(tr, i));
  int status = cli_out_commit(ctx, o);
  if (status != JN_OK) return status;
  snprintf(path, sizeof path, "%s/events.csv", dir);
  if (!(o = cli_out_open(ctx, path))) return jn_ctx_status(ctx);
  f = cli_out_file(o);
  fprintf(f, "t,guard,direction,from,to\n");
  for (long i = 0; i < jn_traj_n_events(tr); i++) {
    double t;
    int guard, dir_, from, to;
    char from_text[16], to_text[16]; /* the quarter car's int branches */
    jn_traj_event(tr, i, &t, &guard, &dir_, &from, &to);
    snprintf(from_text, sizeof from_text, "%d", from);
    snprintf(to_text, sizeof to_text, "%d", to);
    cli_csv_event(f, t, d->guard_names[guard], dir_, from_text, to_text);
  }
  return cli_out_commit(ctx, o);
}

/* Displacements, velocities and the damper branch over time, from the trajectory file. */
static int plot(jn_ctx *ctx, const char *dir) {
  char image[4096], data[4096];
  snprintf(image, sizeof image, "%s/demo.png", dir);
  snprintf(data, sizeof data, "%s/trajectory.csv", dir);
  const cli_plot_line pos[2] = {{"x1", "body x1", 0}, {"x2", "wheel x2", 0}};
  const cli_plot_line vel[2] = {{"x1_dot", "body x1_dot", 0}, {"x2_dot", "wheel x2_dot", 0}};
  const cli_plot_line br[1] = {{"mode", "damper branch: 0 compression, 1 rebound", 0}};
  const cli_plot_panel panels[3] = {{"displacement [m]", 1.0, 2, pos, 0},
                                    {"velocity [m/s]", 1.0, 2, vel, 0},
                                    {"branch [-]", 1.0, 1, br, 1}};
  const cli_plot_spec spec = {
      "quarter-car-pwl released from x1 = 50 mm", "t", "t [s]", 3, panels, 1.0};
  return cli_plot(ctx, image, data, &spec);
}

typedef struct {
  cli_common c;
  const char *dir;
} demo_args;

static const struct option own_options[] = {{"out-dir", required_argument, 0, CLI_OWN},
                                            {0, 0, 0, 0}};

static int own_option(void *args, int code, const char *arg) {
  (void)code; /* --out-dir is the only one */
  ((demo_args *)args)->dir = arg;
  return EXIT_OK;
}

static int demo(jn_ctx *ctx, const jn_model *unused, void *args) {
  const char *dir = ((demo_args *)args)->dir;
  (void)unused; /* the demo's model is its own: the preset quarter-car-pwl */
  if (mkdir(dir, 0777) != 0 && errno != EEXIST)
    return jn_fail(ctx, JN_ERR_IO, "%s: cannot create the directory: %s", dir, strerror(errno));
  jn_model *model = NULL;
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  jn_traj *tr = NULL;
  int status;
  if ((status = jn_model_load(ctx, "quarter-car-pwl", NULL, 0, 0, &model)) ||
      (status = jn_mech_system(ctx, jn_model_mech(model), JN_MECH_DISSIPATION, &sys)))
    goto cleanup;
  const jn_system_desc *d = jn_system_get_desc(sys);
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 3.0;
  double y0[5] = {0.05, 0, 0, 0, 0}, y[5];
  int b;
  if ((status = jn_sim_create(ctx, sys, &o, &sim)) || (status = jn_traj_create(ctx, d->n, &tr)))
    goto cleanup;
  jn_traj_attach(tr, sim);
  if ((status = jn_sim_run(sim, y0, y, &b)) || (status = write_files(ctx, dir, d, tr)))
    goto cleanup;

  const jn_sim_stats *st = jn_sim_get_stats(sim);
  const jn_mech *m = jn_model_mech(model);
  printf("jounce demo: quarter car with a piecewise-linear absorber (preset quarter-car-pwl)\n"
         "  body 592.25 kg, wheel 108.5 kg, spring 55000 N/m, tyre 258000 N/m,\n"
         "  damper 1000 N s/m in compression (V < 0), 3000 N s/m in rebound (V >= 0)\n"
         "  released at rest from x1 = 50 mm; 3 s; %s, rtol %g, atol %g\n\n",
         jn_integrator_name(st->integrator), o.rtol, o.atol);
  printf("  %-4s %-14s %-9s %s\n", "#", "t [s]", "V", "branch");
  for (long i = 0; i < jn_traj_n_events(tr); i++) {
    double t;
    int dir_, from, to;
    jn_traj_event(tr, i, &t, NULL, &dir_, &from, &to);
    printf("  %-4ld %-14.9f %-9s %d -> %d  (%s)\n", i + 1, t, dir_ > 0 ? "rises" : "falls", from,
           to, to ? "compression -> rebound" : "rebound -> compression");
  }
  double e0 = jn_mech_energy(m, y0), e1 = jn_mech_energy(m, y);
  printf("\n  energy %.4f J -> %.6f J; dissipated %.4f J (balance error %.1e)\n", e0, e1, y[4],
         (e0 - e1 - y[4]) / e0);
  printf("  %ld steps, %ld RHS and %ld Jacobian evaluations, %.1f ms\n", st->steps, st->rhs_evals,
         st->jac_evals, 1e3 * st->wall_time);
  printf("  wrote %s/trajectory.csv (%ld rows) and %s/events.csv (%ld switches)\n", dir,
         jn_traj_len(tr), dir, jn_traj_n_events(tr));
  if (plot(ctx, dir) == JN_OK)
    printf("  figure %s/demo.png (gnuplot script %s/demo.gp)\n", dir, dir);
  else
    printf("  no figure: %s\n", jn_ctx_errmsg(ctx));

cleanup:
  jn_traj_free(tr);
  jn_sim_free(sim);
  jn_system_free(sys);
  jn_model_free(model);
  return status;
}

static void defaults(void *args) {
  demo_args *a = args;
  a->dir = "jounce-demo";
}

CLI_COMMAND(cmd_demo, demo_args, .name = "demo", .help = demo_help, .own = own_options,
            .opt = own_option, .body = demo, .defaults = defaults);
