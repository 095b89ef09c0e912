/* The analyses of jounce._jounce: linear modes (jn_modes_*), nonlinear normal modes as an
 * object that keeps the series (coefficient arrays, and vectorised evaluation, deviation,
 * invariance residual and reduced dynamics over many points with the GIL released), and the
 * time-to-settle analysis (jn_settle_run) returned as plain dictionaries, on a road too (a copy
 * of the model's mech driven over it). Each call works in its own context on the model
 * object's mech, which it only reads. */
#include "_jounce.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static double *alloc_doubles(npy_intp n) {
  return malloc((size_t)(n > 0 ? n : 1) * sizeof(double));
}

/* ---- linear modes ----------------------------------------------------------------------- */

PyObject *jn_py_modes(PyObject *self, PyObject *args, PyObject *kw) {
  (void)self;
  static char *kwlist[] = {"model", "damped", "branch", NULL};
  PyObject *model_o, *branch_o;
  int damped = 0, branch;
  if (!PyArg_ParseTupleAndKeywords(args, kw, "OpO", kwlist, &model_o, &damped, &branch_o))
    return NULL;
  jn_py_model *pm = jn_py_model_check(model_o);
  if (!pm) return NULL;
  const jn_mech *m = jn_model_mech(pm->model);
  int nbits = jn_mech_hybrid_n_bits(m);
  jn_bits *bits = NULL; /* a branch beyond the int form (jn_py_branch) */
  if (jn_py_branch(branch_o, nbits, &branch, &bits) < 0) return NULL;
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_modes *md = NULL;
  PyObject *r = NULL;
  int status;
  if (!ctx) {
    free(bits);
    return PyErr_NoMemory();
  }
  /* as jounce modes --branch B: a branch that holds a stop or stuck friction has modes of its
   * own, damped or not; otherwise undamped modes have no branch */
  int held = jn_mech_n_hybrid(m) > 0 && (bits ? jn_mech_hybrid_constrained_bits(m, bits)
                                              : jn_mech_hybrid_constrained(m, branch));
  if (!held && !damped && (bits || branch != 0)) {
    PyErr_Format(jn_py_input_error,
                 "branch=%S needs damped=True (undamped modes have no branch, except one that "
                 "holds a rigid stop or stuck dry friction)",
                 branch_o);
    goto cleanup;
  }
  Py_BEGIN_ALLOW_THREADS;
  if (held)
    status = bits ? jn_modes_held_bits(ctx, m, bits, damped, &md)
                  : jn_modes_held(ctx, m, branch, damped, &md);
  else if (!damped)
    status = jn_modes_undamped(ctx, m, &md);
  else
    status = bits ? jn_modes_damped_bits(ctx, m, bits, &md) : jn_modes_damped(ctx, m, branch, &md);
  Py_END_ALLOW_THREADS;
  if (status != JN_OK) {
    jn_py_fail(ctx, status);
    goto cleanup;
  }
  npy_intp cnt = jn_modes_count(md), nd = jn_modes_ndof(md), d2[2] = {cnt, nd};
  double *w = alloc_doubles(cnt), *hz = alloc_doubles(cnt), *zeta = alloc_doubles(cnt),
         *lre = alloc_doubles(cnt), *lim = alloc_doubles(cnt), *sre = alloc_doubles(cnt * nd),
         *sim = alloc_doubles(cnt * nd);
  int *osc = malloc((size_t)(cnt ? cnt : 1) * sizeof *osc),
      *dom = malloc((size_t)(cnt ? cnt : 1) * sizeof *dom);
  if (w && hz && zeta && lre && lim && sre && sim && osc && dom)
    for (int j = 0; j < cnt; j++) {
      w[j] = jn_modes_omega(md, j);
      hz[j] = jn_modes_frequency_hz(md, j);
      zeta[j] = jn_modes_damping_ratio(md, j);
      jn_modes_eigenvalue(md, j, &lre[j], &lim[j]);
      osc[j] = jn_modes_oscillatory(md, j);
      dom[j] = jn_modes_dominant(md, j);
      memcpy(sre + j * nd, jn_modes_shape_re(md, j), (size_t)nd * sizeof *sre);
      memcpy(sim + j * nd, jn_modes_shape_im(md, j), (size_t)nd * sizeof *sim);
    }
  PyObject *pairs = PyList_New(0);
  for (int i = 0; pairs && i < jn_modes_n_pairs(md); i++) {
    const jn_mode_pair *p = jn_modes_pair(md, i);
    PyObject *t = Py_BuildValue("(iiid)", p->a, p->b, p->ratio, p->detuning);
    if (!t || PyList_Append(pairs, t) < 0) Py_CLEAR(pairs);
    Py_XDECREF(t);
  }
  r = Py_BuildValue("{s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:i,s:N}", "omega",
                    jn_py_array_own(w, 1, &cnt, NPY_DOUBLE), "frequency_hz",
                    jn_py_array_own(hz, 1, &cnt, NPY_DOUBLE), "damping_ratio",
                    jn_py_array_own(zeta, 1, &cnt, NPY_DOUBLE), "lambda_re",
                    jn_py_array_own(lre, 1, &cnt, NPY_DOUBLE), "lambda_im",
                    jn_py_array_own(lim, 1, &cnt, NPY_DOUBLE), "shape_re",
                    jn_py_array_own(sre, 2, d2, NPY_DOUBLE), "shape_im",
                    jn_py_array_own(sim, 2, d2, NPY_DOUBLE), "oscillatory",
                    jn_py_array_own(osc, 1, &cnt, NPY_INT), "dominant",
                    jn_py_array_own(dom, 1, &cnt, NPY_INT), "pairs",
                    pairs ? pairs : (Py_INCREF(Py_None), Py_None), "damped", damped, "branch",
                    damped || held ? Py_NewRef(branch_o) : PyLong_FromLong(-1));
cleanup:
  jn_modes_free(md);
  jn_ctx_free(ctx);
  free(bits);
  return r;
}

