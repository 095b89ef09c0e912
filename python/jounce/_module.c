/* The extension module jounce._jounce: module set-up, the exception types, the model object
 * (presets, model files and INI text through jn_model_load / jn_model_load_text, with the
 * `section.key=value` overrides applied by the library exactly as `jounce --set` applies them),
 * the lookup tables (presets, integrators) and small helpers. Arguments are checked here as
 * well as in the Python layer: the C entry points must not crash whatever they are given. */
#define JN_PY_MAIN
#include "_jounce.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

PyObject *jn_py_error, *jn_py_input_error, *jn_py_solver_error;

PyObject *jn_py_error_type(int status) {
  switch (status) {
  case JN_ERR_INPUT: return jn_py_input_error;
  case JN_ERR_SOLVER:
  case JN_ERR_ZENO:
  case JN_ERR_CALLBACK: return jn_py_solver_error;
  case JN_ERR_NOMEM: return PyExc_MemoryError;
  default: return jn_py_error;
  }
}

PyObject *jn_py_fail(const jn_ctx *ctx, int status) {
  const char *msg = ctx ? jn_ctx_errmsg(ctx) : "";
  PyErr_SetString(jn_py_error_type(status), msg && msg[0] ? msg : "out of memory");
  return NULL;
}

static void free_capsule(PyObject *cap) { free(PyCapsule_GetPointer(cap, "jounce.buffer")); }

PyObject *jn_py_array_own(void *data, int nd, const npy_intp *dims, int typenum) {
  PyObject *arr = NULL, *cap = NULL;
  if (!data) {
    PyErr_NoMemory();
    return NULL;
  }
  arr = PyArray_SimpleNewFromData(nd, (npy_intp *)dims, typenum, data);
  if (!arr) goto fail;
  cap = PyCapsule_New(data, "jounce.buffer", free_capsule);
  if (!cap) goto fail;
  if (PyArray_SetBaseObject((PyArrayObject *)arr, cap) < 0) { /* steals cap even on failure */
    Py_DECREF(arr);
    return NULL;
  }
  return arr;
fail:
  Py_XDECREF(arr);
  free(data);
  return NULL;
}

int jn_py_doubles(PyObject *seq, Py_ssize_t n, const char *what, double *out) {
  PyArrayObject *a = (PyArrayObject *)PyArray_FROMANY(seq, NPY_DOUBLE, 1, 1, NPY_ARRAY_CARRAY);
  if (!a) {
    PyErr_Clear();
    PyErr_Format(jn_py_input_error, "%s: expected a sequence of %zd numbers", what, n);
    return -1;
  }
  int rc = 0;
  if (PyArray_DIM(a, 0) != n) {
    PyErr_Format(jn_py_input_error, "%s: expected %zd numbers, got %zd", what, n,
                 (Py_ssize_t)PyArray_DIM(a, 0));
    rc = -1;
  } else {
    const double *d = PyArray_DATA(a);
    for (Py_ssize_t i = 0; i < n && rc == 0; i++) {
      if (!isfinite(d[i])) {
        PyErr_Format(jn_py_input_error, "%s: value %zd is not a finite number", what, i);
        rc = -1;
      }
      out[i] = d[i];
    }
  }
  Py_DECREF(a);
  return rc;
}

PyArrayObject *jn_py_rows(PyObject *arg, npy_intp cols, const char *what) {
  PyArrayObject *a = (PyArrayObject *)PyArray_FROMANY(arg, NPY_DOUBLE, 2, 2, NPY_ARRAY_CARRAY);
  if (!a) {
    PyErr_Clear();
    PyErr_Format(jn_py_input_error, "%s: expected a 2-D array of numbers with %zd columns", what,
                 (Py_ssize_t)cols);
    return NULL;
  }
  npy_intp n = PyArray_SIZE(a);
  const double *d = PyArray_DATA(a);
  int finite = 1;
  for (npy_intp i = 0; i < n && finite; i++)
    finite = isfinite(d[i]);
  if (PyArray_DIM(a, 1) != cols || !finite) {
    PyErr_Format(jn_py_input_error, "%s: expected %zd columns of finite numbers, got %zd columns",
                 what, (Py_ssize_t)cols, (Py_ssize_t)PyArray_DIM(a, 1));
    Py_DECREF(a);
    return NULL;
  }
  return a;
}

