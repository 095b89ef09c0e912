/* The mechanical form's specialised flow (models/mech_fast.c) against the general element
 * kernel it replaces in the simulator (jn_kernel_accel, which looks every element's law up
 * from the branch at each call): on every preset, on variants that bring in each law form
 * (compliant stops, valves, unilateral contacts, anti-roll bars, skyhook and clipped
 * semi-active dampers), on a network whose elements share coordinates (the runs that keep them
 * in registers), on random networks (random row lengths, spring degrees up to 9, damper laws
 * and stops) and on a chain of 70 piecewise dampers (wide branches over two words), at random
 * states in every branch (random branches where there are too many), the accelerations must be
 * the same numbers: the specialised flow keeps the kernel's operations in its order, so
 * equality is exact, not a tolerance. The system's flow, which the simulator calls, must equal
 * jn_mech_flow_bits (the general path) the same way, and the energy, whose potentials are now
 * decoded once per element, must equal the sum of jn_law_element_potential (which decodes the
 * law at each call), both as jn_mech_energy and as the specialised runs compute it. Driven models
 * (every preset over a bump, a sine road and an ISO 8608 road, and under a harmonic force) must
 * give jn_kernel_accel_shift's and jn_mech_accel_at's numbers the same way. Both kernels
 * against what does not come from them: one mass on the presets' law kinds against its force
 * written out. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/jounce.h"
#include "models/hybrid.h"
#include "models/mech_fast.h"
#include "sim_run.h"
#include "testutil.h"

/* xorshift64*: reproducible random numbers without global state */
static double uniform(uint64_t *s, double lo, double hi) {
  *s ^= *s >> 12, *s ^= *s << 25, *s ^= *s >> 27;
  return lo + (hi - lo) * (double)((*s * 2685821657736338717ull) >> 11) / 9007199254740992.0;
}

static void random_state(uint64_t *rng, int n, double *y) {
  for (int i = 0; i < n; i++) {
    y[i] = uniform(rng, -0.12, 0.12); /* reaches the stops' gaps (0.02 .. 0.06) */
    y[n + i] = uniform(rng, -1.5, 1.5);
  }
}

static void random_bits(uint64_t *rng, int ng, jn_bits *bits) {
  memset(bits, 0, (size_t)JN_BITS_WORDS(ng > 0 ? ng : 1) * sizeof *bits);
  for (int j = 0; j < ng; j++)
    if (uniform(rng, 0, 1) < 0.5) bits[j >> 6] |= (jn_bits)1 << (j & 63);
}

/* Each component equal as numbers (zeros may differ in sign), named where not. */
static void assert_same(const char *what, const char *which, long b, int n, const double *got,
                        const double *want) {
  for (int i = 0; i < n; i++)
    if (!(got[i] == want[i])) {
      print_error("%s, %s, branch %ld, component %d: %.17g against the general path's %.17g\n",
                  what, which, b, i, got[i], want[i]);
      fail();
    }
}

/* The comparisons above on mechanical form m; returns the branches compared and, in *shared,
 * how many runs of the specialised flow share coordinates. */
