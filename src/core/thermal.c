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
 * takes ~57 us (`curiepend bench`, 2-core machine, -O2). */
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

struct cpd_thermal {
    int n, first_surface, nsurf;
    cpd_thermal_params p;
    double *C;    /* rho cp V [J/K] (n) */
    double *Cdt;  /* C/dt [W/K] (n) */
    double *area; /* surface area [m^2] (nsurf) */
    double area_total, volume_total;
    /* conduction, both triangles, CSR without the diagonal: (K x)_i = sum w (x_i - x_j) */
    int *rp, *ci; /* (n+1), (2 nedge) */
    double *w;    /* k g [W/K] (2 nedge) */
    double sref;  /* S_ref / area = h_ref + 4 eps_ref sigma T_ref^3 [W/(m^2 K)] */
    double *dS;   /* S - S_ref of the current system on the surface [W/K] (nsurf) */
    /* A_ref^{-1} by azimuthal modes.  Factors L L' = P A_m P' with L strictly lower by
     * columns (diagonal inverted apart).  Mode 0 (rings, caps, centre) has its own; the
     * modes m = 1 .. nphi/2 (rings only) differ only on the diagonal, so they share one
     * pattern and ordering and are solved together, mode index innermost; the
     * alternating mode m = nphi/2 of an even nphi rides in the cos lane of the last. */
    int nphi, nring, nshell, nsh, nrr, nsingle; /* nrr = nsh * nring rings per phi */
    int npair;                                  /* wavenumbers with a (cos, sin) pair: (nphi - 1) / 2 */
    int nblk;                                   /* wavenumbers in the block: nphi / 2 */
    int *single;            /* node of each cap and the centre, mode-0 unknown nrr + s (nsingle) */
    int *ringbase;          /* node of ring rho at k = 0 (nrr) */
    v2d *W;                 /* sqrt(2/N) (cos, sin)(2 pi m k / N), W[(m-1) npair + k-1] (npair^2) */
    v2d *fold;              /* transform scratch (3 npair) */
    int use_fft;            /* 1: FFTW real transforms over all rings at once, no W table */
    double *ring_buf;       /* ring values, ring after ring (nrr nphi), and their half-complex */
    double *ring_hc;        /* transforms (nrr nphi) */
    fftw_plan fwd, inv;     /* r2hc and hc2r of the nrr rings */
    int n0;                 /* mode 0: unknowns nrr + nsingle */
    int *pinv0, *Lp0, *Li0; /* position of unknown u in the factor's order (n0), pattern */
    double *Lx0, *Linv0, *y0;
    int *pinvb, *Lpb, *Lib; /* the block: nrr unknowns */
    v2d *Lxb, *Linvb, *yb;  /* [entry or unknown][m - 1], both lanes the same for L (nblk each) */
    double factor_nnz;
    /* step workspace (n each) and surface scratch (nsurf each) */
    double *rhs, *d, *r, *z, *pv, *wv; /* wv = A_ref pv */
    double *kTs;                       /* (K T_old) on the surface */
    double *Ts;                        /* linearization point */
};

/* FFTW's planner is not thread-safe (its execution is): plans are made and destroyed
 * under this lock, so solvers may be created on several threads at once */
static pthread_mutex_t fft_planner_lock = PTHREAD_MUTEX_INITIALIZER;

static void fft_release(cpd_thermal *th)
{
    pthread_mutex_lock(&fft_planner_lock);
    if (th->fwd)
        fftw_destroy_plan(th->fwd);
    if (th->inv)
        fftw_destroy_plan(th->inv);
    pthread_mutex_unlock(&fft_planner_lock);
    fftw_free(th->ring_buf);
    fftw_free(th->ring_hc);
    th->fwd = th->inv = NULL;
    th->ring_buf = th->ring_hc = NULL;
}

/* one r2hc and one hc2r plan over the nrr rings, contiguous in ring_buf / ring_hc.
 * FFTW_ESTIMATE: no measurement, so the plan (and the bits) depend only on the sizes
 * and the machine, not on the timing of the moment */
static int fft_setup(cpd_thermal *th)
{
    const int N = th->nphi, howmany = th->nrr;
    const size_t len = (size_t)N * (size_t)howmany;
    th->ring_buf = fftw_malloc(sizeof(double) * (len ? len : 1));
    th->ring_hc = fftw_malloc(sizeof(double) * (len ? len : 1));
    if (!th->ring_buf || !th->ring_hc)
        return -1;
    if (!howmany)
        return 0;
    const fftw_r2r_kind kf = FFTW_R2HC, ki = FFTW_HC2R;
    pthread_mutex_lock(&fft_planner_lock);
    th->fwd = fftw_plan_many_r2r(1, &N, howmany, th->ring_buf, NULL, 1, N, th->ring_hc, NULL, 1, N, &kf,
                                 FFTW_ESTIMATE);
    th->inv = fftw_plan_many_r2r(1, &N, howmany, th->ring_hc, NULL, 1, N, th->ring_buf, NULL, 1, N, &ki,
                                 FFTW_ESTIMATE);
    pthread_mutex_unlock(&fft_planner_lock);
    return th->fwd && th->inv ? 0 : -1;
}

