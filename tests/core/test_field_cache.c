/* The field in theta (field_cache.h, docs/model.md §6 "The field in theta"):
 * - the bound holds everywhere, not only at the check points: at 1500 random angles over
 *   the paper's swing (and beyond), every node, every component of B and grad B is within
 *   1e-10 |B| + 1e-13 T (1e-10 max|G| + 1e-13 T / R) of the exact kernel, on the paper's case
 *   (the half), the generic kernel with a tilted magnet, a magnet off the plane (the whole
 *   bob), and magnets close to the path: at a 4-mm gap some pieces fail their check and
 *   are split, at 2.5 mm some of the finest fail too and those angles use the closed form;
 * - the check can fail: degree 3 or a tolerance below rounding gives exact pieces only;
 * - a value is a function of theta alone: a cache that evicts and rebuilds (the smallest
 *   memory allowed, angles in random order) gives the same bits as one that keeps every
 *   piece; the blocked evaluation the same bits as node by node, for any split; the
 *   AVX-512, AVX2 and plain C kernels the same bits (those the machine has);
 * - a turn later the same piece (theta modulo 2 pi), to rounding;
 * - too little memory for a quarter turn of pieces, or the magnet off: no cache;
 * - in the coupled step the torque from the cache is within 1e-9 of its scale
 *   sum V |r| |grad B| |M| (the field's 1e-10 carried through M and the force, with room for
 *   the norms) of the exact kernel's at the same theta and T, every step of a swing;
 * - the coupled run with the cache on 1, 2 and 3 threads gives the same bits. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "curiepend/field_cache.h"
#include "curiepend/step.h"

typedef struct field_ws {
    int n;
    const int *node;
    double *pos, *B, *G, *Bc, *Gc;
} field_ws;

static int ws_init(const cpd_model *m, field_ws *w)
{
    w->n = m->mirror ? m->mirror_nhalf : m->grid.n;
    w->node = m->mirror ? m->mirror_node : NULL;
    const size_t n = (size_t)w->n;
    w->pos = malloc(3 * n * sizeof(double));
    w->B = malloc(3 * n * sizeof(double));
    w->G = malloc(9 * n * sizeof(double));
    w->Bc = malloc(3 * n * sizeof(double));
    w->Gc = malloc(9 * n * sizeof(double));
    return w->pos && w->B && w->G && w->Bc && w->Gc;
}

static void ws_free(field_ws *w)
{
    free(w->pos), free(w->B), free(w->G), free(w->Bc), free(w->Gc);
}

static double max_abs(const double *v, int n)
{
    double a = 0.0;
    for (int i = 0; i < n; i++)
        a = fmax(a, fabs(v[i]));
    return a;
}

/* the worst |cache - exact| / tolerance over the nodes at theta (w->Bc, w->Gc: the cache) */
static double ratio_at(const cpd_model *m, field_ws *w, double theta_rad, const cpd_field_cache_opts *o)
{
    cpd_model_node_positions_of(m, theta_rad, w->n, w->node, w->pos);
    cpd_magnet_field_grad_n(&m->magnet, w->n, w->pos, w->B, w->G);
    double worst = 0.0;
    for (int u = 0; u < w->n; u++) {
        const double *B = w->B + 3 * u, *G = w->G + 9 * u, *b = w->Bc + 3 * u, *g = w->Gc + 9 * u;
        const double tb = o->rel_tol * sqrt(B[0] * B[0] + B[1] * B[1] + B[2] * B[2]) + o->abs_tol_T;
        const double tg = o->rel_tol * max_abs(G, 9) + o->abs_tol_T / m->R_m;
        for (int i = 0; i < 3; i++)
            worst = fmax(worst, fabs(b[i] - B[i]) / tb);
        for (int i = 0; i < 9; i++)
            worst = fmax(worst, fabs(g[i] - G[i]) / tg);
    }
    return worst;
}

static double urand(unsigned *state)
{
    *state = *state * 1664525u + 1013904223u;
    return (*state >> 8) * (1.0 / 16777216.0);
}

/* 1500 random angles in [lo, hi] deg: the bound everywhere a piece is kept */
/* expect: 0 every piece passes at the first width, 1 some are split and every angle comes
 * from a finer piece, 2 some angles fail at the finest width too (the closed form) */
