/* The engine's energy bookkeeping (docs/map.md "Energy"): work by the magnetic torque =
 * damping dissipation + change of mechanical energy, step by step.
 * - cpd_pendulum_step_energy moves (theta, omega) bit for bit like cpd_pendulum_step;
 * - for a held torque the closure residual is RK4's local error: it falls 16x per
 *   halving of dt (order 4 over a fixed time), on the pendulum alone and in the
 *   coupled paper run (magnet, heater, the torque changing every step);
 * - the replay reproduces both schemes' steps; a locked bob does no work. */
#include <stdlib.h>

#include "check.h"
#include "curiepend/state.h"
#include "curiepend/ledger.h"

#define DEG (M_PI / 180.0)

static cpd_pendulum paper(void)
{
    const double m = 0.124, L = 0.115, R = 0.015;
    cpd_pendulum p = { .I_kg_m2 = m * L * L + 0.4 * m * R * R, .c_kg_m2_s = 0.005, .mgL_Nm = m * 9.81 * L };
    return p;
}

static void test_bitwise(void)
{
    const cpd_pendulum p = paper();
    srand(3);
    int same = 1;
    for (int i = 0; i < 10000; i++) {
        const double th = (rand() / (double)RAND_MAX - 0.5) * 4.0, om = (rand() / (double)RAND_MAX - 0.5) * 20.0;
        const double tau = (rand() / (double)RAND_MAX - 0.5) * 0.5, dt = 1e-4 + 1e-3 * rand() / (double)RAND_MAX;
        double a = th, b = om, c = th, d = om, W, D;
        cpd_pendulum_step(&p, tau, dt, &a, &b);
        cpd_pendulum_step_energy(&p, tau, dt, &c, &d, &W, &D);
        same = same && a == c && b == d && fabs(W - tau * (c - th)) <= 1e-15 * fabs(tau) && D > 0.0;
    }
    CHECK(same, "the energy step moves theta and omega exactly as the step");
}

/* the closure residual over 1 s of a swing with a held torque, for step dt */
static double pendulum_residual(double dt)
{
    const cpd_pendulum p = paper();
    double th = 40.0 * DEG, om = 0.0, W = 0.0, D = 0.0;
    const double E0 = cpd_pendulum_energy(&p, th, om);
    const long n = lround(1.0 / dt);
    for (long i = 0; i < n; i++) {
        double w, d;
        const double tau = 0.08 * sin(3.0 * th); /* a different torque every step, held over it */
        cpd_pendulum_step_energy(&p, tau, dt, &th, &om, &w, &d);
        W += w, D += d;
    }
    return cpd_pendulum_energy(&p, th, om) - E0 - (W - D);
}

static void test_order_pendulum(void)
{
    const double r1 = pendulum_residual(4e-3), r2 = pendulum_residual(2e-3), r3 = pendulum_residual(1e-3);
    const double o1 = log2(fabs(r1 / r2)), o2 = log2(fabs(r2 / r3));
    printf("pendulum closure over 1 s: dt 4, 2, 1 ms: %.3e %.3e %.3e J, observed order %.2f %.2f\n", r1, r2, r3,
           o1, o2);
    CHECK(o1 > 3.7 && o1 < 4.3 && o2 > 3.7 && o2 < 4.3, "closure order %.2f %.2f (want 4)", o1, o2);
}

/* the coupled paper case on a coarse mesh for 2 s: closure and the work terms */
static double coupled_residual(double dt, double *W, double *D, double *dE)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.nr = 5, sc.ngamma = 7, sc.nphi = 12;
    sc.dt_s = dt, sc.t_end_s = 2.0;
    cpd_model m;
    cpd_state s;
    cpd_status st = cpd_model_create(&sc, &m);
    if (!st.code)
        st = cpd_state_create(&m, &s);
    CHECK(st.code == 0, "%s", st.msg);
    if (st.code)
        return NAN;
    cpd_ledger l;
    cpd_ledger_start(&m, &s, &l);
    while (!st.code && s.step < m.nsteps)
        st = cpd_ledger_step(&m, &s, &l);
    CHECK(st.code == 0, "%s", st.msg);
    *W = l.W_mag_J, *D = l.D_damp_J, *dE = l.E_mech_J - l.E_mech0_J;
    const double r = cpd_ledger_residual_J(&l);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
    return r;
}

static void test_order_coupled(void)
{
    double W1, D1, E1, W2, D2, E2, W3, D3, E3;
    const double r1 = coupled_residual(2e-3, &W1, &D1, &E1);
    const double r2 = coupled_residual(1e-3, &W2, &D2, &E2);
    const double r3 = coupled_residual(5e-4, &W3, &D3, &E3);
    printf("coupled 2 s, dt 1 ms: W_mag %.6e J, damping %.6e J, dE_mech %.6e J, residual %.3e J\n", W2, D2, E2, r2);
    printf("coupled closure: dt 2, 1, 0.5 ms: %.3e %.3e %.3e J, observed order %.2f %.2f\n", r1, r2, r3,
           log2(fabs(r1 / r2)), log2(fabs(r2 / r3)));
    CHECK(fabs(r2) < 1e-6 * (fabs(W2) + fabs(D2)), "closure at 1 ms: %.3e J against %.3e J of work", r2, W2);
    const double o = log2(fabs(r2 / r3));
    CHECK(o > 3.5 && o < 4.5, "coupled closure order %.2f (want 4)", o);
}

/* the replay must reproduce both schemes' steps (heun holds the averaged torque over a
 * repeated step); a locked bob does no work */
static void test_schemes(void)
{
    for (int k = 0; k < 2; k++) {
        cpd_scenario sc;
        cpd_scenario_defaults(&sc);
        sc.nr = 5, sc.ngamma = 7, sc.nphi = 12;
        sc.t_end_s = 0.5;
        if (k == 0)
            sc.scheme = CPD_SCHEME_HEUN;
        else
            sc.locked = 1;
        cpd_model m;
        cpd_state s;
        cpd_status st = cpd_model_create(&sc, &m);
        if (!st.code)
            st = cpd_state_create(&m, &s);
        CHECK(st.code == 0, "%s", st.msg);
        if (st.code)
            return;
        cpd_ledger l;
        cpd_ledger_start(&m, &s, &l);
        while (!st.code && s.step < m.nsteps)
            st = cpd_ledger_step(&m, &s, &l);
        CHECK(st.code == 0, "%s: %s", k ? "locked" : "heun", st.msg);
        if (k == 0)
            CHECK(fabs(cpd_ledger_residual_J(&l)) < 1e-9 && l.W_mag_J != 0.0, "heun closure %.3e J",
                  cpd_ledger_residual_J(&l));
        else
            CHECK(l.W_mag_J == 0.0 && l.D_damp_J == 0.0 && cpd_ledger_residual_J(&l) == 0.0, "locked: W %g D %g",
                  l.W_mag_J, l.D_damp_J);
        cpd_state_destroy(&s);
        cpd_model_destroy(&m);
    }
}

int main(void)
{
    test_bitwise();
    test_order_pendulum();
    test_order_coupled();
    test_schemes();
    return check_exit("test_ledger");
}
