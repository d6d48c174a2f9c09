/* The field in theta: Chebyshev pieces of B and grad B at the nodes (field_cache.h,
 * docs/model.md §6 "The field in theta"). */
#include "curiepend/field_cache.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
/* the evaluation's AVX2 and AVX-512 kernels (GCC on x86-64 Linux) */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define CPD_CACHE_X86 1
#include <immintrin.h>
#else
#define CPD_CACHE_X86 0
#endif
#if defined(__linux__)
#include <sys/mman.h>
#endif

/* the quantities kept a node: B_x, B_y, B_z and the five independent entries of the
 * symmetric, traceless G (curl B = 0 and div B = 0 outside the magnet, docs/model.md §6):
 * G_xx, G_xy, G_xz, G_yy, G_yz; G_yx = G_xy, G_zx = G_xz, G_zy = G_yz, G_zz = -G_xx - G_yy */
#define NQ 8

/* A node's coefficients: c_0 .. c_{D-1} in double (D = CPD_FIELD_CACHE_DOUBLE_ROWS), the
 * rest in float. The Chebyshev coefficients of a function analytic around the piece fall
 * off geometrically, so from c_D on they are below ~1e-5 of the values and a float's
 * relative rounding of 6e-8 stays far below the tolerance. The check at the build measures
 * the stored coefficients, so a piece where that does not hold is split or exact like any
 * other. Fewer bytes: the evaluation streams its piece from memory every step. */

/* a check point must meet half the tolerance: the error peaks near, not exactly at, the
 * points halfway between the nodes (docs/model.md §6) */
#define CHECK_MARGIN 0.5

/* A piece that fails its check is split in two, down to LEVELS widths (1.8, 0.9, 0.45
 * degrees by default): close to the magnet the field varies faster. Level L has
 * npieces 2^L pieces, at dir offset npieces (2^L - 1). */
#define LEVELS 3

enum { NOT_BUILT = -1, EXACT = -2, SPLIT = -3 };

struct cpd_field_cache {
    const cpd_model *m;
    int n;     /* nodes */
    int *node; /* their grid indices */
    cpd_field_cache_opts o;
    int npieces;         /* pieces a turn */
    double h_rad;        /* piece width */
    int p;               /* degree */
    int *slot_of;        /* slot of each piece of each level, NOT_BUILT, EXACT or SPLIT */
    int nslots;          /* slots the memory bound allows */
    int *owner;          /* the piece in each slot (its index in slot_of), or -1 */
    int *level;          /* the level of the piece in each slot */
    long *used_at;       /* the lookup count at the slot's last use */
    double *coef;        /* nslots pieces, a record a node (nd double rows of NQ, then float
                          * rows), one block (its pages touched on first use) */
    int nd;              /* coefficient rows kept in double (the rest float) */
    size_t rec;          /* doubles a node's coefficients take */
    double *W;           /* values at the Lobatto nodes -> coefficients, W[k][j] ((p+1)^2) */
    double *vals;        /* the build's values at the nodes of the piece: [node][j][NQ] */
    double *pos, *B, *G; /* exact kernel workspace (3n, 3n, 9n) */
    int lanes;           /* the evaluation kernel: 8 (AVX-512), 4 (AVX2), else the plain C one */
    cpd_field_cache_stats st;
};

cpd_field_cache_opts cpd_field_cache_defaults(double max_MiB)
{
    cpd_field_cache_opts o = {
        .pieces_per_turn = CPD_FIELD_CACHE_PIECES_PER_TURN,
        .degree = CPD_FIELD_CACHE_DEGREE,
        .rel_tol = CPD_FIELD_CACHE_REL_TOL,
        .abs_tol_T = CPD_FIELD_CACHE_ABS_TOL_T,
        .max_bytes = max_MiB > 0.0 ? (size_t)(max_MiB * 1024.0 * 1024.0) : 0,
    };
    return o;
}