static void bound_case(const char *what, cpd_scenario *sc, int generic, double lo_deg, double hi_deg,
                       int expect)
{
    cpd_model m;
    cpd_status st = cpd_model_create(sc, &m);
    CHECK(st.code == 0, "%s: %s", what, st.msg);
    if (st.code)
        return;
    if (generic)
        m.magnet.fast_axis = 0; /* the generic kernel (all sums, rotations) */
    field_ws w;
    cpd_field_cache *c = NULL;
    const cpd_field_cache_opts o = cpd_field_cache_defaults(64);
    CHECK(ws_init(&m, &w), "%s: memory", what);
    st = cpd_field_cache_create(&m, &o, &c);
    CHECK(st.code == 0 && c, "%s: cache: %s", what, st.msg);
    double worst = 0.0;
    long kept = 0, exact = 0;
    unsigned seed = 12345u;
    for (int k = 0; c && k < 1500; k++) {
        const double th = (lo_deg + (hi_deg - lo_deg) * urand(&seed)) * M_PI / 180.0;
        const int piece = cpd_field_cache_piece(c, th);
        if (piece < 0) {
            exact++;
            continue;
        }
        kept++;
        cpd_field_cache_eval(c, piece, th, 0, w.n, w.Bc, w.Gc);
        worst = fmax(worst, ratio_at(&m, &w, th, &o));
    }
    cpd_field_cache_stats cs = { 0 };
    if (c)
        cpd_field_cache_stats_get(c, &cs);
    printf(
        "%s: %d nodes, %ld pieces built (%ld exact), %ld of 1500 angles from the cache: worst error %.3g of "
        "the tolerance (kept pieces' check points %.3g of half of it)\n",
        what, w.n, cs.builds, cs.exact_pieces, kept, worst, cs.worst_ratio);
    CHECK(worst <= 1.0, "%s: error %.3g of the tolerance", what, worst);
    CHECK(kept > 0, "%s: no angle from the cache", what);
    CHECK(expect == 0 ? cs.exact_pieces == 0 : cs.exact_pieces > 0, "%s: %ld pieces failed", what,
          cs.exact_pieces);
    CHECK(expect == 2 ? exact > 0 : exact == 0, "%s: %ld angles exact", what, exact);
    cpd_field_cache_destroy(c);
    ws_free(&w);
    cpd_model_destroy(&m);
}

static void test_bound(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    bound_case("paper's case, the half", &sc, 0, -40.0, 40.0, 0);
    cpd_scenario_defaults(&sc);
    sc.direction = 0; /* J along +x */
    sc.tilt_deg = 17.0;
    bound_case("J along x, tilted 17 deg, generic kernel", &sc, 1, -10.0, 40.0, 0);
    cpd_scenario_defaults(&sc);
    sc.gap_m = 0.004; /* the bob passes 4 mm from the magnet: the field varies fast there */
    bound_case("gap 4 mm", &sc, 0, 0.0, 40.0, 1);
    sc.gap_m = 0.0025;
    bound_case("gap 2.5 mm", &sc, 0, 0.0, 40.0, 2);
}

/* a magnet off the plane of motion: the whole bob's list (the model is not mirrored) */
static void test_whole_bob(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    cpd_model m;
    cpd_status st = cpd_model_create(&sc, &m);
    CHECK(st.code == 0, "%s", st.msg);
    if (st.code)
        return;
    m.magnet.center_m[2] = 3e-3;
    m.mirror = 0;
    field_ws w;
    CHECK(ws_init(&m, &w), "memory");
    const cpd_field_cache_opts o = cpd_field_cache_defaults(256);
    cpd_field_cache *c = NULL;
    st = cpd_field_cache_create(&m, &o, &c);
    CHECK(st.code == 0 && c && w.n == m.grid.n, "whole-bob cache: %s", st.msg);
    double worst = 0.0;
    unsigned seed = 777u;
    for (int k = 0; c && k < 400; k++) {
        const double th = (-5.0 + 40.0 * urand(&seed)) * M_PI / 180.0;
        const int piece = cpd_field_cache_piece(c, th);
        CHECK(piece >= 0, "off the plane: theta %.4f exact", th);
        if (piece < 0)
            continue;
        cpd_field_cache_eval(c, piece, th, 0, w.n, w.Bc, w.Gc);
        worst = fmax(worst, ratio_at(&m, &w, th, &o));
    }
    printf("magnet 3 mm off the plane, the whole bob (%d nodes): worst error %.3g of the tolerance\n", w.n,
           worst);
    CHECK(worst <= 1.0, "off the plane: error %.3g of the tolerance", worst);
    cpd_field_cache_destroy(c);
    ws_free(&w);
    cpd_model_destroy(&m);
}

