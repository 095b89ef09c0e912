/* Output quantities (jounce/outputs.h), the [road] model section and the ride run
 * (jn_ride_run), checked against what does not come from the simulator: the quarter car's
 * accelerations, deflections and forces written out from its equations; static tyre loads
 * from the lever rule and the total weight; the road height from the profile's formula; the
 * acceleration column against a central difference of the velocity along the trajectory; a
 * lifted unilateral tyre carries exactly nothing; and the ride figures of the linear quarter
 * car in its steady state over a sine road against the closed-form frequency response times
 * the Wk gain. */
#include <complex.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "sim_run.h"
#include "testutil.h"

/* quarter-car-linear (jounce show): body, wheel, tyre, spring, damper */
#define QM 592.25
#define Qm 108.5
#define QKT 258000.0
#define QK 55000.0
#define QC 2000.0

static int index_of(const jn_outputs *o, const char *name) {
  for (int i = 0; i < jn_outputs_n(o); i++)
    if (strcmp(jn_outputs_name(o, i), name) == 0) return i;
  print_error("no output %s\n", name);
  fail();
  return -1;
}

/* The quarter car on a half-sine bump at a state: every column against its formula. */
static void test_quarter_car_columns(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_model *model = NULL;
  jn_mech *mech = NULL;
  jn_road *road = NULL;
  jn_outputs *o = NULL;
  assert_int_equal(jn_model_load(ctx, "quarter-car-linear", NULL, 0, 0, &model), JN_OK);
  assert_int_equal(jn_mech_clone(ctx, jn_model_mech(model), &mech), JN_OK);
  assert_int_equal(jn_road_create(ctx, &road), JN_OK);
  assert_int_equal(jn_road_add(road, "half-sine:height=70mm,length=0.5,at=1"), JN_OK);
  const double v = 10 / 3.6, H = 0.07, L = 0.5, X = 1.0;
  assert_int_equal(jn_road_set_motion(road, v, 0.0), JN_OK);
  jn_mech_set_road(mech, road);
  double g[2];
  jn_model_gravity(model, g);
  assert_int_equal(jn_outputs_create(ctx, mech, "all", g, &o), JN_OK);
  /* all = accel, U, V, F, load, road, kind */
  assert_int_equal(jn_outputs_n(o), 2 + 3 * 2 + 1 + 1 + 1);
  const double t = (X + 0.2) / v, y[4] = {0.01, 0.03, -0.2, 0.5};
  double r = H * sin(JN_PI * 0.2 / L), rd = H * JN_PI / L * v * cos(JN_PI * 0.2 / L);
  double vals[16];
  jn_bits b = 0;
  jn_outputs_eval(o, t, y, &b, JN_OUT_EVENT, vals);
  double fs = QK * (y[0] - y[1]) + QC * (y[2] - y[3]), ft = QKT * (y[1] - r);
  assert_close(vals[index_of(o, "x1_ddot")], -fs / QM, 1e-12);
  assert_close(vals[index_of(o, "x2_ddot")], (fs - ft) / Qm, 1e-10);
  assert_close(vals[index_of(o, "U_suspension")], y[0] - y[1], 1e-15);
  assert_close(vals[index_of(o, "V_suspension")], y[2] - y[3], 1e-15);
  assert_close(vals[index_of(o, "F_suspension")], fs, 1e-9);
  assert_close(vals[index_of(o, "U_tyre")], y[1] - r, 1e-15);
  assert_close(vals[index_of(o, "V_tyre")], y[3] - rd, 1e-14);
  assert_close(vals[index_of(o, "F_tyre")], ft, 1e-8);
  assert_close(vals[index_of(o, "r_tyre")], r, 1e-15);
  /* the static load is the whole weight: (M + m) g */
  assert_close(jn_outputs_static_load(o, 1), (QM + Qm) * JN_GRAVITY, 1e-8);
  assert_close(vals[index_of(o, "load_tyre")], (QM + Qm) * JN_GRAVITY - ft, 1e-8);
  assert_close(vals[index_of(o, "kind")], 1.0, 0);
  jn_outputs_eval(o, t, y, &b, JN_OUT_GRID, vals);
  assert_close(vals[index_of(o, "kind")], 0.0, 0);
  jn_outputs_free(o);

  /* names one by one, in the order given, and the errors */
  assert_int_equal(jn_outputs_create(ctx, mech, "F_tyre, x1_ddot,U", NULL, &o), JN_OK);
  assert_int_equal(jn_outputs_n(o), 4);
  assert_string_equal(jn_outputs_name(o, 0), "F_tyre");
  assert_string_equal(jn_outputs_name(o, 1), "x1_ddot");
  assert_string_equal(jn_outputs_name(o, 3), "U_tyre");
  assert_null(jn_outputs_name(o, 4));
  jn_outputs_free(o);
  const char *bad[] = {"x3_ddot", "U_spring", "load_suspension", "r_suspension", "a,,b", "zeta"};
  for (size_t k = 0; k < sizeof bad / sizeof *bad; k++) {
    o = NULL;
    assert_int_equal(jn_outputs_create(ctx, mech, bad[k], NULL, &o), JN_ERR_INPUT);
    assert_null(o);
    assert_non_null(strstr(jn_ctx_errmsg(ctx), "outputs:"));
  }
  jn_road_free(road);
  jn_mech_free(mech);
  jn_model_free(model);
}

