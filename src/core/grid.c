/* The bob's structured spherical grid (docs/model.md §3, paper §5.1): node-centred
 * control volumes (CVs) with faces midway between nodes.
 *
 * Radial:    r_i = i dr, dr = R/(nr-1); CV faces at r_i -+ dr/2; the centre CV is the
 *            ball r < dr/2, the surface CV the half shell [R - dr/2, R].
 * Polar:     gamma_j = j dg, dg = pi/(ngamma-1); faces at gamma_j -+ dg/2; one cap CV
 *            per pole per shell, gamma in [0, dg/2] and [pi - dg/2, pi].
 * Azimuthal: phi_k = k dphi, dphi = 2 pi/nphi, faces at phi_k -+ dphi/2 (periodic).
 *
 * Volumes and outer areas are the exact integrals over those CVs, so they sum to
 * 4/3 pi R^3 and 4 pi R^2 to round-off.  The solid angle of a node's angular CV is
 *   ring j: (cos(gamma_j - dg/2) - cos(gamma_j + dg/2)) dphi = 2 sin(gamma_j) sin(dg/2) dphi
 *   cap:    2 pi (1 - cos(dg/2))                               = 4 pi sin^2(dg/4)
 * (the product forms avoid the cancellation of the differences near the poles).
 *
 * Conductances g = face area / node distance, so the heat flow across a face is
 * k g (T_a - T_b).  Multiplied out, they are the stencil of eq:D_terms times the CV
 * volume, with these choices (r-, r+ the CV's radial faces, L_i = (r+^2 - r-^2)/(2 r_i)):
 *
 *   radial (i,l)-(i+1,l):  (r_i + dr/2)^2 Omega_l / dr; centre-(1,l): (dr/2)^2 Omega_l / dr.
 *       The exact volumes make the radial operator exact for T = r^2 (discrete Laplacian
 *       = 6 V at every interior node, centre included), hence second order in r; the
 *       paper's r^2 dr volume would be O(1) wrong in the first shell.
 *   polar (j)-(j+1) and cap-(1,k):  sin(gamma_f) dphi * L_i r_i / (r_i dg) = sin(gamma_f) dphi L_i / dg
 *       face area sin(gamma_f) dphi (r+^2 - r-^2)/2 over the arc r_i dg.
 *   azimuthal (k)-(k+1):  L_i r_i dg / (r_i sin(gamma_j) dphi) = L_i dg / (sin(gamma_j) dphi)
 *       face area dg (r+^2 - r-^2)/2 over the arc r_i sin(gamma_j) dphi.
 * L_i = dr in the interior shells (the D_gamma, D_phi terms of eq:D_terms times V);
 * in the surface half shell L = (R^2 - (R - dr/2)^2)/(2R), the radial weight that is
 * exact for fields linear in r (T = x, y, z).  The polar midpoint sin(gamma_j) is
 * exact for the azimuthal flux of the l = 1 modes (T = sin(gamma) cos(phi)).
 *
 * The operator sum_b k g_ab (T_a - T_b) is symmetric with zero row sums (conservative);
 * divided by the volumes it is the finite-volume Laplacian. */
#include "curiepend/grid.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

long cpd_grid_node_count(int nr, int ngamma, int nphi)
{
    if (nr < 2 || ngamma < 3 || nphi < 3)
        return -1;
    /* stepwise so nothing overflows: every factor is bounded before the next product */
    long long ring = (long long)(ngamma - 2) * (long long)nphi; /* <= INT_MAX^2 < 2^62 */
    if (ring > CPD_GRID_MAX_NODES)
        return -1;
    long long shell = 2 + ring;
    if ((long long)(nr - 1) > CPD_GRID_MAX_NODES)
        return -1;
    long long n = 1 + (long long)(nr - 1) * shell; /* <= 2e6 * 2e6 */
    if (n > CPD_GRID_MAX_NODES)
        return -1;
    return (long)n;
}

int cpd_grid_ring(const cpd_grid *g, int i, int j, int k)
{
    return 1 + (i - 1) * g->nshell + 1 + (j - 1) * g->nphi + k;
}

int cpd_grid_pole(const cpd_grid *g, int i, int south)
{
    return 1 + (i - 1) * g->nshell + (south ? g->nshell - 1 : 0);
}

int cpd_grid_z_image(const cpd_grid *g, int node)
{
    if (node == 0)
        return 0;
    const int i = 1 + (node - 1) / g->nshell, l = (node - 1) % g->nshell;
    if (l == 0 || l == g->nshell - 1)
        return cpd_grid_pole(g, i, l == 0);
    const int j = 1 + (l - 1) / g->nphi, k = (l - 1) % g->nphi;
    return cpd_grid_ring(g, i, g->ngamma - 1 - j, k);
}

