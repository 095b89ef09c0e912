/* Private layout of the core objects, shared by core/ and switching/ only. */
#ifndef JOUNCE_CORE_INTERNAL_H
#define JOUNCE_CORE_INTERNAL_H

#include "jounce/sim.h"

struct jn_system {
  jn_ctx *ctx;
  jn_system_desc d; /* pointers inside point at the copies below */
  char **names, **guard_names;
  int *colptr, *rowind, *guard_dir;
  /* The flow and the Jacobian over a bit vector, for every system: a wide system's own, or an
   * int system's flow and jac behind an adapter that hands them bits[0] (chosen once here, at
   * jn_system_create, so that the simulator has one path and no per-call choice). */
  jn_flow_bits_fn flow;
  jn_jac_bits_fn jac;
  void *flow_ud;
};

#endif
