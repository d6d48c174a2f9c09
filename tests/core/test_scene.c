/* cpd_scene_update (grid -> scene snapshot, docs/model.md §1 frames, scene.h layout):
 * temperatures and |M| set to known linear functions of the material position are read
 * back at the (gamma_j, phi_k) and (r_i, phi_k) the scene header documents, computed
 * here from those angles (not from the grid's index helpers); pole rows, the slice
 * for odd and even ngamma, the colour ranges (auto and explicit), geometry and the
 * history. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "curiepend/scene.h"
#include "curiepend/state.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#define KELVIN 273.15

/* the fields: T = 300 K + 40 x/R + 25 y/R + 10 z/R, |M| = 2e5 + 5e4 (x - 2z)/R */
static double T_at(double x, double y, double z, double R)
{
    return 300.0 + 40.0 * x / R + 25.0 * y / R + 10.0 * z / R;
}
static double M_at(double x, double y, double z, double R)
{
    (void)y;
    return 2e5 + 5e4 * (x - 2.0 * z) / R;
}

static int make(cpd_scenario *sc, cpd_model *m, cpd_state *s)
{
    cpd_status st = cpd_model_create(sc, m);
    if (!st.code)
        st = cpd_state_create_static(m, s);
    CHECK(st.code == 0, "model/state: %s", st.msg);
    return st.code == 0;
}

static void set_fields(const cpd_model *m, cpd_state *s)
{
    const double R = m->R_m;
    for (int i = 0; i < m->grid.n; i++) {
        const double *p = m->grid.pos0_m + 3 * i;
        s->T_K[i] = T_at(p[0], p[1], p[2], R);
        s->Mabs_A_m[i] = M_at(p[0], p[1], p[2], R);
    }
}

