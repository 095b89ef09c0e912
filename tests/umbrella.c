/* A library user's program: it includes nothing of jounce but the umbrella header, is built
 * with only include/ on the include path, links the shared library, and names one function of
 * every public header, so it stops compiling or linking when jounce.h misses a header or
 * libjounce.so hides a public function. It also checks the restart policy's name <-> enum
 * mapping against the names sim.h documents, and the library's one pi against acos(-1). */
#include <jounce/jounce.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#ifndef JN_API
#error "jounce.h does not bring JN_API (jounce/export.h)"
#endif

/* One function of each public header, taken by address so that the linker resolves each. */
typedef void (*any_fn)(void);
static const any_fn one_of_each[] = {
    (any_fn)jn_ctx_create,        /* ctx.h */
    (any_fn)jn_mech_create,       /* mech.h */
    (any_fn)jn_model_load,        /* model.h */
    (any_fn)jn_modes_undamped,    /* modes.h */
    (any_fn)jn_nnm_create,        /* nnm.h */
    (any_fn)jn_nnm_file_read,     /* nnm_file.h */
    (any_fn)jn_nnm_param_create,  /* nnm_param.h */
    (any_fn)jn_settle_run,        /* settle.h */
    (any_fn)jn_sim_create,        /* sim.h */
    (any_fn)jn_skeleton_create,   /* skeleton.h */
    (any_fn)jn_system_create,     /* system.h */
    (any_fn)jn_restart_from_name, /* sim.h, restart policy */
};

static int fails;
static void check(int ok, const char *what) {
  if (!ok) {
    printf("umbrella: FAIL %s\n", what);
    fails++;
  }
}

int main(void) {
  for (size_t i = 0; i < sizeof one_of_each / sizeof *one_of_each; i++)
    check(one_of_each[i] != NULL, "a public function resolved to NULL");
  /* the limits header: pi to double precision, the state bound twice the coordinate bound */
  check(fabs(JN_PI - acos(-1.0)) <= 4.5e-16, "JN_PI is pi");
  check(JN_NNM_MAX_STATES == 2 * JN_NNM_MAX_COORDS, "states = 2 coordinates");

  /* the names sim.h documents, in enum order */
  static const char *const names[] = {"reinit", "keep-step", "continue", "auto"};
  check(JN_RESTART_COUNT == 4, "four restart policies");
  for (int r = 0; r < JN_RESTART_COUNT; r++) {
    jn_restart back = JN_RESTART_COUNT;
    check(strcmp(jn_restart_name((jn_restart)r), names[r]) == 0, "restart name");
    check(jn_restart_from_name(names[r], &back) == JN_OK && back == (jn_restart)r,
          "restart from name");
  }
  jn_restart untouched = JN_RESTART_AUTO;
  check(jn_restart_from_name("Reinit", &untouched) == JN_ERR_INPUT && untouched == JN_RESTART_AUTO,
        "unknown restart name rejected, output untouched");
  check(jn_restart_from_name(NULL, &untouched) == JN_ERR_INPUT, "NULL restart name rejected");
  check(strcmp(jn_restart_name(JN_RESTART_COUNT), "unknown") == 0, "out-of-range restart");

  /* and the library answers through the shared object */
  jn_ctx *ctx = jn_ctx_create(NULL);
  check(ctx != NULL, "context");
  jn_ctx_free(ctx);
  check(strlen(jn_version()) > 0, "version");
  if (fails) return 1;
  printf("umbrella: jounce.h alone gives every public header; restart names round-trip\n");
  return 0;
}
