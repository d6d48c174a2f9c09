/* Scenario -> constant model (docs/model.md §1-§4): SI units, kelvin, derived geometry. */
#include "curiepend/model.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEG (M_PI / 180.0)
#define KELVIN 273.15

/* unit vector of the magnetization axis in the magnet frame (docs/model.md §8 magnet.direction) */
static void direction_vector(int direction, double v[3])
{
    v[0] = v[1] = v[2] = 0.0;
    v[direction / 2] = (direction % 2) ? -1.0 : 1.0;
}

static void bob_center(double L_m, double theta_rad, double c[3])
{
    c[0] = L_m * sin(theta_rad);
    c[1] = -L_m * cos(theta_rad);
    c[2] = 0.0;
}

static void place_magnet(const cpd_scenario *sc, double distance_m, cpd_magnet *mag)
{
    const double th_m = sc->angle_deg * DEG;
    const double center[3] = { distance_m * sin(th_m), -distance_m * cos(th_m), 0.0 };
    const double half[3] = { 0.5 * sc->size_x_m, 0.5 * sc->size_y_m, 0.5 * sc->size_z_m };
    double dir[3], J[3];
    direction_vector(sc->direction, dir);
    for (int i = 0; i < 3; i++)
        J[i] = sc->remanence_T * dir[i];
    cpd_magnet_field_init(center, sc->tilt_deg * DEG, half, J, mag);
}

cpd_status cpd_model_magnet_for_gap(const cpd_scenario *sc, double L_m, double R_m, double gap_m,
                                    cpd_magnet *mag, double *distance_m)
{
    /* docs/model.md §1: the magnet centre lies on the theta_m ray; its distance d is chosen
     * so that at theta = theta_m the bob surface is gap_m from the box. The distance
     * from the bob centre to the box grows monotonically with d once the bob centre is
     * outside the box, so bisection on d is exact to round-off. */
    double c[3];
    bob_center(L_m, sc->angle_deg * DEG, c);
    const double target = R_m + gap_m;
    const double diag =
        0.5 * sqrt(sc->size_x_m * sc->size_x_m + sc->size_y_m * sc->size_y_m + sc->size_z_m * sc->size_z_m);
    double lo = L_m, hi = L_m + target + diag + 1e-3;
    place_magnet(sc, hi, mag);
    if (!(cpd_magnet_field_distance(mag, c) >= target))
        return cpd_error(CPD_ERR_INPUT,
                         "magnet.gap_m = %g: cannot place the magnet (no distance along the "
                         "magnet.angle_deg ray gives this gap)",
                         gap_m);
    for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; it++) {
        const double mid = 0.5 * (lo + hi);
        place_magnet(sc, mid, mag);
        if (cpd_magnet_field_distance(mag, c) < target)
            lo = mid;
        else
            hi = mid;
    }
    place_magnet(sc, hi, mag);
    *distance_m = hi;
    return cpd_ok();
}

/* smallest clearance between the bob surface and the magnet over theta in [-pi, pi]:
 * a 0.05 deg scan refined by golden-section search around the best sample */
static void min_clearance(const cpd_magnet *mag, double L_m, double R_m, double *clear_m, double *theta_rad)
{
    const int n = 7200;
    double best = INFINITY, best_th = 0.0, c[3];
    for (int i = 0; i <= n; i++) {
        const double th = -M_PI + 2.0 * M_PI * i / n;
        bob_center(L_m, th, c);
        const double d = cpd_magnet_field_distance(mag, c) - R_m;
        if (d < best) {
            best = d;
            best_th = th;
        }
    }
    double a = best_th - 2.0 * M_PI / n, b = best_th + 2.0 * M_PI / n;
    const double gr = 0.5 * (sqrt(5.0) - 1.0);
    for (int it = 0; it < 80; it++) {
        const double x1 = b - gr * (b - a), x2 = a + gr * (b - a);
        double c1[3], c2[3];
        bob_center(L_m, x1, c1);
        bob_center(L_m, x2, c2);
        if (cpd_magnet_field_distance(mag, c1) < cpd_magnet_field_distance(mag, c2))
            b = x2;
        else
            a = x1;
    }
    const double th = 0.5 * (a + b);
    bob_center(L_m, th, c);
    const double d = cpd_magnet_field_distance(mag, c) - R_m;
    if (d < best) {
        best = d;
        best_th = th;
    }
    *clear_m = best;
    *theta_rad = best_th;
}