static int double_rows(int degree)
{
    return degree + 1 < CPD_FIELD_CACHE_DOUBLE_ROWS ? degree + 1 : CPD_FIELD_CACHE_DOUBLE_ROWS;
}

size_t cpd_field_cache_piece_bytes(int count, int degree)
{
    const int nd = double_rows(degree);
    return (size_t)count * NQ * ((size_t)nd * sizeof(double) + (size_t)(degree + 1 - nd) * sizeof(float));
}

void cpd_field_cache_destroy(cpd_field_cache *c)
{
    if (!c)
        return;
    free(c->coef);
    free(c->node);
    free(c->slot_of);
    free(c->owner);
    free(c->level);
    free(c->used_at);
    free(c->W);
    free(c->vals);
    free(c->pos);
    free(c->B);
    free(c->G);
    free(c);
}

static cpd_status check_opts(const cpd_field_cache_opts *o)
{
    if (o->pieces_per_turn < 8 || o->pieces_per_turn > 1 << 20)
        return cpd_error(CPD_ERR_INPUT, "field cache: %d pieces a turn, allowed 8 .. %d", o->pieces_per_turn,
                         1 << 20);
    if (o->degree < 1 || o->degree > CPD_FIELD_CACHE_DEGREE_MAX)
        return cpd_error(CPD_ERR_INPUT, "field cache: degree %d, allowed %d .. %d", o->degree, 1,
                         CPD_FIELD_CACHE_DEGREE_MAX);
    if (!(o->rel_tol > 0.0) || !(o->abs_tol_T >= 0.0))
        return cpd_error(CPD_ERR_INPUT, "field cache: tolerances %g, %g T must be > 0 and >= 0", o->rel_tol,
                         o->abs_tol_T);
    return cpd_ok();
}

/* the pieces' block: reserved, its pages faulted in as pieces are built; on Linux in huge
 * pages where the system gives them on request (a 2-MiB fault instead of 512 small ones:
 * the page faults were a fifth of a build) */
static double *alloc_pieces(size_t bytes)
{
#ifdef MADV_HUGEPAGE
    const size_t huge = (size_t)2 << 20;
    void *p = NULL;
    if (posix_memalign(&p, huge, (bytes + huge - 1) / huge * huge) != 0)
        return NULL;
    (void)madvise(p, (bytes + huge - 1) / huge * huge, MADV_HUGEPAGE); /* advice: may be refused */
    return p;
#else
    return malloc(bytes);
#endif
}

static int alloc_all(cpd_field_cache *c)
{
    const size_t n = (size_t)c->n, p1 = (size_t)c->p + 1;
    c->node = malloc(n * sizeof *c->node);
    c->slot_of = malloc((size_t)c->npieces * ((1u << LEVELS) - 1) * sizeof *c->slot_of);
    c->owner = malloc((size_t)c->nslots * sizeof *c->owner);
    c->level = calloc((size_t)c->nslots, sizeof *c->level);
    c->used_at = calloc((size_t)c->nslots, sizeof *c->used_at);
    c->coef = alloc_pieces((size_t)c->nslots * cpd_field_cache_piece_bytes(c->n, c->p));
    c->W = malloc(p1 * p1 * sizeof *c->W);
    c->vals = malloc(p1 * n * NQ * sizeof *c->vals);
    c->pos = malloc(3 * n * sizeof *c->pos);
    c->B = malloc(3 * n * sizeof *c->B);
    c->G = malloc(9 * n * sizeof *c->G);
    return c->node && c->slot_of && c->owner && c->level && c->used_at && c->coef && c->W && c->vals &&
           c->pos && c->B && c->G;
}

/* the nodes of m's magnetic plan (cpd_field_cache_create) */
static int plan_count(const cpd_model *m)
{
    return m->mirror ? m->mirror_nhalf : m->grid.n;
}

