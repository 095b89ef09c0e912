/* Private layout of the core objects, shared by core/ and switching/ only. */
#ifndef JOUNCE_CORE_INTERNAL_H
#define JOUNCE_CORE_INTERNAL_H

#include "jounce/sim.h"

struct jn_system {
  jn_ctx *ctx;
  jn_system_desc d; /* pointers inside point at the copies below */
  char **names, **guard_names;
  int *colptr, *rowind, *guard_dir;
};

#endif
