/* Implicit conduction in the bob (docs/model.md §3, eq:heat-equation, eq:boundary-conditions,
 * eq:D_terms): backward Euler on the grid of grid.c.
 *
 * Per step, with T* the radiation linearization point on the surface,
 *   (C/dt + K + S*) T' = C/dt T + b*,
 *   C  = rho cp V                                      (diagonal)
 *   K  = sum over edges k g (e_a - e_b)(e_a - e_b)'   (symmetric, zero row sums)
 *   S* = diag A_s (h_s + 4 eps sigma T*^3)            (surface nodes)
 *   b* = A_s (q_in + h_s T_inf + eps sigma (3 T*^4 + T_inf^4))
 * i.e. -k dT/dr = -q_in + h (T - T_inf) + eps sigma (T^4 - T_inf^4) with the quartic
 * replaced by its tangent at T*.  Picard: T* = T^n first, then the latest iterate, until
 * the surface moves less than picard_tol_K between linearization point and solution.
 *
 * The system is solved for the increment d = T' - T, A d = b* - (K + S*) T.  Its
 * right-hand side has the size of the step's heat flows, not of C/dt T (about 1e6 times
 * larger here), so a relative CG residual of solver.cg_rtol (default 1e-11) leaves an
 * energy residual of that relative size, far below the balance terms; the floor is then the rounding of T'
 * itself (eps |T| per node against a step change of ~1e-3 K: ~1e-12 relative).
 *
 * Solver.  A differs from the reference A_ref = C/dt + K + S_ref (S_ref from h_ref,
 * T_ref and the emissivity of the params) only on the surface diagonal, by a small
 * fraction of C/dt there (2 dt (h + 4 eps sigma T^3)/(rho cp dr) ~ 1e-5 by default), so
 * conjugate gradients on A preconditioned by A_ref^{-1} needs 1-3 iterations (2 per step
 * in the paper's run at the default cg_rtol).
 *
 * A_ref^{-1} is applied exactly through the rotational symmetry of the grid: volumes,
 * conductances and S_ref depend on (r, gamma) only, so an orthonormal real DFT over phi
 * on every ring block-diagonalizes A_ref into one (r, gamma) system per azimuthal
 * wavenumber m = 0 .. nphi/2 (the azimuthal edges add 2 (1 - cos(2 pi m/nphi)) k g to
 * the diagonal; the caps and the centre couple to the phi-mean only, i.e. to m = 0).
 * Each of these small SPD systems is factored once by CHOLMOD (simplicial LL', AMD) at
 * create; the factors are copied, so a step calls no library and allocates nothing.
 * Why not one factor of the 3-D matrix: at the default mesh (9 x 13 x 24, 2129 nodes,
 * docs/model.md §3) its factor holds nnz(L) = 128k and one solve takes ~0.3 ms, two or
 * three per step; the mode factors hold 7k nonzeros, and a whole step (DFT + mode
 * solves + inverse DFT inside 2 CG iterations at the default solver.cg_rtol = 1e-11)
 * takes ~57 us (`curiepend bench`, 2-core machine, -O2).
 *
 * The mirror half (docs/model.md §5 "Mirror symmetry").  The grid maps onto itself under
 * z -> -z (ring j <-> ngamma-1-j at the same phi, north cap <-> south cap), and so does A
 * when h is symmetric (q_in is uniform).  For a symmetric T_old the right-hand side and
 * the solution are symmetric, and so is every CG iterate: x is then its half z >= 0
 * (the centre, the north caps, the rings j <= (ngamma-1)/2; the equator ring, ngamma odd,
 * is its own image).  On those vectors
 *   - A x is A's rows of the half with each column of the other half read at its image
 *     (the equator ring's two polar neighbours become one, weight summed; for even ngamma
 *     the edge between the two middle rings joins a node to its image and drops out);
 *   - the whole bob's inner product is sum w_u a_u b_u with w = 2 off the plane, 1 on it;
 *     A restricted so is self-adjoint in it, and so is A_ref^{-1};
 *   - A_ref^{-1}: the DFT over phi commutes with the mirror, so every mode's coefficient
 *     vector is symmetric in gamma and the mode system folds the same way: F y = x with
 *     F(a, c) = A_m(a, c) + A_m(a, image c).  W F (W the weights) is symmetric positive
 *     definite; it is factored once at create like the whole modes, and the step solves
 *     (W F) y = W x.
 * PCG with these three is the whole solve's PCG on symmetric vectors, the same iterates
 * up to rounding (the sums run in another order), at about half the work.  T_old must be
 * symmetric bit for bit and h to CPD_THERMAL_MIRROR_H_RTOL, checked every step; the half's
 * result is copied to the images, so a symmetric run stays symmetric exactly.
 *
 * The quarter: the same for x -> -x (material frame) on top, see quarter_setup. */
#include "curiepend/thermal.h"

#include <cholmod.h>
#include <fftw3.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* two doubles as one value: the (cos, sin) pair of a wavenumber moves together through
 * the transform and the mode solves (GCC/Clang vector extension) */
typedef double v2d __attribute__((vector_size(16)));

/* the whole-bob and the half's solves differ only in these arrays and the weights; the
 * functions that use them are inlined once per kind, so the whole bob's path computes
 * exactly what it did before the half existed */
#define CPD_INLINE static inline __attribute__((always_inline))

/* the dense transform's second fold has (nphi/2 - 1)/2 pairs: at most 15 (nphi <= 64) */
#define DENSE_K2_MAX ((CPD_THERMAL_DENSE_MAX_NPHI / 2 - 1) / 2 + 1)

/* one system: the whole bob (node order) or the mirror half (unknown u = node[u]) */
typedef struct tsys {
    int n, fs, ns;     /* unknowns, first surface unknown, surface unknowns (the last ns) */
    double *wt;        /* half: inner-product weight, 2 off the plane z = 0, 1 on it (n); whole NULL */
    int *node, *image; /* half: each unknown's node and its image's (n); whole NULL */
    double *C;         /* rho cp V [J/K] (n) */
    double *Cdt;       /* C/dt [W/K] (n) */
    double *area;      /* surface area [m^2] (ns) */
    double area_total; /* sum of w area: the whole surface [m^2] */
    /* conduction, CSR without the diagonal: (K x)_u = sum w (x_u - x_c); the half's
     * columns are the half's unknowns (an image read at its half node) */
    int *rp, *ci; /* (n+1), (entries) */
    double *w;    /* k g [W/K] */
    double *dS;   /* S - S_ref of the current system on the surface [W/K] (ns) */
    /* A_ref^{-1} by azimuthal modes.  Factors L L' = P A_m P' with L strictly lower by
     * columns (diagonal inverted apart).  Mode 0 (rings, caps, centre) has its own; the
     * modes m = 1 .. nphi/2 (rings only) differ only on the diagonal, so they share one
     * pattern and ordering and are solved together, mode index innermost; the
     * alternating mode m = nphi/2 of an even nphi rides in the cos lane of the last. */
    int nrr, nsingle;            /* rings (all shells), caps and the centre */
    int *ringbase;               /* unknown of ring rho at k = 0 (nrr) */
    int *single;                 /* unknown of each cap and the centre, mode-0 unknown nrr + s (nsingle) */
    double *ring_wt, *single_wt; /* half: the weights of the mode unknowns (nrr), (nsingle); whole NULL */
    double *ring_buf;            /* FFT: ring values, ring after ring (nrr nphi), and their half-complex */
    double *ring_hc;             /* transforms (nrr nphi) */
    fftw_plan fwd, inv;          /* r2hc and hc2r of the nrr rings */
    int n0;                      /* mode 0: unknowns nrr + nsingle */
    int *pinv0, *Lp0, *Li0;      /* position of unknown u in the factor's order (n0), pattern */
    double *Lx0, *Linv0, *y0;
    int *pinvb, *Lpb, *Lib; /* the block: nrr unknowns */
    v2d *Lxb, *Linvb, *yb;  /* [entry or unknown][m - 1], both lanes the same for L (nblk each) */
    double factor_nnz;
    /* step workspace (n each) and surface scratch (ns each) */
    double *rhs, *d, *r, *z, *pv, *wv; /* wv = A_ref pv */
    double *kTs;                       /* (K T_old) on the surface */
    double *Ts;                        /* linearization point */
    double *To, *Tn, *h;               /* half: T_old, T_new (n) and h (ns) gathered; whole NULL */
    /* quarter only (NULL otherwise): each unknown's orbit under z -> -z and x -> -x, as
     * (node, z image, x image, both), repeats where a node is its own image (4n); the
     * half's unknown of each quarter unknown (n) and the quarter's of each half unknown
     * (half n); the preconditioner's vectors on the half (half n each) */
    int *orb, *hof, *qof;
    double *xh, *zh;
    /* quarter only, dense transform: a ring's x -> -x symmetric vector has no cos of an odd
     * m and no sin of an even m, so the live lane of mode m = 2q + 1 (sin) and of 2q + 2
     * (cos; the alternating mode when 2q + 2 = nphi/2) share pair q: the half's block
     * factors (Lxq per entry, Linvq per unknown, nq a pair each), the transform table
     * (Wq[q npair + k - 1], 0 in the alternating mode's lane) and the solve's vector (yq) */
    int nq;
    v2d *Lxq, *Linvq, *yq, *Wq;
} tsys;

struct cpd_thermal {
    int n, first_surface, nsurf;
    cpd_thermal_params p;
    double volume_total;
    double sref; /* S_ref / area = h_ref + 4 eps_ref sigma T_ref^3 [W/(m^2 K)] */
    /* the grid's (r, gamma, phi) layout (grid.h) */
    int nphi, nring, nshell, nsh; /* nsh = nr - 1 shells */
    int jh;                       /* rings per shell in the half: (ngamma - 1) / 2 */
    int npair;                    /* wavenumbers with a (cos, sin) pair: (nphi - 1) / 2 */
    int nblk;                     /* wavenumbers in the block: nphi / 2 */
    v2d *W;                       /* sqrt(2/N) (cos, sin)(2 pi m k / N), W[(m-1) npair + k-1] (npair^2) */
    v2d *fold;                    /* transform scratch (3 npair) */
    int use_fft;                  /* 1: FFTW real transforms over all rings at once, no W table */
    tsys whole;                   /* the bob */
    tsys half;                    /* the mirror half; n = 0 if the grid failed the symmetry check */
    tsys quarter;                 /* the half folded again by x -> -x (material frame); n = 0 if none */
};

/* FFTW's planner is not thread-safe (its execution is): plans are made and destroyed
 * under this lock, so solvers may be created on several threads at once */
static pthread_mutex_t fft_planner_lock = PTHREAD_MUTEX_INITIALIZER;

static void fft_release(tsys *S)
{
    pthread_mutex_lock(&fft_planner_lock);
    if (S->fwd)
        fftw_destroy_plan(S->fwd);
    if (S->inv)
        fftw_destroy_plan(S->inv);
    pthread_mutex_unlock(&fft_planner_lock);
    fftw_free(S->ring_buf);
    fftw_free(S->ring_hc);
    S->fwd = S->inv = NULL;
    S->ring_buf = S->ring_hc = NULL;
}

/* one r2hc and one hc2r plan over the nrr rings, contiguous in ring_buf / ring_hc.
 * FFTW_ESTIMATE: no measurement, so the plan (and the bits) depend only on the sizes
 * and the machine, not on the timing of the moment */
