/* jn_bench: the benchmark driver. It owns the measurement: the reference of a case (rtol
 * 1e-13, every switch located, cross-checked by a second method), the timed runs of one case
 * x integrator x restart policy over a ladder of tolerances (a warm-up, then the median of at
 * least five repeats), the error against the reference (max-norm relative state error on a
 * fixed grid, event times matched one to one with missed and spurious counts), the solver's
 * counters and the peak resident memory of the process, printed as CSV rows. bench/run drives
 * it, one process per case and integrator, so that the memory column belongs to that case.
 *
 *   jn_bench list [--quick]
 *   jn_bench ref --case C --dir D [--ref-rtol R] [--budget S]
 *   jn_bench run --case C --integrator I [--restart P] [--rtol a,b,..] [--repeats R] --dir D
 *                [--min-time S] [--budget S] [--stock] [--no-warnings] [--header]
 *   jn_bench score --dir D [--runs DIR] < peer-rows.csv
 *   jn_bench header
 *   jn_bench smoke */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "bench/bench.h"

#define MAX_TOLS 16

typedef struct {
  double t;
  int guard, dir;
} bench_event;

typedef struct {
  bench_event *e;
  long n, cap;
} event_list;

/* What a run leaves behind: the observed components on the grid and the event log. */
typedef struct {
  const bench_case *c;
  int width;   /* 2 n_obs: positions, then velocities */
  long rows;   /* grid rows recorded */
  double *val; /* (BENCH_GRID + 1) x width */
  event_list ev;
  double deadline; /* CLOCK_MONOTONIC seconds; a run past it is stopped */
  int over;
  long calls; /* outputs seen: the clock is read at every 64th (it costs what a grid row does) */
} recorder;

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double cpu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static long peak_rss_kb(void) {
  struct rusage ru;
  return getrusage(RUSAGE_SELF, &ru) == 0 ? ru.ru_maxrss : -1;
}

static int push_event(event_list *l, double t, int guard, int dir) {
  if (l->n == l->cap) {
    long cap = l->cap ? 2 * l->cap : 256;
    bench_event *e = realloc(l->e, (size_t)cap * sizeof *e);
    if (!e) return -1;
    l->e = e;
    l->cap = cap;
  }
  l->e[l->n++] = (bench_event){t, guard, dir};
  return 0;
}

static int on_output(double t, const double *y, int branch, int kind, void *ud) {
  (void)t, (void)branch;
  recorder *r = ud;
  if (kind == JN_OUT_GRID && r->rows <= BENCH_GRID) {
    double *row = r->val + r->rows * r->width;
    for (int k = 0; k < r->c->n_obs; k++) {
      row[k] = y[r->c->obs[k]];
      row[r->c->n_obs + k] = y[r->c->ndof + r->c->obs[k]];
    }
    r->rows++;
  }
  if ((++r->calls & 63) == 0 && now() > r->deadline) {
    r->over = 1;
    return 1;
  }
  return 0;
}

static int on_event(const jn_event *ev, void *ud) {
  recorder *r = ud;
  for (int i = 0; i < ev->n_fired; i++)
    if (push_event(&r->ev, ev->t, ev->guard[i], ev->dir[i])) return 1;
  return 0;
}

static int recorder_init(recorder *r, const bench_case *c, long ev_cap) {
  memset(r, 0, sizeof *r);
  r->c = c;
  r->width = 2 * c->n_obs;
  r->val = calloc((size_t)(BENCH_GRID + 1) * (size_t)r->width, sizeof *r->val);
  if (ev_cap > 0) {
    r->ev.e = malloc((size_t)ev_cap * sizeof *r->ev.e);
    r->ev.cap = r->ev.e ? ev_cap : 0;
  }
  return r->val ? 0 : -1;
}

static void recorder_free(recorder *r) {
  free(r->val);
  free(r->ev.e);
}

/* ---- error against the reference ------------------------------------------------------ */

/* Max-norm relative state error: positions and velocities each relative to the largest
 * value of their group in the reference over the grid (the groups differ in unit). */
static double state_error(const recorder *ref, const recorder *run) {
  if (run->rows != BENCH_GRID + 1 || ref->rows != BENCH_GRID + 1) return NAN;
  int no = ref->c->n_obs;
  double scale[2] = {0, 0}, err[2] = {0, 0};
  for (long i = 0; i < ref->rows; i++)
    for (int k = 0; k < ref->width; k++)
      scale[k >= no] = fmax(scale[k >= no], fabs(ref->val[i * ref->width + k]));
  for (long i = 0; i < ref->rows; i++)
    for (int k = 0; k < ref->width; k++) {
      double d = fabs(run->val[i * run->width + k] - ref->val[i * ref->width + k]);
      err[k >= no] = fmax(err[k >= no], d);
    }
  double e = 0;
  for (int g = 0; g < 2; g++)
    if (scale[g] > 0) e = fmax(e, err[g] / scale[g]);
  return e;
}

