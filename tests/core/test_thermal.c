/* The implicit conduction solver: conservation, symmetry, the energy balance of every
 * step, exact solutions (Incropera's series for a sphere with convection, the decaying
 * eigenmodes of an insulated sphere), the observed spatial order, symmetries of the
 * surface condition, and radiation against the lumped ODE. */
#include "check.h"
#include "curiepend/grid.h"
#include "curiepend/thermal.h"

#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* the bob's material (docs/model.md §3) unless a test says otherwise */
#define RHO_CP (8765.0 * 555.0)
#define K_BOB 65.0
#define R_BOB 0.015
/* the tolerance these tests were written for (tighter than the solver.cg_rtol default) */
#define CG_RTOL 1e-13

typedef struct sim {
    cpd_grid g;
    cpd_thermal *th;
    double *T, *T2, *h; /* T (n), scratch (n), h (nsurf) */
} sim;

static int sim_open(sim *s, int nr, int ngamma, int nphi, double R, const cpd_thermal_params *p)
{
    memset(s, 0, sizeof *s);
    cpd_status st = cpd_grid_create(nr, ngamma, nphi, R, &s->g);
    CHECK(st.code == CPD_OK, "grid (%d,%d,%d): %s", nr, ngamma, nphi, st.msg);
    if (st.code)
        return 0;
    st = cpd_thermal_create(&s->g, p, &s->th);
    CHECK(st.code == CPD_OK, "thermal (%d,%d,%d): %s", nr, ngamma, nphi, st.msg);
    if (st.code)
        return 0;
    s->T = calloc((size_t)s->g.n, sizeof(double));
    s->T2 = calloc((size_t)s->g.n, sizeof(double));
    s->h = calloc((size_t)s->g.nsurf, sizeof(double));
    return 1;
}

static void sim_close(sim *s)
{
    cpd_thermal_destroy(s->th);
    cpd_grid_destroy(&s->g);
    free(s->T), free(s->T2), free(s->h);
    memset(s, 0, sizeof *s);
}

/* one step T -> T; returns the status code */
static int sim_step(sim *s, const cpd_thermal_bc *bc, cpd_thermal_energy *e)
{
    cpd_status st = cpd_thermal_step(s->th, bc, s->T, s->T2, e);
    CHECK(st.code == CPD_OK, "step: %s", st.msg);
    double *t = s->T;
    s->T = s->T2;
    s->T2 = t;
    return st.code;
}

static double balance_scale(const cpd_thermal_energy *e)
{
    return fabs(e->Q_in_J) + fabs(e->Q_conv_J) + fabs(e->Q_rad_J) + fabs(e->dE_J);
}

static const double *xyz(const sim *s, int i)
{
    return s->g.pos0_m + 3 * i;
}

static cpd_thermal_params bob_params(double dt, double h_ref, double T_ref, double eps)
{
    cpd_thermal_params p = { .rho_cp_J_m3K = RHO_CP,
                             .k_W_mK = K_BOB,
                             .dt_s = dt,
                             .h_ref_W_m2K = h_ref,
                             .T_ref_K = T_ref,
                             .emissivity = eps,
                             .cg_rtol = CG_RTOL,
                             .cg_max_iter = CPD_THERMAL_CG_MAX_ITER };
    return p;
}

/* ---- bad input ---- */
static void test_inputs(void)
{
    cpd_grid g;
    cpd_thermal *th = NULL;
    CHECK(cpd_grid_create(4, 5, 6, R_BOB, &g).code == CPD_OK, "grid");
    struct {
        cpd_thermal_params p;
        const char *key;
    } bad[] = {
        { { .rho_cp_J_m3K = RHO_CP, .k_W_mK = 0.0, .dt_s = 1e-3 }, "bob.conductivity_W_mK" },
        { { .rho_cp_J_m3K = RHO_CP, .k_W_mK = K_BOB, .dt_s = -1e-3 }, "time.dt_s" },
        { { .rho_cp_J_m3K = NAN, .k_W_mK = K_BOB, .dt_s = 1e-3 }, "rho*cp" },
        { { .rho_cp_J_m3K = RHO_CP, .k_W_mK = K_BOB, .dt_s = 1e-3, .emissivity = -0.1 }, "bob.emissivity" },
        { { .rho_cp_J_m3K = RHO_CP, .k_W_mK = K_BOB, .dt_s = 1e-3, .cg_rtol = CG_RTOL, .cg_max_iter = -2 },
          "cg_max_iter" },
        { { .rho_cp_J_m3K = RHO_CP, .k_W_mK = K_BOB, .dt_s = 1e-3, .cg_max_iter = 5 }, "solver.cg_rtol" },
    };
    for (size_t c = 0; c < sizeof bad / sizeof bad[0]; c++) {
        cpd_status st = cpd_thermal_create(&g, &bad[c].p, &th);
        CHECK(st.code == CPD_ERR_INPUT && th == NULL, "bad params %zu: code %d", c, st.code);
        CHECK(strstr(st.msg, bad[c].key) != NULL, "bad params %zu: message names no %s: %s", c, bad[c].key,
              st.msg);
    }
    cpd_thermal_params p = bob_params(1e-3, 10.0, 600.0, 0.8);
    cpd_status st = cpd_thermal_create(&g, &p, &th);
    CHECK(st.code == CPD_OK, "create: %s", st.msg);
    double *T = calloc((size_t)g.n, sizeof(double)), *T2 = calloc((size_t)g.n, sizeof(double));
    double *h = calloc((size_t)g.nsurf, sizeof(double)), *hbad = calloc((size_t)g.nsurf, sizeof(double));
    hbad[3] = -1.0;
    cpd_thermal_energy e;
    cpd_thermal_bc bcs[] = {
        { .h_W_m2K = NULL, .T_inf_K = 300.0 }, { .h_W_m2K = h, .q_in_W_m2 = -1.0, .T_inf_K = 300.0 },
        { .h_W_m2K = h, .T_inf_K = 0.0 },      { .h_W_m2K = h, .T_inf_K = 300.0, .emissivity = NAN },
        { .h_W_m2K = hbad, .T_inf_K = 300.0 },
    };
    for (size_t c = 0; c < sizeof bcs / sizeof bcs[0]; c++)
        CHECK(cpd_thermal_step(th, &bcs[c], T, T2, &e).code == CPD_ERR_INPUT,
              "bad surface condition %zu accepted", c);
    free(T), free(T2), free(h), free(hbad);
    cpd_thermal_destroy(th);
    cpd_grid_destroy(&g);
}

