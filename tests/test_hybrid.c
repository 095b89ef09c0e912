/* Rigid stops and dry friction (jounce/hybrid.h) against closed forms: a preloaded mass on a
 * spring dropped onto a rigid stop with e = 0.5 (every bounce time, the accumulation time from
 * the exact flight times, then held on the stop until a pull takes it off), the Coulomb-damped
 * oscillator (turning points 2F/k closer each half-period, stuck at the first with
 * |x| <= F_s/k, at a whole number of half-periods), momentum conservation of an impact between
 * two free masses, the constrained flow's Jacobian against finite differences, the projector
 * of a stuck branch, bad parameters, and the output quantities of friction and stop elements
 * (sliding: the spring plus F sign V; stuck or held: whatever balances the spring, so that
 * nothing moves) against closed forms, through the constraint layer (models/constraint.c). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

#include "jounce/hybrid.h"
#include "jounce/limits.h"
#include "jounce/modes.h"
#include "jounce/outputs.h"
#include "jounce/sim.h"
#include "testutil.h"

#define MAXEV 256
typedef struct {
  int n;
  double t[MAXEV];
  int from[MAXEV], to[MAXEV];
  double y[MAXEV][4];
} events;

static int record(const jn_event *ev, void *ud) {
  events *E = ud;
  if (E->n < MAXEV) {
    E->t[E->n] = ev->t;
    E->from[E->n] = ev->from;
    E->to[E->n] = ev->to;
    memcpy(E->y[E->n], ev->y, 2 * sizeof(double));
    E->n++;
  }
  return 0;
}

/* One mass m on an element to the ground with spring k. */
static jn_mech *one_mass(jn_ctx *ctx, double m, double k) {
  jn_mech *mech = NULL;
  assert_int_equal(jn_mech_create(ctx, 1, &mech), JN_OK);
  assert_int_equal(jn_mech_set_coord(mech, 0, "x", m), JN_OK);
  jn_law law = {0};
  law.k[1] = k;
  int c = 0;
  double coef = 1.0;
  assert_int_equal(jn_mech_add_element(mech, "s", 1, &c, &coef, &law), JN_OK);
  return mech;
}

static int run(jn_ctx *ctx, const jn_mech *mech, const double *y0, double t_end, events *E,
               double *y_final, int *branch) {
  jn_system *sys = NULL;
  jn_sim *sim = NULL;
  int status = jn_mech_system(ctx, mech, 0, &sys);
  if (status != JN_OK) return status;
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  o.t_end = t_end;
  o.rtol = 1e-12;
  o.atol = 1e-13;
  o.integrator = JN_INT_DOP853;
  if ((status = jn_sim_create(ctx, sys, &o, &sim)) == JN_OK) {
    jn_sim_set_event_handler(sim, record, E);
    status = jn_sim_run(sim, y0, y_final, branch);
  }
  jn_sim_free(sim);
  jn_system_free(sys);
  return status;
}

/* m x'' = -k x - P off the stop (x >= 0, the stop carrying P at rest): from rest at x0 the
 * first impact comes at cos(w t1) = (P/k) / (x0 + P/k) with speed v0 = (x0 + P/k) w sin(w t1);
 * a flight that leaves at speed v lasts (2/w) atan(v w m / P) and lands at speed v. */
