/* Mirror symmetry about the plane of motion (docs/model.md §5 "Mirror symmetry"):
 * - detection: the paper's case, J normal to the plane, J along x, a tilted magnet are
 *   symmetric; a magnet moved off the plane is not;
 * - the closed-form field itself has the symmetry at the grid's nodes, B(Rp) = sign R B(p)
 *   (an independent check of the claim the half solve rests on);
 * - the coupled run on the half equals the run on the whole bob to rounding (paper and
 *   heun schemes, J in and normal to the plane, an even ngamma without an equator ring);
 * - a temperature field that breaks the symmetry is never mirrored: that step is solved
 *   whole, bit for bit the whole-bob result;
 * - the detection matters: with the magnet off the plane, forcing the half solve gives a
 *   clearly wrong force (this test can fail);
 * - with solver.threads = 2 (the field on a helper during the thermal solve, the chunks of the
 *   magnetization shared) the one-thread states bit for bit: on the half, on the whole bob,
 *   when an asymmetric T sends a step whose field was computed on the half to the whole-bob
 *   path, with heun's second evaluation, with 3 and 4 threads, and on a mesh whose chunks
 *   are larger than 64 nodes;
 * - the thermal solve on the half (operator and mode systems folded, the whole bob's inner
 *   product) equals the whole bob's to rounding: T at every node within 1e-12 of T, the
 *   ledger terms within 1e-12 of the heat turned over, on the paper's case, with radiation
 *   re-linearized, an even ngamma, the FFTW transform (nphi > 64) and a magnet off the plane
 *   (its field breaks the magnetic symmetry, not the thermal one: the pendulum moves in the
 *   plane, so h and the heater stay symmetric);
 * - data that break the thermal symmetry are solved whole and counted (diag.thermal_full_solves):
 *   an asymmetric T gives the whole solve bit for bit, as does an h changed at one node by
 *   1e-9 of itself; an h off by rounding (1e-14) or T by nothing stays on the half;
 * - the thermal solve on the quarter (x -> -x in the bob's material frame as well, the rod
 *   along material y) equals the whole bob's the same way, on the same cases and nphi = 18
 *   (no nodes on x = 0); data symmetric in z but not in x go to the half (bit for bit the
 *   half solve), data symmetric in neither whole. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "curiepend/step.h"
#include "curiepend/thermal.h"
#include "grid_images.h"

static int make(const cpd_scenario *sc_in, cpd_model *m, cpd_state *s)
{
    /* the half against the whole bob, both with the exact field kernel: the field in theta
     * interpolates on one node list only (its bound is test_field_cache's) */
    cpd_scenario sc_exact = *sc_in;
    sc_exact.field_cache_MiB = 0;
    const cpd_scenario *sc = &sc_exact;
    cpd_status st = cpd_model_create(sc, m);
    if (!st.code)
        st = cpd_state_create(m, s);
    CHECK(st.code == 0, "setup: %s", st.msg);
    return st.code == 0;
}

/* two models and states of one scenario (the half's and the whole bob's, the caller
 * switches the second to the whole); 0, with nothing left made, if either fails */
static int make_pair(const cpd_scenario *sc, cpd_model *mh, cpd_state *sh, cpd_model *mf, cpd_state *sf)
{
    if (!make(sc, mh, sh))
        return 0;
    if (make(sc, mf, sf))
        return 1;
    cpd_state_destroy(sh), cpd_model_destroy(mh);
    return 0;
}

static void destroy_pair(cpd_model *mh, cpd_state *sh, cpd_model *mf, cpd_state *sf)
{
    cpd_state_destroy(sh), cpd_model_destroy(mh);
    cpd_state_destroy(sf), cpd_model_destroy(mf);
}

static double rel(double a, double b, double scale)
{
    return fabs(a - b) / scale;
}