/* ---- nonlinear normal modes ------------------------------------------------------------- */

typedef struct {
  PyObject_HEAD jn_ctx *ctx;
  jn_nnm *nnm;
  int ndof, dim, n_guards;
} jn_py_nnm;

static void nnm_dealloc(jn_py_nnm *self) {
  jn_nnm_free(self->nnm);
  jn_ctx_free(self->ctx);
  Py_TYPE(self)->tp_free((PyObject *)self);
}

PyObject *jn_py_nnm_create(PyObject *self, PyObject *args, PyObject *kw) {
  (void)self;
  static char *kwlist[] = {"model", "branch", "nnm", "master", "order", "nnm2", "master2", NULL};
  PyObject *model_o, *branch_o;
  int branch, number, master, order, number2 = 0, master2 = -1;
  if (!PyArg_ParseTupleAndKeywords(args, kw, "OOiii|ii", kwlist, &model_o, &branch_o, &number,
                                   &master, &order, &number2, &master2))
    return NULL;
  jn_py_model *pm = jn_py_model_check(model_o);
  if (!pm) return NULL;
  const jn_mech *m = jn_model_mech(pm->model);
  jn_bits *bits = NULL; /* a branch beyond the int form (jn_py_branch) */
  if (jn_py_branch(branch_o, jn_mech_hybrid_n_bits(m), &branch, &bits) < 0) return NULL;
  jn_py_nnm *o = PyObject_New(jn_py_nnm, &jn_py_nnm_type);
  if (!o) {
    free(bits);
    return NULL;
  }
  o->nnm = NULL;
  o->n_guards = jn_mech_n_guards(m);
  if (!(o->ctx = jn_ctx_create(NULL))) {
    free(bits);
    Py_DECREF(o);
    return PyErr_NoMemory();
  }
  int status;
  Py_BEGIN_ALLOW_THREADS;
  if (number2 > 0) {
    const int nn[2] = {number, number2}, ms[2] = {master, master2};
    status = bits ? jn_nnm_create_pair_bits(o->ctx, m, bits, nn, ms, order, &o->nnm)
                  : jn_nnm_create_pair(o->ctx, m, branch, nn, ms, order, &o->nnm);
  } else {
    status = bits ? jn_nnm_create_bits(o->ctx, m, bits, number, master, order, &o->nnm)
                  : jn_nnm_create(o->ctx, m, branch, number, master, order, &o->nnm);
  }
  Py_END_ALLOW_THREADS;
  free(bits);
  if (status != JN_OK) {
    jn_py_fail(o->ctx, status);
    Py_DECREF(o);
    return NULL;
  }
  o->ndof = jn_nnm_ndof(o->nnm);
  o->dim = jn_nnm_dim(o->nnm);
  return (PyObject *)o;
}

