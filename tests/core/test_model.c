/* The derived model (docs/model.md §1-§2): the magnet is placed so that the closest
 * bob-surface to box-surface distance at theta = theta_m is exactly the gap, for
 * several poses; I and L follow the formulas; impossible geometry is refused. */
#include <string.h>

#include "check.h"
#include "curiepend/model.h"

#define DEG (M_PI / 180.0)

/* brute-force closest distance between the sphere and the box: sample the sphere
 * surface densely (independent of the model's bisection and box-distance code path) */
static double brute_gap(const cpd_model *m)
{
    const double th = m->sc.angle_deg * DEG;
    const double c[3] = { m->L_m * sin(th), -m->L_m * cos(th), 0.0 };
    double best = INFINITY;
    const int n = 400;
    for (int i = 0; i <= n; i++) {
        const double g = M_PI * i / n;
        for (int k = 0; k < 2 * n; k++) {
            const double ph = M_PI * k / n;
            const double p[3] = { c[0] + m->R_m * sin(g) * cos(ph), c[1] + m->R_m * sin(g) * sin(ph),
                                  c[2] + m->R_m * cos(g) };
            /* distance from p to the box, computed in the magnet frame by clamping */
            const double dx = p[0] - m->magnet.center_m[0], dy = p[1] - m->magnet.center_m[1], dz = p[2];
            const double ct = cos(m->sc.tilt_deg * DEG), st = sin(m->sc.tilt_deg * DEG);
            const double q[3] = { ct * dx + st * dy, -st * dx + ct * dy, dz };
            double d2 = 0.0;
            for (int a = 0; a < 3; a++) {
                const double e = fabs(q[a]) - m->magnet.half_m[a];
                if (e > 0)
                    d2 += e * e;
            }
            if (sqrt(d2) < best)
                best = sqrt(d2);
        }
    }
    return best;
}

static void check_pose(double angle_deg, double tilt_deg, double gap_m, double sx, double sy, double sz)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.angle_deg = angle_deg, sc.tilt_deg = tilt_deg, sc.gap_m = gap_m;
    sc.size_x_m = sx, sc.size_y_m = sy, sc.size_z_m = sz;
    sc.nr = 3, sc.ngamma = 5, sc.nphi = 6;
    cpd_model m;
    cpd_status st = cpd_model_create(&sc, &m);
    CHECK(st.code == 0, "pose %g/%g/%g: %s", angle_deg, tilt_deg, gap_m, st.msg);
    if (st.code == 0) {
        const double b = brute_gap(&m);
        printf("angle %5.1f tilt %5.1f gap %.4f: centre (%.6f, %.6f) brute-force gap %.6f\n", angle_deg,
               tilt_deg, gap_m, m.magnet.center_m[0], m.magnet.center_m[1], b);
        /* the sampled sphere over-estimates the distance by at most R (1 - cos(pi/n)) ~ 5e-7 m */
        CHECK(b >= gap_m - 1e-9 && b <= gap_m + 1e-6, "gap %g: brute force %g", gap_m, b);
        /* the centre lies on the theta_m ray */
        const double cross =
            m.magnet.center_m[0] * cos(angle_deg * DEG) + m.magnet.center_m[1] * sin(angle_deg * DEG);
        CHECK_NEAR(cross, 0.0, 1e-14, "centre on the ray");
        CHECK(m.min_clearance_m <= gap_m + 1e-12 && m.min_clearance_m > 0.0, "clearance %g",
              m.min_clearance_m);
    }
    cpd_model_destroy(&m);
}

static void test_defaults(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    cpd_model m;
    cpd_status st = cpd_model_create(&sc, &m);
    CHECK(st.code == 0, "defaults: %s", st.msg);
    CHECK_NEAR(m.L_m, 0.115, 1e-15, "L = l + R");
    CHECK_NEAR(m.pend.I_kg_m2, 0.124 * 0.115 * 0.115 + 0.4 * 0.124 * 0.015 * 0.015, 1e-15, "I auto");
    CHECK_NEAR(m.q_heater_W_m2, 50.0 / (4 * M_PI * 0.015 * 0.015), 1e-9, "heater flux");
    CHECK_NEAR(m.T0_K, 357.8 + 273.15, 1e-12, "T0 in K");
    CHECK(m.nsteps == 20000, "steps %ld", m.nsteps);
    /* axis-aligned cube at 30 deg: the bob centre at theta_m is closest to the top-left
     * edge region or a face; an independent check is the brute-force gap */
    printf("default magnet centre (%.9f, %.9f) m, distance %.9f m, min clearance %.6f m at %.2f deg\n",
           m.magnet.center_m[0], m.magnet.center_m[1], m.magnet_distance_m, m.min_clearance_m,
           m.min_clearance_theta_rad / DEG);
    cpd_model_destroy(&m);
}

static void test_refused(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.nr = 3, sc.ngamma = 5, sc.nphi = 6;
    /* a long bar tilted into the swing path: the bob would hit it away from theta_m */
    sc.size_x_m = 0.3, sc.size_y_m = 0.01, sc.tilt_deg = 60.0, sc.gap_m = 0.002;
    cpd_model m;
    cpd_status st = cpd_model_create(&sc, &m);
    printf("refused: %s\n", st.msg);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "intersects"), "intersecting magnet refused: %s",
          st.msg);
    cpd_model_destroy(&m);
}

int main(void)
{
    test_defaults();
    check_pose(30, 0, 0.01, 0.05, 0.05, 0.05);
    check_pose(30, 0, 0.02, 0.05, 0.05, 0.05);
    check_pose(45, 15, 0.01, 0.04, 0.02, 0.06);
    check_pose(-20, -30, 0.005, 0.03, 0.05, 0.02);
    check_pose(0, 45, 0.01, 0.05, 0.05, 0.05);
    test_refused();
    return check_exit("test_model");
}