void cpd_grid_destroy(cpd_grid *g)
{
    if (!g)
        return;
    free(g->pos0_m);
    free(g->volume_m3);
    free(g->area_m2);
    free(g->edge_a);
    free(g->edge_b);
    free(g->edge_g_m);
    memset(g, 0, sizeof *g);
}

static cpd_status count_error(int nr, int ngamma, int nphi)
{
    if (nr < 2)
        return cpd_error(CPD_ERR_INPUT, "mesh.nr = %d is out of range: need mesh.nr >= 2", nr);
    if (ngamma < 3)
        return cpd_error(
            CPD_ERR_INPUT,
            "mesh.ngamma = %d is out of range: need mesh.ngamma >= 3 (odd puts a ring on the equator)",
            ngamma);
    if (nphi < 3)
        return cpd_error(CPD_ERR_INPUT, "mesh.nphi = %d is out of range: need mesh.nphi >= 3", nphi);
    long long ring = (long long)(ngamma - 2) * (long long)nphi;
    long long n = (ring > CPD_GRID_MAX_NODES || nr - 1 > CPD_GRID_MAX_NODES)
                      ? -1
                      : 1 + (long long)(nr - 1) * (2 + ring);
    if (n < 0)
        return cpd_error(CPD_ERR_INPUT,
                         "mesh.nr = %d, mesh.ngamma = %d, mesh.nphi = %d give more than %d nodes "
                         "(1 + (nr-1)*(2 + (ngamma-2)*nphi)); reduce them",
                         nr, ngamma, nphi, CPD_GRID_MAX_NODES);
    return cpd_error(CPD_ERR_INPUT,
                     "mesh.nr = %d, mesh.ngamma = %d, mesh.nphi = %d give %lld nodes "
                     "(1 + (nr-1)*(2 + (ngamma-2)*nphi)), more than %d; reduce them",
                     nr, ngamma, nphi, n, CPD_GRID_MAX_NODES);
}

