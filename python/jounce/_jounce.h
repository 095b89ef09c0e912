/* What the three C files of the extension module jounce._jounce share: the exception types,
 * the model object (a loaded jn_model with the context it was loaded in, immutable once made,
 * so any number of threads may run it at once), and the helpers that turn a library status
 * into a Python exception and C buffers into NumPy arrays. Only the headers of include/jounce/ are
 * used: the module links against the shared library's public API and nothing else. */
#ifndef JOUNCE_PY_JOUNCE_H
#define JOUNCE_PY_JOUNCE_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#ifndef JN_PY_MAIN
#define NO_IMPORT_ARRAY
#endif
#define PY_ARRAY_UNIQUE_SYMBOL jn_py_array_api
#include <numpy/arrayobject.h>

#include "jounce/jounce.h"

/* The extension's object types: made in C only, immutable, freed by `dealloc`; the fields
 * after DOC (.tp_methods, .tp_getset) are the type's own. */
/* clang-format off */
#define JN_PY_TYPE(NAME, STRUCT, DEALLOC, DOC, ...)                                                \
  {PyVarObject_HEAD_INIT(NULL, 0) .tp_name = "jounce._jounce." NAME,                              \
   .tp_basicsize = sizeof(STRUCT), .tp_dealloc = (destructor)(DEALLOC),                           \
   .tp_flags = Py_TPFLAGS_DEFAULT, .tp_doc = DOC, __VA_ARGS__}
/* clang-format on */
/* A method table entry of a function taking (self, args, kwargs): the cast CPython documents
 * for METH_KEYWORDS, written once. */
#define JN_PY_KW_METHOD(NAME, FN, DOC)                                                             \
  { NAME, (PyCFunction)(void (*)(void))(FN), METH_VARARGS | METH_KEYWORDS, DOC }

/* jounce.Error and its subclasses, created at import (module state would buy nothing: the
 * module cannot be imported twice into one interpreter with different types). */
extern PyObject *jn_py_error, *jn_py_input_error, *jn_py_solver_error;

/* Sets the Python exception for a failed library call (status < 0, message in ctx) and
 * returns NULL: JN_ERR_INPUT -> InputError, solver failures and chattering -> SolverError,
 * JN_ERR_NOMEM -> MemoryError, the rest -> jounce.Error. */
PyObject *jn_py_fail(const jn_ctx *ctx, int status);
/* The exception type for a status (borrowed). */
PyObject *jn_py_error_type(int status);
/* The UTF-8 text of `o` when it is a str without NUL characters (a C string says the same),
 * else NULL with no Python error set: the caller names what was wrong. */
const char *jn_py_text(PyObject *o);
/* A branch given from Python (an int >= 0 of any width, checked by _check.branch): below 2^30
 * the int form (*branch, *bits NULL); beyond, *bits (n_bits branch bits: guards, then two per
 * stop or friction; free() it) and *branch -1. -1 with InputError set where it is no branch
 * of the model. */
int jn_py_branch(PyObject *o, int n_bits, int *branch, jn_bits **bits);
/* A branch for Python: its int form `branch` where it is one (>= 0) or there are no bits (-1:
 * none), else the Python int of its n_bits bits (beyond 2^30). */
PyObject *jn_py_branch_long(int branch, const jn_bits *bits, int n_bits);

typedef struct {
  PyObject_HEAD jn_ctx *ctx; /* the context the model was loaded in (its mech refers to it) */
  jn_model *model;
  int n_states, n_guards, ndof;
  PyObject *states, *guards, *coords; /* tuples of str */
} jn_py_model;

extern PyTypeObject jn_py_model_type;
/* The model object of `obj`, or NULL with a TypeError set. */
jn_py_model *jn_py_model_check(PyObject *obj);

/* A 1-D or 2-D NumPy array that owns `data` (malloc'd; freed with the array). On failure
 * `data` is freed and NULL returned with the exception set. */
PyObject *jn_py_array_own(void *data, int nd, const npy_intp *dims, int typenum);
/* A C double array from a sequence of n numbers (a NumPy array or anything float() takes);
 * NULL with InputError naming `what` when the length or a value is wrong. */
int jn_py_doubles(PyObject *seq, Py_ssize_t n, const char *what, double *out);

/* A C-contiguous 2-D double array of `cols` finite columns from any array-like; NULL with
 * InputError naming `what` otherwise. */
PyArrayObject *jn_py_rows(PyObject *arg, npy_intp cols, const char *what);

/* The run's warnings (jn_sim_warning) as a new list of str; NULL with the exception set. */
PyObject *jn_py_warnings(const jn_sim *sim);

/* What drives a run (road=, speed=, force=): the road specs (none: the model file's [road]),
 * the speed (NAN: the file's) and the force specs, borrowed UTF-8 of the caller's tuples. */
typedef struct {
  const char **road, **force;
  int n_road, n_force;
  double speed;
} jn_py_inputs;
/* The specs of a tuple of str (NULL: none), the array freed by the caller; -1 with InputError
 * naming `what` otherwise. */
int jn_py_strings(PyObject *tuple, const char *what, const char ***out, Py_ssize_t *n);
/* The inputs from the tuples (either may be NULL) and the speed; -1 with InputError. */
int jn_py_inputs_get(PyObject *road_o, double speed, PyObject *force_o, jn_py_inputs *in);
void jn_py_inputs_free(jn_py_inputs *in);
/* A copy of the model's mechanical form for one run in ctx (the caller frees *mech, *road and
 * *stops, jn_dealloc), under the forces and on the road of jn_model_road with its stop times
 * over (t0, t1); no road: *road NULL, no stop times. Messages name road, speed and force where
 * the command line's name --road, --speed and --force. */
int jn_py_drive(jn_ctx *ctx, const jn_model *model, const jn_py_inputs *in, double t0, double t1,
                jn_mech **mech, jn_road **road, double **stops, long *n_stops);

/* Defined in _sim.c, _analysis.c, _forced.c and _figures.c, registered by the module. */
PyObject *jn_py_simulate(PyObject *self, PyObject *args, PyObject *kw);
PyObject *jn_py_runner_create(PyObject *self, PyObject *args, PyObject *kw);
extern PyTypeObject jn_py_runner_type;
PyObject *jn_py_modes(PyObject *self, PyObject *args, PyObject *kw);
PyObject *jn_py_settle(PyObject *self, PyObject *args, PyObject *kw);
PyObject *jn_py_ride(PyObject *self, PyObject *args, PyObject *kw);
PyObject *jn_py_frc(PyObject *self, PyObject *args, PyObject *kw);
PyObject *jn_py_figures(PyObject *self, PyObject *args, PyObject *kw);
PyObject *jn_py_nnm_create(PyObject *self, PyObject *args, PyObject *kw);
extern PyTypeObject jn_py_nnm_type;

#endif