static PyObject *nnm_info(jn_py_nnm *self, PyObject *unused) {
  (void)unused;
  const jn_nnm *n = self->nnm;
  PyObject *numbers = PyList_New(0), *masters = PyList_New(0), *omega = PyList_New(0),
           *lambda = PyList_New(0);
  for (int a = 0; numbers && masters && omega && lambda && a < self->dim; a++) {
    double re, im;
    jn_nnm_lambda(n, a, &re, &im);
    PyObject *v[4] = {PyLong_FromLong(jn_nnm_number(n, a)), PyLong_FromLong(jn_nnm_master(n, a)),
                      PyFloat_FromDouble(jn_nnm_omega(n, a)), PyComplex_FromDoubles(re, im)};
    PyObject *l[4] = {numbers, masters, omega, lambda};
    for (int k = 0; k < 4; k++) {
      if (!v[k] || PyList_Append(l[k], v[k]) < 0) PyErr_Clear();
      Py_XDECREF(v[k]);
    }
  }
  if (!numbers || !masters || !omega || !lambda) {
    Py_XDECREF(numbers);
    Py_XDECREF(masters);
    Py_XDECREF(omega);
    Py_XDECREF(lambda);
    return PyErr_NoMemory();
  }
  PyObject *branch = jn_py_branch_long(jn_nnm_branch(n), jn_nnm_branch_bits(n), self->n_guards);
  return Py_BuildValue("{s:i,s:i,s:i,s:N,s:N,s:N,s:N,s:N,s:i,s:d}", "ndof", self->ndof, "dim",
                       self->dim, "order", jn_nnm_order(n), "branch", branch, "numbers", numbers,
                       "masters", masters, "omega", omega, "lambda", lambda, "n_terms",
                       jn_nnm_n_terms(n), "linear_residual", jn_nnm_linear_residual(n));
}

static PyObject *nnm_exps(jn_py_nnm *self, PyObject *unused) {
  (void)unused;
  npy_intp d[2] = {jn_nnm_n_terms(self->nnm), 2 * self->dim};
  int *e = malloc((size_t)(d[0] * d[1] + 1) * sizeof *e);
  for (int t = 0; e && t < d[0]; t++)
    jn_nnm_term_exps(self->nnm, t, e + t * d[1]);
  return jn_py_array_own(e, 2, d, NPY_INT);
}

static PyObject *nnm_coef(jn_py_nnm *self, PyObject *unused) {
  (void)unused;
  npy_intp d[2] = {2 * self->ndof, jn_nnm_n_terms(self->nnm)};
  double *c = alloc_doubles(d[0] * d[1]);
  for (int i = 0; c && i < d[0]; i++)
    for (int t = 0; t < d[1]; t++)
      c[i * d[1] + t] = jn_nnm_coef(self->nnm, i, t);
  return jn_py_array_own(c, 2, d, NPY_DOUBLE);
}

