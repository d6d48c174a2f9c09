/* Forced convection per surface node (docs/model.md §3, eq:conv_boundary, eq:Nusselt,
 * eq:Re_Pr). */
#include "curiepend/convection.h"

#include <math.h>

/* eq:Nusselt with pr3 = Pr^(1/3), which a step computes once for all its nodes */
static double nusselt_pr3(double Re, double pr3)
{
    /* eq:Nusselt as the paper writes it: the two branches do not meet at Re = 200
     * (Nu drops from 9.570 to 7.929 with Pr = 0.71; tests/core/test_convection.c); kept as written, docs/model.md §3 */
    if (!(Re >= 0.0) || Re >= CPD_CONVECTION_RE_MAX)
        return NAN;
    if (Re < 200.0)
        return 2.0 + 0.6 * sqrt(Re) * pr3;
    return 0.37 * pow(Re, 0.6) * pr3;
}

double cpd_convection_nusselt(double Re, double Pr)
{
    return nusselt_pr3(Re, cbrt(Pr));
}

/* h at the surface nodes: with model = local, Re = (rho_f D / mu_f) |omega| d at the node's
 * distance d from the pivot axis (a constant of the rigid bob), so a step takes one sqrt and
 * one pow of (rho_f D / mu_f) |omega| and the model's sqrt(d), d^0.6; against sqrt(Re) and
 * Re^0.6 of the product that is a few roundings, below 1e-15 of h
 * (tests/core/test_convection.c) */
cpd_status cpd_convection_update(const cpd_model *m, double theta_rad, double omega_rad_s, double *h_W_m2K,
                                 double *h_mean_W_m2K, double *Re_max)
{
    (void)theta_rad; /* the speed of a point of the rigid bob does not depend on theta */
    const cpd_grid *g = &m->grid;
    const double kD = m->k_air_per_D_W_m2K, pr3 = cbrt(m->Pr);
    const double a = m->Re_per_speed_s_m * fabs(omega_rad_s); /* Re per m of distance from the axis */
    const double sa = sqrt(a), pa = pow(a, 0.6);
    double hA = 0.0, A = 0.0, remax = 0.0;
    for (int q = 0; q < g->nsurf; q++) {
        double h;
        if (m->conv_model == CPD_CONV_FIXED) {
            h = m->h_fixed_W_m2K;
        } else {
            const int local = m->conv_model == CPD_CONV_LOCAL;
            /* centre: the bob centre's speed |omega| L at every node */
            const double Re = a * (local ? m->conv_dist_m[q] : m->L_m);
            if (Re > remax)
                remax = Re;
            if (!(Re < CPD_CONVECTION_RE_MAX))
                return cpd_error(
                    CPD_ERR_RUNTIME,
                    "Reynolds number %.4g at omega = %.4g rad/s is outside the Ranz-Marshall range "
                    "(Re < 1e5, docs/model.md §3); not extrapolated",
                    Re, omega_rad_s);
            if (!local)
                h = nusselt_pr3(Re, pr3) * kD;
            else if (Re < 200.0) /* eq:Nusselt's two branches, factored */
                h = (2.0 + 0.6 * (sa * m->conv_sqrt_dist[q]) * pr3) * kD;
            else
                h = 0.37 * (pa * m->conv_dist_p06[q]) * pr3 * kD;
        }
        h_W_m2K[q] = h;
        hA += h * g->area_m2[q];
        A += g->area_m2[q];
    }
    *h_mean_W_m2K = hA / A;
    *Re_max = remax;
    return cpd_ok();
}