static long check_mech(const jn_mech *m, const char *what, uint64_t seed, int *shared) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  int n = jn_mech_ndof(m), ng = jn_mech_n_guards(m), words = JN_BITS_WORDS(ng > 0 ? ng : 1);
  int all = ng <= 10;
  long nb = all ? 1L << ng : 200;
  double *y = calloc((size_t)(2 * n + 1), sizeof *y), *a = calloc((size_t)n, sizeof *a);
  double *g = calloc((size_t)n, sizeof *g), *f = calloc((size_t)(2 * n + 1), sizeof *f);
  double *h = calloc((size_t)(2 * n), sizeof *h), *U = calloc((size_t)jn_mech_n_elements(m), 8);
  double *V = calloc((size_t)jn_mech_n_elements(m), 8);
  jn_bits *bits = calloc((size_t)words, sizeof *bits);
  assert_true(y && a && g && f && h && U && V && bits);
  jn_mech_fast *fast = NULL;
  assert_int_equal(jn_mech_fast_create(m, &fast), JN_OK);
  assert_non_null(fast); /* no preset here is driven: each gets the specialised flow */
  assert_true(jn_mech_fast_runs(fast, shared) >= 1);
  jn_system *sys = NULL;
  int st = jn_mech_system_smooth(ctx, m, 0, &sys);
  if (st != JN_OK) print_error("%s: %s\n", what, jn_ctx_errmsg(ctx));
  assert_int_equal(st, JN_OK);
  const jn_system_desc *d = jn_system_get_desc(sys);
  uint64_t rng = seed;
  for (long b = 0; b < nb; b++) {
    if (all) {
      memset(bits, 0, (size_t)words * sizeof *bits);
      bits[0] = (jn_bits)b;
    } else {
      random_bits(&rng, ng, bits);
    }
    for (int k = 0; k < 4; k++) {
      random_state(&rng, n, y);
      jn_mech_fast_accel(fast, y, bits, a);
      jn_kernel_accel(m, y, bits, g);
      assert_same(what, "accelerations", b, n, a, g);
      /* what the simulator calls, against the general flow (sliding dampers included) */
      int rc = d->wide ? d->flow_bits(0.0, y, f, bits, d->user_data)
                       : d->flow(0.0, y, f, (int)bits[0], d->user_data);
      assert_int_equal(rc, 0);
      jn_mech_flow_bits(m, y, bits, h);
      assert_same(what, "flow", b, 2 * n, f, h);
    }
  }
  /* the energy: potentials decoded once against the law decoded at each call */
  for (int k = 0; k < 64; k++) {
    random_state(&rng, n, y);
    jn_mech_deflections(m, y, U, V);
    double E = 0.0;
    for (int i = 0; i < n; i++)
      E += 0.5 * jn_mech_mass(m, i) * y[n + i] * y[n + i];
    for (int e = 0; e < jn_mech_n_elements(m); e++)
      E += jn_law_element_potential(jn_mech_element_law(m, e), U[e]);
    /* the general sum, the runs' (what the energy watch reads), the system's */
    double got[3] = {jn_mech_energy(m, y), jn_mech_fast_energy(fast, y),
                     d->energy ? d->energy(y, d->user_data) : E};
    for (int w = 0; w < 3; w++)
      if (!(got[w] == E)) {
        print_error("%s: energy %d %.17g against %.17g\n", what, w, got[w], E);
        fail();
      }
  }
  jn_system_free(sys);
  jn_mech_fast_free(fast);
  free(y), free(a), free(g), free(f), free(h), free(U), free(V), free(bits);
  jn_ctx_free(ctx);
  return nb;
}

static int check_model(const char *label, const char *name, const char *text,
                       const char *const *sets, int nsets, uint64_t seed) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_model *model = NULL;
  int st = text ? jn_model_load_text(ctx, text, name, sets, nsets, 0, &model)
                : jn_model_load(ctx, name, sets, nsets, 0, &model);
  if (st != JN_OK) print_error("%s: %s\n", name, jn_ctx_errmsg(ctx));
  assert_int_equal(st, JN_OK);
  int shared = 0;
  long nb = check_mech(jn_model_mech(model), label, seed, &shared);
  printf("%-44s %3d guards, %ld branches compared, %d runs share coordinates\n", label,
         jn_mech_n_guards(jn_model_mech(model)), nb, shared);
  jn_model_free(model);
  jn_ctx_free(ctx);
  return shared;
}

static void test_presets(void **state) {
  (void)state;
  assert_true(jn_model_n_presets() >= 6);
  for (int i = 0; i < jn_model_n_presets(); i++) {
    int shared = check_model(jn_model_preset_name(i), jn_model_preset_name(i), NULL, NULL, 0,
                             0x9e3779b97f4a7c15ull + (uint64_t)i);
    /* the full cars' four corners share z, alpha, beta */
    if (strncmp(jn_model_preset_name(i), "full-car", 8) == 0) assert_int_equal(shared, 1);
  }
}

/* Runs whose elements share coordinates, of two and three terms: springs and dampers from
 * one hub to four masses, then levers on the hub and a beam to each of them. */
