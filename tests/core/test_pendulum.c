/* The mechanical integrator (docs/model.md §2): with the magnet off a small swing has the
 * analytic damped period and decay rate; a time-step refinement shows RK4's fourth
 * order on the nonlinear pendulum. */
#include "check.h"
#include "curiepend/pendulum.h"

/* paper's pendulum: m = 0.124 kg, L = 0.115 m, R = 0.015 m, c = 0.005 */
static cpd_pendulum paper(void)
{
    const double m = 0.124, L = 0.115, R = 0.015;
    cpd_pendulum p = { .I_kg_m2 = m * L * L + 0.4 * m * R * R, .c_kg_m2_s = 0.005, .mgL_Nm = m * 9.81 * L };
    return p;
}

static void test_small_swing(void)
{
    const cpd_pendulum p = paper();
    const double dt = 1e-3, th0 = 1e-4; /* tiny amplitude: nonlinearity ~ th0^2/16 */
    double th = th0, om = 0.0, t = 0.0, prev = th;
    double crossings[64];
    int nc = 0;
    double peaks[64], peak_t[64];
    int np = 0;
    double om_prev = om;
    for (long i = 0; i < 12000 && nc < 64; i++) {
        cpd_pendulum_step(&p, 0.0, dt, &th, &om);
        t += dt;
        if (prev > 0.0 && th <= 0.0) /* downward zero crossing, linear interpolation */
            crossings[nc++] = t - dt * th / (th - prev);
        if (om_prev > 0.0 && om <= 0.0 && np < 64) { /* a maximum of theta */
            peaks[np] = th;
            peak_t[np++] = t;
        }
        prev = th;
        om_prev = om;
    }
    CHECK(nc >= 10 && np >= 10, "enough oscillations: %d crossings, %d peaks", nc, np);
    if (nc < 10 || np < 10)
        return; /* the period and decay below need them */
    const double period = (crossings[nc - 1] - crossings[0]) / (nc - 1);
    const double want = 2.0 * M_PI / cpd_pendulum_damped_omega(&p);
    printf("period %.9f s, analytic %.9f s (rel %.2e)\n", period, want, period / want - 1.0);
    CHECK_NEAR(period / want, 1.0, 2e-5, "damped period");
    /* decay: ln(peak_0 / peak_k) / (t_k - t_0) = c / (2 I) */
    const double rate = log(peaks[0] / peaks[np - 1]) / (peak_t[np - 1] - peak_t[0]);
    const double want_rate = cpd_pendulum_decay_rate(&p);
    printf("decay rate %.9f 1/s, analytic %.9f 1/s (rel %.2e)\n", rate, want_rate, rate / want_rate - 1.0);
    CHECK_NEAR(rate / want_rate, 1.0, 2e-3, "decay rate");
}

static double run(double dt, double t_end, double tau)
{
    const cpd_pendulum p = paper();
    double th = 30.0 * M_PI / 180.0, om = 0.0;
    const long n = lround(t_end / dt);
    for (long i = 0; i < n; i++)
        cpd_pendulum_step(&p, tau, dt, &th, &om);
    return th;
}

static void test_order(void)
{
    /* nonlinear 30 deg swing with a held torque; Richardson ratio of successive differences */
    const double T = 2.0, dt = 0.0025; /* asymptotic range: 4.7, 4.4, 4.2, 4.1 from dt = 0.04 down */
    const double a = run(dt, T, 1e-3), b = run(dt / 2, T, 1e-3), c = run(dt / 4, T, 1e-3);
    const double order = log(fabs(a - b) / fabs(b - c)) / log(2.0);
    printf("observed order of the mechanical integrator: %.3f (dt %.3g, %.3g, %.3g)\n", order, dt, dt / 2,
           dt / 4);
    CHECK(order > 3.7 && order < 4.3, "RK4 order 4: got %g", order);
    /* at the run's dt the error is far below anything the trace shows */
    const double ref = run(1e-4, T, 1e-3), at1ms = run(1e-3, T, 1e-3);
    printf("theta error at dt = 1 ms after 2 s: %.3g rad\n", fabs(at1ms - ref));
    CHECK(fabs(at1ms - ref) < 1e-9, "1 ms error");
}

static void test_energy(void)
{
    /* undamped, no torque: energy is conserved to RK4's truncation */
    cpd_pendulum p = paper();
    p.c_kg_m2_s = 0.0;
    double th = 1.0, om = 0.0;
    const double E0 = p.mgL_Nm * (1 - cos(th));
    for (int i = 0; i < 20000; i++)
        cpd_pendulum_step(&p, 0.0, 1e-3, &th, &om);
    const double E = 0.5 * p.I_kg_m2 * om * om + p.mgL_Nm * (1 - cos(th));
    printf("undamped energy drift over 20 s: %.3g (relative)\n", E / E0 - 1.0);
    CHECK(fabs(E / E0 - 1.0) < 1e-9, "energy drift %g", E / E0 - 1.0);
    /* with damping, energy decreases monotonically */
    p = paper();
    th = 1.0, om = 0.0;
    double Eprev = INFINITY;
    int mono = 1;
    for (int i = 0; i < 5000; i++) {
        cpd_pendulum_step(&p, 0.0, 1e-3, &th, &om);
        const double e = 0.5 * p.I_kg_m2 * om * om + p.mgL_Nm * (1 - cos(th));
        if (e > Eprev + 1e-15)
            mono = 0;
        Eprev = e;
    }
    CHECK(mono, "damped energy decreases");
}

int main(void)
{
    test_small_swing();
    test_order();
    test_energy();
    return check_exit("test_pendulum");
}
