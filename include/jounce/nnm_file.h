/* Reading NNM coefficients back: the JSON that `jounce nnm --json` writes (one NNM, in the
 * design notes' form) or `jounce nnm --all-branches --json` writes (an object with an "nnms"
 * array), validated field by field, so that a table computed once can be evaluated later or
 * by another program without recomputing it: the slave coordinates on the manifold and the
 * deviation delta of a state from it. */
#ifndef JOUNCE_NNM_FILE_H
#define JOUNCE_NNM_FILE_H

#include <stddef.h>

#include "jounce/mech.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct jn_nnm_file jn_nnm_file;

/* Parses `len` bytes of JSON; `source` names it in messages ("FILE: nnms[2].slaves[0].X[3]:
 * ..."). Any malformed, missing or out-of-range field is JN_ERR_INPUT. */
JN_API int jn_nnm_file_parse(jn_ctx *ctx, const char *text, size_t len, const char *source,
                             jn_nnm_file **out);
/* Reads a file (at most 64 MiB) and parses it. */
JN_API int jn_nnm_file_read(jn_ctx *ctx, const char *path, jn_nnm_file **out);
JN_API void jn_nnm_file_free(jn_nnm_file *t);

/* The entries: one per NNM, i in 0 .. count - 1 (another i gives -1, NULL or NAN; for slave
 * and deviation, JN_ERR_INPUT). */
JN_API int jn_nnm_file_count(const jn_nnm_file *t);
/* The entry of (branch, nnm), or -1. */
JN_API int jn_nnm_file_find(const jn_nnm_file *t, int branch, int nnm);
JN_API int jn_nnm_file_branch(const jn_nnm_file *t, int i);
JN_API int jn_nnm_file_nnm(const jn_nnm_file *t, int i);
JN_API int jn_nnm_file_order(const jn_nnm_file *t, int i);
JN_API const char *jn_nnm_file_master(const jn_nnm_file *t, int i);
JN_API double jn_nnm_file_frequency_hz(const jn_nnm_file *t, int i);

/* The slave `name` (a coordinate) on the manifold of entry i at (u, v): its position *x and
 * velocity *y. JN_ERR_INPUT when the entry has no such slave. */
JN_API int jn_nnm_file_slave(const jn_nnm_file *t, int i, const char *name, double u, double v,
                             double *x, double *y);

/* The deviation delta (docs/theory.md, "Deviation from an NNM") of state y = [x, x'] of model m
 * from entry i, with w = 2 pi frequency_hz; the coordinates are matched by name. Returns delta, or
 * a negative status when a name of the entry is not a coordinate of m. */
JN_API double jn_nnm_file_deviation(const jn_nnm_file *t, int i, const jn_mech *m, const double *y);

#ifdef __cplusplus
}
#endif
#endif