static void fill_mechanics(const cpd_scenario *sc, cpd_model *m)
{
    m->R_m = sc->radius_m;
    m->L_m = sc->rod_length_m + sc->radius_m;
    m->mass_kg = sc->mass_kg;
    /* docs/model.md §2: solid sphere on a massless rod, parallel axis */
    const double I_auto = sc->mass_kg * m->L_m * m->L_m + 0.4 * sc->mass_kg * m->R_m * m->R_m;
    m->pend.I_kg_m2 = isnan(sc->inertia_kg_m2) ? I_auto : sc->inertia_kg_m2;
    m->pend.c_kg_m2_s = sc->damping_kg_m2_s;
    m->pend.mgL_Nm = sc->mass_kg * sc->gravity_m_s2 * m->L_m;
    m->theta0_rad = sc->theta0_deg * DEG;
    m->omega0_rad_s = sc->locked ? 0.0 : sc->omega0_rad_s;
    m->locked = sc->locked;
    m->scheme = sc->scheme;
}

static void fill_thermal(const cpd_scenario *sc, cpd_model *m)
{
    m->density_kg_m3 = sc->density_kg_m3;
    m->rho_cp_J_m3K = sc->density_kg_m3 * sc->heat_capacity_J_kgK;
    m->k_W_mK = sc->conductivity_W_mK;
    m->T0_K = sc->T0_C + KELVIN;
    m->T_inf_K = sc->ambient_T_C + KELVIN;
    m->emissivity = sc->emissivity;
    /* docs/model.md §3: P spread uniformly over the whole surface */
    m->heater_present = sc->power_W > 0.0;
    m->q_heater_W_m2 = sc->power_W / (4.0 * M_PI * m->R_m * m->R_m);
    m->heater_min_rad = sc->theta_min_deg * DEG;
    m->heater_max_rad = sc->theta_max_deg * DEG;
}

static void fill_convection(const cpd_scenario *sc, cpd_model *m)
{
    const double D = 2.0 * m->R_m;
    m->conv_model = sc->conv_model;
    m->h_fixed_W_m2K = sc->h_W_m2K;
    m->Re_per_speed_s_m = sc->air_density_kg_m3 * D / sc->air_viscosity_Pa_s;
    m->k_air_per_D_W_m2K = sc->air_conductivity_W_mK / D;
    m->Pr = sc->air_viscosity_Pa_s * sc->air_heat_capacity_J_kgK / sc->air_conductivity_W_mK;
}

static void fill_solver(const cpd_scenario *sc, cpd_model *m)
{
    m->picard_max = sc->picard_max;
    m->picard_tol_K = sc->picard_tol_K;
    m->cg_rtol = sc->cg_rtol;
    m->cg_max_iter = CPD_THERMAL_CG_MAX_ITER;
    m->threads = sc->threads > 0 ? sc->threads : 1; /* auto: 1 unless the program decides (run.c) */
    m->field_cache_MiB = sc->field_cache_MiB;
}

static void fill_magnetics(const cpd_scenario *sc, cpd_model *m)
{
    m->law.Ms0_A_m = sc->Ms0_A_m;
    m->law.Tc_K = sc->Tc_C + KELVIN;
    m->law.beta = sc->beta;
    m->law.N_demag = sc->demag_factor;
    m->law.rtol = sc->tolerance;
    m->magnet_on = sc->remanence_T > 0.0;
}

/* The colour ranges of output.T_range/M_range = span or fixed. span (docs/model.md leaves
 * it open): the span of T0 and Tc widened by 5 % of their distance and by at least 0.5 K,
 * so a run that lives near the Curie point (the paper's case: 357.8 C start, Tc = 358 C)
 * shows tenths of a kelvin, and a heat-up from ambient shows the whole climb to Tc. |M|
 * never exceeds Ms, which is largest at the coldest temperature shown. */