/* ---- no exchange: stored heat constant, maximum principle, diffusion happens ---- */
static void test_conservation(void)
{
    sim s;
    cpd_thermal_params p = bob_params(0.05, 0.0, 300.0, 0.0);
    if (!sim_open(&s, 6, 9, 12, R_BOB, &p))
        return;
    double Tmin = 1e300, Tmax = -1e300;
    for (int i = 0; i < s.g.n; i++) {
        const double *x = xyz(&s, i);
        s.T[i] = 500.0 + 80.0 * x[0] / R_BOB + 40.0 * x[2] * x[2] / (R_BOB * R_BOB) + 25.0 * sin(7.3 * i);
        Tmin = fmin(Tmin, s.T[i]), Tmax = fmax(Tmax, s.T[i]);
    }
    const double E0 = cpd_thermal_stored_J(s.th, s.T, 0.0);
    cpd_thermal_bc bc = { .h_W_m2K = s.h, .T_inf_K = 300.0, .picard_max = 1 };
    cpd_thermal_energy e;
    double worst_step = 0.0, below = 0.0, above = 0.0;
    for (int n = 0; n < 400; n++) { /* 20 s, about one conduction time R^2 / alpha */
        if (sim_step(&s, &bc, &e))
            break;
        worst_step = fmax(worst_step, fabs(e.dE_J) + fabs(e.residual_J));
        for (int i = 0; i < s.g.n; i++)
            below = fmax(below, Tmin - s.T[i]), above = fmax(above, s.T[i] - Tmax);
    }
    double E1 = cpd_thermal_stored_J(s.th, s.T, 0.0);
    printf(
        "conservation: stored heat drift %.2e of %.4g J over 400 steps, worst |dE|+|res| in a step %.2e J\n",
        (E1 - E0) / E0, E0, worst_step);
    CHECK(fabs(E1 - E0) <= 1e-13 * E0, "stored heat drifted by %g J of %g J", E1 - E0, E0);
    CHECK(worst_step <= 1e-13 * E0, "a step changed the stored heat by %g J", worst_step);
    CHECK(below <= 1e-9 && above <= 1e-9, "maximum principle: %g K below the initial min, %g K above the max",
          below, above);
    /* the slowest mode (l = 1, Neumann) decays as exp(-alpha 2.08^2 t / R^2) = 0.006 in 20 s */
    double lo = 1e300, hi = -1e300;
    for (int i = 0; i < s.g.n; i++)
        lo = fmin(lo, s.T[i]), hi = fmax(hi, s.T[i]);
    CHECK(hi - lo < 0.02 * (Tmax - Tmin), "no diffusion: spread %g K of %g K after 20 s", hi - lo,
          Tmax - Tmin);
    CHECK_NEAR(cpd_thermal_mean_K(s.th, s.T), E0 / (RHO_CP * 4.0 / 3.0 * M_PI * pow(R_BOB, 3)), 1e-10,
               "mean temperature = stored heat / (rho cp V)");

    /* a uniform field stays uniform to round-off */
    for (int i = 0; i < s.g.n; i++)
        s.T[i] = 400.0;
    sim_step(&s, &bc, &e);
    double dev = 0.0;
    for (int i = 0; i < s.g.n; i++)
        dev = fmax(dev, fabs(s.T[i] - 400.0));
    CHECK(dev <= 1e-11, "a uniform 400 K field moved by %g K", dev);
    sim_close(&s);
}

/* ---- the step map is C^{-1}-symmetric: C_i dT_i/dT0_j = C_j dT_j/dT0_i ---- */
static void test_symmetry(void)
{
    sim s;
    cpd_thermal_params p = bob_params(2.0, 0.0, 300.0, 0.0); /* h_ref = 0: CG has work to do */
    if (!sim_open(&s, 4, 5, 6, R_BOB, &p))
        return;
    const int n = s.g.n;
    for (int l = 0; l < s.g.nsurf; l++) /* a strongly non-uniform h */
        s.h[l] = 500.0 + 400.0 * xyz(&s, s.g.first_surface + l)[0] / R_BOB;
    cpd_thermal_bc bc = { .h_W_m2K = s.h, .T_inf_K = 1e-6, .picard_max = 1 };
    cpd_thermal_energy e;
    double *base = calloc((size_t)n, sizeof(double)), *M = calloc((size_t)n * n, sizeof(double));
    double *C = calloc((size_t)n, sizeof(double));
    double *T0 = calloc((size_t)n, sizeof(double));
    cpd_thermal_step(s.th, &bc, T0, base, &e);
    int maxcg = 0;
    for (int j = 0; j < n; j++) {
        T0[j] = 1.0;
        C[j] = cpd_thermal_stored_J(s.th, T0, 0.0);
        cpd_status st = cpd_thermal_step(s.th, &bc, T0, s.T2, &e);
        CHECK(st.code == CPD_OK, "%s", st.msg);
        maxcg = e.cg_iterations > maxcg ? e.cg_iterations : maxcg;
        for (int i = 0; i < n; i++)
            M[(size_t)i * n + j] = (s.T2[i] - base[i]) / C[j];
        T0[j] = 0.0;
    }
    double big = 0.0, asym = 0.0, neg = 0.0;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            big = fmax(big, fabs(M[(size_t)i * n + j]));
            asym = fmax(asym, fabs(M[(size_t)i * n + j] - M[(size_t)j * n + i]));
            neg = fmin(neg, M[(size_t)i * n + j]);
        }
    printf("symmetry: max |M - M'| / max |M| = %.2e over %d nodes (CG up to %d iterations)\n", asym / big, n,
           maxcg);
    CHECK(asym <= 1e-11 * big, "step map not symmetric: %g of %g", asym, big);
    CHECK(neg >= -1e-12 * big, "step map has a negative entry %g (not an M-matrix inverse)", neg);
    CHECK(maxcg >= 3, "CG converged in %d iterations: the test does not exercise it", maxcg);
    free(base), free(M), free(C), free(T0);
    sim_close(&s);
}