static void test_detect(void)
{
    struct {
        const char *what;
        int direction;
        double tilt_deg;
        double sign;
    } cases[] = { { "paper's case (J along +y)", 2, 0.0, 1.0 },
                  { "J along -z (normal to the plane)", 5, 0.0, -1.0 },
                  { "J along +x, tilted 17 deg", 0, 17.0, 1.0 } };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        cpd_scenario sc;
        cpd_scenario_defaults(&sc);
        sc.direction = cases[c].direction;
        sc.tilt_deg = cases[c].tilt_deg;
        cpd_model m;
        const cpd_status st = cpd_model_create(&sc, &m);
        CHECK(st.code == 0, "%s: %s", cases[c].what, st.msg);
        if (st.code)
            continue;
        CHECK(m.mirror == 1 && m.mirror_sign == cases[c].sign, "%s: mirror %d sign %g", cases[c].what,
              m.mirror, m.mirror_sign);
        /* the half holds the centre, and per shell the north cap and rings 1..6 */
        CHECK(m.mirror_nhalf == 1 + (m.grid.nr - 1) * (1 + 6 * m.grid.nphi), "half of %d nodes: %d", m.grid.n,
              m.mirror_nhalf);
        double sign = 0.0;
        m.magnet.center_m[2] = 1e-3; /* off the plane */
        CHECK(cpd_model_mirror_detect(&m, &sign) == 0 && sign == 0.0, "%s, off the plane: detected",
              cases[c].what);
        m.magnet.center_m[2] = 0.0;
        m.magnet.J_T[2] = 0.1; /* J oblique to the plane */
        if (cases[c].sign > 0)
            CHECK(cpd_model_mirror_detect(&m, &sign) == 0, "%s, oblique J: detected", cases[c].what);
        cpd_model_destroy(&m);
    }
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.remanence_T = 0.0;
    cpd_model m;
    if (cpd_model_create(&sc, &m).code == 0) {
        CHECK(m.mirror == 0, "no magnet: nothing to mirror");
        cpd_model_destroy(&m);
    }
}

/* B at the image of every node equals sign R B, from the closed form (no half solve) */
static void test_field_symmetry(void)
{
    const int dirs[2] = { 2, 5 };
    for (int d = 0; d < 2; d++) {
        cpd_scenario sc;
        cpd_scenario_defaults(&sc);
        sc.direction = dirs[d];
        cpd_model m;
        cpd_state s;
        if (!make(&sc, &m, &s))
            return;
        const int n = m.grid.n;
        double *B = malloc(sizeof(double) * 3 * (size_t)n), *G = malloc(sizeof(double) * 9 * (size_t)n);
        cpd_model_node_positions(&m, 0.4, s.pos_m);
        cpd_magnet_field_grad_n(&m.magnet, n, s.pos_m, B, G);
        double worst = 0.0, gworst = 0.0;
        const double sg = m.mirror_sign, R[3] = { 1.0, 1.0, -1.0 };
        for (int i = 0; i < n; i++) {
            const int k = m.mirror_of[i];
            const double Bs =
                sqrt(B[3 * i] * B[3 * i] + B[3 * i + 1] * B[3 * i + 1] + B[3 * i + 2] * B[3 * i + 2]);
            double Gs = 0.0;
            for (int a = 0; a < 9; a++)
                Gs = fmax(Gs, fabs(G[9 * i + a]));
            for (int a = 0; a < 3; a++) {
                worst = fmax(worst, rel(B[3 * k + a], sg * R[a] * B[3 * i + a], Bs));
                /* dB'_a/dx_b = sign R_a R_b dB_a/dx_b */
                for (int b = 0; b < 3; b++)
                    gworst =
                        fmax(gworst, rel(G[9 * k + 3 * a + b], sg * R[a] * R[b] * G[9 * i + 3 * a + b], Gs));
            }
        }
        printf("field mirror symmetry (direction %d): max |B(Rp) - s R B(p)| / |B| = %.2e, gradient %.2e\n",
               dirs[d], worst, gworst);
        CHECK(worst < 1e-12 && gworst < 1e-12, "B %.3g, G %.3g", worst, gworst);
        free(B), free(G);
        cpd_state_destroy(&s);
        cpd_model_destroy(&m);
    }
}