/* the check fails when the interpolant cannot meet the tolerance */
static void test_check_fails(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    cpd_model m;
    if (cpd_model_create(&sc, &m).code)
        return;
    struct {
        const char *what;
        int degree;
        double rel_tol;
    } cases[] = { { "degree 3", 3, CPD_FIELD_CACHE_REL_TOL }, { "tolerance 1e-18", 12, 1e-18 } };
    for (int k = 0; k < 2; k++) {
        cpd_field_cache_opts o = cpd_field_cache_defaults(64);
        o.degree = cases[k].degree;
        o.rel_tol = cases[k].rel_tol;
        o.abs_tol_T = 0.0;
        cpd_field_cache *c = NULL;
        cpd_status st = cpd_field_cache_create(&m, &o, &c);
        CHECK(st.code == 0 && c, "%s: %s", cases[k].what, st.msg);
        int kept = 0;
        for (double th = 10.0; c && th <= 35.0; th += 0.5)
            kept += cpd_field_cache_piece(c, th * M_PI / 180.0) >= 0;
        cpd_field_cache_stats cs = { 0 };
        if (c)
            cpd_field_cache_stats_get(c, &cs);
        printf("%s: %ld pieces built, %ld failed their check (worst %.3g of half the tolerance)\n",
               cases[k].what, cs.builds, cs.exact_pieces, cs.worst_ratio);
        CHECK(kept == 0 && cs.exact_pieces == cs.builds && cs.builds > 0, "%s: %d angles kept", cases[k].what,
              kept);
        cpd_field_cache_destroy(c);
    }
    cpd_field_cache_opts o = cpd_field_cache_defaults(64);
    o.degree = 0;
    cpd_field_cache *c = NULL;
    CHECK(cpd_field_cache_create(&m, &o, &c).code == CPD_ERR_INPUT && !c, "degree 0 refused");
    cpd_model_destroy(&m);
}

/* values depend on theta alone: eviction, order and blocking change no bit */
static void test_pure(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    cpd_model m;
    if (cpd_model_create(&sc, &m).code)
        return;
    field_ws w;
    CHECK(ws_init(&m, &w), "memory");
    const int n = w.n;
    const size_t piece = cpd_field_cache_piece_bytes(n, CPD_FIELD_CACHE_DEGREE);
    /* just a quarter turn of pieces: the smallest cache made */
    const double small_MiB = (double)(piece * (CPD_FIELD_CACHE_PIECES_PER_TURN / 4)) / 1048576.0 + 1e-3;
    cpd_field_cache_opts ob = cpd_field_cache_defaults(1024), os = cpd_field_cache_defaults(small_MiB);
    cpd_field_cache *big = NULL, *small = NULL;
    cpd_field_cache_create(&m, &ob, &big);
    cpd_field_cache_create(&m, &os, &small);
    CHECK(big && small, "caches made");
    os.max_bytes -= piece;
    cpd_field_cache *none = NULL;
    CHECK(cpd_field_cache_create(&m, &os, &none).code == 0 && !none,
          "less than a quarter turn of memory: no cache");
    CHECK(cpd_field_cache_reserve_bytes(&m, &os) == 0, "no cache: nothing reserved");
    cpd_field_cache_stats sb = { 0 };
    if (big)
        cpd_field_cache_stats_get(big, &sb);
    CHECK(cpd_field_cache_reserve_bytes(&m, &ob) == (size_t)sb.slots * piece &&
              sb.slots == CPD_FIELD_CACHE_PIECES_PER_TURN,
          "the reserve counts a turn's pieces: %zu bytes, %d slots", cpd_field_cache_reserve_bytes(&m, &ob),
          sb.slots);
    double *B2 = malloc(3 * (size_t)n * sizeof(double)), *G2 = malloc(9 * (size_t)n * sizeof(double));
    int same = 1, same_split = 1;
    unsigned seed = 99u;
    for (int k = 0; big && small && k < 600; k++) {
        /* the big cache in ascending order, the small one at random over 160 degrees */
        const double thb = (-80.0 + 160.0 * k / 600.0) * M_PI / 180.0;
        const double ths = (-80.0 + 160.0 * urand(&seed)) * M_PI / 180.0;
        (void)cpd_field_cache_piece(big, thb);
        const int ps = cpd_field_cache_piece(small, ths);
        const int pb = cpd_field_cache_piece(big, ths);
        if (ps < 0 || pb < 0)
            continue;
        cpd_field_cache_eval(big, pb, ths, 0, n, w.Bc, w.Gc);
        cpd_field_cache_eval(small, ps, ths, 0, n, B2, G2);
        same &= !memcmp(w.Bc, B2, 3 * (size_t)n * sizeof(double)) &&
                !memcmp(w.Gc, G2, 9 * (size_t)n * sizeof(double));
        /* in two uneven parts (the block of four and the node-by-node tail) */
        const int cut = 1 + k % 7;
        cpd_field_cache_eval(small, ps, ths, 0, cut, B2, G2);
        cpd_field_cache_eval(small, ps, ths, cut, n, B2, G2);
        same_split &= !memcmp(w.Bc, B2, 3 * (size_t)n * sizeof(double)) &&
                      !memcmp(w.Gc, G2, 9 * (size_t)n * sizeof(double));
    }
    cpd_field_cache_stats cs = { 0 };
    if (small)
        cpd_field_cache_stats_get(small, &cs);
    printf(
        "small cache (%d slots): %ld builds, %ld evictions; values equal to the big cache's: %d, split: %d\n",
        cs.slots, cs.builds, cs.evictions, same, same_split);
    CHECK(cs.evictions > 0, "the small cache evicted nothing");
    CHECK(same, "a rebuilt piece differs from the kept one");
    CHECK(same_split, "the evaluation depends on the split");
    /* a turn later: the same piece, to rounding */
    const double th = 23.3 * M_PI / 180.0;
    int p1 = big ? cpd_field_cache_piece(big, th) : -1;
    if (p1 >= 0)
        cpd_field_cache_eval(big, p1, th, 0, n, w.Bc, w.Gc);
    int p2 = big ? cpd_field_cache_piece(big, th + 2.0 * M_PI) : -1;
    if (p2 >= 0)
        cpd_field_cache_eval(big, p2, th + 2.0 * M_PI, 0, n, B2, G2);
    double d = 0.0;
    for (int i = 0; p1 >= 0 && p2 >= 0 && i < 3 * n; i++)
        d = fmax(d, fabs(w.Bc[i] - B2[i]) / (max_abs(w.Bc, 3 * n)));
    CHECK(p1 >= 0 && p1 == p2 && d < 1e-13, "a turn later: piece %d vs %d, B differs by %.3g", p1, p2, d);
    CHECK(big && cpd_field_cache_piece(big, NAN) < 0 && cpd_field_cache_piece(big, INFINITY) < 0,
          "a non-finite theta goes to the closed form");
    free(B2), free(G2);
    cpd_field_cache_destroy(big);
    cpd_field_cache_destroy(small);
    ws_free(&w);
    cpd_model_destroy(&m);
}

