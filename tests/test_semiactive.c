/* The semi-active damper laws (models/law_onoff.c, models/law_clipped.c, models/slide.c): the
 * force in every branch against the laws written out here (on-off: c_max where W V > 0, else
 * c_min; clipped: clip(c_ref W / V, c_min, c_max) V), the sliding flow against its defining
 * constraint (W' = 0 for every sliding damper at once, the force between c_min V and c_max V),
 * the analytic Jacobian of every branch against central differences of the flow, the linear
 * modes of sliding branches (the skyhook quarter car's wheel hop in closed form; the full car's
 * against central differences of its sliding flow), the inputs a model must refuse, and a
 * payload whose friction mount sticks while the skyhook under the body slides (both forces
 * solved together, models/constraint.c: the payload and the body at rest with every force on
 * them zero, the wheel on its tyre alone; outputs, flow, Jacobian). */
#include <complex.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "jounce/modes.h"
#include "nnm_models.h"
#include "sim_run.h"
#include "testutil.h"

static const double M = 592.25, MW = 108.5, KT = 258000.0, K = 55000.0;
static const double CMIN = 300.0, CMAX = 3000.0, CREF = 2500.0;

/* The quarter car with `law` on the suspension, its reference row the body (ref 0) or the
 * wheel (ref 1): tests/nnm_models.h, whose numbers are M, MW, K, KT and CMIN, CMAX, CREF. */
static jn_mech *quarter(jn_ctx *ctx, const char *law_name, int ref) {
  jn_mech *m = tm_semiactive_quarter(ctx, law_name, ref, 0.0);
  assert_non_null(m);
  return m;
}

static const char *const laws[] = {"skyhook", "groundhook", "clipped-skyhook",
                                   "clipped-groundhook"};

/* The quarter car with law l of laws[], on the wheel for the groundhook laws. */
static jn_mech *law_quarter(jn_ctx *ctx, int l) {
  return quarter(ctx, laws[l], strstr(laws[l], "groundhook") != NULL);
}

static double clip(double x, double lo, double hi) { return x < lo ? lo : x > hi ? hi : x; }

/* The damper force each law gives at (W, V), written out. */
static double law_force(const char *law, double W, double V) {
  if (strcmp(law, "skyhook") == 0 || strcmp(law, "groundhook") == 0)
    return (W * V > 0 ? CMAX : CMIN) * V;
  return clip(CREF * W / V, CMIN, CMAX) * V;
}

/* a few hundred states with every sign and ratio of W and V */
static void random_state(unsigned *seed, double *y) {
  for (int i = 0; i < 4; i++) {
    *seed = *seed * 1103515245u + 12345u;
    y[i] = ((double)(*seed >> 8 & 0xffff) / 65535.0 - 0.5) * (i < 2 ? 0.1 : 1.0);
  }
}

static void test_forces(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  for (int l = 0; l < 4; l++) {
    jn_mech *m = law_quarter(ctx, l);
    assert_int_equal(jn_mech_n_guards(m), 3);
    unsigned seed = 7u + (unsigned)l;
    int seen_mid = 0;
    for (int k = 0; k < 400; k++) {
      double y[4], f[4];
      random_state(&seed, y);
      jn_bits bits = 0;
      assert_int_equal(jn_mech_initial_bits(m, y, &bits), JN_OK);
      jn_mech_flow_bits(m, y, &bits, f);
      int ground = strstr(laws[l], "groundhook") != NULL;
      double W = ground ? -y[3] : y[2], V = y[2] - y[3], U = y[0] - y[1];
      double F = K * U + law_force(laws[l], W, V);
      double r = CREF * W / V;
      seen_mid |= r > CMIN && r < CMAX;
      assert_close(f[2], -F / M, 1e-12 * (1 + fabs(F / M)));
      assert_close(f[3], (F - KT * y[1]) / MW, 1e-12 * (1 + fabs(F / MW) + KT * fabs(y[1]) / MW));
    }
    assert_true(seen_mid); /* the clipped laws' middle piece, c_ref W, was exercised */
    jn_mech_free(m);
  }
}

/* Sliding on W = 0 in the quarter car: skyhook's W = x1' keeps x1'' = 0, so the damper
 * carries lambda = -K U and the wheel feels only its tyre; groundhook's W = -x2' keeps
 * x2'' = 0, lambda = KT x2 - K U, and the body feels only -KT x2. */