/* the run on the half against the run on the whole bob, step by step */
static void compare_runs(const char *what, const cpd_scenario *sc, int steps)
{
    cpd_model mh, mf;
    cpd_state sh, sf;
    if (!make_pair(sc, &mh, &sh, &mf, &sf))
        return;
    CHECK(mh.mirror == 1 && mh.thermal_mirror == 1, "%s: symmetric", what);
    mf.mirror = 0; /* the whole bob: magnetics and the thermal solve */
    mf.thermal_mirror = 0;
    cpd_status st = cpd_ok();
    double dth = 0.0, dom = 0.0, dtau = 0.0, dF = 0.0, dM = 0.0, Fz_full = 0.0, Fz_half = 0.0, Fs = 0.0;
    for (int i = 0; i < steps && !st.code; i++) {
        st = cpd_step(&mh, &sh);
        if (!st.code)
            st = cpd_step(&mf, &sf);
        const cpd_diag *a = &sh.diag, *b = &sf.diag;
        const double F = hypot(b->F_mag_N[0], b->F_mag_N[1]);
        Fs = fmax(Fs, F);
        dth = fmax(dth, fabs(sh.theta_rad - sf.theta_rad));
        dom = fmax(dom, fabs(sh.omega_rad_s - sf.omega_rad_s));
        dtau = fmax(dtau, rel(a->tau_mag_Nm, b->tau_mag_Nm, fabs(b->tau_mag_Nm) + 1e-30));
        dF = fmax(dF, hypot(a->F_mag_N[0] - b->F_mag_N[0], a->F_mag_N[1] - b->F_mag_N[1]) / (F + 1e-30));
        dM = fmax(dM, rel(a->M_mean_A_m, b->M_mean_A_m, b->M_mean_A_m + 1e-30));
        Fz_full = fmax(Fz_full, fabs(b->F_mag_N[2]) / (F + 1e-30));
        Fz_half = fmax(Fz_half, fabs(a->F_mag_N[2]));
    }
    CHECK(st.code == 0, "%s: %s", what, st.msg);
    /* |M| per node: the image of each node from the half against the whole bob's own */
    double dnode = 0.0;
    for (int i = 0; i < mf.grid.n; i++)
        dnode = fmax(dnode, rel(sh.Mabs_A_m[i], sf.Mabs_A_m[i], mf.scene_M_range_A_m[1]));
    printf("%s, %d steps: half vs whole: theta %.2e rad, omega %.2e rad/s, tau %.2e, F %.2e, mean |M| %.2e, "
           "|M| per node %.2e (rel.); whole's F_z/|F| %.2e; T asymmetry %.2e K, whole evaluations %ld\n",
           what, steps, dth, dom, dtau, dF, dM, dnode, Fz_full, sh.diag.mirror_T_asym_K,
           sh.diag.mirror_full_evals);
    /* rounding: the sums run in another order; theta is integrated, so it gathers it */
    CHECK(dth < 1e-12 && dom < 1e-12, "%s: theta %g omega %g", what, dth, dom);
    CHECK(dtau < 1e-12 && dF < 1e-12 && dM < 1e-12 && dnode < 1e-12, "%s: tau %g F %g M %g node %g", what,
          dtau, dF, dM, dnode);
    CHECK(Fz_half == 0.0 && Fz_full < 1e-12, "%s: F_z half %g, whole %g of |F|", what, Fz_half, Fz_full);
    CHECK(sh.diag.mirror_full_evals == 0 && sh.diag.mirror_T_asym_K < 1e-11, "%s: T asymmetry %g K, %ld",
          what, sh.diag.mirror_T_asym_K, sh.diag.mirror_full_evals);
    CHECK(sh.diag.thermal_full_solves == 0 && sf.diag.thermal_full_solves == 0, "%s: thermal whole %ld, %ld",
          what, sh.diag.thermal_full_solves, sf.diag.thermal_full_solves);
    CHECK(Fs > 0.1, "%s: a real force (%g N)", what, Fs);
    destroy_pair(&mh, &sh, &mf, &sf);
}

/* the largest |T_half - T_whole| / T over the nodes */
static double T_rel_diff(const cpd_model *m, const cpd_state *a, const cpd_state *b)
{
    double d = 0.0;
    for (int i = 0; i < m->grid.n; i++)
        d = fmax(d, fabs(a->T_K[i] - b->T_K[i]) / b->T_K[i]);
    return d;
}

/* the thermal solve on the half against the whole bob's, the magnetics the same path in both;
 * z_off_m moves the magnet off the plane (then the magnetics is whole in both) */
