/* The coupled step (docs/model.md §5) end to end:
 * - the heat balance closes every step to round-off in the paper's case (heater,
 *   local convection, radiation, motion);
 * - with the magnet and heater off a small swing has the analytic damped period and
 *   decay rate (the thermal part does not feed back);
 * - a time-step refinement with the magnet on shows the splitting's first order;
 * - the same scenario gives bit-identical states. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "curiepend/step.h"

#define DEG (M_PI / 180.0)

static int make(const cpd_scenario *sc, cpd_model *m, cpd_state *s)
{
    cpd_status st = cpd_model_create(sc, m);
    if (!st.code)
        st = cpd_state_create(m, s);
    CHECK(st.code == 0, "setup: %s", st.msg);
    return st.code == 0;
}

static cpd_scenario small_mesh(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.nr = 6, sc.ngamma = 9, sc.nphi = 16;
    return sc;
}

static void test_energy_balance(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc); /* the paper's case on the default mesh */
    cpd_model m;
    cpd_state s;
    if (!make(&sc, &m, &s))
        return;
    double worst = 0.0, qmax = 0.0;
    int heater_steps = 0;
    cpd_status st = cpd_ok();
    for (int i = 0; i < 1500 && !st.code; i++) {
        const cpd_diag before = s.diag;
        st = cpd_step(&m, &s);
        const double scale = fabs(s.diag.Q_in_J - before.Q_in_J) + fabs(s.diag.Q_conv_J - before.Q_conv_J) +
                             fabs(s.diag.Q_rad_J - before.Q_rad_J);
        if (scale > qmax)
            qmax = scale;
        const double r = fabs(s.diag.step_residual_J) / scale;
        if (r > worst)
            worst = r;
        heater_steps += s.diag.heater_on;
    }
    CHECK(st.code == 0, "steps: %s", st.msg);
    printf("energy balance over 1500 steps (%d with the heater on): worst |residual| / |fluxes| = %.3e per "
           "step, "
           "cumulative residual %.3e J of Q_in %.4f J\n",
           heater_steps, worst, s.diag.energy_residual_J, s.diag.Q_in_J);
    CHECK(worst < 1e-9, "per-step residual is round-off: %g", worst);
    CHECK(fabs(s.diag.energy_residual_J) < 1e-9 * (s.diag.Q_in_J + s.diag.Q_conv_J + s.diag.Q_rad_J),
          "cumulative residual %g", s.diag.energy_residual_J);
    CHECK(heater_steps > 0 && s.diag.Q_in_J > 0.0, "the heater heated");
    /* heater energy: P * (time with the heater on) exactly */
    CHECK_NEAR(s.diag.Q_in_J, sc.power_W * heater_steps * sc.dt_s, 1e-9 * s.diag.Q_in_J, "Q_in = P t_on");
    /* stored heat equals the definition sum rho cp V (T - T0) */
    const double E = cpd_thermal_stored_J(s.thermal, s.T_K, m.T0_K);
    CHECK_NEAR(s.diag.E_stored_J, E, 1e-9 * (fabs(E) + s.diag.Q_in_J), "stored heat");
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
}

static void test_free_swing(void)
{
    cpd_scenario sc = small_mesh();
    sc.remanence_T = 0.0, sc.power_W = 0.0, sc.theta0_deg = 0.05, sc.t_end_s = 6.0;
    cpd_model m;
    cpd_state s;
    if (!make(&sc, &m, &s))
        return;
    double cross[64], peaks[64], peak_t[64], prev = s.theta_rad, om_prev = 0.0;
    int nc = 0, np = 0;
    cpd_status st = cpd_ok();
    while (!st.code && s.step < m.nsteps) {
        st = cpd_step(&m, &s);
        if (prev > 0.0 && s.theta_rad <= 0.0 && nc < 64)
            cross[nc++] = s.t_s - m.dt_s * s.theta_rad / (s.theta_rad - prev);
        if (om_prev > 0.0 && s.omega_rad_s <= 0.0 && np < 64)
            peaks[np] = s.theta_rad, peak_t[np++] = s.t_s;
        prev = s.theta_rad, om_prev = s.omega_rad_s;
    }
    CHECK(st.code == 0 && nc >= 6 && np >= 6, "free swing: %s (%d crossings, %d peaks)", st.msg, nc, np);
    if (nc >= 6 && np >= 6) {
        const double period = (cross[nc - 1] - cross[0]) / (nc - 1);
        const double want = 2.0 * M_PI / cpd_pendulum_damped_omega(&m.pend);
        const double rate = log(peaks[0] / peaks[np - 1]) / (peak_t[np - 1] - peak_t[0]);
        printf("free swing via cpd_step: period %.7f s (analytic %.7f), decay %.6f 1/s (analytic %.6f)\n",
               period, want, rate, cpd_pendulum_decay_rate(&m.pend));
        CHECK_NEAR(period / want, 1.0, 1e-5, "period");
        CHECK_NEAR(rate / cpd_pendulum_decay_rate(&m.pend), 1.0, 2e-3, "decay rate");
    }
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
}

static double theta_after(double dt, double t_end, cpd_scheme scheme)
{
    cpd_scenario sc = small_mesh();
    sc.scheme = scheme;
    sc.power_W = 0.0, sc.T0_C = 300.0, sc.dt_s = dt, sc.t_end_s = t_end, sc.theta0_deg = 40.0;
    cpd_model m;
    cpd_state s;
    double th = NAN;
    if (!make(&sc, &m, &s))
        return th;
    cpd_status st = cpd_ok();
    while (!st.code && s.step < m.nsteps)
        st = cpd_step(&m, &s);
    CHECK(st.code == 0, "run dt %g: %s", dt, st.msg);
    th = s.theta_rad;
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
    return th;
}

