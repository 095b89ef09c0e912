/* Road profiles (jounce/road.h): every kind's height against its formula written out here,
 * its rate r' against a central difference of r, the wheel's view at a speed and an axle
 * offset (the rear wheel sees the front's road (l1 + l2) / v later), the stop times against
 * the features' positions, the file profile (linear between knots, every knot a stop time,
 * each kind of bad file rejected), the unit parsers, every bad spec rejected with a message
 * naming the key, and the random road: reproducible bit for bit from its seed, in parallel
 * threads too, identical tracks at coherence 1, its variance the integral of the ISO 8608
 * PSD over the band; and every allocation of a road and of the ride weighting failing in
 * turn, cleanly. (The PSD per octave band is checked by tests/peer/road_psd.py.) */
#include <math.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "testutil.h"

static const double pi = 3.14159265358979323846;

static jn_road *road_of(jn_ctx *ctx, const char *spec, double v, double s0) {
  jn_road *r = NULL;
  assert_int_equal(jn_road_create(ctx, &r), JN_OK);
  if (jn_road_add(r, spec) != JN_OK) {
    print_error("%s: %s\n", spec, jn_ctx_errmsg(ctx));
    fail();
  }
  assert_int_equal(jn_road_set_motion(r, v, s0), JN_OK);
  return r;
}

/* r at the wheel against f(s) with s = s0 + v t - offset, r' against a central difference. */
typedef double (*shape_fn)(double x, const double *p);

static void check_shape(const char *spec, shape_fn f, const double *par, int in_time, double t_lo,
                        double t_hi) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  const double v = 10 / 3.6, s0 = 0.3, offsets[2] = {0.0, 2.945};
  jn_road *r = road_of(ctx, spec, v, s0);
  for (int o = 0; o < 2; o++)
    for (int tr = 0; tr < 2; tr++)
      for (int i = 0; i <= 2000; i++) {
        double t = t_lo + (t_hi - t_lo) * (i + 0.37) / 2000.0, h, hd;
        double x = in_time ? t : s0 + v * t - offsets[o];
        jn_road_at(r, tr, offsets[o], t, &h, &hd);
        assert_close(h, f(x, par), 1e-12);
        /* r' against a central difference of the formula in t, except across a kink or a
         * jump (where the second difference is not O(dx^2)) */
        double eps = 1e-6, dx = in_time ? eps : v * eps;
        double fp = f(x + dx, par), fm = f(x - dx, par), f0 = f(x, par);
        if (fabs(fp - 2 * f0 + fm) < 1e-9) assert_close(hd, (fp - fm) / (2 * eps), 1e-5);
      }
  jn_road_free(r);
  jn_ctx_free(ctx);
}

static double half_sine(double x, const double *p) {
  return x >= p[1] && x <= p[1] + p[2] ? p[0] * sin(pi * (x - p[1]) / p[2]) : 0.0;
}
static double pothole(double x, const double *p) {
  return x >= p[1] && x <= p[1] + p[2] ? -p[0] * (1 - cos(2 * pi * (x - p[1]) / p[2])) / 2 : 0.0;
}
static double ramp(double x, const double *p) {
  return x < p[1] ? 0.0 : x > p[1] + p[2] ? p[0] : p[0] * (x - p[1]) / p[2];
}
static double step(double x, const double *p) { return x >= p[1] ? p[0] : 0.0; }
static double sine(double x, const double *p) { return p[0] * sin(2 * pi * x / p[1]); }
static double sine_t(double x, const double *p) { return p[0] * sin(2 * pi * p[1] * x); }
static double chirp(double x, const double *p) {
  if (x < 0 || x > p[3]) return 0.0;
  return p[0] * sin(2 * pi * (p[1] * x + (p[2] - p[1]) * x * x / (2 * p[3])));
}

static void test_shapes(void **state) {
  (void)state;
  const double hs[] = {0.07, 1.0, 0.5}, ph[] = {0.04, 2.0, 0.6}, rp[] = {-0.02, 1.5, 0.25};
  const double st[] = {0.03, 1.2}, sn[] = {0.01, 1.7}, snt[] = {0.005, 3.0};
  const double ch[] = {0.01, 0.5, 20.0, 2.0};
  check_shape("half-sine:height=70mm,length=50cm,at=1", half_sine, hs, 0, 0, 2);
  check_shape("pothole: depth = 4cm , length=0.6m,at=2", pothole, ph, 0, 0, 2.5);
  check_shape("ramp:height=-20mm,length=0.25,at=1.5", ramp, rp, 0, 0, 2);
  check_shape("step:height=30mm,at=1.2", step, st, 0, 0, 2);
  check_shape("sine:amplitude=1cm,wavelength=1.7m", sine, sn, 0, 0, 3);
  check_shape("sine:amplitude=5mm,frequency=3", sine_t, snt, 1, 0, 3);
  check_shape("chirp:amplitude=1cm,f0=0.5,f1=20,duration=2", chirp, ch, 1, -0.5, 2.5);
}

