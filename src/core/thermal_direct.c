/* Reference solve of one thermal step with a 3-D CHOLMOD factorization (see the header). */
#include "curiepend/thermal_direct.h"

#include <cholmod.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* upper triangle of C/dt + K + S* as triplets (stype > 0) */
static cholmod_triplet *assemble(const cpd_grid *g, const cpd_thermal_params *p, const cpd_thermal_bc *bc,
                                 const double *T_old, cholmod_common *cc)
{
    const int n = g->n;
    cholmod_triplet *t = cholmod_allocate_triplet(n, n, (size_t)n + (size_t)g->nedge, 1, CHOLMOD_REAL, cc);
    if (!t)
        return NULL;
    int *ti = t->i, *tj = t->j;
    double *tx = t->x;
    double *diag = calloc((size_t)n, sizeof *diag);
    if (!diag) {
        cholmod_free_triplet(&t, cc);
        return NULL;
    }
    for (int i = 0; i < n; i++)
        diag[i] = p->rho_cp_J_m3K * g->volume_m3[i] / p->dt_s;
    size_t k = 0;
    for (int e = 0; e < g->nedge; e++) {
        const int a = g->edge_a[e], b = g->edge_b[e];
        const double c = p->k_W_mK * g->edge_g_m[e];
        diag[a] += c;
        diag[b] += c;
        ti[k] = a < b ? a : b;
        tj[k] = a < b ? b : a;
        tx[k++] = -c;
    }
    for (int q = 0; q < g->nsurf; q++) {
        const double Ts = T_old[g->first_surface + q];
        diag[g->first_surface + q] +=
            g->area_m2[q] * (bc->h_W_m2K[q] + 4.0 * bc->emissivity * CPD_SIGMA_SB * Ts * Ts * Ts);
    }
    for (int i = 0; i < n; i++) {
        ti[k] = tj[k] = i;
        tx[k++] = diag[i];
    }
    t->nnz = k;
    free(diag);
    return t;
}

cpd_status cpd_thermal_direct_step(const cpd_grid *g, const cpd_thermal_params *p, const cpd_thermal_bc *bc,
                                   const double *T_old_K, double *T_new_K, cpd_thermal_direct_stats *stats)
{
    cholmod_common cc;
    cholmod_start(&cc);
    cpd_status st = cpd_ok();
    cholmod_sparse *A = NULL;
    cholmod_factor *L = NULL;
    cholmod_dense *b = NULL, *x = NULL;
    cholmod_triplet *t = assemble(g, p, bc, T_old_K, &cc);
    if (t)
        A = cholmod_triplet_to_sparse(t, 0, &cc);
    b = cholmod_zeros(g->n, 1, CHOLMOD_REAL, &cc);
    if (!A || !b) {
        st = cpd_error(CPD_ERR_RUNTIME, "thermal_direct: out of memory for %d nodes", g->n);
        goto done;
    }
    double *bx = b->x;
    for (int i = 0; i < g->n; i++)
        bx[i] = p->rho_cp_J_m3K * g->volume_m3[i] / p->dt_s * T_old_K[i];
    for (int q = 0; q < g->nsurf; q++) {
        const double Ts = T_old_K[g->first_surface + q], Ti = bc->T_inf_K;
        bx[g->first_surface + q] +=
            g->area_m2[q] * (bc->q_in_W_m2 + bc->h_W_m2K[q] * Ti +
                             bc->emissivity * CPD_SIGMA_SB * (3.0 * Ts * Ts * Ts * Ts + Ti * Ti * Ti * Ti));
    }
    const double t0 = now_s();
    L = cholmod_analyze(A, &cc);
    const double t1 = now_s();
    if (!L || !cholmod_factorize(A, L, &cc) || cc.status != CHOLMOD_OK) {
        st =
            cpd_error(CPD_ERR_RUNTIME, "thermal_direct: CHOLMOD factorization failed (status %d)", cc.status);
        goto done;
    }
    const double t2 = now_s();
    x = cholmod_solve(CHOLMOD_A, L, b, &cc);
    const double t3 = now_s();
    if (!x) {
        st = cpd_error(CPD_ERR_RUNTIME, "thermal_direct: CHOLMOD solve failed");
        goto done;
    }
    memcpy(T_new_K, x->x, sizeof(double) * (size_t)g->n);
    if (stats) {
        stats->nnz_L = cc.lnz; /* from the analysis */
        stats->analyze_s = t1 - t0;
        stats->factor_s = t2 - t1;
        stats->solve_s = t3 - t2;
    }
done:
    cholmod_free_dense(&x, &cc);
    cholmod_free_dense(&b, &cc);
    cholmod_free_factor(&L, &cc);
    cholmod_free_sparse(&A, &cc);
    cholmod_free_triplet(&t, &cc);
    cholmod_finish(&cc);
    return st;
}