static void check_fields(int ngamma)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.nr = 4, sc.ngamma = ngamma, sc.nphi = 10;
    cpd_model m;
    cpd_state s;
    if (!make(&sc, &m, &s))
        return;
    set_fields(&m, &s);
    s.theta_rad = 0.4, s.t_s = 1.25;
    cpd_scene scn;
    memset(&scn, 0, sizeof scn);
    cpd_status st = cpd_scene_update(&m, &s, &scn);
    CHECK(st.code == 0, "update: %s", st.msg);
    CHECK(scn.ngamma == ngamma && scn.nphi == 10 && scn.nr == 4, "sizes %d %d %d", scn.ngamma, scn.nphi,
          scn.nr);
    const double R = m.R_m;
    double worst_s = 0.0, worst_sl = 0.0, worst_m = 0.0;
    for (int j = 0; j < ngamma && !st.code; j++)
        for (int k = 0; k < 10; k++) {
            /* row j at gamma_j = j pi/(ngamma-1) from +z, column k at phi_k = 2 pi k/nphi */
            const double g = j * M_PI / (ngamma - 1), ph = 2.0 * M_PI * k / 10;
            double x = R * sin(g) * cos(ph), y = R * sin(g) * sin(ph), z = R * cos(g);
            if (j == 0 || j == ngamma - 1)
                x = y = 0.0; /* the pole rows hold the one pole node */
            const double T = T_at(x, y, z, R) - KELVIN, M = M_at(x, y, z, R);
            worst_s = fmax(worst_s, fabs(scn.surface_T_C[j * 10 + k] - T));
            worst_m = fmax(worst_m, fabs(scn.surface_M_A_m[j * 10 + k] - M) / M);
        }
    /* pole rows are exactly the pole values (+z north: 310 K, -z south: 290 K) */
    CHECK(fabs(scn.surface_T_C[0] - (310.0 - KELVIN)) < 1e-4 &&
              fabs(scn.surface_T_C[(ngamma - 1) * 10 + 7] - (290.0 - KELVIN)) < 1e-4,
          "pole rows: %g %g C", scn.surface_T_C[0], scn.surface_T_C[(ngamma - 1) * 10 + 7]);
    for (int i = 0; i < 4 && !st.code; i++)
        for (int k = 0; k < 10; k++) {
            /* slice row i at r_i = i R/(nr-1) in the plane z = 0; with ngamma even the
             * two rings next to it are averaged: z cancels, x, y carry sin(gamma) */
            const double r = i * R / 3.0, ph = 2.0 * M_PI * k / 10;
            const double sg = ngamma % 2 ? 1.0 : sin((ngamma / 2) * M_PI / (ngamma - 1));
            const double x = i ? r * sg * cos(ph) : 0.0, y = i ? r * sg * sin(ph) : 0.0;
            const double T = T_at(x, y, 0.0, R) - KELVIN, M = M_at(x, y, 0.0, R);
            worst_sl = fmax(worst_sl, fabs(scn.slice_T_C[i * 10 + k] - T));
            worst_m = fmax(worst_m, fabs(scn.slice_M_A_m[i * 10 + k] - M) / M);
        }
    /* the volume: shell i, row j, column k at (r_i, gamma_j, phi_k); the centre and the
     * pole nodes repeated over their columns (and the centre over its rows) */
    double worst_v = 0.0;
    for (int i = 0; i < 4 && !st.code; i++)
        for (int j = 0; j < ngamma; j++)
            for (int k = 0; k < 10; k++) {
                const double r = i * R / 3.0, g = j * M_PI / (ngamma - 1), ph = 2.0 * M_PI * k / 10;
                const int axis = i == 0 || j == 0 || j == ngamma - 1;
                const double x = axis ? 0.0 : r * sin(g) * cos(ph), y = axis ? 0.0 : r * sin(g) * sin(ph);
                const double z = i == 0 ? 0.0 : r * cos(g);
                const size_t o = ((size_t)i * ngamma + j) * 10 + k;
                worst_v = fmax(worst_v, fabs(scn.volume_T_C[o] - (T_at(x, y, z, R) - KELVIN)));
                worst_m = fmax(worst_m, fabs(scn.volume_M_A_m[o] - M_at(x, y, z, R)) / M_at(x, y, z, R));
            }
    CHECK(worst_v < 1e-4, "volume T at (r_i, gamma_j, phi_k): %g K", worst_v);
    CHECK(scn.Tc_C == sc.Tc_C, "Tc %.17g C (scenario %.17g)", scn.Tc_C, sc.Tc_C);
    printf("ngamma %d: surface T off by %.2e K, slice T by %.2e K, volume T by %.2e K, |M| by %.2e relative "
           "(float storage)\n",
           ngamma, worst_s, worst_sl, worst_v, worst_m);
    CHECK(worst_s < 1e-4, "surface T at (gamma_j, phi_k): %g K", worst_s);
    CHECK(worst_sl < 1e-4, "slice T at (r_i, phi_k): %g K", worst_sl);
    CHECK(worst_m < 1e-6, "|M| on surface and slice: %g", worst_m);
    /* geometry and heads-up values */
    const double L = sc.rod_length_m + sc.radius_m;
    CHECK(scn.bob_center_m[0] == L * sin(0.4) && scn.bob_center_m[1] == -L * cos(0.4), "bob centre");
    CHECK(scn.theta_rad == 0.4 && scn.t_s == 1.25 && scn.t_end_s == sc.t_end_s, "theta, t, t_end");
    CHECK(scn.magnet_on == 1 && scn.heater_present == 1 && scn.magnet_dir[1] == 1.0, "magnet +y, heater");
    /* history: one row per update */
    s.theta_rad = -0.2, s.t_s = 1.5;
    st = cpd_scene_update(&m, &s, &scn);
    CHECK(st.code == 0 && scn.nhist == 2, "history rows %d", scn.nhist);
    CHECK(scn.nhist == 2 && scn.hist_t_s[1] == 1.5f &&
              fabs(scn.hist_theta_deg[1] + 0.2 * 180.0 / M_PI) < 1e-5,
          "history row 2");
    cpd_scene_destroy(&scn);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
}

