/* LAPACK is loaded when an analysis first needs it (linear modes, NNMs, skeletons, settle
 * times, ROMs), never by a simulation: the library does not link it. jn_lapack_load loads it
 * now and says why it cannot, so that a program can fail cleanly before it starts an analysis
 * (otherwise the analysis reports a LAPACK failure). Thread-safe; the first call decides. */
#ifndef JOUNCE_LAPACK_H
#define JOUNCE_LAPACK_H

#include "jounce/ctx.h"
#include "jounce/export.h"

#ifdef __cplusplus
extern "C" {
#endif

/* JN_OK, or JN_ERR_IO with the reason in the context: the library is missing, or the process's
 * address-space limit (ulimit -v) is too small for OpenBLAS, which retries a failed mmap for
 * ever at load. The BLAS underneath is held to one thread (OpenBLAS, BLIS): the matrices are
 * small and the parallelism belongs to the sweeps. */
JN_API int jn_lapack_load(jn_ctx *ctx);

#ifdef __cplusplus
}
#endif
#endif
