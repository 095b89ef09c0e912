/* The full car (eq. 2.1-2.3) and its options: the structure of H against the paper's signs,
 * every one of the 16 damper branches' (and 256 with unilateral tyres) analytic sparse
 * Jacobians against central differences of the flow, left-right and front-rear symmetry of
 * the motion, the linearised twins of every car preset, the energy balance, and switch times
 * (dampers, lift-off and touch-down) and trajectories against an independent fixed-step RK4
 * integration of eq. (2.3) written out here, with every switch located by bisection on the
 * RK4 step. Parameters of the reference are typed in from the design notes' tables. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jacobian_fd.h"
#include "jounce/jounce.h"
#include "testutil.h"

#define NS 14 /* 7 positions, 7 velocities */
#define DEG (3.14159265358979323846 / 180)

static double rnd(unsigned *s) {
  *s = *s * 1103515245u + 12345u;
  return ((*s >> 8) & 0xffffff) / (double)0xffffff * 2.0 - 1.0;
}

static jn_model *load(jn_ctx *ctx, const char *name, const char *const *sets, int n_sets,
                      unsigned flags) {
  jn_model *model = NULL;
  int status = jn_model_load(ctx, name, sets, n_sets, flags, &model);
  if (status != JN_OK) print_error("%s: %s\n", name, jn_ctx_errmsg(ctx));
  assert_int_equal(status, JN_OK);
  return model;
}

/* ---- structure ------------------------------------------------------------------------- */

static void test_structure(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = load(ctx, "full-car-pwl", NULL, 0, 0);
  const jn_mech *m = jn_model_mech(model);
  static const char *const names[7] = {"z", "alpha", "beta", "x1", "x2", "x3", "x4"};
  const double mass[7] = {2369, 4108, 938, 77, 77, 108.5, 108.5};
  assert_string_equal(jn_model_type(model), "full-car");
  assert_int_equal(jn_mech_ndof(m), 7);
  for (int i = 0; i < 7; i++) {
    assert_string_equal(jn_mech_coord_name(m, i), names[i]);
    assert_close(jn_mech_mass(m, i), mass[i], 0);
  }
  /* eq. (2.1) with Table 1: U_i = H_i q - x_i */
  const double l1 = 1.459, l2 = 1.486, d1 = 0.868, d2 = 0.837;
  const double H[4][3] = {{1, -l1, d1}, {1, -l1, -d1}, {1, l2, d2}, {1, l2, -d2}};
  assert_int_equal(jn_mech_n_elements(m), 8);
  for (int e = 0; e < 8; e++) {
    double dense[7] = {0};
    const int *coord;
    const double *coef;
    int nt = jn_mech_element_row(m, e, &coord, &coef);
    for (int k = 0; k < nt; k++)
      dense[coord[k]] = coef[k];
    for (int i = 0; i < 7; i++) {
      double want;
      if (e < 4)
        want = i < 3 ? H[e][i] : (i == 3 + e ? -1.0 : 0.0);
      else
        want = i == 3 + (e - 4) ? 1.0 : 0.0;
      assert_close(dense[i], want, 0);
    }
  }
  /* the four guards are V_1..V_4 in corner order: 16 branches */
  assert_int_equal(jn_mech_n_guards(m), 4);
  for (int j = 0; j < 4; j++) {
    assert_int_equal(jn_mech_guard_element(m, j), j);
    assert_false(jn_mech_guard_is_contact(m, j));
  }
  /* A pure roll beta > 0 lifts the left side: left corners (1, 3) extend, right (2, 4)
   * compress; a pure pitch alpha > 0 (nose down) compresses the front and extends the rear. */
  double y[NS] = {0}, U[8], V[8];
  y[2] = 0.05;
  jn_mech_deflections(m, y, U, V);
  assert_true(U[0] > 0 && U[2] > 0 && U[1] < 0 && U[3] < 0);
  assert_close(U[0], d1 * 0.05, 1e-15);
  assert_close(U[3], -d2 * 0.05, 1e-15);
  y[2] = 0, y[1] = 0.05;
  jn_mech_deflections(m, y, U, V);
  assert_true(U[0] < 0 && U[1] < 0 && U[2] > 0 && U[3] > 0);
  /* the laws: front 55000 U + 1e6 U^3 + 1e10 U^7, damper 700 / 2100; rear 60000, 900 / 2700 */
  const jn_law *f = jn_mech_element_law(m, 0), *r = jn_mech_element_law(m, 3);
  assert_close(f->k[1], 55000, 0);
  assert_close(f->k[3], 1e6, 0);
  assert_close(f->k[7], 1e10, 0);
  assert_close(r->k[7], 1.2e10, 0);
  assert_close(f->c1[0], 700, 0);
  assert_close(f->c1[1], 2100, 0);
  assert_close(r->c1[0], 900, 0);
  assert_close(r->c1[1], 2700, 0);
  assert_close(jn_mech_element_law(m, 4)->k[1], 258000, 0);
  jn_model_free(model);

  /* unilateral tyres: four more guards, bits 4..7, preloads from the static axle loads */
  const char *sets[] = {"tyre.contact=unilateral"};
  model = load(ctx, "full-car-pwl", sets, 1, 0);
  m = jn_model_mech(model);
  assert_int_equal(jn_mech_n_guards(m), 8);
  const double g = 9.81, F0f = 2369 * g * l2 / (l1 + l2) / 2 + 77 * g,
               F0r = 2369 * g * l1 / (l1 + l2) / 2 + 108.5 * g;
  for (int j = 4; j < 8; j++) {
    assert_int_equal(jn_mech_guard_element(m, j), j);
    assert_true(jn_mech_guard_is_contact(m, j));
    const jn_law *t = jn_mech_element_law(m, j);
    assert_true(t->contact);
    assert_close(t->preload, j < 6 ? F0f : F0r, 1e-9);
  }
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_system(ctx, m, 0, &sys), JN_OK);
  assert_int_equal(jn_system_get_desc(sys)->n_branches, 256);
  assert_string_equal(jn_system_get_desc(sys)->guard_names[5], "tyre2");
  /* wheel 1 raised above its lift height (F0 / c_t = 25.7 mm) starts lifted; as for the
   * dampers, bit j is set exactly where guard j is >= 0 */
  double yl[NS] = {0}, gl[8];
  yl[3] = 0.03;
  const jn_system_desc *dl = jn_system_get_desc(sys);
  assert_int_equal(dl->guards(0, yl, gl, 0, dl->user_data), 0);
  int bl = jn_mech_initial_branch(m, yl);
  for (int j = 4; j < 8; j++) {
    assert_int_equal((bl >> j) & 1, j == 4);
    assert_true(j == 4 ? gl[j] > 0 : gl[j] < 0);
  }
  assert_close(gl[4], 258000 * 0.03 - F0f, 1e-9);
  jn_system_free(sys);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