static int fft_setup(int N, tsys *S)
{
    const int howmany = S->nrr;
    const size_t len = (size_t)N * (size_t)howmany;
    S->ring_buf = fftw_malloc(sizeof(double) * (len ? len : 1));
    S->ring_hc = fftw_malloc(sizeof(double) * (len ? len : 1));
    if (!S->ring_buf || !S->ring_hc)
        return -1;
    if (!howmany)
        return 0;
    const fftw_r2r_kind kf = FFTW_R2HC, ki = FFTW_HC2R;
    pthread_mutex_lock(&fft_planner_lock);
    S->fwd = fftw_plan_many_r2r(1, &N, howmany, S->ring_buf, NULL, 1, N, S->ring_hc, NULL, 1, N, &kf,
                                FFTW_ESTIMATE);
    S->inv = fftw_plan_many_r2r(1, &N, howmany, S->ring_hc, NULL, 1, N, S->ring_buf, NULL, 1, N, &ki,
                                FFTW_ESTIMATE);
    pthread_mutex_unlock(&fft_planner_lock);
    return S->fwd && S->inv ? 0 : -1;
}

static void tsys_free(tsys *S)
{
    free(S->pinv0), free(S->Lp0), free(S->Li0), free(S->Lx0), free(S->Linv0), free(S->y0);
    free(S->pinvb), free(S->Lpb), free(S->Lib), free(S->Lxb), free(S->Linvb), free(S->yb);
    free(S->wt), free(S->node), free(S->image);
    free(S->C), free(S->Cdt), free(S->area), free(S->rp), free(S->ci), free(S->w), free(S->dS);
    free(S->single), free(S->ringbase), free(S->ring_wt), free(S->single_wt);
    fft_release(S);
    free(S->rhs), free(S->d), free(S->r), free(S->z), free(S->pv), free(S->wv), free(S->kTs), free(S->Ts);
    free(S->To), free(S->Tn), free(S->h);
    free(S->orb), free(S->hof), free(S->qof), free(S->xh), free(S->zh);
    free(S->Lxq), free(S->Linvq), free(S->yq), free(S->Wq);
    memset(S, 0, sizeof *S);
}

static void thermal_free(cpd_thermal *th)
{
    if (!th)
        return;
    tsys_free(&th->whole);
    tsys_free(&th->half);
    tsys_free(&th->quarter);
    free(th->W), free(th->fold);
    free(th);
}

void cpd_thermal_destroy(cpd_thermal *th)
{
    thermal_free(th);
}

static cpd_status check_param(const char *name, double v, int positive)
{
    if (!isfinite(v) || (positive ? !(v > 0.0) : !(v >= 0.0)))
        return cpd_error(CPD_ERR_INPUT, "thermal: %s = %g is out of range: need a finite value %s 0", name, v,
                         positive ? ">" : ">=");
    return cpd_ok();
}

/* the step workspace of a system of S->n unknowns and S->ns surface unknowns */
static int tsys_alloc_work(tsys *S, int half)
{
    const size_t dn = sizeof(double) * (size_t)(S->n ? S->n : 1),
                 ds = sizeof(double) * (size_t)(S->ns ? S->ns : 1);
    S->rhs = malloc(dn), S->d = malloc(dn), S->r = malloc(dn), S->z = malloc(dn);
    S->pv = malloc(dn), S->wv = malloc(dn);
    S->dS = malloc(ds), S->kTs = malloc(ds), S->Ts = malloc(ds);
    int ok = S->rhs && S->d && S->r && S->z && S->pv && S->wv && S->dS && S->kTs && S->Ts;
    if (half) {
        S->To = malloc(dn), S->Tn = malloc(dn), S->h = malloc(ds);
        ok = ok && S->To && S->Tn && S->h;
    }
    return ok ? 0 : -1;
}

/* ring (returns -1, sets rho = (i-1) nring + j-1 and k) or cap/centre (returns s) */
static int classify(const cpd_thermal *th, int node, int *rho, int *k)
{
    if (node == 0)
        return 2 * th->nsh;
    int i = 1 + (node - 1) / th->nshell, l = (node - 1) % th->nshell;
    if (l == 0)
        return 2 * (i - 1);
    if (l == th->nshell - 1)
        return 2 * (i - 1) + 1;
    *rho = (i - 1) * th->nring + (l - 1) / th->nphi;
    *k = (l - 1) % th->nphi;
    return -1;
}

/* node of ring rho, k = 0 */
static int ring_node(const cpd_thermal *th, int rho)
{
    int i = 1 + rho / th->nring, j = 1 + rho % th->nring;
    return 1 + (i - 1) * th->nshell + 1 + (j - 1) * th->nphi;
}

/* the ring part of every mode m >= 1, from one pass over the edges: the additions to the
 * diagonal in edge order (lam w for azimuthal edges, w otherwise) and the off-diagonal
 * entries, so that assembling a mode costs O(rings + entries), not O(edges), and adds
 * the same numbers in the same order as the pass over the edges for that mode */
typedef struct mode_asm {
    int nev, noff;
    int *ev_rho, *off_a, *off_b;
    double *ev_w, *off_w;
    unsigned char *ev_az;
} mode_asm;

static void mode_asm_free(mode_asm *a)
{
    free(a->ev_rho), free(a->off_a), free(a->off_b), free(a->ev_w), free(a->off_w), free(a->ev_az);
}

static int mode_asm_build(const cpd_thermal *th, const cpd_grid *g, mode_asm *a)
{
    const size_t ne = (size_t)g->nedge + 1;
    memset(a, 0, sizeof *a);
    a->ev_rho = malloc(sizeof(int) * 2 * ne), a->ev_w = malloc(sizeof(double) * 2 * ne);
    a->ev_az = malloc(2 * ne);
    a->off_a = malloc(sizeof(int) * ne), a->off_b = malloc(sizeof(int) * ne),
    a->off_w = malloc(sizeof(double) * ne);
    if (!a->ev_rho || !a->ev_w || !a->ev_az || !a->off_a || !a->off_b || !a->off_w)
        return -1;
    for (int e = 0; e < g->nedge; e++) {
        int ra = 0, ka = 0, rb = 0, kb = 0;
        int sa = classify(th, g->edge_a[e], &ra, &ka), sb = classify(th, g->edge_b[e], &rb, &kb);
        double w = th->p.k_W_mK * g->edge_g_m[e];
#define EVENT(R, W, AZ) (a->ev_rho[a->nev] = (R), a->ev_w[a->nev] = (W), a->ev_az[a->nev++] = (AZ))
        if (sa < 0 && sb < 0 && ra == rb) {
            if ((ka == 0 && kb == 1) || (ka == 1 && kb == 0))
                EVENT(ra, w, 1);
        } else if (sa < 0 && sb < 0) {
            if (ka == 0) {
                EVENT(ra, w, 0);
                EVENT(rb, w, 0);
                a->off_a[a->noff] = ra < rb ? ra : rb;
                a->off_b[a->noff] = ra < rb ? rb : ra;
                a->off_w[a->noff++] = -w;
            }
        } else if (!(sa >= 0 && sb >= 0)) {
            int rho = sa >= 0 ? rb : ra, k = sa >= 0 ? kb : ka;
            if (k == 0)
                EVENT(rho, w, 0);
        }
#undef EVENT
    }
    return 0;
}

/* mode m of A_ref, the whole bob's: upper triangle and diagonal as triplets (duplicates
 * summed by CHOLMOD); NULL when out of memory */
static cholmod_triplet *assemble_mode(const cpd_thermal *th, const cpd_grid *g, const double *dref, int m,
                                      const mode_asm *as, cholmod_common *cc)
{
    const tsys *S = &th->whole;
    const int nm = S->nrr + (m == 0 ? S->nsingle : 0), N = th->nphi;
    const double lam = 2.0 * (1.0 - cos(2.0 * M_PI * m / N)), sqN = sqrt((double)N);
    const size_t cap = (size_t)nm + (m > 0 && as ? (size_t)as->noff : (size_t)g->nedge);
    cholmod_triplet *t = cholmod_allocate_triplet(nm, nm, cap, 1, CHOLMOD_REAL, cc);
    double *diag = calloc((size_t)nm, sizeof(double));
    if (!t || !diag) {
        cholmod_free_triplet(&t, cc);
        free(diag);
        return NULL;
    }
    int *ti = t->i, *tj = t->j;
    double *tx = t->x;
    size_t nz = 0;
#define OFFDIAG(A, B, V)                \
    do {                                \
        ti[nz] = (A) < (B) ? (A) : (B); \
        tj[nz] = (A) < (B) ? (B) : (A); \
        tx[nz++] = (V);                 \
    } while (0)
    for (int rho = 0; rho < S->nrr; rho++)
        diag[rho] = dref[ring_node(th, rho)];
    if (m == 0)
        for (int s = 0; s < S->nsingle; s++)
            diag[S->nrr + s] = dref[S->single[s]];
    if (m > 0 && as) {
        for (int v = 0; v < as->nev; v++)
            diag[as->ev_rho[v]] += as->ev_az[v] ? lam * as->ev_w[v] : as->ev_w[v];
        for (int v = 0; v < as->noff; v++) {
            ti[nz] = as->off_a[v];
            tj[nz] = as->off_b[v];
            tx[nz++] = as->off_w[v];
        }
    }
    for (int e = 0; e < g->nedge && !(m > 0 && as); e++) {
        int ra = 0, ka = 0, rb = 0, kb = 0;
        int sa = classify(th, g->edge_a[e], &ra, &ka), sb = classify(th, g->edge_b[e], &rb, &kb);
        double w = th->p.k_W_mK * g->edge_g_m[e];
        if (sa < 0 && sb < 0 && ra == rb) { /* azimuthal: once per ring, the (0,1) edge */
            if ((ka == 0 && kb == 1) || (ka == 1 && kb == 0))
                diag[ra] += lam * w;
        } else if (sa < 0 && sb < 0) { /* radial or polar at equal phi: the k = 0 copy */
            if (ka == 0) {
                diag[ra] += w, diag[rb] += w;
                OFFDIAG(ra, rb, -w);
            }
        } else if (sa >= 0 && sb >= 0) { /* centre - cap */
            if (m == 0) {
                diag[S->nrr + sa] += w, diag[S->nrr + sb] += w;
                OFFDIAG(S->nrr + sa, S->nrr + sb, -w);
            }
        } else { /* cap or centre - ring: couples to the phi-mean (sqrt(N) q_0) only */
            int s = sa >= 0 ? sa : sb, rho = sa >= 0 ? rb : ra, k = sa >= 0 ? kb : ka;
            if (m == 0)
                diag[S->nrr + s] += w;
            if (k == 0) {
                diag[rho] += w;
                if (m == 0)
                    OFFDIAG(rho, S->nrr + s, -sqN * w);
            }
        }
    }
#undef OFFDIAG
    for (int i = 0; i < nm; i++) {
        ti[nz] = tj[nz] = i;
        tx[nz++] = diag[i];
    }
    free(diag);
    t->nnz = nz;
    return t;
}

/* a whole mode unknown (ring rho < nrr, else single nrr + s) -> the half's unknown that
 * holds it or its image; *own = 1 if it is that unknown itself (not an image) */
static int half_unknown(const cpd_thermal *th, int u, int *own)
{
    const int nrr = th->whole.nrr, nrr_h = th->half.nrr;
    if (u < nrr) {
        const int i0 = u / th->nring, j0 = u % th->nring;
        *own = j0 < th->jh;
        return i0 * th->jh + (j0 < th->jh ? j0 : th->nring - 1 - j0);
    }
    const int s = u - nrr;
    if (s == 2 * th->nsh) { /* the centre */
        *own = 1;
        return nrr_h + th->nsh;
    }
    *own = s % 2 == 0; /* the north cap; the south cap is its image */
    return nrr_h + s / 2;
}

/* the weight of a half mode unknown (the inner product's: 2 off the plane, 1 on it) */
static double half_unknown_wt(const cpd_thermal *th, int uh)
{
    const int nrr_h = th->half.nrr;
    return uh < nrr_h ? th->half.ring_wt[uh] : th->half.single_wt[uh - nrr_h];
}

/* W F of a whole mode matrix t (upper triangle, docs above): row a of the half takes the
 * whole row a with each column c read at the half's unknown of c, times the weight of a;
 * the upper triangle of that is kept (the lower one is its mirror to rounding) */