static void check_ranges(double Tmin_C, double Tmax_C, double Mmax, double want_lo, double want_hi,
                         double want_M, const char *what)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.nr = 3, sc.ngamma = 5, sc.nphi = 6;
    sc.T_min_C = Tmin_C, sc.T_max_C = Tmax_C, sc.M_max_A_m = Mmax;
    sc.T_range = isnan(Tmin_C) ? CPD_RANGE_SPAN : CPD_RANGE_FIXED;
    sc.M_range = isnan(Mmax) ? CPD_RANGE_SPAN : CPD_RANGE_FIXED;
    sc.power_W = 0.0;
    cpd_model m;
    cpd_state s;
    if (!make(&sc, &m, &s))
        return;
    cpd_scene scn;
    memset(&scn, 0, sizeof scn);
    const cpd_status st = cpd_scene_update(&m, &s, &scn);
    CHECK(st.code == 0, "update: %s", st.msg);
    CHECK(fabs(scn.T_range_C[0] - want_lo) < 1e-4 && fabs(scn.T_range_C[1] - want_hi) < 1e-4,
          "%s: T range [%g, %g], want [%g, %g]", what, scn.T_range_C[0], scn.T_range_C[1], want_lo, want_hi);
    CHECK(scn.M_range_A_m[0] == 0.0f && fabs(scn.M_range_A_m[1] - want_M) < 1e-6 * want_M,
          "%s: |M| range [0, %g], want %g", what, scn.M_range_A_m[1], want_M);
    CHECK(scn.heater_present == 0, "power 0: no heater drawn");
    cpd_scene_destroy(&scn);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
}

static void test_ranges(void)
{
    /* auto: T0 = 357.8, Tc = 358 C; pad max(0.5, 5 % of 0.2) = 0.5 -> [357.3, 358.5];
     * |M| up to Ms(357.3 C) = 5.1e5 (1 - 630.45/631.15)^0.36 */
    const double Ms = 5.1e5 * pow(1.0 - (357.3 + KELVIN) / (358.0 + KELVIN), 0.36);
    check_ranges(NAN, NAN, NAN, 357.3, 358.5, Ms, "auto");
    check_ranges(20.0, 380.0, 4e5, 20.0, 380.0, 4e5, "explicit");
    /* explicit T range, auto |M|: Ms at the low end, 20 C */
    check_ranges(20.0, 380.0, NAN, 20.0, 380.0, 5.1e5 * pow(1.0 - (20.0 + KELVIN) / (358.0 + KELVIN), 0.36),
                 "explicit T, auto M");
    /* low end above Tc: Ms = 0 there, so the range falls back to [0, 1] A/m */
    check_ranges(360.0, 400.0, NAN, 360.0, 400.0, 1.0, "above Tc");
}

/* output.T_range/M_range = frame and run: the ends are exactly the extreme nodes' values
 * (as the scene converts them), so no shown value lies outside and the extremes map to
 * the first and last colour; a uniform bob gets the documented minimum width */