typedef struct {
  long matched, missed, spurious;
  double max_dt;
} match_result;

/* One-to-one matching per guard and direction: a run event matches the nearest unmatched
 * reference event of the same guard and direction that lies within half the distance from
 * that reference event to its neighbours on the same guard (either direction). */
static match_result match_events(const event_list *ref, const event_list *run, int n_guards) {
  match_result m = {0, 0, 0, 0.0};
  long *nxt = malloc((size_t)(ref->n + 1) * sizeof *nxt);
  long *prv = malloc((size_t)(ref->n + 1) * sizeof *prv);
  long *last = malloc((size_t)(n_guards + 1) * sizeof *last);
  char *used = calloc((size_t)ref->n + 1, 1);
  if (!nxt || !prv || !last || !used) {
    m.missed = m.spurious = -1;
    goto done;
  }
  for (int g = 0; g < n_guards; g++)
    last[g] = -1;
  for (long i = 0; i < ref->n; i++) {
    int g = ref->e[i].guard;
    prv[i] = last[g];
    nxt[i] = -1;
    if (last[g] >= 0) nxt[last[g]] = i;
    last[g] = i;
  }
  for (long q = 0; q < run->n; q++) {
    const bench_event *e = &run->e[q];
    long best = -1;
    double best_dt = HUGE_VAL;
    for (long i = 0; i < ref->n; i++) {
      const bench_event *r = &ref->e[i];
      if (used[i] || r->guard != e->guard || r->dir != e->dir) continue;
      double gap = HUGE_VAL;
      if (prv[i] >= 0) gap = fmin(gap, r->t - ref->e[prv[i]].t);
      if (nxt[i] >= 0) gap = fmin(gap, ref->e[nxt[i]].t - r->t);
      double dt = fabs(e->t - r->t);
      if (dt < 0.5 * gap && dt < best_dt) {
        best = i;
        best_dt = dt;
      }
    }
    if (best >= 0) {
      used[best] = 1;
      m.matched++;
      m.max_dt = fmax(m.max_dt, best_dt);
    }
  }
  m.missed = ref->n - m.matched;
  m.spurious = run->n - m.matched;
done:
  free(nxt);
  free(prv);
  free(last);
  free(used);
  return m;
}

/* ---- reference files ------------------------------------------------------------------- */

static void ref_paths(const char *dir, const char *cname, char *grid, char *events, size_t len) {
  snprintf(grid, len, "%s/%s.ref-grid.csv", dir, cname);
  snprintf(events, len, "%s/%s.ref-events.csv", dir, cname);
}

static int write_ref(const char *dir, const bench_case *c, const recorder *r) {
  char gp[512], ep[512];
  ref_paths(dir, c->name, gp, ep, sizeof gp);
  const jn_system_desc *d = jn_system_get_desc(c->sys);
  FILE *f = fopen(gp, "w");
  if (!f) return -1;
  fprintf(f, "t");
  for (int k = 0; k < c->n_obs; k++)
    fprintf(f, ",%s", d->names[c->obs[k]]);
  for (int k = 0; k < c->n_obs; k++)
    fprintf(f, ",%s", d->names[c->ndof + c->obs[k]]);
  fprintf(f, "\n");
  for (long i = 0; i < r->rows; i++) {
    double t = i == BENCH_GRID ? c->t_end : (double)i * c->t_end / BENCH_GRID;
    fprintf(f, "%.17g", t);
    for (int k = 0; k < r->width; k++)
      fprintf(f, ",%.17g", r->val[i * r->width + k]);
    fprintf(f, "\n");
  }
  int bad = ferror(f);
  bad |= fclose(f);
  if (!(f = fopen(ep, "w"))) return -1;
  fprintf(f, "t,guard,dir,name\n");
  for (long i = 0; i < r->ev.n; i++)
    fprintf(f, "%.17g,%d,%d,%s\n", r->ev.e[i].t, r->ev.e[i].guard, r->ev.e[i].dir,
            d->guard_names[r->ev.e[i].guard]);
  bad |= ferror(f);
  bad |= fclose(f);
  return bad ? -1 : 0;
}

/* A grid file (a header of state names, then BENCH_GRID + 1 rows) into r, its columns found
 * by name, so that peers may write their states in any order. */
