/* Output quantities of the mechanical form at an output point, for library users and the
 * CLI's --outputs: the accelerations of the coordinates, every element's deflection U,
 * relative velocity V and force F, the total load (static + dynamic) of every tyre (an
 * element on the road, or a unilateral contact), the road height under every road element,
 * and the kind of the point (on the output grid, or at a switch). Deflections and rates are
 * measured from the road under an element, as the flow measures them, and the accelerations
 * are the flow's in the branch given, so an output row is the model's own state of stress. */
#ifndef JOUNCE_OUTPUTS_H
#define JOUNCE_OUTPUTS_H

#include "jounce/mech.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Standard gravity, m/s^2: the default acceleration of the static loads. */
#define JN_GRAVITY 9.81

typedef struct jn_outputs jn_outputs;

/* The quantities named in `list`, comma-separated, in that order (NULL or "" for none):
 *   NAME_ddot           acceleration of coordinate NAME (m/s^2 or rad/s^2)
 *   U_EL, V_EL, F_EL    deflection (m), relative velocity (m/s), force (N, tension positive:
 *                       U > 0 stretches the element) of element EL
 *   load_EL             total load of tyre EL, N, compression positive: the static load minus
 *                       the element force; <= 0 means the wheel is off the road (a unilateral
 *                       tyre carries exactly 0 while lifted)
 *   r_EL                road height under road element EL, m
 *   kind                0 on the output grid, 1 at a switch (the CLI writes grid / switch)
 * and the groups `accel` (every _ddot), `U`, `V`, `F` (every element), `load` (every tyre),
 * `road` (every r_), `all` (all of it, and kind). The static loads solve the linear statics
 * B^T diag(k1) B x = -M g with `gravity` (ndof accelerations, m/s^2, downward; NULL: JN_GRAVITY
 * on every coordinate; jn_model_gravity gives 0 on the angles), except that a unilateral
 * contact's is its preload. An unknown name is JN_ERR_INPUT with a message naming it and what
 * is allowed; a model whose linear statics are singular has no loads (JN_ERR_INPUT when one is
 * asked for). `m` (and its road) must outlive the object. */
JN_API int jn_outputs_create(jn_ctx *ctx, const jn_mech *m, const char *list, const double *gravity,
                             jn_outputs **out);
JN_API void jn_outputs_free(jn_outputs *o);
JN_API int jn_outputs_n(const jn_outputs *o);
/* The name of quantity i, as the CSV column (kind is "kind"). */
JN_API const char *jn_outputs_name(const jn_outputs *o, int i);
/* Non-zero when quantity i is the kind (its value is 0 or 1). */
JN_API int jn_outputs_is_kind(const jn_outputs *o, int i);
/* The static load of element e, N (compression positive; 0 for an element that is not a
 * tyre, or when no load was asked for and the statics were not solved). */
JN_API double jn_outputs_static_load(const jn_outputs *o, int e);

/* Every quantity at time t, state y (2 ndof values) in branch `bits` (JN_BITS_WORDS(guards)
 * words; for an int branch b, a jn_bits holding b), at a point of `kind` (JN_OUT_GRID or
 * JN_OUT_EVENT), into vals (jn_outputs_n values). Not thread-safe on one object (it keeps its
 * scratch); one object per thread. */
JN_API void jn_outputs_eval(jn_outputs *o, double t, const double *y, const jn_bits *bits, int kind,
                            double *vals);

#ifdef __cplusplus
}
#endif
#endif
