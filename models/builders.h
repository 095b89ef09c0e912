/* The model types: each reads its keys from a jn_kv (marking what it used, so that
 * anything left over is an unknown key) and builds the mechanical form. */
#ifndef JOUNCE_MODELS_BUILDERS_H
#define JOUNCE_MODELS_BUILDERS_H

#include "models/kv.h"

typedef struct {
  const char *type;
  int (*build)(jn_kv *kv, jn_mech **out);
  const char *(*known)(const char *section); /* allowed keys of a section, NULL if unknown */
  jn_unit (*coord_unit)(int i);              /* NULL: every coordinate is a length */
} jn_model_kind;

extern const jn_model_kind jn_type_quarter_car;
extern const jn_model_kind jn_type_network;
extern const jn_model_kind jn_type_full_car;

/* The damper of [section]: its law at key `lawkey` (one of `laws`; `dflt` when absent, NULL
 * if required) and the coefficients that law takes. */
int jn_kv_damper(jn_kv *kv, const char *section, const char *lawkey, const char *laws,
                 const char *dflt, jn_law *law);

#define JN_KV_VALVE_KEYS                                                                           \
  "knee1_compression, slope2_compression, knee2_compression, slope3_compression, knee1_rebound, "  \
  "slope2_rebound, knee2_rebound, slope3_rebound (valve)"
/* The compliant stops of [section]: gap_compression, gap_rebound (> 0, each optional) and the
 * stop spring stop_k1 .. stop_k9 (>= 0); a gap needs a stop spring and a stop spring a gap.
 * Where the section may also hold a rigid stop (rigid_here), gaps with restitution are its. */
#define JN_KV_STOP_KEYS "gap_compression, gap_rebound, stop_k1 .. stop_k9 (stops)"
int jn_kv_stops(jn_kv *kv, const char *section, int rigid_here, jn_law *law);
/* Non-zero when [section] gives a stop spring: its gaps are then a compliant stop's (above),
 * not a rigid one's (jn_kv_hybrid). rigid_here: the section may also hold a rigid stop. */
int jn_kv_has_stop_spring(jn_kv *kv, const char *section);
/* [tyre] contact = bilateral (default) | unilateral, and for a unilateral one gravity (m/s^2,
 * default 9.81, which then joins the model's keys so that jounce show prints it). */
int jn_kv_contact(jn_kv *kv, int *unilateral, double *g);

/* Rigid stops and dry friction on element e, from the keys JN_KV_HYBRID_KEYS of [section]
 * (models/hybrid_keys.c); nothing when none is given. */
#define JN_KV_HYBRID_KEYS                                                                          \
  "friction, friction_static (dry friction, N), gap or gap_compression, gap_rebound, "             \
  "restitution, stop_preload (rigid stop)"
int jn_kv_hybrid(jn_kv *kv, const char *section, jn_mech *mech, int e);
/* Semi-active dampers (models/semiactive.c): which velocity a law refers to, the keys of its
 * law (c_min, c_max, c_sky or c_ground), read into law->p, and a network's `reference` (a
 * mass name or "c1 NAME1 c2 NAME2 ...", at most cap terms, through coord_of). */
enum { JN_REF_NONE = 0, JN_REF_BODY, JN_REF_WHEEL };
int jn_law_semiactive_ref(const jn_law *law);
int jn_kv_semiactive(jn_kv *kv, const char *section, jn_law *law);
int jn_kv_reference(jn_kv *kv, const char *section, int (*coord_of)(void *, const char *), void *ud,
                    int cap, int *coord, double *coef, int *nterms);
/* The damper keys of the semi-active laws, for the `known` lists of the builders. */
#define JN_SEMIACTIVE_KEYS                                                                         \
  "c_min, c_max (skyhook, groundhook, clipped-skyhook, clipped-groundhook), c_sky "                \
  "(clipped-skyhook), c_ground (clipped-groundhook)"
#define JN_SEMIACTIVE_LAWS "skyhook|groundhook|clipped-skyhook|clipped-groundhook"

#endif