static void test_zeno_drop(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  const double m = 1.0, k = 4 * JN_PI * JN_PI, P = 9.81, e = 0.5, x0 = 0.1;
  const double w = sqrt(k / m), d = P / k;
  jn_mech *mech = one_mass(ctx, m, k);
  jn_stop stop = {0.0, HUGE_VAL, e, P};
  assert_int_equal(jn_mech_set_element_stop(mech, 0, &stop), JN_OK);
  events E = {0};
  double y0[2] = {x0, 0.0}, y[2];
  int branch = -1;
  assert_int_equal(run(ctx, mech, y0, 2.0, &E, y, &branch), JN_OK);
  /* the closed form: the impact times, and the accumulation as the sum of every flight */
  double t1 = acos(d / (x0 + d)) / w, v0 = (x0 + d) * w * sin(w * t1);
  double tc[MAXEV], t = t1, v = v0;
  for (int j = 0; j < MAXEV; j++) {
    tc[j] = t;
    v *= e;
    t += 2.0 / w * atan(v * w * m / P);
  }
  double t_inf = t1, vv = v0;
  for (int j = 0; j < 2000 && vv > 0; j++) {
    vv *= e;
    t_inf += 2.0 / w * atan(vv * w * m / P);
  }
  assert_true(E.n >= 5);
  /* every event but the last is an impact at the closed-form time; the last is the landing
   * of the Zeno tail, at the accumulation time */
  for (int j = 0; j + 1 < E.n; j++) {
    assert_int_not_equal(jn_mech_hybrid_code(mech, E.to[j], 0), JN_STOP_HELD);
    assert_close(E.t[j], tc[j], 1e-9);
  }
  int last = E.n - 1;
  assert_int_equal(jn_mech_hybrid_code(mech, E.from[last], 0), JN_STOP_TAIL);
  assert_int_equal(jn_mech_hybrid_code(mech, E.to[last], 0), JN_STOP_HELD);
  assert_close(E.t[last], t_inf, 1e-9);
  print_message("zeno: %d impacts, accumulation %.12f s (closed form %.12f)\n", last, E.t[last],
                t_inf);
  /* it stays on the stop */
  assert_int_equal(jn_mech_hybrid_code(mech, branch, 0), JN_STOP_HELD);
  assert_close(y[0], 0.0, 1e-14);
  assert_close(y[1], 0.0, 1e-14);
  jn_mech_free(mech);
  jn_ctx_free(ctx);
}

/* Coulomb damping: from rest at A0 the mass slides about -+F/k, so the turning points are
 * x_n = (-1)^n (A0 - 2 n F/k) at t = n pi / w, until the first with k |x_n| <= F_s: there it
 * sticks for good. */
static void test_coulomb_oscillator(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  const double m = 1.0, k = 4 * JN_PI * JN_PI, F = 1.0, Fs = 1.5, A0 = 1.0;
  const double w = sqrt(k / m);
  jn_mech *mech = one_mass(ctx, m, k);
  assert_int_equal(jn_mech_set_element_friction(mech, 0, F, Fs), JN_OK);
  events E = {0};
  double y0[2] = {A0, 0.0}, y[2];
  int branch = -1, N = 0;
  while (k * (A0 - 2.0 * (N + 1) * F / k) > Fs || N == 0)
    N++; /* x_N is the last turning point the motion passes through */
  N++;
  double xN = (N % 2 ? -1 : 1) * (A0 - 2.0 * N * F / k);
  assert_true(k * fabs(xN) <= Fs);
  assert_int_equal(run(ctx, mech, y0, N * JN_PI / w + 3.0, &E, y, &branch), JN_OK);
  /* the start from rest slides (k A0 > F_s) with no event; then one event per turning point */
  assert_int_equal(E.n, N);
  for (int j = 0; j < E.n; j++) {
    int n = j + 1;
    assert_close(E.t[j], n * JN_PI / w, 1e-9);
    assert_close(E.y[j][0], (n % 2 ? -1 : 1) * (A0 - 2.0 * n * F / k), 1e-9);
  }
  assert_int_equal(jn_mech_hybrid_code(mech, E.to[E.n - 1], 0), JN_FRICTION_STUCK);
  assert_int_equal(jn_mech_hybrid_code(mech, branch, 0), JN_FRICTION_STUCK);
  assert_close(y[0], xN, 1e-9);
  assert_true(y[1] == 0.0);
  print_message("coulomb: stuck after %d half-periods at x = %.12f\n", N, y[0]);
  jn_mech_free(mech);
  jn_ctx_free(ctx);
}

/* Held on the stop, then pulled off: mass a (x_a = 0 on its preloaded stop) carries mass b
 * on a spring k; b leaves upward at v_b, so while a is held x_b = (v_b / w) sin(w t),
 * w^2 = k / m_b, and the stop's force P - k x_b reaches zero at sin(w t_r) = P w / (k v_b). */