static cholmod_triplet *fold_mode(const cpd_thermal *th, const cholmod_triplet *t, int m, cholmod_common *cc)
{
    const int nm = th->half.nrr + (m == 0 ? th->half.nsingle : 0);
    cholmod_triplet *f = cholmod_allocate_triplet(nm, nm, 2 * t->nnz + 1, 1, CHOLMOD_REAL, cc);
    if (!f)
        return NULL;
    const int *ti = t->i, *tj = t->j;
    const double *tx = t->x;
    int *fi = f->i, *fj = f->j;
    double *fx = f->x;
    size_t nz = 0;
    for (size_t q = 0; q < t->nnz; q++) {
        for (int dir = 0; dir < (ti[q] == tj[q] ? 1 : 2); dir++) {
            const int row = dir ? tj[q] : ti[q], col = dir ? ti[q] : tj[q];
            int own_r = 0, own_c = 0;
            const int hr = half_unknown(th, row, &own_r), hc = half_unknown(th, col, &own_c);
            if (!own_r || hr > hc)
                continue;
            fi[nz] = hr, fj[nz] = hc;
            fx[nz++] = half_unknown_wt(th, hr) * tx[q];
        }
    }
    f->nnz = nz;
    return f;
}

/* factor one mode's triplets: simplicial, packed LL' with the diagonal first in each
 * column (the form the solves read) */
static cpd_status factor_triplet(cholmod_triplet *t, int m, const char *what, cholmod_common *cc,
                                 cholmod_factor **out)
{
    *out = NULL;
    const int nm = (int)t->nrow;
    cholmod_sparse *A = cholmod_triplet_to_sparse(t, t->nnz, cc);
    cholmod_factor *L = A ? cholmod_analyze(A, cc) : NULL;
    if (L)
        cholmod_factorize(A, L, cc);
    cholmod_free_sparse(&A, cc);
    if (!L || cc->status != CHOLMOD_OK) {
        int s = cc->status, col = L ? (int)L->minor : -1;
        cholmod_free_factor(&L, cc);
        if (s == CHOLMOD_NOT_POSDEF)
            return cpd_error(
                CPD_ERR_RUNTIME,
                "thermal: the conduction matrix is not positive definite (%s mode %d, column %d)", what, m,
                col);
        return cpd_error(CPD_ERR_RUNTIME, "thermal: CHOLMOD factorization failed (%s mode %d, status %d)",
                         what, m, s);
    }
    int ok = cholmod_change_factor(CHOLMOD_REAL, 1, 0, 1, 1, L, cc) && L->is_ll && !L->is_super;
    for (int j = 0; ok && j < nm; j++)
        ok = ((const int *)L->i)[((const int *)L->p)[j]] == j;
    if (!ok) {
        int s = cc->status;
        cholmod_free_factor(&L, cc);
        return cpd_error(CPD_ERR_RUNTIME,
                         "thermal: CHOLMOD could not convert the factor (%s mode %d, status %d)", what, m, s);
    }
    *out = L;
    return cpd_ok();
}

/* copy the factor of mode 0 into S */
static cpd_status store_mode0(tsys *S, const cholmod_factor *L)
{
    const int n0 = S->n0 = S->nrr + S->nsingle;
    const int *Lp = L->p, *Li = L->i, *Pm = L->Perm;
    const double *Lx = L->x;
    size_t nnz = (size_t)Lp[n0] - (size_t)n0; /* strictly lower */
    S->factor_nnz += (double)Lp[n0];
    S->pinv0 = malloc(sizeof(int) * (size_t)n0);
    S->Lp0 = malloc(sizeof(int) * ((size_t)n0 + 1));
    S->Li0 = malloc(sizeof(int) * (nnz ? nnz : 1));
    S->Lx0 = malloc(sizeof(double) * (nnz ? nnz : 1));
    S->Linv0 = malloc(sizeof(double) * (size_t)n0);
    S->y0 = malloc(sizeof(double) * (size_t)n0);
    if (!S->pinv0 || !S->Lp0 || !S->Li0 || !S->Lx0 || !S->Linv0 || !S->y0)
        return cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory for the factor of mode 0");
    size_t q = 0;
    for (int j = 0; j < n0; j++) {
        S->Linv0[j] = 1.0 / Lx[Lp[j]]; /* CHOLMOD keeps the diagonal first in a column */
        S->Lp0[j] = (int)q;
        for (int pp = Lp[j] + 1; pp < Lp[j + 1]; pp++) {
            S->Li0[q] = Li[pp];
            S->Lx0[q++] = Lx[pp];
        }
        S->pinv0[Pm[j]] = j;
    }
    S->Lp0[n0] = (int)q;
    return cpd_ok();
}

/* copy the factor of mode m >= 1 into S's block (the pattern from the first) */
static cpd_status store_block(tsys *S, int B, int m, const cholmod_factor *L)
{
    const int nb = S->nrr;
    const int *Lp = L->p, *Li = L->i, *Pm = L->Perm;
    const double *Lx = L->x;
    size_t nnz = (size_t)Lp[nb] - (size_t)nb;
    S->factor_nnz += (double)Lp[nb];
    if (m == 1) {
        S->pinvb = malloc(sizeof(int) * (size_t)nb);
        S->Lpb = malloc(sizeof(int) * ((size_t)nb + 1));
        S->Lib = malloc(sizeof(int) * (nnz ? nnz : 1));
        S->Lxb = malloc(sizeof(v2d) * (nnz ? nnz : 1) * (size_t)B);
        S->Linvb = malloc(sizeof(v2d) * (size_t)nb * (size_t)B);
        S->yb = malloc(sizeof(v2d) * (size_t)nb * (size_t)B);
        if (!S->pinvb || !S->Lpb || !S->Lib || !S->Lxb || !S->Linvb || !S->yb)
            return cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory for the azimuthal factors");
        size_t q = 0;
        for (int j = 0; j < nb; j++) {
            S->Lpb[j] = (int)q;
            for (int pp = Lp[j] + 1; pp < Lp[j + 1]; pp++)
                S->Lib[q++] = Li[pp];
            S->pinvb[Pm[j]] = j;
        }
        S->Lpb[nb] = (int)q;
    }
    /* same matrix pattern, same ordering, same factor pattern: checked, not assumed */
    int same = (size_t)S->Lpb[nb] == nnz;
    for (int j = 0; j < nb && same; j++) {
        same = S->pinvb[Pm[j]] == j && Lp[j + 1] - Lp[j] - 1 == S->Lpb[j + 1] - S->Lpb[j];
        for (int pp = Lp[j] + 1, q = S->Lpb[j]; same && pp < Lp[j + 1]; pp++, q++)
            same = Li[pp] == S->Lib[q];
    }
    if (!same)
        return cpd_error(CPD_ERR_RUNTIME, "thermal: the factor of azimuthal mode %d has another pattern", m);
    for (int j = 0; j < nb; j++) {
        double dj = 1.0 / Lx[Lp[j]];
        S->Linvb[(size_t)j * B + (m - 1)] = (v2d){ dj, dj };
        for (int pp = Lp[j] + 1, q = S->Lpb[j]; pp < Lp[j + 1]; pp++, q++)
            S->Lxb[(size_t)q * B + (m - 1)] = (v2d){ Lx[pp], Lx[pp] };
    }
    return cpd_ok();
}

/* factor t into S as mode m */
static cpd_status factor_store(const cpd_thermal *th, tsys *S, cholmod_triplet *t, int m, const char *what,
                               cholmod_common *cc)
{
    cholmod_factor *L = NULL;
    cpd_status st = factor_triplet(t, m, what, cc, &L);
    if (!st.code)
        st = m == 0 ? store_mode0(S, L) : store_block(S, th->nblk, m, L);
    cholmod_free_factor(&L, cc);
    return st;
}

/* every mode of A_ref, the whole bob's and (if the half exists) folded onto the half */
static cpd_status build_factors(cpd_thermal *th, const cpd_grid *g, const double *dref)
{
    cholmod_common cc;
    cholmod_start(&cc);
    cc.print = 0;
    cc.error_handler = NULL;
    cc.nmethods = 1;
    cc.method[0].ordering = CHOLMOD_AMD;
    cc.postorder = 1;
    cc.supernodal = CHOLMOD_SIMPLICIAL;
    cc.final_ll = 1;
    mode_asm as = { 0 };
    cpd_status st = cpd_ok();
    for (int m = 0; m <= th->nblk && !st.code; m++) {
        if (m == 1 && mode_asm_build(th, g, &as) != 0) {
            st = cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory assembling the azimuthal modes");
            break;
        }
        cholmod_triplet *t = assemble_mode(th, g, dref, m, m ? &as : NULL, &cc);
        if (!t) {
            st = cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory assembling mode %d", m);
            break;
        }
        st = factor_store(th, &th->whole, t, m, "whole", &cc);
        if (!st.code && th->half.n) {
            cholmod_triplet *f = fold_mode(th, t, m, &cc);
            st = f ? factor_store(th, &th->half, f, m, "mirror half", &cc)
                   : cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory folding mode %d", m);
            cholmod_free_triplet(&f, &cc);
        }
        cholmod_free_triplet(&t, &cc);
    }
    mode_asm_free(&as);
    cholmod_finish(&cc);
    return st;
}

/* the whole bob's system: node order, the conduction graph both ways, the mode layout */
static cpd_status whole_setup(cpd_thermal *th, const cpd_grid *g)
{
    tsys *S = &th->whole;
    const cpd_thermal_params *p = &th->p;
    const int n = g->n, ns = g->nsurf;
    S->n = n, S->fs = g->first_surface, S->ns = ns;
    S->C = malloc(sizeof(double) * (size_t)n), S->Cdt = malloc(sizeof(double) * (size_t)n);
    S->area = malloc(sizeof(double) * (size_t)ns);
    S->rp = calloc((size_t)n + 1, sizeof(int));
    S->ci = malloc(sizeof(int) * 2 * (size_t)g->nedge);
    S->w = malloc(sizeof(double) * 2 * (size_t)g->nedge);
    S->nrr = th->nsh * th->nring;
    S->nsingle = 2 * th->nsh + 1;
    S->single = malloc(sizeof(int) * (size_t)S->nsingle);
    S->ringbase = malloc(sizeof(int) * (size_t)S->nrr);
    int *fill = malloc(sizeof(int) * (size_t)n);
    if (!S->C || !S->Cdt || !S->area || !S->rp || !S->ci || !S->w || !S->single || !S->ringbase || !fill ||
        tsys_alloc_work(S, 0) != 0) {
        free(fill);
        return cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory for %d nodes", n);
    }
    for (int i = 0; i < n; i++) {
        S->C[i] = p->rho_cp_J_m3K * g->volume_m3[i];
        S->Cdt[i] = S->C[i] / p->dt_s;
        th->volume_total += g->volume_m3[i];
    }
    for (int l = 0; l < ns; l++) {
        S->area[l] = g->area_m2[l];
        S->area_total += g->area_m2[l];
    }
    for (int e = 0; e < g->nedge; e++) {
        S->rp[g->edge_a[e] + 1]++;
        S->rp[g->edge_b[e] + 1]++;
    }
    for (int i = 0; i < n; i++)
        S->rp[i + 1] += S->rp[i];
    memcpy(fill, S->rp, sizeof(int) * (size_t)n);
    for (int e = 0; e < g->nedge; e++) {
        int a = g->edge_a[e], b = g->edge_b[e];
        double kg = p->k_W_mK * g->edge_g_m[e];
        if (!(kg > 0.0) || !isfinite(kg)) {
            free(fill);
            return cpd_error(CPD_ERR_INPUT, "thermal: edge %d (%d-%d) has conductance %g W/K, need > 0", e, a,
                             b, kg);
        }
        S->ci[fill[a]] = b, S->w[fill[a]++] = kg;
        S->ci[fill[b]] = a, S->w[fill[b]++] = kg;
    }
    free(fill);
    for (int rho = 0; rho < S->nrr; rho++)
        S->ringbase[rho] = ring_node(th, rho);
    for (int i = 1; i <= th->nsh; i++) {
        S->single[2 * (i - 1)] = cpd_grid_pole(g, i, 0);
        S->single[2 * (i - 1) + 1] = cpd_grid_pole(g, i, 1);
    }
    S->single[2 * th->nsh] = 0;
    return cpd_ok();
}