static int read_grid(const char *path, const bench_case *c, recorder *r) {
  FILE *f = fopen(path, "r");
  if (!f) return -1;
  static char line[1 << 20];
  int *col = malloc((size_t)r->width * sizeof *col), ncol = 0, status = -1;
  double *vals = NULL;
  if (!col || !fgets(line, sizeof line, f)) goto done;
  for (int k = 0; k < r->width; k++)
    col[k] = -1;
  line[strcspn(line, "\r\n")] = 0;
  for (char *tok = strtok(line, ","); tok; tok = strtok(NULL, ","), ncol++) {
    int idx = jn_system_state_index(c->sys, tok);
    for (int k = 0; idx >= 0 && k < c->n_obs; k++) {
      if (idx == c->obs[k]) col[k] = ncol;
      if (idx == c->ndof + c->obs[k]) col[c->n_obs + k] = ncol;
    }
  }
  for (int k = 0; k < r->width; k++)
    if (col[k] < 0) goto done;
  if (!(vals = malloc((size_t)ncol * sizeof *vals))) goto done;
  r->rows = 0;
  while (r->rows <= BENCH_GRID && fgets(line, sizeof line, f)) {
    char *p = line, *end;
    int got = 0;
    for (; got < ncol; got++) {
      vals[got] = strtod(p, &end);
      if (end == p) break;
      p = *end == ',' ? end + 1 : end;
    }
    if (got != ncol) break;
    for (int k = 0; k < r->width; k++)
      r->val[r->rows * r->width + k] = vals[col[k]];
    r->rows++;
  }
  status = r->rows == BENCH_GRID + 1 ? 0 : -1;
done:
  free(col);
  free(vals);
  fclose(f);
  return status;
}

static int read_events(const char *path, recorder *r) {
  FILE *f = fopen(path, "r");
  if (!f) return -1;
  int ch;
  while ((ch = fgetc(f)) != EOF && ch != '\n') {
  }
  double t;
  int g, gdir;
  r->ev.n = 0;
  while (fscanf(f, "%lf,%d,%d%*[^\n]\n", &t, &g, &gdir) == 3)
    if (push_event(&r->ev, t, g, gdir)) break;
  fclose(f);
  return 0;
}

static int read_ref(const char *dir, const bench_case *c, recorder *r) {
  char gp[512], ep[512];
  ref_paths(dir, c->name, gp, ep, sizeof gp);
  return read_grid(gp, c, r) || read_events(ep, r) ? -1 : 0;
}

/* ---- one run --------------------------------------------------------------------------- */

typedef struct {
  const char *case_name;
  const char *integrator;
  const char *restart;
  double rtols[MAX_TOLS];
  int n_rtols;
  int repeats;
  double budget;
  const char *dir;
  int header;
  int quick;
  double ref_rtol;
  const char *runs;
  int stock;
  int no_warnings;
  double min_time;
} bench_args;

static void set_opts(const bench_case *c, jn_integrator integ, jn_restart restart, double rtol,
                     double h, jn_sim_opts *o) {
  jn_sim_opts_default(o);
  o->t_end = c->t_end;
  o->rtol = rtol;
  o->atol = c->atol_scale * rtol;
  o->dt_out = c->t_end / BENCH_GRID;
  o->integrator = integ;
  o->restart = restart;
  o->max_steps = 100000000L;
  o->h_fixed = h;
  /* The chattering watch counts the switches of all guards together; in the chain with a
   * damper at every mass, neighbouring masses turn round within a fraction of a microsecond
   * of each other, so a window that suits one guard would call that chattering. */
  if (c->n_guards > 25) o->zeno_events = 2 * c->n_guards;
}

/* Runs once; returns the jn status (JN_ERR_CALLBACK with r->over set: the budget ran out),
 * the wall time and the CPU time of this thread (which other processes on the machine do not
 * inflate). */