/* The full car's static tyre loads: the lever rule on l1, l2 plus the unsprung weight, the
 * same for the bilateral statics and the unilateral preloads, summing to the total weight;
 * the pitch and roll coordinates carry no weight. */
static void test_full_car_loads(void **state) {
  (void)state;
  const double M = 2369, m1 = 77, m2 = 108.5, l1 = 1.459, l2 = 1.486, g = JN_GRAVITY;
  const double front = 0.5 * M * g * l2 / (l1 + l2) + m1 * g;
  const double rear = 0.5 * M * g * l1 / (l1 + l2) + m2 * g;
  const char *contact[2] = {"tyre.contact=bilateral", "tyre.contact=unilateral"};
  for (int k = 0; k < 2; k++) {
    jn_ctx *ctx = jn_ctx_create(NULL);
    jn_model *model = NULL;
    jn_outputs *o = NULL;
    double gv[7];
    assert_int_equal(jn_model_load(ctx, "full-car-pwl", &contact[k], 1, 0, &model), JN_OK);
    jn_model_gravity(model, gv);
    assert_close(gv[1], 0.0, 0);
    assert_close(gv[0], g, 0);
    assert_int_equal(jn_outputs_create(ctx, jn_model_mech(model), "load", gv, &o), JN_OK);
    assert_int_equal(jn_outputs_n(o), 4);
    double sum = 0.0;
    for (int e = 4; e < 8; e++) {
      assert_close(jn_outputs_static_load(o, e), e < 6 ? front : rear, 1e-7);
      sum += jn_outputs_static_load(o, e);
    }
    assert_close(sum, (M + 2 * m1 + 2 * m2) * g, 1e-7);
    assert_close(jn_outputs_static_load(o, 0), 0.0, 0); /* a suspension is no tyre */
    /* at rest on a flat road every load is the static one */
    double y[14] = {0}, vals[4];
    jn_bits b = 0;
    jn_outputs_eval(o, 0.0, y, &b, JN_OUT_GRID, vals);
    assert_close(vals[0], front, 1e-7);
    assert_close(vals[3], rear, 1e-7);
    /* a unilateral tyre lifted carries nothing: wheel 1 lifted (its contact bit) */
    if (k == 1) {
      const jn_mech *mech = jn_model_mech(model);
      for (int j = 0; j < jn_mech_n_guards(mech); j++)
        if (jn_mech_guard_is_contact(mech, j) && jn_mech_guard_element(mech, j) == 4)
          b |= (jn_bits)1 << j;
      y[3] = 0.1; /* wheel 1 100 mm up: far beyond its lift deflection */
      jn_outputs_eval(o, 0.0, y, &b, JN_OUT_GRID, vals);
      assert_close(vals[0], 0.0, 0);
    }
    jn_outputs_free(o);
    /* angles are no weight: with gravity on every coordinate the statics change */
    assert_int_equal(jn_outputs_create(ctx, jn_model_mech(model), "load", NULL, &o), JN_OK);
    jn_outputs_free(o);
    jn_model_free(model);
    jn_ctx_free(ctx);
  }
}

/* Along a run over the bump, x1_ddot and x2_ddot equal the central difference of the
 * velocities on a fine grid (4th-order: (-v(t+2h) + 8 v(t+h) - 8 v(t-h) + v(t-2h)) / 12 h). */
