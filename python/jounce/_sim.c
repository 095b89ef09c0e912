/* jounce._jounce.simulate: one run of a model, with the GIL released while the library
 * integrates. The trajectory (every output point and every event instant, as the CLI's
 * trajectory CSV) and the event log (one row per fired guard, as the events CSV) are
 * collected by C observers into growing buffers that become NumPy arrays without a copy. A
 * Python callback, when given, is called with the GIL taken back for every grid point and
 * every event; it stops the run by returning True, and an exception it raises is kept and
 * raised again once the library has unwound. In summary mode (keep = False, for sweeps) only
 * the largest |x| per coordinate is kept. */
#include "_jounce.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The columns collected during a run: the trajectory's (one row per output point) and the
 * event log's (one row per fired guard), each a growing buffer that becomes one NumPy array. */
enum { C_T, C_Y, C_BRANCH, C_KIND, C_EV_T, C_EV_GUARD, C_EV_DIR, C_EV_FROM, C_EV_TO, N_COLS };
#define FIRST_EVENT_COL C_EV_T
static const struct {
  const char *key;
  int type;      /* NumPy type */
  size_t size;   /* bytes of one value */
  int per_state; /* a row holds n values (the 2-D y) */
} cols[N_COLS] = {{"t", NPY_DOUBLE, sizeof(double), 0},
                  {"y", NPY_DOUBLE, sizeof(double), 1},
                  {"branch", NPY_INT, sizeof(int), 0},
                  {"kind", NPY_BYTE, 1, 0},
                  {"event_t", NPY_DOUBLE, sizeof(double), 0},
                  {"event_guard", NPY_INT, sizeof(int), 0},
                  {"event_dir", NPY_BYTE, 1, 0},
                  {"event_from", NPY_INT, sizeof(int), 0},
                  {"event_to", NPY_INT, sizeof(int), 0}};

typedef struct {
  int n, ndof, keep;
  long len, cap; /* trajectory rows */
  long ne, ecap; /* event rows */
  void *col[N_COLS];
  double *max_abs; /* ndof values, summary mode */
  int nomem;
  PyObject *callback, *guard_names;        /* borrowed */
  PyObject *exc_type, *exc_value, *exc_tb; /* what the callback raised */
  int stopped;                             /* the callback asked to stop */
  int since_signals;                       /* observer calls since the last signal check */
  /* A branch with a bit at 30 or beyond has no int form (the columns hold -1 there): the
   * branches of such a model (wide) are kept as bits too, nwords words a row, and become
   * Python ints, of any width. */
  const jn_sim *sim;
  int wide, nwords, n_guards;
  jn_bits *bits[3]; /* the trajectory's branch, the events' from and to */
  long bcap[3];     /* their rows */
  jn_bits *bits0;   /* the start branch (the first output point's) */
} run_state;

/* Every few thousand observer calls the GIL is taken for a moment to run Python's signal
 * handlers (in the main thread only; elsewhere this does nothing), so that Ctrl-C stops a long
 * run with KeyboardInterrupt instead of waiting for its end. Returns non-zero to stop. */
#define SIGNAL_CHECK_EVERY 4096
static int check_signals(run_state *s) {
  if (++s->since_signals < SIGNAL_CHECK_EVERY) return 0;
  s->since_signals = 0;
  PyGILState_STATE g = PyGILState_Ensure();
  int stop = 0;
  if (PyErr_CheckSignals() < 0) {
    PyErr_Fetch(&s->exc_type, &s->exc_value, &s->exc_tb);
    stop = 1;
  }
  PyGILState_Release(g);
  return stop;
}

/* Resizes columns [first, last) to `cap` rows; -1 when out of memory (the old buffers stay). */
static int resize(run_state *s, int first, int last, long cap) {
  for (int c = first; c < last; c++) {
    void *q = realloc(s->col[c], (size_t)cap * cols[c].size * (cols[c].per_state ? s->n : 1));
    if (!q) return -1;
    s->col[c] = q;
  }
  return 0;
}

/* Row `row` of bits buffer k holds `bits`; -1 when out of memory. */
static int push_bits(run_state *s, int k, long row, const jn_bits *bits) {
  size_t w = (size_t)s->nwords * sizeof *bits;
  if (row >= s->bcap[k]) {
    long cap = 2 * row + 64;
    void *q = realloc(s->bits[k], (size_t)cap * w);
    if (!q) return -1;
    s->bits[k] = q;
    s->bcap[k] = cap;
  }
  memcpy((char *)s->bits[k] + (size_t)row * w, bits, w);
  return 0;
}