/* ---- heater only: stored heat rises by dt P per step exactly ---- */
static void test_heater(void)
{
    sim s;
    const double dt = 0.01, q = 2.0e4, P = q * 4.0 * M_PI * R_BOB * R_BOB;
    cpd_thermal_params p = bob_params(dt, 0.0, 300.0, 0.0);
    if (!sim_open(&s, 6, 9, 12, R_BOB, &p))
        return;
    for (int i = 0; i < s.g.n; i++)
        s.T[i] = 300.0;
    cpd_thermal_bc bc = { .h_W_m2K = s.h, .q_in_W_m2 = q, .T_inf_K = 300.0, .picard_max = 1 };
    cpd_thermal_energy e;
    double worst = 0.0, worst_e = 0.0;
    for (int n = 0; n < 50; n++) {
        double E0 = cpd_thermal_stored_J(s.th, s.T, 300.0);
        if (sim_step(&s, &bc, &e))
            break;
        double dE = cpd_thermal_stored_J(s.th, s.T, 300.0) - E0;
        worst = fmax(worst, fabs(dE - dt * P) / (dt * P));
        worst_e = fmax(worst_e, fabs(e.Q_in_J - dt * P) / (dt * P) + fabs(e.dE_J - dt * P) / (dt * P));
        CHECK(e.Q_conv_J == 0.0 && e.Q_rad_J == 0.0, "losses without h or emissivity: %g %g", e.Q_conv_J,
              e.Q_rad_J);
    }
    printf("heater: stored heat per step vs dt P: worst relative %.2e (reported terms %.2e)\n", worst,
           worst_e);
    CHECK(worst <= 1e-9, "stored heat rose by other than dt P: relative %g", worst);
    CHECK(worst_e <= 1e-9, "Q_in or dE differ from dt P: relative %g", worst_e);
    /* 50 steps: the mean rose by 50 dt P / (rho cp V) */
    CHECK_NEAR(cpd_thermal_mean_K(s.th, s.T) - 300.0,
               50 * dt * P / (RHO_CP * 4.0 / 3.0 * M_PI * pow(R_BOB, 3)), 1e-9, "mean temperature rise");
    /* the surface is warmer than the centre (heat flows in) */
    CHECK(s.T[s.g.first_surface] > s.T[0] + 1e-3, "surface %g K, centre %g K", s.T[s.g.first_surface],
          s.T[0]);
    sim_close(&s);
}

/* ---- exact series: sphere, uniform T_i, fixed h (Incropera §5.6.2) ---- */
static double series_zeta(int n, double Bi)
{
    /* root of 1 - z cot z = Bi in ((n-1) pi, n pi), as a root of (1 - Bi) sin z - z cos z */
    double a = (n == 1) ? 1e-9 : (n - 1) * M_PI, b = n * M_PI;
    double fa = (1.0 - Bi) * sin(a) - a * cos(a);
    for (int it = 0; it < 200 && b - a > 1e-15 * b; it++) {
        double m = 0.5 * (a + b), fm = (1.0 - Bi) * sin(m) - m * cos(m);
        if ((fm < 0.0) == (fa < 0.0))
            a = m, fa = fm;
        else
            b = m;
    }
    return 0.5 * (a + b);
}

/* theta* = (T - T_inf)/(T_i - T_inf) at the centre, the surface and the volume mean,
 * after nstep backward-Euler steps of dFo: each eigenmode decays by (1 + z^2 dFo)^-n,
 * which is what backward Euler does to it, so the comparison sees space errors only */
static void series(double Bi, double dFo, int nstep, double *centre, double *surf, double *mean)
{
    *centre = *surf = *mean = 0.0;
    for (int n = 1; n <= 60; n++) {
        double z = series_zeta(n, Bi), s = sin(z), c = cos(z);
        double C = 4.0 * (s - z * c) / (2.0 * z - sin(2.0 * z));
        double E = pow(1.0 + z * z * dFo, -nstep);
        *centre += C * E;
        *surf += C * E * s / z;
        *mean += 3.0 * C * E * (s - z * c) / (z * z * z);
    }
}

typedef struct {
    double c, s, m;
    double res; /* worst |energy residual| / terms over the steps */
} errs3;