typedef struct {
  jn_outputs *o;
  jn_sim *sim;
  long n;
  double t[8000], v[8000][2], a[8000][2];
} recorder;

static int record(double t, const double *y, int branch, int kind, void *ud) {
  recorder *r = ud;
  (void)branch;
  if (kind != JN_OUT_GRID || r->n == 8000) return 0;
  double vals[2];
  jn_outputs_eval(r->o, t, y, jn_sim_branch_bits(r->sim), kind, vals);
  r->t[r->n] = t;
  r->v[r->n][0] = y[2], r->v[r->n][1] = y[3];
  r->a[r->n][0] = vals[0], r->a[r->n][1] = vals[1];
  r->n++;
  return 0;
}

static void test_accel_is_the_rate(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  jn_model *model = NULL;
  double *stops = NULL;
  long ns = 0;
  static recorder rec;
  memset(&rec, 0, sizeof rec);
  /* the [road] section of a model file drives the model: no road set by hand */
  const char *ini = "[model]\ntype = quarter-car\n[body]\nmass = 592.25\n[wheel]\nmass = 108.5\n"
                    "[tyre]\nstiffness = 258000\n[spring]\nlaw = linear\nk1 = 55000\n"
                    "[damper]\nlaw = linear\nc = 2000\n"
                    "[road]\nspeed = 10kmh\nprofile = half-sine:height=70mm,length=0.5,at=1\n";
  assert_int_equal(jn_model_load_text(ctx, ini, "t.ini", NULL, 0, 0, &model), JN_OK);
  assert_int_equal(jn_model_n_road_profiles(model), 1);
  assert_close(jn_model_road_speed(model), 10 / 3.6, 1e-15);
  const jn_mech *mech = jn_model_mech(model);
  assert_non_null(jn_mech_road(mech));
  assert_int_equal(jn_mech_stop_times(mech, 0, 2, &stops, &ns), JN_OK);
  assert_int_equal(ns, 2);
  assert_int_equal(jn_outputs_create(ctx, mech, "accel", NULL, &rec.o), JN_OK);
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 1.2, o.dt_out = 2e-4, o.rtol = 1e-11, o.atol = 1e-13;
  o.stop_times = stops, o.n_stop_times = ns;
  jn_test_run r = jn_test_run_mech(ctx, mech, 0, &o, 0);
  rec.sim = r.sim;
  jn_sim_set_output(r.sim, record, &rec);
  const double y0[4] = {0};
  assert_int_equal(jn_sim_run(r.sim, y0, NULL, NULL), JN_OK);
  const double h = o.dt_out;
  double worst = 0.0, peak = 0.0;
  for (long k = 2; k + 2 < rec.n; k++) {
    int smooth = 1; /* skip differences across a kink of the road or a switch */
    for (long s = 0; s < ns; s++)
      smooth &= fabs(rec.t[k] - stops[s]) > 3 * h;
    if (!smooth) continue;
    for (int c = 0; c < 2; c++) {
      double d = (-rec.v[k + 2][c] + 8 * rec.v[k + 1][c] - 8 * rec.v[k - 1][c] + rec.v[k - 2][c]) /
                 (12 * h);
      double e = fabs(d - rec.a[k][c]);
      peak = fmax(peak, fabs(rec.a[k][c]));
      worst = fmax(worst, e);
    }
  }
  assert_true(peak > 1.0);
  assert_true(worst < 1e-4 * peak);
  jn_dealloc(ctx, stops);
  jn_test_run_free(&r);
  jn_outputs_free(rec.o);
  jn_model_free(model);
}

/* The linear quarter car started on its steady state over r = A sin(w t): the body moves as
 * Im(X1 e^{iwt}) from the first instant, so the ride figures are closed forms: the RMS
 * acceleration w^2 |X1| / sqrt 2, a_w that times |Wk(f)| (up to the weighting's start from
 * rest), the working space |X1 - X2|, the dynamic tyre load kt |X2 - A| / sqrt 2 over the
 * static load (M + m) g, and no time off the road. */