static void test_quarter_sliding(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  for (int ground = 0; ground < 2; ground++) {
    jn_mech *m = quarter(ctx, ground ? "groundhook" : "skyhook", ground);
    double y[4] = {0.012, -0.004, ground ? 0.3 : 0.0, ground ? 0.0 : -0.2}, f[4];
    jn_bits bits = 1u | 4u; /* rebound, W < 0 side, sliding */
    jn_mech_flow_bits(m, y, &bits, f);
    if (!ground) {
      assert_close(f[2], 0.0, 1e-12);
      assert_close(f[3], -KT * y[1] / MW, 1e-9);
    } else {
      assert_close(f[3], 0.0, 1e-12);
      assert_close(f[2], -KT * y[1] / M, 1e-9);
    }
    jn_mech_free(m);
  }
}

static const char *full_car_text(const char *law) {
  static char buf[2048];
  snprintf(buf, sizeof buf,
           "[model]\ntype = full-car\n[body]\nmass = 2369\npitch_inertia = 4108\n"
           "roll_inertia = 938\n[geometry]\nl1 = 1.459\nl2 = 1.486\nd1 = 0.868\nd2 = 0.837\n"
           "[front]\nunsprung_mass = 77\nk1 = 55000\nk3 = 1e6\nk7 = 1e10\ndamper = %s\n"
           "c_min = 300\nc_max = 3000\n[rear]\nunsprung_mass = 108.5\nk1 = 60000\nk3 = 1.2e6\n"
           "k7 = 1.2e10\ndamper = %s\nc_min = 400\nc_max = 4000\n[tyre]\nstiffness = 258000\n",
           law, law);
  return buf;
}

/* The rows H_i of the full car's corners, [1, -l1, d1] ... (eq. 2.1), from the geometry of
 * full_car_text written out. */
static const double FC_H[4][3] = {
    {1, -1.459, 0.868}, {1, -1.459, -0.868}, {1, 1.486, 0.837}, {1, 1.486, -0.837}};

/* The branch where the corners of mask slide (the on-off law's guard 2 each, bit 3 c + 2). */
static jn_bits corners_sliding(int mask) {
  jn_bits bits = 0;
  for (int c = 0; c < 4; c++)
    if (mask >> c & 1) bits |= (jn_bits)1 << (3 * c + 2);
  return bits;
}

/* A full car with skyhook at every corner (full_car_text) into *model; its mechanical form. */
static const jn_mech *full_car_skyhook(jn_ctx *ctx, jn_model **model) {
  assert_int_equal(jn_model_load_text(ctx, full_car_text("skyhook"), "test", NULL, 0, 0, model),
                   JN_OK);
  return jn_model_mech(*model);
}

/* Full car, skyhook at every corner, several corners sliding at once: every sliding corner's
 * body velocity H_i q' keeps a zero rate (H written out from the geometry), which takes the
 * forces of all of them together (the corners share the body). */
static void test_full_car_sliding(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_model *model = NULL;
  const jn_mech *m = full_car_skyhook(ctx, &model);
  assert_int_equal(jn_mech_n_guards(m), 12);
  double y[14] = {0.01, 0.002, -0.003, 0.004, -0.002, 0.001, 0.003,
                  0.1,  -0.05, 0.08,   -0.2,  0.15,   0.3,   -0.1};
  for (int mask = 1; mask < 16; mask++) {
    jn_bits bits = 0;
    assert_int_equal(jn_mech_initial_bits(m, y, &bits), JN_OK);
    bits |= corners_sliding(mask);
    double f[14];
    jn_mech_flow_bits(m, y, &bits, f);
    for (int c = 0; c < 4; c++) {
      double rate = FC_H[c][0] * f[7] + FC_H[c][1] * f[8] + FC_H[c][2] * f[9];
      if (mask >> c & 1) assert_close(rate, 0.0, 1e-10);
    }
  }
  jn_model_free(model);
}

/* The Jacobian of the automaton in branch b against central differences of its flow, where
 * the pattern holds every entry (the quarter car: B^T B is full). */