static PyObject *nnm_degrees(jn_py_nnm *self, PyObject *unused) {
  (void)unused;
  PyObject *l = PyList_New(0);
  for (int d = 2; l && d <= jn_nnm_order(self->nnm); d++) {
    const jn_nnm_order_info *in = jn_nnm_info(self->nnm, d);
    if (!in) continue;
    PyObject *x = Py_BuildValue("{s:i,s:i,s:d,s:d,s:i,s:i,s:i,s:O,s:O}", "degree", in->degree,
                                "n_unknowns", in->n_unknowns, "rcond", in->rcond, "resonance",
                                in->resonance, "resonance_nnm", in->resonance_nnm, "p", in->p, "q",
                                in->q, "resonance_conj", in->resonance_conj ? Py_True : Py_False,
                                "warn", in->warn ? Py_True : Py_False);
    if (!x || PyList_Append(l, x) < 0) Py_CLEAR(l);
    Py_XDECREF(x);
  }
  return l;
}

/* Row by row over a 2-D array: evaluation (w -> y), deviation (y -> delta), residual
 * (w -> r), master rate (w -> w'), masters (y -> w). */
enum { OP_EVAL, OP_DEVIATION, OP_RESIDUAL, OP_RATE, OP_MASTERS };

static PyObject *nnm_apply(jn_py_nnm *self, PyObject *arg, int op) {
  int nw = 2 * self->dim, ny = 2 * self->ndof;
  int in = op == OP_DEVIATION || op == OP_MASTERS ? ny : nw;
  int out = op == OP_DEVIATION ? 1 : op == OP_RATE || op == OP_MASTERS ? nw : ny;
  PyArrayObject *a =
      jn_py_rows(arg, in, op == OP_DEVIATION || op == OP_MASTERS ? "states" : "masters");
  if (!a) return NULL;
  npy_intp rows = PyArray_DIM(a, 0);
  double *res = alloc_doubles(rows * out);
  if (res) {
    const double *x = PyArray_DATA(a);
    const jn_nnm *n = self->nnm;
    Py_BEGIN_ALLOW_THREADS;
    for (npy_intp i = 0; i < rows; i++) {
      const double *xi = x + i * in;
      double *ri = res + i * out;
      switch (op) {
      case OP_EVAL: jn_nnm_eval(n, xi, ri); break;
      case OP_DEVIATION: *ri = jn_nnm_deviation(n, xi, NULL); break;
      case OP_RESIDUAL: jn_nnm_residual(n, xi, ri); break;
      case OP_RATE: jn_nnm_master_rate(n, xi, ri); break;
      default: jn_nnm_masters(n, xi, ri); break;
      }
    }
    Py_END_ALLOW_THREADS;
  }
  Py_DECREF(a);
  npy_intp d[2] = {rows, out};
  return jn_py_array_own(res, op == OP_DEVIATION ? 1 : 2, d, NPY_DOUBLE);
}

static PyObject *nnm_eval(jn_py_nnm *s, PyObject *a) { return nnm_apply(s, a, OP_EVAL); }
static PyObject *nnm_dev(jn_py_nnm *s, PyObject *a) { return nnm_apply(s, a, OP_DEVIATION); }
static PyObject *nnm_res(jn_py_nnm *s, PyObject *a) { return nnm_apply(s, a, OP_RESIDUAL); }
static PyObject *nnm_rate(jn_py_nnm *s, PyObject *a) { return nnm_apply(s, a, OP_RATE); }
static PyObject *nnm_mast(jn_py_nnm *s, PyObject *a) { return nnm_apply(s, a, OP_MASTERS); }

static PyMethodDef nnm_methods[] = {
    {"info", (PyCFunction)nnm_info, METH_NOARGS, "scalars of the series"},
    {"exps", (PyCFunction)nnm_exps, METH_NOARGS, "exponents, n_terms x 2 dim"},
    {"coef", (PyCFunction)nnm_coef, METH_NOARGS, "coefficients, 2 ndof x n_terms"},
    {"degrees", (PyCFunction)nnm_degrees, METH_NOARGS, "conditioning per degree"},
    {"evaluate", (PyCFunction)nnm_eval, METH_O, "rows of w -> rows of y"},
    {"deviation", (PyCFunction)nnm_dev, METH_O, "rows of y -> delta"},
    {"residual", (PyCFunction)nnm_res, METH_O, "rows of w -> invariance residual"},
    {"master_rate", (PyCFunction)nnm_rate, METH_O, "rows of w -> w'"},
    {"masters", (PyCFunction)nnm_mast, METH_O, "rows of y -> w"},
    {NULL, NULL, 0, NULL}};

