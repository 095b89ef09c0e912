/* The model types: each reads its keys from a jn_kv (marking what it used, so that
 * anything left over is an unknown key) and builds the mechanical form. */
#ifndef JOUNCE_MODELS_BUILDERS_H
#define JOUNCE_MODELS_BUILDERS_H

#include <stddef.h>

#include "models/kv.h"

typedef struct {
  const char *type;
  int (*build)(jn_kv *kv, jn_mech **out);
  /* the allowed keys of a section (a static text, or written into buf of JN_KV_KNOWN_MAX bytes),
   * NULL for a section the type does not have */
  const char *(*known)(jn_kv *kv, const char *section, char *buf, size_t cap);
  jn_unit (*coord_unit)(int i); /* NULL: every coordinate is a length */
} jn_model_kind;

extern const jn_model_kind jn_type_quarter_car;
extern const jn_model_kind jn_type_network;
extern const jn_model_kind jn_type_full_car;

/* The damper of [section]: its law at key `lawkey` (one of the law table's names, "none"
 * among them where with_none; `dflt` when absent, NULL if required) and the keys that law
 * declares (models/kernel.h), each read and checked as the law says. */
int jn_kv_damper(jn_kv *kv, const char *section, const char *lawkey, int with_none,
                 const char *dflt, jn_law *law);
/* The law table's names, '|'-separated ("none" first where with_none), into buf. */
int jn_law_names(char *buf, size_t cap, int with_none);
/* The allowed keys of a section with a damper, for the builders' `known`: "BEFORE, LAWKEY
 * (law|law|...), and for this law: its keys (every law's keys: jounce models --laws), AFTER",
 * the law the one [section] chooses (dflt where it chooses none); before and after may be
 * NULL. Written into buf; returns buf. */
const char *jn_kv_damper_known(jn_kv *kv, const char *section, const char *lawkey, int with_none,
                               const char *dflt, const char *before, const char *after, char *buf,
                               size_t cap);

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
/* Semi-active dampers (models/semiactive.c): which velocity a law refers to (JN_REF_*,
 * models/kernel.h, from the law table) and a network's `reference` (a mass name or "c1 NAME1
 * c2 NAME2 ...", at most cap terms, through coord_of). */
int jn_law_semiactive_ref(const jn_law *law);
int jn_kv_reference(jn_kv *kv, const char *section, int (*coord_of)(void *, const char *), void *ud,
                    int cap, int *coord, double *coef, int *nterms);

#endif
