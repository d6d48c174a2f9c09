/* The magnetization law (docs/model.md §4, eq:sat_mag, eq:tanh_approx): the scalar
 * self-consistency is met to its tolerance, M = 0 at and above Tc, and the known
 * limits hold (linear response M = H/(1+N) for H << Ms, saturation for H >> Ms). */
#include "check.h"
#include "curiepend/magnetization.h"

static const cpd_magnetization_law law = {
    .Ms0_A_m = 5.1e5, .Tc_K = 631.15, .beta = 0.36, .N_demag = 1.0 / 3.0, .rtol = 1e-12
};

static void test_Ms(void)
{
    CHECK_NEAR(cpd_magnetization_Ms(&law, 0.0), 5.1e5, 1e-9, "Ms(0 K) = Ms0");
    CHECK(cpd_magnetization_Ms(&law, law.Tc_K) == 0.0, "Ms(Tc) = 0");
    CHECK(cpd_magnetization_Ms(&law, law.Tc_K + 10.0) == 0.0, "Ms above Tc = 0");
    /* critical scaling: Ms(T) / Ms(T') = ((1-T/Tc)/(1-T'/Tc))^beta */
    const double a = cpd_magnetization_Ms(&law, 600.0), b = cpd_magnetization_Ms(&law, 620.0);
    CHECK_NEAR(a / b, pow((1 - 600.0 / 631.15) / (1 - 620.0 / 631.15), 0.36), 1e-13, "critical exponent");
    /* the paper's case: 345 C */
    CHECK_NEAR(cpd_magnetization_Ms(&law, 618.15), 5.1e5 * pow(13.0 / 631.15, 0.36), 1e-6, "Ms(345 C)");
}

static void test_solve(void)
{
    /* a grid over temperatures and fields: the residual is within tolerance */
    double worst = 0.0;
    int itmax = 0;
    for (double T = 250.0; T < 640.0; T += 7.3) {
        const double Ms = cpd_magnetization_Ms(&law, T);
        for (double H = 1.0; H < 2e6; H *= 1.7) {
            int it = 0;
            const double m = cpd_magnetization_solve(&law, Ms, H, -1.0, &it);
            if (it > itmax)
                itmax = it;
            if (Ms == 0.0) {
                CHECK(m == 0.0, "M = 0 above Tc (T %g)", T);
                continue;
            }
            CHECK(m >= 0.0 && m <= Ms && law.N_demag * m <= H * (1 + 1e-12), "bracket T %g H %g m %g", T, H,
                  m);
            const double r = fabs(cpd_magnetization_residual(&law, Ms, H, m)) / Ms;
            if (r > worst)
                worst = r;
            /* a warm start from another value converges to the same root */
            const double m2 = cpd_magnetization_solve(&law, Ms, H, 0.3 * m, NULL);
            CHECK(fabs(m2 - m) <= 4e-12 * Ms, "warm start T %g H %g: %g vs %g", T, H, m2, m);
        }
    }
    printf("worst relative residual %.3g, max Newton iterations %d\n", worst, itmax);
    CHECK(worst <= 2e-12, "residual within tolerance: %g", worst);
}

static void test_limits(void)
{
    const double Ms = cpd_magnetization_Ms(&law, 300.0);
    /* H << Ms: tanh(x) ~ x, so m = H - N m, m = H / (1 + N) */
    const double H = 1e-3 * Ms;
    const double m = cpd_magnetization_solve(&law, Ms, H, -1.0, NULL);
    CHECK_NEAR(m / (H / (1.0 + law.N_demag)), 1.0, 1e-6, "linear response");
    /* H >> Ms: saturation */
    const double ms = cpd_magnetization_solve(&law, Ms, 100.0 * Ms, -1.0, NULL);
    CHECK_NEAR(ms / Ms, 1.0, 1e-12, "saturation");
    /* no field, no magnetization */
    CHECK(cpd_magnetization_solve(&law, Ms, 0.0, -1.0, NULL) == 0.0, "H = 0");
    /* without demagnetization the law is explicit */
    cpd_magnetization_law l0 = law;
    l0.N_demag = 0.0;
    CHECK_NEAR(cpd_magnetization_solve(&l0, Ms, 0.7 * Ms, -1.0, NULL), Ms * tanh(0.7), 1e-12 * Ms,
               "N = 0 explicit");
    /* demagnetization lowers M at a given H */
    CHECK(cpd_magnetization_solve(&law, Ms, 0.7 * Ms, -1.0, NULL) < Ms * tanh(0.7), "N > 0 lowers M");
}

static void test_batched(void)
{
    /* the vectorized batch agrees with the scalar solve to the tolerance, with and
     * without warm starts, across Tc and down to zero field */
    enum { NB = 1000 };
    double T[NB], H[NB], m[NB], w[NB];
    for (int i = 0; i < NB; i++) {
        T[i] = 300.0 + 0.35 * i; /* crosses Tc = 631.15 K */
        H[i] = i % 7 == 0 ? 0.0 : 10.0 * pow(1.013, i);
        m[i] = -1.0;
        w[i] = (i % 3 == 0) ? -1.0 : 0.7 * cpd_magnetization_Ms(&law, T[i]);
    }
    int it = 0;
    cpd_magnetization_solve_n(&law, NB, T, H, m, &it);
    cpd_magnetization_solve_n(&law, NB, T, H, w, NULL);
    double worst = 0.0;
    for (int i = 0; i < NB; i++) {
        const double Ms = cpd_magnetization_Ms(&law, T[i]);
        const double ref = cpd_magnetization_solve(&law, Ms, H[i], -1.0, NULL);
        const double e = Ms > 0.0 ? fmax(fabs(m[i] - ref), fabs(w[i] - ref)) / Ms : fabs(m[i]) + fabs(w[i]);
        if (e > worst)
            worst = e;
        if (Ms == 0.0 || H[i] == 0.0)
            CHECK(m[i] == 0.0 && w[i] == 0.0, "batched zero at T %g H %g", T[i], H[i]);
    }
    printf("batched vs scalar: worst |dm|/Ms %.3g (max iterations %d)\n", worst, it);
    CHECK(worst <= 4e-12, "batched agrees with scalar: %g", worst);
}

int main(void)
{
    test_batched();
    test_Ms();
    test_solve();
    test_limits();
    return check_exit("test_magnetization");
}
