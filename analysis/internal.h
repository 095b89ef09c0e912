/* Private helpers shared by the analysis/ modules: what a branch mask means for each element
 * of the mechanical form. */
#ifndef JOUNCE_ANALYSIS_INTERNAL_H
#define JOUNCE_ANALYSIS_INTERNAL_H

#include "jounce/mech.h"

/* Per element: rebound[e] = the damper's branch bit (0 for a smooth damper), lifted[e] = 1
 * where the element's unilateral contact is lifted in `branch` (either array may be NULL).
 * Returns the number of lifted elements: the origin is no equilibrium of such a branch. */
static inline int jn_an_branch_bits(const jn_mech *m, int branch, int *rebound, int *lifted) {
  int ne = jn_mech_n_elements(m), nl = 0;
  for (int e = 0; e < ne; e++) {
    if (rebound) rebound[e] = 0;
    if (lifted) lifted[e] = 0;
  }
  for (int j = 0; j < jn_mech_n_guards(m); j++) {
    int e = jn_mech_guard_element(m, j), bit = (branch >> j) & 1;
    if (jn_mech_guard_is_contact(m, j)) {
      if (lifted) lifted[e] = bit;
      nl += bit;
    } else if (rebound) {
      rebound[e] = bit;
    }
  }
  return nl;
}

#endif
