/* jounce._jounce.figures: one case of the sweep jobs that reduce an analysis to a few scalars
 * without a simulation of the model's own (transmissibility, skeleton, nnm), by the library's
 * jounce/figures.h functions that `jounce sweep`'s jobs call too, so the binding's columns are
 * the command line's numbers. The arguments arrive checked by the Python layer (_sweep.py);
 * the library runs with the GIL released. */
#include "_jounce.h"

#include <stdlib.h>
#include <string.h>

#include "jounce/figures.h"

/* figures(model, job, nnm, amp, branch, order, integrator, rtol, atol) -> dict (branch: the nnm
 * job's, an int of any width as jn_py_branch reads it; the other two jobs have none and ignore
 * it):
 * transmissibility: peak, peak_hz (arrays, one value per coordinate); skeleton: f_linear_hz,
 * f_hz, relative_shift, floquet_max, n_unstable; nnm: frequency_hz, zeta, master (the
 * coordinate's index), residual, drift, max_delta. */
PyObject *jn_py_figures(PyObject *self, PyObject *args, PyObject *kw) {
  (void)self;
  static char *kwlist[] = {"model", "job",        "nnm",  "amp",  "branch",
                           "order", "integrator", "rtol", "atol", NULL};
  PyObject *model_o, *branch_o;
  const char *job, *integ;
  int nnm, branch = 0, order;
  double amp, rtol, atol;
  if (!PyArg_ParseTupleAndKeywords(args, kw, "OsidOisdd", kwlist, &model_o, &job, &nnm, &amp,
                                   &branch_o, &order, &integ, &rtol, &atol))
    return NULL;
  jn_py_model *pm = jn_py_model_check(model_o);
  if (!pm) return NULL;
  jn_integrator in;
  if (jn_integrator_from_name(integ, &in) != JN_OK)
    return PyErr_Format(jn_py_input_error, "integrator %s: unknown", integ);
  int kind = !strcmp(job, "transmissibility") ? 0
             : !strcmp(job, "skeleton")       ? 1
             : !strcmp(job, "nnm")            ? 2
                                              : -1;
  /* the Python layer's checks, again, where C could crash or run for ever */
  if (kind < 0 || nnm < 1 || nnm > 2 * pm->ndof || order < 1 || order > JN_NNM_MAX_ORDER)
    return PyErr_Format(jn_py_input_error, "figures: arguments out of range");
  const jn_mech *m = jn_model_mech(pm->model);
  jn_bits *bits = NULL; /* the nnm job's branch beyond the int form (jn_py_branch) */
  if (kind == 2 && jn_py_branch(branch_o, jn_mech_hybrid_n_bits(m), &branch, &bits) < 0)
    return NULL;
  int n = pm->ndof, status = JN_OK;
  double *peak = calloc(2 * (size_t)n, sizeof *peak);
  jn_ctx *ctx = jn_ctx_create(NULL);
  jn_fig_skeleton sk;
  jn_fig_nnm nn;
  PyObject *r = NULL;
  if (!peak || !ctx) {
    PyErr_NoMemory();
    goto cleanup;
  }
  Py_BEGIN_ALLOW_THREADS;
  if (kind == 0)
    status = jn_fig_transmissibility(ctx, m, peak, peak + n);
  else if (kind == 1)
    status = jn_fig_skeleton_at(ctx, m, nnm, amp, in, rtol, atol, &sk);
  else
    status = bits ? jn_fig_nnm_at_bits(ctx, m, bits, nnm, order, amp, &nn)
                  : jn_fig_nnm_at(ctx, m, branch, nnm, order, amp, &nn);
  Py_END_ALLOW_THREADS;
  if (status != JN_OK) {
    jn_py_fail(ctx, status);
    goto cleanup;
  }
  if (kind == 0) {
    npy_intp dim = n;
    double *hz = malloc((size_t)n * sizeof *hz);
    if (hz) memcpy(hz, peak + n, (size_t)n * sizeof *hz);
    PyObject *hz_o = jn_py_array_own(hz, 1, &dim, NPY_DOUBLE);
    PyObject *peak_o = hz_o ? jn_py_array_own(peak, 1, &dim, NPY_DOUBLE) : NULL;
    if (hz_o) peak = NULL; /* the array owns it, or freed it */
    r = peak_o ? Py_BuildValue("{s:N,s:N}", "peak", peak_o, "peak_hz", hz_o) : NULL;
    if (!peak_o) Py_XDECREF(hz_o);
  } else if (kind == 1) {
    r = Py_BuildValue("{s:d,s:d,s:d,s:d,s:i}", "f_linear_hz", sk.f_linear_hz, "f_hz", sk.f_hz,
                      "relative_shift", sk.relative_shift, "floquet_max", sk.floquet_max,
                      "n_unstable", sk.n_unstable);
  } else {
    r = Py_BuildValue("{s:d,s:d,s:i,s:d,s:d,s:d}", "frequency_hz", nn.frequency_hz, "zeta", nn.zeta,
                      "master", nn.master, "residual", nn.residual, "drift", nn.drift, "max_delta",
                      nn.max_delta);
  }
cleanup:
  free(bits);
  free(peak);
  jn_ctx_free(ctx);
  return r;
}
