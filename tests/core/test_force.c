/* Force and torque on the bob (docs/model.md §4, §6, eq:torque).
 * 1. A fixed, uniform M in the ball: the integrated force equals V (M.grad)B at the
 *    centre (each component of B is harmonic inside the ball, so its mean equals the
 *    centre value) and the torque about the ball's centre vanishes; the quadrature on
 *    the thermal control volumes converges to both with the mesh.
 * 2. The mesh-convergence study that picks the default mesh: F at theta = 30 deg,
 *    T = 345 C (uniform), on meshes refined by 2, with the observed order and the
 *    default mesh's error against a Richardson extrapolation. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "curiepend/step.h"

#define DEG (M_PI / 180.0)

typedef struct mesh {
    int nr, ng, nphi;
} mesh;

/* model + a state without the thermal solver (nothing here steps in time) */
static int setup(mesh me, cpd_model *m, cpd_state *s)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.nr = me.nr, sc.ngamma = me.ng, sc.nphi = me.nphi;
    sc.locked = 1;
    cpd_status st = cpd_model_create(&sc, m);
    if (!st.code)
        st = cpd_state_create_static(m, s);
    CHECK(st.code == 0, "setup %dx%dx%d: %s", me.nr, me.ng, me.nphi, st.msg);
    return st.code == 0;
}

/* uniform M: returns relative force error and torque about the centre / (|F| R) */
static void uniform_M(mesh me, double *ferr, double *terr)
{
    cpd_model m;
    cpd_state s;
    if (!setup(me, &m, &s))
        return;
    const double th = 30.0 * DEG;
    const double M0[3] = { 0.6e5, 0.75e5, 0.2e5 };
    cpd_model_node_positions(&m, th, s.pos_m);
    cpd_magnet_field_grad_n(&m.magnet, m.grid.n, s.pos_m, s.B_T, s.G_T_m);
    for (int i = 0; i < m.grid.n; i++)
        memcpy(s.M_A_m + 3 * i, M0, sizeof M0);
    double F[3], tau;
    cpd_step_force_torque(&m, &s, F, &tau);
    const double c[3] = { m.L_m * sin(th), -m.L_m * cos(th), 0.0 };
    double B[3], G[9];
    cpd_magnet_field_grad(&m.magnet, c, B, G);
    double Fe[3], e2 = 0.0, n2 = 0.0;
    for (int i = 0; i < 3; i++) {
        Fe[i] = m.bob_volume_m3 * (G[3 * i] * M0[0] + G[3 * i + 1] * M0[1] + G[3 * i + 2] * M0[2]);
        e2 += (F[i] - Fe[i]) * (F[i] - Fe[i]);
        n2 += Fe[i] * Fe[i];
    }
    /* torque about the ball's centre: tau_pivot - (c x F)_z */
    const double tc = tau - (c[0] * F[1] - c[1] * F[0]);
    *ferr = sqrt(e2 / n2);
    *terr = fabs(tc) / (sqrt(n2) * m.R_m);
    printf("uniform M  %2d x %2d x %2d (%6d nodes): |F - V(M.grad)B(c)|/|F| = %.3e, |tau_c|/(|F| R) = %.3e\n",
           me.nr, me.ng, me.nphi, m.grid.n, *ferr, *terr);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
}

static void test_uniform_M(void)
{
    const mesh ms[3] = { { 5, 7, 12 }, { 9, 13, 24 }, { 17, 25, 48 } };
    double fe[3], te[3];
    for (int i = 0; i < 3; i++)
        uniform_M(ms[i], &fe[i], &te[i]);
    const double pf1 = log(fe[0] / fe[1]) / log(2.0), pf2 = log(fe[1] / fe[2]) / log(2.0);
    printf("uniform-M force: observed orders %.2f, %.2f\n", pf1, pf2);
    CHECK(fe[2] < fe[1] && fe[1] < fe[0], "force error decreases with the mesh");
    CHECK(pf2 > 1.5, "force converges at second order: %g", pf2);
    CHECK(fe[1] < 2e-2, "default mesh force error %g", fe[1]);
    CHECK(te[2] < te[1] && te[1] < te[0], "centre torque decreases with the mesh");
    CHECK(te[2] < 1e-2, "centre torque small on the finest mesh: %g", te[2]);
}