/* The grid's images (docs/model.md §5 "Mirror symmetry"): every node's image at
 * (sx x, sy y, sz z) (sgn: (1, 1, -1) for the half's z -> -z, (-1, 1, 1) for the quarter's
 * x -> -x) to tol_eps eps R, with its volume, surface area and every conductance equal to
 * rounding. Checked once; the half (quarter) exists only if it holds (1; 0 if not, -1 out
 * of memory). */
static int grid_is_mirrored(const cpd_grid *g, const tsys *S, const int *img, const double sgn[3],
                            double tol_eps)
{
    const double tol = tol_eps * 2.220446049250313e-16 * g->R_m, rtol = 1e-12, *p = g->pos0_m;
    int *at = malloc(sizeof(int) * (size_t)g->n); /* entry of the image row by column, -1 */
    if (!at)
        return -1;
    for (int i = 0; i < g->n; i++)
        at[i] = -1;
    int ok = 1;
    for (int i = 0; i < g->n && ok; i++) {
        const int k = img[i];
        if (k < 0 || img[k] != i) {
            ok = 0;
            break;
        }
        const double *a = p + 3 * i, *b = p + 3 * k;
        ok = fabs(a[0] - sgn[0] * b[0]) <= tol && fabs(a[1] - sgn[1] * b[1]) <= tol &&
             fabs(a[2] - sgn[2] * b[2]) <= tol &&
             fabs(g->volume_m3[i] - g->volume_m3[k]) <= rtol * g->volume_m3[i] &&
             (i < g->first_surface ||
              fabs(S->area[i - S->fs] - S->area[k - S->fs]) <= rtol * S->area[i - S->fs]) &&
             S->rp[i + 1] - S->rp[i] == S->rp[k + 1] - S->rp[k];
        /* every conductance i-c has its image img(i)-img(c), equal to rounding: one pass over
         * each row (a cap's row holds nphi entries) */
        for (int pp = S->rp[k]; ok && pp < S->rp[k + 1]; pp++)
            at[S->ci[pp]] = pp;
        for (int pp = S->rp[i]; ok && pp < S->rp[i + 1]; pp++) {
            const int q = at[img[S->ci[pp]]];
            ok = q >= 0 && fabs(S->w[q] - S->w[pp]) <= rtol * S->w[pp];
        }
        for (int pp = S->rp[k]; pp < S->rp[k + 1]; pp++)
            at[S->ci[pp]] = -1;
    }
    free(at);
    return ok;
}

/* the half's unknowns (grid.h numbering): the centre, then per shell the north cap and
 * the rings j = 1 .. jh, k = 0 .. nphi-1; the last shell is the half's surface */
static int half_layout(const cpd_thermal *th, const cpd_grid *g, tsys *H)
{
    const int nsh_h = 1 + th->jh * th->nphi;
    H->n = 1 + th->nsh * nsh_h, H->fs = 1 + (th->nsh - 1) * nsh_h, H->ns = nsh_h;
    H->node = malloc(sizeof(int) * (size_t)H->n), H->image = malloc(sizeof(int) * (size_t)H->n);
    H->wt = malloc(sizeof(double) * (size_t)H->n);
    if (!H->node || !H->image || !H->wt)
        return -1;
    int u = 0;
    H->node[u] = H->image[u] = 0, u++;
    for (int i = 1; i <= th->nsh; i++) {
        H->node[u] = cpd_grid_pole(g, i, 0), H->image[u] = cpd_grid_z_image(g, H->node[u]), u++;
        for (int j = 1; j <= th->jh; j++)
            for (int k = 0; k < th->nphi; k++) {
                H->node[u] = cpd_grid_ring(g, i, j, k);
                H->image[u] = cpd_grid_z_image(g, H->node[u]), u++;
            }
    }
    for (u = 0; u < H->n; u++)
        H->wt[u] = H->node[u] == H->image[u] ? 1.0 : 2.0;
    return 0;
}

/* the half's system from the whole's; H->n = 0 (no half) when the grid is not mirrored */
static cpd_status half_setup(cpd_thermal *th, const cpd_grid *g)
{
    const tsys *S = &th->whole;
    tsys *H = &th->half;
    int *img = malloc(sizeof(int) * (size_t)g->n), *hidx = malloc(sizeof(int) * (size_t)g->n);
    if (!img || !hidx || half_layout(th, g, H) != 0) {
        free(img), free(hidx);
        return cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory for the mirror half (%d nodes)", g->n);
    }
    for (int i = 0; i < g->n; i++)
        img[i] = hidx[i] = -1;
    for (int u = 0; u < H->n; u++) {
        img[H->node[u]] = H->image[u], img[H->image[u]] = H->node[u];
        hidx[H->node[u]] = hidx[H->image[u]] = u;
    }
    /* 4 eps R, as cpd_model_mirror_detect: the images share sin, cos of phi_k */
    static const double zsgn[3] = { 1.0, 1.0, -1.0 };
    const int mirrored = grid_is_mirrored(g, S, img, zsgn, 4.0);
    if (mirrored != 1) {
        free(img), free(hidx);
        tsys_free(H);
        return mirrored == 0 ? cpd_ok()
                             : cpd_error(CPD_ERR_RUNTIME,
                                         "thermal: out of memory checking the mirror half (%d nodes)", g->n);
    }
    free(img);
    const int n = H->n, ns = H->ns;
    H->C = malloc(sizeof(double) * (size_t)n), H->Cdt = malloc(sizeof(double) * (size_t)n);
    H->area = malloc(sizeof(double) * (size_t)ns);
    H->rp = calloc((size_t)n + 1, sizeof(int));
    H->nrr = th->nsh * th->jh;
    H->nsingle = th->nsh + 1;
    H->single = malloc(sizeof(int) * (size_t)H->nsingle);
    H->ringbase = malloc(sizeof(int) * (size_t)H->nrr);
    H->ring_wt = malloc(sizeof(double) * (size_t)H->nrr);
    H->single_wt = malloc(sizeof(double) * (size_t)H->nsingle);
    size_t nent = 0;
    for (int u = 0; u < n; u++)
        nent += (size_t)(S->rp[H->node[u] + 1] - S->rp[H->node[u]]);
    H->ci = malloc(sizeof(int) * (nent ? nent : 1)), H->w = malloc(sizeof(double) * (nent ? nent : 1));
    if (!H->C || !H->Cdt || !H->area || !H->rp || !H->single || !H->ringbase || !H->ring_wt ||
        !H->single_wt || !H->ci || !H->w || tsys_alloc_work(H, 1) != 0) {
        free(hidx);
        return cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory for the mirror half (%d nodes)", g->n);
    }
    for (int u = 0; u < n; u++) {
        H->C[u] = S->C[H->node[u]];
        H->Cdt[u] = S->Cdt[H->node[u]];
    }
    for (int l = 0; l < ns; l++) {
        H->area[l] = S->area[H->node[H->fs + l] - S->fs];
        H->area_total += H->wt[H->fs + l] * H->area[l];
    }
    /* a neighbour in the other half is read at its image; an edge to one's own image
     * carries no flow on a symmetric field and is left out */
    size_t q = 0;
    for (int u = 0; u < n; u++) {
        const int i = H->node[u];
        for (int pp = S->rp[i]; pp < S->rp[i + 1]; pp++) {
            const int c = hidx[S->ci[pp]];
            if (c == u)
                continue;
            H->ci[q] = c, H->w[q++] = S->w[pp];
        }
        H->rp[u + 1] = (int)q;
    }
    free(hidx);
    const int nsh_h = 1 + th->jh * th->nphi;
    for (int rho = 0; rho < H->nrr; rho++) {
        const int i0 = rho / th->jh, j0 = rho % th->jh;
        H->ringbase[rho] = 1 + i0 * nsh_h + 1 + j0 * th->nphi;
        H->ring_wt[rho] = j0 == th->nring - 1 - j0 ? 1.0 : 2.0;
    }
    for (int s = 0; s < th->nsh; s++) {
        H->single[s] = 1 + s * nsh_h;
        H->single_wt[s] = 2.0;
    }
    H->single[th->nsh] = 0, H->single_wt[th->nsh] = 1.0;
    return cpd_ok();
}

/* The quarter (docs/model.md §5 "Mirror symmetry", the second reflection).  In the bob's
 * material frame the rod runs along +y from the centre to the pivot (c(theta) =
 * Rz(theta) (0, -L)), so a surface point's distance from the pivot axis is
 * r_perp^2 = x0^2 + (y0 - L)^2: h (every convection model), the uniform heater, radiation,
 * T0 and the conduction operator are all invariant under x0 -> -x0 as well, i.e.
 * phi -> pi - phi, k -> (nphi/2 - k) mod nphi, a map of the grid when nphi is even.  With
 * both reflections the unknowns are the half's with k in the fundamental domain
 * k <= (nphi/2 - k) mod nphi; a node's orbit has 1, 2 or 4 members, which is its weight in
 * the whole bob's inner product.  The operator is built as the half's (columns read at the
 * orbit's unknown, an edge inside an orbit carries nothing).  A_ref^{-1} commutes with both
 * reflections, so on a symmetric vector it is the half's, applied to the vector spread onto
 * the half and read back at the quarter's unknowns; with the dense transform only the
 * coefficients a symmetric ring has are formed and solved (precond_qfold_impl), which
 * halves the half's cost. The z image is the grid's (cpd_grid_z_image). */

/* the azimuthal index of the image under x -> -x (phi -> pi - phi; nphi even) */
static int x_image_k(const cpd_thermal *th, int k)
{
    return (th->nphi / 2 - k + th->nphi) % th->nphi;
}

/* a node's image under x -> -x: caps and the centre are their own */
static int x_image(const cpd_thermal *th, const cpd_grid *g, int node)
{
    int rho = 0, k = 0;
    if (classify(th, node, &rho, &k) >= 0)
        return node;
    return cpd_grid_ring(g, 1 + rho / th->nring, 1 + rho % th->nring, x_image_k(th, k));
}

/* the quarter's unknowns: the half's order with k restricted to the domain */
static int quarter_layout(const cpd_thermal *th, const cpd_grid *g, tsys *Q)
{
    int nq = 0;
    for (int k = 0; k < th->nphi; k++)
        nq += k <= x_image_k(th, k);
    const int nsh_q = 1 + th->jh * nq;
    Q->n = 1 + th->nsh * nsh_q, Q->fs = 1 + (th->nsh - 1) * nsh_q, Q->ns = nsh_q;
    Q->orb = malloc(sizeof(int) * 4 * (size_t)Q->n), Q->wt = malloc(sizeof(double) * (size_t)Q->n);
    Q->node = malloc(sizeof(int) * (size_t)Q->n);
    if (!Q->orb || !Q->wt || !Q->node)
        return -1;
    int u = 0;
    Q->node[u++] = 0;
    for (int i = 1; i <= th->nsh; i++) {
        Q->node[u++] = cpd_grid_pole(g, i, 0);
        for (int j = 1; j <= th->jh; j++)
            for (int k = 0; k < th->nphi; k++)
                if (k <= x_image_k(th, k))
                    Q->node[u++] = cpd_grid_ring(g, i, j, k);
    }
    for (u = 0; u < Q->n; u++) {
        int *o = Q->orb + 4 * u;
        o[0] = Q->node[u], o[1] = cpd_grid_z_image(g, o[0]), o[2] = x_image(th, g, o[0]),
        o[3] = cpd_grid_z_image(g, o[2]);
        int distinct = 1;
        for (int a = 1; a < 4; a++) {
            int seen = 0;
            for (int b = 0; b < a; b++)
                seen |= o[a] == o[b];
            distinct += !seen;
        }
        Q->wt[u] = (double)distinct;
    }
    return 0;
}