static void test_pulled_off(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  const double ma = 1.0, mb = 0.5, k = 200.0, P = 5.0, vb = 2.0, w = sqrt(k / mb);
  jn_mech *mech = NULL;
  assert_int_equal(jn_mech_create(ctx, 2, &mech), JN_OK);
  jn_mech_set_coord(mech, 0, "a", ma);
  jn_mech_set_coord(mech, 1, "b", mb);
  jn_law none = {0}, spring = {0};
  spring.k[1] = k;
  int c0 = 0, c[2] = {0, 1};
  double one = 1.0, coef[2] = {1.0, -1.0};
  assert_int_equal(jn_mech_add_element(mech, "floor", 1, &c0, &one, &none), JN_OK);
  assert_int_equal(jn_mech_add_element(mech, "ab", 2, c, coef, &spring), JN_OK);
  jn_stop stop = {0.0, HUGE_VAL, 0.5, P};
  assert_int_equal(jn_mech_set_element_stop(mech, 0, &stop), JN_OK);
  events E = {0};
  double y0[4] = {0.0, 0.0, 0.0, vb}, y[4];
  int branch;
  double tr = asin(P * w / (k * vb)) / w;
  assert_int_equal(run(ctx, mech, y0, 0.9 * tr, &E, y, &branch), JN_OK);
  assert_int_equal(E.n, 0);
  assert_int_equal(jn_mech_hybrid_code(mech, branch, 0), JN_STOP_HELD); /* held from the start */
  assert_true(y[0] == 0.0 && y[2] == 0.0);
  E.n = 0;
  assert_int_equal(run(ctx, mech, y0, 1.1 * tr, &E, y, &branch), JN_OK);
  assert_true(E.n >= 1);
  assert_int_equal(jn_mech_hybrid_code(mech, E.from[0], 0), JN_STOP_HELD);
  assert_int_equal(jn_mech_hybrid_code(mech, E.to[0], 0), JN_STOP_FREE);
  assert_close(E.t[0], tr, 1e-9);
  assert_true(y[0] > 0); /* off the stop */
  jn_mech_free(mech);
  jn_ctx_free(ctx);
}

/* Two free masses joined by a stop element (no spring): the impact conserves momentum and
 * reverses the relative velocity times e; with e = 0 they then move together, held. */
static void test_impact_momentum(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *mech = NULL;
  assert_int_equal(jn_mech_create(ctx, 2, &mech), JN_OK);
  jn_mech_set_coord(mech, 0, "a", 2.0);
  jn_mech_set_coord(mech, 1, "b", 3.0);
  jn_law law = {0};
  int c[2] = {0, 1};
  double coef[2] = {1.0, -1.0};
  assert_int_equal(jn_mech_add_element(mech, "ab", 2, c, coef, &law), JN_OK);
  jn_stop stop = {0.05, HUGE_VAL, 0.6, 0.0};
  assert_int_equal(jn_mech_set_element_stop(mech, 0, &stop), JN_OK);
  events E = {0};
  /* U = a - b from 0.1 closing at 1.5 m/s: contact at U = -0.05 after 0.1 s */
  double y0[4] = {0.1, 0.0, -0.9, 0.6}, y[4];
  int branch;
  assert_int_equal(run(ctx, mech, y0, 0.5, &E, y, &branch), JN_OK);
  assert_int_equal(E.n, 1);
  assert_close(E.t[0], 0.1, 1e-12);
  double p0 = 2.0 * -0.9 + 3.0 * 0.6, p1 = 2.0 * y[2] + 3.0 * y[3];
  assert_close(p1, p0, 1e-12);
  assert_close(y[2] - y[3], 0.6 * 1.5, 1e-12);
  jn_mech_free(mech);
  jn_ctx_free(ctx);
}

