/* The constrained-flow layer (models/constraint.h): the matrix A = C M^-1 B^T of the active
 * constraints, the forces that keep their rows where they must be (accelerations, impulses on
 * the velocities, the placing of positions), and the projector applied to Jacobian rows. The
 * mass matrix is diagonal, so every product with M^-1 is a sum over shared coordinates; the
 * solve is core/dense.c's, with a redundant constraint (two held on the same motion) carrying
 * no force of its own. */
#include "models/constraint.h"

#include <math.h>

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

static int root(int *up, int a) {
  while (up[a] != a)
    a = up[a] = up[up[a]];
  return a;
}

/* Solves A f = f for the k constraints group by group, where they fall into groups whose rows
 * share no coordinate (decoupled copies, held elements far apart): A is block diagonal in
 * them, and each block, solved alone with the whole matrix's negligible pivot, gives the whole
 * solve's f bit for bit (elimination with partial pivoting never mixes rows of two blocks and
 * keeps each block's order), in O(sum of the blocks' sizes^3) instead of O(k^3). Returns 0
 * when there is one group, or no room for the grouping: the caller solves A whole. */
static int solve_grouped(const jn_mech *m, const jn_cons *c, int k, double *f, double *A) {
  size_t len =
      (size_t)k * (sizeof(jn_cons) + sizeof(double) + 3 * sizeof(int)) + (size_t)m->n * sizeof(int);
  double *buf = k > 1 ? jn_alloc(m->ctx, len) : NULL;
  if (!buf) return 0;
  double *sf = buf;
  jn_cons *sc = (jn_cons *)(sf + k);
  int *up = (int *)(sc + k), *start = up + k, *order = start + k, *owner = order + k, ng = 0;
  for (int i = 0; i < m->n; i++)
    owner[i] = -1;
  for (int a = 0; a < k; a++) {
    up[a] = a;
    for (int p = m->row[c[a].e]; p < m->row[c[a].e + 1]; p++) {
      int *o = &owner[m->col[p]];
      if (*o < 0) {
        *o = a;
        continue;
      }
      int ra = root(up, a), rb = root(up, *o); /* the smaller index is the root */
      if (ra != rb) up[ra > rb ? ra : rb] = ra < rb ? ra : rb;
    }
  }
  /* the groups in the order of their first member, each in the constraints' order */
  for (int a = 0; a < k; a++)
    start[a] = 0;
  for (int a = 0; a < k; a++)
    start[root(up, a)]++;
  for (int a = 0, at = 0; a < k; a++) {
    int count = start[a];
    start[a] = at, at += count, ng += count > 0;
  }
  if (ng > 1) {
    for (int a = 0; a < k; a++)
      order[start[root(up, a)]++] = a; /* start[r] now ends group r */
    double amax = 0.0, *blk = A;
    for (int r = 0, lo = 0; r < k; r++) { /* the blocks, one after another in A */
      if (root(up, r) != r) continue;
      int kg = start[r] - lo;
      for (int i = 0; i < kg; i++)
        sc[i] = c[order[lo + i]];
      jn_cons_matrix(m, sc, kg, blk);
      amax = fmax(amax, jn_dense_amax(blk, kg));
      blk += (size_t)kg * kg, lo = start[r];
    }
    blk = A;
    for (int r = 0, lo = 0; r < k; r++) {
      if (root(up, r) != r) continue;
      int kg = start[r] - lo;
      for (int i = 0; i < kg; i++)
        sf[i] = f[order[lo + i]];
      jn_dense_solve_at(blk, JN_DENSE_ROW_MAJOR, kg, sf, 1, JN_DENSE_TOL * amax, JN_DENSE_DROP);
      for (int i = 0; i < kg; i++)
        f[order[lo + i]] = sf[i];
      blk += (size_t)kg * kg, lo = start[r];
    }
  }
  jn_dealloc(m->ctx, buf);
  return ng > 1;
}

void jn_cons_correct(const jn_mech *m, const jn_cons *c, int k, double *x, const double *target,
                     double *f, double *A) {
  if (k == 0) return;
  for (int a = 0; a < k; a++)
    f[a] = jn_cons_dot(m, &c[a], x) - (target ? target[a] : 0.0);
  if (!solve_grouped(m, c, k, f, A)) {
    jn_cons_matrix(m, c, k, A);
    jn_dense_solve(A, JN_DENSE_ROW_MAJOR, k, f, 1, JN_DENSE_TOL, JN_DENSE_DROP);
  }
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
