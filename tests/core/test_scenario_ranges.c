/* Scenario validation that does not depend on the order of the overrides (issue 9,
 * finding 10) and physical ranges that keep the solvers working (finding 11):
 * - the mesh combination is judged on the final scenario: the same three --set in
 *   either order give the same verdict;
 * - the values that used to pass and fail later (1e308 conductivity, temperatures and
 *   mass, a 1.3e154 m gap) are refused by cpd_scenario_set, naming the allowed range;
 * - every numeric key at each end of its range (cpd_scenario_key_limits) is accepted,
 *   a value just outside is refused, and a model built there runs steps to finite
 *   states (a few known combinations are refused by cpd_scenario_validate instead). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "curiepend/step.h"

static cpd_scenario base(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.nr = 3, sc.ngamma = 5, sc.nphi = 8, sc.t_end_s = 0.3;
    return sc;
}

static cpd_status set_num(cpd_scenario *sc, const char *name, double v)
{
    char a[160];
    snprintf(a, sizeof a, "%s=%.17g", name, v);
    return cpd_scenario_set(sc, a, "--set");
}

static void test_order(void)
{
    static const char *const small[] = { "mesh.nr=10000", "mesh.ngamma=3", "mesh.nphi=3" };
    static const int orders[][3] = { { 0, 1, 2 }, { 2, 1, 0 }, { 1, 0, 2 } };
    for (int o = 0; o < 3; o++) {
        cpd_scenario sc;
        cpd_scenario_defaults(&sc);
        cpd_status st = cpd_ok();
        for (int i = 0; i < 3 && !st.code; i++)
            st = cpd_scenario_set(&sc, small[orders[o][i]], "--set");
        if (!st.code)
            st = cpd_scenario_validate(&sc);
        CHECK(st.code == 0 && sc.nr == 10000, "order %d: 10000 x 3 x 3 (49 996 nodes) accepted: %s", o,
              st.msg);
    }
    /* too many nodes in the end: each assignment alone is fine, validate refuses */
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    cpd_status st = cpd_scenario_set(&sc, "mesh.nr=10000", "--set");
    CHECK(st.code == 0, "nr = 10000 alone is a possible count: %s", st.msg);
    st = cpd_scenario_validate(&sc);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "nodes"),
          "10000 x 13 x 24 refused on the final scenario: %s", st.msg);
    /* a count impossible whatever the others are is still refused at once */
    st = cpd_scenario_set(&sc, "mesh.nr=100000000", "--set");
    CHECK(st.code == CPD_ERR_INPUT, "nr = 1e8 refused by the assignment: %s", st.msg);
}

static void test_refused_at_parse(void)
{
    static const char *const bad[] = {
        "bob.conductivity_W_mK=1e308", "bob.T0_C=1e308",       "ambient.T_C=1e308",
        "pendulum.mass_kg=1e308",      "magnet.gap_m=1.3e154", "magnet.gap_m=1e6",
        "magnetization.Tc_C=1e308",    "heater.power_W=1e308", "time.dt_s=1e3"
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        cpd_scenario sc = base(), before = sc;
        const cpd_status st = cpd_scenario_set(&sc, bad[i], "--set");
        CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "must be in ["), "%s refused with its range: %s",
              bad[i], st.msg);
        CHECK(memcmp(&sc, &before, sizeof sc) == 0, "%s: scenario unchanged", bad[i]);
    }
}

/* (key, end) pairs that cpd_scenario_validate refuses by a cross-key rule, with the partner
 * it names: the heated window's order, both ends of the colour range, dt <= t_end, at
 * most one frame per step */
static const char *expected_refusal(const char *name, int hi_end)
{
    if (!strcmp(name, "heater.theta_min_deg") && hi_end)
        return "theta_min_deg < theta_max_deg";
    if (!strcmp(name, "heater.theta_max_deg") && !hi_end)
        return "theta_min_deg < theta_max_deg";
    if (!strcmp(name, "time.t_end_s") && !hi_end)
        return "time step must not exceed";
    if (!strcmp(name, "output.T_min_C") || !strcmp(name, "output.T_max_C") ||
        !strcmp(name, "output.M_min_A_m") || !strcmp(name, "output.M_max_A_m"))
        return "colour range";
    if (!strcmp(name, "time.dt_s") && hi_end)
        return "more than one per time step"; /* output.fps = 30 > 1/dt */
    return NULL;
}