/* Profiles on one track only, and profiles adding up on a track. */
static void test_tracks_and_sums(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_road *r = road_of(ctx, "half-sine:height=0.1,length=1,at=0,track=left", 1.0, 0.0);
  assert_int_equal(jn_road_add(r, "step:height=0.02,at=0.2,track=right"), JN_OK);
  assert_int_equal(jn_road_add(r, "sine:amplitude=0.001,frequency=2"), JN_OK);
  assert_int_equal(jn_road_n_profiles(r), 3);
  double hl, hr, d;
  jn_road_at(r, JN_TRACK_LEFT, 0.0, 0.5, &hl, &d);
  jn_road_at(r, JN_TRACK_RIGHT, 0.0, 0.5, &hr, &d);
  double sn = 0.001 * sin(2 * pi * 2 * 0.5);
  assert_close(hl, 0.1 + sn, 1e-15);
  assert_close(hr, 0.02 + sn, 1e-15);
  jn_road_free(r);
  jn_ctx_free(ctx);
}

/* The rear wheel (offset l1 + l2) meets every feature (l1 + l2) / v after the front; a profile
 * in time is the same at both unless delay=yes. */
static void test_wheelbase_delay(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  const double v = 30 / 3.6, wb = 1.459 + 1.486, lag = wb / v;
  jn_road *r = road_of(ctx, "pothole:depth=5cm,length=0.4,at=3", v, 0.0);
  jn_road *ts = road_of(ctx, "sine:amplitude=1cm,frequency=1.3", v, 0.0);
  jn_road *td = road_of(ctx, "sine:amplitude=1cm,frequency=1.3,delay=yes", v, 0.0);
  for (int i = 0; i < 500; i++) {
    double t = 0.002 * i, hf, hr, d, df, dr;
    jn_road_at(r, 0, 0.0, t, &hf, &df);
    jn_road_at(r, 0, wb, t + lag, &hr, &dr);
    assert_close(hr, hf, 1e-12);
    assert_close(dr, df, 1e-9);
    jn_road_at(ts, 1, 0.0, t, &hf, &d);
    jn_road_at(ts, 1, wb, t, &hr, &d);
    assert_close(hr, hf, 0.0);
    jn_road_at(td, 1, wb, t + lag, &hr, &d);
    assert_close(hr, hf, 1e-12);
  }
  jn_road_free(r);
  jn_road_free(ts);
  jn_road_free(td);
  jn_ctx_free(ctx);
}

static void test_stop_times(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  const double v = 10 / 3.6, s0 = 0.25, wb = 2.945;
  jn_road *r = road_of(ctx, "half-sine:height=70mm,length=0.5,at=1", v, s0);
  assert_int_equal(jn_road_add(r, "step:height=1cm,at=4,track=right"), JN_OK);
  assert_int_equal(jn_road_add(r, "chirp:amplitude=1mm,f0=1,f1=2,duration=3,delay=yes"), JN_OK);
  assert_int_equal(jn_road_add(r, "iso8608:class=A,length=50"), JN_OK); /* smooth: no stops */
  double t[16];
  long n;
  /* front left: the bump's start and end, the chirp's start and end */
  assert_int_equal(jn_road_stop_times(r, JN_TRACK_LEFT, 0.0, 0.0, 10.0, t, 16, &n), JN_OK);
  double want[] = {(1 - s0) / v, (1.5 - s0) / v, 3.0};
  assert_int_equal(n, 3); /* the chirp's start is t0 itself, outside (t0, t1) */
  for (int i = 0; i < 3; i++)
    assert_close(t[i], want[i], 1e-14);
  /* rear right: everything (l1 + l2) / v later, the step too */
  assert_int_equal(jn_road_stop_times(r, JN_TRACK_RIGHT, wb, 0.0, 10.0, t, 16, &n), JN_OK);
  double rear[] = {wb / v, (1 - s0 + wb) / v, (1.5 - s0 + wb) / v, (4 - s0 + wb) / v, 3.0 + wb / v};
  assert_int_equal(n, 5);
  for (int i = 0; i < 5; i++)
    assert_close(t[i], rear[i], 1e-14);
  /* a window, and a cap smaller than the count */
  assert_int_equal(jn_road_stop_times(r, JN_TRACK_RIGHT, wb, 1.2, 2.0, t, 1, &n), JN_OK);
  assert_int_equal(n, 2);
  assert_close(t[0], rear[1], 1e-14);
  assert_int_equal(jn_road_stop_times(r, 2, 0.0, 0.0, 1.0, NULL, 0, &n), JN_ERR_INPUT);
  jn_road_free(r);
  jn_ctx_free(ctx);
}