/* The Jacobian of a held and of a stuck branch against central differences of the flow. */
static void test_jacobian(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *mech = NULL;
  assert_int_equal(jn_mech_create(ctx, 3, &mech), JN_OK);
  for (int i = 0; i < 3; i++) {
    char name[4] = {'m', (char)('0' + i), 0, 0};
    jn_mech_set_coord(mech, i, name, 1.0 + i);
  }
  jn_law law = {0};
  law.k[1] = 100, law.k[3] = 1e3, law.damper = JN_DAMPER_LINEAR, law.c1[0] = law.c1[1] = 2;
  int c01[2] = {0, 1}, c12[2] = {1, 2}, c2 = 2;
  double d[2] = {1, -1}, one = 1;
  jn_mech_add_element(mech, "e01", 2, c01, d, &law);
  jn_mech_add_element(mech, "e12", 2, c12, d, &law);
  jn_mech_add_element(mech, "e2", 1, &c2, &one, &law);
  jn_stop stop = {0.0, 0.1, 0.5, 3.0};
  assert_int_equal(jn_mech_set_element_stop(mech, 0, &stop), JN_OK);
  assert_int_equal(jn_mech_set_element_friction(mech, 1, 1.0, 2.0), JN_OK);
  jn_system *sys = NULL;
  assert_int_equal(jn_mech_system(ctx, mech, JN_MECH_DISSIPATION, &sys), JN_OK);
  const jn_system_desc *dd = jn_system_get_desc(sys);
  int ng0 = jn_mech_n_guards(mech);
  int branches[3] = {(JN_STOP_HELD << ng0) | (JN_FRICTION_STUCK << (ng0 + 2)),
                     (JN_STOP_FREE << ng0) | (JN_FRICTION_SLIDE_POS << (ng0 + 2)),
                     (JN_STOP_HELD << ng0) | (JN_FRICTION_SLIDE_NEG << (ng0 + 2))};
  double y[7] = {0.01, -0.02, 0.03, 0.2, -0.1, 0.3, 0.0};
  double *J = calloc((size_t)dd->nnz, sizeof *J);
  double f1[7], f2[7];
  for (int b = 0; b < 3; b++) {
    assert_int_equal(dd->jac(0.0, y, J, branches[b], dd->user_data), 0);
    for (int col = 0; col < dd->n; col++) {
      double yp[7], ym[7], h = 1e-6;
      memcpy(yp, y, sizeof y), memcpy(ym, y, sizeof y);
      yp[col] += h, ym[col] -= h;
      dd->flow(0.0, yp, f1, branches[b], dd->user_data);
      dd->flow(0.0, ym, f2, branches[b], dd->user_data);
      double fd[7];
      for (int r = 0; r < dd->n; r++)
        fd[r] = (f1[r] - f2[r]) / (2 * h);
      for (int p = dd->colptr[col]; p < dd->colptr[col + 1]; p++) {
        assert_close(J[p], fd[dd->rowind[p]], 1e-6 * (1 + fabs(fd[dd->rowind[p]])));
        fd[dd->rowind[p]] = 0.0;
      }
      for (int r = 0; r < dd->n; r++)
        assert_close(fd[r], 0.0, 1e-6); /* nothing outside the pattern */
    }
  }
  /* the held and stuck rates stay zero along the flow */
  double f[7];
  dd->flow(0.0, y, f, branches[0], dd->user_data);
  assert_close(f[3] - f[4], 0.0, 1e-12);
  assert_close(f[4] - f[5], 0.0, 1e-12);
  /* the projector: P M^-1 B_S^T = 0 and B_S P = 0 */
  double P[9];
  assert_int_equal(jn_mech_hybrid_projector(mech, branches[0], P), JN_OK);
  for (int j = 0; j < 3; j++) {
    assert_close(P[j * 3 + 0] - P[j * 3 + 1], 0.0, 1e-12);
    assert_close(P[j * 3 + 1] - P[j * 3 + 2], 0.0, 1e-12);
  }
  assert_true(jn_mech_hybrid_constrained(mech, branches[0]));
  assert_false(jn_mech_hybrid_constrained(mech, branches[1]));
  free(J);
  jn_system_free(sys);
  jn_mech_free(mech);
  jn_ctx_free(ctx);
}