static void check_jacobian(jn_ctx *ctx, const jn_mech *m, int branch, const double *y0) {
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_system(ctx, m, 0, &sys), JN_OK);
  const jn_system_desc *d = jn_system_get_desc(sys);
  int N = d->n;
  double *val = calloc((size_t)d->nnz, sizeof *val), y[8], fp[8], fm[8];
  assert_int_equal(d->jac(0.0, y0, val, branch, d->user_data), 0);
  for (int c = 0; c < N; c++) {
    memcpy(y, y0, (size_t)N * sizeof *y);
    double h = 1e-6 * fmax(1.0, fabs(y0[c]));
    y[c] = y0[c] + h;
    assert_int_equal(d->flow(0.0, y, fp, branch, d->user_data), 0);
    y[c] = y0[c] - h;
    assert_int_equal(d->flow(0.0, y, fm, branch, d->user_data), 0);
    for (int r = 0; r < N; r++) {
      double fd = (fp[r] - fm[r]) / (2 * h), an = 0.0;
      for (int q = d->colptr[c]; q < d->colptr[c + 1]; q++)
        if (d->rowind[q] == r) an = val[q];
      assert_close(an, fd, 1e-6 * (1.0 + fabs(fd)));
    }
  }
  free(val);
  jn_system_free(sys);
}

static void test_jacobians(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  for (int l = 0; l < 4; l++) {
    jn_mech *m = law_quarter(ctx, l);
    unsigned seed = 99u + (unsigned)l;
    for (int k = 0; k < 40; k++) {
      double y[4];
      random_state(&seed, y);
      jn_bits bits = 0;
      assert_int_equal(jn_mech_initial_bits(m, y, &bits), JN_OK);
      check_jacobian(ctx, m, (int)bits, y);
      if (l < 2) check_jacobian(ctx, m, (int)(bits | 4u), y); /* the sliding branch */
    }
    jn_mech_free(m);
  }
}

/* The skyhook quarter car sliding on x1' = 0: the body's net force is zero, so the wheel feels
 * its tyre alone: one mode, lambda = i sqrt(kt / m2), the body still in its shape. Groundhook
 * (x2' = 0): the body feels the constant tyre force and nothing restores it: zeros only. */
static void test_sliding_modes_quarter(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  for (int ground = 0; ground < 2; ground++) {
    jn_mech *m = quarter(ctx, ground ? "groundhook" : "skyhook", ground);
    for (unsigned side = 0; side < 4; side++) { /* V and W bits do not matter while sliding */
      jn_bits bits = side | 4u;
      jn_modes *md = NULL;
      assert_int_equal(jn_modes_damped_bits(ctx, m, &bits, &md), JN_OK);
      assert_int_equal(jn_modes_n_sliding(md), 1);
      assert_int_equal(jn_modes_sliding_element(md, 0), 0);
      double re, im;
      if (!ground) {
        assert_int_equal(jn_modes_count(md), 1);
        jn_modes_eigenvalue(md, 0, &re, &im);
        assert_close(im, sqrt(KT / MW), 1e-12 * sqrt(KT / MW));
        assert_close(re, 0.0, 1e-12 * sqrt(KT / MW));
        assert_close(jn_modes_shape_re(md, 0)[0], 0.0, 1e-14);
        assert_close(jn_modes_shape_re(md, 0)[1], 1.0, 1e-14);
      } else {
        assert_int_equal(jn_modes_count(md), 2);
        for (int j = 0; j < 2; j++)
          assert_true(jn_modes_omega(md, j) == 0.0 && !jn_modes_oscillatory(md, j));
      }
      jn_modes_free(md);
    }
    jn_mech_free(m);
  }
}

/* The full car with skyhook, corners sliding (one, two, all four): the Jacobian of the sliding
 * flow at the origin by central differences of jn_mech_flow_bits (the flow jounce integrates),
 * J, must carry every listed mode: J [x; lambda x] = lambda [x; lambda x] for its shape x, on
 * R x = 0 for every sliding corner (H written out from the geometry); 7 - k modes left. All
 * four corners cannot slide on one rigid body (three of them hold the fourth): refused. */