static char *write_tmp(const char *text) {
  char *path = malloc(64);
  strcpy(path, "/tmp/jn_road_XXXXXX");
  int fd = mkstemp(path);
  assert_true(fd >= 0);
  assert_int_equal(write(fd, text, strlen(text)), (ssize_t)strlen(text));
  close(fd);
  return path;
}

/* jn_road_add(spec) fails with JN_ERR_INPUT, a message holding `why`, and no profile added. */
static void expect_rejected(const char *spec, const char *why) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_road *r = NULL;
  assert_int_equal(jn_road_create(ctx, &r), JN_OK);
  int st = jn_road_add(r, spec);
  if (st != JN_ERR_INPUT || !strstr(jn_ctx_errmsg(ctx), why)) {
    print_error("'%s': status %d, message '%s', expected '%s'\n", spec, st, jn_ctx_errmsg(ctx),
                why);
    fail();
  }
  assert_int_equal(jn_road_n_profiles(r), 0);
  jn_road_free(r);
  jn_ctx_free(ctx);
}

static void test_file_profile(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  /* knots every 0.1 m over 5 m, heights from a formula */
  char text[8192] = "s,height\n";
  double hk[51];
  for (int i = 0; i <= 50; i++) {
    hk[i] = 0.01 * sin(0.7 * i) + 0.002 * i;
    snprintf(text + strlen(text), sizeof text - strlen(text), "%.1f, %.17g\r\n", 0.1 * i, hk[i]);
  }
  char *path = write_tmp(text), spec[128];
  snprintf(spec, sizeof spec, "file:path=%s", path);
  const double v = 2.0;
  jn_road *r = road_of(ctx, spec, v, 0.0);
  for (int i = 0; i < 50; i++)
    for (int q = 0; q < 4; q++) {
      double th = q / 4.0, s = 0.1 * (i + th), h, hd;
      jn_road_at(r, q & 1, 0.0, s / v, &h, &hd);
      assert_close(h, (1 - th) * hk[i] + th * hk[i + 1], 1e-14);
      assert_close(hd, (hk[i + 1] - hk[i]) / 0.1 * v, 1e-10);
    }
  double h, hd;
  jn_road_at(r, 0, 0.0, -1.0, &h, &hd); /* the end heights are held */
  assert_close(h, hk[0], 0.0);
  jn_road_at(r, 0, 0.0, 100.0, &h, &hd);
  assert_close(h, hk[50], 0.0);
  assert_close(hd, 0.0, 0.0);
  /* every knot is a stop time */
  double t[64];
  long n;
  assert_int_equal(jn_road_stop_times(r, 0, 0.0, -1.0, 10.0, t, 64, &n), JN_OK);
  assert_int_equal(n, 51);
  for (int i = 0; i <= 50; i++)
    assert_close(t[i], 0.1 * i / v, 1e-15);
  jn_road_free(r);
  unlink(path);
  free(path);

  /* s,left,right: one column per track */
  path = write_tmp("# measured\ns,left,right\n0,0,0\n1,0.01,-0.01\n");
  snprintf(spec, sizeof spec, "file:path=%s", path);
  r = road_of(ctx, spec, 1.0, 0.0);
  jn_road_at(r, JN_TRACK_LEFT, 0.0, 0.5, &h, &hd);
  assert_close(h, 0.005, 1e-15);
  jn_road_at(r, JN_TRACK_RIGHT, 0.0, 0.5, &h, &hd);
  assert_close(h, -0.005, 1e-15);
  jn_road_free(r);
  snprintf(spec, sizeof spec, "file:path=%s,track=left", path);
  expect_rejected(spec, "track= does not apply");
  unlink(path);
  free(path);
  jn_ctx_free(ctx);
}

static void expect_bad_file(const char *text, const char *why) {
  char *path = write_tmp(text), spec[128];
  snprintf(spec, sizeof spec, "file:path=%s", path);
  expect_rejected(spec, why);
  unlink(path);
  free(path);
}