/* Held branches beyond 30 bits: a mass p on a piecewise-linear damper (one guard, so that item
 * i's code sits at bits 1 + 2 i and the pair at bits 63-64 straddles two words), then N
 * decoupled copies x_i (m_i = 1 + 0.01 i on k_i = 100 + 3 i, linear damper c_i = 0.2 +
 * 0.003 i) to the ground, each with an item in turn: a stop held (code 3), friction stuck
 * (code 2), a stop free (code 1), friction sliding (code 1). The modes of that branch are the
 * closed forms of p (in its rebound branch, guard bit set: c = 0.9) and of the free copies
 * alone, w = sqrt(k/m), damped lambda = -c/2m +- i sqrt(k/m - (c/2m)^2), each shape the unit
 * vector of its own coordinate (every held one zero); the projector is I - e_c e_c^T over the
 * held copies c. 2N + 1 bits: 33, 65 and 201 for N = 16, 32, 100. */
static void wide_held_copies(jn_ctx *ctx, int N) {
  const double mp = 1.3, kp = 60, cp[2] = {0.4, 0.9};
  const int codes[4] = {JN_STOP_HELD, JN_FRICTION_STUCK, 1, 1};
  int n = N + 1, nbits = 1 + 2 * N, words = (nbits + 63) / 64, nfree = 0;
  jn_mech *mech = NULL;
  assert_int_equal(jn_mech_create(ctx, n, &mech), JN_OK);
  jn_mech_set_coord(mech, 0, "p", mp);
  jn_law l = {0};
  double one = 1.0, *mass = calloc((size_t)n, sizeof *mass), *k = calloc((size_t)n, sizeof *k);
  double *c = calloc((size_t)n, sizeof *c), *P = calloc((size_t)n * n, sizeof *P);
  int *free_c = calloc((size_t)n, sizeof *free_c), *heldc = calloc((size_t)n, sizeof *heldc);
  jn_bits *bits = calloc((size_t)words, sizeof *bits);
  l.damper = JN_DAMPER_PIECEWISE_LINEAR, l.c1[0] = cp[0], l.c1[1] = cp[1], l.k[1] = kp;
  int zero = 0;
  assert_int_equal(jn_mech_add_element(mech, "p", 1, &zero, &one, &l), JN_OK);
  mass[0] = mp, k[0] = kp, c[0] = cp[1], free_c[nfree++] = 0;
  bits[0] = 1; /* p in its rebound branch */
  for (int i = 0; i < N; i++) {
    char name[16];
    int x = i + 1, code = codes[i % 4];
    mass[x] = 1 + 0.01 * i, k[x] = 100 + 3 * i, c[x] = 0.2 + 0.003 * i;
    snprintf(name, sizeof name, "x%d", i);
    jn_mech_set_coord(mech, x, name, mass[x]);
    jn_law li = {0};
    li.damper = JN_DAMPER_LINEAR, li.c1[0] = li.c1[1] = c[x], li.k[1] = k[x];
    snprintf(name, sizeof name, "e%d", i);
    assert_int_equal(jn_mech_add_element(mech, name, 1, &x, &one, &li), JN_OK);
    jn_stop stop = {0.01, HUGE_VAL, 0.5, 0.0};
    if (i % 2 == 0)
      assert_int_equal(jn_mech_set_element_stop(mech, x, &stop), JN_OK);
    else
      assert_int_equal(jn_mech_set_element_friction(mech, x, 1.0, 1.5), JN_OK);
    for (int b = 0; b < 2; b++) /* the code's two bits, written here by hand */
      if (code >> b & 1) bits[(1 + 2 * i + b) / 64] |= (jn_bits)1 << ((1 + 2 * i + b) % 64);
    heldc[x] = i % 4 < 2;
    if (!heldc[x]) free_c[nfree++] = x;
  }
  assert_int_equal(jn_mech_hybrid_n_bits(mech), nbits);
  assert_int_equal(jn_mech_hybrid_code_bits(mech, bits, N - 1), codes[(N - 1) % 4]);
  assert_true(jn_mech_hybrid_constrained_bits(mech, bits));
  assert_int_equal(jn_mech_hybrid_projector_bits(mech, bits, P), JN_OK);
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++)
      assert_close(P[(size_t)j * n + i], i == j && !heldc[i], 1e-12);
  /* the free copies' closed forms, ascending in w (k/m grows with i; p's 46 is the lowest) */
  for (int damped = 0; damped < 2; damped++) {
    jn_modes *md = NULL;
    assert_int_equal(jn_modes_held_bits(ctx, mech, bits, damped, &md), JN_OK);
    assert_int_equal(jn_modes_count(md), nfree);
    assert_int_equal(jn_modes_branch(md), -1); /* beyond an int */
    for (int j = 0; j < nfree; j++) {
      int x = free_c[j];
      double w = sqrt(k[x] / mass[x]), re, im, z = c[x] / (2 * mass[x]);
      jn_modes_eigenvalue(md, j, &re, &im);
      assert_close(jn_modes_omega(md, j), w, 1e-10 * w);
      if (damped) {
        assert_close(re, -z, 1e-10 * w);
        assert_close(im, sqrt(w * w - z * z), 1e-10 * w);
      }
      for (int i = 0; i < n; i++)
        assert_close(hypot(jn_modes_shape_re(md, j)[i], jn_modes_shape_im(md, j)[i]), i == x, 1e-9);
    }
    jn_modes_free(md);
  }
  /* a bit beyond the branch bits is no branch of the model */
  bits[nbits / 64] |= (jn_bits)1 << (nbits % 64);
  jn_modes *md = NULL;
  assert_int_equal(jn_modes_held_bits(ctx, mech, bits, 0, &md), JN_ERR_INPUT);
  assert_null(md);
  char want[64];
  snprintf(want, sizeof want, "bit %d is set, the model has %d branch bits", nbits, nbits);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), want));
  free(mass), free(k), free(c), free(P), free(free_c), free(heldc), free(bits);
  jn_mech_free(mech);
}