static errs3 series_run(int nr, double Bi, double Fo, int nstep)
{
    const double h = Bi * K_BOB / R_BOB, alpha = K_BOB / RHO_CP, dFo = Fo / nstep;
    const double Ti = 400.0, Tinf = 300.0;
    errs3 err = { NAN, NAN, NAN, NAN };
    sim s;
    cpd_thermal_params p = bob_params(dFo * R_BOB * R_BOB / alpha, h, 300.0, 0.0);
    if (!sim_open(&s, nr, 3, 3, R_BOB, &p)) /* radial problem: the angles are exact */
        return err;
    for (int i = 0; i < s.g.n; i++)
        s.T[i] = Ti;
    for (int l = 0; l < s.g.nsurf; l++)
        s.h[l] = h;
    cpd_thermal_bc bc = { .h_W_m2K = s.h, .T_inf_K = Tinf, .picard_max = 1 };
    cpd_thermal_energy e;
    err.res = 0.0;
    for (int n = 0; n < nstep; n++) {
        if (sim_step(&s, &bc, &e))
            break;
        err.res = fmax(err.res, fabs(e.residual_J) / balance_scale(&e));
    }
    double c, sf, m;
    series(Bi, dFo, nstep, &c, &sf, &m);
    err.c = (s.T[0] - Tinf) / (Ti - Tinf) - c;
    err.s = (s.T[s.g.first_surface] - Tinf) / (Ti - Tinf) - sf;
    err.m = (cpd_thermal_mean_K(s.th, s.T) - Tinf) / (Ti - Tinf) - m;
    sim_close(&s);
    return err;
}

static void test_series(void)
{
    const double Bi = 1.0, Fo = 0.3;
    const int nstep = 300;
    double c, sf, m;
    series(Bi, Fo / nstep, nstep, &c, &sf, &m);
    printf("series (Bi = %g, Fo = %g, %d steps): theta* centre %.6f surface %.6f mean %.6f\n", Bi, Fo, nstep,
           c, sf, m);
    CHECK(c > sf + 0.1 && c < 0.8, "the profile is not far from uniform: centre %g surface %g", c, sf);

    /* observed order from nr - 1 = 8, 16, 32 */
    errs3 e[3];
    const int nrs[3] = { 9, 17, 33 };
    for (int q = 0; q < 3; q++)
        e[q] = series_run(nrs[q], Bi, Fo, nstep);
    const char *names[3] = { "centre", "surface", "mean" };
    for (int w = 0; w < 3; w++) {
        double a = w == 0 ? e[0].c : w == 1 ? e[0].s : e[0].m;
        double b = w == 0 ? e[1].c : w == 1 ? e[1].s : e[1].m;
        double d = w == 0 ? e[2].c : w == 1 ? e[2].s : e[2].m;
        double p1 = log2(fabs(a / b)), p2 = log2(fabs(b / d));
        printf("series %-7s error nr=9 %+.3e, 17 %+.3e, 33 %+.3e; observed order %.3f, %.3f\n", names[w], a,
               b, d, p1, p2);
        CHECK(p1 >= 1.7 && p1 <= 2.3 && p2 >= 1.7 && p2 <= 2.3, "%s: observed order %g, %g", names[w], p1,
              p2);
        CHECK(fabs(d) < 1e-4, "%s: error %g at nr = 33", names[w], d);
    }
    for (int q = 0; q < 3; q++) /* large h, one linearization: Q_conv at T' is what is applied */
        CHECK(e[q].res <= 1e-9, "series nr = %d: energy residual %g of the terms", nrs[q], e[q].res);

    /* the table for choosing the mesh, and Richardson's estimate for the default
     * nr = 9 from nr = 17 (dr halves) */
    printf("series error (theta*, Bi = 1, Fo = 0.3) by mesh.nr:\n");
    const int tab[] = { 6, 8, 9, 10, 12, 14, 17, 28, 37 };
    errs3 e9 = { 0, 0, 0, 0 }, e17 = { 0, 0, 0, 0 };
    for (size_t q = 0; q < sizeof tab / sizeof tab[0]; q++) {
        errs3 t = series_run(tab[q], Bi, Fo, nstep);
        printf("  nr=%2d  centre %+.3e  surface %+.3e  mean %+.3e\n", tab[q], t.c, t.s, t.m);
        if (tab[q] == 9)
            e9 = t;
        if (tab[q] == 17)
            e17 = t;
    }
    /* second order: error(9) ~ (T9 - T17) * 4/3 = (e9 - e17) * 4/3 */
    errs3 rich = { (e9.c - e17.c) * 4.0 / 3.0, (e9.s - e17.s) * 4.0 / 3.0, (e9.m - e17.m) * 4.0 / 3.0, 0.0 };
    printf("  nr=9 (default) Richardson estimate (from nr=17): centre %+.3e  surface %+.3e  mean %+.3e (true "
           "above)\n",
           rich.c, rich.s, rich.m);
    CHECK(fabs(rich.c - e9.c) < 0.05 * fabs(e9.c) && fabs(rich.m - e9.m) < 0.05 * fabs(e9.m),
          "Richardson misses the nr = 9 error: %g vs %g", rich.c, e9.c);
}

/* ---- decaying eigenmodes of the insulated sphere: the angular terms ---- */
static double sj1(double x)
{
    return sin(x) / (x * x) - cos(x) / x;
}
static double sj2(double x)
{
    return (3.0 / (x * x) - 1.0) * sin(x) / x - 3.0 * cos(x) / (x * x);
}
static double sj1p(double x)
{
    return sin(x) / x - 2.0 * sj1(x) / x;
}
static double sj2p(double x)
{
    return sj1(x) - 3.0 * sj2(x) / x;
}

static double bisect(double (*f)(double), double a, double b)
{
    for (int it = 0; it < 200; it++) {
        double m = 0.5 * (a + b);
        if ((f(m) < 0.0) == (f(a) < 0.0))
            a = m;
        else
            b = m;
    }
    return 0.5 * (a + b);
}

