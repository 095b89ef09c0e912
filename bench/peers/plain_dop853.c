/* The hand-written explicit peer: the full car with piecewise-linear dampers (fullcar.h)
 * integrated by a plain DOP853 loop written for it, no jounce code (only the table of Hairer's
 * coefficients, core/dop853_tab.h, is shared: it is data). Fixed-size arrays, the car's
 * right-hand side called directly; the guards V_i after every accepted step; on a step where a
 * V_i changes sign in the direction that leaves its branch, the three extra stages of the
 * order-7 dense output, the crossing by Illinois on the interpolated V_i, the state at the
 * crossing from the interpolant, dampers whose crossings lie within 1e3 eps (|t| + |h|) of the
 * first switched together, and the integration goes on from there with the step kept. The
 * 1000-interval grid comes from the same interpolant. It is the limit the issue names: what
 * an explicit loop costs with nothing around it.
 *
 *   plain_dop853 [--rtol a,b,..] [--repeats R] [--min-time S] [--start heave|roll] --out DIR */
#include <float.h>

#include "../../core/dop853_tab.h"
#include "fullcar.h"

enum { NK = DOP_STAGES_EXT };

typedef struct {
  double rtol, atol;
  int branch;
  double t, h, y[NS], f[NS], y_old[NS], f_old[NS], t_old, h_old;
  double k[NK][NS], F[DOP_DENSE_POWER][NS];
  int dense;
  record *rec;
} loop;

/* not inlined, so that the profile tells the right-hand side from the loop */
__attribute__((noinline)) static void f_car(loop *L, const double *y, double *f) {
  memcpy(f, y + NQ, NQ * sizeof *f);
  accelerations(y, L->branch, f + NQ);
  L->rec->rhs++;
}

static void velocities(const double *y, double *v) {
  for (int i = 0; i < 4; i++) {
    double U;
    deflections(y, i, &U, &v[i]);
  }
}

/* stage s's argument from y0 and the stages before it, scaled by h */
static void stage_arg(const loop *L, const double *y0, int s, double h, double *out) {
  for (int i = 0; i < NS; i++) {
    double acc = 0;
    for (int j = 0; j < s; j++)
      acc += dop_a[s][j] * L->k[j][i];
    out[i] = y0[i] + h * acc;
  }
}

static void interp(const loop *L, double t, double *out) {
  double x = (t - L->t_old) / L->h_old;
  for (int i = 0; i < NS; i++) {
    double v = L->F[6][i] * x;
    v = (v + L->F[5][i]) * (1 - x);
    v = (v + L->F[4][i]) * x;
    v = (v + L->F[3][i]) * (1 - x);
    v = (v + L->F[2][i]) * x;
    v = (v + L->F[1][i]) * (1 - x);
    out[i] = (v + L->F[0][i]) * x + L->y_old[i];
  }
}

static void dense(loop *L) {
  if (L->dense) return;
  double arg[NS], h = L->h_old;
  for (int s = DOP_STAGES + 1; s < NK; s++) {
    stage_arg(L, L->y_old, s, h, arg);
    f_car(L, arg, L->k[s]);
  }
  for (int i = 0; i < NS; i++) {
    double dy = L->y[i] - L->y_old[i];
    L->F[0][i] = dy;
    L->F[1][i] = h * L->f_old[i] - dy;
    L->F[2][i] = 2 * dy - h * (L->k[DOP_STAGES][i] + L->f_old[i]);
    for (int r = 0; r < 4; r++) {
      double acc = 0;
      for (int s = 0; s < NK; s++)
        acc += dop_d[r][s] * L->k[s][i];
      L->F[3 + r][i] = h * acc;
    }
  }
  L->dense = 1;
}

