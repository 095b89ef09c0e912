/* The constrained-flow layer of the mechanical form (models/constraint.c), private to the
 * library: the one place that solves for the forces of the constraints active in a branch,
 * whatever law made them active. A constraint keeps one row of an element at rest at the
 * acceleration level: its own deflection row B_e (a rigid stop held: U fixed; a dry-friction
 * element stuck: V = 0; models/hybrid.c) or its reference row R_e (an on-off semi-active
 * damper sliding on its switching surface: W = 0; models/slide.c). Its force is always carried
 * by the element itself, a multiplier f acting as a -= M^-1 B_e^T f, so that k active
 * constraints have the k x k matrix A_ij = C_i M^-1 B_j^T (C_i the kept row), solved together
 * (core/dense.c, a redundant constraint dropped), and the same A gives the impulses of impacts
 * and sticking and the projector P = I - M^-1 B^T A^-1 C that the constrained flow's Jacobian
 * is the smooth one's image under. Which constraints are active, and whether their forces are
 * admissible, is the laws' business (models/impact.c, friction.c, slide.c). */
#ifndef JOUNCE_MODELS_CONSTRAINT_H
#define JOUNCE_MODELS_CONSTRAINT_H

#include "models/kernel.h"

/* What a constraint keeps: element e's own row (on = JN_CONS_OWN) or its reference row
 * (JN_CONS_REF, auxiliary row 1), which must lie on the element's own coordinates. */
enum { JN_CONS_OWN = 0, JN_CONS_REF = 1 };
typedef struct {
  int e, on;
} jn_cons;

/* The kept row of constraint c times x (a rate for velocities, its derivative for
 * accelerations). */
double jn_cons_dot(const jn_mech *m, const jn_cons *c, const double *x);
/* x += f M^-1 B_e^T: element e's force f (with the sign that pulls x back) on x. */
void jn_cons_push(const jn_mech *m, int e, double f, double *x);
/* A_ij = C_i M^-1 B_j^T of the k constraints, row-major k x k. */
void jn_cons_matrix(const jn_mech *m, const jn_cons *c, int k, double *A);
/* The forces f (k values) that bring every kept row to its target: x -= M^-1 B^T f with
 * C_i x = target_i afterwards (target NULL: every target 0), x accelerations, velocities or
 * positions (the impulses and the placing of a jump are the same solve). A: k x k scratch. */
void jn_cons_correct(const jn_mech *m, const jn_cons *c, int k, double *x, const double *target,
                     double *f, double *A);
/* The projector on Jacobian rows: R (rows of the acceleration block of the coordinates
 * touched, row tpos[i] for coordinate i, ns columns, row-major) becomes P R, that is
 * R - M^-1 B^T A^-1 C R. Every coordinate of the constraints' rows must have a row (tpos >= 0).
 * W: k x ns scratch, A: k x k. */
void jn_cons_project_rows(const jn_mech *m, const jn_cons *c, int k, const int *tpos, int ns,
                          double *R, double *W, double *A);

#endif