/* ---- Jacobians --------------------------------------------------------------------------- */

/* Max over branches and random states of |J - FD| / (|FD| + 1) and the largest FD entry
 * outside the pattern. */
static void check_jacobians(const char *name, const char *const *sets, int n_sets,
                            double *worst_out) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = load(ctx, name, sets, n_sets, 0);
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_system(ctx, jn_model_mech(model), 0, &sys), JN_OK);
  const jn_system_desc *d = jn_system_get_desc(sys);
  assert_int_equal(d->n, NS);
  unsigned seed = 12345;
  double worst = 0.0;
  for (int b = 0; b < d->n_branches; b++)
    for (int trial = 0; trial < 3; trial++) {
      double y[NS];
      for (int i = 0; i < NS; i++)
        y[i] = (i < 7 ? 0.08 : 0.8) * rnd(&seed);
      double err = jn_test_jacobian_worst(d, y, b, 1e-6, 0.0, JN_FD_SCALE_FD);
      if (!(err <= worst) && !isnan(worst)) worst = err;
    }
  print_message("%s%s%s: %d branches, worst |J - FD| / (|FD| + 1) = %.3g\n", name,
                n_sets ? " " : "", n_sets ? sets[0] : "", d->n_branches, worst);
  assert_true(worst < 1e-6);
  *worst_out = worst;
  jn_system_free(sys);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

static void test_jacobian_all_branches(void **state) {
  (void)state;
  double w;
  check_jacobians("full-car-pwc", NULL, 0, &w);
  check_jacobians("full-car-pwl", NULL, 0, &w);
  const char *sets[] = {"tyre.contact=unilateral"};
  check_jacobians("full-car-pwc", sets, 1, &w);
}

/* ---- simulation helpers ------------------------------------------------------------------ */