static void test_shared_rows(void **state) {
  (void)state;
  char text[4096];
  size_t len = (size_t)snprintf(text, sizeof text,
                                "[model]\ntype = network\n[mass.hub]\nmass = 20\n"
                                "[mass.beam]\nmass = 5\n");
  for (int i = 0; i < 4; i++)
    len += (size_t)snprintf(text + len, sizeof text - len, "[mass.w%d]\nmass = %d\n", i, 2 + i);
  for (int i = 0; i < 4; i++)
    len += (size_t)snprintf(text + len, sizeof text - len,
                            "[element.s%d]\nbetween = hub w%d\nk1 = %d\nk3 = 1e5\ndamper = "
                            "piecewise-linear\nc1_compression = %d\nc1_rebound = 30\n",
                            i, i, 1000 + 100 * i, 5 + i);
  for (int i = 0; i < 4; i++)
    len += (size_t)snprintf(text + len, sizeof text - len,
                            "[element.l%d]\ncombination = 1 hub -0.%d beam -1 w%d\nk1 = %d\n"
                            "damper = piecewise-cubic\nc1_compression = 3\nc1_rebound = 9\n"
                            "c3_compression = 1\nc3_rebound = 4\n",
                            i, 3 + i, i, 500 + 10 * i);
  for (int i = 0; i < 4; i++)
    len += (size_t)snprintf(text + len, sizeof text - len,
                            "[element.g%d]\nbetween = w%d ground\nk1 = 4000\n", i, i);
  len += (size_t)snprintf(text + len, sizeof text - len,
                          "[element.gb]\nbetween = beam ground\nk1 = 100\n");
  assert_true(len < sizeof text);
  assert_int_equal(check_model("hub and levers", "hub", text, NULL, 0, 77), 2);
}

/* Every law form the presets do not have: stops (spring and f0 per state), a valve (d0 per
 * stage), unilateral tyres (a lifted law per state), anti-roll bars (rows of 3 terms), the
 * cubic dampers with stops. */
static void test_law_variants(void **state) {
  (void)state;
  const char *stops[] = {"spring.gap_compression=0.03", "spring.gap_rebound=0.05",
                         "spring.stop_k1=2e5", "spring.stop_k3=1e9"};
  const char *valve[] = {"damper.law=valve", "damper.knee1_rebound=0.1",
                         "damper.slope2_rebound=2500"};
  const char *contact[] = {"tyre.contact=unilateral"};
  const char *bars[] = {"front.antiroll=20000", "rear.antiroll=12000"};
  const char *fstops[] = {"front.gap_compression=0.04", "front.stop_k1=1e5",
                          "rear.gap_rebound=0.06", "rear.stop_k3=5e8"};
  check_model("quarter-car-pwl, compliant stops", "quarter-car-pwl", NULL, stops, 4, 1);
  check_model("quarter-car-pwc, compliant stops", "quarter-car-pwc", NULL, stops, 4, 2);
  check_model("quarter-car-pwl, valve", "quarter-car-pwl", NULL, valve, 3, 3);
  check_model("quarter-car-pwl, unilateral tyre", "quarter-car-pwl", NULL, contact, 1, 4);
  check_model("full-car-pwl, unilateral tyres", "full-car-pwl", NULL, contact, 1, 5);
  check_model("full-car-pwc, anti-roll bars", "full-car-pwc", NULL, bars, 2, 6);
  check_model("full-car-pwc, compliant stops", "full-car-pwc", NULL, fstops, 4, 7);
}

/* Semi-active dampers: the skyhook slides on its switching surface (the flow's correction
 * after the accelerations), the clipped law adds c W along its row (the kernel's second pass). */
static void test_semiactive(void **state) {
  (void)state;
  static const char *const laws[] = {"law = skyhook\nc_min = 300\nc_max = 3000\n",
                                     "law = clipped-skyhook\nc_min = 300\nc_max = 3000\n"
                                     "c_sky = 2500\n",
                                     "law = clipped-groundhook\nc_min = 300\nc_max = 3000\n"
                                     "c_ground = 2000\n"};
  for (int i = 0; i < 3; i++) {
    char text[1024];
    snprintf(text, sizeof text,
             "[model]\ntype = quarter-car\n[body]\nmass = 592.25\n[wheel]\nmass = 108.5\n"
             "[tyre]\nstiffness = 258000\n[spring]\nlaw = linear\nk1 = 55000\n[damper]\n%s",
             laws[i]);
    static const char *const label[] = {"quarter car, skyhook", "quarter car, clipped skyhook",
                                        "quarter car, clipped groundhook"};
    check_model(label[i], label[i], text, NULL, 0, (uint64_t)(10 + i));
  }
}

/* A random network: masses, elements between two of them, to the ground or on a combination
 * of up to five, springs up to degree 9, no / linear / piecewise-linear / piecewise-cubic
 * dampers, compliant stops. */