static cpd_status quarter_oom(int n)
{
    return cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory for the quarter (%d nodes)", n);
}

/* the quarter's system from the whole's and the half's; Q->n = 0 (no quarter) when there is
 * no half, nphi is odd or the grid fails the x -> -x check */
static cpd_status quarter_setup(cpd_thermal *th, const cpd_grid *g)
{
    const tsys *S = &th->whole, *H = &th->half;
    tsys *Q = &th->quarter;
    if (!H->n || th->nphi % 2 != 0)
        return cpd_ok();
    int *img = malloc(sizeof(int) * (size_t)g->n), *qidx = malloc(sizeof(int) * (size_t)g->n),
        *hidx = malloc(sizeof(int) * (size_t)g->n);
    if (!img || !qidx || !hidx) {
        free(img), free(qidx), free(hidx);
        return quarter_oom(g->n);
    }
    for (int i = 0; i < g->n; i++)
        img[i] = x_image(th, g, i);
    /* the images' cos, sin are of two angles k dphi and (nphi/2 - k) dphi, each rounded
     * (<= 2 pi eps) before cos, sin round again: their sum is below 2 (2 pi + 1) eps R
     * < 16 eps R (the default mesh: 5.6 eps R); the node spacing is ~1e13 times larger */
    static const double xsgn[3] = { -1.0, 1.0, 1.0 };
    const int mirrored = grid_is_mirrored(g, S, img, xsgn, 16.0);
    free(img);
    if (mirrored != 1 || quarter_layout(th, g, Q) != 0) {
        free(qidx), free(hidx);
        tsys_free(Q);
        /* mirrored == 1 here means the layout ran out of memory */
        return mirrored == 0 ? cpd_ok() : quarter_oom(g->n);
    }
    const int n = Q->n, ns = Q->ns;
    for (int i = 0; i < g->n; i++)
        qidx[i] = hidx[i] = -1;
    for (int u = 0; u < n; u++)
        for (int a = 0; a < 4; a++)
            qidx[Q->orb[4 * u + a]] = u;
    for (int v = 0; v < H->n; v++)
        hidx[H->node[v]] = hidx[H->image[v]] = v;
    Q->C = malloc(sizeof(double) * (size_t)n), Q->Cdt = malloc(sizeof(double) * (size_t)n);
    Q->area = malloc(sizeof(double) * (size_t)ns);
    Q->rp = calloc((size_t)n + 1, sizeof(int));
    Q->hof = malloc(sizeof(int) * (size_t)n), Q->qof = malloc(sizeof(int) * (size_t)H->n);
    Q->xh = malloc(sizeof(double) * (size_t)H->n), Q->zh = malloc(sizeof(double) * (size_t)H->n);
    size_t nent = 0;
    for (int u = 0; u < n; u++)
        nent += (size_t)(S->rp[Q->node[u] + 1] - S->rp[Q->node[u]]);
    Q->ci = malloc(sizeof(int) * (nent ? nent : 1)), Q->w = malloc(sizeof(double) * (nent ? nent : 1));
    if (!Q->C || !Q->Cdt || !Q->area || !Q->rp || !Q->hof || !Q->qof || !Q->xh || !Q->zh || !Q->ci || !Q->w ||
        tsys_alloc_work(Q, 1) != 0) {
        free(qidx), free(hidx);
        return quarter_oom(g->n);
    }
    for (int u = 0; u < n; u++) {
        Q->C[u] = S->C[Q->node[u]];
        Q->Cdt[u] = S->Cdt[Q->node[u]];
        Q->hof[u] = hidx[Q->node[u]];
    }
    for (int v = 0; v < H->n; v++)
        Q->qof[v] = qidx[H->node[v]];
    for (int l = 0; l < ns; l++) {
        Q->area[l] = S->area[Q->node[Q->fs + l] - S->fs];
        Q->area_total += Q->wt[Q->fs + l] * Q->area[l];
    }
    size_t q = 0;
    for (int u = 0; u < n; u++) {
        const int i = Q->node[u];
        for (int pp = S->rp[i]; pp < S->rp[i + 1]; pp++) {
            const int c = qidx[S->ci[pp]];
            if (c == u)
                continue;
            Q->ci[q] = c, Q->w[q++] = S->w[pp];
        }
        Q->rp[u + 1] = (int)q;
    }
    free(qidx), free(hidx);
    return cpd_ok();
}

/* y <- A_0^{-1} y, y in the factor's order */
static void solve0(const tsys *S)
{
    const int n = S->n0;
    const int *restrict Lp = S->Lp0, *restrict Li = S->Li0;
    const double *restrict Lx = S->Lx0, *restrict Linv = S->Linv0;
    double *restrict y = S->y0;
    for (int j = 0; j < n; j++) {
        const double yj = y[j] * Linv[j];
        y[j] = yj;
        for (int pp = Lp[j]; pp < Lp[j + 1]; pp++)
            y[Li[pp]] -= Lx[pp] * yj;
    }
    for (int j = n - 1; j >= 0; j--) {
        double s = y[j];
        for (int pp = Lp[j]; pp < Lp[j + 1]; pp++)
            s -= Lx[pp] * y[Li[pp]];
        y[j] = s * Linv[j];
    }
}

/* the same for the block: y[u][m-1] <- A_m^{-1} y[.][m-1] for every m at once (inlined where B
 * is a constant, so the loops over the modes unroll); Lx, Linv and y are the block's
 * [entry or unknown][B] (the half's modes, or the quarter's pairs) */
CPD_INLINE void solve_block(const tsys *S, int B, const v2d *restrict Lx, const v2d *restrict Linv, v2d *y)
{
    const int n = S->nrr;
    const int *restrict Lp = S->Lpb, *restrict Li = S->Lib;
    for (int j = 0; j < n; j++) {
        v2d *yj = y + (size_t)j * B;
        const v2d *dj = Linv + (size_t)j * B;
#pragma GCC unroll 16
        for (int m = 0; m < B; m++)
            yj[m] *= dj[m];
        for (int pp = Lp[j]; pp < Lp[j + 1]; pp++) {
            v2d *yi = y + (size_t)Li[pp] * B;
            const v2d *lx = Lx + (size_t)pp * B;
#pragma GCC unroll 16
            for (int m = 0; m < B; m++)
                yi[m] -= lx[m] * yj[m];
        }
    }
    for (int j = n - 1; j >= 0; j--) {
        v2d *yj = y + (size_t)j * B;
        const v2d *dj = Linv + (size_t)j * B;
        for (int pp = Lp[j]; pp < Lp[j + 1]; pp++) {
            const v2d *yi = y + (size_t)Li[pp] * B;
            const v2d *lx = Lx + (size_t)pp * B;
#pragma GCC unroll 16
            for (int m = 0; m < B; m++)
                yj[m] -= lx[m] * yi[m];
        }
#pragma GCC unroll 16
        for (int m = 0; m < B; m++)
            yj[m] *= dj[m];
    }
}

CPD_INLINE void solveb(const tsys *S, int B)
{
    solve_block(S, B, S->Lxb, S->Linvb, S->yb);
}

/* a ring's x_k + x_{N-k} and x_k - x_{N-k} (k = 1 .. H) into f, with the sum and the
 * alternating sum of the first (the transforms' first fold) */
CPD_INLINE void ring_fold(const double *x, int N, int H, v2d *restrict f, double *se, double *ae)
{
    double s = 0.0, a = 0.0;
    for (int k = 1; k <= H; k++) {
        double e = x[k] + x[N - k];
        f[k - 1] = (v2d){ e, x[k] - x[N - k] };
        s += e;
        a += (k % 2) ? -e : e;
    }
    *se = s, *ae = a;
}

/* the same for a ring read through an index (the quarter's vector at the half's ring
 * unknowns: x_k = r[idx[k]]) */
CPD_INLINE void ring_fold_at(const double *restrict r, const int *restrict idx, int N, int H, v2d *restrict f,
                             double *se, double *ae)
{
    double s = 0.0, a = 0.0;
    for (int k = 1; k <= H; k++) {
        const double xk = r[idx[k]], xn = r[idx[N - k]];
        double e = xk + xn;
        f[k - 1] = (v2d){ e, xk - xn };
        s += e;
        a += (k % 2) ? -e : e;
    }
    *se = s, *ae = a;
}

/* a ring's values from its mode-0 part (base), its alternating mode (nyq), the sum and the
 * alternating sum of its cos coefficients (sa, aa) and the folded (cos, sin) sums f */
CPD_INLINE void ring_unfold(double *x, int N, int H, int even, double base, double nyq, double sa, double aa,
                            double s2N, const v2d *restrict f)
{
    const int M = N / 2;
    x[0] = base + s2N * sa + nyq;
    if (even)
        x[M] = base + s2N * aa + (M % 2 ? -nyq : nyq);
    for (int k = 1; k <= H; k++) {
        double c = f[k - 1][0], sn = f[k - 1][1];
        x[k] = base + c + sn + ((k % 2) ? -nyq : nyq);
        x[N - k] = base + c - sn + ((N - k) % 2 ? -nyq : nyq);
    }
}

/* z = A_ref^{-1} r: real DFT over phi per ring, a solve per wavenumber, inverse DFT.
 * The transform folds x_k with x_{N-k}: (x_k + x_{N-k}, x_k - x_{N-k}) times the
 * (cos, sin) table gives the (cos, sin) coefficients of every wavenumber together.
 * For even N = 2M it folds again, k with M - k, whose table entries are (-1)^m (C, -S):
 * even and odd m then each need half the k.  (N/2)(N/4) two-lane products per ring
 * instead of the N^2 of the plain DFT.  On the half (rw, sw the weights of the mode
 * unknowns) the coefficients are weighted before the solves: (W F) y = W x. */