/* the evaluation kernels (8 lanes, 4, the plain C loop) give the same bits, whole and split */
static void test_kernels(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    cpd_model m;
    if (cpd_model_create(&sc, &m).code)
        return;
    const int n = m.mirror ? m.mirror_nhalf : m.grid.n;
    static const int caps[3] = { 0, 4, 1 };
    cpd_field_cache *c[3] = { NULL, NULL, NULL };
    int lanes[3] = { 0, 0, 0 };
    for (int k = 0; k < 3; k++) {
        cpd_field_cache_opts o = cpd_field_cache_defaults(64);
        o.lanes_max = caps[k];
        cpd_field_cache_create(&m, &o, &c[k]);
        CHECK(c[k] != NULL, "cache with at most %d lanes made", caps[k]);
        cpd_field_cache_stats st = { 0 };
        if (c[k])
            cpd_field_cache_stats_get(c[k], &st);
        lanes[k] = st.lanes;
    }
    CHECK(lanes[1] <= 4 && lanes[2] == 1, "lanes_max honoured: %d, %d", lanes[1], lanes[2]);
    double *B[3], *G[3];
    for (int k = 0; k < 3; k++) {
        B[k] = malloc(3 * (size_t)n * sizeof(double));
        G[k] = malloc(9 * (size_t)n * sizeof(double));
    }
    int same = 1, evals = 0;
    for (int a = 0; c[0] && c[1] && c[2] && a < 120; a++) {
        const double th = (-60.0 + a) * M_PI / 180.0 + 1e-3 * a;
        const int cut = 1 + a % 9;
        for (int k = 0; k < 3; k++) {
            const int pc = cpd_field_cache_piece(c[k], th);
            if (pc < 0)
                break;
            if (k == 2) { /* split: the blocks of four and the node-by-node tails */
                cpd_field_cache_eval(c[k], pc, th, 0, cut, B[k], G[k]);
                cpd_field_cache_eval(c[k], pc, th, cut, n, B[k], G[k]);
            } else {
                cpd_field_cache_eval(c[k], pc, th, 0, n, B[k], G[k]);
            }
            if (k > 0)
                same &= !memcmp(B[0], B[k], 3 * (size_t)n * sizeof(double)) &&
                        !memcmp(G[0], G[k], 9 * (size_t)n * sizeof(double));
            evals += k == 2;
        }
    }
    printf("kernels of %d, %d and %d lanes: %d angles, the same bits: %d\n", lanes[0], lanes[1], lanes[2],
           evals, same);
    CHECK(evals == 120, "every angle cached (%d of 120)", evals);
    CHECK(same, "the evaluation kernels differ");
    for (int k = 0; k < 3; k++) {
        free(B[k]), free(G[k]);
        cpd_field_cache_destroy(c[k]);
    }
    cpd_model_destroy(&m);
}