static jn_traj *run_with(jn_ctx *ctx, const jn_system *sys, const double *y0, double t_end,
                         double dt_out, double rtol, double atol, jn_integrator integ) {
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.integrator = integ;
  o.t_end = t_end;
  o.dt_out = dt_out;
  if (rtol > 0) o.rtol = rtol, o.atol = atol;
  jn_sim *sim = NULL;
  jn_traj *tr = NULL;
  assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_OK);
  assert_int_equal(jn_traj_create(ctx, jn_system_get_desc(sys)->n, &tr), JN_OK);
  jn_traj_attach(tr, sim);
  int status = jn_sim_run(sim, y0, NULL, NULL);
  if (status != JN_OK) print_error("%s\n", jn_ctx_errmsg(ctx));
  assert_int_equal(status, JN_OK);
  jn_sim_free(sim);
  return tr;
}

static jn_traj *run(jn_ctx *ctx, const jn_system *sys, const double *y0, double t_end,
                    double dt_out, double rtol, double atol) {
  return run_with(ctx, sys, y0, t_end, dt_out, rtol, atol, JN_INT_AUTO);
}

/* A heave start keeps the car left-right symmetric: beta, x1 - x2 and x3 - x4 stay zero. */
static void test_heave_symmetry(void **state) {
  (void)state;
  static const char *const presets[] = {"full-car", "full-car-pwl", "full-car-pwc"};
  for (int p = 0; p < 3; p++) {
    jn_ctx *ctx = jn_ctx_create(NULL);
    jn_model *model = load(ctx, presets[p], NULL, 0, 0);
    jn_system *sys = NULL;
    assert_int_equal(jn_mech_system(ctx, jn_model_mech(model), 0, &sys), JN_OK);
    double y0[NS] = {0.1};
    jn_traj *tr = run(ctx, sys, y0, 5.0, 1e-3, 0, 0);
    double worst = 0.0, x1max = 0.0;
    for (long i = 0; i < jn_traj_len(tr); i++) {
      const double *y = jn_traj_y(tr, i);
      worst = fmax(worst, fmax(fabs(y[2]), fabs(y[9])));
      worst = fmax(worst, fmax(fabs(y[3] - y[4]), fabs(y[5] - y[6])));
      worst = fmax(worst, fmax(fabs(y[10] - y[11]), fabs(y[12] - y[13])));
      x1max = fmax(x1max, fabs(y[3]));
    }
    print_message("%s heave: max |beta|, |x1 - x2|, |x3 - x4| (and rates) = %.3g; max |x1| = "
                  "%.3g\n",
                  presets[p], worst, x1max);
    assert_true(x1max > 1e-3); /* the wheels do move */
    assert_true(worst <= 1e-12);
    jn_traj_free(tr);
    jn_system_free(sys);
    jn_model_free(model);
    jn_ctx_free(ctx);
  }
}

/* A car whose rear is a copy of its front (l2 = l1, same masses, springs, dampers) heaves
 * without pitching. */
static void test_front_rear_identical(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  const char *sets[] = {"geometry.l2=1.459",
                        "rear.unsprung_mass=77",
                        "rear.k1=55000",
                        "rear.k3=1.0e6",
                        "rear.k7=1.0e10",
                        "rear.c1_compression=700",
                        "rear.c3_compression=2800",
                        "rear.c1_rebound=2100",
                        "rear.c3_rebound=8400"};
  jn_model *model = load(ctx, "full-car-pwc", sets, 9, 0);
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_system(ctx, jn_model_mech(model), 0, &sys), JN_OK);
  double y0[NS] = {0.1};
  jn_traj *tr = run(ctx, sys, y0, 5.0, 1e-3, 0, 0);
  double worst = 0.0;
  for (long i = 0; i < jn_traj_len(tr); i++) {
    const double *y = jn_traj_y(tr, i);
    worst = fmax(worst, fmax(fabs(y[1]), fabs(y[8])));
    worst = fmax(worst, fabs(y[3] - y[5]));
  }
  print_message("identical axles, heave: max |alpha|, |alpha'|, |x1 - x3| = %.3g\n", worst);
  assert_true(worst <= 1e-12);
  jn_traj_free(tr);
  jn_system_free(sys);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

/* ---- linearised twins -------------------------------------------------------------------- */