/* mode: 0 j1 cos(gamma) (z), 1 j1 sin(gamma) cos(phi) (x), 2 j2 sin^2(gamma) cos(2 phi);
 * returns the relative error of the amplitude after one e-folding time */
static double eigen_run(int mode, int nr, int ngamma, int nphi)
{
    const double lam = mode < 2 ? bisect(sj1p, 1.5, 2.5) : bisect(sj2p, 3.0, 3.7); /* j_l'(lam) = 0 */
    const double alpha = K_BOB / RHO_CP, rate = alpha * lam * lam / (R_BOB * R_BOB);
    const int nstep = 100;
    const double dt = 1.0 / rate / nstep;
    sim s;
    cpd_thermal_params p = bob_params(dt, 0.0, 300.0, 0.0);
    if (!sim_open(&s, nr, ngamma, nphi, R_BOB, &p))
        return NAN;
    double *phi = calloc((size_t)s.g.n, sizeof(double));
    double c0 = 0.0;
    for (int i = 0; i < s.g.n; i++) {
        const double *x = xyz(&s, i);
        double r = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]), f = 0.0;
        if (r > 0.0)
            f = mode == 0   ? sj1(lam * r / R_BOB) * x[2] / r
                : mode == 1 ? sj1(lam * r / R_BOB) * x[0] / r
                            : sj2(lam * r / R_BOB) * (x[0] * x[0] - x[1] * x[1]) / (r * r);
        phi[i] = f;
        s.T[i] = 300.0 + 10.0 * f;
        c0 += s.g.volume_m3[i] * (s.T[i] - 300.0) * f;
    }
    cpd_thermal_bc bc = { .h_W_m2K = s.h, .T_inf_K = 300.0, .picard_max = 1 };
    cpd_thermal_energy e;
    for (int n = 0; n < nstep; n++)
        if (sim_step(&s, &bc, &e))
            break;
    double c1 = 0.0;
    for (int i = 0; i < s.g.n; i++)
        c1 += s.g.volume_m3[i] * (s.T[i] - 300.0) * phi[i];
    free(phi);
    sim_close(&s);
    return (c1 / c0) / pow(1.0 + dt * rate, -nstep) - 1.0;
}

static void test_eigenmodes(void)
{
    const char *names[3] = { "j1 z", "j1 x", "j2 (x^2-y^2)" };
    for (int mode = 0; mode < 3; mode++) {
        double e1 = eigen_run(mode, 5, 7, 12), e2 = eigen_run(mode, 9, 13, 24),
               e3 = eigen_run(mode, 17, 25, 48);
        double p1 = log2(fabs(e1 / e2)), p2 = log2(fabs(e2 / e3));
        printf("eigenmode %-13s amplitude error (5,7,12) %+.3e, (9,13,24) %+.3e, (17,25,48) %+.3e; order "
               "%.3f, %.3f\n",
               names[mode], e1, e2, e3, p1, p2);
        CHECK(p1 >= 1.7 && p1 <= 2.3 && p2 >= 1.7 && p2 <= 2.3, "%s: observed order %g, %g", names[mode], p1,
              p2);
        CHECK(fabs(e2) < 0.03, "%s: amplitude error %g on (9,13,24)", names[mode], e2);
    }
}

/* ---- non-uniform h, heater and radiation with Picard ---- */
static void set_h_absx(sim *s, double h0, double h1)
{
    for (int l = 0; l < s->g.nsurf; l++)
        s->h[l] = h0 + h1 * fabs(xyz(s, s->g.first_surface + l)[0]) / s->g.R_m;
}

static void test_balance(void)
{
    /* the default mesh and material, the paper's heater, h ~ |x| as the local model gives
     * near theta = 0; then a long step so that Picard has to iterate.  The residual floor
     * is the rounding of T' (ulp(630 K) ~ 1e-13 K against step changes ~1e-3 K): ~1e-12
     * of the terms; any inconsistency between the solved system and the bookkeeping is
     * of the order of the term it concerns, so 1e-9 separates the two by 1e3 each way. */
    const double dts[2] = { 1e-3, 0.5 };
    const int nsteps[2] = { 200, 40 };
    for (int c = 0; c < 2; c++) {
        sim s;
        cpd_thermal_params p = bob_params(dts[c], 10.0, 631.0, 0.8);
        if (!sim_open(&s, 10, 13, 24, R_BOB, &p))
            return;
        for (int i = 0; i < s.g.n; i++)
            s.T[i] = 631.0;
        set_h_absx(&s, 5.0, 40.0);
        cpd_thermal_bc bc = { .h_W_m2K = s.h,
                              .q_in_W_m2 = 50.0 / (4.0 * M_PI * R_BOB * R_BOB),
                              .T_inf_K = 298.15,
                              .emissivity = 0.8,
                              .picard_max = 4,
                              .picard_tol_K = 1e-9 };
        cpd_thermal_energy e;
        double worst = 0.0, sumQ = 0.0;
        int maxpic = 0, maxcg = 0;
        for (int n = 0; n < nsteps[c]; n++) {
            if (sim_step(&s, &bc, &e))
                break;
            worst = fmax(worst, fabs(e.residual_J) / balance_scale(&e));
            maxpic = e.picard_iterations > maxpic ? e.picard_iterations : maxpic;
            maxcg = e.cg_iterations > maxcg ? e.cg_iterations : maxcg;
            sumQ += e.Q_in_J - e.Q_conv_J - e.Q_rad_J;
            CHECK(e.Q_in_J > 0.0 && e.Q_conv_J > 0.0 && e.Q_rad_J > 0.0,
                  "step %d: signs of Q_in %g Q_conv %g Q_rad %g", n, e.Q_in_J, e.Q_conv_J, e.Q_rad_J);
        }
        printf("balance dt=%g: worst |residual|/terms %.2e over %d steps, Picard up to %d, CG up to %d per "
               "step\n",
               dts[c], worst, nsteps[c], maxpic, maxcg);
        CHECK(worst <= 1e-9, "dt %g: energy residual %g of the terms", dts[c], worst);
        if (c == 1)
            CHECK(maxpic >= 2, "dt %g: Picard never re-linearized", dts[c]);
        /* the summed balance agrees with the stored heat */
        double E = cpd_thermal_stored_J(s.th, s.T, 631.0);
        CHECK(fabs(E - sumQ) <= 1e-9 * (fabs(E) + 1e-300), "stored %g J vs summed balance %g J", E, sumQ);
        sim_close(&s);
    }
}

