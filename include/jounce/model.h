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

/* The model file's [road] section: speed = V (m/s or kmh) and keys profile, profile2, ...
 * each a jn_road_add spec, in the file's order. The model's mechanical form drives on it
 * (jn_mech_road; jn_mech_stop_times gives the stop times of a run). No [road]: 0 profiles, a
 * flat road. */
JN_API int jn_model_n_road_profiles(const jn_model *model);
JN_API const char *jn_model_road_profile(const jn_model *model, int i);
JN_API double jn_model_road_speed(const jn_model *model);

/* Gravity along every coordinate for the static loads (jounce/outputs.h): JN_GRAVITY, m/s^2,
 * on the lengths, 0 on the angles (ndof values). */
JN_API void jn_model_gravity(const jn_model *model, double *g);
/* The vertical motion of a body point as a row over the coordinates (ndof values): for a
 * full car the point x m ahead of and y m left of the centre of gravity (z - x alpha + y
 * beta); for other models the first coordinate, and any point but (0, 0) is JN_ERR_INPUT. */
JN_API int jn_model_body_point(const jn_model *model, double x, double y, double *row);

/* The resolved model as an INI file that loads back to the same model. */
JN_API int jn_model_write_ini(const jn_model *model, FILE *f);

/* Built-in presets. */
JN_API int jn_model_n_presets(void);
JN_API const char *jn_model_preset_name(int i);
JN_API const char *jn_model_preset_summary(int i);

/* A finite decimal number and nothing else (no junk, no trailing characters, no inf/nan). */
JN_API int jn_parse_number(const char *s, double *out);
/* The same with an optional suffix of a length or an angle turned into SI: "m", "mm", "cm",
 * "rad", "deg", whatever the quantity; jn_parse_quantity_as checks the suffix against what
 * the number is. */
JN_API int jn_parse_quantity(const char *s, double *out);

/* What a number given for a coordinate means: a bare number is SI (m, rad, m/s, rad/s); a
 * suffix must be a unit of that quantity. */
typedef enum {
  JN_UNIT_NONE = 0,         /* a bare number only */
  JN_UNIT_LENGTH,           /* m, mm, cm */
  JN_UNIT_ANGLE,            /* rad, deg */
  JN_UNIT_VELOCITY,         /* m/s, mm/s, cm/s */
  JN_UNIT_ANGULAR_VELOCITY, /* rad/s, deg/s */
} jn_unit;
/* A finite number with an optional suffix allowed for `unit`, in SI. JN_ERR_INPUT for a bad
 * number or a suffix of another quantity; jn_unit_suffixes says what is allowed. */
JN_API int jn_parse_quantity_as(const char *s, jn_unit unit, double *out);
/* "m, mm, cm" and so on, for messages; "" for JN_UNIT_NONE. */
JN_API const char *jn_unit_suffixes(jn_unit unit);
/* The quantity of coordinate i of the model (JN_UNIT_LENGTH or JN_UNIT_ANGLE), and of its
 * velocity, JN_UNIT_VELOCITY or JN_UNIT_ANGULAR_VELOCITY. */
JN_API jn_unit jn_model_coord_unit(const jn_model *model, int i);
JN_API jn_unit jn_unit_rate(jn_unit position);

#ifdef __cplusplus
}
#endif
#endif