/* pieces that fit in o->max_bytes, at most a turn's; 0 when the cache is not made */
static size_t slots_for(const cpd_model *m, const cpd_field_cache_opts *o)
{
    const size_t piece = cpd_field_cache_piece_bytes(plan_count(m), o->degree);
    const size_t fit = piece ? o->max_bytes / piece : 0;
    if (!m->magnet_on || plan_count(m) <= 0 ||
        fit * CPD_FIELD_CACHE_MIN_TURNS_INV < (size_t)o->pieces_per_turn)
        return 0;
    return fit < (size_t)o->pieces_per_turn ? fit : (size_t)o->pieces_per_turn;
}

size_t cpd_field_cache_reserve_bytes(const cpd_model *m, const cpd_field_cache_opts *o)
{
    return check_opts(o).code ? 0 : slots_for(m, o) * cpd_field_cache_piece_bytes(plan_count(m), o->degree);
}

cpd_status cpd_field_cache_create(const cpd_model *m, const cpd_field_cache_opts *o, cpd_field_cache **out)
{
    *out = NULL;
    cpd_status st = check_opts(o);
    if (st.code)
        return st;
    const int count = plan_count(m);
    const size_t piece = cpd_field_cache_piece_bytes(count, o->degree), slots = slots_for(m, o);
    if (!slots)
        return cpd_ok();
    cpd_field_cache *c = calloc(1, sizeof *c);
    if (!c)
        return cpd_error(CPD_ERR_RUNTIME, "field cache: out of memory");
    c->m = m;
    c->n = count;
    c->o = *o;
    c->p = o->degree;
    c->nd = double_rows(c->p);
    c->rec = cpd_field_cache_piece_bytes(1, c->p) / sizeof(double); /* NQ even: whole doubles */
    c->npieces = o->pieces_per_turn;
    c->h_rad = 2.0 * M_PI / c->npieces;
    c->nslots = (int)slots;
#if CPD_CACHE_X86
    const int cap = o->lanes_max > 0 ? o->lanes_max : 8;
    c->lanes = cap >= 8 && __builtin_cpu_supports("avx512f") ? 8
               : cap >= 4 && __builtin_cpu_supports("avx2")  ? 4
                                                             : 1;
#else
    c->lanes = 1;
#endif
    if (!alloc_all(c)) {
        cpd_field_cache_destroy(c);
        return cpd_error(CPD_ERR_RUNTIME, "field cache: out of memory for %d nodes", count);
    }
    for (int u = 0; u < count; u++)
        c->node[u] = m->mirror ? m->mirror_node[u] : u;
    for (int k = 0; k < c->npieces * ((1 << LEVELS) - 1); k++)
        c->slot_of[k] = NOT_BUILT;
    for (int k = 0; k < c->nslots; k++)
        c->owner[k] = -1;
    /* c_k = (2 / p) sum_j'' f_j cos(pi j k / p): the first and last terms of the sum and
     * c_0, c_p halved (the discrete cosine transform of the Lobatto values) */
    for (int k = 0; k <= c->p; k++)
        for (int j = 0; j <= c->p; j++) {
            const double wj = j == 0 || j == c->p ? 0.5 : 1.0, wk = k == 0 || k == c->p ? 1.0 : 2.0;
            c->W[k * (c->p + 1) + j] = wk / c->p * wj * cos(M_PI * (double)(j * k) / c->p);
        }
    c->st.slots = c->nslots;
    c->st.piece_bytes = piece;
    *out = c;
    return cpd_ok();
}

/* theta -> index of its piece at level L and the local coordinate x in [-1, 1]; theta is
 * taken modulo the turn (the field's period), so the pieces are the same in every turn */