/* ---- symmetries of the surface condition ---- */
static void run_steps(sim *s, const cpd_thermal_bc *bc, int n)
{
    cpd_thermal_energy e;
    for (int k = 0; k < n; k++)
        if (sim_step(s, bc, &e))
            break;
}

static void test_symmetries(void)
{
    const int nr = 6, ng = 9, nphi = 12, shift = 5, nstep = 30;
    cpd_thermal_params p = bob_params(0.05, 10.0, 631.0, 0.8);
    sim a, b;
    if (!sim_open(&a, nr, ng, nphi, R_BOB, &p) || !sim_open(&b, nr, ng, nphi, R_BOB, &p))
        return;
    cpd_thermal_bc bca = { .h_W_m2K = a.h,
                           .q_in_W_m2 = 2e4,
                           .T_inf_K = 298.15,
                           .emissivity = 0.8,
                           .picard_max = 3,
                           .picard_tol_K = 1e-12 };
    cpd_thermal_bc bcb = bca;
    bcb.h_W_m2K = b.h;
    const int ns = a.g.nsurf, i_s = nr - 1;

    /* h ~ |x|: mirror symmetric in z (j <-> ngamma-1-j) and in y (k <-> nphi-k) */
    for (int i = 0; i < a.g.n; i++)
        a.T[i] = 631.0;
    set_h_absx(&a, 5.0, 40.0);
    run_steps(&a, &bca, nstep);
    double mz = 0.0, my = 0.0, spread = 0.0, lo = 1e300, hi = -1e300;
    for (int i = 1; i < nr; i++) {
        mz = fmax(mz, fabs(a.T[cpd_grid_pole(&a.g, i, 0)] - a.T[cpd_grid_pole(&a.g, i, 1)]));
        for (int j = 1; j < ng - 1; j++)
            for (int k = 0; k < nphi; k++) {
                double t = a.T[cpd_grid_ring(&a.g, i, j, k)];
                mz = fmax(mz, fabs(t - a.T[cpd_grid_ring(&a.g, i, ng - 1 - j, k)]));
                my = fmax(my, fabs(t - a.T[cpd_grid_ring(&a.g, i, j, (nphi - k) % nphi)]));
                if (i == i_s)
                    lo = fmin(lo, t), hi = fmax(hi, t);
            }
    }
    spread = hi - lo;
    printf("symmetries: h ~ |x|: surface spread %.3e K, mirror z %.1e K, mirror y %.1e K\n", spread, mz, my);
    CHECK(spread > 1e-3, "h ~ |x| gives no angular variation (%g K)", spread);
    CHECK(mz <= 1e-10 && my <= 1e-10, "mirror symmetry broken: z %g K, y %g K", mz, my);

    /* an arbitrary h(phi, gamma) rotated by `shift` azimuthal steps rotates the field */
    for (int i = 0; i < a.g.n; i++)
        a.T[i] = b.T[i] = 631.0;
    for (int l = 0; l < ns; l++) {
        const double *x = xyz(&a, a.g.first_surface + l);
        double ph = atan2(x[1], x[0]);
        a.h[l] = 30.0 + 12.0 * cos(ph - 0.3) + 5.0 * sin(2.0 * ph) + 8.0 * x[2] / R_BOB; /* >= 5 */
    }
    b.h[0] = a.h[0], b.h[ns - 1] = a.h[ns - 1];
    for (int j = 1; j < ng - 1; j++)
        for (int k = 0; k < nphi; k++)
            b.h[cpd_grid_ring(&b.g, i_s, j, (k + shift) % nphi) - b.g.first_surface] =
                a.h[cpd_grid_ring(&a.g, i_s, j, k) - a.g.first_surface];
    run_steps(&a, &bca, nstep);
    run_steps(&b, &bcb, nstep);
    double rot = 0.0;
    for (int i = 1; i < nr; i++) {
        rot = fmax(rot, fabs(a.T[cpd_grid_pole(&a.g, i, 0)] - b.T[cpd_grid_pole(&b.g, i, 0)]));
        rot = fmax(rot, fabs(a.T[cpd_grid_pole(&a.g, i, 1)] - b.T[cpd_grid_pole(&b.g, i, 1)]));
        for (int j = 1; j < ng - 1; j++)
            for (int k = 0; k < nphi; k++)
                rot = fmax(rot, fabs(a.T[cpd_grid_ring(&a.g, i, j, k)] -
                                     b.T[cpd_grid_ring(&b.g, i, j, (k + shift) % nphi)]));
    }
    rot = fmax(rot, fabs(a.T[0] - b.T[0]));
    printf("symmetries: rotating h by %d steps rotates T to %.1e K\n", shift, rot);
    CHECK(rot <= 1e-10, "rotated surface condition: fields differ by %g K", rot);

    /* uniform h: the field depends on r only */
    for (int i = 0; i < a.g.n; i++)
        a.T[i] = 631.0;
    for (int l = 0; l < ns; l++)
        a.h[l] = 25.0;
    run_steps(&a, &bca, nstep);
    double ang = 0.0;
    for (int i = 1; i < nr; i++) {
        double ref = a.T[cpd_grid_pole(&a.g, i, 0)];
        for (int l = 0; l < a.g.nshell; l++)
            ang = fmax(ang, fabs(a.T[1 + (i - 1) * a.g.nshell + l] - ref));
    }
    printf("symmetries: uniform h: largest angular variation in a shell %.1e K (surface-centre %.3e K)\n",
           ang, a.T[a.g.first_surface] - a.T[0]);
    CHECK(ang <= 1e-10, "uniform h: angular variation %g K", ang);
    sim_close(&a);
    sim_close(&b);
}

