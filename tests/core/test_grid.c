/* The spherical grid: totals, positions, numbering, edges, and the exactness of the
 * finite-volume operator on T = r^2 (eq:D_terms with exact volumes). */
#include "check.h"
#include "curiepend/grid.h"

#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static int cmp_pair(const void *a, const void *b)
{
    const long long x = *(const long long *)a, y = *(const long long *)b;
    return (x > y) - (x < y);
}

static double norm3(const double *p)
{
    return sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
}

static void check_mesh(int nr, int ngamma, int nphi, double R)
{
    char what[160];
    cpd_grid g;
    cpd_status st = cpd_grid_create(nr, ngamma, nphi, R, &g);
    CHECK(st.code == CPD_OK, "create (%d,%d,%d): %s", nr, ngamma, nphi, st.msg);
    if (st.code)
        return;
    snprintf(what, sizeof what, "mesh (%d,%d,%d)", nr, ngamma, nphi);

    /* counts */
    long n = cpd_grid_node_count(nr, ngamma, nphi);
    CHECK(n == g.n && g.nshell == 2 + (ngamma - 2) * nphi && g.n == 1 + (nr - 1) * g.nshell,
          "%s: n %d, node_count %ld, nshell %d", what, g.n, n, g.nshell);
    CHECK(g.nsurf == g.nshell && g.first_surface == g.n - g.nshell, "%s: surface range [%d, %d)", what,
          g.first_surface, g.n);

    /* totals to round-off */
    double V = 0.0, A = 0.0;
    for (int i = 0; i < g.n; i++) {
        CHECK(g.volume_m3[i] > 0.0, "%s: volume of node %d = %g", what, i, g.volume_m3[i]);
        V += g.volume_m3[i];
    }
    for (int l = 0; l < g.nsurf; l++) {
        CHECK(g.area_m2[l] > 0.0, "%s: area of surface node %d = %g", what, l, g.area_m2[l]);
        A += g.area_m2[l];
    }
    CHECK_NEAR(V / (4.0 / 3.0 * M_PI * R * R * R), 1.0, 1e-13, what);
    CHECK_NEAR(A / (4.0 * M_PI * R * R), 1.0, 1e-13, what);

    /* positions: centre, shell radii, the index helpers against (r, gamma, phi) */
    const double dr = R / (nr - 1), dg = M_PI / (ngamma - 1), dphi = 2.0 * M_PI / nphi;
    CHECK(norm3(g.pos0_m) == 0.0, "%s: centre at |p| = %g", what, norm3(g.pos0_m));
    int seen = 1;
    for (int i = 1; i < nr; i++) {
        double r = (i == nr - 1) ? R : i * dr;
        for (int s = 0; s < 2; s++) {
            const double *p = g.pos0_m + 3 * cpd_grid_pole(&g, i, s);
            CHECK(p[0] == 0.0 && p[1] == 0.0 && fabs(p[2] - (s ? -r : r)) <= 1e-15 * R,
                  "%s: pole (%d,%d) at (%g,%g,%g)", what, i, s, p[0], p[1], p[2]);
            seen++;
        }
        for (int j = 1; j < ngamma - 1; j++)
            for (int k = 0; k < nphi; k++) {
                int id = cpd_grid_ring(&g, i, j, k);
                const double *p = g.pos0_m + 3 * id;
                double want[3] = { r * sin(j * dg) * cos(k * dphi), r * sin(j * dg) * sin(k * dphi),
                                   r * cos(j * dg) };
                double err = sqrt((p[0] - want[0]) * (p[0] - want[0]) + (p[1] - want[1]) * (p[1] - want[1]) +
                                  (p[2] - want[2]) * (p[2] - want[2]));
                CHECK(err <= 1e-14 * R, "%s: ring node (%d,%d,%d) = %d off by %g", what, i, j, k, id, err);
                seen++;
            }
        for (int l = 0; l < g.nshell; l++) { /* every node of shell i at radius r_i */
            int id = 1 + (i - 1) * g.nshell + l;
            CHECK(fabs(norm3(g.pos0_m + 3 * id) - r) <= 1e-14 * R, "%s: node %d at |p| %.17g, want %.17g",
                  what, id, norm3(g.pos0_m + 3 * id), r);
        }
    }
    CHECK(seen == g.n, "%s: helpers cover %d of %d nodes", what, seen, g.n);
    CHECK(cpd_grid_ring(&g, nr - 1, 1, 0) >= g.first_surface && cpd_grid_pole(&g, nr - 1, 1) == g.n - 1,
          "%s: surface shell not at the end", what);

    /* edges: count, each undirected pair once, conductance > 0, only between neighbours */
    int nring = ngamma - 2;
    int want_edges = (nr - 1) * (g.nshell + (nring + 1) * nphi + nring * nphi);
    CHECK(g.nedge == want_edges, "%s: %d edges, want %d", what, g.nedge, want_edges);
    long long *pairs = malloc(sizeof(long long) * (size_t)g.nedge);
    int *deg = calloc((size_t)g.n, sizeof(int));
    int bad_g = 0, bad_far = 0;
    for (int e = 0; e < g.nedge; e++) {
        int a = g.edge_a[e], b = g.edge_b[e];
        CHECK(a >= 0 && b >= 0 && a < g.n && b < g.n && a != b, "%s: edge %d = (%d, %d)", what, e, a, b);
        if (!(a >= 0 && b >= 0 && a < g.n && b < g.n))
            continue;
        int lo = a < b ? a : b, hi = a < b ? b : a;
        pairs[e] = (long long)lo * g.n + hi;
        deg[a]++, deg[b]++;
        if (!(g.edge_g_m[e] > 0.0) || !isfinite(g.edge_g_m[e]))
            bad_g++;
        /* neighbours are at most one radial step plus one angular arc apart */
        const double *pa = g.pos0_m + 3 * a, *pb = g.pos0_m + 3 * b;
        double dist = sqrt((pa[0] - pb[0]) * (pa[0] - pb[0]) + (pa[1] - pb[1]) * (pa[1] - pb[1]) +
                           (pa[2] - pb[2]) * (pa[2] - pb[2]));
        if (!(dist > 0.0 && dist <= 1.0000001 * fmax(dr, R * fmax(dg, dphi))))
            bad_far++;
    }
    CHECK(bad_g == 0, "%s: %d edges with conductance <= 0 or not finite", what, bad_g);
    CHECK(bad_far == 0, "%s: %d edges between non-neighbours", what, bad_far);
    qsort(pairs, (size_t)g.nedge, sizeof *pairs, cmp_pair);
    int dup = 0;
    for (int e = 1; e < g.nedge; e++)
        dup += pairs[e] == pairs[e - 1];
    CHECK(dup == 0, "%s: %d duplicate edges", what, dup);
    /* degrees: centre nshell; interior ring nodes 6 (2 radial, 2 polar, 2 azimuthal) */
    CHECK(deg[0] == g.nshell, "%s: centre degree %d, want %d", what, deg[0], g.nshell);
    if (nr >= 4 && ngamma >= 5) {
        int id = cpd_grid_ring(&g, 2, 2, 1);
        CHECK(deg[id] == 6, "%s: interior ring node degree %d", what, deg[id]);
        int cap = cpd_grid_pole(&g, 2, 0);
        CHECK(deg[cap] == nphi + 2, "%s: cap degree %d, want %d", what, deg[cap], nphi + 2);
    }

    /* the operator is exact for T = r^2: sum of the fluxes into a CV (plus 2R A through
     * the surface) = integral of Laplacian(r^2) = 6 V, at every node */
    double *flux = calloc((size_t)g.n, sizeof(double));
    for (int e = 0; e < g.nedge; e++) {
        int a = g.edge_a[e], b = g.edge_b[e];
        double Ta = pow(norm3(g.pos0_m + 3 * a), 2), Tb = pow(norm3(g.pos0_m + 3 * b), 2);
        flux[a] += g.edge_g_m[e] * (Tb - Ta);
        flux[b] += g.edge_g_m[e] * (Ta - Tb);
    }
    for (int l = 0; l < g.nsurf; l++)
        flux[g.first_surface + l] += 2.0 * R * g.area_m2[l];
    double worst = 0.0;
    for (int i = 0; i < g.n; i++) {
        double rel = fabs(flux[i] - 6.0 * g.volume_m3[i]) / (6.0 * g.volume_m3[i]);
        if (rel > worst)
            worst = rel;
    }
    CHECK(worst <= 1e-10, "%s: Laplacian(r^2) != 6 at a CV, worst relative %g", what, worst);

    /* linear fields are harmonic: the flux sum into an interior CV is a truncation error;
     * against the flows through its faces it is ~0.066 dg^2 on all meshes here (second
     * order in the angles; a first-order slip in the polar or azimuthal forms is not) */
    double lin_worst = 0.0;
    for (int c = 0; c < 3; c++) {
        memset(flux, 0, sizeof(double) * (size_t)g.n);
        double *mag = calloc((size_t)g.n, sizeof(double));
        for (int e = 0; e < g.nedge; e++) {
            int a = g.edge_a[e], b = g.edge_b[e];
            double f = g.edge_g_m[e] * (g.pos0_m[3 * b + c] - g.pos0_m[3 * a + c]);
            flux[a] += f, flux[b] -= f;
            mag[a] += fabs(f), mag[b] += fabs(f);
        }
        for (int i = 0; i < g.first_surface; i++)
            if (mag[i] > 0.0 && fabs(flux[i]) / mag[i] > lin_worst)
                lin_worst = fabs(flux[i]) / mag[i];
        free(mag);
    }
    CHECK(lin_worst <= 0.1 * dg * dg,
          "%s: Laplacian(x, y, z) in an interior CV is %g of the flows, > 0.1 dg^2", what, lin_worst);
    printf("%-16s n=%6d edges=%6d  sumV-1=%9.2e sumA-1=%9.2e  lap(r^2) %8.1e  lap(x,y,z)/flows %8.1e = %.3f "
           "dg^2\n",
           what, g.n, g.nedge, V / (4.0 / 3.0 * M_PI * R * R * R) - 1.0, A / (4.0 * M_PI * R * R) - 1.0,
           worst, lin_worst, lin_worst / (dg * dg));

    free(flux);
    free(pairs);
    free(deg);
    /* the z image: a node at (x, y, -z) to 4 eps R, an involution, the plane's nodes fixed */
    int zi_ok = 1, zi_inv = 1, fixed = 0;
    for (int a = 0; a < g.n; a++) {
        const int b = cpd_grid_z_image(&g, a);
        if (b < 0 || b >= g.n) {
            zi_ok = 0;
            break;
        }
        const double *pa = g.pos0_m + 3 * a, *pb = g.pos0_m + 3 * b, tol = 4.0 * 2.220446049250313e-16 * R;
        zi_ok &= fabs(pa[0] - pb[0]) <= tol && fabs(pa[1] - pb[1]) <= tol && fabs(pa[2] + pb[2]) <= tol;
        zi_inv &= cpd_grid_z_image(&g, b) == a;
        fixed += a == b;
    }
    CHECK(zi_ok && zi_inv, "%s: z image (positions %d, involution %d)", what, zi_ok, zi_inv);
    CHECK(fixed == 1 + (ngamma % 2 ? (nr - 1) * nphi : 0), "%s: %d nodes on the plane are their own image",
          what, fixed);
    cpd_grid_destroy(&g);
    CHECK(g.n == 0 && g.pos0_m == NULL, "%s: destroy leaves a zeroed grid", what);
}

