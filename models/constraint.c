/* The constrained-flow layer (models/constraint.h): the matrix A = C M^-1 B^T of the active
 * constraints, the forces that keep their rows where they must be (accelerations, impulses on
 * the velocities, the placing of positions), and the projector applied to Jacobian rows. The
 * mass matrix is diagonal, so every product with M^-1 is a sum over shared coordinates; the
 * solve is core/dense.c's, with a redundant constraint (two held on the same motion) carrying
 * no force of its own. */
#include "models/constraint.h"

#include "core/dense.h"

/* The kept row of c: its coordinates, coefficients and length. */
static int kept_row(const jn_mech *m, const jn_cons *c, const int **col, const double **val) {
  if (c->on == JN_CONS_OWN) {
    *col = m->col + m->row[c->e];
    *val = m->val + m->row[c->e];
    return m->row[c->e + 1] - m->row[c->e];
  }
  int r = m->xfirst[c->e];
  *col = m->xcol + m->xptr[r];
  *val = m->xval + m->xptr[r];
  return m->xptr[r + 1] - m->xptr[r];
}

double jn_cons_dot(const jn_mech *m, const jn_cons *c, const double *x) {
  return c->on == JN_CONS_OWN ? jn_kernel_row_dot(m, c->e, x) : jn_kernel_ref_dot(m, c->e, x);
}

void jn_cons_push(const jn_mech *m, int e, double f, double *x) {
  for (int p = m->row[e]; p < m->row[e + 1]; p++)
    x[m->col[p]] += m->val[p] * f / m->mass[m->col[p]];
}

void jn_cons_matrix(const jn_mech *m, const jn_cons *c, int k, double *A) {
  for (int a = 0; a < k; a++) {
    const int *cc;
    const double *cv;
    int nc = kept_row(m, &c[a], &cc, &cv);
    for (int b = 0; b < k; b++) {
      int eb = c[b].e;
      double s = 0.0;
      for (int p = 0; p < nc; p++)
        for (int q = m->row[eb]; q < m->row[eb + 1]; q++)
          if (cc[p] == m->col[q]) s += cv[p] * m->val[q] / m->mass[cc[p]];
      A[a * k + b] = s;
    }
  }
}

void jn_cons_correct(const jn_mech *m, const jn_cons *c, int k, double *x, const double *target,
                     double *f, double *A) {
  if (k == 0) return;
  jn_cons_matrix(m, c, k, A);
  for (int a = 0; a < k; a++)
    f[a] = jn_cons_dot(m, &c[a], x) - (target ? target[a] : 0.0);
  jn_dense_solve(A, JN_DENSE_ROW_MAJOR, k, f, 1, JN_DENSE_TOL, JN_DENSE_DROP);
  for (int a = 0; a < k; a++)
    jn_cons_push(m, c[a].e, -f[a], x);
}

void jn_cons_project_rows(const jn_mech *m, const jn_cons *c, int k, const int *tpos, int ns,
                          double *R, double *W, double *A) {
  if (k == 0) return;
  for (int a = 0; a < k; a++) {
    const int *cc;
    const double *cv;
    int nc = kept_row(m, &c[a], &cc, &cv);
    for (int col = 0; col < ns; col++) {
      double w = 0.0;
      for (int p = 0; p < nc; p++)
        w += cv[p] * R[(size_t)tpos[cc[p]] * ns + col];
      W[(size_t)a * ns + col] = w;
    }
  }
  jn_cons_matrix(m, c, k, A);
  jn_dense_solve(A, JN_DENSE_ROW_MAJOR, k, W, ns, JN_DENSE_TOL, JN_DENSE_DROP);
  for (int a = 0; a < k; a++) {
    int e = c[a].e;
    for (int p = m->row[e]; p < m->row[e + 1]; p++) {
      int r = tpos[m->col[p]];
      double g = m->val[p] / m->mass[m->col[p]];
      for (int col = 0; col < ns; col++)
        R[(size_t)r * ns + col] -= g * W[(size_t)a * ns + col];
    }
  }
}