static void test_ride_steady_sine(void **state) {
  (void)state;
  const double A = 0.01, f = 2.0, w = 2 * JN_PI * f;
  const char *ini = "[model]\ntype = quarter-car\n[body]\nmass = 592.25\n[wheel]\nmass = 108.5\n"
                    "[tyre]\nstiffness = 258000\n[spring]\nlaw = linear\nk1 = 55000\n"
                    "[damper]\nlaw = linear\nc = 2000\n"
                    "[road]\nprofile = sine:amplitude=10mm,frequency=2\n";
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  jn_ride_report *rep = NULL;
  assert_int_equal(jn_model_load_text(ctx, ini, "s.ini", NULL, 0, 0, &model), JN_OK);
  /* [-w^2 M + k + iwc, -(k + iwc); -(k + iwc), -w^2 m + k + iwc + kt] X = [0; kt A] */
  double complex ks = QK + I * w * QC, a11 = -w * w * QM + ks, a12 = -ks,
                 a22 = -w * w * Qm + ks + QKT, det = a11 * a22 - a12 * a12;
  double complex X1 = -a12 * QKT * A / det, X2 = a11 * QKT * A / det;
  const double y0[4] = {cimag(X1), cimag(X2), w * creal(X1), w * creal(X2)};
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = 60.0, o.dt_out = 1.0 / 512, o.rtol = 1e-10, o.atol = 1e-12;
  double g[2], row[2];
  jn_model_gravity(model, g);
  assert_int_equal(jn_model_body_point(model, 0, 0, row), JN_OK);
  assert_int_equal(jn_model_body_point(model, 1, 0, row), JN_ERR_INPUT);
  assert_int_equal(jn_model_body_point(model, 0, 0, row), JN_OK);
  assert_int_equal(jn_ride_run(ctx, jn_model_mech(model), &o, y0, row, g, &rep), JN_OK);
  const jn_ride_comfort *c = jn_ride_report_comfort(rep);
  double re, im;
  jn_ride_wk_response(f, &re, &im);
  double rms = w * w * cabs(X1) / sqrt(2.0);
  assert_close(c->rms, rms, 1e-4 * rms);
  assert_close(c->aw, rms * hypot(re, im), 0.01 * rms * hypot(re, im));
  assert_int_equal(jn_ride_report_n_travel(rep), 1);
  assert_int_equal(jn_ride_report_n_wheels(rep), 1);
  const char *name;
  double st;
  const jn_ride_travel *tr = jn_ride_report_travel(rep, 0, &name);
  assert_string_equal(name, "suspension");
  assert_close(tr->max_abs, cabs(X1 - X2), 1e-4 * cabs(X1 - X2));
  const jn_ride_wheel *wh = jn_ride_report_wheel(rep, 0, &name, &st);
  assert_string_equal(name, "tyre");
  assert_close(st, (QM + Qm) * JN_GRAVITY, 1e-8);
  double ratio = QKT * cabs(X2 - A) / sqrt(2.0) / st;
  assert_close(wh->rms_ratio, ratio, 1e-4 * ratio);
  assert_close(wh->off_fraction, 0.0, 0);
  assert_int_equal(jn_ride_report_len(rep), 60 * 512 + 1); /* t = 0 and t = 60 */
  assert_null(jn_ride_report_wheel(rep, 1, NULL, NULL));
  jn_ride_report_free(rep);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

/* [road] in a model file: each bad entry names its file, line and key. */
static void test_road_section_errors(void **state) {
  (void)state;
  const char *base = "[model]\ntype = quarter-car\n[body]\nmass = 592.25\n[wheel]\nmass = 108.5\n"
                     "[tyre]\nstiffness = 258000\n[spring]\nlaw = linear\nk1 = 55000\n"
                     "[damper]\nlaw = linear\nc = 2000\n[road]\n";
  const struct {
    const char *road, *says;
  } bad[] = {
      {"speed = 10\n", "has no profile"},
      {"speed = 10\nprofile = bump:height=1\n", "t.ini:17: road.profile: road: 'bump' is not"},
      {"speed = 10\nprofile = step:height=1,size=2\n", "unknown key 'size'"},
      {"speed = 10\nprofile = ramp:height=1,length=-1\n", "length=-1: must be positive"},
      {"profile = step:height=1,at=2\n", "needs a speed > 0"},
      {"speed = -3\nprofile = step:height=1\n", "t.ini:16: road.speed"},
      {"speed = 10\nwidth = 3\nprofile = step:height=1\n", "road.width: unknown key"},
  };
  for (size_t k = 0; k < sizeof bad / sizeof *bad; k++) {
    char text[1024];
    snprintf(text, sizeof text, "%s%s", base, bad[k].road);
    jn_ctx *ctx = jn_ctx_create(NULL);
    jn_model *model = NULL;
    assert_int_equal(jn_model_load_text(ctx, text, "t.ini", NULL, 0, 0, &model), JN_ERR_INPUT);
    if (!strstr(jn_ctx_errmsg(ctx), bad[k].says)) {
      print_error("case %zu: '%s' does not say '%s'\n", k, jn_ctx_errmsg(ctx), bad[k].says);
      fail();
    }
    jn_ctx_free(ctx);
  }
  /* a network without a road element */
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  const char *net = "[model]\ntype = network\n[mass.a]\nmass = 1\n[element.s]\nbetween = a ground\n"
                    "k1 = 100\n[road]\nspeed = 10\nprofile = step:height=1\n";
  assert_int_equal(jn_model_load_text(ctx, net, "n.ini", NULL, 0, 0, &model), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "no element on the road"));
  /* show writes [road] back, and it loads to the same road */
  const char *good = "[model]\ntype = network\n[mass.a]\nmass = 1\n[element.s]\nbetween = a road\n"
                     "k1 = 100\n[road]\nspeed = 36kmh\nprofile = step:height=1,at=5\n";
  assert_int_equal(jn_model_load_text(ctx, good, "g.ini", NULL, 0, 0, &model), JN_OK);
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  assert_non_null(f);
  assert_int_equal(jn_model_write_ini(model, f), JN_OK);
  fclose(f);
  assert_non_null(strstr(buf, "[road]\nspeed = 36kmh\nprofile = step:height=1,at=5\n"));
  jn_model *back = NULL;
  assert_int_equal(jn_model_load_text(ctx, buf, "back.ini", NULL, 0, 0, &back), JN_OK);
  double r1, d1, r2, d2;
  jn_road_at(jn_mech_road(jn_model_mech(back)), JN_TRACK_LEFT, 0, 0.6, &r1, &d1);
  jn_road_at(jn_mech_road(jn_model_mech(model)), JN_TRACK_LEFT, 0, 0.6, &r2, &d2);
  assert_close(r1, 1.0, 0);
  assert_close(r2, 1.0, 0);
  free(buf);
  jn_model_free(back);
  jn_model_free(model);
  jn_ctx_free(ctx);
}

