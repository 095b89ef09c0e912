/* The simulator's private state, shared by the run loop (core/sim.c) and the integrator
 * back-ends (core/integrators.c). */
#ifndef JOUNCE_CORE_SIM_INTERNAL_H
#define JOUNCE_CORE_SIM_INTERNAL_H

#include <float.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>

#include "core/erk.h"
#include "core/internal.h"
#include "switching/switching.h"

typedef enum { FAM_CVODE, FAM_ARKODE, FAM_RK4, FAM_ERK } jn_family;

/* Crossings closer together than JN_SIMULTANEOUS (|t| + |h|), h the step, are one instant:
 * about a thousand roundoffs, ten times the integrators' own root tolerance (100 eps (|t| +
 * |h|) in CVODE, ARKODE and dop853), so that guards that cross together in exact arithmetic (a
 * symmetric start switches left and right dampers in pairs) give one event and one restart
 * however their located roots scatter, and far below any switch time the tolerances resolve. */
#define JN_SIMULTANEOUS (1e3 * DBL_EPSILON)

/* What a run's own diagnostics say about its answer (core/diagnose.c): warnings, each one
 * sentence, and the energy watch of a passive system. */
#define JN_DIAG_MAX 8
typedef struct {
  int n;
  char text[JN_DIAG_MAX][320];
  int energy_on;           /* the system is passive and has an energy */
  double e0, e_max, t_max; /* energy at t0, the largest seen after it and when */
} jn_diag;

/* A branch in a message: "0x" and the hexadecimal digits of up to 628 guards (longer masks
 * are cut, jn_bits_format). */
#define JN_SIM_BRANCH_TEXT 160

/* What one step ended with. */
enum { STEP_OK = 0, STEP_ROOT = 1, STEP_TSTOP = 2 };

struct jn_sim {
  jn_ctx *ctx;
  const jn_system *sys;
  jn_sim_opts opts;
  jn_family fam;
  int naive; /* the branch follows from the state: no root-finding, no restarts */
  SUNContext sunctx;
  void *mem; /* CVODE or ARKODE memory */
  N_Vector y, ytmp;
  SUNMatrix J;
  SUNLinearSolver LS;
  SUNNonlinearSolver NLS;
  sunindextype *colptr, *rowind; /* the pattern in SUNDIALS' index type */
  double *jac_values;            /* scratch for the dense path */
  double *g;                     /* guard values, for the naive branch */
  double *rk;                    /* RK4: k1..k4, y_n, f_n, f_{n+1}, scratch: 8 n */
  double rk_t, rk_h;             /* RK4: start and length of the last step */
  double rk_base;                /* RK4: the (re)start; step k ends at rk_base + k h_fixed */
  long rk_k;
  long rk_steps, rk_rhs;
  jn_erk *erk; /* dop853 and auto */
  /* the excursion watch of the SUNDIALS integrators (core/sim_excursion.c): the guards and
   * their slopes at the last step's ends and scratch (5 n_guards), crossing brackets, the
   * state at the step start and a shifted state (n each); x_ready: the start values hold */
  double *xg, *xlo, *xhi, *xy0, *xy;
  int x_ready, x_root; /* x_root: the last root was an excursion's (the run must go back) */
  int stiff_pending;   /* auto: DOP853 found the run stiff; BDF takes over at the next step */
  int *roots, *dirs, *fired_guard, *fired_dir;
  int wide;              /* the system's branch is a bit vector (jn_system_desc.wide) */
  int nwords;            /* JN_BITS_WORDS(n_guards), at least 1 */
  jn_bits *bits, *nbits; /* the branch as bits (for every system); scratch for naive runs */
  jn_bits *tbits;        /* the branch a located crossing leads to (switching/) */
  jn_bits *pbits;        /* the branch before the last switch (jn_event.from_bits) */
  /* the flow and the Jacobian over bits, the system's for every width (core/system.c) */
  jn_flow_bits_fn flow;
  jn_jac_bits_fn jac;
  void *flow_ud;
  jn_zeno zeno;
  long seg_steps; /* integrator steps since the last switch (the segment's length) */
  double *stops;  /* opts.stop_times sorted, without repeats */
  long n_stops;
  double t_seg;      /* where the integrator must stop next: a stop time or t_end */
  double t_accepted; /* the end of the last accepted step (or t0): where trouble began */
  /* the guard band (switching/): tau per guard, the shift of the level each crossing must
   * pass in the current branch, and scratch for the band's gradient */
  double *tau, *shift, *gband;
  jn_diag diag; /* the run's own diagnostics: the warnings (core/diagnose.c) */
  int branch, branch0;
  int initialised;
  int cb_status;       /* JN_OK, or the failure a callback recorded */
  char integ_msg[256]; /* the integrator's last error message, kept off stderr */
  /* why DOP853's last trial stage was rejected (a non-finite flow): the run's error where no
   * shorter step gets past it, never set in the context while the run goes on */
  char trial_msg[1024]; /* as long as the context's message */
  jn_output_fn out_fn;
  void *out_ud;
  jn_event_fn ev_fn;
  void *ev_ud;
  jn_sim_stats stats;
};