cpd_status cpd_grid_create(int nr, int ngamma, int nphi, double R_m, cpd_grid *g)
{
    memset(g, 0, sizeof *g);
    long nl = cpd_grid_node_count(nr, ngamma, nphi);
    if (nl < 0)
        return count_error(nr, ngamma, nphi);
    if (!(R_m > 0.0) || !isfinite(R_m))
        return cpd_error(CPD_ERR_INPUT, "bob.radius_m = %g is out of range: need a finite value > 0", R_m);

    const int n = (int)nl;
    const int nring = ngamma - 2; /* rings per shell */
    const int nshell = 2 + nring * nphi;
    const int nsh = nr - 1; /* shells */
    /* radial: nshell per shell (from the shell inside, the centre for shell 1);
     * polar: (nring + 1) * nphi per shell; azimuthal: nring * nphi per shell */
    const int nedge = nsh * (nshell + (nring + 1) * nphi + nring * nphi);

    g->nr = nr;
    g->ngamma = ngamma;
    g->nphi = nphi;
    g->nshell = nshell;
    g->n = n;
    g->first_surface = 1 + (nsh - 1) * nshell;
    g->nsurf = nshell;
    g->R_m = R_m;
    g->nedge = nedge;
    g->pos0_m = malloc(sizeof(double) * 3 * (size_t)n);
    g->volume_m3 = malloc(sizeof(double) * (size_t)n);
    g->area_m2 = malloc(sizeof(double) * (size_t)nshell);
    g->edge_a = malloc(sizeof(int) * (size_t)nedge);
    g->edge_b = malloc(sizeof(int) * (size_t)nedge);
    g->edge_g_m = malloc(sizeof(double) * (size_t)nedge);
    double *omega = malloc(sizeof(double) * (size_t)nshell); /* solid angle per angular node */
    double *sing = malloc(sizeof(double) * (size_t)ngamma);  /* sin(gamma_j) */
    double *cosg = malloc(sizeof(double) * (size_t)ngamma);
    double *sinf = malloc(sizeof(double) * (size_t)ngamma); /* sin of the face gamma_j + dg/2 */
    double *cosp = malloc(sizeof(double) * (size_t)nphi);
    double *sinp = malloc(sizeof(double) * (size_t)nphi);
    if (!g->pos0_m || !g->volume_m3 || !g->area_m2 || !g->edge_a || !g->edge_b || !g->edge_g_m || !omega ||
        !sing || !cosg || !sinf || !cosp || !sinp) {
        free(omega), free(sing), free(cosg), free(sinf), free(cosp), free(sinp);
        cpd_grid_destroy(g);
        return cpd_error(CPD_ERR_RUNTIME, "grid: out of memory for %d nodes", n);
    }

    const double dr = R_m / nsh;
    const double dg = M_PI / (ngamma - 1);
    const double dphi = 2.0 * M_PI / nphi;

    /* angular tables; the poles are set exactly so sin(pi) is 0, not 1.2e-16 */
    for (int j = 0; j < ngamma; j++) {
        double gam = j * dg;
        sing[j] = (j == 0 || j == ngamma - 1) ? 0.0 : sin(gam);
        cosg[j] = (j == 0) ? 1.0 : (j == ngamma - 1) ? -1.0 : cos(gam);
        sinf[j] = sin(gam + 0.5 * dg);
    }
    for (int k = 0; k < nphi; k++) {
        cosp[k] = cos(k * dphi);
        sinp[k] = sin(k * dphi);
    }
    {
        double s4 = sin(0.25 * dg);
        double cap = 4.0 * M_PI * s4 * s4;
        double s2 = 2.0 * sin(0.5 * dg) * dphi;
        omega[0] = cap;
        omega[nshell - 1] = cap;
        for (int j = 1; j <= nring; j++)
            for (int k = 0; k < nphi; k++)
                omega[1 + (j - 1) * nphi + k] = s2 * sing[j];
    }

    /* nodes: positions and volumes */
    g->pos0_m[0] = g->pos0_m[1] = g->pos0_m[2] = 0.0;
    g->volume_m3[0] = 4.0 * M_PI / 3.0 * pow(0.5 * dr, 3);
    for (int i = 1; i <= nsh; i++) {
        double r = (i == nsh) ? R_m : i * dr;
        double rm = (i - 0.5) * dr, rp = (i == nsh) ? R_m : (i + 0.5) * dr;
        double shell3 = (rp * rp * rp - rm * rm * rm) / 3.0;
        int base = 1 + (i - 1) * nshell;
        for (int l = 0; l < nshell; l++) {
            double *p = g->pos0_m + 3 * (size_t)(base + l);
            if (l == 0 || l == nshell - 1) {
                p[0] = p[1] = 0.0;
                p[2] = (l == 0) ? r : -r;
            } else {
                int j = 1 + (l - 1) / nphi, k = (l - 1) % nphi;
                p[0] = r * sing[j] * cosp[k];
                p[1] = r * sing[j] * sinp[k];
                p[2] = r * cosg[j];
            }
            g->volume_m3[base + l] = shell3 * omega[l];
        }
    }
    for (int l = 0; l < nshell; l++)
        g->area_m2[l] = R_m * R_m * omega[l];

    /* edges, each undirected pair once: per shell radial (inward), polar, azimuthal */
    int e = 0;
#define ADD_EDGE(A, B, G)     \
    do {                      \
        g->edge_a[e] = (A);   \
        g->edge_b[e] = (B);   \
        g->edge_g_m[e] = (G); \
        e++;                  \
    } while (0)
    for (int i = 1; i <= nsh; i++) {
        int base = 1 + (i - 1) * nshell;
        double rface = (i - 0.5) * dr; /* the face between shell i-1 (or the centre) and i */
        double rad = rface * rface / dr;
        for (int l = 0; l < nshell; l++)
            ADD_EDGE(i == 1 ? 0 : base - nshell + l, base + l, rad * omega[l]);

        double r = (i == nsh) ? R_m : i * dr;
        double rm = (i - 0.5) * dr, rp = (i == nsh) ? R_m : (i + 0.5) * dr;
        double Lr = (rp * rp - rm * rm) / (2.0 * r); /* = dr except in the surface half shell */
        double pol = Lr * dphi / dg;
        int north = base, south = base + nshell - 1;
        for (int k = 0; k < nphi; k++) /* cap-ring 1, face at dg/2 */
            ADD_EDGE(north, base + 1 + k, pol * sinf[0]);
        for (int j = 1; j < nring; j++) /* ring j - ring j+1, face at gamma_j + dg/2 */
            for (int k = 0; k < nphi; k++)
                ADD_EDGE(base + 1 + (j - 1) * nphi + k, base + 1 + j * nphi + k, pol * sinf[j]);
        for (int k = 0; k < nphi; k++) /* last ring - south cap, face at pi - dg/2 */
            ADD_EDGE(base + 1 + (nring - 1) * nphi + k, south, pol * sinf[nring]);
        for (int j = 1; j <= nring; j++) { /* azimuthal, periodic */
            double az = Lr * dg / (sing[j] * dphi);
            int rb = base + 1 + (j - 1) * nphi;
            for (int k = 0; k < nphi; k++)
                ADD_EDGE(rb + k, rb + (k + 1) % nphi, az);
        }
    }
#undef ADD_EDGE

    free(omega), free(sing), free(cosg), free(sinf), free(cosp), free(sinp);
    if (e != nedge) { /* cannot happen: the count above is the loop's */
        cpd_grid_destroy(g);
        return cpd_error(CPD_ERR_RUNTIME, "grid: built %d edges, expected %d", e, nedge);
    }
    return cpd_ok();
}
