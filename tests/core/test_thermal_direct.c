/* The production thermal solver (per-azimuthal-mode factors as the preconditioner of
 * CG on the true matrix) against an independent direct solve of the same step with a
 * fresh 3-D CHOLMOD factorization: same temperatures to round-off, for non-uniform
 * surface h (which breaks the rotational symmetry the preconditioner relies on), the
 * heater and linearized radiation, small and large steps; and the solve on the mirror half
 * (docs/model.md §5 "Mirror symmetry") for h and T symmetric about z = 0, odd and even ngamma,
 * and on the quarter for h and T symmetric about z = 0 and x = 0 too (nphi a multiple of 4,
 * with nodes on x = 0, or not, with edges across it; FFTW). */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "curiepend/thermal_direct.h"
#include "grid_images.h"

/* mirror: h and T0 made symmetric about z = 0 and the half solve asked for (1), or symmetric
 * about x = 0 as well and the quarter asked for (2) */
static void compare(int nr, int ng, int nphi, double dt, int mirror)
{
    cpd_grid g;
    memset(&g, 0, sizeof g);
    cpd_status st = cpd_grid_create(nr, ng, nphi, 0.015, &g);
    CHECK(st.code == 0, "grid: %s", st.msg);
    if (st.code)
        return;
    const cpd_thermal_params p = { .rho_cp_J_m3K = 8765.0 * 555.0,
                                   .k_W_mK = 65.0,
                                   .dt_s = dt,
                                   .h_ref_W_m2K = 10.0,
                                   .T_ref_K = 631.0,
                                   .emissivity = 0.8,
                                   .cg_rtol = 1e-13,
                                   .cg_max_iter = CPD_THERMAL_CG_MAX_ITER };
    double *h = malloc(sizeof(double) * g.nsurf), *T0 = malloc(sizeof(double) * g.n);
    double *T1 = malloc(sizeof(double) * g.n), *T2 = malloc(sizeof(double) * g.n);
    for (int q = 0; q < g.nsurf; q++) {
        const double *x = g.pos0_m + 3 * (g.first_surface + q);
        h[q] = 5.0 + 2000.0 * fabs(x[0]) + 500.0 * (x[1] > 0 ? x[1] : 0.0); /* non-uniform, asymmetric */
    }
    for (int i = 0; i < g.n; i++) {
        const double *x = g.pos0_m + 3 * i;
        T0[i] = 600.0 + 2000.0 * (mirror == 2 ? 100.0 * x[0] * x[0] : x[0] * x[1]) +
                300.0 * (mirror ? x[2] * x[2] * 100.0 : x[2]); /* non-uniform */
    }
    for (int i = 0; i < g.n && mirror == 2; i++) /* pairs (i, x(i)) and their z images alike */
        T0[i] = T0[cpd_test_x_image(&g, i)] = fmax(T0[i], T0[cpd_test_x_image(&g, i)]);
    for (int q = 0; q < g.nsurf && mirror == 2; q++)
        h[q] = h[cpd_test_x_image(&g, g.first_surface + q) - g.first_surface] =
            fmax(h[q], h[cpd_test_x_image(&g, g.first_surface + q) - g.first_surface]);
    for (int i = 0; i < g.n && mirror; i++) /* the images' positions differ by rounding */
        T0[i] = T0[cpd_test_z_image(&g, i)] = fmax(T0[i], T0[cpd_test_z_image(&g, i)]);
    for (int q = 0; q < g.nsurf && mirror; q++)
        h[q] = h[cpd_test_z_image(&g, g.first_surface + q) - g.first_surface] =
            fmax(h[q], h[cpd_test_z_image(&g, g.first_surface + q) - g.first_surface]);
    const cpd_thermal_bc bc = { .h_W_m2K = h,
                                .q_in_W_m2 = 17683.9,
                                .T_inf_K = 298.15,
                                .emissivity = 0.8,
                                .picard_max = 1,
                                .picard_tol_K = 1e-6,
                                .mirror = mirror != 0,
                                .quarter = mirror == 2 };
    cpd_thermal *th = NULL;
    st = cpd_thermal_create(&g, &p, &th);
    CHECK(st.code == 0, "create: %s", st.msg);
    cpd_thermal_energy e = { 0 };
    if (!st.code)
        st = cpd_thermal_step(th, &bc, T0, T1, &e);
    CHECK(st.code == 0, "step: %s", st.msg);
    if (st.code) { /* nothing to compare: the failure is counted */
        cpd_thermal_destroy(th);
        cpd_grid_destroy(&g);
        free(h), free(T0), free(T1), free(T2);
        return;
    }
    cpd_thermal_direct_stats ds;
    st = cpd_thermal_direct_step(&g, &p, &bc, T0, T2, &ds);
    CHECK(st.code == 0, "direct: %s", st.msg);
    double dmax = 0.0, emax = 0.0;
    for (int i = 0; i < g.n; i++) {
        dmax = fmax(dmax, fabs(T2[i] - T0[i]));
        emax = fmax(emax, fabs(T1[i] - T2[i]));
    }
    printf("mesh %2dx%2dx%2d dt %-5g%s: max |T_cg - T_direct| = %.3e K for a largest step change of %.4g K "
           "(relative %.2e; CG iterations %d; 3-D factor nnz %.0f)\n",
           nr, ng, nphi, dt,
           mirror == 2 ? " (quarter)"
           : mirror    ? " (mirror half)"
                       : "",
           emax, dmax, emax / dmax, e.cg_iterations, ds.nnz_L);
    CHECK(e.mirror_half == (mirror != 0) && e.mirror_quarter == (mirror == 2),
          "solved on the half: %d, on the quarter %d, asked %d", e.mirror_half, e.mirror_quarter, mirror);
    if (mirror == 2)
        CHECK(cpd_thermal_quarter_unknowns(th) > 0 &&
                  4 * cpd_thermal_quarter_unknowns(th) < 2 * cpd_thermal_mirror_unknowns(th) + g.n,
              "the quarter has %d unknowns (half %d, whole %d)", cpd_thermal_quarter_unknowns(th),
              cpd_thermal_mirror_unknowns(th), g.n);
    /* the direct solve computes T' itself, so its rounding is ~1e-13 of |T| (~600 K);
     * a wrong preconditioner or a loose CG shows as errors of order 1e-3 of the change */
    CHECK(emax <= 1e-10 * dmax + 1e-13 * 600.0, "solvers agree: %g K of %g K", emax, dmax);
    cpd_thermal_destroy(th);
    cpd_grid_destroy(&g);
    free(h), free(T0), free(T1), free(T2);
}

int main(void)
{
    compare(9, 13, 24, 1e-3, 0);
    compare(9, 13, 24, 0.5, 0);
    compare(6, 9, 15, 0.05, 0); /* odd nphi */
    compare(12, 17, 32, 2.0, 0);
    compare(9, 13, 24, 0.5, 1);
    compare(6, 10, 15, 0.05, 1); /* even ngamma, odd nphi */
    compare(5, 7, 80, 0.5, 1);   /* FFTW */
    compare(9, 13, 24, 0.5, 2);  /* the quarter: nodes on x = 0 */
    compare(6, 10, 18, 0.05, 2); /* even ngamma, nphi = 2 mod 4: edges across x = 0 */
    compare(5, 7, 80, 0.5, 2);   /* FFTW */
    return check_exit("test_thermal_direct");
}