/* The branch for Python (jn_py_branch_long): the int, or beyond 2^30 the Python int of its
 * bits; for a wide model's stored rows of bits, branch -1. */
static PyObject *branch_object(const run_state *s, int branch, const jn_bits *bits) {
  return jn_py_branch_long(branch, bits, s->n_guards);
}

static int push_row(run_state *s, double t, const double *y, int branch, int kind) {
  if (s->wide && !s->bits0) {
    if (!(s->bits0 = malloc((size_t)s->nwords * sizeof *s->bits0))) return s->nomem = 1;
    memcpy(s->bits0, jn_sim_branch_bits(s->sim), (size_t)s->nwords * sizeof *s->bits0);
  }
  if (!s->keep) {
    for (int i = 0; i < s->ndof; i++)
      if (fabs(y[i]) > s->max_abs[i]) s->max_abs[i] = fabs(y[i]);
    return 0;
  }
  if (s->len == s->cap) {
    if (resize(s, 0, FIRST_EVENT_COL, 2 * s->cap)) {
      s->nomem = 1;
      return 1;
    }
    s->cap *= 2;
  }
  if (s->wide && push_bits(s, 0, s->len, jn_sim_branch_bits(s->sim))) return s->nomem = 1;
  ((double *)s->col[C_T])[s->len] = t;
  memcpy((double *)s->col[C_Y] + s->len * s->n, y, (size_t)s->n * sizeof *y);
  ((int *)s->col[C_BRANCH])[s->len] = branch;
  ((signed char *)s->col[C_KIND])[s->len] = (signed char)kind;
  s->len++;
  return 0;
}

/* Calls the Python callback with (t, y, branch, event); returns non-zero to stop the run. */
static int call_back(run_state *s, double t, const double *y, int branch, PyObject *event) {
  int stop = 0;
  npy_intp n = s->n;
  double *copy = malloc((size_t)n * sizeof *copy);
  if (copy) memcpy(copy, y, (size_t)n * sizeof *y);
  PyObject *arr = jn_py_array_own(copy, 1, &n, NPY_DOUBLE);
  PyObject *b = arr ? branch_object(s, branch, jn_sim_branch_bits(s->sim)) : NULL;
  PyObject *r = b ? PyObject_CallFunction(s->callback, "dOOO", t, arr, b, event) : NULL;
  Py_XDECREF(arr);
  Py_XDECREF(b);
  if (!r) {
    PyErr_Fetch(&s->exc_type, &s->exc_value, &s->exc_tb);
    stop = 1;
  } else {
    int truth = r == Py_None ? 0 : PyObject_IsTrue(r);
    Py_DECREF(r);
    if (truth < 0) {
      PyErr_Fetch(&s->exc_type, &s->exc_value, &s->exc_tb);
      stop = 1;
    } else if (truth) {
      s->stopped = stop = 1;
    }
  }
  return stop;
}

static int on_output(double t, const double *y, int branch, int kind, void *ud) {
  run_state *s = ud;
  if (push_row(s, t, y, branch, kind)) return 1;
  if (!s->callback) return check_signals(s);
  if (kind != JN_OUT_GRID) return 0; /* events go to the callback from on_event */
  PyGILState_STATE g = PyGILState_Ensure();
  int stop = call_back(s, t, y, branch, Py_None);
  PyGILState_Release(g);
  return stop;
}