static void test_range_modes(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.nr = 4, sc.ngamma = 7, sc.nphi = 10;
    sc.T_range = CPD_RANGE_FRAME, sc.M_range = CPD_RANGE_FRAME;
    cpd_model m;
    cpd_state s;
    if (!make(&sc, &m, &s))
        return;
    set_fields(&m, &s);
    cpd_state_summarize(&m, &s);
    double T[2] = { INFINITY, -INFINITY }, M[2] = { INFINITY, -INFINITY };
    for (int i = 0; i < m.grid.n; i++) {
        T[0] = fmin(T[0], s.T_K[i]), T[1] = fmax(T[1], s.T_K[i]);
        M[0] = fmin(M[0], s.Mabs_A_m[i]), M[1] = fmax(M[1], s.Mabs_A_m[i]);
    }
    cpd_scene scn;
    memset(&scn, 0, sizeof scn);
    cpd_status st = cpd_scene_update(&m, &s, &scn);
    CHECK(st.code == 0, "update: %s", st.msg);
    CHECK(scn.T_range_C[0] == (float)(T[0] - KELVIN) && scn.T_range_C[1] == (float)(T[1] - KELVIN),
          "frame: T range [%.9g, %.9g], want the node extremes [%.9g, %.9g]", scn.T_range_C[0],
          scn.T_range_C[1], T[0] - KELVIN, T[1] - KELVIN);
    CHECK(scn.M_range_A_m[0] == (float)M[0] && scn.M_range_A_m[1] == (float)M[1],
          "frame: |M| range [%.9g, %.9g], want [%.9g, %.9g]", scn.M_range_A_m[0], scn.M_range_A_m[1], M[0],
          M[1]);
    int inside = 1;
    for (int i = 0; i < scn.ngamma * scn.nphi; i++)
        inside &= scn.surface_T_C[i] >= scn.T_range_C[0] && scn.surface_T_C[i] <= scn.T_range_C[1];
    CHECK(inside, "frame: every surface value inside the range");
    /* run: the caller's extremes, whatever this state holds */
    m.sc.T_range = m.sc.M_range = CPD_RANGE_RUN;
    const double rT[2] = { 290.0, 420.0 }, rM[2] = { 0.0, 4e5 }, rth[2] = { -0.1, 0.5 };
    cpd_scene_set_run_ranges(&scn, rT, rM, rth);
    st = cpd_scene_update(&m, &s, &scn);
    CHECK(scn.T_range_C[0] == (float)(290.0 - KELVIN) && scn.T_range_C[1] == (float)(420.0 - KELVIN) &&
              scn.M_range_A_m[0] == 0.0f && scn.M_range_A_m[1] == 4e5f,
          "run: ranges [%g, %g] C, [%g, %g] A/m", scn.T_range_C[0], scn.T_range_C[1], scn.M_range_A_m[0],
          scn.M_range_A_m[1]);
    CHECK(fabs(scn.theta_range_deg[0] + 0.1 * 180.0 / M_PI) < 1e-5 &&
              fabs(scn.theta_range_deg[1] - 0.5 * 180.0 / M_PI) < 1e-5,
          "run: theta axis [%g, %g] deg", scn.theta_range_deg[0], scn.theta_range_deg[1]);
    cpd_scene_destroy(&scn);
    /* uniform: widened about the value; |M| = 0 stays at 0 and up */
    float r[2];
    cpd_scene_fit_range(357.8, 357.8, CPD_SCENE_T_SPAN_MIN_K, 0, r);
    CHECK(fabs(r[0] - 357.75) < 1e-4 && fabs(r[1] - 357.85) < 1e-4, "uniform T: [%.6g, %.6g]", r[0], r[1]);
    cpd_scene_fit_range(0.0, 0.0, CPD_SCENE_M_SPAN_MIN_A_M, 1, r);
    CHECK(r[0] == 0.0f && r[1] == (float)CPD_SCENE_M_SPAN_MIN_A_M, "|M| = 0: [%g, %g]", r[0], r[1]);
    cpd_scene_fit_range(1.0, 5.0, CPD_SCENE_T_SPAN_MIN_K, 0, r);
    CHECK(r[0] == 1.0f && r[1] == 5.0f, "a wide range is kept: [%g, %g]", r[0], r[1]);
    /* the history's theta extremes without a run range */
    cpd_scene h;
    memset(&h, 0, sizeof h);
    const double th[3] = { 0.2, -0.3, 0.1 };
    for (int k = 0; k < 3; k++) {
        s.theta_rad = th[k];
        cpd_scene_update(&m, &s, &h);
    }
    CHECK(h.theta_range_deg[0] == (float)(-0.3 * 180.0 / M_PI) &&
              h.theta_range_deg[1] == (float)(0.2 * 180.0 / M_PI),
          "history theta axis [%g, %g]", h.theta_range_deg[0], h.theta_range_deg[1]);
    cpd_scene_destroy(&h);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
}