static void test_linearized_presets(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  int checked = 0;
  for (int p = 0; p < jn_model_n_presets(); p++) {
    const char *name = jn_model_preset_name(p);
    for (int uni = 0; uni < 2; uni++) {
      const char *sets[] = {"tyre.contact=unilateral"};
      int is_full = strncmp(name, "full-car", 8) == 0;
      if (!is_full && strncmp(name, "quarter-car", 11) != 0) continue;
      if (uni && !is_full) continue;
      jn_model *nl = load(ctx, name, sets, uni, 0);
      jn_model *lin = load(ctx, name, sets, uni, JN_MODEL_LINEARIZED);
      const jn_mech *a = jn_model_mech(nl), *b = jn_model_mech(lin);
      assert_int_equal(jn_mech_n_guards(b), 0);
      assert_int_equal(jn_mech_n_elements(a), jn_mech_n_elements(b));
      for (int e = 0; e < jn_mech_n_elements(b); e++) {
        const jn_law *la = jn_mech_element_law(a, e), *lb = jn_mech_element_law(b, e);
        assert_close(lb->k[1], la->k[1], 0);
        for (int k = 2; k <= JN_SPRING_MAX_DEGREE; k++)
          assert_close(lb->k[k], 0, 0);
        assert_false(lb->contact);
        assert_close(lb->preload, 0, 0);
        if (la->damper == JN_DAMPER_NONE) {
          assert_int_equal(lb->damper, JN_DAMPER_NONE);
          continue;
        }
        assert_int_equal(lb->damper, JN_DAMPER_LINEAR);
        assert_close(lb->c1[0], 0.5 * (la->c1[0] + la->c1[1]), 1e-12);
        assert_close(lb->c1[1], lb->c1[0], 0);
        assert_close(lb->c3[0], 0, 0);
        assert_close(lb->c3[1], 0, 0);
      }
      /* an ordinary linear ODE: one branch, no guards, f(a y1 + y2) = a f(y1) + f(y2) */
      jn_system *sys = NULL;
      assert_int_equal(jn_mech_system(ctx, b, 0, &sys), JN_OK);
      const jn_system_desc *d = jn_system_get_desc(sys);
      assert_int_equal(d->n_branches, 1);
      assert_int_equal(d->n_guards, 0);
      unsigned seed = 99;
      double y1[NS], y2[NS], y3[NS], f1[NS], f2[NS], f3[NS], s = 2.7;
      for (int i = 0; i < d->n; i++) {
        y1[i] = 0.1 * rnd(&seed);
        y2[i] = 0.1 * rnd(&seed);
        y3[i] = s * y1[i] + y2[i];
      }
      d->flow(0, y1, f1, 0, d->user_data);
      d->flow(0, y2, f2, 0, d->user_data);
      d->flow(0, y3, f3, 0, d->user_data);
      for (int i = 0; i < d->n; i++)
        assert_close(f3[i], s * f1[i] + f2[i], 1e-9 * (fabs(f3[i]) + 1));
      jn_system_free(sys);
      jn_model_free(nl);
      jn_model_free(lin);
      checked++;
    }
  }
  assert_int_equal(checked, 3 + 3 + 3); /* 3 quarter cars, 3 full cars x 2 contacts */
  /* the design notes' mean damping: front (700 + 2100) / 2, rear (900 + 2700) / 2 */
  jn_model *lin = load(ctx, "full-car-pwc", NULL, 0, JN_MODEL_LINEARIZED);
  assert_close(jn_mech_element_law(jn_model_mech(lin), 1)->c1[0], 1400, 0);
  assert_close(jn_mech_element_law(jn_model_mech(lin), 2)->c1[0], 1800, 0);
  jn_model_free(lin);
  jn_ctx_free(ctx);
}

/* ---- energy ------------------------------------------------------------------------------ */

/* Energy plus dissipated work stays at the initial energy (unilateral tyres included: their
 * potential follows the lifted branch). */
static void test_energy_balance(void **state) {
  (void)state;
  const char *uni[] = {"tyre.contact=unilateral"};
  const struct {
    const char *name;
    int n_sets;
  } cases[] = {{"full-car", 0}, {"full-car-pwc", 0}, {"full-car-pwl", 1}};
  for (int c = 0; c < 3; c++) {
    jn_ctx *ctx = jn_ctx_create(NULL);
    jn_model *model = load(ctx, cases[c].name, uni, cases[c].n_sets, 0);
    const jn_mech *m = jn_model_mech(model);
    jn_system *sys = NULL;
    assert_int_equal(jn_mech_system(ctx, m, JN_MECH_DISSIPATION, &sys), JN_OK);
    double y0[NS + 1] = {0.1, 0.02, 0.05};
    jn_traj *tr = run(ctx, sys, y0, 5.0, 1e-2, 0, 0);
    double E0 = jn_mech_energy(m, y0), worst = 0.0;
    for (long i = 0; i < jn_traj_len(tr); i++) {
      const double *y = jn_traj_y(tr, i);
      worst = fmax(worst, fabs(jn_mech_energy(m, y) + y[NS] - E0) / E0);
    }
    print_message("%s%s: energy + dissipated work vs E0 = %.6g J: worst relative %.3g\n",
                  cases[c].name, cases[c].n_sets ? " unilateral" : "", E0, worst);
    assert_true(worst < 1e-6);
    jn_traj_free(tr);
    jn_system_free(sys);
    jn_model_free(model);
    jn_ctx_free(ctx);
  }
}