static void thermal_free(cpd_thermal *th)
{
    if (!th)
        return;
    free(th->pinv0), free(th->Lp0), free(th->Li0), free(th->Lx0), free(th->Linv0), free(th->y0);
    free(th->pinvb), free(th->Lpb), free(th->Lib), free(th->Lxb), free(th->Linvb), free(th->yb);
    free(th->C), free(th->Cdt), free(th->area), free(th->rp), free(th->ci), free(th->w), free(th->dS);
    free(th->single), free(th->ringbase), free(th->W), free(th->fold);
    fft_release(th);
    free(th->rhs), free(th->d), free(th->r), free(th->z), free(th->pv), free(th->wv), free(th->kTs),
        free(th->Ts);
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

static void precond(const cpd_thermal *th, const double *restrict r, double *restrict z);
static void conduct(const cpd_thermal *th, const double *restrict x, double *restrict y);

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

/* assemble mode m of A_ref (upper triangle) and factor it: simplicial, packed LL' */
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

static int classify(const cpd_thermal *th, int node, int *rho, int *k);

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

static cpd_status factor_mode(const cpd_thermal *th, const cpd_grid *g, const double *dref, int m,
                              const mode_asm *as, cholmod_common *cc, cholmod_factor **out)
{
    const int nm = th->nrr + (m == 0 ? th->nsingle : 0), N = th->nphi;
    const double lam = 2.0 * (1.0 - cos(2.0 * M_PI * m / N)), sqN = sqrt((double)N);
    const size_t cap = (size_t)nm + (m > 0 && as ? (size_t)as->noff : (size_t)g->nedge);
    cholmod_triplet *t = cholmod_allocate_triplet(nm, nm, cap, 1, CHOLMOD_REAL, cc);
    double *diag = calloc((size_t)nm, sizeof(double));
    if (!t || !diag) {
        cholmod_free_triplet(&t, cc);
        free(diag);
        return cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory assembling mode %d", m);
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
    for (int rho = 0; rho < th->nrr; rho++)
        diag[rho] = dref[ring_node(th, rho)];
    if (m == 0)
        for (int s = 0; s < th->nsingle; s++)
            diag[th->nrr + s] = dref[th->single[s]];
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
                diag[th->nrr + sa] += w, diag[th->nrr + sb] += w;
                OFFDIAG(th->nrr + sa, th->nrr + sb, -w);
            }
        } else { /* cap or centre - ring: couples to the phi-mean (sqrt(N) q_0) only */
            int s = sa >= 0 ? sa : sb, rho = sa >= 0 ? rb : ra, k = sa >= 0 ? kb : ka;
            if (m == 0)
                diag[th->nrr + s] += w;
            if (k == 0) {
                diag[rho] += w;
                if (m == 0)
                    OFFDIAG(rho, th->nrr + s, -sqN * w);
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
    cholmod_sparse *A = cholmod_triplet_to_sparse(t, nz, cc);
    cholmod_free_triplet(&t, cc);
    cholmod_factor *L = A ? cholmod_analyze(A, cc) : NULL;
    if (L)
        cholmod_factorize(A, L, cc);
    cholmod_free_sparse(&A, cc);
    if (!L || cc->status != CHOLMOD_OK) {
        int s = cc->status, col = L ? (int)L->minor : -1;
        cholmod_free_factor(&L, cc);
        if (s == CHOLMOD_NOT_POSDEF)
            return cpd_error(CPD_ERR_RUNTIME,
                             "thermal: the conduction matrix is not positive definite (mode %d, column %d)",
                             m, col);
        return cpd_error(CPD_ERR_RUNTIME, "thermal: CHOLMOD factorization failed (mode %d, status %d)", m, s);
    }
    /* simplicial, packed, LL' with the diagonal first in each column: the form the solves
     * in precond read */
    int ok = cholmod_change_factor(CHOLMOD_REAL, 1, 0, 1, 1, L, cc) && L->is_ll && !L->is_super;
    for (int j = 0; ok && j < nm; j++)
        ok = ((const int *)L->i)[((const int *)L->p)[j]] == j;
    if (!ok) {
        int s = cc->status;
        cholmod_free_factor(&L, cc);
        return cpd_error(CPD_ERR_RUNTIME,
                         "thermal: CHOLMOD could not convert the factor (mode %d, status %d)", m, s);
    }
    *out = L;
    return cpd_ok();
}

/* the modes of A_ref and the DFT tables */
static cpd_status build_modes(cpd_thermal *th, const cpd_grid *g)
{
    const int N = g->nphi;
    th->nphi = N;
    th->nring = g->ngamma - 2;
    th->nshell = g->nshell;
    th->nsh = g->nr - 1;
    th->nrr = th->nsh * th->nring;
    th->nsingle = 2 * th->nsh + 1;
    th->npair = (N - 1) / 2;
    th->nblk = N / 2;
    const int H = th->npair;
    th->single = malloc(sizeof(int) * (size_t)th->nsingle);
    th->ringbase = malloc(sizeof(int) * (size_t)(th->nrr ? th->nrr : 1));
    th->use_fft = th->p.transform == CPD_THERMAL_TRANSFORM_FFT ||
                  (th->p.transform == CPD_THERMAL_TRANSFORM_AUTO && N > CPD_THERMAL_DENSE_MAX_NPHI);
    if (th->use_fft) {
        if (fft_setup(th) != 0) {
            return cpd_error(CPD_ERR_RUNTIME,
                             "thermal: FFTW could not plan the azimuthal transform (mesh.nphi = %d)", N);
        }
    } else {
        th->W = malloc(sizeof(v2d) * (H ? (size_t)H * (size_t)H : 1));
        th->fold = malloc(sizeof(v2d) * 3 * (size_t)(H ? H : 1));
    }
    double *dref = malloc(sizeof(double) * (size_t)th->n);
    if (!th->single || !th->ringbase || (!th->use_fft && (!th->W || !th->fold)) || !dref) {
        free(dref);
        return cpd_error(CPD_ERR_RUNTIME,
                         "thermal: out of memory for the azimuthal transform (mesh.nphi = %d)", N);
    }
    for (int rho = 0; rho < th->nrr; rho++)
        th->ringbase[rho] = ring_node(th, rho);
    for (int i = 1; i <= th->nsh; i++) {
        th->single[2 * (i - 1)] = cpd_grid_pole(g, i, 0);
        th->single[2 * (i - 1) + 1] = cpd_grid_pole(g, i, 1);
    }
    th->single[2 * th->nsh] = 0;
    for (int m = 1; m <= H && !th->use_fft; m++)
        for (int k = 1; k <= H; k++) {
            double a = 2.0 * M_PI * (double)(((long long)m * k) % N) / N; /* reduced first: exact */
            th->W[(size_t)(m - 1) * H + k - 1] = (v2d){ sqrt(2.0 / N) * cos(a), sqrt(2.0 / N) * sin(a) };
        }
    th->sref = th->p.h_ref_W_m2K + 4.0 * th->p.emissivity * CPD_SIGMA_SB * pow(th->p.T_ref_K, 3);
    for (int i = 0; i < th->n; i++)
        dref[i] = th->Cdt[i] + (i >= th->first_surface ? th->area[i - th->first_surface] * th->sref : 0.0);

    cholmod_common cc;
    cholmod_start(&cc);
    cc.print = 0;
    cc.error_handler = NULL;
    cc.nmethods = 1;
    cc.method[0].ordering = CHOLMOD_AMD;
    cc.postorder = 1;
    cc.supernodal = CHOLMOD_SIMPLICIAL;
    cc.final_ll = 1;
    cholmod_factor *L = NULL;
    cpd_status st = factor_mode(th, g, dref, 0, NULL, &cc, &L);
    if (!st.code) {
        const int n0 = th->n0 = th->nrr + th->nsingle;
        const int *Lp = L->p, *Li = L->i, *Pm = L->Perm;
        const double *Lx = L->x;
        size_t nnz = (size_t)Lp[n0] - (size_t)n0; /* strictly lower */
        th->factor_nnz += (double)Lp[n0];
        th->pinv0 = malloc(sizeof(int) * (size_t)n0);
        th->Lp0 = malloc(sizeof(int) * ((size_t)n0 + 1));
        th->Li0 = malloc(sizeof(int) * (nnz ? nnz : 1));
        th->Lx0 = malloc(sizeof(double) * (nnz ? nnz : 1));
        th->Linv0 = malloc(sizeof(double) * (size_t)n0);
        th->y0 = malloc(sizeof(double) * (size_t)n0);
        if (!th->pinv0 || !th->Lp0 || !th->Li0 || !th->Lx0 || !th->Linv0 || !th->y0) {
            st = cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory for the factor of mode 0");
        } else {
            size_t q = 0;
            for (int j = 0; j < n0; j++) {
                th->Linv0[j] = 1.0 / Lx[Lp[j]]; /* CHOLMOD keeps the diagonal first in a column */
                th->Lp0[j] = (int)q;
                for (int pp = Lp[j] + 1; pp < Lp[j + 1]; pp++) {
                    th->Li0[q] = Li[pp];
                    th->Lx0[q++] = Lx[pp];
                }
                th->pinv0[Pm[j]] = j;
            }
            th->Lp0[n0] = (int)q;
        }
        cholmod_free_factor(&L, &cc);
    }
    const int B = th->nblk, nb = th->nrr;
    mode_asm as = { 0 };
    if (!st.code && mode_asm_build(th, g, &as) != 0)
        st = cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory assembling the azimuthal modes");
    for (int m = 1; m <= B && !st.code; m++) {
        if ((st = factor_mode(th, g, dref, m, &as, &cc, &L)).code)
            break;
        const int *Lp = L->p, *Li = L->i, *Pm = L->Perm;
        const double *Lx = L->x;
        size_t nnz = (size_t)Lp[nb] - (size_t)nb;
        th->factor_nnz += (double)Lp[nb];
        if (m == 1) { /* the pattern, from the first */
            th->pinvb = malloc(sizeof(int) * (size_t)nb);
            th->Lpb = malloc(sizeof(int) * ((size_t)nb + 1));
            th->Lib = malloc(sizeof(int) * (nnz ? nnz : 1));
            th->Lxb = malloc(sizeof(v2d) * (nnz ? nnz : 1) * (size_t)B);
            th->Linvb = malloc(sizeof(v2d) * (size_t)nb * (size_t)B);
            th->yb = malloc(sizeof(v2d) * (size_t)nb * (size_t)B);
            if (!th->pinvb || !th->Lpb || !th->Lib || !th->Lxb || !th->Linvb || !th->yb) {
                cholmod_free_factor(&L, &cc);
                st = cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory for the azimuthal factors");
                break;
            }
            size_t q = 0;
            for (int j = 0; j < nb; j++) {
                th->Lpb[j] = (int)q;
                for (int pp = Lp[j] + 1; pp < Lp[j + 1]; pp++)
                    th->Lib[q++] = Li[pp];
                th->pinvb[Pm[j]] = j;
            }
            th->Lpb[nb] = (int)q;
        }
        /* same matrix pattern, same ordering, same factor pattern: checked, not assumed */
        int same = (size_t)th->Lpb[nb] == nnz;
        for (int j = 0; j < nb && same; j++) {
            same = th->pinvb[Pm[j]] == j && Lp[j + 1] - Lp[j] - 1 == th->Lpb[j + 1] - th->Lpb[j];
            for (int pp = Lp[j] + 1, q = th->Lpb[j]; same && pp < Lp[j + 1]; pp++, q++)
                same = Li[pp] == th->Lib[q];
        }
        if (!same) {
            cholmod_free_factor(&L, &cc);
            st =
                cpd_error(CPD_ERR_RUNTIME, "thermal: the factor of azimuthal mode %d has another pattern", m);
            break;
        }
        for (int j = 0; j < nb; j++) {
            double dj = 1.0 / Lx[Lp[j]];
            th->Linvb[(size_t)j * B + (m - 1)] = (v2d){ dj, dj };
            for (int pp = Lp[j] + 1, q = th->Lpb[j]; pp < Lp[j + 1]; pp++, q++)
                th->Lxb[(size_t)q * B + (m - 1)] = (v2d){ Lx[pp], Lx[pp] };
        }
        cholmod_free_factor(&L, &cc);
    }
    mode_asm_free(&as);
    cholmod_finish(&cc);
    free(dref);
    return st;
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
    const int n = g->n, ns = g->nsurf;
    const size_t dn = sizeof(double) * (size_t)n;
    th->C = malloc(dn), th->Cdt = malloc(dn), th->area = malloc(sizeof(double) * (size_t)ns);
    th->rp = calloc((size_t)n + 1, sizeof(int));
    th->ci = malloc(sizeof(int) * 2 * (size_t)g->nedge);
    th->w = malloc(sizeof(double) * 2 * (size_t)g->nedge);
    th->rhs = malloc(dn), th->d = malloc(dn), th->r = malloc(dn), th->z = malloc(dn);
    th->pv = malloc(dn), th->wv = malloc(dn);
    th->dS = malloc(sizeof(double) * (size_t)ns), th->kTs = malloc(sizeof(double) * (size_t)ns);
    th->Ts = malloc(sizeof(double) * (size_t)ns);
    if (!th->C || !th->Cdt || !th->area || !th->rp || !th->ci || !th->w || !th->dS || !th->rhs || !th->d ||
        !th->r || !th->z || !th->pv || !th->wv || !th->kTs || !th->Ts) {
        thermal_free(th);
        return cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory for %d nodes", n);
    }
    for (int i = 0; i < n; i++) {
        th->C[i] = p->rho_cp_J_m3K * g->volume_m3[i];
        th->Cdt[i] = th->C[i] / p->dt_s;
        th->volume_total += g->volume_m3[i];
    }
    for (int l = 0; l < ns; l++) {
        th->area[l] = g->area_m2[l];
        th->area_total += g->area_m2[l];
    }
    /* CSR of the conduction graph, both directions */
    for (int e = 0; e < g->nedge; e++) {
        th->rp[g->edge_a[e] + 1]++;
        th->rp[g->edge_b[e] + 1]++;
    }
    for (int i = 0; i < n; i++)
        th->rp[i + 1] += th->rp[i];
    int *fill = malloc(sizeof(int) * (size_t)n);
    if (!fill) {
        thermal_free(th);
        return cpd_error(CPD_ERR_RUNTIME, "thermal: out of memory for %d nodes", n);
    }
    memcpy(fill, th->rp, sizeof(int) * (size_t)n);
    for (int e = 0; e < g->nedge; e++) {
        int a = g->edge_a[e], b = g->edge_b[e];
        double kg = p->k_W_mK * g->edge_g_m[e];
        if (!(kg > 0.0) || !isfinite(kg)) {
            free(fill);
            thermal_free(th);
            return cpd_error(CPD_ERR_INPUT, "thermal: edge %d (%d-%d) has conductance %g W/K, need > 0", e, a,
                             b, kg);
        }
        th->ci[fill[a]] = b, th->w[fill[a]++] = kg;
        th->ci[fill[b]] = a, th->w[fill[b]++] = kg;
    }
    free(fill);
    if ((st = build_modes(th, g)).code) {
        thermal_free(th);
        return st;
    }
    /* the CG of a step takes A_ref p from a recursion that holds only if precond inverts
     * A_ref exactly (it does, to ~5e-16, when the grid is rotation-invariant): check once */
    double *x = th->d, *y = th->r, *zz = th->z, ex = 0.0, xx = 0.0;
    for (int i = 0; i < n; i++)
        x[i] = sin(1.0 + 0.7 * i);
    conduct(th, x, y);
    for (int i = 0; i < n; i++)
        y[i] +=
            (th->Cdt[i] + (i >= th->first_surface ? th->area[i - th->first_surface] * th->sref : 0.0)) * x[i];
    precond(th, y, zz);
    for (int i = 0; i < n; i++)
        ex += (zz[i] - x[i]) * (zz[i] - x[i]), xx += x[i] * x[i];
    if (!(ex <= 1e-20 * xx)) {
        thermal_free(th);
        return cpd_error(CPD_ERR_RUNTIME,
                         "thermal: the azimuthal factorization does not invert the reference matrix "
                         "(relative error %g): the grid is not rotation-invariant in phi",
                         sqrt(ex / xx));
    }
    *out = th;
    return cpd_ok();
}

/* y <- A_0^{-1} y, y in the factor's order */
static void solve0(const cpd_thermal *th)
{
    const int n = th->n0;
    const int *restrict Lp = th->Lp0, *restrict Li = th->Li0;
    const double *restrict Lx = th->Lx0, *restrict Linv = th->Linv0;
    double *restrict y = th->y0;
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

/* the same for the block: y[u][m-1] <- A_m^{-1} y[.][m-1] for every m at once */
static void solveb(const cpd_thermal *th)
{
    const int n = th->nrr, B = th->nblk;
    const int *restrict Lp = th->Lpb, *restrict Li = th->Lib;
    const v2d *restrict Lx = th->Lxb, *restrict Linv = th->Linvb;
    v2d *y = th->yb;
    for (int j = 0; j < n; j++) {
        v2d *yj = y + (size_t)j * B;
        const v2d *dj = Linv + (size_t)j * B;
        for (int m = 0; m < B; m++)
            yj[m] *= dj[m];
        for (int pp = Lp[j]; pp < Lp[j + 1]; pp++) {
            v2d *yi = y + (size_t)Li[pp] * B;
            const v2d *lx = Lx + (size_t)pp * B;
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
            for (int m = 0; m < B; m++)
                yj[m] -= lx[m] * yi[m];
        }
        for (int m = 0; m < B; m++)
            yj[m] *= dj[m];
    }
}

/* z = A_ref^{-1} r: real DFT over phi per ring, a solve per wavenumber, inverse DFT.
 * The transform folds x_k with x_{N-k}: (x_k + x_{N-k}, x_k - x_{N-k}) times the
 * (cos, sin) table gives the (cos, sin) coefficients of every wavenumber together.
 * For even N = 2M it folds again, k with M - k, whose table entries are (-1)^m (C, -S):
 * even and odd m then each need half the k.  (N/2)(N/4) two-lane products per ring
 * instead of the N^2 of the plain DFT. */
static void precond_dense(const cpd_thermal *th, const double *restrict r, double *restrict z)
{
    const int N = th->nphi, H = th->npair, B = th->nblk, nrr = th->nrr, even = (N % 2 == 0);
    const int M = N / 2, K2 = even ? (M - 1) / 2 : H, mid = even && M % 2 == 0 ? M / 2 - 1 : -1;
    const double rsN = 1.0 / sqrt((double)N), s2N = sqrt(2.0 / N);
    const v2d *restrict W = th->W;
    v2d *restrict f = th->fold, *restrict gp = th->fold + H, *restrict gm = th->fold + 2 * H;
    for (int rho = 0; rho < nrr; rho++) {
        const double *x = r + th->ringbase[rho];
        const double x0 = x[0], xh = even ? x[M] : 0.0;
        double se = 0.0, ae = 0.0; /* sum and alternating sum of the folded evens */
        for (int k = 1; k <= H; k++) {
            double e = x[k] + x[N - k];
            f[k - 1] = (v2d){ e, x[k] - x[N - k] };
            se += e;
            ae += (k % 2) ? -e : e;
        }
        th->y0[th->pinv0[rho]] = (x0 + xh + se) * rsN;
        v2d *yr = th->yb + (size_t)th->pinvb[rho] * B;
        if (even) {
            for (int k = 0; k < K2; k++) { /* k+1 with M-(k+1) */
                v2d a = f[k], b = f[M - 2 - k];
                gp[k] = (v2d){ a[0] + b[0], a[1] - b[1] };
                gm[k] = (v2d){ a[0] - b[0], a[1] + b[1] };
            }
            for (int m = 1; m <= H; m++) {
                const v2d *Wm = W + (size_t)(m - 1) * H, *g = (m % 2) ? gm : gp;
                v2d acc = { s2N * (x0 + (m % 2 ? -xh : xh)), 0.0 };
                for (int k = 0; k < K2; k++)
                    acc += g[k] * Wm[k];
                if (mid >= 0)
                    acc += f[mid] * Wm[mid];
                yr[m - 1] = acc;
            }
            yr[B - 1] = (v2d){ (x0 + (M % 2 ? -xh : xh) + ae) * rsN, 0.0 };
        } else {
            for (int m = 1; m <= H; m++) {
                const v2d *Wm = W + (size_t)(m - 1) * H;
                v2d acc = { s2N * x0, 0.0 };
                for (int k = 0; k < H; k++)
                    acc += f[k] * Wm[k];
                yr[m - 1] = acc;
            }
        }
    }
    for (int s = 0; s < th->nsingle; s++)
        th->y0[th->pinv0[nrr + s]] = r[th->single[s]];

    solve0(th);
    solveb(th);

    for (int rho = 0; rho < nrr; rho++) {
        double *x = z + th->ringbase[rho];
        const v2d *yr = th->yb + (size_t)th->pinvb[rho] * B;
        const double base = th->y0[th->pinv0[rho]] * rsN;
        const double nyq = even ? yr[B - 1][0] * rsN : 0.0;
        double sa = 0.0, aa = 0.0; /* sum and alternating sum of the cos coefficients */
        if (even) {                /* gp, gm: the even-m and odd-m sums at k+1 < M/2 */
            v2d fm = { 0.0, 0.0 };
            for (int k = 0; k < K2; k++)
                gp[k] = gm[k] = (v2d){ 0.0, 0.0 };
            for (int m = 1; m <= H; m++) {
                const v2d ab = yr[m - 1], *Wm = W + (size_t)(m - 1) * H;
                v2d *g = (m % 2) ? gm : gp;
                sa += ab[0];
                aa += (m % 2) ? -ab[0] : ab[0];
                for (int k = 0; k < K2; k++)
                    g[k] += ab * Wm[k];
                if (mid >= 0)
                    fm += ab * Wm[mid];
            }
            for (int k = 0; k < K2; k++) {
                v2d s = gp[k] + gm[k], d = gp[k] - gm[k];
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
                for (int k = 0; k < H; k++)
                    f[k] += ab * Wm[k];
            }
        }
        x[0] = base + s2N * sa + nyq;
        if (even)
            x[M] = base + s2N * aa + (M % 2 ? -nyq : nyq);
        for (int k = 1; k <= H; k++) {
            double c = f[k - 1][0], sn = f[k - 1][1];
            x[k] = base + c + sn + ((k % 2) ? -nyq : nyq);
            x[N - k] = base + c - sn + ((N - k) % 2 ? -nyq : nyq);
        }
    }
    for (int s = 0; s < th->nsingle; s++)
        z[th->single[s]] = th->y0[th->pinv0[nrr + s]];
}

/* z = A_ref^{-1} r with FFTW: the same orthonormal coefficients as precond_dense, from
 * one half-complex transform of all rings (r_m = sum x_k cos, i_m = -sum x_k sin), and
 * back through the unnormalized inverse with the scales folded in.  O(nphi log nphi)
 * time and O(nphi) memory per ring; equal to the dense path to rounding
 * (tests/core/test_thermal.c). */
static void precond_fft(const cpd_thermal *th, const double *restrict r, double *restrict z)
{
    const int N = th->nphi, H = th->npair, B = th->nblk, nrr = th->nrr, even = (N % 2 == 0);
    const double rsN = 1.0 / sqrt((double)N), s2N = sqrt(2.0 / N), hs2N = 0.5 * s2N;
    double *restrict buf = th->ring_buf, *restrict hc = th->ring_hc;
    for (int rho = 0; rho < nrr; rho++)
        memcpy(buf + (size_t)rho * N, r + th->ringbase[rho], sizeof(double) * (size_t)N);
    if (nrr)
        fftw_execute_r2r(th->fwd, buf, hc);
    for (int rho = 0; rho < nrr; rho++) {
        const double *c = hc + (size_t)rho * N;
        v2d *yr = th->yb + (size_t)th->pinvb[rho] * B;
        th->y0[th->pinv0[rho]] = c[0] * rsN;
        for (int m = 1; m <= H; m++)
            yr[m - 1] = (v2d){ s2N * c[m], -s2N * c[N - m] };
        if (even)
            yr[B - 1] = (v2d){ c[N / 2] * rsN, 0.0 };
    }
    for (int s = 0; s < th->nsingle; s++)
        th->y0[th->pinv0[nrr + s]] = r[th->single[s]];

    solve0(th);
    solveb(th);

    for (int rho = 0; rho < nrr; rho++) {
        double *c = hc + (size_t)rho * N;
        const v2d *yr = th->yb + (size_t)th->pinvb[rho] * B;
        c[0] = th->y0[th->pinv0[rho]] * rsN;
        for (int m = 1; m <= H; m++) {
            c[m] = hs2N * yr[m - 1][0];
            c[N - m] = -hs2N * yr[m - 1][1];
        }
        if (even)
            c[N / 2] = yr[B - 1][0] * rsN;
    }
    if (nrr)
        fftw_execute_r2r(th->inv, hc, buf);
    for (int rho = 0; rho < nrr; rho++)
        memcpy(z + th->ringbase[rho], buf + (size_t)rho * N, sizeof(double) * (size_t)N);
    for (int s = 0; s < th->nsingle; s++)
        z[th->single[s]] = th->y0[th->pinv0[nrr + s]];
}

static void precond(const cpd_thermal *th, const double *restrict r, double *restrict z)
{
    if (th->use_fft)
        precond_fft(th, r, z);
    else
        precond_dense(th, r, z);
}

/* y = K x in difference form, so that sum_i (K x)_i vanishes to the round-off of the
 * flows rather than of k g x (this is applied to T, not to a small increment) */
static void conduct(const cpd_thermal *th, const double *restrict x, double *restrict y)
{
    const int n = th->n;
    const int *restrict rp = th->rp, *restrict ci = th->ci;
    const double *restrict w = th->w;
    for (int i = 0; i < n; i++) {
        double xi = x[i], s = 0.0;
        for (int pp = rp[i]; pp < rp[i + 1]; pp++)
            s += w[pp] * (xi - x[ci[pp]]);
        y[i] = s;
    }
}

static double dot(int n, const double *restrict a, const double *restrict b)
{
    double s0 = 0.0, s1 = 0.0;
    int i = 0;
    for (; i + 1 < n; i += 2) {
        s0 += a[i] * b[i];
        s1 += a[i + 1] * b[i + 1];
    }
    if (i < n)
        s0 += a[i] * b[i];
    return s0 + s1;
}

/* Preconditioned CG on A = A_ref + diag(dS) (surface) from th->d, whose residual is in
 * th->r, until |r| <= cg_rtol |rhs|.  With z = A_ref^{-1} r exact, w = A_ref p follows
 * p's own recursion (w = r + beta w), so A p = w + dS p costs no matrix product.
 * Returns 0 if converged. */
static int pcg(cpd_thermal *th, double bnorm, int *iters)
{
    const int n = th->n, fs = th->first_surface;
    double *restrict d = th->d, *restrict r = th->r, *restrict z = th->z;
    double *restrict p = th->pv, *restrict w = th->wv;
    const double *restrict dS = th->dS;
    const double tol2 = th->p.cg_rtol * th->p.cg_rtol * bnorm * bnorm;
    double rr = dot(n, r, r);
    int it = 0;
    if (rr > tol2) {
        precond(th, r, z);
        memcpy(p, z, sizeof(double) * (size_t)n);
        memcpy(w, r, sizeof(double) * (size_t)n);
        double rz = dot(n, r, z), pw = rz;
        while (it < th->p.cg_max_iter) {
            double pq = pw;
            for (int i = fs; i < n; i++)
                pq += p[i] * dS[i - fs] * p[i];
            if (!(pq > 0.0))
                break;
            const double alpha = rz / pq;
            rr = 0.0;
            for (int i = 0; i < fs; i++) {
                d[i] += alpha * p[i];
                r[i] -= alpha * w[i];
                rr += r[i] * r[i];
            }
            for (int i = fs; i < n; i++) {
                d[i] += alpha * p[i];
                r[i] -= alpha * (w[i] + dS[i - fs] * p[i]);
                rr += r[i] * r[i];
            }
            it++;
            if (rr <= tol2)
                break;
            precond(th, r, z);
            const double rz1 = dot(n, r, z), beta = rz1 / rz;
            rz = rz1;
            pw = 0.0;
            for (int i = 0; i < n; i++) {
                p[i] = z[i] + beta * p[i];
                w[i] = r[i] + beta * w[i];
                pw += p[i] * w[i];
            }
        }
    }
    *iters = it;
    return (rr <= tol2 && isfinite(rr)) ? 0 : -1;
}

cpd_status cpd_thermal_step(cpd_thermal *th, const cpd_thermal_bc *bc, const double *T_old_K, double *T_new_K,
                            cpd_thermal_energy *e)
{
    const int n = th->n, ns = th->nsurf, fs = th->first_surface;
    const double dt = th->p.dt_s, sig = CPD_SIGMA_SB;
    const double eps = bc->emissivity, q_in = bc->q_in_W_m2, Tinf = bc->T_inf_K;
    const double T4 = Tinf * Tinf * Tinf * Tinf;
    const double *h = bc->h_W_m2K;
    const int pmax = bc->picard_max > 1 ? bc->picard_max : 1;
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

    /* interior rows -K T_old, fixed over the Picard iterations; d = 0, r = rhs */
    conduct(th, T_old_K, th->rhs);
    double bn2_int = 0.0;
    for (int i = 0; i < fs; i++) {
        double b = -th->rhs[i];
        th->rhs[i] = b;
        th->r[i] = b;
        th->d[i] = 0.0;
        bn2_int += b * b;
    }
    for (int l = 0; l < ns; l++) {
        th->kTs[l] = th->rhs[fs + l];
        th->Ts[l] = T_old_K[fs + l];
        th->d[fs + l] = 0.0;
    }

    int m = 0, cg_total = 0;
    for (;;) {
        m++;
        /* surface rows linearized about Ts; after the first pass the residual of the
         * current d changes by the change of these rows only */
        double bn2 = bn2_int;
        for (int l = 0; l < ns; l++) {
            int i = fs + l;
            double A = th->area[l], Ts = th->Ts[l], Ts3 = Ts * Ts * Ts;
            double s = A * (h[l] + 4.0 * eps * sig * Ts3);
            double b =
                A * (q_in + h[l] * Tinf + eps * sig * (3.0 * Ts3 * Ts + T4)) - s * T_old_K[i] - th->kTs[l];
            double dS = s - A * th->sref;
            if (m == 1)
                th->r[i] = b;
            else
                th->r[i] += (b - th->rhs[i]) - (dS - th->dS[l]) * th->d[i];
            th->rhs[i] = b;
            th->dS[l] = dS;
            bn2 += b * b;
        }
        int it = 0, rc = pcg(th, sqrt(bn2), &it);
        cg_total += it;
        if (rc != 0)
            return cpd_error(
                CPD_ERR_RUNTIME,
                "thermal: CG did not reach relative residual %g in %d iterations (Picard iteration %d)",
                th->p.cg_rtol, th->p.cg_max_iter, m);
        if (eps == 0.0 || m >= pmax)
            break;
        /* re-linearize unless the surface moved less than the tolerance */
        double change = 0.0;
        for (int l = 0; l < ns; l++) {
            double c = fabs(T_old_K[fs + l] + th->d[fs + l] - th->Ts[l]);
            if (c > change)
                change = c;
        }
        if (change < bc->picard_tol_K)
            break;
        for (int l = 0; l < ns; l++)
            th->Ts[l] = T_old_K[fs + l] + th->d[fs + l];
    }

    /* the balance of the step as applied (the last linearization) */
    double dE = 0.0;
    for (int i = 0; i < n; i++) {
        T_new_K[i] = T_old_K[i] + th->d[i];
        dE += th->C[i] * (T_new_K[i] - T_old_K[i]);
    }
    if (!isfinite(dE))
        return cpd_error(CPD_ERR_RUNTIME, "thermal: non-finite temperature after the step");
    double Qc = 0.0, Qr = 0.0;
    for (int l = 0; l < ns; l++) {
        double A = th->area[l], Tn = T_new_K[fs + l], Ts = th->Ts[l], Ts3 = Ts * Ts * Ts;
        Qc += A * h[l] * (Tn - Tinf);
        Qr += A * (4.0 * Ts3 * Tn - 3.0 * Ts3 * Ts - T4);
    }
    e->Q_in_J = dt * q_in * th->area_total;
    e->Q_conv_J = dt * Qc;
    e->Q_rad_J = dt * eps * sig * Qr;
    e->dE_J = dE;
    e->residual_J = dE - (e->Q_in_J - e->Q_conv_J - e->Q_rad_J);
    e->cg_iterations = cg_total;
    e->picard_iterations = m;
    return cpd_ok();
}

double cpd_thermal_stored_J(const cpd_thermal *th, const double *T_K, double T_ref_K)
{
    double s = 0.0;
    for (int i = 0; i < th->n; i++)
        s += th->C[i] * (T_K[i] - T_ref_K);
    return s;
}

double cpd_thermal_mean_K(const cpd_thermal *th, const double *T_K)
{
    double s = 0.0;
    for (int i = 0; i < th->n; i++)
        s += th->C[i] * T_K[i];
    return s / (th->p.rho_cp_J_m3K * th->volume_total);
}

double cpd_thermal_factor_nnz(const cpd_thermal *th)
{
    return th->factor_nnz;
}