static void test_sliding_modes_full_car(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_model *model = NULL;
  const jn_mech *m = full_car_skyhook(ctx, &model);
  const int masks[3] = {1, 5, 7};
  enum { N = 14 };
  for (int t = 0; t < 3; t++) {
    jn_bits bits = corners_sliding(masks[t]);
    int k = 0;
    for (int c = 0; c < 4; c++)
      k += masks[t] >> c & 1;
    double J[N][N], y[N] = {0}, fp[N], fm[N], h = 1e-6;
    for (int c = 0; c < N; c++) { /* the cubic terms are h^2 k3 / k1 ~ 1e-11 relative */
      y[c] = h;
      jn_mech_flow_bits(m, y, &bits, fp);
      y[c] = -h;
      jn_mech_flow_bits(m, y, &bits, fm);
      y[c] = 0.0;
      for (int r = 0; r < N; r++)
        J[r][c] = (fp[r] - fm[r]) / (2 * h);
    }
    jn_modes *md = NULL;
    assert_int_equal(jn_modes_damped_bits(ctx, m, &bits, &md), JN_OK);
    assert_int_equal(jn_modes_n_sliding(md), k);
    int neig = 0;
    for (int j = 0; j < jn_modes_count(md); j++) {
      neig += jn_modes_oscillatory(md, j) ? 2 : 1;
      double re, im;
      jn_modes_eigenvalue(md, j, &re, &im);
      double complex lam = re + I * im, z[N];
      const double *pr = jn_modes_shape_re(md, j), *pi = jn_modes_shape_im(md, j);
      for (int i = 0; i < 7; i++) {
        z[i] = pr[i] + I * pi[i];
        z[7 + i] = lam * z[i];
      }
      for (int c = 0; c < 4; c++)
        if (masks[t] >> c & 1)
          assert_true(cabs(FC_H[c][0] * z[0] + FC_H[c][1] * z[1] + FC_H[c][2] * z[2]) < 1e-12);
      double big = 0.0, res = 0.0;
      for (int r = 0; r < N; r++) {
        double complex s = -lam * z[r];
        for (int c = 0; c < N; c++)
          s += J[r][c] * z[c];
        res = fmax(res, cabs(s));
        big = fmax(big, cabs(lam * z[r]));
      }
      assert_true(res < 1e-6 * fmax(1.0, big));
    }
    assert_int_equal(neig, 2 * (7 - k));
    jn_modes_free(md);
  }
  jn_bits all = corners_sliding(15);
  jn_modes *md = NULL;
  assert_int_equal(jn_modes_damped_bits(ctx, m, &all, &md), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "not determined"));
  jn_model_free(model);
}

/* NNMs of the full car's sliding branches (graph method; tests/peer/slide_modes.py checks both
 * methods against independent computations on a network): with one and with two corners
 * sliding, the manifold stays in V (every sliding corner's body displacement H_i q and its rate
 * zero, H written out from the geometry) and the invariance residual falls as A^(K+2) (odd
 * laws); with three the body is held and NNM 1 is the rear-left wheel on its tyre alone,
 * sqrt(258000 / 108.5) rad/s, residual zero; all four: refused, as for the modes. */
static void test_sliding_nnm_full_car(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_model *model = NULL;
  const jn_mech *m = full_car_skyhook(ctx, &model);
  const int masks[4] = {1, 5, 7, 15};
  for (int t = 0; t < 4; t++) {
    jn_bits bits = corners_sliding(masks[t]);
    jn_nnm *nn = NULL;
    if (masks[t] == 15) {
      assert_int_equal(jn_nnm_create_bits(ctx, m, &bits, 1, -1, 3, &nn), JN_ERR_INPUT);
      assert_non_null(strstr(jn_ctx_errmsg(ctx), "not determined"));
      continue;
    }
    for (int order = 3; order <= 5; order += 2) {
      assert_int_equal(jn_nnm_create_bits(ctx, m, &bits, 1, -1, order, &nn), JN_OK);
      double w = jn_nnm_omega(nn, 0), A = 0.01, y[14];
      for (int a = 0; a < 16; a++) {
        double wv[2] = {A * cos(2 * JN_PI * a / 16), A * w * sin(2 * JN_PI * a / 16)};
        jn_nnm_eval(nn, wv, y);
        for (int c = 0; c < 4; c++)
          if (masks[t] >> c & 1) {
            assert_true(fabs(FC_H[c][0] * y[0] + FC_H[c][1] * y[1] + FC_H[c][2] * y[2]) < 1e-14);
            assert_true(fabs(FC_H[c][0] * y[7] + FC_H[c][1] * y[8] + FC_H[c][2] * y[9]) <
                        1e-14 * w);
          }
      }
      double r1 = jn_nnm_disc_residual(nn, 2e-3), r2 = jn_nnm_disc_residual(nn, 1e-3);
      if (masks[t] == 7) {
        assert_true(fabs(w - sqrt(258000 / 108.5)) < 1e-9 * w);
        assert_true(r1 < 1e-15);
      } else {
        assert_true(fabs(log2(r1 / r2) - (order + 2)) < 0.2);
      }
      jn_nnm_free(nn);
    }
  }
  jn_model_free(model);
}