static void random_network(uint64_t *rng, char *text, size_t cap) {
  int nm = 3 + (int)uniform(rng, 0, 4), ne = 4 + (int)uniform(rng, 0, 8), guards = 0;
  size_t len = (size_t)snprintf(text, cap, "[model]\ntype = network\n");
  for (int i = 0; i < nm; i++)
    len += (size_t)snprintf(text + len, cap - len, "[mass.m%d]\nmass = %.6g\n", i,
                            uniform(rng, 1, 50));
  for (int e = 0; e < ne; e++) {
    len += (size_t)snprintf(text + len, cap - len, "[element.e%d]\n", e);
    double r = uniform(rng, 0, 1);
    int a = (int)uniform(rng, 0, nm), b = (a + 1 + (int)uniform(rng, 0, nm - 1)) % nm;
    if (r < 0.3)
      len += (size_t)snprintf(text + len, cap - len, "between = m%d ground\n", a);
    else if (r < 0.7)
      len += (size_t)snprintf(text + len, cap - len, "between = m%d m%d\n", a, b);
    else {
      int nt = 3 + (int)uniform(rng, 0, nm - 2 < 3 ? nm - 2 : 3);
      len += (size_t)snprintf(text + len, cap - len, "combination =");
      for (int k = 0; k < nt && k < nm; k++)
        len +=
            (size_t)snprintf(text + len, cap - len, " %.6g m%d", uniform(rng, -2, 2), (a + k) % nm);
      len += (size_t)snprintf(text + len, cap - len, "\n");
    }
    len += (size_t)snprintf(text + len, cap - len, "k1 = %.6g\n", uniform(rng, 100, 5000));
    for (int p = 2; p <= 9; p++)
      if (uniform(rng, 0, 1) < 0.25)
        len += (size_t)snprintf(text + len, cap - len, "k%d = %.6g\n", p, uniform(rng, 0, 1e5));
    double dk = uniform(rng, 0, 1);
    if (dk < 0.2) {
      len += (size_t)snprintf(text + len, cap - len, "damper = linear\nc = %.6g\n",
                              uniform(rng, 1, 100));
    } else if (dk < 0.5 && guards < 9) {
      len += (size_t)snprintf(text + len, cap - len,
                              "damper = piecewise-linear\nc1_compression = %.6g\nc1_rebound = "
                              "%.6g\n",
                              uniform(rng, 1, 100), uniform(rng, 1, 300));
      guards++;
    } else if (dk < 0.7 && guards < 9) {
      len += (size_t)snprintf(text + len, cap - len,
                              "damper = piecewise-cubic\nc1_compression = %.6g\nc1_rebound = "
                              "%.6g\nc3_compression = %.6g\nc3_rebound = %.6g\n",
                              uniform(rng, 1, 100), uniform(rng, 1, 300), uniform(rng, 0, 50),
                              uniform(rng, 0, 150));
      guards++;
    }
    if (uniform(rng, 0, 1) < 0.3 && guards < 9) {
      len += (size_t)snprintf(
          text + len, cap - len, "gap_compression = %.6g\nstop_k1 = %.6g\nstop_k3 = %.6g\n",
          uniform(rng, 0.02, 0.06), uniform(rng, 1e3, 1e5), uniform(rng, 0, 1e7));
      guards++;
    }
  }
  assert_true(len < cap);
}

static void test_random_networks(void **state) {
  (void)state;
  uint64_t rng = 0x243f6a8885a308d3ull;
  for (int i = 0; i < 30; i++) {
    char text[8192], name[32];
    random_network(&rng, text, sizeof text);
    snprintf(name, sizeof name, "random network %d", i);
    check_model(name, name, text, NULL, 0, rng);
  }
}

/* Seventy piecewise dampers: the branch is a bit vector (a run's guards may straddle its
 * words), the flow the simulator calls is flow_bits. */
static void test_wide_chain(void **state) {
  (void)state;
  enum { N = 70 };
  static char text[N * 200];
  size_t len = (size_t)snprintf(text, sizeof text, "[model]\ntype = network\n");
  for (int i = 0; i < N; i++) {
    len += (size_t)snprintf(text + len, sizeof text - len, "[mass.m%d]\nmass = %d\n", i, 1 + i % 3);
    len += (size_t)snprintf(text + len, sizeof text - len,
                            "[element.g%d]\nbetween = m%d ground\nk1 = 100\ndamper = "
                            "piecewise-linear\nc1_compression = 1\nc1_rebound = 3\n",
                            i, i);
    if (i)
      len += (size_t)snprintf(text + len, sizeof text - len,
                              "[element.l%d]\nbetween = m%d m%d\nk1 = 50\nk3 = 1e4\n", i, i, i - 1);
  }
  assert_true(len < sizeof text);
  check_model("chain of 70 piecewise dampers", "chain", text, NULL, 0, 99);
}