CPD_INLINE void precond_dense_impl(const cpd_thermal *th, const tsys *S, const double *rw, const double *sw,
                                   int Nc, const double *restrict r, double *restrict z)
{
    const int N = Nc ? Nc : th->nphi, H = (N - 1) / 2, B = N / 2, nrr = S->nrr, even = (N % 2 == 0);
    const int M = N / 2, K2 = even ? (M - 1) / 2 : H, mid = even && M % 2 == 0 ? M / 2 - 1 : -1;
    const double rsN = 1.0 / sqrt((double)N), s2N = sqrt(2.0 / N);
    const v2d *restrict W = th->W;
    v2d *restrict f = th->fold, *restrict gp = th->fold + H, *restrict gm = th->fold + 2 * H;
    for (int rho = 0; rho < nrr; rho++) {
        const double *x = r + S->ringbase[rho];
        const double x0 = x[0], xh = even ? x[M] : 0.0;
        double se, ae; /* sum and alternating sum of the folded evens */
        ring_fold(x, N, H, f, &se, &ae);
        const double wr = rw ? rw[rho] : 1.0;
        S->y0[S->pinv0[rho]] = rw ? wr * ((x0 + xh + se) * rsN) : (x0 + xh + se) * rsN;
        v2d *yr = S->yb + (size_t)S->pinvb[rho] * B;
        if (even) {
            for (int k = 0; k < K2; k++) { /* k+1 with M-(k+1) */
                v2d a = f[k], b = f[M - 2 - k];
                gp[k] = (v2d){ a[0] + b[0], a[1] - b[1] };
                gm[k] = (v2d){ a[0] - b[0], a[1] + b[1] };
            }
            for (int m = 1; m <= H; m++) {
                const v2d *Wm = W + (size_t)(m - 1) * H, *g = (m % 2) ? gm : gp;
                v2d acc = { s2N * (x0 + (m % 2 ? -xh : xh)), 0.0 };
#pragma GCC unroll 16
                for (int k = 0; k < K2; k++)
                    acc += g[k] * Wm[k];
                if (mid >= 0)
                    acc += f[mid] * Wm[mid];
                yr[m - 1] = rw ? wr * acc : acc;
            }
            const v2d last = { (x0 + (M % 2 ? -xh : xh) + ae) * rsN, 0.0 };
            yr[B - 1] = rw ? wr * last : last;
        } else {
            for (int m = 1; m <= H; m++) {
                const v2d *Wm = W + (size_t)(m - 1) * H;
                v2d acc = { s2N * x0, 0.0 };
#pragma GCC unroll 16
                for (int k = 0; k < H; k++)
                    acc += f[k] * Wm[k];
                yr[m - 1] = rw ? wr * acc : acc;
            }
        }
    }
    for (int s = 0; s < S->nsingle; s++)
        S->y0[S->pinv0[nrr + s]] = sw ? sw[s] * r[S->single[s]] : r[S->single[s]];

    solve0(S);
    solveb(S, B);

    for (int rho = 0; rho < nrr; rho++) {
        double *x = z + S->ringbase[rho];
        const v2d *yr = S->yb + (size_t)S->pinvb[rho] * B;
        const double base = S->y0[S->pinv0[rho]] * rsN;
        const double nyq = even ? yr[B - 1][0] * rsN : 0.0;
        double sa = 0.0, aa = 0.0; /* sum and alternating sum of the cos coefficients */
        if (even) {                /* gpl, gml: the even-m and odd-m sums at k+1 < M/2, in registers where
                     * the sizes are constant (the same sums in the same order as in memory) */
            v2d fm = { 0.0, 0.0 }, gpl[DENSE_K2_MAX], gml[DENSE_K2_MAX];
#pragma GCC unroll 16
            for (int k = 0; k < K2; k++)
                gpl[k] = gml[k] = (v2d){ 0.0, 0.0 };
            for (int m = 1; m <= H; m += 2) { /* m odd, then m + 1 even */
                const v2d ab = yr[m - 1], *Wm = W + (size_t)(m - 1) * H;
                sa += ab[0];
                aa += -ab[0];
#pragma GCC unroll 16
                for (int k = 0; k < K2; k++)
                    gml[k] += ab * Wm[k];
                if (mid >= 0)
                    fm += ab * Wm[mid];
                if (m + 1 > H)
                    break;
                const v2d ae = yr[m], *We = Wm + H;
                sa += ae[0];
                aa += ae[0];
#pragma GCC unroll 16
                for (int k = 0; k < K2; k++)
                    gpl[k] += ae * We[k];
                if (mid >= 0)
                    fm += ae * We[mid];
            }
            for (int k = 0; k < K2; k++) {
                v2d s = gpl[k] + gml[k], d = gpl[k] - gml[k];
                f[k] = s;
                f[M - 2 - k] = (v2d){ d[0], -d[1] };
            }
            if (mid >= 0)
                f[mid] = fm;
        } else {
            for (int k = 0; k < H; k++)
                f[k] = (v2d){ 0.0, 0.0 };
            for (int m = 1; m <= H; m++) {
                const v2d ab = yr[m - 1], *Wm = W + (size_t)(m - 1) * H;
                sa += ab[0];
#pragma GCC unroll 16
                for (int k = 0; k < H; k++)
                    f[k] += ab * Wm[k];
            }
        }
        ring_unfold(x, N, H, even, base, nyq, sa, aa, s2N, f);
    }
    for (int s = 0; s < S->nsingle; s++)
        z[S->single[s]] = S->y0[S->pinv0[nrr + s]];
}

/* z = A_ref^{-1} r with FFTW: the same orthonormal coefficients as precond_dense, from
 * one half-complex transform of all rings (r_m = sum x_k cos, i_m = -sum x_k sin), and
 * back through the unnormalized inverse with the scales folded in.  O(nphi log nphi)
 * time and O(nphi) memory per ring; equal to the dense path to rounding
 * (tests/core/test_thermal.c).  The half weights its coefficients as the dense path. */
CPD_INLINE void precond_fft_impl(const cpd_thermal *th, const tsys *S, const double *rw, const double *sw,
                                 const double *restrict r, double *restrict z)
{
    const int N = th->nphi, H = th->npair, B = th->nblk, nrr = S->nrr, even = (N % 2 == 0);
    const double rsN = 1.0 / sqrt((double)N), s2N = sqrt(2.0 / N), hs2N = 0.5 * s2N;
    double *restrict buf = S->ring_buf, *restrict hc = S->ring_hc;
    for (int rho = 0; rho < nrr; rho++)
        memcpy(buf + (size_t)rho * N, r + S->ringbase[rho], sizeof(double) * (size_t)N);
    if (nrr)
        fftw_execute_r2r(S->fwd, buf, hc);
    for (int rho = 0; rho < nrr; rho++) {
        const double *c = hc + (size_t)rho * N;
        const double wr = rw ? rw[rho] : 1.0;
        v2d *yr = S->yb + (size_t)S->pinvb[rho] * B;
        S->y0[S->pinv0[rho]] = rw ? wr * (c[0] * rsN) : c[0] * rsN;
        for (int m = 1; m <= H; m++) {
            const v2d cm = { s2N * c[m], -s2N * c[N - m] };
            yr[m - 1] = rw ? wr * cm : cm;
        }
        if (even) {
            const v2d cn = { c[N / 2] * rsN, 0.0 };
            yr[B - 1] = rw ? wr * cn : cn;
        }
    }
    for (int s = 0; s < S->nsingle; s++)
        S->y0[S->pinv0[nrr + s]] = sw ? sw[s] * r[S->single[s]] : r[S->single[s]];

    solve0(S);
    solveb(S, B);

    for (int rho = 0; rho < nrr; rho++) {
        double *c = hc + (size_t)rho * N;
        const v2d *yr = S->yb + (size_t)S->pinvb[rho] * B;
        c[0] = S->y0[S->pinv0[rho]] * rsN;
        for (int m = 1; m <= H; m++) {
            c[m] = hs2N * yr[m - 1][0];
            c[N - m] = -hs2N * yr[m - 1][1];
        }
        if (even)
            c[N / 2] = yr[B - 1][0] * rsN;
    }
    if (nrr)
        fftw_execute_r2r(S->inv, hc, buf);
    for (int rho = 0; rho < nrr; rho++)
        memcpy(z + S->ringbase[rho], buf + (size_t)rho * N, sizeof(double) * (size_t)N);
    for (int s = 0; s < S->nsingle; s++)
        z[S->single[s]] = S->y0[S->pinv0[nrr + s]];
}

/* half: 1 for the mirror half's weights (S->ring_wt, single_wt), 0 for the whole bob.  The
 * default mesh's nphi = 24 has its own copy with the sizes constant (the short loops over
 * k and m unroll; the same operations in the same order, so the same bits): it is most of
 * the step's preconditioner cost. */
CPD_INLINE void precond_impl(const cpd_thermal *th, const tsys *S, int half, const double *restrict r,
                             double *restrict z)
{
    const double *rw = half ? S->ring_wt : NULL, *sw = half ? S->single_wt : NULL;
    if (th->use_fft)
        precond_fft_impl(th, S, rw, sw, r, z);
    else if (th->nphi == 24)
        precond_dense_impl(th, S, rw, sw, 24, r, z);
    else
        precond_dense_impl(th, S, rw, sw, 0, r, z);
}

static void precond_whole(const cpd_thermal *th, const tsys *S, const double *restrict r, double *restrict z)
{
    precond_impl(th, S, 0, r, z);
}

/* The quarter's A_ref^{-1} with the dense transform: r spread onto the half (an x -> -x
 * symmetric vector), then precond_dense_impl's operations on the live lane of each mode
 * alone, two modes a pair (tsys nq, docs/model.md §5 "Mirror symmetry"): the cos of odd m
 * and the sin of even m of a symmetric ring vanish (phi -> pi - phi, k -> N/2 - k), so
 * half the transform's products and half the block solve drop out. The live lanes see the
 * operations of the half's path in its order; the dropped ones held rounding noise there. */
CPD_INLINE void precond_qfold_impl(const cpd_thermal *th, const tsys *Q, int Nc, const double *restrict r,
                                   double *restrict z)
{
    const tsys *S = &th->half;
    const int N = Nc ? Nc : th->nphi, H = (N - 1) / 2, M = N / 2, nq = Nc ? Nc / 4 : Q->nq, nrr = S->nrr;
    const int K2 = (M - 1) / 2, mid = M % 2 == 0 ? M / 2 - 1 : -1, nyq_live = M % 2 == 0;
    const double rsN = 1.0 / sqrt((double)N), s2N = sqrt(2.0 / N);
    const v2d *restrict Wq = Q->Wq;
    const double *restrict rw = S->ring_wt, *restrict sw = S->single_wt;
    v2d *restrict f = th->fold, *restrict gq = th->fold + H;
    double *restrict zh = Q->zh;
    const int *restrict qof = Q->qof; /* r at the half's unknowns, read in place */
    for (int rho = 0; rho < nrr; rho++) {
        const int *xi = qof + S->ringbase[rho];
        const double x0 = r[xi[0]], xm = r[xi[M]], wr = rw[rho];
        double se, ae;
        ring_fold_at(r, xi, N, H, f, &se, &ae);
        S->y0[S->pinv0[rho]] = wr * ((x0 + xm + se) * rsN);
        /* lane 0: gm's sin (odd m), lane 1: gp's cos (even m) */
        for (int k = 0; k < K2; k++) {
            const v2d a = f[k], b = f[M - 2 - k];
            gq[k] = (v2d){ a[1] + b[1], a[0] + b[0] };
        }
        const v2d fmid = mid >= 0 ? (v2d){ f[mid][1], f[mid][0] } : (v2d){ 0.0, 0.0 };
        v2d *yr = Q->yq + (size_t)S->pinvb[rho] * nq;
        for (int q = 0; q < nq; q++) {
            const v2d *Wm = Wq + (size_t)q * H;
            v2d acc = { 0.0, s2N * (x0 + xm) };
#pragma GCC unroll 16
            for (int k = 0; k < K2; k++)
                acc += gq[k] * Wm[k];
            if (mid >= 0)
                acc += fmid * Wm[mid];
            yr[q] = wr * acc;
        }
        if (nyq_live) /* the alternating mode m = M: the cos lane of the last pair */
            yr[nq - 1][1] = wr * ((x0 + xm + ae) * rsN);
    }
    for (int s = 0; s < S->nsingle; s++)
        S->y0[S->pinv0[nrr + s]] = sw[s] * r[qof[S->single[s]]];

    solve0(S);
    solve_block(S, nq, Q->Lxq, Q->Linvq, Q->yq);

    for (int rho = 0; rho < nrr; rho++) {
        double *x = zh + S->ringbase[rho];
        const v2d *yr = Q->yq + (size_t)S->pinvb[rho] * nq;
        const double base = S->y0[S->pinv0[rho]] * rsN;
        const double nyq = nyq_live ? yr[nq - 1][1] * rsN : 0.0;
        double sa = 0.0; /* the sum of the cos coefficients (even m: the alternating sum too) */
        v2d fm = { 0.0, 0.0 }, G[DENSE_K2_MAX]; /* in registers where the sizes are constant */
#pragma GCC unroll 16
        for (int k = 0; k < K2; k++)
            G[k] = (v2d){ 0.0, 0.0 };
        for (int q = 0; q < nq; q++) {
            const v2d ab = yr[q], *Wm = Wq + (size_t)q * H;
            if (2 * q + 2 <= H)
                sa += ab[1];
#pragma GCC unroll 16
            for (int k = 0; k < K2; k++)
                G[k] += ab * Wm[k];
            if (mid >= 0)
                fm += ab * Wm[mid];
        }
        for (int k = 0; k < K2; k++)
            f[k] = f[M - 2 - k] = (v2d){ G[k][1], G[k][0] };
        if (mid >= 0)
            f[mid] = (v2d){ fm[1], fm[0] };
        ring_unfold(x, N, H, 1, base, nyq, sa, sa, s2N, f); /* even m only: aa = sa */
    }
    for (int s = 0; s < S->nsingle; s++)
        zh[S->single[s]] = S->y0[S->pinv0[nrr + s]];
    for (int u = 0; u < Q->n; u++)
        z[u] = zh[Q->hof[u]];
}