static void compare_thermal(const char *what, const cpd_scenario *sc, int steps, double z_off_m, int quarter)
{
    cpd_model mh, mf;
    cpd_state sh, sf;
    if (!make_pair(sc, &mh, &sh, &mf, &sf))
        return;
    if (z_off_m != 0.0) {
        double sign = 0.0;
        mh.magnet.center_m[2] = mf.magnet.center_m[2] = z_off_m;
        mh.mirror = mf.mirror = cpd_model_mirror_detect(&mh, &sign);
        CHECK(mh.mirror == 0, "%s: the magnetics is not symmetric", what);
    }
    CHECK(mh.thermal_mirror == 1 && cpd_thermal_mirror_unknowns(sh.thermal) == mh.mirror_nhalf,
          "%s: the thermal half (%d unknowns, the model's half %d)", what,
          cpd_thermal_mirror_unknowns(sh.thermal), mh.mirror_nhalf);
    mh.thermal_quarter = quarter; /* 0: the half at most */
    CHECK(!quarter || cpd_thermal_quarter_unknowns(sh.thermal) > 0, "%s: no quarter", what);
    mf.thermal_mirror = 0; /* the whole bob's thermal solve */
    cpd_status st = cpd_ok();
    double dT = 0.0, dth = 0.0, Fz = 0.0;
    for (int i = 0; i < steps && !st.code; i++) {
        st = cpd_step(&mh, &sh);
        if (!st.code)
            st = cpd_step(&mf, &sf);
        dT = fmax(dT, T_rel_diff(&mf, &sh, &sf));
        dth = fmax(dth, fabs(sh.theta_rad - sf.theta_rad));
        Fz = fmax(Fz, fabs(sf.diag.F_mag_N[2]));
    }
    CHECK(st.code == 0, "%s: %s", what, st.msg);
    const cpd_diag *a = &sh.diag, *b = &sf.diag;
    /* the heat turned over: the scale of every ledger term (E_stored may pass through 0) */
    const double Q = fabs(b->Q_in_J) + fabs(b->Q_conv_J) + fabs(b->Q_rad_J);
    const double dQ = fmax(fmax(fabs(a->Q_in_J - b->Q_in_J), fabs(a->Q_conv_J - b->Q_conv_J)),
                           fmax(fabs(a->Q_rad_J - b->Q_rad_J), fabs(a->E_stored_J - b->E_stored_J)));
    printf(
        "%s, %d steps: thermal %s vs whole: T %.2e (rel., worst node and step), theta %.2e rad, ledger "
        "%.2e of %.4g J turned over; residuals %.2e, %.2e J; CG iterations %d, %d; whole thermal steps %ld; "
        "whole's F_z up to %.3g N\n",
        what, steps, quarter ? "quarter" : "half", dT, dth, dQ / Q, Q, a->energy_residual_J,
        b->energy_residual_J, a->cg_iterations, b->cg_iterations, a->thermal_full_solves, Fz);
    CHECK(dT <= 1e-12, "%s: T differs by %g of itself", what, dT);
    CHECK(dth <= 1e-12, "%s: theta differs by %g rad", what, dth);
    CHECK(dQ <= 1e-12 * Q, "%s: the ledger differs by %g J of %g J", what, dQ, Q);
    CHECK(fabs(a->energy_residual_J) <= 1e-12 * Q && fabs(b->energy_residual_J) <= 1e-12 * Q,
          "%s: the balance closes: %g, %g J", what, a->energy_residual_J, b->energy_residual_J);
    CHECK(a->thermal_full_solves == 0, "%s: %ld thermal steps solved whole", what, a->thermal_full_solves);
    CHECK(a->thermal_quarter_solves == (quarter ? steps : 0) && b->thermal_quarter_solves == 0,
          "%s: %ld of %d steps on the quarter (asked %d)", what, a->thermal_quarter_solves, steps, quarter);
    CHECK(Q > 1.0, "%s: heat flows (%g J)", what, Q);
    destroy_pair(&mh, &sh, &mf, &sf);
}

/* quarter 0: the half (the quarter turned off), 1: the quarter */
static void thermal_cases(int quarter)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    compare_thermal("thermal, paper's case", &sc, 1000, 0.0, quarter);
    sc.picard_max = 3; /* radiation re-linearized about the iterate */
    sc.picard_tol_K = 1e-12;
    compare_thermal("thermal, picard_max = 3", &sc, 200, 0.0, quarter);
    cpd_scenario_defaults(&sc);
    sc.ngamma = 12, sc.nphi = 16; /* no equator ring: the middle rings' edge joins images */
    compare_thermal("thermal, ngamma = 12", &sc, 300, 0.0, quarter);
    cpd_scenario_defaults(&sc);
    sc.nr = 5, sc.ngamma = 9, sc.nphi = 72; /* above CPD_THERMAL_DENSE_MAX_NPHI: FFTW */
    compare_thermal("thermal, FFTW (nphi = 72)", &sc, 200, 0.0, quarter);
    cpd_scenario_defaults(&sc);
    compare_thermal("thermal, magnet 5 mm off the plane", &sc, 500, 5e-3, quarter);
    if (quarter) {
        cpd_scenario_defaults(&sc);
        sc.nphi = 18; /* no nodes on x = 0: the edges across it join images */
        compare_thermal("thermal, nphi = 18", &sc, 300, 0.0, quarter);
    }
}