/* ---- the model object ------------------------------------------------------------------- */

static void model_dealloc(jn_py_model *self) {
  jn_model_free(self->model);
  jn_ctx_free(self->ctx);
  Py_XDECREF(self->states);
  Py_XDECREF(self->guards);
  Py_XDECREF(self->coords);
  Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyObject *str_tuple(int n, const char *const *names) {
  PyObject *t = PyTuple_New(n);
  for (int i = 0; t && i < n; i++) {
    PyObject *s = PyUnicode_FromString(names[i]);
    if (!s) {
      Py_DECREF(t);
      return NULL;
    }
    PyTuple_SET_ITEM(t, i, s);
  }
  return t;
}

/* The state and guard names come from the automaton, so that they are exactly the CSV
 * headers and guard names of the command line. */
static int model_describe(jn_py_model *self) {
  jn_system *sys = NULL;
  const jn_mech *m = jn_model_mech(self->model);
  int status = jn_mech_system(self->ctx, m, 0, &sys);
  if (status != JN_OK) {
    jn_py_fail(self->ctx, status);
    return -1;
  }
  const jn_system_desc *d = jn_system_get_desc(sys);
  self->n_states = d->n;
  self->n_guards = d->n_guards;
  self->ndof = jn_mech_ndof(m);
  self->states = str_tuple(d->n, d->names);
  self->guards = str_tuple(d->n_guards, d->guard_names);
  self->coords = PyTuple_New(self->ndof);
  for (int i = 0; self->coords && i < self->ndof; i++) {
    PyObject *s = PyUnicode_FromString(jn_mech_coord_name(m, i));
    if (!s) break;
    PyTuple_SET_ITEM(self->coords, i, s);
  }
  jn_system_free(sys);
  return self->states && self->guards && self->coords && !PyErr_Occurred() ? 0 : -1;
}

const char *jn_py_text(PyObject *o) {
  Py_ssize_t len;
  const char *s = PyUnicode_Check(o) ? PyUnicode_AsUTF8AndSize(o, &len) : NULL;
  if (s && strlen(s) == (size_t)len) return s;
  PyErr_Clear();
  return NULL;
}

int jn_py_branch(PyObject *o, int n_bits, int *branch, jn_bits **bits) {
  int overflow;
  long v = PyLong_AsLongAndOverflow(o, &overflow);
  *bits = NULL;
  *branch = -1;
  if (v == -1 && PyErr_Occurred()) return -1;
  if (!overflow && v >= 0 && v < 1L << JN_BRANCH_MAX_BITS) {
    *branch = (int)v;
    return 0;
  }
  PyObject *hex = PyNumber_ToBase(o, 16);
  const char *text = hex ? PyUnicode_AsUTF8(hex) : NULL;
  int status = -1;
  if (!text) goto cleanup;
  if (!(*bits = calloc((size_t)JN_BITS_WORDS(n_bits > 0 ? n_bits : 1), sizeof **bits))) {
    PyErr_NoMemory();
    goto cleanup;
  }
  if (jn_bits_parse(text, n_bits, *bits) != JN_OK) {
    PyErr_Format(jn_py_input_error,
                 "branch=%s: not a branch of this model (%d branch bits: bit j = guard j, then "
                 "two bits per stop or friction element)",
                 text, n_bits);
    free(*bits);
    *bits = NULL;
    goto cleanup;
  }
  status = 0;
cleanup:
  Py_XDECREF(hex);
  return status;
}

PyObject *jn_py_branch_long(int branch, const jn_bits *bits, int n_bits) {
  if (branch >= 0 || !bits) return PyLong_FromLong(branch);
  size_t len = (size_t)jn_bits_format(bits, n_bits, NULL, 0) + 1;
  char *text = malloc(len);
  if (!text) return PyErr_NoMemory();
  jn_bits_format(bits, n_bits, text, len);
  PyObject *v = PyLong_FromString(text, NULL, 0);
  free(text);
  return v;
}

/* load(name, text, source, sets, linearized): name is a preset or a path (text None), or
 * text is INI text named `source` in messages. */
static PyObject *py_load(PyObject *self, PyObject *args) {
  (void)self;
  PyObject *name_o, *text_o, *sets_o;
  const char *source;
  int linearized;
  if (!PyArg_ParseTuple(args, "OOsO!p", &name_o, &text_o, &source, &PyTuple_Type, &sets_o,
                        &linearized))
    return NULL;
  Py_ssize_t n_sets = PyTuple_GET_SIZE(sets_o);
  if (n_sets > 100000) return PyErr_Format(jn_py_input_error, "too many overrides");
  const char **sets = calloc((size_t)n_sets + 1, sizeof *sets);
  const char *name = NULL, *text = NULL;
  jn_py_model *m = NULL;
  if (!sets) return PyErr_NoMemory();
  for (Py_ssize_t i = 0; i < n_sets; i++)
    if (!(sets[i] = jn_py_text(PyTuple_GET_ITEM(sets_o, i)))) {
      PyErr_SetString(jn_py_input_error, "an override is not a string without NUL characters");
      goto fail;
    }
  if (name_o != Py_None && !(name = jn_py_text(name_o))) {
    PyErr_SetString(jn_py_input_error, "the model name is not a string without NUL characters");
    goto fail;
  }
  if (text_o != Py_None && !(text = jn_py_text(text_o))) {
    PyErr_SetString(jn_py_input_error, "the INI text contains a NUL character");
    goto fail;
  }
  if (!name == !text) {
    PyErr_SetString(jn_py_input_error, "give a model name or INI text");
    goto fail;
  }
  m = PyObject_New(jn_py_model, &jn_py_model_type);
  if (!m) goto fail;
  m->model = NULL;
  m->states = m->guards = m->coords = NULL;
  if (!(m->ctx = jn_ctx_create(NULL))) {
    PyErr_NoMemory();
    goto fail;
  }
  int status;
  unsigned flags = linearized ? JN_MODEL_LINEARIZED : 0;
  Py_BEGIN_ALLOW_THREADS;
  status = text ? jn_model_load_text(m->ctx, text, source, sets, (int)n_sets, flags, &m->model)
                : jn_model_load(m->ctx, name, sets, (int)n_sets, flags, &m->model);
  Py_END_ALLOW_THREADS;
  if (status != JN_OK) {
    jn_py_fail(m->ctx, status);
    goto fail;
  }
  if (model_describe(m) != 0) goto fail;
  free(sets);
  return (PyObject *)m;
fail:
  free(sets);
  Py_XDECREF(m);
  return NULL;
}

jn_py_model *jn_py_model_check(PyObject *obj) {
  if (!PyObject_TypeCheck(obj, &jn_py_model_type)) {
    PyErr_SetString(jn_py_input_error, "model: expected a jounce.Model");
    return NULL;
  }
  return (jn_py_model *)obj;
}

static PyObject *model_ini(jn_py_model *self, PyObject *unused) {
  (void)unused;
  char *buf = NULL;
  size_t size = 0;
  FILE *f = open_memstream(&buf, &size);
  if (!f) return PyErr_NoMemory();
  int status = jn_model_write_ini(self->model, f);
  if (fclose(f) != 0 && status == JN_OK) status = JN_ERR_IO;
  PyObject *r = status == JN_OK ? PyUnicode_DecodeUTF8(buf, (Py_ssize_t)size, "replace")
                                : PyErr_Format(jn_py_error, "the model could not be written");
  free(buf);
  return r;
}

/* The energy of every row of a (rows x 2 ndof) state array. */
static PyObject *model_energy(jn_py_model *self, PyObject *arg) {
  PyArrayObject *a = jn_py_rows(arg, 2 * self->ndof, "energy");
  if (!a) return NULL;
  npy_intp rows = PyArray_DIM(a, 0), cols = PyArray_DIM(a, 1);
  double *e = malloc((size_t)(rows ? rows : 1) * sizeof *e);
  if (e) {
    const double *y = PyArray_DATA(a);
    const jn_mech *m = jn_model_mech(self->model);
    Py_BEGIN_ALLOW_THREADS;
    for (npy_intp i = 0; i < rows; i++)
      e[i] = jn_mech_energy(m, y + i * cols);
    Py_END_ALLOW_THREADS;
  }
  Py_DECREF(a);
  return jn_py_array_own(e, 1, &rows, NPY_DOUBLE);
}

/* The quantity of state i: positions by the coordinate's unit, velocities by its rate. */
static jn_unit state_unit(const jn_py_model *self, int i) {
  if (i < self->ndof) return jn_model_coord_unit(self->model, i);
  if (i < 2 * self->ndof) return jn_unit_rate(jn_model_coord_unit(self->model, i - self->ndof));
  return JN_UNIT_NONE;
}

/* quantity(i, text, what): text as a value of state i, SI or with a suffix of its quantity,
 * the way the command line reads --ic and --amp; InputError worded as the command line's, with
 * `what` ("ic x1=5mm") where it names its option. */
static PyObject *model_quantity(jn_py_model *self, PyObject *args) {
  static const char *const kind[] = {"a plain number", "a length", "an angle", "a velocity",
                                     "an angular velocity"};
  int i;
  const char *text, *what;
  if (!PyArg_ParseTuple(args, "iss", &i, &text, &what)) return NULL;
  if (i < 0 || i >= self->n_states) return PyErr_Format(jn_py_input_error, "no state %d", i);
  jn_unit unit = state_unit(self, i);
  const char *name = PyUnicode_AsUTF8(PyTuple_GET_ITEM(self->states, i));
  double v;
  if (!name) return NULL;
  if (jn_parse_quantity_as(text, unit, &v) == JN_OK) return PyFloat_FromDouble(v);
  for (int u = JN_UNIT_LENGTH; u <= JN_UNIT_ANGULAR_VELOCITY; u++)
    if (u != (int)unit && jn_parse_quantity_as(text, (jn_unit)u, &v) == JN_OK)
      return PyErr_Format(jn_py_input_error, "%s: '%s' is %s, but %s is %s: give it in SI%s%s",
                          what, text, kind[u], name, kind[unit],
                          unit == JN_UNIT_NONE ? "" : " or with ", jn_unit_suffixes(unit));
  return PyErr_Format(jn_py_input_error, "%s: '%s' is not a finite number (%s: in SI%s%s)", what,
                      text, kind[unit], unit == JN_UNIT_NONE ? "" : " or with ",
                      jn_unit_suffixes(unit));
}

static PyObject *model_get(jn_py_model *self, void *which) {
  PyObject *r = NULL;
  switch ((int)(intptr_t)which) {
  case 0: r = self->states; break;
  case 1: r = self->guards; break;
  case 2: r = self->coords; break;
  case 3: return PyUnicode_FromString(jn_model_name(self->model));
  case 4: return PyUnicode_FromString(jn_model_type(self->model));
  default: break;
  }
  Py_XINCREF(r);
  return r;
}

static PyMethodDef model_methods[] = {
    {"ini", (PyCFunction)model_ini, METH_NOARGS, "the resolved model as INI text"},
    {"energy", (PyCFunction)model_energy, METH_O, "energy of each row of a state array"},
    {"quantity", (PyCFunction)model_quantity, METH_VARARGS, "a state's value from text"},
    {NULL, NULL, 0, NULL}};

static PyGetSetDef model_getset[] = {
    {"states", (getter)model_get, NULL, "state names", (void *)0},
    {"guards", (getter)model_get, NULL, "guard names", (void *)1},
    {"coords", (getter)model_get, NULL, "coordinate names", (void *)2},
    {"name", (getter)model_get, NULL, "preset name or path", (void *)3},
    {"type", (getter)model_get, NULL, "model type", (void *)4},
    {NULL, NULL, NULL, NULL, NULL}};

PyTypeObject jn_py_model_type =
    JN_PY_TYPE("CModel", jn_py_model, model_dealloc, "a loaded model (immutable)",
               .tp_methods = model_methods, .tp_getset = model_getset);

/* ---- tables and helpers ----------------------------------------------------------------- */

static PyObject *py_presets(PyObject *self, PyObject *unused) {
  (void)self, (void)unused;
  int n = jn_model_n_presets();
  PyObject *l = PyList_New(n);
  for (int i = 0; l && i < n; i++) {
    PyObject *t = Py_BuildValue("(ss)", jn_model_preset_name(i), jn_model_preset_summary(i));
    if (!t) {
      Py_DECREF(l);
      return NULL;
    }
    PyList_SET_ITEM(l, i, t);
  }
  return l;
}

static PyObject *py_integrators(PyObject *self, PyObject *unused) {
  (void)self, (void)unused;
  const char *names[JN_INT_COUNT];
  for (int i = 0; i < JN_INT_COUNT; i++)
    names[i] = jn_integrator_name((jn_integrator)i);
  return str_tuple(JN_INT_COUNT, names);
}

/* The number `parse` reads from a str, or None when it does not parse. */
static PyObject *parsed(PyObject *arg, int (*parse)(const char *, double *)) {
  const char *s = jn_py_text(arg);
  double v;
  if (!s || parse(s, &v) != JN_OK) Py_RETURN_NONE;
  return PyFloat_FromDouble(v);
}

/* A quantity as `--ic` reads it (SI, or with mm, cm, deg); None when it does not parse. */
static PyObject *py_parse_quantity(PyObject *self, PyObject *arg) {
  (void)self;
  return parsed(arg, jn_parse_quantity);
}

static int parse_length(const char *s, double *v) {
  return jn_parse_quantity_as(s, JN_UNIT_LENGTH, v);
}

/* A length as `--road sine:amplitude=A` reads it (m, mm, cm); None otherwise. */
static PyObject *py_parse_length(PyObject *self, PyObject *arg) {
  (void)self;
  return parsed(arg, parse_length);
}

/* A speed as `--speed` reads it (m/s, another velocity unit, or kmh); None otherwise. */
static PyObject *py_parse_speed(PyObject *self, PyObject *arg) {
  (void)self;
  return parsed(arg, jn_parse_speed);
}

static PyObject *py_defaults(PyObject *self, PyObject *unused) {
  (void)self, (void)unused;
  jn_sim_opts o;
  jn_sim_opts_default(&o);
  return Py_BuildValue("{s:d,s:d,s:d,s:d,s:s,s:l,s:i,s:d,s:d}", "t0", o.t0, "rtol", o.rtol, "atol",
                       o.atol, "dt_out", o.dt_out, "integrator", jn_integrator_name(o.integrator),
                       "max_steps", o.max_steps, "zeno_events", o.zeno_events, "zeno_window",
                       o.zeno_window, "h_fixed", o.h_fixed);
}

static PyMethodDef module_methods[] = {
    {"load", py_load, METH_VARARGS, "load(name, text, source, sets, linearized) -> CModel"},
    {"presets", py_presets, METH_NOARGS, "[(name, summary)] of the built-in presets"},
    {"integrators", py_integrators, METH_NOARGS, "the integrator names"},
    {"parse_quantity", py_parse_quantity, METH_O, "a number with mm/cm/deg, or None"},
    {"parse_speed", py_parse_speed, METH_O, "a speed in m/s or with kmh, or None"},
    {"parse_length", py_parse_length, METH_O, "a length in m or with mm, cm, or None"},
    {"sim_defaults", py_defaults, METH_NOARGS, "the simulator's default options"},
    JN_PY_KW_METHOD("runner", jn_py_runner_create,
                    "a simulator for one model and one set of options"),
    JN_PY_KW_METHOD("simulate", jn_py_simulate, "one run on a runner (see jounce.simulate)"),
    JN_PY_KW_METHOD("modes", jn_py_modes, "linear modes"),
    JN_PY_KW_METHOD("nnm", jn_py_nnm_create, "a nonlinear normal mode"),
    JN_PY_KW_METHOD("settle", jn_py_settle, "the time-to-settle analysis"),
    JN_PY_KW_METHOD("ride", jn_py_ride, "ride comfort and road holding on a road"),
    JN_PY_KW_METHOD("frc", jn_py_frc, "a frequency-response curve"),
    JN_PY_KW_METHOD("figures", jn_py_figures,
                    "one case of the sweep jobs transmissibility, skeleton and nnm"),
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module_def = {PyModuleDef_HEAD_INIT,
                                        "jounce._jounce",
                                        "C core of the jounce package (use the jounce package).",
                                        -1,
                                        module_methods,
                                        NULL,
                                        NULL,
                                        NULL,
                                        NULL};

PyMODINIT_FUNC PyInit__jounce(void) {
  import_array();
  if (PyType_Ready(&jn_py_model_type) < 0 || PyType_Ready(&jn_py_nnm_type) < 0 ||
      PyType_Ready(&jn_py_runner_type) < 0)
    return NULL;
  PyObject *m = PyModule_Create(&module_def);
  if (!m) return NULL;
  jn_py_error = PyErr_NewExceptionWithDoc("jounce.Error", "any failure of jounce", NULL, NULL);
  /* InputError is also a ValueError and a TypeError, so the usual Python idioms catch it */
  PyObject *ib =
      jn_py_error ? PyTuple_Pack(3, jn_py_error, PyExc_ValueError, PyExc_TypeError) : NULL;
  PyObject *sb = jn_py_error ? PyTuple_Pack(2, jn_py_error, PyExc_RuntimeError) : NULL;
  jn_py_input_error =
      ib ? PyErr_NewExceptionWithDoc("jounce.InputError", "bad input (the command line's exit 2)",
                                     ib, NULL)
         : NULL;
  jn_py_solver_error =
      sb ? PyErr_NewExceptionWithDoc("jounce.SolverError",
                                     "the integrator failed or chattered (exit 3)", sb, NULL)
         : NULL;
  Py_XDECREF(ib);
  Py_XDECREF(sb);
  if (!jn_py_input_error || !jn_py_solver_error ||
      PyModule_AddObject(m, "Error", Py_NewRef(jn_py_error)) < 0 ||
      PyModule_AddObject(m, "InputError", Py_NewRef(jn_py_input_error)) < 0 ||
      PyModule_AddObject(m, "SolverError", Py_NewRef(jn_py_solver_error)) < 0 ||
      PyModule_AddStringConstant(m, "version", jn_version()) < 0 ||
      PyModule_AddObject(m, "CModel", Py_NewRef((PyObject *)&jn_py_model_type)) < 0 ||
      PyModule_AddObject(m, "CNNM", Py_NewRef((PyObject *)&jn_py_nnm_type)) < 0) {
    Py_DECREF(m);
    return NULL;
  }
  return m;
}
