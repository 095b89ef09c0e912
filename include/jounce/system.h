/* The hybrid automaton a model hands to the simulator: n continuous states with names, a
 * discrete branch (a small integer; for k two-branch dampers a k-bit mask), a smooth flow and
 * an analytic sparse Jacobian per branch, guards with directions, and a transition rule with
 * an optional reset map. A model author fills a jn_system_desc with plain C functions over a
 * `void *` parameter block; nothing about the integrator appears here. */
#ifndef JOUNCE_SYSTEM_H
#define JOUNCE_SYSTEM_H

#include <stddef.h>
#include <stdint.h>

#include "jounce/ctx.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A branch is an int: for k two-branch guards a k-bit mask, so at most JN_BRANCH_MAX_BITS of
 * them. A system with more guards (a chain with a piecewise damper at every mass) describes
 * its branch as a bit vector instead, a "wide" branch: bit j (guard j) is bit j % 64 of word
 * j / 64 of an array of JN_BITS_WORDS(n_guards) jn_bits. */
#define JN_BRANCH_MAX_BITS 30
typedef uint64_t jn_bits;
#define JN_BITS_WORDS(n_guards) (((n_guards) + 63) / 64)
#define JN_BITS_GET(bits, j) ((int)(((bits)[(j) >> 6] >> ((j)&63)) & 1u))

/* A branch as text, for any number of guards: a decimal integer (the int form, bit j of the
 * number = guard j), or "0x" and hexadecimal digits of any length for the same mask (the last
 * digit holds guards 0-3). jn_bits_parse fills JN_BITS_WORDS(n_guards) words (at least one)
 * and fails (JN_ERR_INPUT) on anything else or on a bit beyond the guards. jn_bits_format
 * writes the decimal form where the mask is below 2^30, the hexadecimal one otherwise, and
 * returns the length it needs (as snprintf; the text is cut to fit len). */
JN_API int jn_bits_parse(const char *text, int n_guards, jn_bits *bits);
JN_API int jn_bits_format(const jn_bits *bits, int n_guards, char *buf, size_t len);

/* Direction of a guard crossing that counts as an event. */
enum { JN_DIR_FALLING = -1, JN_DIR_EITHER = 0, JN_DIR_RISING = 1 };

/* y' = f(t, y) in `branch`. Return 0 on success, non-zero to stop the run. */
typedef int (*jn_flow_fn)(double t, const double *y, double *ydot, int branch, void *user_data);

/* The Jacobian df/dy in `branch`, written as the nnz values of the CSC pattern given in the
 * description (column by column, rows ascending within a column). */
typedef int (*jn_jac_fn)(double t, const double *y, double *values, int branch, void *user_data);

/* The n_guards guard functions g_j(t, y) in `branch`; an event is a zero crossing. */
typedef int (*jn_guard_fn)(double t, const double *y, double *g, int branch, void *user_data);

/* Optional: the crossing directions that count in `branch` (dir[j] one of JN_DIR_*). When
 * absent, the fixed `guard_dir` of the description applies in every branch. */
typedef int (*jn_guard_dir_fn)(int branch, int *dir, void *user_data);

/* The next branch after guards fired at (t, y): fired[j] is +1 (rising), -1 (falling) or 0.
 * Returning *next == branch means the crossing changes nothing (no event is recorded). */
typedef int (*jn_transition_fn)(double t, const double *y, const int *fired, int branch, int *next,
                                void *user_data);

/* Optional reset map, applied after the transition: y is updated in place. Identity when
 * absent. */
typedef int (*jn_reset_fn)(double t, double *y, int from, int to, void *user_data);

/* Optional: the branch the motion starts in at (t0, y0). Needed where a guard is exactly zero
 * at t0 (a start from rest); the simulator never records an event at t0. When absent, the
 * branch given in the simulation options is used. */
typedef int (*jn_branch_fn)(double t, const double *y, int *branch, void *user_data);

/* The flow, the Jacobian and the start rule of a system with wide branches: the branch is the
 * bit vector `bits` (see JN_BITS_WORDS). */
typedef int (*jn_flow_bits_fn)(double t, const double *y, double *ydot, const jn_bits *bits,
                               void *user_data);
typedef int (*jn_jac_bits_fn)(double t, const double *y, double *values, const jn_bits *bits,
                              void *user_data);
typedef int (*jn_branch_bits_fn)(double t, const double *y, jn_bits *bits, void *user_data);
/* The optional rules of a system with wide branches, the same as the int ones above with the
 * branch as bits: the guards of a branch (when they depend on it: a held stop's guard is its
 * force), the crossing directions that count in it, the transition rule (`to` holds
 * JN_BITS_WORDS(n_guards) words, a copy of `from` on entry; leaving it equal to `from` means
 * the crossing changes nothing) and the reset map applied after it. */
typedef int (*jn_guard_bits_fn)(double t, const double *y, double *g, const jn_bits *bits,
                                void *user_data);
typedef int (*jn_guard_dir_bits_fn)(const jn_bits *bits, int *dir, void *user_data);
typedef int (*jn_transition_bits_fn)(double t, const double *y, const int *fired,
                                     const jn_bits *from, jn_bits *to, void *user_data);