static void fill_scene_ranges(const cpd_scenario *sc, cpd_model *m)
{
    double lo = sc->T_min_C, hi = sc->T_max_C;
    if (sc->T_range != CPD_RANGE_FIXED) {
        const double a = sc->T0_C < sc->Tc_C ? sc->T0_C : sc->Tc_C,
                     b = sc->T0_C < sc->Tc_C ? sc->Tc_C : sc->T0_C;
        const double pad = fmax(0.5, 0.05 * (b - a));
        lo = a - pad;
        hi = b + pad;
    }
    m->scene_T_range_C[0] = lo;
    m->scene_T_range_C[1] = hi;
    if (sc->M_range == CPD_RANGE_FIXED) {
        m->scene_M_range_A_m[0] = isnan(sc->M_min_A_m) ? 0.0 : sc->M_min_A_m;
        m->scene_M_range_A_m[1] = sc->M_max_A_m;
        return;
    }
    const double Mmax = cpd_magnetization_Ms(&m->law, lo + KELVIN);
    m->scene_M_range_A_m[0] = 0.0;
    m->scene_M_range_A_m[1] = Mmax > 0.0 ? Mmax : 1.0;
}

/* every node's image under z -> -z is mirror_of's node, to within 4 eps R */
static int grid_mirrored(const cpd_model *m)
{
    const double tol = 4.0 * 2.220446049250313e-16 * m->R_m, *p = m->grid.pos0_m;
    for (int i = 0; i < m->grid.n; i++) {
        const double *a = p + 3 * i, *b = p + 3 * m->mirror_of[i];
        if (!(fabs(a[0] - b[0]) <= tol && fabs(a[1] - b[1]) <= tol && fabs(a[2] + b[2]) <= tol))
            return 0;
    }
    return 1;
}

int cpd_model_mirror_detect(const cpd_model *m, double *sign)
{
    *sign = 0.0;
    const double *J = m->magnet.J_T;
    /* the magnet body is symmetric about its own centre and turns about z only
     * (magnet_field.h), so its field has the mirror symmetry when its centre is on the
     * plane and J is along or normal to it: B(Rp) = +-R B(p), R = diag(1, 1, -1) */
    if (!m->magnet_on || m->magnet.center_m[2] != 0.0 || !m->mirror_of)
        return 0;
    if (J[2] == 0.0)
        *sign = 1.0;
    else if (J[0] == 0.0 && J[1] == 0.0)
        *sign = -1.0;
    else
        return 0;
    if (!grid_mirrored(m))
        return *sign = 0.0, 0;
    return 1;
}

/* a surface node at material offset r0 is at c(theta) + Rz(theta) r0 with c = L (sin, -cos):
 * its distance from the pivot axis is |r0 + Rz(-theta) c| = |(x0, y0 - L)| at every theta */
static cpd_status convection_setup(cpd_model *m)
{
    const cpd_grid *g = &m->grid;
    const size_t ns = (size_t)(g->nsurf ? g->nsurf : 1);
    m->conv_dist_m = malloc(sizeof(double) * ns);
    m->conv_sqrt_dist = malloc(sizeof(double) * ns);
    m->conv_dist_p06 = malloc(sizeof(double) * ns);
    if (!m->conv_dist_m || !m->conv_sqrt_dist || !m->conv_dist_p06) {
        cpd_model_destroy(m);
        return cpd_error(CPD_ERR_RUNTIME, "out of memory for the surface distances (%d nodes)", g->nsurf);
    }
    for (int q = 0; q < g->nsurf; q++) {
        const double *p0 = g->pos0_m + 3 * (g->first_surface + q);
        const double d = hypot(p0[0], p0[1] - m->L_m);
        m->conv_dist_m[q] = d;
        m->conv_sqrt_dist[q] = sqrt(d);
        m->conv_dist_p06[q] = pow(d, 0.6);
    }
    return cpd_ok();
}

/* the half z >= 0: the centre, then per shell its north cap and the rings
 * j <= (ngamma - 1)/2 (the equator ring, if ngamma is odd, is its own mirror) */
