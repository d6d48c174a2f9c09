/* Forced convection (docs/model.md §3): the Ranz-Marshall correlation eq:Nusselt against
 * values computed by hand (40-digit decimal arithmetic, Python's decimal module:
 * Nu = 2 + 0.6 Re^1/2 Pr^1/3 below Re = 200, 0.37 Re^0.6 Pr^1/3 from 200 on), including
 * the jump at Re = 200 the paper's two branches make; then cpd_convection_update per
 * surface node against h = Nu(Re) k_inf / D with Re = rho_f v D / mu_f computed here
 * from the scenario's air values and each node's own speed (rotated to theta here, while
 * the update takes each node's distance from the pivot axis, a constant of the rigid bob,
 * and factors sqrt(Re) and Re^0.6: within 2e-15 of h at 400 random (theta, omega) across
 * both branches on the default mesh). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "curiepend/convection.h"
#include "curiepend/state.h"

#define PR_DEFAULT (1.846e-5 * 1007.0 / 0.0263) /* the default air: mu_f Cp_f / k_inf */

static void test_nusselt_values(void)
{
    /* { Re, Pr, Nu } by hand; Pr = 0.7068144486692015 is the default air */
    static const double ref[][3] = {
        { 0.0, PR_DEFAULT, 2.0 },
        { 1.0, PR_DEFAULT, 2.534465557552144740 },
        { 50.0, PR_DEFAULT, 5.779242200557705334 },
        { 199.999999, PR_DEFAULT, 9.558484382219199641 },
        { 200.0, PR_DEFAULT, 7.917502230334475557 },
        { 1000.0, PR_DEFAULT, 20.79553974940234027 },
        { 99999.0, PR_DEFAULT, 329.5851162973045831 },
        { 200.0, 0.71, 7.929378904081373057 },
    };
    for (size_t i = 0; i < sizeof ref / sizeof ref[0]; i++) {
        char what[80];
        snprintf(what, sizeof what, "Nu(Re = %g, Pr = %.4f)", ref[i][0], ref[i][1]);
        CHECK_NEAR(cpd_convection_nusselt(ref[i][0], ref[i][1]), ref[i][2], 1e-13 * ref[i][2], what);
    }
    /* the jump at Re = 200 as the paper writes it: the lower branch's limit is
     * 2 + 0.6 sqrt(200) 0.71^1/3 = 9.569822529 (Pr = 0.71), the upper branch starts at 7.929 */
    const double below = cpd_convection_nusselt(nextafter(200.0, 0.0), 0.71),
                 at = cpd_convection_nusselt(200.0, 0.71);
    CHECK_NEAR(below, 9.569822529055447805, 1e-12, "Nu just below Re = 200");
    CHECK(below - at > 1.64 && below - at < 1.65, "the jump at Re = 200: %.6f -> %.6f", below, at);
    /* outside the correlation: not extrapolated */
    CHECK(isnan(cpd_convection_nusselt(1e5, PR_DEFAULT)), "Re = 1e5 is outside");
    CHECK(isnan(cpd_convection_nusselt(-1.0, PR_DEFAULT)), "Re < 0");
    CHECK(isnan(cpd_convection_nusselt(NAN, PR_DEFAULT)), "Re = NaN");
}

/* h of every surface node for (theta, omega), recomputed here from the scenario */
static double expected_h(const cpd_scenario *sc, const cpd_model *m, int q, double th, double om)
{
    const double D = 2.0 * sc->radius_m,
                 Pr = sc->air_viscosity_Pa_s * sc->air_heat_capacity_J_kgK / sc->air_conductivity_W_mK;
    if (sc->conv_model == CPD_CONV_FIXED)
        return sc->h_W_m2K;
    double v = fabs(om) * (sc->rod_length_m + sc->radius_m);
    if (sc->conv_model == CPD_CONV_LOCAL) {
        /* the node's global position: bob centre + rotated material offset */
        const double *p = m->grid.pos0_m + 3 * (m->grid.first_surface + q);
        const double L = sc->rod_length_m + sc->radius_m;
        const double x = L * sin(th) + cos(th) * p[0] - sin(th) * p[1];
        const double y = -L * cos(th) + sin(th) * p[0] + cos(th) * p[1];
        v = fabs(om) * hypot(x, y);
    }
    const double Re = sc->air_density_kg_m3 * v * D / sc->air_viscosity_Pa_s;
    const double Nu = Re < 200.0 ? 2.0 + 0.6 * sqrt(Re) * cbrt(Pr) : 0.37 * pow(Re, 0.6) * cbrt(Pr);
    return Nu * sc->air_conductivity_W_mK / D;
}