/* the quarter's: r spread onto the half, the half's A_ref^{-1}, read back (quarter_setup);
 * folded once more where the transform is dense */
static void precond_quarter(const cpd_thermal *th, const tsys *Q, const double *restrict r,
                            double *restrict z)
{
    if (Q->nq && th->nphi == 24) {
        precond_qfold_impl(th, Q, 24, r, z);
        return;
    }
    if (Q->nq) {
        precond_qfold_impl(th, Q, 0, r, z);
        return;
    }
    const tsys *H = &th->half;
    double *restrict xh = Q->xh, *restrict zh = Q->zh;
    for (int v = 0; v < H->n; v++)
        xh[v] = r[Q->qof[v]];
    precond_impl(th, H, 1, xh, zh);
    for (int u = 0; u < Q->n; u++)
        z[u] = zh[Q->hof[u]];
}

/* the half's, or the quarter's (S->hof set) */
static void precond_half(const cpd_thermal *th, const tsys *S, const double *restrict r, double *restrict z)
{
    if (S->hof)
        precond_quarter(th, S, r, z);
    else
        precond_impl(th, S, 1, r, z);
}

/* y = K x in difference form, so that sum_i (K x)_i vanishes to the round-off of the
 * flows rather than of k g x (this is applied to T, not to a small increment) */
static void conduct(const tsys *S, const double *restrict x, double *restrict y)
{
    const int n = S->n;
    const int *restrict rp = S->rp, *restrict ci = S->ci;
    const double *restrict w = S->w;
    for (int i = 0; i < n; i++) {
        double xi = x[i], s = 0.0;
        for (int pp = rp[i]; pp < rp[i + 1]; pp++)
            s += w[pp] * (xi - x[ci[pp]]);
        y[i] = s;
    }
}

/* the whole bob's inner product: weights wt (the half's) or none */
#define WT(i) (wt ? wt[i] : 1.0)

CPD_INLINE double dot_impl(int n, const double *restrict wt, const double *restrict a,
                           const double *restrict b)
{
    double s0 = 0.0, s1 = 0.0;
    int i = 0;
    for (; i + 1 < n; i += 2) {
        s0 += WT(i) * (a[i] * b[i]);
        s1 += WT(i + 1) * (a[i + 1] * b[i + 1]);
    }
    if (i < n)
        s0 += WT(i) * (a[i] * b[i]);
    return s0 + s1;
}

/* Preconditioned CG on A = A_ref + diag(dS) (surface) from S->d, whose residual is in
 * S->r, until |r| <= cg_rtol |rhs| in the whole bob's norm (wt: the half's weights).
 * With z = A_ref^{-1} r exact, w = A_ref p follows p's own recursion (w = r + beta w),
 * so A p = w + dS p costs no matrix product.  Returns 0 if converged. */
CPD_INLINE int pcg_impl(const cpd_thermal *th, tsys *S, const double *restrict wt, double bnorm, int *iters)
{
    const int n = S->n, fs = S->fs, half = wt != NULL;
    double *restrict d = S->d, *restrict r = S->r, *restrict z = S->z;
    double *restrict p = S->pv, *restrict w = S->wv;
    const double *restrict dS = S->dS;
    const double tol2 = th->p.cg_rtol * th->p.cg_rtol * bnorm * bnorm;
    double rr = dot_impl(n, wt, r, r);
    int it = 0;
    if (rr > tol2) {
        (half ? precond_half : precond_whole)(th, S, r, p); /* p = z, the first direction */
        memcpy(w, r, sizeof(double) * (size_t)n);
        double rz = dot_impl(n, wt, r, p), pw = rz;
        while (it < th->p.cg_max_iter) {
            double pq = pw;
            for (int i = fs; i < n; i++)
                pq += WT(i) * (p[i] * dS[i - fs] * p[i]);
            if (!(pq > 0.0))
                break;
            const double alpha = rz / pq;
            rr = 0.0;
            for (int i = 0; i < fs; i++) {
                d[i] += alpha * p[i];
                r[i] -= alpha * w[i];
                rr += WT(i) * (r[i] * r[i]);
            }
            for (int i = fs; i < n; i++) {
                d[i] += alpha * p[i];
                r[i] -= alpha * (w[i] + dS[i - fs] * p[i]);
                rr += WT(i) * (r[i] * r[i]);
            }
            it++;
            if (rr <= tol2)
                break;
            (half ? precond_half : precond_whole)(th, S, r, z);
            const double rz1 = dot_impl(n, wt, r, z), beta = rz1 / rz;
            rz = rz1;
            pw = 0.0;
            for (int i = 0; i < n; i++) {
                p[i] = z[i] + beta * p[i];
                w[i] = r[i] + beta * w[i];
                pw += WT(i) * (p[i] * w[i]);
            }
        }
    }
    *iters = it;
    return (rr <= tol2 && isfinite(rr)) ? 0 : -1;
}

/* One step of S from T_old to T_new (S's unknowns; h per surface unknown), its energy in
 * the whole bob's terms (wt: the half's weights, or NULL). */
CPD_INLINE cpd_status step_impl(cpd_thermal *th, tsys *S, const double *restrict wt, const cpd_thermal_bc *bc,
                                const double *T_old_K, const double *h, double *T_new_K,
                                cpd_thermal_energy *e)
{
    const int n = S->n, ns = S->ns, fs = S->fs;
    const double dt = th->p.dt_s, sig = CPD_SIGMA_SB;
    const double eps = bc->emissivity, q_in = bc->q_in_W_m2, Tinf = bc->T_inf_K;
    const double T4 = Tinf * Tinf * Tinf * Tinf;
    const int pmax = bc->picard_max > 1 ? bc->picard_max : 1;

    /* interior rows -K T_old, fixed over the Picard iterations; d = 0, r = rhs */
    conduct(S, T_old_K, S->rhs);
    double bn2_int = 0.0;
    for (int i = 0; i < fs; i++) {
        double b = -S->rhs[i];
        S->rhs[i] = b;
        S->r[i] = b;
        S->d[i] = 0.0;
        bn2_int += WT(i) * (b * b);
    }
    for (int l = 0; l < ns; l++) {
        S->kTs[l] = S->rhs[fs + l];
        S->Ts[l] = T_old_K[fs + l];
        S->d[fs + l] = 0.0;
    }

    int m = 0, cg_total = 0;
    for (;;) {
        m++;
        /* surface rows linearized about Ts; after the first pass the residual of the
         * current d changes by the change of these rows only */
        double bn2 = bn2_int;
        for (int l = 0; l < ns; l++) {
            int i = fs + l;
            double A = S->area[l], Ts = S->Ts[l], Ts3 = Ts * Ts * Ts;
            double s = A * (h[l] + 4.0 * eps * sig * Ts3);
            double b =
                A * (q_in + h[l] * Tinf + eps * sig * (3.0 * Ts3 * Ts + T4)) - s * T_old_K[i] - S->kTs[l];
            double dS = s - A * th->sref;
            if (m == 1)
                S->r[i] = b;
            else
                S->r[i] += (b - S->rhs[i]) - (dS - S->dS[l]) * S->d[i];
            S->rhs[i] = b;
            S->dS[l] = dS;
            bn2 += WT(i) * (b * b);
        }
        int it = 0, rc = pcg_impl(th, S, wt, sqrt(bn2), &it);
        cg_total += it;
        if (rc != 0)
            return cpd_error(
                CPD_ERR_RUNTIME,
                "thermal: CG did not reach relative residual %g in %d iterations (Picard iteration %d%s)",
                th->p.cg_rtol, th->p.cg_max_iter, m, wt ? ", mirror half" : "");
        if (eps == 0.0 || m >= pmax)
            break;
        /* re-linearize unless the surface moved less than the tolerance */
        double change = 0.0;
        for (int l = 0; l < ns; l++) {
            double c = fabs(T_old_K[fs + l] + S->d[fs + l] - S->Ts[l]);
            if (c > change)
                change = c;
        }
        if (change < bc->picard_tol_K)
            break;
        for (int l = 0; l < ns; l++)
            S->Ts[l] = T_old_K[fs + l] + S->d[fs + l];
    }

    /* the balance of the step as applied (the last linearization) */
    double dE = 0.0;
    for (int i = 0; i < n; i++) {
        T_new_K[i] = T_old_K[i] + S->d[i];
        dE += WT(i) * (S->C[i] * (T_new_K[i] - T_old_K[i]));
    }
    if (!isfinite(dE))
        return cpd_error(CPD_ERR_RUNTIME, "thermal: non-finite temperature after the step");
    double Qc = 0.0, Qr = 0.0;
    for (int l = 0; l < ns; l++) {
        double A = S->area[l], Tn = T_new_K[fs + l], Ts = S->Ts[l], Ts3 = Ts * Ts * Ts;
        Qc += WT(fs + l) * (A * h[l] * (Tn - Tinf));
        Qr += WT(fs + l) * (A * (4.0 * Ts3 * Tn - 3.0 * Ts3 * Ts - T4));
    }
    e->Q_in_J = dt * q_in * S->area_total;
    e->Q_conv_J = dt * Qc;
    e->Q_rad_J = dt * eps * sig * Qr;
    e->dE_J = dE;
    e->residual_J = dE - (e->Q_in_J - e->Q_conv_J - e->Q_rad_J);
    e->cg_iterations = cg_total;
    e->picard_iterations = m;
    return cpd_ok();
}

static cpd_status step_whole(cpd_thermal *th, const cpd_thermal_bc *bc, const double *T_old_K,
                             double *T_new_K, cpd_thermal_energy *e)
{
    return step_impl(th, &th->whole, NULL, bc, T_old_K, bc->h_W_m2K, T_new_K, e);
}

static cpd_status step_half(cpd_thermal *th, const cpd_thermal_bc *bc, cpd_thermal_energy *e)
{
    tsys *H = &th->half;
    return step_impl(th, H, H->wt, bc, H->To, H->h, H->Tn, e);
}

/* T_old and h onto the half; 0 (the whole solve, nothing changed) unless T_old is mirror-
 * symmetric bit for bit and h to CPD_THERMAL_MIRROR_H_RTOL (the heater flux is uniform) */
static int gather_half(cpd_thermal *th, const double *h, const double *T_old_K)
{
    tsys *H = &th->half;
    const int fs = th->first_surface;
    for (int u = 0; u < H->n; u++) {
        const double T = T_old_K[H->node[u]];
        if (!(T == T_old_K[H->image[u]]))
            return 0;
        H->To[u] = T;
    }
    for (int l = 0; l < H->ns; l++) {
        const double a = h[H->node[H->fs + l] - fs], b = h[H->image[H->fs + l] - fs];
        if (!(fabs(a - b) <= CPD_THERMAL_MIRROR_H_RTOL * fmax(a, b)))
            return 0;
        H->h[l] = a;
    }
    return 1;
}

static void scatter_half(const cpd_thermal *th, double *T_new_K)
{
    const tsys *H = &th->half;
    for (int u = 0; u < H->n; u++)
        T_new_K[H->node[u]] = T_new_K[H->image[u]] = H->Tn[u];
}

/* T_old and h onto the quarter: 0 unless T_old is equal on every orbit bit for bit and h
 * to CPD_THERMAL_MIRROR_H_RTOL (the half's check, for both reflections at once) */