/* Modes of held branches against closed forms: ga holding a (b alone on k_ab + k_gb), ab
 * holding a and b together (one body of m_a + m_b on k_ga + k_gb); damped, the chain's linear
 * dampers c_ga + c_gb on the one body: lambda = -c / 2m +- i sqrt(k/m - (c/2m)^2). */
static void test_held_modes(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  const double ma = 1.0, mb = 2.0, kga = 100, kab = 50, kgb = 30, c = 3.0;
  jn_mech *mech = NULL;
  assert_int_equal(jn_mech_create(ctx, 2, &mech), JN_OK);
  jn_mech_set_coord(mech, 0, "a", ma);
  jn_mech_set_coord(mech, 1, "b", mb);
  jn_law l = {0};
  int c0 = 0, c1 = 1, cab[2] = {0, 1};
  double one = 1.0, d[2] = {1.0, -1.0};
  l.damper = JN_DAMPER_LINEAR, l.c1[0] = l.c1[1] = c;
  l.k[1] = kga;
  jn_mech_add_element(mech, "ga", 1, &c0, &one, &l);
  l.k[1] = kgb;
  jn_mech_add_element(mech, "gb", 1, &c1, &one, &l);
  jn_law s = {0};
  s.k[1] = kab;
  jn_mech_add_element(mech, "ab", 2, cab, d, &s);
  assert_int_equal(jn_mech_set_element_friction(mech, 0, 1.0, 1.0), JN_OK);
  assert_int_equal(jn_mech_set_element_friction(mech, 2, 1.0, 1.0), JN_OK);
  jn_modes *md = NULL;
  int ga_stuck = JN_FRICTION_STUCK, ab_stuck = JN_FRICTION_STUCK << 2;
  assert_int_equal(jn_modes_held(ctx, mech, ga_stuck, 0, &md), JN_OK);
  assert_int_equal(jn_modes_count(md), 1);
  assert_close(jn_modes_omega(md, 0), sqrt((kab + kgb) / mb), 1e-12);
  assert_close(jn_modes_shape_re(md, 0)[0], 0.0, 1e-14); /* a does not move */
  jn_modes_free(md);
  assert_int_equal(jn_modes_held(ctx, mech, ab_stuck, 0, &md), JN_OK);
  assert_int_equal(jn_modes_count(md), 1);
  assert_close(jn_modes_omega(md, 0), sqrt((kga + kgb) / (ma + mb)), 1e-12);
  assert_close(jn_modes_shape_re(md, 0)[0], jn_modes_shape_re(md, 0)[1], 1e-14);
  jn_modes_free(md);
  assert_int_equal(jn_modes_held(ctx, mech, ab_stuck, 1, &md), JN_OK);
  double re, im, M = ma + mb, C = 2 * c, K = kga + kgb;
  jn_modes_eigenvalue(md, 0, &re, &im);
  assert_close(re, -C / (2 * M), 1e-12);
  assert_close(im, sqrt(K / M - C * C / (4 * M * M)), 1e-12);
  jn_modes_free(md);
  assert_int_equal(jn_modes_held(ctx, mech, ga_stuck | ab_stuck, 0, &md), JN_ERR_INPUT);
  jn_mech_free(mech);
  for (int N = 16; N <= 100; N = N < 32 ? 32 : N + 68) /* 33, 65 and 201 branch bits */
    wide_held_copies(ctx, N);
  jn_ctx_free(ctx);
}

