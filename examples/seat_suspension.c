/* A downstream program: a driver's seat on a quarter car, a model jounce does not ship. Three
 * masses (seat, body, wheel) in a chain to the road; the seat has a piecewise-linear damper,
 * the suspension a piecewise-cubic one. It simulates a release from a body displacement with
 * every switch located, then computes the first nonlinear normal mode of the branch the run
 * starts in and how far the final state is from it. Only the public headers are used. */
#include <jounce/jounce.h>
#include <stdio.h>

static int add(jn_mech *m, const char *name, int a, int b, const jn_law *law) {
  int coord[2] = {a, b};
  double coef[2] = {1.0, -1.0};
  return jn_mech_add_element(m, name, b < 0 ? 1 : 2, coord, coef, law);
}

static int on_event(const jn_event *ev, void *ud) {
  (void)ud;
  printf("  switch at t = %.9f s: branch %d -> %d\n", ev->t, ev->from, ev->to);
  return 0;
}

int main(void) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *m = NULL;
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  jn_nnm *nnm = NULL;
  int rc = 1;
  if (!ctx) return 1;
  jn_law seat = {0}, susp = {0}, tyre = {0};
  seat.k[1] = 8000, seat.damper = JN_DAMPER_PIECEWISE_LINEAR, seat.c1[0] = 300, seat.c1[1] = 900;
  susp.k[1] = 55000, susp.k[3] = 5.5e6, susp.damper = JN_DAMPER_PIECEWISE_CUBIC;
  susp.c1[0] = 1000, susp.c1[1] = 3000, susp.c3[0] = 4000, susp.c3[1] = 12000;
  tyre.k[1] = 258000;
  if (jn_mech_create(ctx, 3, &m) || jn_mech_set_coord(m, 0, "seat", 80) ||
      jn_mech_set_coord(m, 1, "body", 512) || jn_mech_set_coord(m, 2, "wheel", 108.5) ||
      add(m, "seat_mount", 0, 1, &seat) || add(m, "suspension", 1, 2, &susp) ||
      add(m, "tyre", 2, -1, &tyre) || jn_mech_system(ctx, m, 0, &sys))
    goto cleanup;
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 2.0;
  double y0[6] = {0.0, 0.04, 0.0, 0.0, 0.0, 0.0}, y[6];
  if (jn_sim_create(ctx, sys, &o, &sim)) goto cleanup;
  jn_sim_set_event_handler(sim, on_event, NULL);
  printf("seat on a quarter car, released from body = 40 mm:\n");
  if (jn_sim_run(sim, y0, y, NULL)) goto cleanup;
  const jn_sim_stats *st = jn_sim_get_stats(sim);
  printf("%ld switches, %ld steps; final seat %.3g m, body %.3g m\n", st->events, st->steps, y[0],
         y[1]);
  int branch = jn_sim_initial_branch(sim);
  if (jn_nnm_create(ctx, m, branch, 1, -1, 5, &nnm)) goto cleanup;
  printf("NNM 1 of branch %d: %.4f Hz, master %s; final state's deviation from it %.3g\n", branch,
         jn_nnm_omega(nnm, 0) / 6.283185307179586, jn_mech_coord_name(m, jn_nnm_master(nnm, 0)),
         jn_nnm_deviation(nnm, y, NULL));
  rc = 0;

cleanup:
  if (rc) fprintf(stderr, "seat_suspension: %s\n", jn_ctx_errmsg(ctx));
  jn_nnm_free(nnm);
  jn_sim_free(sim);
  jn_system_free(sys);
  jn_mech_free(m);
  jn_ctx_free(ctx);
  return rc;
}