/* The driven flow (a road, harmonic forces) of mechanical form m against the general kernel's:
 * at random times, states and branches the simulator's flow must equal [x', a] with a from
 * jn_mech_accel_at (jn_kernel_accel_shift with the road's shift, then the forces), and the
 * specialised accelerations under that shift jn_kernel_accel_shift's, `==`. Returns how many
 * samples had a road under some element (the roads below must reach the wheels). */
static int check_driven(const jn_mech *m, const char *what, double t_end, uint64_t seed) {
  jn_ctx *ctx = jn_ctx_create(NULL);
  int n = jn_mech_ndof(m), ne = jn_mech_n_elements(m), ng = jn_mech_n_guards(m);
  int words = JN_BITS_WORDS(ng > 0 ? ng : 1), on_road = 0;
  double *y = calloc((size_t)(2 * n), sizeof *y), *a = calloc((size_t)n, sizeof *a);
  double *g = calloc((size_t)n, sizeof *g), *f = calloc((size_t)(2 * n), sizeof *f);
  double *h = calloc((size_t)(2 * n), sizeof *h), *sh = calloc((size_t)(2 * ne), sizeof *sh);
  jn_bits *bits = calloc((size_t)words, sizeof *bits);
  assert_true(y && a && g && f && h && sh && bits);
  jn_mech_fast *fast = NULL;
  assert_int_equal(jn_mech_fast_create(m, &fast), JN_OK);
  assert_non_null(fast);
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_system_smooth(ctx, m, 0, &sys), JN_OK);
  const jn_system_desc *d = jn_system_get_desc(sys);
  uint64_t rng = seed;
  for (int k = 0; k < 400; k++) {
    random_bits(&rng, ng, bits);
    random_state(&rng, n, y);
    double t = uniform(&rng, 0.0, t_end);
    /* the general path: the shift, the kernel over it, the forces */
    memcpy(h, y + n, (size_t)n * sizeof *h);
    jn_mech_accel_at(m, t, y, bits, sh, h + n);
    for (int e = 0; e < 2 * ne; e++)
      on_road += sh[e] != 0.0;
    jn_mech_fast_accel_shift(fast, y, bits, sh, a);
    jn_kernel_accel_shift(m, y, bits, sh, g);
    assert_same(what, "accelerations over the road", k, n, a, g);
    int rc = d->wide ? d->flow_bits(t, y, f, bits, d->user_data)
                     : d->flow(t, y, f, (int)bits[0], d->user_data);
    assert_int_equal(rc, 0);
    assert_same(what, "driven flow", k, 2 * n, f, h);
  }
  jn_system_free(sys);
  jn_mech_fast_free(fast);
  free(y), free(a), free(g), free(f), free(h), free(sh), free(bits);
  jn_ctx_free(ctx);
  return on_road;
}

/* Model `name` (a preset, or `text` when that is not NULL) over a bump, a sine road (in
 * distance, so the rear wheels see it later), an ISO 8608 road and under a harmonic force on
 * its first coordinate (no road). */
static void check_drivers(const char *name, const char *text, uint64_t seed) {
  static const char *const roads[] = {"half-sine:height=60mm,length=1,at=0.5",
                                      "sine:amplitude=20mm,wavelength=3",
                                      "iso8608:class=D,length=200,seed=3", NULL};
  for (int r = 0; r < 4; r++) {
    jn_ctx *ctx = jn_ctx_create(NULL);
    jn_model *model = NULL;
    jn_mech *m = NULL;
    jn_road *road = NULL;
    int st = text ? jn_model_load_text(ctx, text, name, NULL, 0, 0, &model)
                  : jn_model_load(ctx, name, NULL, 0, 0, &model);
    if (st == JN_OK) st = jn_mech_clone(ctx, jn_model_mech(model), &m);
    if (st == JN_OK && roads[r]) st = jn_model_road(ctx, model, "--", &roads[r], 1, 20.0, &road);
    if (st == JN_OK && roads[r]) jn_mech_set_road(m, road);
    if (st == JN_OK && !roads[r]) st = jn_mech_add_force(m, 0, 800.0, 1.7, 0.4);
    if (st != JN_OK) print_error("%s: %s\n", name, jn_ctx_errmsg(ctx));
    assert_int_equal(st, JN_OK);
    char what[128];
    snprintf(what, sizeof what, "%s, %s", name, roads[r] ? roads[r] : "harmonic force");
    /* the bump is under the front wheels for t in [0.025, 0.075] s at 20 m/s, under the rear
     * ones about 0.14 s later */
    int hits = check_driven(m, what, r == 0 ? 0.3 : 2.0, seed + (uint64_t)r);
    printf("%-64s %4d road shifts not zero\n", what, hits);
    if (roads[r]) assert_true(hits > 0);
    jn_mech_free(m);
    jn_road_free(road);
    jn_model_free(model);
    jn_ctx_free(ctx);
  }
}