static void test_bad_parameters(void **state) {
  (void)state;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *mech = one_mass(ctx, 1.0, 1.0);
  jn_stop bad[] = {{HUGE_VAL, HUGE_VAL, 0.5, 0},
                   {-1, HUGE_VAL, 0.5, 0},
                   {0.1, HUGE_VAL, 1.0, 0},
                   {0.1, HUGE_VAL, 0.5, 1.0},
                   {0, 0, 0.5, 0}};
  for (size_t i = 0; i < sizeof bad / sizeof *bad; i++)
    assert_int_equal(jn_mech_set_element_stop(mech, 0, &bad[i]), JN_ERR_INPUT);
  assert_int_equal(jn_mech_set_element_friction(mech, 0, 0.0, 1.0), JN_ERR_INPUT);
  assert_int_equal(jn_mech_set_element_friction(mech, 0, 2.0, 1.0), JN_ERR_INPUT);
  assert_int_equal(jn_mech_set_element_friction(mech, 0, 1.0, 1.0), JN_OK);
  assert_int_equal(jn_mech_set_element_friction(mech, 0, 1.0, 1.0), JN_ERR_INPUT); /* twice */
  /* a start beyond the stop has no motion */
  jn_mech *m2 = one_mass(ctx, 1.0, 1.0);
  jn_stop stop = {0.01, HUGE_VAL, 0.5, 0.0};
  assert_int_equal(jn_mech_set_element_stop(m2, 0, &stop), JN_OK);
  events E = {0};
  double y0[2] = {-0.02, 0.0};
  assert_int_not_equal(run(ctx, m2, y0, 1.0, &E, NULL, NULL), JN_OK);
  jn_mech_free(m2);
  jn_mech_free(mech);
  jn_ctx_free(ctx);
}

/* F_s and x_ddot of `mech` at (x, v) in `branch`. */
static void outputs_at(jn_ctx *ctx, const jn_mech *mech, double x, double v, int branch, double *F,
                       double *a) {
  jn_outputs *o = NULL;
  assert_int_equal(jn_outputs_create(ctx, mech, "F_s,x_ddot", NULL, &o), JN_OK);
  double y[2] = {x, v}, vals[2];
  jn_bits bits = (jn_bits)branch;
  jn_outputs_eval(o, 0.0, y, &bits, JN_OUT_GRID, vals);
  *F = vals[0];
  *a = vals[1];
  jn_outputs_free(o);
}