static cpd_status mirror_setup(cpd_model *m)
{
    const cpd_grid *g = &m->grid;
    m->mirror_of = malloc(sizeof(int) * (size_t)g->n);
    m->mirror_node = malloc(sizeof(int) * (size_t)g->n);
    m->mirror_wV_m3 = malloc(sizeof(double) * (size_t)g->n);
    if (!m->mirror_of || !m->mirror_node || !m->mirror_wV_m3) {
        cpd_model_destroy(m);
        return cpd_error(CPD_ERR_RUNTIME, "out of memory for the mirror map (%d nodes)", g->n);
    }
    for (int i = 0; i < g->n; i++)
        m->mirror_of[i] = cpd_grid_z_image(g, i);
    const int jh = (g->ngamma - 1) / 2;
    int u = 0;
    m->mirror_node[u++] = 0;
    for (int i = 1; i < g->nr; i++) {
        const int lo = cpd_grid_pole(g, i, 0), hi = lo + 1 + jh * g->nphi;
        for (int k = lo; k < hi; k++)
            m->mirror_node[u++] = k;
    }
    m->mirror_nhalf = u;
    for (u = 0; u < m->mirror_nhalf; u++) {
        const int i = m->mirror_node[u];
        /* a node and its image carry the same force density up to R (docs/model.md §5) */
        m->mirror_wV_m3[u] = (m->mirror_of[i] == i ? 1.0 : 2.0) * g->volume_m3[i];
    }
    m->mirror = cpd_model_mirror_detect(m, &m->mirror_sign);
    /* uniform T0 and heater flux, h from |theta'| r_perp: the thermal problem has the
     * symmetry whenever the grid has (docs/model.md §5 "Mirror symmetry") */
    m->thermal_mirror = grid_mirrored(m);
    /* the rod lies along the material y axis, so the same holds for x -> -x (thermal.c
     * quarter_setup checks the grid; the step checks the data) */
    m->thermal_quarter = m->thermal_mirror;
    return cpd_ok();
}

cpd_status cpd_model_create(const cpd_scenario *sc, cpd_model *m)
{
    memset(m, 0, sizeof *m);
    cpd_status st = cpd_scenario_validate(sc);
    if (st.code)
        return st;
    m->sc = *sc;
    fill_mechanics(sc, m);
    fill_thermal(sc, m);
    fill_convection(sc, m);
    fill_solver(sc, m);
    fill_magnetics(sc, m);
    fill_scene_ranges(sc, m);
    m->dt_s = sc->dt_s;
    m->nsteps = lround(sc->t_end_s / sc->dt_s);

    st = cpd_model_magnet_for_gap(sc, m->L_m, m->R_m, sc->gap_m, &m->magnet, &m->magnet_distance_m);
    if (st.code)
        return st;
    min_clearance(&m->magnet, m->L_m, m->R_m, &m->min_clearance_m, &m->min_clearance_theta_rad);
    if (sc->locked) {
        double c[3];
        bob_center(m->L_m, m->theta0_rad, c);
        if (cpd_magnet_field_distance(&m->magnet, c) - m->R_m <= 0.0)
            return cpd_error(CPD_ERR_INPUT, "pendulum.theta0_deg = %g: the locked bob intersects the magnet",
                             sc->theta0_deg);
    } else if (m->min_clearance_m <= 0.0) {
        return cpd_error(
            CPD_ERR_INPUT,
            "magnet intersects the bob's path: at theta = %.2f deg the bob surface is %.3g m inside "
            "the magnet (magnet.gap_m = %g, magnet.angle_deg = %g, magnet.tilt_deg = %g, sizes %g x %g x "
            "%g m); increase magnet.gap_m or change the pose",
            m->min_clearance_theta_rad / DEG, -m->min_clearance_m, sc->gap_m, sc->angle_deg, sc->tilt_deg,
            sc->size_x_m, sc->size_y_m, sc->size_z_m);
    }
    st = cpd_grid_create(sc->nr, sc->ngamma, sc->nphi, m->R_m, &m->grid);
    if (st.code)
        return st;
    m->bob_volume_m3 = 4.0 / 3.0 * M_PI * m->R_m * m->R_m * m->R_m;
    if ((st = convection_setup(m)).code)
        return st;
    return mirror_setup(m);
}