/* ---- the independent reference ----------------------------------------------------------- */

/* Eq. (2.3) written out with the design notes' numbers; unilateral tyres carry the static
 * wheel load F0 and carry nothing once lifted. Branch state: rebound bit per damper (V >= 0),
 * lifted bit per wheel. */
typedef struct {
  double k[2][4];            /* k1, k3, k5, k7 per axle */
  double c1[2][2], c3[2][2]; /* per axle, [0] compression, [1] rebound */
  int piecewise, unilateral;
} ref_car;

static const double R_M = 2369, R_IP = 4108, R_IR = 938, R_M1 = 77, R_M2 = 108.5, R_CT = 258000,
                    R_L1 = 1.459, R_L2 = 1.486, R_D1 = 0.868, R_D2 = 0.837, R_G = 9.81;

static void ref_init(ref_car *r, int damper_kind /* 0 linear, 1 pwl, 2 pwc */, int unilateral) {
  memset(r, 0, sizeof *r);
  const double k[2][4] = {{55000, 1.0e6, 0, 1.0e10}, {60000, 1.2e6, 0, 1.2e10}};
  memcpy(r->k, k, sizeof k);
  const double c[2] = {700, 900};
  for (int a = 0; a < 2; a++) {
    r->c1[a][0] = c[a];
    r->c1[a][1] = damper_kind ? 3 * c[a] : c[a];
    if (damper_kind == 2) r->c3[a][0] = 4 * c[a], r->c3[a][1] = 12 * c[a];
  }
  r->piecewise = damper_kind != 0;
  r->unilateral = unilateral;
}

static const double R_H[4][3] = {
    {1, -R_L1, R_D1}, {1, -R_L1, -R_D1}, {1, R_L2, R_D2}, {1, R_L2, -R_D2}};

static double ref_F0(int wheel) {
  double share = wheel < 2 ? R_L2 : R_L1, mw = wheel < 2 ? R_M1 : R_M2;
  return R_M * R_G * share / (R_L1 + R_L2) / 2 + mw * R_G;
}

static void ref_rhs(const ref_car *r, const double *y, int reb, int lift, double *f) {
  const double *q = y, *x = y + 3, *qd = y + 7, *xd = y + 10;
  const double Mc[3] = {R_M, R_IP, R_IR}, ms[4] = {R_M1, R_M1, R_M2, R_M2};
  double S[4];
  for (int i = 0; i < 4; i++) {
    int a = i / 2, b = (reb >> i) & 1;
    double U = R_H[i][0] * q[0] + R_H[i][1] * q[1] + R_H[i][2] * q[2] - x[i];
    double V = R_H[i][0] * qd[0] + R_H[i][1] * qd[1] + R_H[i][2] * qd[2] - xd[i];
    double U2 = U * U;
    double fs = U * (r->k[a][0] + U2 * (r->k[a][1] + U2 * (r->k[a][2] + U2 * r->k[a][3])));
    S[i] = fs + r->c1[a][b] * V + r->c3[a][b] * V * V * V;
  }
  for (int i = 0; i < 7; i++)
    f[i] = y[7 + i];
  for (int j = 0; j < 3; j++) {
    double s = 0;
    for (int i = 0; i < 4; i++)
      s += R_H[i][j] * S[i];
    f[7 + j] = -s / Mc[j];
  }
  for (int i = 0; i < 4; i++) {
    double T = ((lift >> i) & 1) ? ref_F0(i) : R_CT * x[i];
    f[10 + i] = (S[i] - T) / ms[i];
  }
}