static void test_friction_outputs(void **st) {
  (void)st;
  jn_ctx *ctx = jn_ctx_create(NULL);
  const double m = 2.0, k = 4.0, Fc = 1.0, x = 0.3;
  jn_mech *mech = one_mass(ctx, m, k);
  assert_int_equal(jn_mech_set_element_friction(mech, 0, Fc, 1.5), JN_OK);
  double F, a;
  outputs_at(ctx, mech, x, 0.2, JN_FRICTION_SLIDE_POS, &F,
             &a); /* no guards: the code is bits 0-1 */
  assert_close(F, k * x + Fc, 1e-15);
  assert_close(a, -(k * x + Fc) / m, 1e-15);
  outputs_at(ctx, mech, x, -0.2, JN_FRICTION_SLIDE_NEG, &F, &a);
  assert_close(F, k * x - Fc, 1e-15);
  assert_close(a, -(k * x - Fc) / m, 1e-15);
  outputs_at(ctx, mech, x, 0.0, JN_FRICTION_STUCK, &F, &a); /* the friction holds the spring */
  assert_close(F, 0.0, 1e-15);
  assert_close(a, 0.0, 1e-15);
  jn_mech_free(mech);
  jn_ctx_free(ctx);
}

static void test_stop_outputs(void **st) {
  (void)st;
  jn_ctx *ctx = jn_ctx_create(NULL);
  const double m = 2.0, k = 10.0, gap = 0.05;
  jn_mech *mech = one_mass(ctx, m, k);
  jn_stop stop = {gap, HUGE_VAL, 0.5, 0.0};
  assert_int_equal(jn_mech_set_element_stop(mech, 0, &stop), JN_OK);
  double F, a;
  outputs_at(ctx, mech, -0.02, -0.1, JN_STOP_FREE, &F, &a);
  assert_close(F, -0.02 * k, 1e-15);
  assert_close(a, 0.02 * k / m, 1e-15);
  outputs_at(ctx, mech, -gap, 0.0, JN_STOP_HELD, &F, &a); /* the stop carries the spring */
  assert_close(F, 0.0, 1e-15);
  assert_close(a, 0.0, 1e-15);
  jn_mech_free(mech);
  jn_ctx_free(ctx);
}

/* A stop or dry friction on a unilateral contact stays refused, with its reason. */
static void test_contact_refused(void **st) {
  (void)st;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_mech *mech = NULL;
  assert_int_equal(jn_mech_create(ctx, 1, &mech), JN_OK);
  assert_int_equal(jn_mech_set_coord(mech, 0, "w", 50.0), JN_OK);
  jn_law law = {0};
  law.k[1] = 2.5e5;
  law.contact = 1;
  law.preload = 500.0;
  int c = 0;
  double coef = 1.0;
  assert_int_equal(jn_mech_add_element(mech, "tyre", 1, &c, &coef, &law), JN_OK);
  assert_int_equal(jn_mech_set_element_friction(mech, 0, 10.0, 10.0), JN_ERR_INPUT);
  assert_non_null(strstr(jn_ctx_errmsg(ctx), "element tyre: a stop or dry friction on a "
                                             "unilateral contact is not there yet (a contact "
                                             "that lifts off is a constraint of its own)"));
  jn_stop stop = {0.01, HUGE_VAL, 0.0, 0.0};
  assert_int_equal(jn_mech_set_element_stop(mech, 0, &stop), JN_ERR_INPUT);
  assert_int_equal(jn_mech_n_hybrid(mech), 0);
  jn_mech_free(mech);
  jn_ctx_free(ctx);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_zeno_drop),      cmocka_unit_test(test_coulomb_oscillator),
      cmocka_unit_test(test_pulled_off),     cmocka_unit_test(test_impact_momentum),
      cmocka_unit_test(test_jacobian),       cmocka_unit_test(test_held_modes),
      cmocka_unit_test(test_bad_parameters), cmocka_unit_test(test_friction_outputs),
      cmocka_unit_test(test_stop_outputs),   cmocka_unit_test(test_contact_refused),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