/* One accepted step from (t, y); returns its error-controlled length. */
static void step(loop *L, double t_end) {
  double arg[NS], ynew[NS], h = fmin(L->h, t_end - L->t);
  for (;;) {
    memcpy(L->k[0], L->f, sizeof L->f);
    for (int s = 1; s < DOP_STAGES; s++) {
      stage_arg(L, L->y, s, h, arg);
      f_car(L, arg, L->k[s]);
    }
    stage_arg(L, L->y, DOP_STAGES, h, ynew); /* row 12 of the table is b */
    f_car(L, ynew, L->k[DOP_STAGES]);
    double e5 = 0, e3 = 0;
    for (int i = 0; i < NS; i++) {
      double a5 = 0, a3 = 0, sc = L->atol + L->rtol * fmax(fabs(L->y[i]), fabs(ynew[i]));
      for (int s = 0; s <= DOP_STAGES; s++)
        a5 += dop_e5[s] * L->k[s][i], a3 += dop_e3[s] * L->k[s][i];
      e5 += (a5 / sc) * (a5 / sc), e3 += (a3 / sc) * (a3 / sc);
    }
    double err = (e5 + e3 == 0) ? 0 : h * e5 / sqrt((e5 + 0.01 * e3) * NS);
    double fac = err == 0 ? 10 : fmin(10, 0.9 * pow(err, -0.125));
    if (err < 1) {
      L->t_old = L->t, L->h_old = h;
      memcpy(L->y_old, L->y, sizeof L->y);
      memcpy(L->f_old, L->f, sizeof L->f);
      memcpy(L->y, ynew, sizeof ynew);
      memcpy(L->f, L->k[DOP_STAGES], sizeof L->f);
      L->t = h >= t_end - L->t_old ? t_end : L->t_old + h;
      L->h = h * fac;
      L->dense = 0;
      L->rec->steps++;
      return;
    }
    h *= fmax(0.2, fac);
  }
}

/* the crossing of V_i inside the last step, by Illinois on the interpolant: [lo, hi] */
static void locate(loop *L, int i, double va, double vb, double *lo_out, double *hi_out) {
  double lo = L->t_old, hi = L->t, glo = va, ghi = vb, y[NS], v[4];
  double tol = 100 * DBL_EPSILON * (fabs(hi) + L->h_old);
  int side = 0;
  while (hi - lo > tol) {
    double tm = hi - ghi * (hi - lo) / (ghi - glo);
    tm = fmin(fmax(tm, lo + 0.25 * tol), hi - 0.25 * tol);
    interp(L, tm, y);
    velocities(y, v);
    L->rec->roots++;
    if ((v[i] >= 0) == (vb >= 0)) {
      hi = tm, ghi = v[i];
      if (side == 1) glo *= 0.5;
      side = 1;
    } else {
      lo = tm, glo = v[i];
      if (side == -1) ghi *= 0.5;
      side = -1;
    }
  }
  *lo_out = lo, *hi_out = hi;
}

static void initial_step(loop *L) {
  double d0 = 0, d1 = 0, d2 = 0, y1[NS], f1[NS];
  for (int i = 0; i < NS; i++) {
    double sc = L->atol + L->rtol * fabs(L->y[i]);
    d0 += (L->y[i] / sc) * (L->y[i] / sc), d1 += (L->f[i] / sc) * (L->f[i] / sc);
  }
  d0 = sqrt(d0 / NS), d1 = sqrt(d1 / NS);
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  for (int i = 0; i < NS; i++)
    y1[i] = L->y[i] + h0 * L->f[i];
  f_car(L, y1, f1);
  for (int i = 0; i < NS; i++) {
    double sc = L->atol + L->rtol * fabs(L->y[i]), w = (f1[i] - L->f[i]) / sc;
    d2 += w * w;
  }
  d2 = sqrt(d2 / NS) / h0;
  double h1 = fmax(d1, d2) <= 1e-15 ? fmax(1e-6, h0 * 1e-3) : pow(0.01 / fmax(d1, d2), 0.125);
  L->h = fmin(100 * h0, h1);
}

static double grid_t(int k) { return k == GRID ? T_END : (double)k * (T_END / GRID); }

/* the grid points up to `upto` from the last step's interpolant */
static void fill_grid(loop *L, int *k, double upto) {
  for (; *k <= GRID && grid_t(*k) <= upto; (*k)++) {
    dense(L);
    interp(L, grid_t(*k), L->rec->grid[*k]);
  }
}