static void test_coupled_order(void)
{
    /* magnet on, smooth (no heater switching): the torque held over a step makes the
     * scheme first order (docs/model.md §5). The stiff magnetic spring keeps it in a
     * pre-asymptotic range at larger steps (successive orders 2.09, 1.80, 1.54, 1.33,
     * 1.19 from dt = 4 ms down), so the study starts at 0.25 ms. */
    const double T = 0.2, dt = 0.00025;
    const cpd_scheme P = CPD_SCHEME_PAPER, H = CPD_SCHEME_HEUN;
    const double a = theta_after(dt, T, P), b = theta_after(dt / 2, T, P), c = theta_after(dt / 4, T, P);
    const double p = log(fabs(a - b) / fabs(b - c)) / log(2.0);
    printf("coupled scheme, magnet on: theta(0.2 s) = %.9f, %.9f, %.9f deg; observed order %.3f\n", a / DEG,
           b / DEG, c / DEG, p);
    CHECK(p > 0.8 && p < 1.3, "first-order splitting: %g", p);
    /* the stricter option: second order, and the same limit */
    const double ha = theta_after(0.004, T, H), hb = theta_after(0.002, T, H), hc = theta_after(0.001, T, H);
    const double ph = log(fabs(ha - hb) / fabs(hb - hc)) / log(2.0);
    const double lim_p = c + (c - b) / (pow(2.0, p) - 1.0), lim_h = hc + (hc - hb) / (pow(2.0, ph) - 1.0);
    printf(
        "heun scheme: theta(0.2 s) = %.9f, %.9f, %.9f deg (dt 4, 2, 1 ms); order %.3f; extrapolated limits "
        "%.6f (paper) vs %.6f (heun) deg; paper scheme error at dt = 1 ms: %.4f deg\n",
        ha / DEG, hb / DEG, hc / DEG, ph, lim_p / DEG, lim_h / DEG, (theta_after(0.001, T, P) - lim_h) / DEG);
    CHECK(ph > 1.8 && ph < 2.2, "heun is second order: %g", ph);
    /* the paper scheme's errors against heun's limit halve with dt: same limit, first order */
    const double pe = log(fabs(b - lim_h) / fabs(c - lim_h)) / log(2.0);
    printf("paper scheme against heun's limit: errors %.5f, %.5f, %.5f deg, order %.3f\n", (a - lim_h) / DEG,
           (b - lim_h) / DEG, (c - lim_h) / DEG, pe);
    CHECK(pe > 0.8 && pe < 1.3 && fabs(c - lim_h) < fabs(b - lim_h), "same limit at first order: %g", pe);
    (void)lim_p;
}

static void test_determinism(void)
{
    /* the same scenario twice, once with the per-node work on three threads: every
     * node depends on itself alone, so the states must agree bit for bit */
    cpd_scenario sc = small_mesh(), sc3 = small_mesh();
    sc3.threads = 3;
    cpd_model m1, m2;
    cpd_state s1, s2;
    if (!make(&sc, &m1, &s1) || !make(&sc3, &m2, &s2))
        return;
    cpd_status st1 = cpd_ok(), st2 = cpd_ok();
    for (int i = 0; i < 300 && !st1.code && !st2.code; i++) {
        st1 = cpd_step(&m1, &s1);
        st2 = cpd_step(&m2, &s2);
    }
    CHECK(st1.code == 0 && st2.code == 0, "steps: %s %s", st1.msg, st2.msg);
    CHECK(s1.step == 300 && s2.step == 300, "300 steps each: %ld %ld", s1.step, s2.step);
    CHECK(s1.theta_rad == s2.theta_rad && s1.omega_rad_s == s2.omega_rad_s, "same theta");
    CHECK(memcmp(s1.T_K, s2.T_K, sizeof(double) * m1.grid.n) == 0, "same temperatures");
    CHECK(memcmp(&s1.diag, &s2.diag, sizeof s1.diag) == 0, "same diagnostics");
    CHECK(memcmp(s1.M_A_m, s2.M_A_m, sizeof(double) * 3 * m1.grid.n) == 0, "same magnetization");
    cpd_state_destroy(&s1);
    cpd_state_destroy(&s2);
    cpd_model_destroy(&m1);
    cpd_model_destroy(&m2);
}

static void test_locked(void)
{
    cpd_scenario sc = small_mesh();
    sc.locked = 1, sc.t_end_s = 0.05;
    cpd_model m;
    cpd_state s;
    if (!make(&sc, &m, &s))
        return;
    cpd_status st = cpd_ok();
    while (!st.code && s.step < m.nsteps)
        st = cpd_step(&m, &s);
    CHECK(st.code == 0 && s.step == m.nsteps, "locked run: %s (step %ld of %ld)", st.msg, s.step, m.nsteps);
    CHECK(s.theta_rad == m.theta0_rad && s.omega_rad_s == 0.0, "locked pendulum stays");
    CHECK_NEAR(s.diag.h_mean_W_m2K, 2.0 * sc.air_conductivity_W_mK / (2.0 * sc.radius_m), 1e-12,
               "at rest Nu = 2");
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
}

int main(void)
{
    test_energy_balance();
    test_free_swing();
    test_coupled_order();
    test_determinism();
    test_locked();
    return check_exit("test_coupled");
}
