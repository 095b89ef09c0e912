/* --road and --speed for the commands that drive a model over a road (cli/road_cli.c). */
#ifndef JOUNCE_CLI_ROAD_H
#define JOUNCE_CLI_ROAD_H

#include "jounce/jounce.h"

#define CLI_ROAD_HELP                                                                              \
  "  --road SPEC         a road profile under the road elements (repeatable; profiles add up):\n"  \
  "                      half-sine:height=70mm,length=0.5,at=1 | step | ramp | pothole | sine |\n" \
  "                      chirp | iso8608 | file:path=F.csv, each with track=left|right|both\n"     \
  "                      (docs/road.md); every kink and jump is a stop time of the integrator\n"   \
  "  --speed V           driving speed, m/s or with kmh (needed by profiles in distance)\n"        \
  "  --force SPEC        a harmonic force F sin(2 pi f t + phase) on one mass (repeatable):\n"     \
  "                      mass=NAME,amplitude=F,frequency=f[,phase=P] (N, Hz, rad)\n"

typedef struct {
  const char **specs;
  int n_specs;
  const char **forces; /* --force SPEC */
  int n_forces;
  double speed;
  int speed_given;
  jn_road *road;
  jn_mech *mech; /* the model's mechanical form on the road */
  double *stops;
  long n_stops;
} cli_road;

#define CLI_OUTPUTS_HELP                                                                           \
  "  --outputs LIST      more columns after mode, comma-separated: NAME_ddot (acceleration),\n"    \
  "                      U_EL, V_EL, F_EL (element deflection m, rate m/s, force N, tension\n"     \
  "                      positive), load_EL (tyre load N, static + dynamic, compression\n"         \
  "                      positive), r_EL (road height under a road element, m), kind (grid |\n"    \
  "                      switch); groups accel, U, V, F, load, road, all (docs/road.md)\n"

/* --outputs: the quantities and their values at a row. */
typedef struct {
  const char *list;
  jn_outputs *o;
  double *vals;
  const char **names;
  int n, kind_col;
} cli_outputs;

/* The quantities of --outputs on `mech` (the model's, or its copy on the road), with the static
 * loads from the model's gravity; a status, the message naming --outputs. */
int cli_outputs_setup(jn_ctx *ctx, cli_outputs *co, const jn_model *model, const jn_mech *mech);
/* Their values at a row (in co->vals). */
void cli_outputs_eval(cli_outputs *co, double t, const double *y, const jn_bits *bits, int kind);
void cli_outputs_free(cli_outputs *co);

/* One --road (is_speed 0) or --speed argument; an exit code. */
int cli_road_option(cli_road *r, const char *cmd, int is_speed, const char *arg);
/* One --force argument (kept, parsed against the model by cli_road_setup); an exit code. */
int cli_force_option(cli_road *r, const char *arg);
/* A --force SPEC, mass=NAME,amplitude=F[,frequency=f][,phase=P], against the coordinates of m:
 * the coordinate's index, the amplitude (N), the frequency (Hz; NAN when not given, which is
 * an error unless frequency_optional) and the phase (rad, default 0). A status; the message
 * names --force and the key. */
int cli_force_parse(jn_ctx *ctx, const jn_mech *m, const char *spec, int frequency_optional,
                    int *coord, double *amplitude, double *frequency, double *phase);
/* The mechanical form to simulate: the model's own without a road (no --road and no [road]
 * section) and without --force, else a copy on the road (--road's profiles, or the model
 * file's) and under the forces, with the road's stop times in (t0, t1). A status; the message
 * names the option. */
int cli_road_setup(jn_ctx *ctx, cli_road *r, const jn_model *model, double t0, double t1,
                   const jn_mech **mech);
void cli_road_opts(const cli_road *r, jn_sim_opts *o);
/* The road, its model copy and stop times (not the --road list, which is argv's). */
void cli_road_free(jn_ctx *ctx, cli_road *r);
/* The --road and --force lists (their strings are argv's: only the lists were allocated),
 * every command's release of them. */
void cli_road_lists_free(cli_road *r);

#endif