/* not inlined: the profile (bench/tools/profile.py) toggles its collection on it */
__attribute__((noinline)) static int run(loop *L, const double *y0) {
  record *r = L->rec;
  double v_old[4], v[4], yk[NS];
  int k = 1;
  memset(r, 0, sizeof *r);
  memcpy(r->grid[0], y0, sizeof r->grid[0]);
  memcpy(L->y, y0, sizeof L->y);
  L->t = 0, L->branch = start_branch(y0);
  f_car(L, L->y, L->f);
  initial_step(L);
  velocities(L->y, v_old);
  while (L->t < T_END) {
    step(L, T_END);
    velocities(L->y, v);
    /* a damper in rebound (bit set) leaves it when V falls below 0, in compression when it
     * rises to 0 or above */
    int crossing[4] = {0}, any = 0;
    for (int i = 0; i < 4; i++) {
      int reb = (L->branch >> i) & 1;
      if ((reb && v_old[i] >= 0 && v[i] < 0) || (!reb && v_old[i] < 0 && v[i] >= 0))
        crossing[i] = 1, any = 1;
    }
    if (any) {
      dense(L);
      double lo[4], hi[4], first = L->t;
      for (int i = 0; i < 4; i++)
        if (crossing[i]) {
          locate(L, i, v_old[i], v[i], &lo[i], &hi[i]);
          first = fmin(first, hi[i]);
        }
      double t_ev = first, window = first + 1e3 * DBL_EPSILON * (fabs(first) + L->h_old);
      for (int i = 0; i < 4; i++)
        if (crossing[i] && lo[i] <= window) t_ev = fmax(t_ev, hi[i]);
      fill_grid(L, &k, t_ev);
      interp(L, t_ev, yk);
      for (int i = 0; i < 4; i++) {
        if (!crossing[i] || lo[i] > window) continue;
        L->branch ^= 1 << i;
        if (r->n_ev < 4096) {
          r->ev_t[r->n_ev] = t_ev, r->ev_g[r->n_ev] = i;
          r->ev_d[r->n_ev++] = ((L->branch >> i) & 1) ? 1 : -1;
        }
      }
      r->restarts++;
      memcpy(L->y, yk, sizeof yk);
      L->t = t_ev;
      f_car(L, L->y, L->f); /* the new branch's f at the switch; the step is kept */
      velocities(L->y, v);
      L->dense = 0;
    } else {
      fill_grid(L, &k, L->t);
    }
    memcpy(v_old, v, sizeof v);
  }
  return 0;
}

struct dop_run {
  loop *L;
  const double *y0;
};

static int run_once(void *p) {
  struct dop_run *a = p;
  return run(a->L, a->y0);
}

int main(int argc, char **argv) {
  double rtols[16];
  int n_rtols = 0, repeats = 5, roll = 0;
  double min_time = 0.2;
  const char *out_dir = ".";
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : "";
    if (!strcmp(a, "--rtol")) {
      n_rtols = parse_rtols(argv[++i], rtols, 16);
    } else if (!strcmp(a, "--repeats")) {
      repeats = atoi(v) > 0 ? atoi(v) : 5;
      i++;
    } else if (!strcmp(a, "--min-time")) {
      min_time = atof(v);
      i++;
    } else if (!strcmp(a, "--start")) {
      roll = !strcmp(v, "roll");
      i++;
    } else if (!strcmp(a, "--out")) {
      out_dir = v;
      i++;
    } else {
      fprintf(stderr, "usage: plain_dop853 [--rtol a,b,..] [--repeats R] [--min-time S] "
                      "[--start heave|roll] --out DIR\n");
      return 2;
    }
  }
  if (n_rtols == 0) rtols[n_rtols++] = 1e-8;
  double y0[NS] = {0};
  if (roll)
    y0[2] = 6.0 * 3.14159265358979323846 / 180.0;
  else
    y0[0] = 0.1;
  loop *L = calloc(1, sizeof *L);
  record *rec = calloc(1, sizeof *rec);
  if (!L || !rec) return 1;
  for (int ti = 0; ti < n_rtols; ti++) {
    L->rtol = rtols[ti], L->atol = 1e-3 * rtols[ti], L->rec = rec;
    struct dop_run arg = {L, y0};
    double walls[64], cpus[64];
    int nrep = 0, status = time_runs(run_once, &arg, repeats, min_time, walls, cpus, &nrep);
    peer_row(roll ? "fc-pwl-roll" : "fc-pwl-heave", "plain-dop853", rtols[ti], status, walls, cpus,
             nrep, rec, out_dir);
  }
  free(L);
  free(rec);
  return 0;
}