static int run_once(jn_sim *sim, const bench_case *c, recorder *r, double budget, double *wall,
                    double *cpu) {
  r->rows = 0;
  r->ev.n = 0;
  r->over = 0;
  double t0 = now(), c0 = cpu_now();
  r->deadline = t0 + budget;
  int status = jn_sim_run(sim, c->y0, NULL, NULL);
  *wall = now() - t0;
  if (cpu) *cpu = cpu_now() - c0;
  return status;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static void print_header(void) {
  printf("case,integrator,restart,rtol,atol,h,status,repeats,wall_s,wall_min_s,wall_max_s,steps,"
         "rhs_evals,jac_evals,lin_setups,root_evals,err_test_fails,nonlin_conv_fails,restarts,"
         "events,events_ref,matched,missed,spurious,state_err,event_err,peak_rss_kb,n_states,"
         "n_guards,t_end,cpu_s\n");
}

/* The step ladder of rk4-fixed, matched to the tolerance ladder: h = h0 / {1, 2, 5, 10, 20,
 * 50, 100, 200} for rtol 1e-3 .. 1e-10, h0 a third of the shortest period (stable for RK4). */
static double rk4_step_for(const bench_case *c, double rtol) {
  static const double div[8] = {1, 2, 5, 10, 20, 50, 100, 200};
  double h0 = fmin(1e-2, jn_system_get_desc(c->sys)->min_period / 3.0);
  int k = (int)lround(-log10(rtol)) - 3;
  if (k < 0) k = 0;
  if (k > 7) k = 7;
  return h0 / div[k];
}

static int cmd_run(jn_ctx *ctx, const bench_args *a) {
  bench_case c;
  jn_integrator integ;
  jn_restart restart = JN_RESTART_AUTO;
  int status, rc = 1;
  recorder ref, run;
  memset(&ref, 0, sizeof ref);
  memset(&run, 0, sizeof run);
  if (jn_integrator_from_name(a->integrator, &integ) != JN_OK) {
    fprintf(stderr, "jn_bench: unknown integrator %s\n", a->integrator);
    return 2;
  }
  if (a->restart) jn_restart_from_name(a->restart, &restart); /* checked in main */
  if ((status = bench_case_open(ctx, a->case_name, &c)) != JN_OK) {
    fprintf(stderr, "jn_bench: %s\n", jn_ctx_errmsg(ctx));
    return 2;
  }
  if (recorder_init(&ref, &c, 0) || read_ref(a->dir, &c, &ref)) {
    fprintf(stderr, "jn_bench: no reference for %s in %s (run `jn_bench ref` first)\n", c.name,
            a->dir);
    goto cleanup;
  }
  if (recorder_init(&run, &c, 4 * ref.ev.n + 64)) goto cleanup;
  if (a->header) print_header();
  char label[64];
  snprintf(label, sizeof label, "%s%s", a->integrator, a->stock ? "[stock]" : "");
  for (int ti = 0; ti < a->n_rtols; ti++) {
    double rtol = a->rtols[ti], h = integ == JN_INT_RK4_FIXED ? rk4_step_for(&c, rtol) : 0.0;
    jn_sim_opts o;
    jn_sim *sim = NULL;
    set_opts(&c, integ, restart, rtol, h > 0 ? h : 1e-4, &o);
    o.stock_kernels = a->stock;
    /* jounce as it is shipped: the energy watch (the energy of a passive model at every grid
     * point, for the warnings the CLI and Python print) stays on, though no peer keeps one;
     * --no-warnings leaves it out, to compare the integrators alone */
    o.no_warnings = a->no_warnings;
    const char *state = "ok";
    char fail[64] = "";
    double walls[64], cpus[64], wall = 0;
    int nrep = 0;
    if ((status = jn_sim_create(ctx, c.sys, &o, &sim)) != JN_OK) {
      snprintf(fail, sizeof fail, "fail:create");
      state = fail;
    } else {
      jn_sim_set_output(sim, on_output, &run);
      jn_sim_set_event_handler(sim, on_event, &run);
      /* the warm-up: the first run also sets up the linear solver */
      status = run_once(sim, &c, &run, a->budget, &wall, NULL);
      if (status != JN_OK) {
        if (run.over)
          state = "budget";
        else {
          snprintf(fail, sizeof fail, "fail:%d", status);
          state = fail;
          fprintf(stderr, "jn_bench: %s %s rtol %g: %s\n", c.name, a->integrator, rtol,
                  jn_ctx_errmsg(ctx));
        }
      } else {
        /* at least `repeats`; short runs are repeated until they add up to min_time */
        double total = 0;
        while (nrep < 64 && (nrep < a->repeats || (total < a->min_time && nrep < 25))) {
          if ((status = run_once(sim, &c, &run, a->budget, &walls[nrep], &cpus[nrep])) != JN_OK)
            break;
          total += walls[nrep++];
        }
        if (status != JN_OK) {
          state = run.over ? "budget" : "fail:repeat";
          nrep = 0;
        }
      }
    }
    double med = NAN, lo = NAN, hi = NAN, serr = NAN, cmed = NAN;
    match_result mr = {0, 0, 0, NAN};
    jn_sim_stats st;
    memset(&st, 0, sizeof st);
    if (sim) st = *jn_sim_get_stats(sim);
    if (nrep > 0) {
      qsort(walls, (size_t)nrep, sizeof walls[0], cmp_double);
      qsort(cpus, (size_t)nrep, sizeof cpus[0], cmp_double);
      med = nrep % 2 ? walls[nrep / 2] : 0.5 * (walls[nrep / 2 - 1] + walls[nrep / 2]);
      cmed = nrep % 2 ? cpus[nrep / 2] : 0.5 * (cpus[nrep / 2 - 1] + cpus[nrep / 2]);
      lo = walls[0];
      hi = walls[nrep - 1];
      serr = state_error(&ref, &run);
      mr = match_events(&ref.ev, &run.ev, c.n_guards);
      if (mr.matched == 0) mr.max_dt = NAN;
    } else if (!strcmp(state, "budget")) {
      med = wall; /* a lower bound, for the table */
    }
    printf("%s,%s,%s,%.3g,%.3g,%.6g,%s,%d,%.6g,%.6g,%.6g,%ld,%ld,%ld,%ld,%ld,%ld,%ld,%ld,%ld,"
           "%ld,%ld,%ld,%ld,%.4g,%.4g,%ld,%d,%d,%g,%.6g\n",
           c.name, label, jn_restart_name(restart), rtol, o.atol, h, state, nrep, med, lo, hi,
           st.steps, st.rhs_evals, st.jac_evals, st.lin_setups, st.root_evals, st.err_test_fails,
           st.nonlin_conv_fails, st.restarts, nrep > 0 ? run.ev.n : -1, ref.ev.n, mr.matched,
           nrep > 0 ? mr.missed : -1, nrep > 0 ? mr.spurious : -1, serr, mr.max_dt, peak_rss_kb(),
           c.n, c.n_guards, c.t_end, cmed);
    fflush(stdout);
    jn_sim_free(sim);
    jn_ctx_clear(ctx);
    /* a budget overrun at one tolerance means the tighter ones would overrun too */
    if (!strcmp(state, "budget")) break;
  }
  rc = 0;

cleanup:
  recorder_free(&ref);
  recorder_free(&run);
  bench_case_close(&c);
  return rc;
}

/* ---- the reference --------------------------------------------------------------------- */

/* Runs `integ` at the reference tolerance into r; returns the status and the wall time. */
static int reference_run(jn_ctx *ctx, const bench_case *c, jn_integrator integ, double rtol,
                         double budget, recorder *r, double *wall) {
  jn_sim_opts o;
  jn_sim *sim = NULL;
  set_opts(c, integ, JN_RESTART_REINIT, rtol, 1e-4, &o);
  int status = jn_sim_create(ctx, c->sys, &o, &sim);
  if (status == JN_OK) {
    jn_sim_set_output(sim, on_output, r);
    jn_sim_set_event_handler(sim, on_event, r);
    status = run_once(sim, c, r, budget, wall, NULL);
  }
  if (status != JN_OK)
    fprintf(stderr, "jn_bench: reference %s of %s: %s\n", jn_integrator_name(integ), c->name,
            r->over ? "budget exceeded" : jn_ctx_errmsg(ctx));
  jn_sim_free(sim);
  return status;
}

static int cmd_ref(jn_ctx *ctx, const bench_args *a) {
  bench_case c;
  recorder ra, rb;
  int rc = 1;
  memset(&ra, 0, sizeof ra);
  memset(&rb, 0, sizeof rb);
  if (bench_case_open(ctx, a->case_name, &c) != JN_OK) {
    fprintf(stderr, "jn_bench: %s\n", jn_ctx_errmsg(ctx));
    return 2;
  }
  /* Non-stiff cases: Adams (its Nordsieck interpolant is of the method's order, so the grid
   * and the root location are as good as the steps), checked by Dormand-Prince. Not Fehlberg
   * 8(7): ARKODE's Hermite interpolant is of degree 5 at most, so at rtol 1e-13 its long steps
   * leave grid and event errors near 1e-8. The stiff chains: BDF + KLU, checked by Adams while
   * the stiffness allows it (N <= 1000); beyond, only by BDF at a tenfold rtol (ARKODE's SDIRK
   * stays at 1e-7 .. 1e-5 on the chains even at rtol 1e-13, so it cannot check them). */
  jn_integrator ia = c.stiff ? JN_INT_CVODE_BDF_KLU : JN_INT_CVODE_ADAMS;
  jn_integrator ib =
      !c.stiff ? JN_INT_ARKODE_ERK : (c.ndof <= 1000 ? JN_INT_CVODE_ADAMS : JN_INT_CVODE_BDF_KLU);
  double rb_tol = ib == ia ? 10 * a->ref_rtol : a->ref_rtol;
  double wa = 0, wb = 0;
  if (recorder_init(&ra, &c, 1024) || recorder_init(&rb, &c, 1024)) goto cleanup;
  if (reference_run(ctx, &c, ia, a->ref_rtol, a->budget, &ra, &wa) != JN_OK) goto cleanup;
  if (write_ref(a->dir, &c, &ra)) {
    fprintf(stderr, "jn_bench: cannot write the reference of %s into %s: %s\n", c.name, a->dir,
            strerror(errno));
    goto cleanup;
  }
  int sb = reference_run(ctx, &c, ib, rb_tol, a->budget, &rb, &wb);
  match_result mr = {0, -1, -1, NAN};
  double diff = NAN;
  if (sb == JN_OK) {
    diff = state_error(&ra, &rb);
    mr = match_events(&ra.ev, &rb.ev, c.n_guards);
  }
  if (a->header)
    printf("case,ref,check,rtol,check_rtol,ref_wall_s,check_wall_s,check_status,state_diff,"
           "event_diff,events,missed,spurious,n_states,n_guards,what,start\n");
  printf("%s,%s,%s,%.3g,%.3g,%.4g,%.4g,%s,%.4g,%.4g,%ld,%ld,%ld,%d,%d,\"%s\",\"%s\"\n", c.name,
         jn_integrator_name(ia), jn_integrator_name(ib), a->ref_rtol, rb_tol, wa, wb,
         sb == JN_OK ? "ok" : (rb.over ? "budget" : "fail"), diff, mr.max_dt, ra.ev.n, mr.missed,
         mr.spurious, c.n, c.n_guards, c.what, c.start);
  rc = 0;

cleanup:
  recorder_free(&ra);
  recorder_free(&rb);
  bench_case_close(&c);
  return rc;
}

/* ---- scoring the peers' runs ----------------------------------------------------------- */

#define NCOL 31

/* Rows of jn_bench's CSV on stdin, from a peer that left the event and error columns empty;
 * each is completed from the grid and event files the peer wrote beside it,
 * <runs>/<case>.<integrator>.<rtol as %.0e>.{grid,events}.csv, so that peers and jounce are
 * scored by the same code. */
static int cmd_score(jn_ctx *ctx, const bench_args *a, const char *runs) {
  static char line[8192];
  bench_case c;
  recorder ref, run;
  int open = 0;
  memset(&c, 0, sizeof c);
  memset(&ref, 0, sizeof ref);
  memset(&run, 0, sizeof run);
  while (fgets(line, sizeof line, stdin)) {
    line[strcspn(line, "\r\n")] = 0;
    char *f[NCOL], *p = line;
    int nf = 0;
    while (nf < NCOL) {
      f[nf++] = p;
      char *comma = strchr(p, ',');
      if (!comma) break;
      *comma = 0;
      p = comma + 1;
    }
    if (nf != NCOL || strcmp(f[0], "case") == 0) {
      if (nf == NCOL) print_header();
      continue;
    }
    if (!open || strcmp(c.name, f[0]) != 0) {
      if (open) {
        recorder_free(&ref);
        recorder_free(&run);
        bench_case_close(&c);
        open = 0;
      }
      if (bench_case_open(ctx, f[0], &c) != JN_OK || recorder_init(&ref, &c, 0) ||
          recorder_init(&run, &c, 0) || read_ref(a->dir, &c, &ref)) {
        fprintf(stderr, "jn_bench score: no case or reference for %s\n", f[0]);
        return 1;
      }
      open = 1;
    }
    char gp[700], ep[700];
    double rtol = strtod(f[3], NULL);
    snprintf(gp, sizeof gp, "%s/%s.%s.%.0e.grid.csv", runs, f[0], f[1], rtol);
    snprintf(ep, sizeof ep, "%s/%s.%s.%.0e.events.csv", runs, f[0], f[1], rtol);
    double serr = NAN;
    match_result m = {0, -1, -1, NAN};
    long nev = -1;
    if (read_grid(gp, &c, &run) == 0) serr = state_error(&ref, &run);
    if (read_events(ep, &run) == 0) {
      m = match_events(&ref.ev, &run.ev, c.n_guards);
      nev = run.ev.n;
      if (m.matched == 0) m.max_dt = NAN;
    }
    char buf[6][32];
    snprintf(buf[0], 32, "%ld", nev);
    snprintf(buf[1], 32, "%ld", ref.ev.n);
    snprintf(buf[2], 32, "%ld", m.matched);
    snprintf(buf[3], 32, "%ld", m.missed);
    snprintf(buf[4], 32, "%ld", m.spurious);
    snprintf(buf[5], 32, "%.4g", serr);
    char dt[32];
    snprintf(dt, sizeof dt, "%.4g", m.max_dt);
    f[19] = buf[0], f[20] = buf[1], f[21] = buf[2], f[22] = buf[3], f[23] = buf[4];
    f[24] = buf[5], f[25] = dt;
    for (int k = 0; k < NCOL; k++)
      printf("%s%s", f[k], k + 1 < NCOL ? "," : "\n");
  }
  if (open) {
    recorder_free(&ref);
    recorder_free(&run);
    bench_case_close(&c);
  }
  return 0;
}

/* ---- the smoke test (ctest): a few seconds at most, no timing ---------------------------- */

static int smoke_case(jn_ctx *ctx, const char *name, jn_integrator integ, double rtol) {
  bench_case c;
  recorder ra, rb;
  double w;
  int bad = 1;
  memset(&ra, 0, sizeof ra);
  memset(&rb, 0, sizeof rb);
  if (bench_case_open(ctx, name, &c) != JN_OK) {
    fprintf(stderr, "smoke: %s: %s\n", name, jn_ctx_errmsg(ctx));
    return 1;
  }
  if (recorder_init(&ra, &c, 64) || recorder_init(&rb, &c, 64)) goto cleanup;
  if (reference_run(ctx, &c, c.stiff ? JN_INT_CVODE_BDF_KLU : JN_INT_CVODE_ADAMS, 1e-11, 60, &ra,
                    &w) != JN_OK ||
      reference_run(ctx, &c, integ, rtol, 60, &rb, &w) != JN_OK)
    goto cleanup;
  double e = state_error(&ra, &rb);
  match_result m = match_events(&ra.ev, &rb.ev, c.n_guards);
  printf("smoke %s %s rtol %g: state error %.3g, %ld events, %ld missed, %ld spurious, max dt "
         "%.3g s\n",
         name, jn_integrator_name(integ), rtol, e, ra.ev.n, m.missed, m.spurious, m.max_dt);
  bad = !(e < 1e-2) || ra.ev.n == 0 || m.missed != 0 || m.spurious != 0;

cleanup:
  recorder_free(&ra);
  recorder_free(&rb);
  bench_case_close(&c);
  return bad;
}

static int cmd_smoke(jn_ctx *ctx) {
  int bad = smoke_case(ctx, "qc-pwl", JN_INT_CVODE_BDF_KLU, 1e-7);
  bad |= smoke_case(ctx, "chain-a-10", JN_INT_CVODE_BDF_KLU, 1e-7);
  /* 40 guards: wide branches, with root-finding and with the naive baseline */
  bad |= smoke_case(ctx, "chain-b-40", JN_INT_CVODE_BDF_KLU, 1e-7);
  bad |= smoke_case(ctx, "chain-b-40", JN_INT_RK4_FIXED, 1e-6);
  return bad;
}

/* ---- the command line ------------------------------------------------------------------ */

static const char *const quick_cases[] = {
    "qc-pwl",      "qc-pwc",       "fc-pwl-heave",  "fc-pwl-roll", "fc-smooth",  "chain-a-10",
    "chain-a-100", "chain-a-1000", "chain-a-10000", "chain-b-10",  "chain-b-30", "chain-b-100"};
static const char *const full_cases[] = {
    "qc-pwl",     "qc-pwc",      "fc-pwl-heave", "fc-pwl-roll",   "fc-smooth",
    "chain-a-10", "chain-a-100", "chain-a-1000", "chain-a-10000", "chain-b-10",
    "chain-b-30", "chain-b-100", "chain-b-300",  "chain-b-1000"};

static int parse_rtols(const char *s, bench_args *a) {
  a->n_rtols = 0;
  while (*s && a->n_rtols < MAX_TOLS) {
    char *end;
    double v = strtod(s, &end);
    if (end == s || !(v > 0)) return -1;
    a->rtols[a->n_rtols++] = v;
    s = *end == ',' ? end + 1 : end;
    if (*end && *end != ',') return -1;
  }
  return a->n_rtols > 0 ? 0 : -1;
}

static void usage(void) {
  fprintf(
      stderr,
      "usage: jn_bench list [--quick]\n"
      "       jn_bench ref --case C --dir D [--ref-rtol R] [--budget S] [--header]\n"
      "       jn_bench run --case C --integrator I [--restart auto|reinit|keep-step|continue]\n"
      "                    [--rtol a,b,...] [--repeats R] [--min-time S] [--budget S] [--stock]\n"
      "                    [--no-warnings] --dir D [--header]\n"
      "       jn_bench score --dir D [--runs DIR] < peer-rows.csv\n"
      "       jn_bench header\n"
      "       jn_bench smoke\n");
}

int main(int argc, char **argv) {
  bench_args a;
  memset(&a, 0, sizeof a);
  a.integrator = "cvode-bdf-klu";
  a.restart = "auto";
  a.repeats = 5;
  a.budget = 60.0;
  a.dir = "bench/results";
  a.ref_rtol = BENCH_REF_RTOL;
  a.min_time = 0.2;
  parse_rtols("1e-3,1e-4,1e-5,1e-6,1e-7,1e-8,1e-9,1e-10", &a);
  if (argc < 2) {
    usage();
    return 2;
  }
  const char *cmd = argv[1];
  static const struct option longopts[] = {{"case", required_argument, NULL, 'c'},
                                           {"integrator", required_argument, NULL, 'i'},
                                           {"restart", required_argument, NULL, 'p'},
                                           {"rtol", required_argument, NULL, 't'},
                                           {"repeats", required_argument, NULL, 'r'},
                                           {"budget", required_argument, NULL, 'b'},
                                           {"dir", required_argument, NULL, 'd'},
                                           {"header", no_argument, NULL, 'H'},
                                           {"quick", no_argument, NULL, 'q'},
                                           {"ref-rtol", required_argument, NULL, 'R'},
                                           {"runs", required_argument, NULL, 'U'},
                                           {"stock", no_argument, NULL, 'S'},
                                           {"no-warnings", no_argument, NULL, 'W'},
                                           {"min-time", required_argument, NULL, 'M'},
                                           {NULL, 0, NULL, 0}};
  int opt;
  optind = 2;
  while ((opt = getopt_long(argc, argv, "", longopts, NULL)) != -1) {
    switch (opt) {
    case 'c': a.case_name = optarg; break;
    case 'i': a.integrator = optarg; break;
    case 'p': a.restart = optarg; break;
    case 't':
      if (parse_rtols(optarg, &a)) {
        fprintf(stderr, "jn_bench: bad --rtol list '%s'\n", optarg);
        return 2;
      }
      break;
    case 'r': a.repeats = atoi(optarg) > 0 ? atoi(optarg) : 5; break;
    case 'b': a.budget = strtod(optarg, NULL) > 0 ? strtod(optarg, NULL) : 60.0; break;
    case 'd': a.dir = optarg; break;
    case 'H': a.header = 1; break;
    case 'q': a.quick = 1; break;
    case 'U': a.runs = optarg; break;
    case 'S': a.stock = 1; break;
    case 'W': a.no_warnings = 1; break;
    case 'M': a.min_time = strtod(optarg, NULL); break;
    case 'R':
      a.ref_rtol = strtod(optarg, NULL);
      if (!(a.ref_rtol >= 1e-14 && a.ref_rtol <= 1e-6)) {
        fprintf(stderr, "jn_bench: --ref-rtol must be in [1e-14, 1e-6]\n");
        return 2;
      }
      break;
    default: usage(); return 2;
    }
  }
  jn_restart restart;
  if (jn_restart_from_name(a.restart, &restart) != JN_OK) {
    fprintf(stderr, "jn_bench: unknown restart policy %s\n", a.restart);
    return 2;
  }
  if (strcmp(cmd, "header") == 0) {
    print_header();
    return 0;
  }
  if (strcmp(cmd, "list") == 0) {
    size_t n =
        a.quick ? sizeof quick_cases / sizeof *quick_cases : sizeof full_cases / sizeof *full_cases;
    for (size_t i = 0; i < n; i++)
      puts(a.quick ? quick_cases[i] : full_cases[i]);
    return 0;
  }
  jn_ctx *ctx = jn_ctx_create(NULL);
  if (!ctx) return 1;
  int rc;
  if (strcmp(cmd, "smoke") == 0)
    rc = cmd_smoke(ctx);
  else if (strcmp(cmd, "score") == 0)
    rc = cmd_score(ctx, &a, a.runs ? a.runs : a.dir);
  else if (!a.case_name) {
    usage();
    rc = 2;
  } else if (strcmp(cmd, "ref") == 0)
    rc = cmd_ref(ctx, &a);
  else if (strcmp(cmd, "run") == 0)
    rc = cmd_run(ctx, &a);
  else {
    usage();
    rc = 2;
  }
  jn_ctx_free(ctx);
  return rc;
}