static void test_refused(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_model *model = NULL;
  /* c_max below c_min */
  const char *set1[] = {"front.c_max=100"};
  assert_int_equal(jn_model_load_text(ctx, full_car_text("skyhook"), "test", set1, 1, 0, &model),
                   JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "front.c_max"));
  /* a clipped law without its reference damping */
  assert_int_equal(
      jn_model_load_text(ctx, full_car_text("clipped-skyhook"), "test", NULL, 0, 0, &model),
      JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "c_sky"));
  /* a reference row off the element's coordinates */
  jn_mech *m = NULL;
  jn_law susp = {0};
  assert_int_equal(jn_damper_law_from_name("skyhook", &susp.damper), JN_OK);
  susp.k[1] = K, susp.p[0] = CMIN, susp.p[1] = CMAX;
  assert_int_equal(jn_mech_create(ctx, 3, &m), JN_OK);
  for (int i = 0; i < 3; i++)
    assert_int_equal(jn_mech_set_coord(m, i, i == 0 ? "a" : i == 1 ? "b" : "c", 1.0), JN_OK);
  const int c0[2] = {0, 1}, c1[1] = {2};
  const double v0[2] = {1, -1}, v1[1] = {1};
  const int nt[2] = {2, 1}, *co[2] = {c0, c1};
  const double *cf[2] = {v0, v1};
  assert_int_equal(jn_mech_add_element_rows(m, "s", 2, nt, co, cf, &susp), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "own coordinates"));
  /* no reference row at all */
  assert_int_equal(jn_mech_add_element(m, "s", 2, c0, v0, &susp), JN_ERR_INPUT);
  /* the law's coefficients */
  susp.p[1] = CMIN / 2;
  co[1] = c0;
  assert_int_equal(jn_mech_add_element_rows(m, "s", 2, nt, co, cf, &susp), JN_ERR_INPUT);
  jn_mech_free(m);
}

/* The payload s (MS) on a mount (KM, friction) on the quarter car's body. */
static const double MS = 300.0, KM = 20000.0;

/* The payload s on a mount (spring, friction) to the body b, on the skyhook suspension to the
 * wheel w (reference: b), on the tyre to the ground; *slide_bit, *code_shift: where the
 * skyhook's sliding bit and the mount's friction code sit in a branch. */
static jn_mech *payload(jn_ctx *ctx, int *slide_bit, int *code_shift) {
  jn_mech *m = NULL;
  assert_int_equal(jn_mech_create(ctx, 3, &m), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 0, "s", MS), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 1, "b", M), JN_OK);
  assert_int_equal(jn_mech_set_coord(m, 2, "w", MW), JN_OK);
  jn_law mount = {0}, susp = {0}, tyre = {0};
  mount.k[1] = KM;
  tyre.k[1] = KT;
  assert_int_equal(jn_damper_law_from_name("skyhook", &susp.damper), JN_OK);
  susp.k[1] = K;
  susp.p[0] = 300.0, susp.p[1] = 3000.0;
  const int cm[2] = {0, 1}, cs[2] = {1, 2}, cr[1] = {1}, ct[1] = {2};
  const double vm[2] = {1, -1}, vs[2] = {1, -1}, vr[1] = {1}, vt[1] = {1};
  assert_int_equal(jn_mech_add_element(m, "mount", 2, cm, vm, &mount), JN_OK);
  const int nt[2] = {2, 1}, *co[2] = {cs, cr};
  const double *cf[2] = {vs, vr};
  assert_int_equal(jn_mech_add_element_rows(m, "suspension", 2, nt, co, cf, &susp), JN_OK);
  assert_int_equal(jn_mech_add_element(m, "tyre", 1, ct, vt, &tyre), JN_OK);
  assert_int_equal(jn_mech_set_element_friction(m, 0, 100.0, 1000.0), JN_OK);
  int first = -1;
  assert_int_equal(jn_mech_element_guards(m, 1, &first), 3); /* V, W, sliding */
  *slide_bit = first + 2;
  *code_shift = jn_mech_n_guards(m);
  return m;
}