/* The branch that the signs of the guards at y give (systems with sign_branches), as bits
 * (bits has s->nwords words), for every system. */
int jn_sim_state_bits(jn_sim *s, double t, const double *y, jn_bits *bits);
/* The crossing directions that count in the current branch (CVODE's +1, -1, 0). */
int jn_sim_directions(jn_sim *s, int *dir);
/* The guards as the integrators see them: with the level moved by the band (switching/), so
 * that a guard inside what the tolerances resolve never reaches it and is never exactly zero. */
int jn_sim_guards(jn_sim *s, double t, const double *y, double *g);
/* After a (re)start at the state in s->y: s->dirs and the band's shifts for the new branch. */
int jn_sim_band_update(jn_sim *s, double t);

/* After a step [t0, *t] of CVODE or ARKODE that found no root: whether a guard left its side
 * of zero and came back inside it (core/sim_excursion.c). If so, *found = 1, *t and s->y
 * are moved back to the crossing and s->roots holds the guards that fired there. */
int jn_sim_excursions(jn_sim *s, double t0, double *t, int *found);

/* Optimised serial vector operations in v's ops table (core/kernels.c), bit for bit those
 * of SUNDIALS' serial vectors; not installed when opts.stock_kernels is set. */
void jn_kernels_install(N_Vector v);
/* The same for the sparse matrix of the Newton iteration, and KLU keeping its analysis. */
void jn_kernels_install_matrix(SUNMatrix A);
void jn_kernels_install_klu(SUNLinearSolver S);

/* The run's diagnostics (core/diagnose.c): at the start (tolerances, the fixed step's
 * stability, the energy at t0), at every output point and event (the energy), at the end. */
int jn_diag_start(jn_sim *s, double t0, const double *y0);
void jn_diag_observe(jn_sim *s, double t, const double *y);
void jn_diag_finish(jn_sim *s);

/* The integrator back-ends. */
int jn_integ_create(jn_sim *s);                        /* at jn_sim_create: the memory */
int jn_integ_start(jn_sim *s);                         /* at every run, first: auto's choice */
int jn_integ_init(jn_sim *s, double t0);               /* at the first run: solvers, root-finding */
int jn_integ_reinit(jn_sim *s, double t);              /* at every (re)start, in s->branch */
int jn_integ_continue(jn_sim *s, double t);            /* a switch without re-initialisation */
int jn_integ_step(jn_sim *s, double t_end, double *t); /* STEP_* or a JN_ERR_* status */
int jn_integ_dky(jn_sim *s, double t, N_Vector out);   /* dense output inside the last step */
int jn_integ_deriv(jn_sim *s, double t, N_Vector out); /* its derivative (CVODE, ARKODE) */
double jn_integ_dense_end(jn_sim *s);                  /* where that dense output ends */
double jn_integ_last_step(jn_sim *s);
int jn_integ_root_info(jn_sim *s, int *roots);
/* The failure "more than max_steps steps since the last switch", in the integrator's words. */
int jn_integ_fail_steps(jn_sim *s, double t);
void jn_integ_harvest(jn_sim *s); /* adds the integrator's counters to s->stats */
void jn_integ_free(jn_sim *s);

#endif
