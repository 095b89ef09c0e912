/* The library's named limits, each with the reason it exists, and its one value of pi. A
 * limit is a size that a fixed array, a file reader or a search is built for; code compares
 * with these names and never with a bare number, and docs/limits.md says what has been run at
 * each of them. The branch width (JN_BRANCH_MAX_BITS) lives with the branch type in
 * jounce/system.h. */
#ifndef JOUNCE_LIMITS_H
#define JOUNCE_LIMITS_H

/* pi to the precision of a double and beyond (C11 has no M_PI). */
#define JN_PI 3.14159265358979323846

/* Coordinates of a model the NNM methods accept (both methods, the manifold table, settle,
 * the ROM and the NNM checks). Their evaluation functions (jn_nnm_eval, jn_nnm_deviation, the
 * flows) cannot fail, so they work on stack arrays of the 2 n states sized by this instead of
 * allocating per point; 64 is eight times the full car. */
#define JN_NNM_MAX_COORDS 64
/* The states of such a model: positions and velocities. */
#define JN_NNM_MAX_STATES (2 * JN_NNM_MAX_COORDS)

/* Total degree of an NNM series: the order test_series_orders computes (the quarter car's
 * NNM 1 at 40 has 861 terms per component); the terms and the recursion's work grow with
 * the square of the order per component, and the series' reach stops growing long before. */
#define JN_NNM_MAX_ORDER 40
/* Series terms (monomials up to the order) an NNM may hold: evaluation keeps a row of them on
 * the stack. One master pair to order 40 needs 861 terms; a two-pair manifold fits to order 12. */
#define JN_NNM_MAX_TERMS 2048

/* Variables and total degree of the truncated power-series algebra under the NNM recursion:
 * exponents are kept in bytes and enumerated in stack arrays of JN_SERIES_MAX_VARS entries;
 * the order leaves room above JN_NNM_MAX_ORDER for the products of two series. */
#define JN_SERIES_MAX_VARS 16
#define JN_SERIES_MAX_ORDER 60
/* Index triples of the series product table, at 12 bytes each a 240 MB bound on memory. */
#define JN_SERIES_MAX_PAIRS 20000000L

/* Coordinates the skeleton-curve methods accept: every point of a skeleton stores the
 * amplitude of each coordinate inline, and shooting keeps the 2 n state on the stack. */
#define JN_SKELETON_MAX_COORDS 32

/* The per-branch manifold table (jounce/settle.h) computes a branch's NNM when the motion
 * first visits it and keeps it: a run may visit at most this many branches, each holding a
 * manifold (the memory of the series and the time to compute each). */
#define JN_TABLE_MAX_BRANCHES 65536
/* Where the branches are few enough to try every one (2^12 = 4096 NNMs, a few seconds on the
 * full car), the start of settle and rom is the lowest self-consistent branch and every
 * self-consistent branch is listed; beyond, the start rule is followed from branch 0 (the
 * branch its manifold point enters, and so on) to the first branch that enters itself, for at
 * most JN_TABLE_START_STEPS branches. */
#define JN_TABLE_MAX_ENUM_GUARDS 12
#define JN_TABLE_START_STEPS 64

/* NNM files (jounce/nnm_file.h) are read whole into memory and parsed by cJSON: bounds that
 * keep a hostile or truncated file from taking the memory of the machine. */
#define JN_NNM_FILE_MAX_BYTES (64L << 20)
#define JN_NNM_FILE_MAX_ENTRIES 4096
#define JN_NNM_FILE_MAX_SLAVES 4096
#define JN_NNM_FILE_MAX_TERMS 4096

/* Road profiles (jounce/road.h). A random road is tabulated on a grid of at most this many
 * points per track (4 M points, 64 MiB with the slopes: 52 km of road at 8 points per 0.1 m
 * wave); a road file is read whole, likewise bounded. */
#define JN_ROAD_MAX_GRID (1L << 22)
#define JN_ROAD_FILE_MAX_BYTES (64L << 20)

/* Points of the transform that applies the ride weighting (jounce/ride.h: the record plus
 * its padding, rounded up to a power of two): 32 M complex doubles, 512 MiB. */
#define JN_RIDE_MAX_FFT (1L << 25)

/* Model files are read whole before parsing, likewise bounded. Lines: libinih's INI_MAX_LINE
 * is 200 characters, the terminator included, and longer lines would be split silently. */
#define JN_MODEL_FILE_MAX_BYTES (16L << 20)
#define JN_MODEL_LINE_MAX 199
/* Section names: libinih's INI_MAX_SECTION is 50, the terminator included, and it cuts longer
 * names silently (two long sections would merge); longer ones are refused. */
#define JN_MODEL_SECTION_MAX 49
/* Characters of a name (a coordinate, an element, a section key) in a model file: names are
 * copied into fixed buffers of JN_NAME_MAX + 1 bytes while a network is parsed. */
#define JN_NAME_MAX 63

#endif
