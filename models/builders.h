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

/* Rigid stops and dry friction on element e, from the keys JN_KV_HYBRID_KEYS of [section]
 * (models/hybrid_keys.c); nothing when none is given. */
#define JN_KV_HYBRID_KEYS                                                                          \
  "friction, friction_static (dry friction, N), gap or gap_compression, gap_rebound, "             \
  "restitution, stop_preload (rigid stop)"
int jn_kv_hybrid(jn_kv *kv, const char *section, jn_mech *mech, int e);
/* The stops of [section]: gap_compression, gap_rebound (> 0, each optional) and the stop
 * spring stop_k1 .. stop_k9 (>= 0); a gap needs a stop spring and a stop spring a gap. */
#define JN_KV_STOP_KEYS "gap_compression, gap_rebound, stop_k1 .. stop_k9 (stops)"
int jn_kv_stops(jn_kv *kv, const char *section, jn_law *law);

#endif