void cpd_model_destroy(cpd_model *m)
{
    cpd_grid_destroy(&m->grid);
    free(m->mirror_of);
    free(m->mirror_node);
    free(m->mirror_wV_m3);
    free(m->conv_dist_m), free(m->conv_sqrt_dist), free(m->conv_dist_p06);
    m->mirror_of = m->mirror_node = NULL;
    m->mirror_wV_m3 = m->conv_dist_m = m->conv_sqrt_dist = m->conv_dist_p06 = NULL;
    m->mirror = 0;
    m->thermal_mirror = 0;
    m->thermal_quarter = 0;
}

void cpd_model_write_derived(const cpd_model *m, FILE *f)
{
    const double h0 = 2.0 * m->k_air_per_D_W_m2K; /* Nu = 2 at rest */
    fprintf(f, "\n[derived]\n");
    fprintf(f, "; computed from the keys above; skipped when this file is read back\n");
    fprintf(f, "L_m = %.17g\n", m->L_m);
    fprintf(f, "inertia_kg_m2 = %.17g\n", m->pend.I_kg_m2);
    fprintf(f, "magnet_center_x_m = %.17g\n", m->magnet.center_m[0]);
    fprintf(f, "magnet_center_y_m = %.17g\n", m->magnet.center_m[1]);
    fprintf(f, "magnet_center_z_m = %.17g\n", m->magnet.center_m[2]);
    fprintf(f, "magnet_distance_m = %.17g\n", m->magnet_distance_m);
    fprintf(f, "min_clearance_m = %.17g\n", m->min_clearance_m);
    fprintf(f, "min_clearance_theta_deg = %.6f\n", m->min_clearance_theta_rad / DEG);
    fprintf(f, "bob_volume_m3 = %.17g\n", m->bob_volume_m3);
    fprintf(f, "bob_mass_from_density_kg = %.17g\n", m->density_kg_m3 * m->bob_volume_m3);
    fprintf(f, "nodes = %d\n", m->grid.n);
    fprintf(f, "surface_nodes = %d\n", m->grid.nsurf);
    fprintf(f, "steps = %ld\n", m->nsteps);
    fprintf(f, "heater_flux_W_m2 = %.17g\n", m->q_heater_W_m2);
    fprintf(f, "prandtl = %.17g\n", m->Pr);
    fprintf(f, "h_at_rest_W_m2K = %.17g\n", h0);
    fprintf(f, "biot_at_rest = %.17g\n", h0 * m->R_m / m->k_W_mK);
    fprintf(f, "small_swing_period_s = %.17g\n", 2.0 * M_PI / sqrt(m->pend.mgL_Nm / m->pend.I_kg_m2));
    fprintf(f, "Ms_at_T0_A_m = %.17g\n", cpd_magnetization_Ms(&m->law, m->T0_K));
}

void cpd_model_node_positions(const cpd_model *m, double theta_rad, double *pos_m)
{
    cpd_model_node_positions_of(m, theta_rad, m->grid.n, NULL, pos_m);
}

void cpd_model_node_positions_of(const cpd_model *m, double theta_rad, int count, const int *node,
                                 double *pos_m)
{
    /* docs/model.md §1: a node at material offset r0 sits at c(theta) + Rz(theta) r0 */
    const double c = cos(theta_rad), s = sin(theta_rad);
    const double cx = m->L_m * s, cy = -m->L_m * c;
    const double *p0 = m->grid.pos0_m;
    for (int u = 0; u < count; u++) {
        const int i = node ? node[u] : u;
        cpd_model_position_xy(c, s, cx, cy, p0[3 * i], p0[3 * i + 1], &pos_m[3 * u], &pos_m[3 * u + 1]);
        pos_m[3 * u + 2] = p0[3 * i + 2];
    }
}

int cpd_model_heater_on(const cpd_model *m, double theta_rad)
{
    return m->heater_present && theta_rad >= m->heater_min_rad && theta_rad <= m->heater_max_rad;
}