static int on_event(const jn_event *ev, void *ud) {
  run_state *s = ud;
  if (s->keep && s->ne + ev->n_fired > s->ecap) {
    long cap = 2 * (s->ne + ev->n_fired);
    if (resize(s, FIRST_EVENT_COL, N_COLS, cap)) {
      s->nomem = 1;
      return 1;
    }
    s->ecap = cap;
  }
  for (int i = 0; s->keep && i < ev->n_fired; i++, s->ne++) {
    if (s->wide && (push_bits(s, 1, s->ne, ev->from_bits) || push_bits(s, 2, s->ne, ev->to_bits))) {
      s->nomem = 1;
      return 1;
    }
    ((double *)s->col[C_EV_T])[s->ne] = ev->t;
    ((int *)s->col[C_EV_GUARD])[s->ne] = ev->guard[i];
    ((signed char *)s->col[C_EV_DIR])[s->ne] = (signed char)ev->dir[i];
    ((int *)s->col[C_EV_FROM])[s->ne] = ev->from;
    ((int *)s->col[C_EV_TO])[s->ne] = ev->to;
  }
  if (!s->callback) return check_signals(s);
  PyGILState_STATE g = PyGILState_Ensure();
  int stop = 0;
  PyObject *list = PyList_New(ev->n_fired);
  for (int i = 0; list && i < ev->n_fired; i++) {
    PyObject *name = PyTuple_GetItem(s->guard_names, ev->guard[i]);
    PyObject *item =
        name ? Py_BuildValue("(OiNN)", name, ev->dir[i], branch_object(s, ev->from, ev->from_bits),
                             branch_object(s, ev->to, ev->to_bits))
             : NULL;
    if (!item) {
      Py_CLEAR(list);
      break;
    }
    PyList_SET_ITEM(list, i, item);
  }
  if (!list) {
    PyErr_Fetch(&s->exc_type, &s->exc_value, &s->exc_tb);
    stop = 1;
  } else {
    stop = call_back(s, ev->t, ev->y, ev->to, list);
    Py_DECREF(list);
  }
  PyGILState_Release(g);
  return stop;
}

static void state_free(run_state *s) {
  for (int c = 0; c < N_COLS; c++)
    free(s->col[c]);
  for (int k = 0; k < 3; k++)
    free(s->bits[k]);
  free(s->bits0);
  free(s->max_abs);
  Py_XDECREF(s->exc_type);
  Py_XDECREF(s->exc_value);
  Py_XDECREF(s->exc_tb);
}

/* The arrays of the trajectory and the event log, by column key; the buffers pass to the
 * arrays. */
/* A wide model's branch column k (rows of bits) as an object array of Python ints. */
static PyObject *bits_array(const run_state *s, int k, npy_intp rows) {
  PyObject *a = PyArray_SimpleNew(1, &rows, NPY_OBJECT);
  for (npy_intp i = 0; a && i < rows; i++) {
    PyObject *v = branch_object(s, -1, s->bits[k] + (size_t)i * (size_t)s->nwords);
    if (!v || PyArray_SETITEM((PyArrayObject *)a, PyArray_GETPTR1((PyArrayObject *)a, i), v) < 0)
      Py_CLEAR(a);
    Py_XDECREF(v);
  }
  return a;
}

static PyObject *build_arrays(run_state *s) {
  PyObject *d = PyDict_New();
  for (int c = 0; d && c < N_COLS; c++) {
    npy_intp dims[2] = {c < FIRST_EVENT_COL ? s->len : s->ne, s->n};
    int k = c == C_BRANCH ? 0 : c == C_EV_FROM ? 1 : c == C_EV_TO ? 2 : -1;
    PyObject *a = s->wide && k >= 0
                      ? bits_array(s, k, dims[0])
                      : jn_py_array_own(s->col[c], cols[c].per_state ? 2 : 1, dims, cols[c].type);
    if (s->wide && k >= 0) free(s->col[c]);
    s->col[c] = NULL;
    if (!a || PyDict_SetItemString(d, cols[c].key, a) < 0) Py_CLEAR(d);
    Py_XDECREF(a);
  }
  return d;
}

static PyObject *stats_dict(const run_state *s, const jn_sim_stats *st, int b0, int b,
                            const double *yf, int n) {
  npy_intp dn = n;
  double *copy = malloc((size_t)n * sizeof *copy);
  if (copy) memcpy(copy, yf, (size_t)n * sizeof *copy);
  PyObject *yarr = jn_py_array_own(copy, 1, &dn, NPY_DOUBLE);
  if (!yarr) return NULL;
  /* a wide model's branches as Python ints of their bits (the start one as the run began) */
  PyObject *o0 = branch_object(s, b0, s->wide ? s->bits0 : NULL);
  PyObject *o1 = branch_object(s, b, jn_sim_branch_bits(s->sim));
  if (!o0 || !o1) {
    Py_XDECREF(o0), Py_XDECREF(o1), Py_DECREF(yarr);
    return NULL;
  }
  PyObject *d = Py_BuildValue(
      "{s:l,s:l,s:l,s:l,s:l,s:l,s:l,s:l,s:l,s:d,s:d,s:N,s:N,s:O,s:s,s:d}", "steps", st->steps,
      "rhs_evals", st->rhs_evals, "jac_evals", st->jac_evals, "lin_setups", st->lin_setups,
      "root_evals", st->root_evals, "err_test_fails", st->err_test_fails, "nonlin_conv_fails",
      st->nonlin_conv_fails, "events", st->events, "restarts", st->restarts, "t_final", st->t_final,
      "wall_time", st->wall_time, "initial_branch", o0, "final_branch", o1, "final_state", yarr,
      "integrator", jn_integrator_name(st->integrator), "t_stiff", st->t_stiff);
  Py_DECREF(yarr);
  return d;
}