static void test_thermal_half(void)
{
    thermal_cases(0);
    thermal_cases(1);
}

/* the quarter's data check: symmetric in z and x on the quarter (rounding of h too), in z
 * only on the half and bit for bit the half solve, in neither whole and bit for bit the whole */
static void test_quarter_data_check(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    cpd_model m;
    cpd_state s;
    if (!make(&sc, &m, &s))
        return;
    const cpd_grid *g = &m.grid;
    const int n = g->n, ns = g->nsurf, fs = g->first_surface;
    double *T0 = malloc(sizeof(double) * n), *Tq = malloc(sizeof(double) * n),
           *Th = malloc(sizeof(double) * n), *Tf = malloc(sizeof(double) * n);
    double *h = malloc(sizeof(double) * ns);
    for (int i = 0; i < n; i++) { /* symmetric in z and x, not uniform */
        const double *x = g->pos0_m + 3 * i;
        T0[i] = 630.0 + 4e4 * x[0] * x[0] + 300.0 * x[1] + 900.0 * x[2] * x[2];
    }
    for (int i = 0; i < n; i++) /* the images' positions differ by rounding */
        T0[i] = T0[m.mirror_of[i]] = fmax(T0[i], T0[m.mirror_of[i]]);
    for (int i = 0; i < n; i++)
        T0[i] = T0[cpd_test_x_image(g, i)] = fmax(T0[i], T0[cpd_test_x_image(g, i)]);
    for (int l = 0; l < ns; l++) { /* r_perp-like: symmetric in x and z to rounding */
        const double *x = g->pos0_m + 3 * (fs + l);
        h[l] = 10.0 + 3e5 * (x[0] * x[0] + (x[1] - 0.1) * (x[1] - 0.1));
    }
    cpd_thermal_bc bc = {
        .h_W_m2K = h, .q_in_W_m2 = 17683.9, .T_inf_K = 298.15, .emissivity = 0.8, .picard_max = 1, .mirror = 1
    };
    const int a = fs + 5, ax = cpd_test_x_image(g, a), az = m.mirror_of[a]; /* a surface node, k = 5 */
    CHECK(ax != a && az != a, "the node has both images (%d, %d, %d)", a, ax, az);
    struct {
        const char *what;
        double h_factor, T_ulps;
        int z_too,
            where; /* the change at a and, if z_too, at its z image too; where: 2 quarter, 1 half, 0 whole */
    } cases[] = { { "symmetric data", 1.0, 0.0, 0, 2 },
                  { "h x (1 + 1e-14) at one node (rounding)", 1.0 + 1e-14, 0.0, 0, 2 },
                  { "h x (1 + 1e-9) at a node and its z image", 1.0 + 1e-9, 0.0, 1, 1 },
                  { "T_old one ulp higher at a node and its z image", 1.0, 1.0, 1, 1 },
                  { "T_old one ulp higher at one node", 1.0, 1.0, 0, 0 } };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        const double h_a = h[a - fs], h_az = h[az - fs], T_a = T0[a], T_az = T0[az];
        h[a - fs] *= cases[c].h_factor;
        if (cases[c].z_too)
            h[az - fs] = h[a - fs];
        if (cases[c].T_ulps > 0.0) {
            T0[a] = nextafter(T0[a], INFINITY);
            if (cases[c].z_too)
                T0[az] = T0[a];
        }
        cpd_thermal_energy eq, eh, ef;
        bc.mirror = 1, bc.quarter = 1;
        cpd_status st = cpd_thermal_step(s.thermal, &bc, T0, Tq, &eq);
        bc.quarter = 0;
        if (!st.code)
            st = cpd_thermal_step(s.thermal, &bc, T0, Th, &eh);
        bc.mirror = 0;
        if (!st.code)
            st = cpd_thermal_step(s.thermal, &bc, T0, Tf, &ef);
        CHECK(st.code == 0, "%s: %s", cases[c].what, st.msg);
        double d = 0.0, asym = 0.0;
        for (int i = 0; i < n; i++) {
            d = fmax(d, fabs(Tq[i] - Tf[i]));
            asym = fmax(asym, fmax(fabs(Tq[i] - Tq[m.mirror_of[i]]), fabs(Tq[i] - Tq[cpd_test_x_image(g, i)])));
        }
        const int where = eq.mirror_quarter ? 2 : eq.mirror_half;
        printf(
            "quarter data check, %s: %s; |T_quarter - T_whole| %.2e K, T asymmetry %.2e K, CG %d, %d, %d\n",
            cases[c].what,
            where == 2 ? "on the quarter"
            : where    ? "on the half"
                       : "whole",
            d, asym, eq.cg_iterations, eh.cg_iterations, ef.cg_iterations);
        CHECK(where == cases[c].where, "%s: solved on %d, expected %d", cases[c].what, where, cases[c].where);
        if (cases[c].where == 2)
            CHECK(d <= 1e-12 * 630.0 && asym == 0.0, "%s: %g K, asymmetry %g K", cases[c].what, d, asym);
        else
            CHECK(memcmp(Tq, cases[c].where ? Th : Tf, sizeof(double) * n) == 0 &&
                      eq.residual_J == (cases[c].where ? eh : ef).residual_J,
                  "%s: not the %s solve bit for bit", cases[c].what, cases[c].where ? "half" : "whole");
        h[a - fs] = h_a, h[az - fs] = h_az, T0[a] = T_a, T0[az] = T_az;
    }
    free(T0), free(Tq), free(Th), free(Tf), free(h);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
}