static void test_payload_joint(void **st) {
  (void)st;
  jn_ctx *ctx = jn_ctx_create(NULL);
  int sb, cs;
  jn_mech *m = payload(ctx, &sb, &cs);
  int branch = (1 << sb) | (JN_FRICTION_STUCK << cs);
  /* the mount and the body at rest (their constraints), the wheel moving */
  const double y[6] = {0.013, -0.004, 0.002, 0.0, 0.0, 0.3};
  jn_outputs *o = NULL;
  assert_int_equal(jn_outputs_create(ctx, m, "F_mount,F_suspension,F_tyre,accel", NULL, &o), JN_OK);
  double vals[6];
  jn_bits bits = (jn_bits)branch;
  jn_outputs_eval(o, 0.0, y, &bits, JN_OUT_GRID, vals);
  /* s'' = b'' = 0 needs no net force on either: the friction takes the mount's spring, the
   * sliding damper the suspension's; the wheel feels the tyre alone */
  assert_close(vals[0], 0.0, 1e-9);
  assert_close(vals[1], 0.0, 1e-9);
  assert_close(vals[2], KT * y[2], 1e-9);
  assert_close(vals[3], 0.0, 1e-12);
  assert_close(vals[4], 0.0, 1e-12);
  assert_close(vals[5], -KT * y[2] / MW, 1e-12);
  jn_outputs_free(o);
  /* the automaton's flow in the same branch: the same accelerations */
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_system(ctx, m, 0, &sys), JN_OK);
  const jn_system_desc *d = jn_system_get_desc(sys);
  double f[6];
  assert_int_equal(d->flow(0.0, y, f, branch, d->user_data), 0);
  assert_close(f[3], 0.0, 1e-12);
  assert_close(f[4], 0.0, 1e-12);
  assert_close(f[5], -KT * y[2] / MW, 1e-12);
  jn_system_free(sys);
  /* its Jacobian (the projector applied to the smooth one) against central differences */
  check_jacobian(ctx, m, branch, y);
  jn_mech_free(m);
  jn_ctx_free(ctx);
}

/* An impact on a rigid stop while the skyhook slides (W = x1' = 0): the plastic impact (e = 0)
 * leaves both masses at the common velocity that momentum gives, m v2 / (M + m), which moves W
 * off 0, so the slide ends on that side; the suspension is put on its stop (and the spring,
 * compressed there, then takes it off again). */
static void test_impact_ends_slide(void **st) {
  (void)st;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *m = quarter(ctx, "skyhook", 0);
  const double gap = 0.02, v2 = 0.5;
  jn_stop stop = {gap, HUGE_VAL, 0.0, 0.0};
  assert_int_equal(jn_mech_set_element_stop(m, 0, &stop), JN_OK);
  int first = -1, ng = jn_mech_n_guards(m);
  assert_int_equal(jn_mech_element_guards(m, 0, &first), 3); /* V, W, sliding */
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_system(ctx, m, 0, &sys), JN_OK);
  const jn_system_desc *d = jn_system_get_desc(sys);
  /* sliding (W = 0), in compression (V < 0, its bit clear), just past the stop */
  double y[4] = {-0.5 * gap - 1e-9, 0.5 * gap, 0.0, v2};
  int branch = 1 << (first + 2), next = -1, fired[5] = {0};
  fired[ng] = -1; /* the compression stop's guard, falling */
  assert_int_equal(d->transition(0.0, y, fired, branch, &next, d->user_data), 0);
  assert_int_equal(next >> (first + 2) & 1, 0); /* the slide ended */
  assert_int_equal(next >> (first + 1) & 1, 1); /* on the side W > 0 */
  /* an impact (the code toggles, or held); the spring pushes the suspension off the stop */
  assert_int_not_equal(jn_mech_hybrid_code(m, next, 0), JN_STOP_FREE);
  assert_non_null(d->reset);
  assert_int_equal(d->reset(0.0, y, branch, next, d->user_data), 0);
  double vc = MW * v2 / (M + MW);
  assert_close(y[2], vc, 1e-12);
  assert_close(y[3], vc, 1e-12);
  assert_close(y[0] - y[1], -gap, 1e-12);
  assert_close(M * y[2] + MW * y[3], MW * v2, 1e-12); /* momentum */
  jn_system_free(sys);
  jn_mech_free(m);
  jn_ctx_free(ctx);
}

JN_TEST_MAIN(JN_TEST(test_forces), JN_TEST(test_quarter_sliding), JN_TEST(test_full_car_sliding),
             JN_TEST(test_jacobians), JN_TEST(test_sliding_modes_quarter),
             JN_TEST(test_sliding_modes_full_car), JN_TEST(test_sliding_nnm_full_car),
             JN_TEST(test_refused), cmocka_unit_test(test_payload_joint),
             cmocka_unit_test(test_impact_ends_slide))