/* ---- the runner: one simulator kept for many runs ---------------------------------------- */

/* A model copy, its automaton and a simulator for one set of options, reused run after run
 * (jn_sim_run re-initialises), so that a Python loop of runs pays the set-up once and runs on
 * warm workspaces. The Python layer keeps runners per thread; `busy` (read and written with the
 * GIL held) keeps a callback that calls simulate() again from using the runner it runs in. */
typedef struct {
  PyObject_HEAD jn_ctx *ctx;
  jn_mech *mech;
  jn_road *road; /* the road under mech (NULL: flat), owned */
  double *stops; /* its stop times over t0 .. t_end (jn_dealloc'd in ctx) */
  jn_system *sys;
  jn_sim *sim;
  PyObject *model; /* the jn_py_model it runs (a reference) */
  jn_sim_opts opts;
  int busy;
} jn_py_runner;

PyObject *jn_py_warnings(const jn_sim *sim) {
  PyObject *warnings = PyList_New(0);
  for (int i = 0; warnings && sim && i < jn_sim_n_warnings(sim); i++) {
    PyObject *w = PyUnicode_FromString(jn_sim_warning(sim, i));
    if (!w || PyList_Append(warnings, w) < 0) Py_CLEAR(warnings);
    Py_XDECREF(w);
  }
  return warnings;
}