static int piece_of(const cpd_field_cache *c, int L, double theta_rad, double *x)
{
    const int count = c->npieces << L;
    const double tr = theta_rad - 2.0 * M_PI * nearbyint(theta_rad / (2.0 * M_PI));
    const double s = (tr + M_PI) / (c->h_rad / (1 << L));
    int k = (int)floor(s);
    k = k < 0 ? 0 : k >= count ? count - 1 : k;
    double xx = 2.0 * (s - k) - 1.0;
    *x = xx < -1.0 ? -1.0 : xx > 1.0 ? 1.0 : xx;
    return k;
}

static double theta_at(const cpd_field_cache *c, int L, int k, double x)
{
    return -M_PI + c->h_rad / (1 << L) * (k + 0.5 * (1.0 + x));
}

static int dir_index(const cpd_field_cache *c, int L, int k)
{
    return c->npieces * ((1 << L) - 1) + k;
}

/* the exact kernel at theta for every node into c->B, c->G */
static void exact_all(cpd_field_cache *c, double theta_rad)
{
    cpd_model_node_positions_of(c->m, theta_rad, c->n, c->node, c->pos);
    cpd_magnet_field_grad_n(&c->m->magnet, c->n, c->pos, c->B, c->G);
}

static void pack(const double *B, const double *G, double *q)
{
    q[0] = B[0], q[1] = B[1], q[2] = B[2];
    q[3] = G[0], q[4] = G[1], q[5] = G[2], q[6] = G[4], q[7] = G[5];
}

/* a node's B and G from its NQ sums, lanes 0-3 in lo4 and 4-7 in hi4 (two vectors,
 * straight from the registers, or the two halves of an array) */
#define UNPACK2(lo4, hi4, B, G)                                             \
    do {                                                                    \
        double *B_ = (B), *G_ = (G);                                        \
        B_[0] = (lo4)[0], B_[1] = (lo4)[1], B_[2] = (lo4)[2];               \
        G_[0] = (lo4)[3], G_[1] = (hi4)[0], G_[2] = (hi4)[1];               \
        G_[3] = (hi4)[0], G_[4] = (hi4)[2], G_[5] = (hi4)[3];               \
        G_[6] = (hi4)[1], G_[7] = (hi4)[3], G_[8] = -((lo4)[3] + (hi4)[2]); \
    } while (0)