/* (key, end) pairs whose model cpd_model_create refuses: the magnet on the bob's path */
static int expected_collision(const char *name, int hi_end)
{
    return (hi_end && (!strcmp(name, "magnet.size_x_m") || !strcmp(name, "magnet.size_y_m"))) ||
           (!hi_end && !strcmp(name, "magnet.gap_m"));
}

/* build, create a state and step up to 3 times; 1 if every status is ok and finite */
static int runs(const cpd_scenario *sc, const char *what, int collides)
{
    cpd_model m;
    cpd_state s;
    cpd_status st = cpd_model_create(sc, &m);
    if (collides) {
        CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "intersects"), "%s: refused, magnet on the path: %s",
              what, st.msg);
        cpd_model_destroy(&m);
        return 0;
    }
    if (st.code) {
        CHECK(0, "%s: model: %s", what, st.msg);
        cpd_model_destroy(&m);
        return 0;
    }
    CHECK(isfinite(m.min_clearance_m) && m.min_clearance_m > 0.0, "%s: clearance %g", what,
          m.min_clearance_m);
    st = cpd_state_create(&m, &s);
    for (int i = 0; i < 3 && !st.code && s.step < m.nsteps; i++)
        st = cpd_step(&m, &s);
    const int ok = st.code == 0 && isfinite(s.theta_rad) && isfinite(s.diag.T_max_K) &&
                   isfinite(s.diag.tau_gravity_Nm) && isfinite(s.diag.tau_mag_Nm);
    CHECK(ok, "%s: steps: %s (theta %g, T_max %g K, tau %g N m)", what, st.msg, s.theta_rad, s.diag.T_max_K,
          s.diag.tau_mag_Nm);
    if (s.T_K)
        cpd_state_destroy(&s);
    cpd_model_destroy(&m);
    return ok;
}

static void test_extremes(void)
{
    int tried = 0, ran = 0, refused = 0;
    for (int i = 0; i < cpd_scenario_key_count(); i++) {
        double lim[2];
        if (!cpd_scenario_key_limits(i, &lim[0], &lim[1]) || cpd_scenario_key_is_mesh(i))
            continue; /* bools and enums; mesh counts are bounded by the node count (above) */
        char name[96], *eq;
        cpd_scenario tmp;
        cpd_scenario_defaults(&tmp);
        cpd_scenario_key_text(&tmp, i, name, sizeof name);
        if ((eq = strstr(name, " = ")))
            *eq = '\0';
        for (int e = 0; e < 2; e++) {
            char what[160];
            if (!isfinite(lim[e])) {
                /* only the duration is open-ended: dt_s <= 0.1 s and 1e8 steps bound it */
                CHECK(!strcmp(name, "time.t_end_s") && e == 1, "%s: infinite %s end", name,
                      e ? "upper" : "lower");
                continue;
            }
            snprintf(what, sizeof what, "%s = %.17g (%s end)", name, lim[e], e ? "upper" : "lower");
            cpd_scenario sc = base();
            cpd_status st = set_num(&sc, name, lim[e]);
            CHECK(st.code == 0, "%s accepted: %s", what, st.msg);
            /* just outside is refused: the next double, and a step of 1 (integer keys) */
            cpd_scenario out = base();
            const double tiny = e ? nextafter(lim[1], HUGE_VAL) : nextafter(lim[0], -HUGE_VAL);
            const double beyond =
                e ? lim[1] + fmax(1.0, fabs(lim[1]) * 1e-9) : lim[0] - fmax(1.0, fabs(lim[0]) * 1e-9);
            const int r1 = set_num(&out, name, tiny).code, r2 = set_num(&out, name, beyond).code;
            CHECK(r1 == CPD_ERR_INPUT && r2 == CPD_ERR_INPUT, "%s: just outside refused (%d, %d)", what, r1,
                  r2);
            if (st.code)
                continue;
            tried++;
            const char *why = expected_refusal(name, e);
            st = cpd_scenario_validate(&sc);
            if (why) {
                CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, why), "%s: refused by validate (%s): %s",
                      what, why, st.msg);
                refused++;
                continue;
            }
            CHECK(st.code == 0, "%s: validate: %s", what, st.msg);
            if (!st.code)
                ran += runs(&sc, what, expected_collision(name, e));
            refused += expected_collision(name, e);
        }
    }
    printf("range extremes: %d tried, %d ran 3 steps to a finite state, %d refused by a cross-key or "
           "geometry rule\n",
           tried, ran, refused);
    CHECK(tried > 60, "most keys have numeric ranges (%d extremes)", tried);
}

int main(void)
{
    test_order();
    test_refused_at_parse();
    test_extremes();
    return check_exit("test_scenario_ranges");
}
