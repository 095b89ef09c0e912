/* Models as users name them: a preset or an INI model file, with `section.key=value`
 * overrides, resolved into the mechanical form. Presets are INI texts built into the library,
 * read by the same parser as files, so `jounce show` prints what loads back to the same
 * model. Every bad input gives JN_ERR_INPUT and a message "SOURCE:LINE: key: what is wrong;
 * what is allowed". */
#ifndef JOUNCE_MODEL_H
#define JOUNCE_MODEL_H

#include <stdio.h>

#include "jounce/mech.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct jn_model jn_model;

enum {
  JN_MODEL_LINEARIZED = 1 /* replace the model by its linearised twin */
};

/* `name` is a preset name or the path of an INI file; `sets` are n_sets "section.key=value"
 * overrides applied in order after the file. */
JN_API int jn_model_load(jn_ctx *ctx, const char *name, const char *const *sets, int n_sets,
                         unsigned flags, jn_model **out);
/* The same from INI text held in memory (NUL-terminated); `source` names it in messages. */
JN_API int jn_model_load_text(jn_ctx *ctx, const char *text, const char *source,
                              const char *const *sets, int n_sets, unsigned flags, jn_model **out);
JN_API void jn_model_free(jn_model *model);

/* The model's name (the preset name or the file path) and type ("quarter-car", ...). */
JN_API const char *jn_model_name(const jn_model *model);
JN_API const char *jn_model_type(const jn_model *model);
JN_API const jn_mech *jn_model_mech(const jn_model *model);

/* The resolved model as an INI file that loads back to the same model. */
JN_API int jn_model_write_ini(const jn_model *model, FILE *f);

/* Built-in presets. */
JN_API int jn_model_n_presets(void);
JN_API const char *jn_model_preset_name(int i);
JN_API const char *jn_model_preset_summary(int i);

/* A finite decimal number and nothing else (no junk, no trailing characters, no inf/nan). */
JN_API int jn_parse_number(const char *s, double *out);
/* The same with an optional unit suffix turned into SI: "mm", "cm", "deg". */
JN_API int jn_parse_quantity(const char *s, double *out);

#ifdef __cplusplus
}
#endif
#endif