/* T_0 .. T_p at x */
static void cheb_basis(int p, double x, double *T)
{
    T[0] = 1.0;
    if (p >= 1)
        T[1] = x;
    for (int j = 2; j <= p; j++)
        T[j] = 2.0 * x * T[j - 1] - T[j - 2];
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define CPD_CACHE_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define CPD_CACHE_CLONES
#endif

/* the NQ sums of one node (its coefficients r: nd double rows, then float rows): one
 * multiply-add per coefficient, NQ lanes wide */
static inline __attribute__((always_inline)) void eval_node(int p, int nd, const double *T, const double *r,
                                                            double *B, double *G)
{
    const float *rf = (const float *)(r + (size_t)nd * NQ);
    double q[NQ] = { 0 };
    for (int j = 0; j < nd; j++)
        for (int l = 0; l < NQ; l++)
            q[l] += T[j] * r[j * NQ + l];
    for (int j = nd; j <= p; j++)
        for (int l = 0; l < NQ; l++)
            q[l] += T[j] * (double)rf[(j - nd) * NQ + l];
    UNPACK2(q, q + 4, B, G);
}

/* four nodes at a time: eight independent vector sums in flight (one node's NQ sums are
 * two vector chains, bound by the adder's latency); the same operations in the same order
 * as eval_node for every node (lane l of a vector is quantity l), so the values do not
 * depend on the blocking; no FMA, so the AVX2 and the default build give the same bits */
typedef double v4d __attribute__((vector_size(32)));
typedef float v4f __attribute__((vector_size(16)));
typedef double v4d_u __attribute__((vector_size(32), aligned(8))); /* unaligned loads */
typedef float v4f_u __attribute__((vector_size(16), aligned(4)));
#define LOAD4(p) (*(const v4d_u *)(const void *)(p))
#define LOAD4F(p) __builtin_convertvector(*(const v4f_u *)(const void *)(p), v4d)

static void eval_nodes(int p, int nd, size_t rec, const double *T, const double *coef, int lo, int hi,
                       double *B_T, double *G_T_m)
{
    int u = lo;
    for (; u + 4 <= hi; u += 4) {
        const double *c0 = coef + rec * (size_t)u, *c1 = c0 + rec, *c2 = c1 + rec, *c3 = c2 + rec;
        v4d a0 = { 0 }, a1 = a0, b0 = a0, b1 = a0, d0 = a0, d1 = a0, e0 = a0, e1 = a0;
        for (int j = 0; j < nd; j++) {
            const v4d t = { T[j], T[j], T[j], T[j] };
            const int o = j * NQ;
            a0 += t * LOAD4(c0 + o), a1 += t * LOAD4(c0 + o + 4);
            b0 += t * LOAD4(c1 + o), b1 += t * LOAD4(c1 + o + 4);
            d0 += t * LOAD4(c2 + o), d1 += t * LOAD4(c2 + o + 4);
            e0 += t * LOAD4(c3 + o), e1 += t * LOAD4(c3 + o + 4);
        }
        const float *f0 = (const float *)(c0 + (size_t)nd * NQ), *f1 = (const float *)(c1 + (size_t)nd * NQ),
                    *f2 = (const float *)(c2 + (size_t)nd * NQ), *f3 = (const float *)(c3 + (size_t)nd * NQ);
        for (int j = nd; j <= p; j++) {
            const v4d t = { T[j], T[j], T[j], T[j] };
            const int o = (j - nd) * NQ;
            a0 += t * LOAD4F(f0 + o), a1 += t * LOAD4F(f0 + o + 4);
            b0 += t * LOAD4F(f1 + o), b1 += t * LOAD4F(f1 + o + 4);
            d0 += t * LOAD4F(f2 + o), d1 += t * LOAD4F(f2 + o + 4);
            e0 += t * LOAD4F(f3 + o), e1 += t * LOAD4F(f3 + o + 4);
        }
        UNPACK2(a0, a1, B_T + 3 * (size_t)u, G_T_m + 9 * (size_t)u);
        UNPACK2(b0, b1, B_T + 3 * (size_t)(u + 1), G_T_m + 9 * (size_t)(u + 1));
        UNPACK2(d0, d1, B_T + 3 * (size_t)(u + 2), G_T_m + 9 * (size_t)(u + 2));
        UNPACK2(e0, e1, B_T + 3 * (size_t)(u + 3), G_T_m + 9 * (size_t)(u + 3));
    }
    for (; u < hi; u++)
        eval_node(p, nd, T, coef + rec * (size_t)u, B_T + 3 * (size_t)u, G_T_m + 9 * (size_t)u);
}

#if CPD_CACHE_X86
/* The same sums with AVX2 and AVX-512 intrinsics, chosen at create time. GCC lowers the
 * generic float-to-double vector conversion above through the stack for AVX2; the
 * intrinsics convert four (eight) floats in one instruction. With AVX-512 one vector is
 * one node's NQ = 8 quantities. Lane l is quantity l, its operations and their order are
 * eval_node's, and this file is compiled without multiply-add contraction
 * (src/core/CMakeLists.txt), so every kernel gives the same bits (test_field_cache). */
/* four nodes' sums (q[k]: node u + k) into B and G; nodes [u, hi) one by one */
static inline void unpack4(const double q[4][NQ], int u, double *B_T, double *G_T_m)
{
    for (int k = 0; k < 4; k++)
        UNPACK2(q[k], q[k] + 4, B_T + 3 * (size_t)(u + k), G_T_m + 9 * (size_t)(u + k));
}

static inline void eval_tail(int p, int nd, size_t rec, const double *T, const double *coef, int u, int hi,
                             double *B_T, double *G_T_m)
{
    for (; u < hi; u++)
        eval_node(p, nd, T, coef + rec * (size_t)u, B_T + 3 * (size_t)u, G_T_m + 9 * (size_t)u);
}

#define NODE_LOOP(ACC)                                                                                   \
    do {                                                                                                 \
        const double *c0 = coef + rec * (size_t)u, *c1 = c0 + rec, *c2 = c1 + rec, *c3 = c2 + rec;       \
        const float *f0 = (const float *)(c0 + (size_t)nd * NQ), *f1 = f0 + 2 * rec, *f2 = f1 + 2 * rec, \
                    *f3 = f2 + 2 * rec;                                                                  \
        for (int j = 0, o = 0; j < nd; j++, o += NQ)                                                     \
            ACC(o, LOADD);                                                                               \
        for (int j = nd, o = 0; j <= p; j++, o += NQ)                                                    \
            ACC(o, LOADF);                                                                               \
    } while (0)

__attribute__((target("avx2"))) static void eval_nodes_avx2(int p, int nd, size_t rec, const double *T,
                                                            const double *coef, int lo, int hi, double *B_T,
                                                            double *G_T_m)
{
    int u = lo;
    for (; u + 4 <= hi; u += 4) {
        __m256d a0 = _mm256_setzero_pd(), a1 = a0, b0 = a0, b1 = a0, d0 = a0, d1 = a0, e0 = a0, e1 = a0;
        int jt = 0;
#define LOADD(q, o) _mm256_loadu_pd(c##q + (o))
#define LOADF(q, o) _mm256_cvtps_pd(_mm_loadu_ps(f##q + (o)))
#define ACC4(o, LD)                                             \
    do {                                                        \
        const __m256d t = _mm256_broadcast_sd(T + jt++);        \
        a0 = _mm256_add_pd(a0, _mm256_mul_pd(t, LD(0, o))),     \
        a1 = _mm256_add_pd(a1, _mm256_mul_pd(t, LD(0, o + 4))); \
        b0 = _mm256_add_pd(b0, _mm256_mul_pd(t, LD(1, o))),     \
        b1 = _mm256_add_pd(b1, _mm256_mul_pd(t, LD(1, o + 4))); \
        d0 = _mm256_add_pd(d0, _mm256_mul_pd(t, LD(2, o))),     \
        d1 = _mm256_add_pd(d1, _mm256_mul_pd(t, LD(2, o + 4))); \
        e0 = _mm256_add_pd(e0, _mm256_mul_pd(t, LD(3, o))),     \
        e1 = _mm256_add_pd(e1, _mm256_mul_pd(t, LD(3, o + 4))); \
    } while (0)
        NODE_LOOP(ACC4);
#undef ACC4
#undef LOADD
#undef LOADF
        double q[4][NQ];
        _mm256_storeu_pd(q[0], a0), _mm256_storeu_pd(q[0] + 4, a1);
        _mm256_storeu_pd(q[1], b0), _mm256_storeu_pd(q[1] + 4, b1);
        _mm256_storeu_pd(q[2], d0), _mm256_storeu_pd(q[2] + 4, d1);
        _mm256_storeu_pd(q[3], e0), _mm256_storeu_pd(q[3] + 4, e1);
        unpack4(q, u, B_T, G_T_m);
    }
    eval_tail(p, nd, rec, T, coef, u, hi, B_T, G_T_m);
}

__attribute__((target("avx512f"))) static void eval_nodes_avx512(int p, int nd, size_t rec, const double *T,
                                                                 const double *coef, int lo, int hi,
                                                                 double *B_T, double *G_T_m)
{
    int u = lo;
    for (; u + 4 <= hi; u += 4) {
        __m512d a = _mm512_setzero_pd(), b = a, d = a, e = a;
        int jt = 0;
#define LOADD(q, o) _mm512_loadu_pd(c##q + (o))
#define LOADF(q, o) _mm512_cvtps_pd(_mm256_loadu_ps(f##q + (o)))
#define ACC8(o, LD)                                                                                         \
    do {                                                                                                    \
        const __m512d t = _mm512_set1_pd(T[jt++]);                                                          \
        a = _mm512_add_pd(a, _mm512_mul_pd(t, LD(0, o))), b = _mm512_add_pd(b, _mm512_mul_pd(t, LD(1, o))); \
        d = _mm512_add_pd(d, _mm512_mul_pd(t, LD(2, o))), e = _mm512_add_pd(e, _mm512_mul_pd(t, LD(3, o))); \
    } while (0)
        NODE_LOOP(ACC8);
#undef ACC8
#undef LOADD
#undef LOADF
        double q[4][NQ];
        _mm512_storeu_pd(q[0], a), _mm512_storeu_pd(q[1], b), _mm512_storeu_pd(q[2], d),
            _mm512_storeu_pd(q[3], e);
        unpack4(q, u, B_T, G_T_m);
    }
    eval_tail(p, nd, rec, T, coef, u, hi, B_T, G_T_m);
}
#undef NODE_LOOP
#endif

static double *slot_coef(const cpd_field_cache *c, int slot)
{
    return c->coef + (size_t)slot * (size_t)c->n * c->rec;
}

void cpd_field_cache_eval(const cpd_field_cache *c, int piece, double theta_rad, int lo, int hi, double *B_T,
                          double *G_T_m)
{
    double x, T[CPD_FIELD_CACHE_DEGREE_MAX + 1];
    (void)piece_of(c, c->level[piece], theta_rad, &x);
    cheb_basis(c->p, x, T);
#if CPD_CACHE_X86
    if (c->lanes == 8) {
        eval_nodes_avx512(c->p, c->nd, c->rec, T, slot_coef(c, piece), lo, hi, B_T, G_T_m);
        return;
    }
    if (c->lanes == 4) {
        eval_nodes_avx2(c->p, c->nd, c->rec, T, slot_coef(c, piece), lo, hi, B_T, G_T_m);
        return;
    }
#endif
    eval_nodes(c->p, c->nd, c->rec, T, slot_coef(c, piece), lo, hi, B_T, G_T_m);
}

/* coefficients from the values at the Lobatto nodes x_j = cos(pi j / p), node by node:
 * coef_u = W vals_u */
CPD_CACHE_CLONES static void transform(const cpd_field_cache *c, double *coef)
{
    const int p1 = c->p + 1;
    for (int u = 0; u < c->n; u++) {
        const double *f = c->vals + (size_t)u * p1 * NQ;
        double *cu = coef + (size_t)u * c->rec;
        float *cf = (float *)(cu + (size_t)c->nd * NQ);
        for (int k = 0; k < p1; k++) {
            double acc[NQ] = { 0 };
            for (int j = 0; j < p1; j++)
                for (int l = 0; l < NQ; l++)
                    acc[l] += c->W[k * p1 + j] * f[j * NQ + l];
            for (int l = 0; l < NQ; l++) {
                if (k < c->nd)
                    cu[k * NQ + l] = acc[l];
                else
                    cf[(k - c->nd) * NQ + l] = (float)acc[l];
            }
        }
    }
}

static double max_abs(const double *v, int count)
{
    double a = 0.0;
    for (int i = 0; i < count; i++)
        a = fabs(v[i]) > a ? fabs(v[i]) : a;
    return a;
}

/* the worst |interpolant - exact| / tolerance over the nodes at theta (c->B, c->G hold the
 * exact values); NaN counts as a failure (returns +inf) */
static double check_at(const cpd_field_cache *c, const double *coef, double x)
{
    double T[CPD_FIELD_CACHE_DEGREE_MAX + 1], worst = 0.0;
    cheb_basis(c->p, x, T);
    const double tolG_abs = c->o.abs_tol_T / c->m->R_m;
    for (int u = 0; u < c->n; u++) {
        double Bi[3], Gi[9];
        eval_node(c->p, c->nd, T, coef + (size_t)u * c->rec, Bi, Gi);
        const double *B = c->B + 3 * (size_t)u, *G = c->G + 9 * (size_t)u;
        const double tb = c->o.rel_tol * sqrt(B[0] * B[0] + B[1] * B[1] + B[2] * B[2]) + c->o.abs_tol_T;
        const double tg = c->o.rel_tol * max_abs(G, 9) + tolG_abs;
        for (int i = 0; i < 3; i++) {
            const double r = fabs(Bi[i] - B[i]) / tb;
            worst = r > worst || r != r ? (r != r ? INFINITY : r) : worst;
        }
        for (int i = 0; i < 9; i++) {
            const double r = fabs(Gi[i] - G[i]) / tg;
            worst = r > worst || r != r ? (r != r ? INFINITY : r) : worst;
        }
    }
    return worst;
}

/* a slot for a new piece: a free one, else the least recently used (evicted) */
static int take_slot(cpd_field_cache *c)
{
    int best = 0;
    for (int k = 0; k < c->nslots; k++) {
        if (c->owner[k] < 0)
            return k;
        if (c->used_at[k] < c->used_at[best])
            best = k;
    }
    c->slot_of[c->owner[best]] = NOT_BUILT;
    c->owner[best] = -1;
    c->st.evictions++;
    return best;
}

/* build piece k of level L into a slot and check it; EXACT (slot left free) when the check
 * fails */
static int build(cpd_field_cache *c, int L, int k)
{
    const int slot = take_slot(c);
    double *coef = slot_coef(c, slot);
    c->st.builds++;
    for (int j = 0; j <= c->p; j++) {
        exact_all(c, theta_at(c, L, k, cos(M_PI * j / c->p)));
        for (int u = 0; u < c->n; u++)
            pack(c->B + 3 * (size_t)u, c->G + 9 * (size_t)u, c->vals + ((size_t)u * (c->p + 1) + j) * NQ);
    }
    transform(c, coef);
    double worst = 0.0;
    for (int j = 0; j < c->p; j++) {
        const double x = cos(M_PI * (j + 0.5) / c->p);
        exact_all(c, theta_at(c, L, k, x));
        const double r = check_at(c, coef, x) / CHECK_MARGIN;
        worst = r > worst ? r : worst;
    }
    if (!(worst <= 1.0)) {
        c->st.exact_pieces++;
        return EXACT;
    }
    if (worst > c->st.worst_ratio)
        c->st.worst_ratio = worst;
    c->owner[slot] = dir_index(c, L, k);
    c->level[slot] = L;
    return slot;
}

int cpd_field_cache_piece(cpd_field_cache *c, double theta_rad)
{
    double x;
    c->st.lookups++;
    if (!isfinite(theta_rad)) { /* the closed form carries the NaN to the step's check */
        c->st.exact_lookups++;
        return -1;
    }
    int slot = SPLIT;
    for (int L = 0; L < LEVELS && slot == SPLIT; L++) {
        const int k = piece_of(c, L, theta_rad, &x), d = dir_index(c, L, k);
        if (c->slot_of[d] == NOT_BUILT) {
            const int b = build(c, L, k);
            c->slot_of[d] = b == EXACT && L + 1 < LEVELS ? SPLIT : b;
        }
        slot = c->slot_of[d];
    }
    if (slot < 0) {
        c->st.exact_lookups++;
        return -1;
    }
    c->used_at[slot] = c->st.lookups;
    return slot;
}

int cpd_field_cache_count(const cpd_field_cache *c)
{
    return c->n;
}

void cpd_field_cache_stats_get(const cpd_field_cache *c, cpd_field_cache_stats *st)
{
    *st = c->st;
    st->lanes = c->lanes;
}