/* ---- radiation only against the lumped ODE; converged Picard applies T^4 ---- */
static double lumped_rhs(double T, double a, double Tinf)
{
    return -a * (T * T * T * T - pow(Tinf, 4));
}

static void test_radiation(void)
{
    /* the bob's rho cp, but k = 1e4 (Bi_rad = 4 eps sigma T^3 R / k ~ 2e-4): nearly
     * isothermal, so the mean follows rho cp V dT/dt = -eps sigma A (T^4 - T_inf^4);
     * surface - mean ~ q R / (5 k) ~ 0.01 K */
    const double R = R_BOB, rc = RHO_CP, k = 1.0e4, eps = 0.8, Tinf = 300.0, T0 = 900.0;
    const double dt = 0.05, tend = 200.0;
    const int nstep = (int)(tend / dt + 0.5);
    sim s;
    cpd_thermal_params p = {
        .rho_cp_J_m3K = rc,
        .k_W_mK = k,
        .dt_s = dt,
        .h_ref_W_m2K = 0.0,
        .T_ref_K = 700.0,
        .emissivity = eps,
        .cg_rtol = CG_RTOL,
        .cg_max_iter = CPD_THERMAL_CG_MAX_ITER,
    };
    if (!sim_open(&s, 5, 7, 8, R, &p))
        return;
    for (int i = 0; i < s.g.n; i++)
        s.T[i] = T0;
    cpd_thermal_bc bc = { .h_W_m2K = s.h, .T_inf_K = Tinf, .emissivity = eps, .picard_max = 1 };
    cpd_thermal_energy e;
    double worst = 0.0;
    for (int n = 0; n < nstep; n++) {
        if (sim_step(&s, &bc, &e))
            break;
        worst = fmax(worst, fabs(e.residual_J) / balance_scale(&e));
    }
    /* the ODE by RK4 with 20 substeps per step, and by the solver's own time scheme
     * (backward Euler with the quartic linearized about the old temperature) */
    const double a = eps * CPD_SIGMA_SB * 3.0 / (rc * R), T4 = pow(Tinf, 4);
    double T = T0, Tbe = T0, hh = dt / 20.0;
    for (int n = 0; n < nstep * 20; n++) {
        double k1 = lumped_rhs(T, a, Tinf), k2 = lumped_rhs(T + 0.5 * hh * k1, a, Tinf);
        double k3 = lumped_rhs(T + 0.5 * hh * k2, a, Tinf), k4 = lumped_rhs(T + hh * k3, a, Tinf);
        T += hh / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    for (int n = 0; n < nstep; n++) {
        double T3 = Tbe * Tbe * Tbe;
        Tbe = (Tbe + dt * a * (3.0 * T3 * Tbe + T4)) / (1.0 + 4.0 * dt * a * T3);
    }
    double Tm = cpd_thermal_mean_K(s.th, s.T);
    printf("radiation: mean after %g s %.4f K; lumped ODE %.4f K (drop %.2f K), same scheme lumped %.4f K; "
           "residual/terms %.1e\n",
           tend, Tm, T, T0 - T, Tbe, worst);
    CHECK(T0 - T > 100.0 && T - Tinf > 100.0, "the test does not cool in range (%g K)", T);
    CHECK_NEAR(Tm, T, 0.05, "mean temperature vs lumped ODE");
    CHECK_NEAR(Tm, Tbe, 0.02, "mean temperature vs lumped ODE in the same time scheme");
    CHECK(worst <= 1e-9, "radiation balance residual %g", worst);
    sim_close(&s);

    /* one long step (dt = 20 s) iterated to convergence: the flux applied is the quartic
     * at the new temperature, and backward Euler's fixed point for the lumped model */
    p.dt_s = 20.0;
    if (!sim_open(&s, 5, 7, 8, R, &p))
        return;
    for (int i = 0; i < s.g.n; i++)
        s.T[i] = T0;
    bc.h_W_m2K = s.h;
    bc.picard_max = 30;
    bc.picard_tol_K = 1e-11;
    if (sim_step(&s, &bc, &e) == 0) {
        double q4 = 0.0;
        for (int l = 0; l < s.g.nsurf; l++)
            q4 += s.g.area_m2[l] * eps * CPD_SIGMA_SB * (pow(s.T[s.g.first_surface + l], 4) - pow(Tinf, 4));
        printf("radiation: dt = 20 s converged in %d Picard iterations; Q_rad %.10g J vs quartic at T' %.10g "
               "J\n",
               e.picard_iterations, e.Q_rad_J, p.dt_s * q4);
        CHECK(e.picard_iterations >= 3 && e.picard_iterations < 30, "Picard iterations %d",
              e.picard_iterations);
        CHECK(fabs(e.Q_rad_J - p.dt_s * q4) <= 1e-9 * e.Q_rad_J, "converged Q_rad %g vs quartic %g",
              e.Q_rad_J, p.dt_s * q4);
        /* lumped backward Euler: T1 = T0 - dt a (T1^4 - Tinf^4), by Newton */
        double T1 = T0;
        for (int it = 0; it < 50; it++)
            T1 -=
                (T1 - T0 + p.dt_s * a * (pow(T1, 4) - pow(Tinf, 4))) / (1.0 + 4.0 * p.dt_s * a * pow(T1, 3));
        CHECK_NEAR(cpd_thermal_mean_K(s.th, s.T), T1, 0.02, "one converged step vs lumped backward Euler");
    }
    sim_close(&s);
}

/* ---- the FFTW transform = the dense folded DFT, to rounding ----
 * Both are orthonormal transforms of the same ring values, so the preconditioner's
 * outputs differ by rounding (a few eps log2(nphi) of the ring's norm), and the CG
 * solutions of a step by that times the step's condition (~1 here, A ~ C/dt) plus the
 * rounding of T' = T + d itself (half an ulp of T): the bound tested is 1e-13 of the
 * step's largest change plus 1 ulp of |T|max per step, accumulated over the chained
 * steps.  Odd, even, N/2 odd and even, a
 * prime; memory: the dense table is 16 (nphi/2)^2 bytes, FFTW's plans O(nphi). */
static void test_fft_transform(void)
{
    const int nphis[] = { 24, 25, 30, 48, 97 };
    for (size_t c = 0; c < sizeof nphis / sizeof nphis[0]; c++) {
        const int nphi = nphis[c];
        cpd_thermal_params p = bob_params(1e-3, 20.0, 600.0, 0.8);
        sim a, b;
        p.transform = CPD_THERMAL_TRANSFORM_DENSE;
        int ok = sim_open(&a, 5, 7, nphi, R_BOB, &p);
        p.transform = CPD_THERMAL_TRANSFORM_FFT;
        ok = sim_open(&b, 5, 7, nphi, R_BOB, &p) && ok;
        if (!ok) {
            sim_close(&a), sim_close(&b);
            continue;
        }
        for (int i = 0; i < a.g.n; i++) { /* not rotation-invariant: every wavenumber present */
            const double *x = xyz(&a, i);
            a.T[i] = b.T[i] = 600.0 + 40.0 * x[0] / R_BOB + 15.0 * sin(7.0 * x[1] / R_BOB + x[2] / R_BOB);
        }
        for (int l = 0; l < a.g.nsurf; l++)
            a.h[l] = b.h[l] = 20.0 + 10.0 * sin(0.37 * l) * sin(0.37 * l);
        const cpd_thermal_bc bc = { .h_W_m2K = a.h,
                                    .q_in_W_m2 = 1e4,
                                    .T_inf_K = 300.0,
                                    .emissivity = 0.8,
                                    .picard_max = 3,
                                    .picard_tol_K = 1e-9 };
        double worst = 0.0, allowed = 0.0;
        for (int k = 0; k < 20; k++) {
            cpd_thermal_energy ea, eb;
            double dmax = 0.0;
            if (sim_step(&a, &bc, &ea) || sim_step(&b, &bc, &eb))
                break;
            for (int i = 0; i < a.g.n; i++) {
                const double d = fabs(a.T[i] - a.T2[i]);
                if (d > dmax)
                    dmax = d;
            }
            double tmax = 0.0;
            for (int i = 0; i < a.g.n; i++) {
                const double e = fabs(a.T[i] - b.T[i]);
                if (e > worst)
                    worst = e;
                if (fabs(a.T[i]) > tmax)
                    tmax = fabs(a.T[i]);
            }
            allowed += 1e-13 * dmax + 2.220446049250313e-16 * tmax;
            CHECK(ea.cg_iterations == eb.cg_iterations, "nphi %d step %d: CG iterations %d vs %d", nphi, k,
                  ea.cg_iterations, eb.cg_iterations);
        }
        CHECK(worst <= allowed, "nphi %d: FFT and dense paths differ by %.3g K, bound %.3g K", nphi, worst,
              allowed);
        printf("fft vs dense, nphi %3d: largest |dT| %.3g K over 20 steps (bound %.3g K)\n", nphi, worst,
               allowed);
        sim_close(&a), sim_close(&b);
    }
    /* a mesh whose dense table would take 6.4 GB (issue 9, finding 7): AUTO takes FFTW */
    cpd_thermal_params p = bob_params(1e-3, 20.0, 600.0, 0.8);
    sim s;
    if (sim_open(&s, 2, 3, 40000, R_BOB, &p)) {
        for (int i = 0; i < s.g.n; i++)
            s.T[i] = 600.0 + 10.0 * cos(2.0 * M_PI * i / 40000.0);
        for (int l = 0; l < s.g.nsurf; l++)
            s.h[l] = 20.0;
        const cpd_thermal_bc bc = { .h_W_m2K = s.h, .q_in_W_m2 = 0.0, .T_inf_K = 300.0, .picard_max = 1 };
        cpd_thermal_energy e;
        if (!sim_step(&s, &bc, &e))
            CHECK(fabs(e.residual_J) <= 1e-9 * balance_scale(&e), "nphi 40000: energy residual %g J",
                  e.residual_J);
        sim_close(&s);
    }
}

int main(void)
{
    test_inputs();
    test_conservation();
    test_symmetry();
    test_heater();
    test_series();
    test_eigenmodes();
    test_balance();
    test_symmetries();
    test_radiation();
    test_fft_transform();
    return check_exit("test_thermal");
}