typedef int (*jn_reset_bits_fn)(double t, double *y, const jn_bits *from, const jn_bits *to,
                                void *user_data);

/* The energy of the state y (the first n values). */
typedef double (*jn_energy_fn)(const double *y, void *user_data);

typedef struct {
  int n;                    /* number of continuous states */
  const char *const *names; /* n state names (copied) */
  int n_branches;           /* branches are 0 .. n_branches - 1 */
  int n_guards;
  const int *guard_dir;           /* n_guards entries, JN_DIR_*; NULL = JN_DIR_EITHER for all */
  const char *const *guard_names; /* n_guards names (copied); NULL = "g0", "g1", ... */
  /* Jacobian sparsity, CSC, the same in every branch (the union of the branches' patterns).
   * It must contain the whole diagonal, so that I - gamma J keeps the pattern. */
  int nnz;
  const int *colptr; /* n + 1 */
  const int *rowind; /* nnz */
  double min_period; /* shortest period of the system, s (> 0); sets the chattering window */
  /* Non-zero when branch bit j is 1 exactly where g_j >= 0 (at most 30 guards). Then the
   * branch follows from the state, which the naive baselines (no root-finding) rely on. With
   * no transition rule (and no guard_dirs, no reset) the simulator applies the sign rule of
   * wide branches to it: with bit j set only a falling crossing counts, with it clear only a
   * rising one, and a crossing flips bit j (switching/ owns that rule). */
  int sign_branches;
  jn_flow_fn flow;
  jn_jac_fn jac;
  jn_guard_fn guards;          /* may be NULL when n_guards == 0 */
  jn_guard_dir_fn guard_dirs;  /* optional */
  jn_transition_fn transition; /* may be NULL when n_guards == 0, or for the sign rule */
  jn_reset_fn reset;           /* optional */
  jn_branch_fn initial_branch; /* optional */
  void *user_data;             /* referenced by the system */
  /* Optional: called on user_data by jn_system_free, for systems that own their block. */
  void (*free_user_data)(void *user_data);
  /* Wide branches, for more than JN_BRANCH_MAX_BITS guards: wide = 1, and flow_bits and
   * jac_bits (and optionally initial_bits, else every bit starts clear) replace flow, jac and
   * initial_branch; n_branches is 0, and the int rules (guard_dirs, transition, reset) must be
   * NULL. Their bit forms below are optional as the int ones are: guards_bits replaces guards
   * where the guards depend on the branch (else guards is called with branch -1);
   * guard_dirs_bits gives the directions of a branch (else guard_dir, or the sign rule's);
   * without transition_bits the system is a sign automaton (sign_branches must be 1: bit j is
   * set exactly where g_j >= 0, a crossing of guard j flips bit j, and with bit j set only a
   * falling crossing counts, with it clear only a rising one), with it the rule is the
   * system's and reset_bits (optional, identity when absent) is applied after it. The
   * simulator reports the bits in events (jn_event.from_bits, to_bits) and jn_sim_branch_bits,
   * the int form only where the mask is below 2^30 (-1 otherwise). It calls one flow over bits
   * for every system: an int system's flow and jac are adapted once, by jn_system_create.
   * switching/ owns applying these rules, for int and wide branches alike. */
  int wide;
  jn_flow_bits_fn flow_bits;
  jn_jac_bits_fn jac_bits;
  jn_branch_bits_fn initial_bits;
  jn_guard_bits_fn guards_bits;
  jn_guard_dir_bits_fn guard_dirs_bits;
  jn_transition_bits_fn transition_bits;
  jn_reset_bits_fn reset_bits;
  /* Optional: the system's energy at the state y. With `passive` set (nothing feeds energy
   * in: no forcing, every element conservative or dissipative, in every branch), the energy
   * can only fall along the exact motion, and the simulator warns when a run's rises
   * (jn_sim_warning). A forced system leaves passive 0. */
  jn_energy_fn energy;
  int passive;
  /* Optional: the times in (t0, t1) where the system's forcing kinks or jumps (a road's
   * features under its wheels). It writes the first `cap` of them to `times` (NULL when cap
   * is 0) in any order and returns how many there are (< 0 on failure). Every simulator of
   * the system stops at them as at jn_sim_opts.stop_times, so that a caller who drives a
   * model never has to pass them. */
  long (*stop_times)(double t0, double t1, double *times, long cap, void *user_data);
} jn_system_desc;

typedef struct jn_system jn_system;

/* Validates and copies the description (names, pattern); user_data is referenced, not
 * copied, and must outlive the system (or be handed over with free_user_data). On failure
 * free_user_data is not called: the caller still owns the block. */
JN_API int jn_system_create(jn_ctx *ctx, const jn_system_desc *desc, jn_system **out);
JN_API void jn_system_free(jn_system *sys);

JN_API const jn_system_desc *jn_system_get_desc(const jn_system *sys);
/* Index of the state called `name`, or -1. */
JN_API int jn_system_state_index(const jn_system *sys, const char *name);

#ifdef __cplusplus
}
#endif
#endif