PyTypeObject jn_py_nnm_type = JN_PY_TYPE(
    "CNNM", jn_py_nnm, nnm_dealloc, "a computed NNM series (immutable)", .tp_methods = nnm_methods);

/* ---- time-to-settle --------------------------------------------------------------------- */

static PyObject *opt_float(double v) {
  return isnan(v) ? Py_NewRef(Py_None) : PyFloat_FromDouble(v);
}

static PyObject *segments_list(const jn_settle *s, int ng) {
  PyObject *l = PyList_New(0);
  for (int i = 0; l && i < jn_settle_n_segments(s); i++) {
    const jn_settle_segment *g = jn_settle_segment_at(s, i);
    PyObject *x =
        Py_BuildValue("{s:d,s:N,s:N,s:d,s:N,s:d,s:O,s:d,s:d,s:d,s:l,s:i}", "t", g->t, "from",
                      jn_py_branch_long(g->from, g->from_bits, ng), "to",
                      jn_py_branch_long(g->to, g->to_bits, ng), "delta_after", g->delta_after,
                      "tau", opt_float(g->tau), "t_next", g->t_next, "next_is_switch",
                      g->next_is_switch ? Py_True : Py_False, "delta_before_next",
                      g->delta_before_next, "delta_max", g->delta_max, "amp_max", g->amp_max,
                      "n_samples", g->n_samples, "n_events", g->n_events);
    if (!x || PyList_Append(l, x) < 0) Py_CLEAR(l);
    Py_XDECREF(x);
  }
  return l;
}