static void check_bad(int nr, int ngamma, int nphi, double R, const char *key)
{
    cpd_grid g;
    memset(&g, 0x5a, sizeof g);
    cpd_status st = cpd_grid_create(nr, ngamma, nphi, R, &g);
    CHECK(st.code == CPD_ERR_INPUT, "(%d,%d,%d,R=%g) gave code %d", nr, ngamma, nphi, R, st.code);
    CHECK(strstr(st.msg, key) != NULL, "(%d,%d,%d): message names no %s: %s", nr, ngamma, nphi, key, st.msg);
    CHECK(g.n == 0 && g.pos0_m == NULL && g.edge_a == NULL, "(%d,%d,%d): grid not zeroed on failure", nr,
          ngamma, nphi);
    cpd_grid_destroy(&g); /* safe on the zeroed grid */
    if (R > 0.0)
        CHECK(cpd_grid_node_count(nr, ngamma, nphi) == -1, "(%d,%d,%d): node_count %ld, want -1", nr, ngamma,
              nphi, cpd_grid_node_count(nr, ngamma, nphi));
}

int main(void)
{
    check_mesh(10, 13, 24, 0.015); /* the default */
    check_mesh(2, 3, 3, 0.015);    /* the smallest: centre + one surface shell */
    check_mesh(3, 4, 5, 1.0);      /* even ngamma (no equator ring), odd nphi */
    check_mesh(7, 9, 16, 2.5);
    check_mesh(21, 27, 40, 0.015);

    check_bad(1, 13, 24, 0.015, "mesh.nr");
    check_bad(0, 13, 24, 0.015, "mesh.nr");
    check_bad(10, 2, 24, 0.015, "mesh.ngamma");
    check_bad(10, 13, 2, 0.015, "mesh.nphi");
    check_bad(10, 13, -5, 0.015, "mesh.nphi");
    check_bad(2000, 2000, 2000, 0.015, "2000000");                 /* too many nodes */
    check_bad(2147483647, 2147483647, 2147483647, 0.015, "nodes"); /* no overflow */
    check_bad(3, 3, 2147483647, 0.015, "nodes");
    check_bad(10, 13, 24, 0.0, "bob.radius_m");
    check_bad(10, 13, 24, NAN, "bob.radius_m");
    CHECK(cpd_grid_node_count(10, 13, 24) == 2395, "default mesh: %ld nodes",
          cpd_grid_node_count(10, 13, 24));
    CHECK(cpd_grid_node_count(2, 3, 3) == 6, "smallest mesh: %ld nodes", cpd_grid_node_count(2, 3, 3));
    return check_exit("test_grid");
}