static void ref_rk4(const ref_car *r, const double *y, double h, int reb, int lift, double *out) {
  double k1[NS], k2[NS], k3[NS], k4[NS], t[NS];
  ref_rhs(r, y, reb, lift, k1);
  for (int i = 0; i < NS; i++)
    t[i] = y[i] + 0.5 * h * k1[i];
  ref_rhs(r, t, reb, lift, k2);
  for (int i = 0; i < NS; i++)
    t[i] = y[i] + 0.5 * h * k2[i];
  ref_rhs(r, t, reb, lift, k3);
  for (int i = 0; i < NS; i++)
    t[i] = y[i] + h * k3[i];
  ref_rhs(r, t, reb, lift, k4);
  for (int i = 0; i < NS; i++)
    out[i] = y[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

/* Guards g[0..3] = V_i, g[4..7] = wheel loads F0 - c_t x_i; the mask of those crossed against
 * the current branch (bit i of `reb`, bit i of `lift`). */
static int ref_crossed(const ref_car *r, const double *y, int reb, int lift) {
  int mask = 0;
  for (int i = 0; i < 4; i++) {
    double V = R_H[i][0] * y[7] + R_H[i][1] * y[8] + R_H[i][2] * y[9] - y[10 + i];
    if (r->piecewise && (((reb >> i) & 1) ? V < 0 : V > 0)) mask |= 1 << i;
    double load = ref_F0(i) - R_CT * y[3 + i];
    if (r->unilateral && (((lift >> i) & 1) ? load > 0 : load < 0)) mask |= 1 << (4 + i);
  }
  return mask;
}

typedef struct {
  int n;
  double t[256];
  int guard[256]; /* 0..3 suspension i + 1, 4..7 tyre i - 3 */
} ref_events;

/* Integrates from y0 (at rest or not) to t_end with step h, writing the state at every
 * multiple of dt into grid (n_grid + 1 rows). */
static void ref_run(const ref_car *r, const double *y0, double t_end, double h, double dt,
                    double (*grid)[NS], long n_grid, ref_events *ev) {
  double y[NS], y1[NS], f[NS];
  memcpy(y, y0, sizeof y);
  /* the start rule: at V = 0 the branch the motion enters (the damper force vanishes there) */
  int reb = 0, lift = 0;
  ref_rhs(r, y, 0, 0, f);
  for (int i = 0; i < 4; i++) {
    double V = R_H[i][0] * y[7] + R_H[i][1] * y[8] + R_H[i][2] * y[9] - y[10 + i];
    double Vd = R_H[i][0] * f[7] + R_H[i][1] * f[8] + R_H[i][2] * f[9] - f[10 + i];
    if (r->piecewise && (V > 0 || (V == 0 && Vd >= 0))) reb |= 1 << i;
    if (r->unilateral && ref_F0(i) - R_CT * y[3 + i] < 0) lift |= 1 << i;
  }
  ev->n = 0;
  memcpy(grid[0], y, sizeof y);
  double t = 0;
  for (long k = 1; k <= n_grid; k++) {
    double tk = k == n_grid ? t_end : (double)k * dt;
    while (t < tk) {
      double hs = fmin(h, tk - t);
      ref_rk4(r, y, hs, reb, lift, y1);
      int mask = ref_crossed(r, y1, reb, lift);
      if (!mask) {
        memcpy(y, y1, sizeof y);
        t = hs == tk - t ? tk : t + hs;
        continue;
      }
      /* bisection on the RK4 step for the first crossing */
      double lo = 0, hi = 1;
      while ((hi - lo) * hs > 1e-16) {
        double mid = 0.5 * (lo + hi);
        ref_rk4(r, y, mid * hs, reb, lift, y1);
        if (ref_crossed(r, y1, reb, lift))
          hi = mid;
        else
          lo = mid;
      }
      ref_rk4(r, y, hi * hs, reb, lift, y1);
      mask = ref_crossed(r, y1, reb, lift);
      memcpy(y, y1, sizeof y);
      t += hi * hs;
      for (int j = 0; j < 8; j++) {
        if (!((mask >> j) & 1)) continue;
        if (j < 4)
          reb ^= 1 << j;
        else
          lift ^= 1 << (j - 4);
        if (ev->n < 256) {
          ev->t[ev->n] = t;
          ev->guard[ev->n++] = j;
        }
      }
    }
    memcpy(grid[k], y, sizeof y);
  }
}

/* Runs jounce and the reference from y0 and compares every switch (per guard, in order) and
 * the positions on the grid. */
static void compare_with_reference(jn_integrator integ, const char *preset, int damper_kind,
                                   int unilateral, const double *y0, double t_end, double time_tol,
                                   double pos_tol, int min_events) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  const char *sets[] = {"tyre.contact=unilateral"};
  jn_model *model = load(ctx, preset, sets, unilateral, 0);
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_system(ctx, jn_model_mech(model), 0, &sys), JN_OK);
  const jn_system_desc *d = jn_system_get_desc(sys);
  double dt = 1e-3;
  long n_grid = (long)ceil(t_end / dt - 1e-9);
  jn_traj *tr = run_with(ctx, sys, y0, t_end, dt, 0, 0, integ);

  ref_car r;
  ref_init(&r, damper_kind, unilateral);
  double(*grid)[NS] = calloc((size_t)n_grid + 1, sizeof *grid);
  ref_events *ev = calloc(1, sizeof *ev);
  assert_non_null(grid);
  assert_non_null(ev);
  ref_run(&r, y0, t_end, 1e-5, dt, grid, n_grid, ev);

  /* switches: jounce's guard names map to the reference's guard numbers */
  int map[8];
  for (int j = 0; j < d->n_guards; j++) {
    int i = -1;
    if (strncmp(d->guard_names[j], "suspension", 10) == 0) i = atoi(d->guard_names[j] + 10) - 1;
    if (strncmp(d->guard_names[j], "tyre", 4) == 0) i = 4 + atoi(d->guard_names[j] + 4) - 1;
    assert_true(i >= 0 && i < 8);
    map[j] = i;
  }
  long ne = jn_traj_n_events(tr);
  print_message("%s%s, %s: %ld switches in jounce, %d in the reference\n", preset,
                unilateral ? " unilateral" : "", jn_integrator_name(integ), ne, ev->n);
  assert_int_equal(ne, ev->n);
  assert_true(ne >= min_events);
  double worst_t = 0;
  for (int g = 0; g < 8; g++) {
    int kr = 0;
    for (long i = 0; i < ne; i++) {
      double t;
      int guard, dir, from, to;
      jn_traj_event(tr, i, &t, &guard, &dir, &from, &to);
      if (map[guard] != g) continue;
      while (kr < ev->n && ev->guard[kr] != g)
        kr++;
      assert_true(kr < ev->n);
      worst_t = fmax(worst_t, fabs(t - ev->t[kr]));
      kr++;
    }
  }
  double worst_x = 0;
  long k = 0;
  for (long i = 0; i < jn_traj_len(tr); i++) {
    if (jn_traj_kind(tr, i) != JN_OUT_GRID) continue;
    const double *y = jn_traj_y(tr, i);
    assert_close(jn_traj_t(tr, i), k == n_grid ? t_end : (double)k * dt, 1e-12);
    for (int c = 0; c < 7; c++)
      worst_x = fmax(worst_x, fabs(y[c] - grid[k][c]));
    k++;
  }
  assert_int_equal(k, n_grid + 1);
  print_message("  worst switch-time difference %.3g s, worst position difference %.3g m/rad\n",
                worst_t, worst_x);
  assert_true(worst_t <= time_tol);
  assert_true(worst_x <= pos_tol);
  free(grid);
  free(ev);
  jn_traj_free(tr);
  jn_system_free(sys);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

static void test_reference_smooth(void **state) {
  jn_integrator integ = *(const jn_integrator *)*state;
  const double heave[NS] = {0.1}, roll[NS] = {0, 0, 6 * DEG};
  compare_with_reference(integ, "full-car", 0, 0, heave, 5.0, 0, 1e-7, 0);
  compare_with_reference(integ, "full-car", 0, 0, roll, 5.0, 0, 1e-7, 0);
}

/* Damper switch times at the default tolerances (rtol 1e-10) are good to a few 1e-9 s; with
 * rtol 1e-12 the differences fall to about 1e-10 s, so they are jounce's, not the reference's. */
static void test_reference_dampers(void **state) {
  jn_integrator integ = *(const jn_integrator *)*state;
  const double heave[NS] = {0.1}, pitch[NS] = {0, 3.5 * DEG};
  compare_with_reference(integ, "full-car-pwl", 1, 0, heave, 5.0, 2e-8, 1e-7, 20);
  compare_with_reference(integ, "full-car-pwc", 2, 0, pitch, 5.0, 2e-8, 1e-7, 10);
}

static void test_reference_liftoff(void **state) {
  jn_integrator integ = *(const jn_integrator *)*state;
  const double heave[NS] = {0.1}, pitch[NS] = {0, 3.5 * DEG}, roll[NS] = {0, 0, 6 * DEG};
  compare_with_reference(integ, "full-car", 0, 1, roll, 3.0, 1e-9, 1e-7, 4);
  compare_with_reference(integ, "full-car", 0, 1, heave, 3.0, 1e-9, 1e-7, 8);
  compare_with_reference(integ, "full-car", 0, 1, pitch, 3.0, 1e-9, 1e-7, 4);
  /* dampers and contacts switching together: 256 branches */
  compare_with_reference(integ, "full-car-pwl", 1, 1, roll, 3.0, 2e-8, 1e-7, 8);
}

/* One event per instant: from a heave start the car stays left-right symmetric, so the left
 * and right dampers of an axle cross V = 0 together (in exact arithmetic); every event must
 * fire such a pair, and the number of events must be the same for every integrator at every
 * tolerance (the located roots of a pair scatter by roundoff, not by the tolerance). */
static int heave_pairs(const jn_event *ev, void *ud) {
  long *count = ud;
  assert_int_equal(ev->n_fired, 2);
  /* guards 0-3 are suspension1..4: 1 and 2 the front axle, 3 and 4 the rear */
  assert_int_equal(ev->guard[0] / 2, ev->guard[1] / 2);
  assert_int_not_equal(ev->guard[0], ev->guard[1]);
  assert_int_equal(ev->dir[0], ev->dir[1]);
  (*count)++;
  return 0;
}

static void test_heave_one_event_per_instant(void **state) {
  (void)state;
  static const jn_integrator integs[] = {
      JN_INT_CVODE_BDF_KLU, JN_INT_CVODE_BDF_DENSE, JN_INT_CVODE_ADAMS, JN_INT_ARKODE_ERK,
      JN_INT_ARKODE_ERK8,   JN_INT_DOP853,          JN_INT_AUTO};
  static const double rtols[] = {1e-6, 1e-8, 1e-10, 1e-12};
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = load(ctx, "full-car-pwl", NULL, 0, 0);
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_system(ctx, jn_model_mech(model), 0, &sys), JN_OK);
  const jn_system_desc *d = jn_system_get_desc(sys);
  for (int j = 0; j < 4; j++) {
    char want[16];
    snprintf(want, sizeof want, "suspension%d", j + 1);
    assert_string_equal(d->guard_names[j], want);
  }
  long first = -1;
  for (size_t i = 0; i < sizeof integs / sizeof *integs; i++)
    for (size_t r = 0; r < sizeof rtols / sizeof *rtols; r++) {
      jn_sim_opts o;
      jn_sim_opts_default(&o);
      o.t_end = 5.0, o.dt_out = 0.0, o.integrator = integs[i];
      o.rtol = rtols[r], o.atol = 1e-3 * rtols[r];
      jn_sim *sim = NULL;
      long count = 0;
      assert_int_equal(jn_sim_create(ctx, sys, &o, &sim), JN_OK);
      jn_sim_set_event_handler(sim, heave_pairs, &count);
      const double y0[NS] = {0.1};
      assert_int_equal(jn_sim_run(sim, y0, NULL, NULL), JN_OK);
      print_message("%s rtol %g: %ld events, %ld restarts\n", jn_integrator_name(integs[i]),
                    rtols[r], count, jn_sim_get_stats(sim)->restarts);
      assert_int_equal(jn_sim_get_stats(sim)->events, count);
      assert_int_equal(jn_sim_get_stats(sim)->restarts, count);
      if (first < 0) first = count;
      assert_int_equal(count, first);
      jn_sim_free(sim);
    }
  assert_true(first >= 20);
  jn_system_free(sys);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

/* The reference comparisons run on the CVODE path, the explicit path and the default. */
static jn_integrator int_bdf = JN_INT_CVODE_BDF_KLU, int_dop = JN_INT_DOP853,
                     int_auto = JN_INT_AUTO;

JN_TEST_MAIN(cmocka_unit_test(test_structure), cmocka_unit_test(test_jacobian_all_branches),
             cmocka_unit_test(test_heave_symmetry), cmocka_unit_test(test_front_rear_identical),
             cmocka_unit_test(test_linearized_presets), cmocka_unit_test(test_energy_balance),
             cmocka_unit_test_prestate(test_reference_smooth, &int_bdf),
             cmocka_unit_test_prestate(test_reference_smooth, &int_dop),
             cmocka_unit_test_prestate(test_reference_dampers, &int_bdf),
             cmocka_unit_test_prestate(test_reference_dampers, &int_dop),
             cmocka_unit_test_prestate(test_reference_dampers, &int_auto),
             cmocka_unit_test_prestate(test_reference_liftoff, &int_bdf),
             cmocka_unit_test_prestate(test_reference_liftoff, &int_dop),
             cmocka_unit_test(test_heave_one_event_per_instant))