static void test_bad_files(void **state) {
  (void)state;
  expect_bad_file("", "path=/tmp/jn_road_");
  expect_bad_file("", "is empty");
  expect_bad_file("s,height\n# nothing\n\n", "empty");
  expect_bad_file("0,0\n1,0.1\n1,0.2\n", "line 3: s = 1 does not increase");
  expect_bad_file("0,0\n2,0.1\n1,0.2\n", "does not increase");
  expect_bad_file("0,0\n1,nan\n", "line 2: 'nan' is not a finite number");
  expect_bad_file("0,0\n1,inf\n", "not a finite number");
  expect_bad_file("0,0\n1,1e999\n", "not a finite number");
  expect_bad_file("0,0\n1,0.1x\n", "not a finite number");
  expect_bad_file("0,0\n1,0.1,0.2\n", "3 columns, expected 2");
  expect_bad_file("x,height\n0,0\n", "header");
  expect_bad_file("0\n", "1 columns");
  /* not a regular file, or no file at all */
  const char *paths[] = {"/tmp", "/dev/null", "/nonexistent/road.csv"};
  const char *why[] = {"path=/tmp: is a directory", "is a character device", "No such file"};
  for (int i = 0; i < 3; i++) {
    char spec[128];
    snprintf(spec, sizeof spec, "file:path=%s", paths[i]);
    expect_rejected(spec, why[i]);
  }
}