/* Welch's PSD: a sine on a bin carries A^2 / 2 in its peak's neighbourhood (Parseval), and the
 * whole spectrum sums to the mean square of the record. */
static void test_psd(void **state) {
  jn_ctx *ctx = ((jn_test_fix *)*state)->ctx;
  const long n = 8192, seg = 1024;
  const double dt = 1e-2, A = 0.3, f = 12.5; /* bin 128 of 1024 at 100 Hz */
  double *x = calloc((size_t)n, sizeof *x), *p = calloc((size_t)seg / 2 + 1, sizeof *p);
  assert_non_null(x);
  assert_non_null(p);
  double ms = 0.0;
  for (long i = 0; i < n; i++) {
    x[i] = A * sin(2 * JN_PI * f * (double)i * dt) + 0.01 * cos(0.37 * (double)i * (double)i);
    ms += x[i] * x[i] / (double)n;
  }
  long nseg = 0;
  assert_int_equal(jn_ride_psd(ctx, x, n, dt, seg, p, &nseg), JN_OK);
  assert_int_equal(nseg, 15);
  double df = 1.0 / ((double)seg * dt), peak = 0.0, all = 0.0;
  for (long k = 126; k <= 130; k++)
    peak += p[k] * df;
  for (long k = 0; k <= seg / 2; k++)
    all += p[k] * df;
  assert_close(peak, A * A / 2, 0.01 * A * A / 2);
  assert_close(all, ms, 0.02 * ms);
  assert_int_equal(jn_ride_psd(ctx, x, n, dt, 1000, p, NULL), JN_ERR_INPUT);
  assert_int_equal(jn_ride_psd(ctx, x, 100, dt, 128, p, NULL), JN_ERR_INPUT);
  free(x);
  free(p);
}

JN_TEST_MAIN(JN_TEST(test_quarter_car_columns), cmocka_unit_test(test_full_car_loads),
             JN_TEST(test_accel_is_the_rate), cmocka_unit_test(test_ride_steady_sine),
             cmocka_unit_test(test_road_section_errors), JN_TEST(test_psd))
