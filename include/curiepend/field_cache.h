/* The magnet's field and gradient at a fixed set of bob nodes as a function of theta alone
 * (the bob is rigid, docs/model.md §5 step 3), cached as Chebyshev interpolants on fixed
 * pieces of the turn and built lazily (docs/model.md §6 "The field in theta").
 *
 * Every piece is checked when it is built: at the p points halfway (in angle) between its
 * p + 1 Chebyshev-Lobatto nodes the interpolant must match the exact kernel at every node,
 * every component, to half of |dB_i| <= rel_tol |B| + abs_tol_T and
 * |dG_ij| <= rel_tol max|G| + abs_tol_T / R; a piece that fails is split in two (twice at
 * most), and where the finest piece fails too theta is evaluated exactly, always. The value at theta is a function of theta alone (the piece grid is fixed, the
 * build deterministic), whatever was cached or evicted before: a resumed run, a map point
 * and every thread count get the same bits. Memory is bounded (least recently used pieces
 * are evicted and rebuilt when needed). */
#ifndef CURIEPEND_FIELD_CACHE_H
#define CURIEPEND_FIELD_CACHE_H

#include "curiepend/model.h"
#include "curiepend/status.h"

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* the defaults (docs/model.md §6 "The field in theta") */
#define CPD_FIELD_CACHE_PIECES_PER_TURN 200 /* pieces of 1.8 degrees (then 0.9 and 0.45) */
#define CPD_FIELD_CACHE_DEGREE 12
#ifndef CPD_FIELD_CACHE_DOUBLE_ROWS
#define CPD_FIELD_CACHE_DOUBLE_ROWS 5 /* c_0 .. c_4 in double, c_5 .. c_p in float */
#endif
#define CPD_FIELD_CACHE_REL_TOL 1e-10
#define CPD_FIELD_CACHE_ABS_TOL_T 1e-13
#define CPD_FIELD_CACHE_DEGREE_MAX 24
/* when the pieces of less than a quarter turn (90 degrees) fit in the memory bound, the
 * cache is not made: a wide swing would evict and rebuild pieces every few steps, slower
 * than the exact kernel */
#define CPD_FIELD_CACHE_MIN_TURNS_INV 4

typedef struct cpd_field_cache_opts {
    int pieces_per_turn; /* the piece width is 2 pi / pieces_per_turn [rad] */
    int degree;          /* p: p + 1 coefficients a quantity (1 .. CPD_FIELD_CACHE_DEGREE_MAX) */
    double rel_tol, abs_tol_T;
    size_t max_bytes; /* the pieces' memory bound */
    int lanes_max;    /* the widest evaluation kernel to use: 0 or 8 any (AVX-512 where the
                       * machine has it), 4 at most AVX2, 1 the plain C one; all give the
                       * same bits (test_field_cache says so) */
} cpd_field_cache_opts;

/* what the cache did (for the benchmark, the tests and run_info) */
typedef struct cpd_field_cache_stats {
    long lookups;       /* cpd_field_cache_piece calls */
    long builds;        /* pieces built (and checked) */
    long evictions;     /* pieces dropped for the memory bound */
    long exact_pieces;  /* pieces that failed their check (split, or at the finest width exact) */
    long exact_lookups; /* lookups answered "exact" */
    double worst_ratio; /* the largest |error| / (half the tolerance) at a kept piece's check points */
    int slots;          /* pieces that fit in the bound */
    int lanes;          /* the evaluation kernel's width: 8 (AVX-512), 4 (AVX2) or 1 */
    size_t piece_bytes;
} cpd_field_cache_stats;

typedef struct cpd_field_cache cpd_field_cache;

/* The default options with max_bytes = max_MiB. */
cpd_field_cache_opts cpd_field_cache_defaults(double max_MiB);

/* Bytes of one piece for count nodes and degree p. */
size_t cpd_field_cache_piece_bytes(int count, int degree);

/* The bytes cpd_field_cache_create reserves for m's pieces with options o (at most a
 * turn's, at most o->max_bytes): 0 when it makes no cache (the magnet off, or less than a
 * quarter turn's pieces fit in o->max_bytes). The preflight memory estimate counts it. */
size_t cpd_field_cache_reserve_bytes(const cpd_model *m, const cpd_field_cache_opts *o);

/* A cache of B and grad B at the nodes of m's magnetic plan: the mirror half
 * (m->mirror_node) when m->mirror, else the whole bob, outputs in that compact order.
 * *out = NULL (and ok) when cpd_field_cache_reserve_bytes is 0. */
cpd_status cpd_field_cache_create(const cpd_model *m, const cpd_field_cache_opts *o, cpd_field_cache **out);
void cpd_field_cache_destroy(cpd_field_cache *c);

/* The piece of theta, built if needed: a handle for cpd_field_cache_eval, or -1 when the
 * piece is evaluated with the exact kernel. Not thread-safe; the handle stays valid until
 * the next call. */
int cpd_field_cache_piece(cpd_field_cache *c, double theta_rad);

/* B (3 a node) and G (9 a node, G[3i + j] = dB_i/dx_j) of nodes [lo, hi) of the cache's
 * list at theta from piece (a handle of theta's piece). Thread-safe. */
void cpd_field_cache_eval(const cpd_field_cache *c, int piece, double theta_rad, int lo, int hi, double *B_T,
                          double *G_T_m);

/* The number of nodes in the cache's list. */
int cpd_field_cache_count(const cpd_field_cache *c);

void cpd_field_cache_stats_get(const cpd_field_cache *c, cpd_field_cache_stats *st);

#ifdef __cplusplus
}
#endif
#endif