static void runner_dealloc(jn_py_runner *self) {
  jn_sim_free(self->sim);
  jn_system_free(self->sys);
  jn_mech_free(self->mech);
  jn_road_free(self->road);
  if (self->ctx) jn_dealloc(self->ctx, self->stops);
  jn_ctx_free(self->ctx);
  Py_XDECREF(self->model);
  Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyObject *runner_busy(jn_py_runner *self, void *unused) {
  (void)unused;
  return PyBool_FromLong(self->busy);
}

static PyGetSetDef runner_getset[] = {
    {"busy", (getter)runner_busy, NULL, "a run is going on", NULL}, {NULL, NULL, NULL, NULL, NULL}};

PyTypeObject jn_py_runner_type =
    JN_PY_TYPE("CRunner", jn_py_runner, runner_dealloc,
               "a simulator for one model and one set of options", .tp_getset = runner_getset);

int jn_py_strings(PyObject *tuple, const char *what, const char ***out, Py_ssize_t *n) {
  *out = NULL;
  *n = 0;
  if (!tuple) return 0;
  if (!PyTuple_Check(tuple) || PyTuple_GET_SIZE(tuple) > 10000) {
    PyErr_Format(jn_py_input_error, "%s: expected a tuple of at most 10000 specs", what);
    return -1;
  }
  *n = PyTuple_GET_SIZE(tuple);
  if (!(*out = calloc((size_t)*n + 1, sizeof **out))) {
    PyErr_NoMemory();
    return -1;
  }
  for (Py_ssize_t i = 0; i < *n; i++) {
    if (!((*out)[i] = jn_py_text(PyTuple_GET_ITEM(tuple, i)))) {
      PyErr_Format(jn_py_input_error, "%s: a spec is not a string without NUL characters", what);
      free((void *)*out);
      *out = NULL;
      return -1;
    }
  }
  return 0;
}

int jn_py_drive(jn_ctx *ctx, const jn_model *model, const jn_py_inputs *in, double t0, double t1,
                jn_mech **mech, jn_road **road, double **stops, long *n_stops) {
  int status = jn_model_road(ctx, model, "", in->road, in->n_road, in->speed, road);
  if (status == JN_OK) status = jn_mech_clone(ctx, jn_model_mech(model), mech);
  for (int i = 0; status == JN_OK && i < in->n_force; i++) {
    int coord;
    double amp, freq, phase;
    status = jn_mech_parse_force(ctx, *mech, "", in->force[i], 0, &coord, &amp, &freq, &phase);
    if (status == JN_OK) status = jn_mech_add_force(*mech, coord, amp, freq, phase);
  }
  if (status != JN_OK || !*road) return status;
  jn_mech_set_road(*mech, *road);
  return jn_mech_stop_times(*mech, t0, t1, stops, n_stops);
}

int jn_py_inputs_get(PyObject *road_o, double speed, PyObject *force_o, jn_py_inputs *in) {
  Py_ssize_t nr, nf;
  in->force = NULL;
  in->speed = speed;
  if (jn_py_strings(road_o, "road", &in->road, &nr) < 0) return -1;
  if (jn_py_strings(force_o, "force", &in->force, &nf) < 0) {
    jn_py_inputs_free(in);
    return -1;
  }
  in->n_road = (int)nr, in->n_force = (int)nf;
  return 0;
}

void jn_py_inputs_free(jn_py_inputs *in) {
  free((void *)in->road);
  free((void *)in->force);
  in->road = in->force = NULL;
}

PyObject *jn_py_runner_create(PyObject *self, PyObject *args, PyObject *kw) {
  (void)self;
  static char *kwlist[] = {"model",   "t0",   "t_end",     "dt_out",      "integrator",
                           "rtol",    "atol", "max_steps", "zeno_events", "zeno_window",
                           "h_fixed", "road", "speed",     "force",       NULL};
  PyObject *model_o, *road_o = NULL, *force_o = NULL;
  const char *integ_name;
  double speed = NAN;
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  if (!PyArg_ParseTupleAndKeywords(args, kw, "Odddsddlidd|OdO", kwlist, &model_o, &o.t0, &o.t_end,
                                   &o.dt_out, &integ_name, &o.rtol, &o.atol, &o.max_steps,
                                   &o.zeno_events, &o.zeno_window, &o.h_fixed, &road_o, &speed,
                                   &force_o))
    return NULL;
  jn_py_model *pm = jn_py_model_check(model_o);
  if (!pm) return NULL;
  if (jn_integrator_from_name(integ_name, &o.integrator) != JN_OK)
    return PyErr_Format(jn_py_input_error, "integrator %s: unknown", integ_name);
  jn_py_inputs in;
  if (jn_py_inputs_get(road_o, speed, force_o, &in) < 0) return NULL;
  jn_py_runner *r = PyObject_New(jn_py_runner, &jn_py_runner_type);
  if (!r) {
    jn_py_inputs_free(&in);
    return NULL;
  }
  r->mech = NULL, r->road = NULL, r->stops = NULL, r->sys = NULL, r->sim = NULL, r->busy = 0;
  r->model = Py_NewRef(model_o);
  if (!(r->ctx = jn_ctx_create(NULL))) {
    jn_py_inputs_free(&in);
    Py_DECREF(r);
    return PyErr_NoMemory();
  }
  int status;
  /* its own copy of the model in its own context: the model object may be run by other
   * threads at the same time, and a mech reports errors into the context it was made in; on
   * a road (road=, or the model file's [road]) the copy drives on its own road, and the road's
   * jumps and kinks are stop times of the run, as `jounce simulate --road` has them; force=
   * adds harmonic forces to the copy, as --force does */
  Py_BEGIN_ALLOW_THREADS;
  status = jn_py_drive(r->ctx, pm->model, &in, o.t0, o.t_end, &r->mech, &r->road, &r->stops,
                       &o.n_stop_times);
  o.stop_times = r->stops;
  if (status == JN_OK) status = jn_mech_system(r->ctx, r->mech, 0, &r->sys);
  if (status == JN_OK) status = jn_sim_create(r->ctx, r->sys, &o, &r->sim);
  Py_END_ALLOW_THREADS;
  jn_py_inputs_free(&in);
  r->opts = o;
  if (status != JN_OK) {
    jn_py_fail(r->ctx, status);
    Py_DECREF(r);
    return NULL;
  }
  return (PyObject *)r;
}

PyObject *jn_py_simulate(PyObject *self, PyObject *args, PyObject *kw) {
  (void)self;
  static char *kwlist[] = {"runner", "y0", "callback", "keep", NULL};
  PyObject *runner_o, *y0_o, *callback = Py_None;
  int keep = 1;
  if (!PyArg_ParseTupleAndKeywords(args, kw, "O!O|Op", kwlist, &jn_py_runner_type, &runner_o, &y0_o,
                                   &callback, &keep))
    return NULL;
  jn_py_runner *rn = (jn_py_runner *)runner_o;
  jn_py_model *pm = (jn_py_model *)rn->model;
  if (callback != Py_None && !PyCallable_Check(callback))
    return PyErr_Format(jn_py_input_error, "callback: expected a callable or None");
  if (rn->busy) return PyErr_Format(jn_py_error, "this runner is running (use another)");
  const jn_sim_opts *op = &rn->opts;

  run_state s;
  memset(&s, 0, sizeof s);
  s.n = pm->n_states;
  s.ndof = pm->ndof;
  s.keep = keep;
  s.callback = callback == Py_None ? NULL : callback;
  s.guard_names = pm->guards;
  s.sim = rn->sim;
  s.n_guards = jn_system_get_desc(rn->sys)->n_guards;
  s.wide = jn_system_get_desc(rn->sys)->wide;
  s.nwords = s.n_guards > 0 ? JN_BITS_WORDS(s.n_guards) : 1;
  /* room for the whole grid at once (plus some switches): no reallocation in the usual run */
  double n_grid = op->dt_out > 0 ? (op->t_end - op->t0) / op->dt_out : 1.0;
  s.cap = n_grid > 0 && n_grid < 4e6 ? (long)n_grid + 256 : 4096;
  s.ecap = 64;
  jn_ctx *ctx = rn->ctx;
  jn_sim *sim = rn->sim;
  double *y0 = calloc((size_t)s.n, sizeof *y0), *yf = calloc((size_t)s.n, sizeof *yf);
  PyObject *result = NULL;
  int status = JN_OK, b = 0;
  if (!y0 || !yf ||
      (keep &&
       (resize(&s, 0, FIRST_EVENT_COL, s.cap) || resize(&s, FIRST_EVENT_COL, N_COLS, s.ecap))) ||
      (!keep && !(s.max_abs = calloc((size_t)s.ndof, sizeof *s.max_abs)))) {
    PyErr_NoMemory();
    goto cleanup;
  }
  if (jn_py_doubles(y0_o, s.n, "ic", y0) != 0) goto cleanup;

  rn->busy = 1;
  jn_ctx_clear(ctx);
  Py_BEGIN_ALLOW_THREADS;
  jn_sim_set_output(sim, on_output, &s);
  jn_sim_set_event_handler(sim, on_event, &s);
  status = jn_sim_run(sim, y0, yf, &b);
  jn_sim_set_output(sim, NULL, NULL);
  jn_sim_set_event_handler(sim, NULL, NULL);
  Py_END_ALLOW_THREADS;
  rn->busy = 0;

  if (s.exc_type) { /* the callback raised: that exception, not the library's stop message */
    PyErr_Restore(s.exc_type, s.exc_value, s.exc_tb);
    s.exc_type = s.exc_value = s.exc_tb = NULL;
    goto cleanup;
  }
  if (s.nomem) {
    PyErr_NoMemory();
    goto cleanup;
  }
  if (status != JN_OK && !(s.stopped && status == JN_ERR_CALLBACK)) {
    /* the callback's own stop (status JN_ERR_CALLBACK with s.stopped) is not a failure */
    jn_py_fail(ctx, status);
    goto cleanup;
  }
  const jn_sim_stats *st = jn_sim_get_stats(sim);
  PyObject *stats = stats_dict(&s, st, jn_sim_initial_branch(sim), b, yf, s.n);
  PyObject *warnings = stats ? jn_py_warnings(sim) : NULL;
  if (!warnings || PyDict_SetItemString(stats, "warnings", warnings) < 0) Py_CLEAR(stats);
  Py_XDECREF(warnings);
  PyObject *arrays = NULL;
  if (stats && keep)
    arrays = build_arrays(&s);
  else if (stats) {
    npy_intp nd = s.ndof;
    arrays = Py_BuildValue("{s:N}", "max_abs", jn_py_array_own(s.max_abs, 1, &nd, NPY_DOUBLE));
    s.max_abs = NULL;
  }
  if (stats && arrays)
    result = Py_BuildValue("(OOO)", arrays, stats, s.stopped ? Py_True : Py_False);
  Py_XDECREF(stats);
  Py_XDECREF(arrays);

cleanup:
  state_free(&s);
  free(y0);
  free(yf);
  return result;
}