/* the data check of cpd_thermal_step itself: symmetric data on the half, anything else whole
 * and bit for bit the whole solve */
static void test_thermal_data_check(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    cpd_model m;
    cpd_state s;
    if (!make(&sc, &m, &s))
        return;
    const int n = m.grid.n, ns = m.grid.nsurf, fs = m.grid.first_surface;
    double *T0 = malloc(sizeof(double) * n), *Th = malloc(sizeof(double) * n),
           *Tf = malloc(sizeof(double) * n);
    double *h = malloc(sizeof(double) * ns);
    for (int i = 0; i < n; i++) /* symmetric in z, not uniform */
        T0[i] =
            630.0 + 40.0 * m.grid.pos0_m[3 * i] + 900.0 * m.grid.pos0_m[3 * i + 2] * m.grid.pos0_m[3 * i + 2];
    for (int i = 0; i < n; i++)
        T0[i] = fmax(T0[i], T0[m.mirror_of[i]]); /* the images' positions differ by rounding */
    for (int l = 0; l < ns; l++) {
        const double *x = m.grid.pos0_m + 3 * (fs + l), *y = m.grid.pos0_m + 3 * m.mirror_of[fs + l];
        h[l] = 10.0 + 300.0 * fabs(fmax(x[0], y[0]));
    }
    cpd_thermal_bc bc = {
        .h_W_m2K = h, .q_in_W_m2 = 17683.9, .T_inf_K = 298.15, .emissivity = 0.8, .picard_max = 1, .mirror = 1
    };
    const int k = m.mirror_of[fs + 5] - fs; /* a south surface node */
    struct {
        const char *what;
        double h_factor, T_ulps;
        int half;
    } cases[] = { { "symmetric data", 1.0, 0.0, 1 },
                  { "h x (1 + 1e-14) at one node (rounding)", 1.0 + 1e-14, 0.0, 1 },
                  { "h x (1 + 1e-9) at one node", 1.0 + 1e-9, 0.0, 0 },
                  { "T_old one ulp higher at one node", 1.0, 1.0, 0 } };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        const double h_k = h[k], T_k = T0[fs + k];
        h[k] *= cases[c].h_factor;
        if (cases[c].T_ulps > 0.0)
            T0[fs + k] = nextafter(T0[fs + k], INFINITY);
        cpd_thermal_energy eh, ef;
        bc.mirror = 1;
        cpd_status st = cpd_thermal_step(s.thermal, &bc, T0, Th, &eh);
        bc.mirror = 0;
        if (!st.code)
            st = cpd_thermal_step(s.thermal, &bc, T0, Tf, &ef);
        CHECK(st.code == 0, "%s: %s", cases[c].what, st.msg);
        double d = 0.0, asym = 0.0;
        for (int i = 0; i < n; i++) {
            d = fmax(d, fabs(Th[i] - Tf[i]));
            asym = fmax(asym, fabs(Th[i] - Th[m.mirror_of[i]]));
        }
        printf("data check, %s: %s; |T_half - T_whole| %.2e K, T asymmetry %.2e K, CG %d, %d\n",
               cases[c].what, eh.mirror_half ? "on the half" : "whole", d, asym, eh.cg_iterations,
               ef.cg_iterations);
        CHECK(eh.mirror_half == cases[c].half && ef.mirror_half == 0, "%s: half %d", cases[c].what,
              eh.mirror_half);
        if (cases[c].half)
            CHECK(d <= 1e-12 * 630.0 && asym == 0.0, "%s: %g K, asymmetry %g K", cases[c].what, d, asym);
        else
            CHECK(memcmp(Th, Tf, sizeof(double) * n) == 0 && eh.residual_J == ef.residual_J,
                  "%s: not the whole solve bit for bit (%g K)", cases[c].what, d);
        h[k] = h_k, T0[fs + k] = T_k;
    }
    free(T0), free(Th), free(Tf), free(h);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
}