static void check_model(cpd_conv_model cm, double th, double om)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.nr = 3, sc.ngamma = 7, sc.nphi = 12;
    sc.conv_model = cm;
    sc.h_W_m2K = 12.5;
    cpd_model m;
    cpd_status st = cpd_model_create(&sc, &m);
    CHECK(st.code == 0, "model: %s", st.msg);
    if (st.code)
        return;
    double *h = malloc(sizeof(double) * (size_t)m.grid.nsurf);
    double hmean = NAN, remax = NAN;
    st = cpd_convection_update(&m, th, om, h, &hmean, &remax);
    CHECK(st.code == 0, "convection %s: %s", cpd_conv_model_name(cm), st.msg);
    double worst = 0.0, hA = 0.0, A = 0.0, hmin = INFINITY, hmax = 0.0;
    for (int q = 0; q < m.grid.nsurf && !st.code; q++) {
        const double want = expected_h(&sc, &m, q, th, om);
        worst = fmax(worst, fabs(h[q] - want) / want);
        hA += want * m.grid.area_m2[q], A += m.grid.area_m2[q];
        hmin = fmin(hmin, h[q]), hmax = fmax(hmax, h[q]);
    }
    CHECK(worst < 1e-13, "%s, omega %g: per-node h off by %.3g relative", cpd_conv_model_name(cm), om, worst);
    CHECK_NEAR(hmean, hA / A, 1e-13 * hA / A, "area-weighted mean h");
    if (cm == CPD_CONV_LOCAL && om != 0.0)
        CHECK(hmax > hmin * 1.01, "local: the outer side moves faster (h %g .. %g)", hmin, hmax);
    else
        CHECK(hmax == hmin, "%s: uniform h (%g .. %g)", cpd_conv_model_name(cm), hmin, hmax);
    if (cm == CPD_CONV_FIXED)
        CHECK(remax == 0.0, "fixed: no Reynolds number (%g)", remax);
    free(h);
    cpd_model_destroy(&m);
}

/* the factored update against the formula at random (theta, omega), default mesh */
static void test_factored(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    cpd_model m;
    if (cpd_model_create(&sc, &m).code)
        return;
    double *h = malloc(sizeof(double) * (size_t)m.grid.nsurf), worst = 0.0, hmean = 0.0, remax = 0.0;
    int below = 0, above = 0;
    unsigned st = 12345u;
    for (int t = 0; t < 400; t++) {
        st = st * 1103515245u + 12345u;
        const double th = ((st >> 8) / 16777216.0 - 0.5) * 6.283;
        st = st * 1103515245u + 12345u;
        const double om = ((st >> 8) / 16777216.0 - 0.5) * 24.0;
        if (cpd_convection_update(&m, th, om, h, &hmean, &remax).code)
            break;
        for (int q = 0; q < m.grid.nsurf; q++) {
            const double want = expected_h(&sc, &m, q, th, om);
            worst = fmax(worst, fabs(h[q] - want) / want);
        }
        below += remax < 200.0, above += remax >= 200.0;
    }
    printf(
        "factored h against the formula: worst %.3g relative (%d steps all below Re 200, %d reaching it)\n",
        worst, below, above);
    CHECK(below > 20 && above > 20, "both branches: %d, %d", below, above);
    CHECK(worst <= 2e-15, "factored h off by %.3g relative", worst);
    free(h);
    cpd_model_destroy(&m);
}

static void test_update(void)
{
    check_model(CPD_CONV_LOCAL, 0.3, 0.0); /* at rest: Nu = 2 everywhere */
    check_model(CPD_CONV_LOCAL, 0.3, 2.5); /* Re ~ 200..250 across the bob: both branches */
    check_model(CPD_CONV_LOCAL, -1.1, -9.0);
    check_model(CPD_CONV_CENTER, 0.2, 1.7);
    check_model(CPD_CONV_FIXED, 0.2, 1.7);
    /* the Re = 200 jump seen through h: with the centre speed, Re = 200 at
     * omega = 200 mu_f / (rho_f D L) */
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.nr = 3, sc.ngamma = 5, sc.nphi = 8, sc.conv_model = CPD_CONV_CENTER;
    cpd_model m;
    cpd_status st = cpd_model_create(&sc, &m);
    CHECK(st.code == 0, "model: %s", st.msg);
    if (st.code)
        return;
    const double D = 2.0 * sc.radius_m, L = sc.rod_length_m + sc.radius_m;
    const double om200 = 200.0 * sc.air_viscosity_Pa_s / (sc.air_density_kg_m3 * D * L);
    double h[64], hlo, hhi, re;
    st = cpd_convection_update(&m, 0.0, om200 * (1.0 - 1e-9), h, &hlo, &re);
    CHECK(st.code == 0 && re < 200.0, "just below: Re %.12g", re);
    st = cpd_convection_update(&m, 0.0, om200 * (1.0 + 1e-9), h, &hhi, &re);
    CHECK(st.code == 0 && re > 200.0, "just above: Re %.12g", re);
    const double kD = sc.air_conductivity_W_mK / D;
    CHECK_NEAR(hlo / kD, 9.558484401115, 1e-7, "h below the jump / (k/D)");
    CHECK_NEAR(hhi / kD, 7.917502230334, 1e-7, "h above the jump / (k/D)");
    /* Re >= 1e5 is refused, not extrapolated */
    st = cpd_convection_update(&m, 0.0, om200 * 501.0, h, &hlo, &re);
    CHECK(st.code == CPD_ERR_RUNTIME && strstr(st.msg, "Reynolds"), "Re = 1e5 refused: %s", st.msg);
    cpd_model_destroy(&m);
}

int main(void)
{
    test_nusselt_values();
    test_update();
    test_factored();
    return check_exit("test_convection");
}