static void test_bad_specs(void **state) {
  (void)state;
  static const char *const bad[][2] = {
      {"bump:height=1", "'bump' is not a profile"},
      {"", "'' is not a profile"},
      {"half-sine:height=70mm,lenght=0.5", "unknown key 'lenght'"},
      {"half-sine:height=70mm,length=-0.5", "length=-0.5: must be positive"},
      {"half-sine:height=70mm,length=0", "length=0: must be positive"},
      {"half-sine:length=0.5", "height= is missing"},
      {"half-sine", "height= is missing"},
      {"half-sine:height=70mm,length=0.5,at=1km", "at=1km: not a length (m, mm, cm)"},
      {"sine:amplitude=1cm,frequency=3Hz", "frequency=3Hz: not a number"},
      {"ramp:height=1,length=1,height=2", "height= is given twice"},
      {"step:height=", "height= has no value"},
      {"step:height=abc", "height=abc: not a length"},
      {"step:height=1,track=middle", "track=middle: not one of left,right,both"},
      {"step:height=1,,at=2", "'' is not KEY=VALUE"},
      {"pothole:depth=-5cm,length=1", "depth=-5cm: must be positive"},
      {"sine:amplitude=1cm", "wavelength= (in distance) or frequency= (in time), one of them"},
      {"sine:amplitude=1cm,wavelength=2,frequency=1", "not both"},
      {"sine:amplitude=1cm,frequency=0", "frequency=0: must be positive"},
      {"sine:amplitude=1cm,frequency=2,delay=maybe", "delay=maybe"},
      {"chirp:amplitude=1cm,f0=1,f1=5", "duration= is missing"},
      {"chirp:amplitude=1cm,f0=1,f1=5,duration=-1", "duration=-1: must be positive"},
      {"iso8608:length=100", "class= is missing"},
      {"iso8608:class=Z,length=100", "class=Z: not one of A .. H"},
      {"iso8608:class=CD,length=100", "class=CD"},
      {"iso8608:class=C", "length= is missing"},
      {"iso8608:class=C,length=1e9", "length=1e+09 m: at most"},
      {"iso8608:class=C,length=100,seed=-1", "seed=-1"},
      {"iso8608:class=C,length=100,seed=1.5", "seed=1.5"},
      {"iso8608:class=C,length=100,coherence=1.5", "coherence=1.5: must be in [0, 1]"},
      {"iso8608:class=C,length=100,coherence=-0.1", "coherence=-0.1"},
      {"file:track=left", "path= is missing"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
    expect_rejected(bad[i][0], bad[i][1]);
  /* a profile in distance needs a speed; one in time does not */
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_road *r = NULL;
  assert_int_equal(jn_road_create(ctx, &r), JN_OK);
  assert_int_equal(jn_road_add(r, "sine:amplitude=1cm,frequency=2"), JN_OK);
  assert_int_equal(jn_road_set_motion(r, 0.0, 0.0), JN_OK);
  assert_int_equal(jn_road_add(r, "step:height=1cm,at=1"), JN_OK);
  assert_true(jn_road_needs_speed(r));
  assert_int_equal(jn_road_set_motion(r, 0.0, 0.0), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "speed"));
  assert_int_equal(jn_road_set_motion(r, -3.0, 0.0), JN_ERR_INPUT);
  assert_int_equal(jn_road_set_motion(r, NAN, 0.0), JN_ERR_INPUT);
  jn_road_free(r);
  jn_ctx_free(ctx);
}

static void test_units(void **state) {
  (void)state;
  double x;
  const char *len[] = {"70mm", "7cm", "0.07m", "0.07", "7e-2"};
  for (int i = 0; i < 5; i++) {
    assert_int_equal(jn_parse_quantity_as(len[i], JN_UNIT_LENGTH, &x), JN_OK);
    assert_close(x, 0.07, 1e-17);
  }
  const char *spd[] = {"36kmh", "36km/h", "10m/s", "10"};
  for (int i = 0; i < 4; i++) {
    assert_int_equal(jn_parse_speed(spd[i], &x), JN_OK);
    assert_close(x, 10.0, 1e-14);
  }
  const char *bad[] = {"mm", "7 mm x", "7km", "10kph", "", "nan", "inf"};
  for (int i = 0; i < 7; i++)
    assert_int_equal(jn_parse_quantity_as(bad[i], JN_UNIT_LENGTH, &x), JN_ERR_INPUT);
  assert_int_equal(jn_parse_speed("10mph", &x), JN_ERR_INPUT);
}

/* The random road: the same bits from the same seed, in parallel threads too. */
typedef struct {
  double h[64];
  int status;
} sample;

static void *sample_iso(void *arg) {
  sample *out = arg;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_road *r = NULL;
  out->status = jn_road_create(ctx, &r);
  if (!out->status) out->status = jn_road_add(r, "iso8608:class=D,length=300,seed=42");
  if (!out->status) out->status = jn_road_set_motion(r, 20.0, 0.0);
  for (int i = 0; i < 64 && !out->status; i++) {
    double d;
    jn_road_at(r, i & 1, 0.0, 0.37 * i, &out->h[i], &d);
  }
  jn_road_free(r);
  jn_ctx_free(ctx);
  return NULL;
}

static void test_iso_reproducible(void **state) {
  (void)state;
  sample serial, par[4];
  pthread_t th[4];
  sample_iso(&serial);
  assert_int_equal(serial.status, JN_OK);
  for (int i = 0; i < 4; i++)
    assert_int_equal(pthread_create(&th[i], NULL, sample_iso, &par[i]), 0);
  for (int i = 0; i < 4; i++) {
    pthread_join(th[i], NULL);
    assert_int_equal(par[i].status, JN_OK);
    assert_memory_equal(par[i].h, serial.h, sizeof serial.h);
  }
  /* another seed: another road; the tracks differ at coherence 0, agree at 1 */
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_road *a = road_of(ctx, "iso8608:class=D,length=300,seed=43", 20.0, 0.0);
  jn_road *c = road_of(ctx, "iso8608:class=D,length=300,seed=42,coherence=1", 20.0, 0.0);
  int same = 0;
  for (int i = 0; i < 64; i++) {
    double h, d, hl, hr;
    jn_road_at(a, i & 1, 0.0, 0.37 * i, &h, &d);
    same += h == serial.h[i];
    jn_road_at(c, JN_TRACK_LEFT, 0.0, 0.37 * i, &hl, &d);
    jn_road_at(c, JN_TRACK_RIGHT, 0.0, 0.37 * i, &hr, &d);
    assert_close(hr, hl, 1e-15 * (1 + fabs(hl)));
    if (i % 2 == 0) assert_close(hl, serial.h[i], 1e-15); /* left: the same stream */
  }
  assert_int_equal(same, 0);
  jn_road_free(a);
  jn_road_free(c);
  jn_ctx_free(ctx);
}

/* The variance of the road (mean square over one period, sampled finely) is the integral of
 * Gd(n) = Gd(n0) (n / n0)^-2 over the synthesised band 0.01 .. 10 cycles/m, harmonics of 1/L:
 * a check of the amplitude scaling, independent of any spectral estimate. Also: the road
 * repeats after L, and r' is the derivative of r. */
static void test_iso_variance(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  const double L = 400.0, n0 = 0.1;
  const char *cls = "ACH";
  for (int c = 0; c < 3; c++) {
    char spec[96];
    snprintf(spec, sizeof spec, "iso8608:class=%c,length=%g,seed=%d", cls[c], L, 7 + c);
    jn_road *r = road_of(ctx, spec, 1.0, 0.0);
    double gd0 = 16e-6 * pow(4.0, cls[c] - 'A'), want = 0.0;
    for (int k = 1; k / L <= 10.0 + 1e-12; k++)
      if (k / L >= 0.01 - 1e-12) want += gd0 * pow(k / L / n0, -2.0) / L;
    for (int tr = 0; tr < 2; tr++) {
      const int N = 1 << 18;
      double ms = 0.0, mean = 0.0;
      for (int j = 0; j < N; j++) {
        double h, d;
        jn_road_at(r, tr, 0.0, L * j / N, &h, &d);
        ms += h * h / N;
        mean += h / N;
      }
      assert_close(mean, 0.0, 1e-9 * sqrt(want));
      assert_close(ms, want, 1e-3 * want);
      double h1, h2, d1, d2, hp, hm;
      jn_road_at(r, tr, 0.0, 123.456, &h1, &d1);
      jn_road_at(r, tr, 0.0, 123.456 + L, &h2, &d2);
      assert_close(h2, h1, 1e-12 * sqrt(want));
      jn_road_at(r, tr, 0.0, 123.456 + 1e-5, &hp, &d2);
      jn_road_at(r, tr, 0.0, 123.456 - 1e-5, &hm, &d2);
      assert_close(d1, (hp - hm) / 2e-5, 1e-4 * (fabs(d1) + sqrt(want)));
    }
    jn_road_free(r);
  }
  jn_ctx_free(ctx);
}

/* Every allocation of a road (spec, ISO grid, file) and of the ride weighting fails in turn:
 * each failure is a status, and nothing is left allocated. */
static int alloc_scenario(jn_test_counter *c, const char *file_spec) {
  jn_allocator a = {jn_test_malloc, jn_test_realloc, jn_test_free, c};
  jn_ctx *ctx = jn_ctx_create(&a);
  if (!ctx) return 0;
  jn_road *r = NULL;
  double acc[600], t[8];
  long n;
  jn_ride_comfort cf;
  for (int i = 0; i < 600; i++)
    acc[i] = sin(0.1 * i);
  int st = jn_road_create(ctx, &r);
  if (!st) st = jn_road_add(r, "half-sine:height=70mm,length=0.5,at=1");
  if (!st) st = jn_road_add(r, "iso8608:class=C,length=20,seed=3,coherence=0.5");
  if (!st) st = jn_road_add(r, file_spec);
  if (!st) st = jn_road_add(r, "step:height=1cm,at=2,track=right");
  if (!st) st = jn_road_set_motion(r, 5.0, 0.0);
  if (!st) st = jn_road_stop_times(r, 0, 0.0, 0.0, 10.0, t, 8, &n);
  if (!st) st = jn_ride_comfort_of(ctx, acc, 600, 0.01, &cf);
  if (st) assert_true(st == JN_ERR_NOMEM && strlen(jn_ctx_errmsg(ctx)) > 0);
  jn_road_free(r);
  jn_ctx_free(ctx);
  return st == JN_OK;
}

static void test_allocation_failures(void **state) {
  (void)state;
  char text[4096] = "s,height\n", spec[96];
  for (int i = 0; i < 300; i++) /* > 256 knots: the knot arrays grow once */
    snprintf(text + strlen(text), sizeof text - strlen(text), "%d,%d\n", i, i % 3);
  char *path = write_tmp(text);
  snprintf(spec, sizeof spec, "file:path=%s", path);
  long k = 1;
  for (;; k++) {
    jn_test_counter c = {0, k, 0};
    int done = alloc_scenario(&c, spec);
    assert_int_equal(c.live, 0);
    if (done) break;
  }
  print_message("road and ride: each of %ld allocations failed in turn, no block left\n", k - 1);
  assert_true(k > 10);
  unlink(path);
  free(path);
}

JN_TEST_MAIN(cmocka_unit_test(test_shapes), cmocka_unit_test(test_tracks_and_sums),
             cmocka_unit_test(test_wheelbase_delay), cmocka_unit_test(test_stop_times),
             cmocka_unit_test(test_file_profile), cmocka_unit_test(test_bad_files),
             cmocka_unit_test(test_bad_specs), cmocka_unit_test(test_units),
             cmocka_unit_test(test_iso_reproducible), cmocka_unit_test(test_iso_variance),
             cmocka_unit_test(test_allocation_failures))
