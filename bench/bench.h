/* The benchmark's cases, shared by the driver (bench/jn_bench.c) and the case builders
 * (bench/cases.c): a model in the mechanical form, its automaton, an initial state, the
 * simulated interval, the tolerance scale and the state components the error is measured on.
 * Nothing here is part of libjounce. */
#ifndef JOUNCE_BENCH_H
#define JOUNCE_BENCH_H

#include "jounce/jounce.h"

/* The reference runs: rtol of the reference and of its cross-check. */
#define BENCH_REF_RTOL 1e-13
/* The error is measured on BENCH_GRID intervals (BENCH_GRID + 1 points, t0 and t_end included)
 * and, for large chains, on at most BENCH_MAX_OBS coordinates (positions and velocities). */
#define BENCH_GRID 1000
#define BENCH_MAX_OBS 64

typedef struct {
  char name[48];
  char what[200];  /* one line for the table */
  char start[320]; /* how the initial state was made */
  jn_model *model; /* a preset, or NULL */
  jn_mech *own;    /* a chain built here, or NULL */
  const jn_mech *mech;
  jn_system *sys;
  int ndof, n; /* coordinates, states (2 ndof) */
  int n_guards;
  double *y0;
  double t_end;
  double atol_scale; /* atol = atol_scale * rtol */
  int stiff;         /* reference by BDF + KLU (checked by SDIRK), else Fehlberg 8(7) (Adams) */
  int n_obs;         /* observed coordinates; the states are obs[i] and ndof + obs[i] */
  int *obs;
} bench_case;

/* Case names: qc-pwl, qc-pwc, fc-pwl-heave, fc-pwl-roll, fc-smooth, chain-a-N, chain-b-N. */
int bench_case_open(jn_ctx *ctx, const char *name, bench_case *c);
void bench_case_close(bench_case *c);

#endif