static void test_runs(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    compare_runs("paper's case", &sc, 1500);
    sc.scheme = CPD_SCHEME_HEUN;
    compare_runs("heun", &sc, 500);
    cpd_scenario_defaults(&sc);
    sc.direction = 5;
    sc.theta0_deg = 25.0;
    compare_runs("J along -z", &sc, 500);
    cpd_scenario_defaults(&sc);
    sc.ngamma = 12; /* no equator ring: every ring has an image */
    sc.nphi = 16;
    compare_runs("ngamma = 12", &sc, 500);
}

/* an asymmetric T is solved whole, bit for bit */
static void test_asymmetric_T(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    cpd_model mh, mf;
    cpd_state sh, sf;
    if (!make_pair(&sc, &mh, &sh, &mf, &sf))
        return;
    mf.mirror = 0;
    mf.thermal_mirror = 0;
    /* warm a south-pole node of the surface by 1 mK in both */
    const int k = cpd_grid_pole(&mh.grid, mh.grid.nr - 1, 1);
    sh.T_K[k] += 1e-3;
    sf.T_K[k] += 1e-3;
    cpd_status st = cpd_ok();
    for (int i = 0; i < 20 && !st.code; i++) {
        st = cpd_step(&mh, &sh);
        if (!st.code)
            st = cpd_step(&mf, &sf);
    }
    CHECK(st.code == 0, "steps: %s", st.msg);
    CHECK(sh.diag.mirror_full_evals == 20, "every step solved whole: %ld of 20", sh.diag.mirror_full_evals);
    CHECK(sh.diag.thermal_full_solves == 20 &&
              memcmp(sh.T_K, sf.T_K, sizeof(double) * (size_t)mh.grid.n) == 0,
          "every thermal step solved whole, bit for bit: %ld of 20", sh.diag.thermal_full_solves);
    CHECK(sh.diag.mirror_T_asym_K > CPD_MIRROR_T_TOL_K, "asymmetry seen: %g K", sh.diag.mirror_T_asym_K);
    CHECK(sh.theta_rad == sf.theta_rad && sh.omega_rad_s == sf.omega_rad_s &&
              sh.diag.tau_mag_Nm == sf.diag.tau_mag_Nm && sh.diag.F_mag_N[2] == sf.diag.F_mag_N[2] &&
              memcmp(sh.M_A_m, sf.M_A_m, sizeof(double) * 3 * (size_t)mh.grid.n) == 0,
          "the whole-bob result, bit for bit (tau %.17g vs %.17g)", sh.diag.tau_mag_Nm, sf.diag.tau_mag_Nm);
    printf("asymmetric T (1 mK at a south-pole node): %ld of 20 steps solved whole (thermal %ld), asymmetry "
           "%.3g K\n",
           sh.diag.mirror_full_evals, sh.diag.thermal_full_solves, sh.diag.mirror_T_asym_K);
    destroy_pair(&mh, &sh, &mf, &sf);
}

/* the magnet off the plane: detection says no, and forcing the half solve would be wrong */
static void test_broken_forced(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    cpd_model m;
    cpd_state s;
    if (!make(&sc, &m, &s))
        return;
    m.magnet.center_m[2] = 5e-3;
    double sign;
    CHECK(cpd_model_mirror_detect(&m, &sign) == 0, "off the plane: not symmetric");
    double F_full[3], tau_full;
    m.mirror = 0;
    cpd_state_init(&m, &s);
    cpd_step_magnetics(&m, &s, m.theta0_rad, s.T_K, F_full, &tau_full);
    /* the same step's magnetics forced onto the half: one cpd_step of each from init */
    cpd_state s2;
    cpd_state_create(&m, &s2);
    m.mirror = 1, m.mirror_sign = 1.0;
    cpd_step(&m, &s2);
    m.mirror = 0;
    cpd_state_init(&m, &s);
    cpd_step(&m, &s);
    printf("magnet 5 mm off the plane: whole-bob F_z = %.4g N; forced half: F_z = %.4g N, tau %.6g vs %.6g\n",
           s.diag.F_mag_N[2], s2.diag.F_mag_N[2], s2.diag.tau_mag_Nm, s.diag.tau_mag_Nm);
    CHECK(fabs(s.diag.F_mag_N[2]) > 1e-3 * hypot(s.diag.F_mag_N[0], s.diag.F_mag_N[1]),
          "off the plane there is a real F_z: %g", s.diag.F_mag_N[2]);
    CHECK(rel(s2.diag.tau_mag_Nm, s.diag.tau_mag_Nm, fabs(s.diag.tau_mag_Nm)) > 1e-6,
          "a forced half solve is wrong off the plane (tau %g vs %g)", s2.diag.tau_mag_Nm, s.diag.tau_mag_Nm);
    (void)tau_full;
    cpd_state_destroy(&s2);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
}