static int gather_quarter(cpd_thermal *th, const double *h, const double *T_old_K)
{
    tsys *Q = &th->quarter;
    const int fs = th->first_surface;
    for (int u = 0; u < Q->n; u++) {
        const int *o = Q->orb + 4 * u;
        const double T = T_old_K[o[0]];
        if (!(T == T_old_K[o[1]] && T == T_old_K[o[2]] && T == T_old_K[o[3]]))
            return 0;
        Q->To[u] = T;
    }
    for (int l = 0; l < Q->ns; l++) {
        const int *o = Q->orb + 4 * (Q->fs + l);
        const double a = h[o[0] - fs];
        for (int b = 1; b < 4; b++) {
            const double c = h[o[b] - fs];
            if (!(fabs(a - c) <= CPD_THERMAL_MIRROR_H_RTOL * fmax(a, c)))
                return 0;
        }
        Q->h[l] = a;
    }
    return 1;
}

static void scatter_quarter(const cpd_thermal *th, double *T_new_K)
{
    const tsys *Q = &th->quarter;
    for (int u = 0; u < Q->n; u++)
        for (int a = 0; a < 4; a++)
            T_new_K[Q->orb[4 * u + a]] = Q->Tn[u];
}

cpd_status cpd_thermal_step(cpd_thermal *th, const cpd_thermal_bc *bc, const double *T_old_K, double *T_new_K,
                            cpd_thermal_energy *e)
{
    const int ns = th->nsurf;
    const double eps = bc->emissivity, q_in = bc->q_in_W_m2, Tinf = bc->T_inf_K;
    const double *h = bc->h_W_m2K;
    memset(e, 0, sizeof *e);
    if (!h || !(q_in >= 0.0) || !isfinite(q_in) || !(eps >= 0.0) || !isfinite(eps) || !(Tinf > 0.0) ||
        !isfinite(Tinf))
        return cpd_error(CPD_ERR_INPUT,
                         "thermal step: bad surface condition (h %s, q_in %g, eps %g, T_inf %g)",
                         h ? "set" : "NULL", q_in, eps, Tinf);

    for (int l = 0; l < ns; l++)
        if (!(h[l] >= 0.0) || !isfinite(h[l]))
            return cpd_error(CPD_ERR_INPUT,
                             "thermal step: h = %g W/(m^2 K) at surface node %d, need finite >= 0", h[l], l);
    if (bc->mirror && bc->quarter && th->quarter.n && gather_quarter(th, h, T_old_K)) {
        tsys *Q = &th->quarter;
        const cpd_status st = step_impl(th, Q, Q->wt, bc, Q->To, Q->h, Q->Tn, e);
        if (st.code)
            return st;
        scatter_quarter(th, T_new_K);
        e->mirror_half = e->mirror_quarter = 1;
        return st;
    }
    if (bc->mirror && th->half.n && gather_half(th, h, T_old_K)) {
        const cpd_status st = step_half(th, bc, e);
        if (st.code)
            return st;
        scatter_half(th, T_new_K);
        e->mirror_half = 1;
        return st;
    }
    return step_whole(th, bc, T_old_K, T_new_K, e);
}

double cpd_thermal_stored_J(const cpd_thermal *th, const double *T_K, double T_ref_K)
{
    double s = 0.0;
    for (int i = 0; i < th->n; i++)
        s += th->whole.C[i] * (T_K[i] - T_ref_K);
    return s;
}

double cpd_thermal_mean_K(const cpd_thermal *th, const double *T_K)
{
    double s = 0.0;
    for (int i = 0; i < th->n; i++)
        s += th->whole.C[i] * T_K[i];
    return s / (th->p.rho_cp_J_m3K * th->volume_total);
}

double cpd_thermal_factor_nnz(const cpd_thermal *th)
{
    return th->whole.factor_nnz;
}

int cpd_thermal_mirror_unknowns(const cpd_thermal *th)
{
    return th->half.n;
}

int cpd_thermal_quarter_unknowns(const cpd_thermal *th)
{
    return th->quarter.n;
}

/* the quarter's pairs (tsys nq): mode m = 2q + 1's factor in lane 0, m = 2q + 2's in lane 1
 * (the alternating mode when 2q + 2 = nphi/2, whose W row is 0: it has no table entry) */
static cpd_status quarter_pairs(cpd_thermal *th)
{
    const tsys *S = &th->half;
    tsys *Q = &th->quarter;
    const int B = th->nblk, H = th->npair, nq = th->nphi / 4, nb = S->nrr;
    const size_t nnz = (size_t)S->Lpb[nb];
    Q->Lxq = malloc(sizeof(v2d) * (nnz ? nnz : 1) * (size_t)nq);
    Q->Linvq = malloc(sizeof(v2d) * (size_t)nb * (size_t)nq);
    Q->yq = malloc(sizeof(v2d) * (size_t)nb * (size_t)nq);
    Q->Wq = malloc(sizeof(v2d) * (size_t)nq * (size_t)(H ? H : 1));
    if (!Q->Lxq || !Q->Linvq || !Q->yq || !Q->Wq)
        return quarter_oom(th->n);
    for (int q = 0; q < nq; q++) {
        const int b0 = 2 * q, b1 = 2 * q + 1; /* block columns m - 1 of the pair's modes */
        for (size_t pp = 0; pp < nnz; pp++)
            Q->Lxq[pp * nq + q] = (v2d){ S->Lxb[pp * B + b0][0], S->Lxb[pp * B + b1][0] };
        for (int j = 0; j < nb; j++)
            Q->Linvq[(size_t)j * nq + q] =
                (v2d){ S->Linvb[(size_t)j * B + b0][0], S->Linvb[(size_t)j * B + b1][0] };
        for (int k = 0; k < H; k++)
            Q->Wq[(size_t)q * H + k] =
                (v2d){ th->W[(size_t)b0 * H + k][1], b1 < H ? th->W[(size_t)b1 * H + k][0] : 0.0 };
    }
    Q->nq = nq;
    return cpd_ok();
}

/* the DFT tables (or the FFTW plans) and every mode factor, for the whole and the half */
static cpd_status build_modes(cpd_thermal *th, const cpd_grid *g)
{
    const int N = g->nphi, H = th->npair;
    th->use_fft = th->p.transform == CPD_THERMAL_TRANSFORM_FFT ||
                  (th->p.transform == CPD_THERMAL_TRANSFORM_AUTO && N > CPD_THERMAL_DENSE_MAX_NPHI);
    if (th->use_fft) {
        if (fft_setup(N, &th->whole) != 0 || (th->half.n && fft_setup(N, &th->half) != 0))
            return cpd_error(CPD_ERR_RUNTIME,
                             "thermal: FFTW could not plan the azimuthal transform (mesh.nphi = %d)", N);
    } else {
        th->W = malloc(sizeof(v2d) * (H ? (size_t)H * (size_t)H : 1));
        th->fold = malloc(sizeof(v2d) * 3 * (size_t)(H ? H : 1));
    }
    double *dref = malloc(sizeof(double) * (size_t)th->n);
    if ((!th->use_fft && (!th->W || !th->fold)) || !dref) {
        free(dref);
        return cpd_error(CPD_ERR_RUNTIME,
                         "thermal: out of memory for the azimuthal transform (mesh.nphi = %d)", N);
    }
    for (int m = 1; m <= H && !th->use_fft; m++)
        for (int k = 1; k <= H; k++) {
            double a = 2.0 * M_PI * (double)(((long long)m * k) % N) / N; /* reduced first: exact */
            th->W[(size_t)(m - 1) * H + k - 1] = (v2d){ sqrt(2.0 / N) * cos(a), sqrt(2.0 / N) * sin(a) };
        }
    th->sref = th->p.h_ref_W_m2K + 4.0 * th->p.emissivity * CPD_SIGMA_SB * pow(th->p.T_ref_K, 3);
    const tsys *S = &th->whole;
    for (int i = 0; i < th->n; i++)
        dref[i] = S->Cdt[i] + (i >= S->fs ? S->area[i - S->fs] * th->sref : 0.0);
    cpd_status st = build_factors(th, g, dref);
    free(dref);
    if (!st.code && th->quarter.n && !th->use_fft)
        st = quarter_pairs(th);
    return st;
}

/* The CG of a step takes A_ref p from a recursion that holds only if precond inverts
 * A_ref exactly (it does, to ~5e-16, when the grid is rotation-invariant, and on the half
 * when the folds are right): checked once per system, in its inner product */
CPD_INLINE double inversion_error(cpd_thermal *th, tsys *S, int half)
{
    const int n = S->n;
    const double *wt = half ? S->wt : NULL;
    double *x = S->d, *y = S->r, *zz = S->z, ex = 0.0, xx = 0.0;
    for (int i = 0; i < n; i++)
        x[i] = sin(1.0 + 0.7 * i);
    conduct(S, x, y);
    for (int i = 0; i < n; i++)
        y[i] += (S->Cdt[i] + (i >= S->fs ? S->area[i - S->fs] * th->sref : 0.0)) * x[i];
    (half ? precond_half : precond_whole)(th, S, y, zz);
    for (int i = 0; i < n; i++)
        ex += WT(i) * ((zz[i] - x[i]) * (zz[i] - x[i])), xx += WT(i) * (x[i] * x[i]);
    return ex <= 1e-20 * xx ? 0.0 : (xx > 0.0 ? sqrt(ex / xx) : INFINITY);
}

cpd_status cpd_thermal_create(const cpd_grid *g, const cpd_thermal_params *p, cpd_thermal **out)
{
    cpd_status st;
    *out = NULL;
    if ((st = check_param("rho*cp (bob.density_kg_m3 * bob.heat_capacity_J_kgK)", p->rho_cp_J_m3K, 1)).code ||
        (st = check_param("bob.conductivity_W_mK", p->k_W_mK, 1)).code ||
        (st = check_param("time.dt_s", p->dt_s, 1)).code ||
        (st = check_param("h_ref_W_m2K", p->h_ref_W_m2K, 0)).code ||
        (st = check_param("T_ref_K", p->T_ref_K, 0)).code ||
        (st = check_param("bob.emissivity", p->emissivity, 0)).code ||
        (st = check_param("solver.cg_rtol", p->cg_rtol, 1)).code)
        return st;
    if (p->cg_max_iter < 1)
        return cpd_error(CPD_ERR_INPUT,
                         "thermal: cg_max_iter = %d is out of range: need >= 1 (the model uses %d)",
                         p->cg_max_iter, CPD_THERMAL_CG_MAX_ITER);
    if (!g || g->n < 1 || !g->volume_m3 || !g->edge_a)
        return cpd_error(CPD_ERR_INPUT, "thermal: the grid is not built");

    cpd_thermal *th = calloc(1, sizeof *th);
    if (!th)
        return cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory");
    th->n = g->n;
    th->first_surface = g->first_surface;
    th->nsurf = g->nsurf;
    th->p = *p;
    th->nphi = g->nphi;
    th->nring = g->ngamma - 2;
    th->nshell = g->nshell;
    th->nsh = g->nr - 1;
    th->jh = (g->ngamma - 1) / 2;
    th->npair = (g->nphi - 1) / 2;
    th->nblk = g->nphi / 2;
    if ((st = whole_setup(th, g)).code || (st = half_setup(th, g)).code || (st = quarter_setup(th, g)).code ||
        (st = build_modes(th, g)).code) {
        thermal_free(th);
        return st;
    }
    const double ew = inversion_error(th, &th->whole, 0),
                 eh = th->half.n ? inversion_error(th, &th->half, 1) : 0.0,
                 eq = th->quarter.n ? inversion_error(th, &th->quarter, 1) : 0.0;
    if (ew != 0.0 || eh != 0.0 || eq != 0.0) {
        thermal_free(th);
        return cpd_error(
            CPD_ERR_RUNTIME,
            "thermal: the azimuthal factorization does not invert the reference matrix "
            "(relative error %g whole, %g mirror half, %g quarter): the grid is not rotation-invariant "
            "in phi",
            ew, eh, eq);
    }
    *out = th;
    return cpd_ok();
}