PyObject *jn_py_settle(PyObject *self, PyObject *args, PyObject *kw) {
  (void)self;
  static char *kwlist[] = {"model",       "nnm",         "order",  "master",     "amp",
                           "tol",         "branch",      "refine", "t0",         "t_end",
                           "dt_out",      "rtol",        "atol",   "integrator", "max_steps",
                           "zeno_events", "zeno_window", "road",   "speed",      NULL};
  PyObject *model_o, *branch_o, *road_o = NULL;
  const char *integ;
  double speed = NAN;
  jn_settle_opts o;
  jn_settle_opts_default(&o);
  if (!PyArg_ParseTupleAndKeywords(args, kw, "OiiiddOidddddsdid|Od", kwlist, &model_o, &o.nnm,
                                   &o.order, &o.master, &o.amp, &o.tol, &branch_o, &o.refine,
                                   &o.sim.t0, &o.sim.t_end, &o.sim.dt_out, &o.sim.rtol, &o.sim.atol,
                                   &integ, &o.sim.max_steps, &o.sim.zeno_events, &o.sim.zeno_window,
                                   &road_o, &speed))
    return NULL;
  jn_py_model *pm = jn_py_model_check(model_o);
  if (!pm) return NULL;
  if (jn_integrator_from_name(integ, &o.sim.integrator) != JN_OK)
    return PyErr_Format(jn_py_input_error, "integrator %s: unknown", integ);
  int ng = jn_mech_n_guards(jn_model_mech(pm->model));
  jn_bits *bits = NULL; /* a start branch beyond the int form (jn_py_branch) */
  int wide;             /* beyond a long: jn_py_branch takes its bits */
  long b = PyLong_AsLongAndOverflow(branch_o, &wide);
  if (b == -1 && PyErr_Occurred()) return NULL;
  if (b == -1 && !wide) /* the lowest self-consistent branch */
    o.branch = -1;
  else if (jn_py_branch(branch_o, ng, &o.branch, &bits) < 0)
    return NULL;
  o.branch_bits = bits;
  int on_road = road_o && road_o != Py_None; /* a tuple, () for the model file's [road] */
  jn_py_inputs in;
  if (jn_py_inputs_get(on_road ? road_o : NULL, speed, NULL, &in) < 0) {
    free(bits);
    return NULL;
  }
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_settle *s = NULL;
  jn_mech *mech = NULL;
  jn_road *road = NULL;
  double *stops = NULL;
  PyObject *r = NULL;
  int status, nres = 0;
  jn_settle_residual *res = NULL;
  if (!ctx) {
    jn_py_inputs_free(&in);
    free(bits);
    return PyErr_NoMemory();
  }
  Py_BEGIN_ALLOW_THREADS;
  /* on a road (road=, or the model file's [road]) a copy of the model drives over it, with
   * its stop times over the run, as `jounce sweep --job settle --road` */
  status = on_road ? jn_py_drive(ctx, pm->model, &in, o.sim.t0, o.sim.t_end, &mech, &road, &stops,
                                 &o.sim.n_stop_times)
                   : JN_OK;
  o.sim.stop_times = stops;
  if (status == JN_OK)
    status =
        jn_settle_run(ctx, on_road ? mech : jn_model_mech(pm->model), &o, NULL, NULL, NULL, &s);
  if (status == JN_OK) {
    int cap = jn_nnm_table_n_visited(jn_settle_table(s));
    res = calloc((size_t)cap + 1, sizeof *res);
    status =
        res ? jn_settle_residuals(s, res, cap, &nres) : jn_fail(ctx, JN_ERR_NOMEM, "out of memory");
  }
  Py_END_ALLOW_THREADS;
  if (status != JN_OK) {
    jn_py_fail(ctx, status);
    goto cleanup;
  }
  PyObject *cons = PyList_New(0), *rl = PyList_New(0);
  for (int i = 0; cons && i < jn_settle_n_consistent(s); i++) {
    PyObject *v =
        jn_py_branch_long(jn_settle_consistent_branch(s, i), jn_settle_consistent_bits(s, i), ng);
    if (!v || PyList_Append(cons, v) < 0) Py_CLEAR(cons);
    Py_XDECREF(v);
  }
  for (int i = 0; rl && i < nres; i++) {
    PyObject *x = Py_BuildValue(
        "{s:N,s:d,s:d,s:d}", "branch", jn_py_branch_long(res[i].branch, res[i].bits, ng), "amp",
        res[i].amp, "residual", res[i].residual, "relative_residual", res[i].relative);
    if (!x || PyList_Append(rl, x) < 0) Py_CLEAR(rl);
    Py_XDECREF(x);
  }
  const jn_sim_stats *st = jn_settle_stats(s);
  jn_nnm_table *tab = jn_settle_table(s);
  r = Py_BuildValue("{s:N,s:N,s:d,s:i,s:N,s:N,s:O,s:l,s:l,s:d,s:i}", "consistent",
                    cons ? cons : Py_NewRef(Py_None), "initial_branch",
                    jn_py_branch_long(jn_settle_initial_branch(s), jn_settle_initial_bits(s), ng),
                    "t_end", jn_settle_t_end(s), "master", jn_nnm_table_master(tab), "segments",
                    segments_list(s, ng), "residuals", rl ? rl : Py_NewRef(Py_None), "reliable",
                    jn_settle_reliable(res, nres, o.tol) ? Py_True : Py_False, "steps", st->steps,
                    "events", st->events, "wall_time", st->wall_time, "nnms_computed",
                    jn_nnm_table_n_computed(tab));
  PyObject *w = r ? jn_py_warnings(jn_settle_sim(s)) : NULL;
  if (r && (!w || PyDict_SetItemString(r, "warnings", w) < 0)) Py_CLEAR(r);
  Py_XDECREF(w);
cleanup:
  free(res);
  free(bits);
  jn_settle_free(s);
  jn_mech_free(mech);
  jn_road_free(road);
  jn_dealloc(ctx, stops);
  jn_ctx_free(ctx);
  jn_py_inputs_free(&in);
  return r;
}