/* the torque of the coupled step against the exact kernel's at the same theta and T */
static void test_torque(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    cpd_model m;
    cpd_state s, x;
    if (cpd_model_create(&sc, &m).code)
        return;
    cpd_status st = cpd_state_create(&m, &s);
    CHECK(st.code == 0 && s.field_cache, "a stepped state has the cache: %s", st.msg);
    st = cpd_state_create_static(&m, &x);
    CHECK(st.code == 0 && !x.field_cache, "a static state has none: %s", st.msg);
    double worst = 0.0;
    const int nsteps = 700; /* a swing of the paper's case through the magnet's pull */
    for (int k = 0; k < nsteps && !st.code; k++) {
        const double th = s.theta_rad;
        st = cpd_step(&m, &s);
        if (st.code)
            break;
        double F[3], tau;
        memcpy(x.Mabs_A_m, s.Mabs_A_m, sizeof(double) * (size_t)m.grid.n); /* the same warm start */
        cpd_step_magnetics(&m, &x, th, s.T_K, F, &tau);
        double scale = 0.0;
        for (int i = 0; i < m.grid.n; i++) {
            const double *p = x.pos_m + 3 * i, *M = x.M_A_m + 3 * i, *G = x.G_T_m + 9 * i;
            double g2 = 0.0;
            for (int j = 0; j < 9; j++)
                g2 += G[j] * G[j];
            scale += m.grid.volume_m3[i] * hypot(p[0], p[1]) * sqrt(g2) *
                     sqrt(M[0] * M[0] + M[1] * M[1] + M[2] * M[2]);
        }
        worst = fmax(worst, fabs(s.diag.tau_mag_Nm - tau) / scale);
    }
    cpd_field_cache_stats cs = { 0 };
    if (s.field_cache)
        cpd_field_cache_stats_get(s.field_cache, &cs);
    printf("coupled step, %d steps: |tau(cache) - tau(exact)| <= %.3g of sum V |r| |grad B| |M|; %ld pieces, "
           "%ld lookups exact\n",
           nsteps, worst, cs.builds, cs.exact_lookups);
    CHECK(st.code == 0, "%s", st.msg);
    CHECK(worst <= 1e-9, "torque off by %.3g of its scale", worst);
    CHECK(cs.builds > 0 && cs.exact_lookups == 0, "the step used the cache: %ld builds", cs.builds);
    cpd_state_destroy(&x);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
}

/* the coupled run with the cache on 1, 2 and 3 threads: the same bits */
static void test_threads(void)
{
    cpd_model m[3];
    cpd_state s[3];
    int ok[3] = { 0 };
    for (int t = 0; t < 3; t++) {
        cpd_scenario sc;
        cpd_scenario_defaults(&sc);
        sc.threads = t + 1;
        ok[t] = cpd_model_create(&sc, &m[t]).code == 0 && cpd_state_create(&m[t], &s[t]).code == 0;
        CHECK(ok[t] && s[t].field_cache, "%d threads: made, with the cache", t + 1);
    }
    if (!(ok[0] && ok[1] && ok[2]))
        return;
    cpd_status st = cpd_ok();
    for (int k = 0; k < 400 && !st.code; k++)
        for (int t = 0; t < 3 && !st.code; t++)
            st = cpd_step(&m[t], &s[t]);
    CHECK(st.code == 0, "%s", st.msg);
    const size_t n = (size_t)m[0].grid.n;
    for (int t = 1; t < 3; t++)
        CHECK(s[t].theta_rad == s[0].theta_rad && s[t].diag.tau_mag_Nm == s[0].diag.tau_mag_Nm &&
                  !memcmp(s[t].T_K, s[0].T_K, n * sizeof(double)) &&
                  !memcmp(s[t].M_A_m, s[0].M_A_m, 3 * n * sizeof(double)),
              "%d threads against 1: not the same bits", t + 1);
    for (int t = 0; t < 3; t++) {
        cpd_state_destroy(&s[t]);
        cpd_model_destroy(&m[t]);
    }
}

int main(void)
{
    test_bound();
    test_whole_bob();
    test_check_fails();
    test_pure();
    test_kernels();
    test_torque();
    test_threads();
    return check_exit("test_field_cache");
}