/* threads = 1 against nthreads for some steps; perturb: 1 mK at a south-pole node in both;
 * heun: the second magnetics of the step too; big: a mesh whose chunks are larger than the
 * smallest (17 697 nodes, more than 256 chunks of 64) */
static void compare_threads(const char *what, int mirror, int perturb, int nthreads, int heun, int big)
{
    cpd_scenario sc, sc2;
    cpd_scenario_defaults(&sc);
    sc.nr = 6, sc.ngamma = 9, sc.nphi = 16;
    if (big)
        sc.nr = 17, sc.ngamma = 25, sc.nphi = 48;
    if (heun)
        sc.scheme = CPD_SCHEME_HEUN;
    sc2 = sc;
    sc2.threads = nthreads;
    const int nsteps = big ? 20 : 200;
    cpd_model m1, m2;
    cpd_state s1, s2;
    if (!make(&sc, &m1, &s1))
        return;
    if (!make(&sc2, &m2, &s2)) {
        cpd_state_destroy(&s1), cpd_model_destroy(&m1);
        return;
    }
    m1.mirror = m2.mirror = mirror ? m1.mirror : 0;
    if (perturb) {
        const int k = cpd_grid_pole(&m1.grid, m1.grid.nr - 1, 1);
        s1.T_K[k] += 1e-3;
        s2.T_K[k] += 1e-3;
    }
    cpd_status st = cpd_ok();
    for (int i = 0; i < nsteps && !st.code; i++) {
        st = cpd_step(&m1, &s1);
        if (!st.code)
            st = cpd_step(&m2, &s2);
    }
    CHECK(st.code == 0, "%s: %s", what, st.msg);
    const size_t n = (size_t)m1.grid.n;
    CHECK(s1.theta_rad == s2.theta_rad && s1.omega_rad_s == s2.omega_rad_s &&
              memcmp(&s1.diag, &s2.diag, sizeof s1.diag) == 0 &&
              memcmp(s1.T_K, s2.T_K, sizeof(double) * n) == 0 &&
              memcmp(s1.M_A_m, s2.M_A_m, sizeof(double) * 3 * n) == 0,
          "%s: 1 and %d threads differ (theta %.17g vs %.17g)", what, nthreads, s1.theta_rad, s2.theta_rad);
    CHECK(!perturb || s2.diag.mirror_full_evals == (heun ? 2 : 1) * nsteps, "%s: %ld steps solved whole",
          what, s2.diag.mirror_full_evals);
    printf("%s: 1 vs %d threads bit-identical after %d steps (whole-bob evaluations %ld)\n", what, nthreads,
           nsteps, s2.diag.mirror_full_evals);
    cpd_state_destroy(&s1), cpd_model_destroy(&m1);
    cpd_state_destroy(&s2), cpd_model_destroy(&m2);
}

int main(void)
{
    test_detect();
    test_field_symmetry();
    test_runs();
    test_asymmetric_T();
    test_thermal_half();
    test_quarter_data_check();
    test_thermal_data_check();
    test_broken_forced();
    compare_threads("threads, mirror half", 1, 0, 2, 0, 0);
    compare_threads("threads, whole bob", 0, 0, 2, 0, 0);
    compare_threads("threads, asymmetric T", 1, 1, 2, 0, 0);
    compare_threads("threads, heun", 1, 0, 2, 1, 0);
    compare_threads("threads, heun, asymmetric T", 1, 1, 2, 1, 0);
    compare_threads("3 threads, mirror half", 1, 0, 3, 0, 0);
    compare_threads("4 threads, whole bob", 0, 0, 4, 0, 0);
    compare_threads("threads, 17x25x48 whole bob", 0, 0, 2, 0, 1);
    return check_exit("test_mirror");
}