/* a and b hold the same values and arrays of the same contents, not the same memory */
static int same_scene(const cpd_scene *a, const cpd_scene *b)
{
    const size_t ns = (size_t)a->ngamma * a->nphi, nsl = (size_t)a->nr * a->nphi;
    const float *fa[8] = { a->surface_T_C, a->surface_M_A_m, a->slice_T_C, a->slice_M_A_m,
                           a->volume_T_C,  a->volume_M_A_m,  a->hist_t_s,  a->hist_theta_deg };
    const float *fb[8] = { b->surface_T_C, b->surface_M_A_m, b->slice_T_C, b->slice_M_A_m,
                           b->volume_T_C,  b->volume_M_A_m,  b->hist_t_s,  b->hist_theta_deg };
    const size_t n[8] = { ns, ns, nsl, nsl, ns * a->nr, ns * a->nr, (size_t)a->nhist, (size_t)a->nhist };
    int ok = a->nhist == b->nhist && a->ngamma == b->ngamma && a->nphi == b->nphi && a->nr == b->nr &&
             a->theta_rad == b->theta_rad && a->t_s == b->t_s && a->run_set == b->run_set &&
             memcmp(a->T_range_C, b->T_range_C, sizeof a->T_range_C) == 0 &&
             memcmp(a->theta_range_deg, b->theta_range_deg, sizeof a->theta_range_deg) == 0 &&
             memcmp(a->bob_center_m, b->bob_center_m, sizeof a->bob_center_m) == 0;
    for (int i = 0; i < 8; i++)
        ok = ok && fa[i] != fb[i] && memcmp(fa[i], fb[i], sizeof(float) * n[i]) == 0;
    return ok;
}

/* cpd_scene_copy: a deep copy (the frame writer draws copies on its threads) */
static void test_copy(void)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.nr = 4, sc.ngamma = 7, sc.nphi = 10;
    cpd_model m;
    cpd_state s;
    if (!make(&sc, &m, &s))
        return;
    set_fields(&m, &s);
    cpd_state_summarize(&m, &s);
    cpd_scene a, b, c;
    memset(&a, 0, sizeof a), memset(&b, 0, sizeof b), memset(&c, 0, sizeof c);
    cpd_status st = cpd_scene_copy(&a, &b);
    CHECK(!st.code && !b.surface_T_C && !b.hist_t_s, "copy of an empty scene: %s", st.msg);
    for (int k = 0; k < 3; k++) {
        s.theta_rad = 0.1 * k, s.t_s = 0.5 * k;
        cpd_scene_update(&m, &s, &a);
    }
    st = cpd_scene_copy(&a, &b);
    CHECK(!st.code && same_scene(&a, &b), "copy differs: %s", st.msg);
    /* the source goes on; the copy keeps what it was given */
    const float t_before = b.hist_t_s[2], T_before = b.surface_T_C[15];
    s.T_K[cpd_grid_ring(&m.grid, m.grid.nr - 1, 1, 5)] += 10.0;
    s.t_s = 9.0;
    cpd_scene_update(&m, &s, &a);
    CHECK(b.nhist == 3 && b.hist_t_s[2] == t_before && b.surface_T_C[15] == T_before && a.nhist == 4 &&
              a.surface_T_C[15] != T_before,
          "the copy changed with its source: nhist %d T %g", b.nhist, b.surface_T_C[15]);
    /* into a scene that holds another one, and grown by an update of its own */
    st = cpd_scene_copy(&a, &b);
    CHECK(!st.code && same_scene(&a, &b), "second copy differs: %s", st.msg);
    for (int k = 0; k < 1100; k++) /* past the copy's capacity */
        cpd_scene_update(&m, &s, &b), cpd_scene_update(&m, &s, &a);
    CHECK(same_scene(&a, &b), "the copy updated as its source differs (nhist %d, %d)", a.nhist, b.nhist);
    st = cpd_scene_copy(&b, &c);
    CHECK(!st.code && same_scene(&b, &c), "copy of a copy differs: %s", st.msg);
    cpd_scene_destroy(&a), cpd_scene_destroy(&b), cpd_scene_destroy(&c);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
}

int main(void)
{
    test_range_modes();
    test_copy();
    check_fields(13); /* odd: the slice is the equator ring */
    check_fields(8);  /* even: the mean of the two rings beside the plane */
    test_ranges();
    return check_exit("test_scene");
}