/* Every preset, and a network whose elements on the road have dampers (the presets' tyres
 * have none, so only this one sees the road's rate in the flow) and cubic springs. */
static void test_driven(void **state) {
  (void)state;
  for (int i = 0; i < jn_model_n_presets(); i++)
    check_drivers(jn_model_preset_name(i), NULL, 0x51ed2701ull + 7u * (uint64_t)i);
  check_drivers("damped tyres",
                "[model]\ntype = network\n[mass.body]\nmass = 300\n"
                "[mass.wheel]\nmass = 40\n[element.susp]\nbetween = body wheel\nk1 = 2e4\n"
                "damper = piecewise-linear\nc1_compression = 800\nc1_rebound = 2400\n"
                "[element.tyre]\nbetween = wheel road\nk1 = 2e5\nk3 = 4e7\n"
                "damper = piecewise-cubic\nc1_compression = 50\nc1_rebound = 150\n"
                "c3_compression = 10\nc3_rebound = 30\n"
                "[element.mount]\nbetween = body road\nk1 = 500\ndamper = linear\nc = 20\n",
                0xd1b54a32d192ed03ull);
}

/* One mass on a piecewise-linear damper and an odd spring of degree 7 (the kinds the presets
 * take: the odd spring in U^2 and a unit row) against the force written out: a = -F / m to a
 * few roundings, in both branches, by the specialised flow and the general kernel. A mass
 * whose inverse is not finite (a subnormal) is refused, since both scale by 1 / m. */
static void test_closed_form(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_law law = {0};
  law.k[1] = 5.5e4, law.k[3] = 1.0e6, law.k[7] = 1.0e10;
  law.damper = JN_DAMPER_PIECEWISE_LINEAR, law.c1[0] = 700, law.c1[1] = 2100;
  const double mass = 77.0;
  jn_mech *m = jn_test_one_mass(ctx, mass, "corner", &law);
  jn_mech_fast *f = NULL;
  assert_int_equal(jn_mech_fast_create(m, &f), JN_OK);
  const double cases[4][2] = {{0.031, -0.7}, {-0.047, 0.4}, {0.12, 1.3}, {-0.003, -2.1}};
  for (int c = 0; c < 4; c++) {
    double y[2] = {cases[c][0], cases[c][1]}, U = y[0], V = y[1], a[1], g[1];
    jn_bits bits = V >= 0; /* bit 0 set: rebound */
    double F = law.k[1] * U + law.k[3] * pow(U, 3) + law.k[7] * pow(U, 7) + law.c1[V >= 0] * V;
    jn_mech_fast_accel(f, y, &bits, a);
    jn_kernel_accel(m, y, &bits, g);
    assert_true(fabs(a[0] + F / mass) <= 4e-16 * (fabs(F) / mass));
    assert_true(a[0] == g[0]);
  }
  jn_mech_fast_free(f);
  jn_mech_free(m);
  jn_mech *tiny = NULL;
  assert_int_equal(jn_mech_create(ctx, 1, &tiny), JN_OK);
  assert_int_equal(jn_mech_set_coord(tiny, 0, "x", 1e-310), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "finite inverse"));
  jn_mech_free(tiny);
  jn_ctx_free(ctx);
}

JN_TEST_MAIN(cmocka_unit_test(test_presets), cmocka_unit_test(test_shared_rows),
             cmocka_unit_test(test_law_variants), cmocka_unit_test(test_semiactive),
             cmocka_unit_test(test_random_networks), cmocka_unit_test(test_wide_chain),
             cmocka_unit_test(test_driven), cmocka_unit_test(test_closed_form))