/* F at theta = 30 deg, T = 345 C */
static void paper_force(mesh me, double F[3], double *tau)
{
    cpd_model m;
    cpd_state s;
    F[0] = F[1] = F[2] = *tau = NAN;
    if (!setup(me, &m, &s))
        return;
    for (int i = 0; i < m.grid.n; i++) {
        s.T_K[i] = 345.0 + 273.15;
        s.Mabs_A_m[i] = -1.0;
    }
    cpd_step_magnetics(&m, &s, 30.0 * DEG, s.T_K, F, tau);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
}

static void test_convergence_study(void)
{
    const mesh ms[4] = { { 5, 7, 12 }, { 9, 13, 24 }, { 17, 25, 48 }, { 33, 49, 96 } };
    double F[4][3], tau[4], Fa[4];
    for (int i = 0; i < 4; i++) {
        paper_force(ms[i], F[i], &tau[i]);
        Fa[i] = sqrt(F[i][0] * F[i][0] + F[i][1] * F[i][1] + F[i][2] * F[i][2]);
        printf("theta 30, 345 C  %2d x %2d x %2d: F = (%.6e, %.6e, %.6e) N, |F| = %.8e N, tau_z = %.8e N m\n",
               ms[i].nr, ms[i].ng, ms[i].nphi, F[i][0], F[i][1], F[i][2], Fa[i], tau[i]);
    }
    const double p = log(fabs(Fa[1] - Fa[2]) / fabs(Fa[2] - Fa[3])) / log(2.0);
    const double rich = Fa[3] + (Fa[3] - Fa[2]) / (pow(2.0, p) - 1.0);
    printf("|F| observed order %.2f; Richardson |F| = %.8e N; default mesh (9x13x24) error %.3e relative, "
           "17x25x48 error %.3e\n",
           p, rich, Fa[1] / rich - 1.0, Fa[2] / rich - 1.0);
    CHECK(p > 1.5 && p < 2.8, "second-order convergence of |F|: %g", p);
    CHECK(fabs(Fa[1] / rich - 1.0) < 0.02, "default mesh within 2%% of the extrapolation: %g",
          Fa[1] / rich - 1.0);
    /* attraction toward the magnet: F points from the bob toward the magnet centre */
    cpd_model m;
    cpd_state s;
    if (setup(ms[1], &m, &s)) {
        const double c[3] = { m.L_m * sin(30 * DEG), -m.L_m * cos(30 * DEG), 0.0 };
        const double d[3] = { m.magnet.center_m[0] - c[0], m.magnet.center_m[1] - c[1], 0.0 };
        CHECK(F[1][0] * d[0] + F[1][1] * d[1] > 0.0, "the soft-magnetic bob is attracted to the magnet");
        CHECK(fabs(F[1][2]) < 1e-9 * Fa[1], "no force out of the plane of motion (symmetry): %g", F[1][2]);
        cpd_state_destroy(&s);
        cpd_model_destroy(&m);
    }
}

static void test_curie(void)
{
    /* at and above Tc the force vanishes exactly; just below it does not */
    const mesh me = { 5, 7, 12 };
    cpd_model m;
    cpd_state s;
    if (!setup(me, &m, &s))
        return;
    double F[3], tau;
    for (int i = 0; i < m.grid.n; i++)
        s.T_K[i] = m.law.Tc_K;
    cpd_step_magnetics(&m, &s, 30 * DEG, s.T_K, F, &tau);
    CHECK(F[0] == 0.0 && F[1] == 0.0 && tau == 0.0, "F = 0 at Tc");
    for (int i = 0; i < m.grid.n; i++)
        s.T_K[i] = m.law.Tc_K - 0.2;
    cpd_step_magnetics(&m, &s, 30 * DEG, s.T_K, F, &tau);
    CHECK(fabs(F[0]) > 0.0, "F != 0 just below Tc");
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
}

int main(void)
{
    test_uniform_M();
    test_convergence_study();
    test_curie();
    return check_exit("test_force");
}
