/* Map points with known outcomes (docs/map.md "Classification"), each a full coupled
 * run classified over its last window:
 * - a free damped swing, magnet off: comes to rest at 0 (released);
 * - the same swing with the magnet on, a cold bob and no heater: held near the magnet
 *   (captured), where gravity and the magnetic torque balance;
 * - a locked bob: at rest at theta0 (captured at 10 deg, below Tc; released at 30 deg,
 *   where the heater takes it above Tc);
 * - a bob kept above Tc by the heater everywhere: released, at rest at 0;
 * - the paper's case on the default mesh: sustained, period 0.430 s (README), one
 *   swing maximum; the per-cycle energy closes (W_mag = W_damp + dE_mech to the RK4
 *   error) and the efficiency lies below the Carnot bound. */
#include "check.h"
#include "curiepend/map_point.h"
#include "curiepend/model.h"

static cpd_map_result run(cpd_scenario *sc, int coarse)
{
    if (coarse)
        sc->nr = 5, sc->ngamma = 7, sc->nphi = 12;
    cpd_map_settings ms;
    cpd_map_settings_defaults(&ms);
    cpd_map_result r = { 0 };
    cpd_status st = cpd_scenario_validate(sc);
    if (!st.code)
        st = cpd_map_point_run(sc, &ms, NULL, &r);
    CHECK(st.code == 0, "%s", st.msg);
    printf("  %s: theta %.4f..%.4f deg, rest %.4f deg, period %.5f s, %d maxima, window %.2f s, T mean %.3f C\n",
           cpd_outcome_name(r.cls.outcome), r.cls.theta_min_deg, r.cls.theta_max_deg, r.cls.rest_deg,
           r.cls.period_s, r.cls.n_maxima, r.window_s, r.T_mean_C);
    return r;
}

static void test_free_swing(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.remanence_T = 0.0, sc.power_W = 0.0, sc.t_end_s = 8.0;
    cpd_map_result r = run(&sc, 1);
    CHECK(r.cls.outcome == CPD_OUTCOME_RELEASED, "free swing: %s", cpd_outcome_name(r.cls.outcome));
    CHECK_NEAR(r.cls.rest_deg, 0.0, 0.01, "free swing rests at 0");
    CHECK(r.heater_duty == 0.0 && isnan(r.cls.period_s) && isnan(r.W_mag_J), "no heater, no cycle");
    /* magnet on, bob cold: captured where m g L sin(theta) = tau_mag, short of theta_m */
    cpd_scenario_defaults(&sc);
    sc.power_W = 0.0, sc.T0_C = 25.0, sc.t_end_s = 8.0;
    r = run(&sc, 1);
    CHECK(r.cls.outcome == CPD_OUTCOME_CAPTURED, "cold bob, magnet on: %s", cpd_outcome_name(r.cls.outcome));
    CHECK(r.cls.rest_deg > 20.0 && r.cls.rest_deg < 30.0, "captured at %.3f deg (below theta_m = 30)",
          r.cls.rest_deg);
}

static void test_locked(void)
{
    const double theta0[2] = { 10.0, 30.0 };
    const cpd_outcome want[2] = { CPD_OUTCOME_CAPTURED, CPD_OUTCOME_RELEASED };
    for (int k = 0; k < 2; k++) {
        cpd_scenario sc;
        cpd_scenario_defaults(&sc);
        sc.locked = 1, sc.theta0_deg = theta0[k], sc.t_end_s = 3.0;
        cpd_map_result r = run(&sc, 1);
        CHECK(r.cls.outcome == want[k], "locked at %g: %s", theta0[k], cpd_outcome_name(r.cls.outcome));
        CHECK(fabs(r.cls.rest_deg - theta0[k]) < 1e-9 && r.cls.amplitude_deg == 0.0, "locked rest %.17g", r.cls.rest_deg);
    }
}

static void test_above_tc(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.T0_C = 400.0, sc.theta_min_deg = -90.0, sc.theta_max_deg = 90.0, sc.t_end_s = 8.0;
    cpd_map_result r = run(&sc, 1);
    CHECK(r.cls.outcome == CPD_OUTCOME_RELEASED, "above Tc: %s", cpd_outcome_name(r.cls.outcome));
    CHECK(r.T_min_C > sc.Tc_C && r.heater_duty == 1.0, "T_min %.3f C, duty %g", r.T_min_C, r.heater_duty);
    CHECK_NEAR(r.cls.rest_deg, 0.0, 0.01, "released to 0");
}

static void test_paper(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.t_end_s = 6.0; /* settled by 2.7 s (README); the window is 4..6 s */
    cpd_map_result r = run(&sc, 0);
    CHECK(r.cls.outcome == CPD_OUTCOME_SUSTAINED && r.cls.n_maxima == 1, "paper: %s, %d maxima",
          cpd_outcome_name(r.cls.outcome), r.cls.n_maxima);
    CHECK_NEAR(r.cls.period_s, 0.430, 0.003, "paper period");
    CHECK(r.cls.theta_min_deg > 14.5 && r.cls.theta_max_deg < 32.5, "swing %.2f..%.2f deg", r.cls.theta_min_deg,
          r.cls.theta_max_deg);
    printf("  per cycle: Q_in %.5g J, Q_lost %.5g J, W_mag %.6e J, W_damp %.6e J, dE %.3e J, closure %.3e J\n",
           r.Q_in_J, r.Q_lost_J, r.W_mag_J, r.W_damp_J, r.dE_mech_J, r.closure_J);
    printf("  efficiency %.4e, Carnot %.4f, duty %.3f, Re max %.1f\n", r.efficiency, r.carnot, r.heater_duty,
           r.Re_max);
    CHECK(fabs(r.closure_J) < 1e-9 * r.W_mag_J, "closure %.3e J of %.3e J", r.closure_J, r.W_mag_J);
    CHECK(r.W_mag_J > 0.0 && fabs(r.dE_mech_J) < 0.05 * r.W_mag_J, "sustained: work %.3e J, dE %.3e J",
          r.W_mag_J, r.dE_mech_J);
    CHECK(r.efficiency > 0.0 && r.efficiency < r.carnot, "efficiency %.3e, Carnot %.3f", r.efficiency, r.carnot);
    CHECK_NEAR(r.carnot, 1.0 - (25.0 + 273.15) / (r.T_mean_C + 273.15), 1e-12, "Carnot bound");
}

int main(void)
{
    test_free_swing();
    test_locked();
    test_above_tc();
    test_paper();
    return check_exit("test_map_point");
}
