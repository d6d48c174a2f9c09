/* A GL-free snapshot of what one frame shows (the MuJoCo mjvScene idea): the core
 * fills it from (model, state); the renderer only reads it. Owns its arrays, so the
 * renderer never sees live simulation state.
 *
 * Frames: global frame of docs/model.md §1 (x right, y up, z toward the viewer, pivot at
 * the origin). Surface fields are given on the bob's material (gamma, phi) grid; the
 * renderer rotates them with the bob by theta about z.
 */
#ifndef CURIEPEND_SCENE_H
#define CURIEPEND_SCENE_H

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Frame sizes the renderer draws and the scenario accepts (output.width_px, height_px). */
#define CPD_FRAME_WIDTH_MIN_PX 64
#define CPD_FRAME_HEIGHT_MIN_PX 36
#define CPD_FRAME_SIDE_MAX_PX 8192
/* Isotherms a frame may draw besides the Curie point's (output.isotherms_C). */
#define CPD_ISOTHERMS_MAX 8

typedef struct cpd_scene {
    /* geometry [m, rad], global frame */
    double theta_rad; /* pendulum angle (bob material frame = Rz(theta)) */
    double L_m;       /* pivot to bob centre */
    double bob_radius_m;
    double bob_center_m[3];
    double magnet_center_m[3];
    double magnet_half_m[3]; /* half sizes, magnet frame */
    double magnet_tilt_rad;  /* rotation of the magnet body about +z */
    double magnet_dir[3];    /* unit magnetization direction, magnet frame (0 if off) */
    int magnet_on;
    double heater_min_rad, heater_max_rad; /* heated angular window of theta */
    int heater_on;                         /* heater currently on */
    int heater_present;                    /* heater power > 0 */

    /* surface fields on the material grid: rows j = 0..ngamma-1 (gamma_j = j*pi/(ngamma-1),
     * row 0 = north pole gamma=0 on +z, rows 0 and ngamma-1 constant), columns
     * k = 0..nphi-1 (phi_k = 2*pi*k/nphi, from material +x toward +y). */
    int ngamma, nphi;
    float *surface_T_C;   /* (ngamma*nphi) */
    float *surface_M_A_m; /* |M| (ngamma*nphi) */

    /* slice through the plane of motion (material z = 0): rows i = 0..nr-1
     * (r_i = i*R/(nr-1), row 0 = the centre), columns k as above */
    int nr;
    float *slice_T_C;   /* (nr*nphi) */
    float *slice_M_A_m; /* (nr*nphi) */

    /* the whole nodal field, for the slices through any plane (output.cutaway):
     * index (i*ngamma + j)*nphi + k, shell i (r_i as above, i = 0 the centre), row j
     * and column k as for the surface; the centre and the pole rows are repeated over
     * their columns (and the centre over its rows), so every (i, j, k) has a value */
    float *volume_T_C;   /* (nr*ngamma*nphi) */
    float *volume_M_A_m; /* (nr*ngamma*nphi) */

    /* colour ranges of this frame (output.T_range, M_range: cpd_scene_update) */
    float T_range_C[2];
    float M_range_A_m[2];
    /* the strip chart's theta axis before padding [deg]: the run's extremes (given with
     * cpd_scene_set_run_ranges), else the extremes of the history so far */
    float theta_range_deg[2];
    /* the run's extremes for the ranges = run, set by the caller before the first update
     * (run_set = 0: not known; the ranges fall back to span) */
    int run_set;
    double run_T_C[2], run_M_A_m[2], run_theta_deg[2];

    double Tc_C; /* Curie temperature: the isotherm where the bob demagnetizes */

    /* heads-up values */
    double t_s, t_end_s;
    double omega_rad_s;
    double T_min_C, T_max_C, T_mean_C;
    double tau_mag_Nm;

    /* theta(t) history so far, for the strip chart (owned, grows) */
    int nhist, hist_cap;
    float *hist_t_s;
    float *hist_theta_deg;
} cpd_scene;

/* Colour-range floors [K], [A/m]: a range narrower than this (a uniform bob) is widened
 * about its middle to this width (an |M| range not below 0), so a range is never empty. */
#define CPD_SCENE_T_SPAN_MIN_K 0.1
#define CPD_SCENE_M_SPAN_MIN_A_M 1.0

/* Free the arrays (safe on a zeroed scene). */
void cpd_scene_destroy(cpd_scene *s);

/* dst = a deep copy of src (dst's arrays reused, dst zeroed or a scene): what a frame
 * drawn on another thread reads while the caller updates src. A new array in cpd_scene
 * must be added there. On failure dst is destroyed. */
cpd_status cpd_scene_copy(const cpd_scene *src, cpd_scene *dst);

/* Fill a scene snapshot from (model, state): copies the fields, appends to the history,
 * allocates on first use (free with cpd_scene_destroy). */
struct cpd_model;
struct cpd_state;
cpd_status cpd_scene_update(const struct cpd_model *m, const struct cpd_state *s, cpd_scene *scn);

/* The run's extremes of T [K] and |M| [A/m] over every node of every snapshot, and of
 * theta [rad] over the snapshots (the run archive's ranges, curiepend/archive.h), for the
 * ranges = run; call before the first cpd_scene_update of the frames. */
void cpd_scene_set_run_ranges(cpd_scene *scn, const double T_K[2], const double Mabs_A_m[2],
                              const double theta_rad[2]);

/* [lo, hi] widened about its middle to at least min_span (not below 0 when nonneg),
 * as float: the colour-range rule of cpd_scene_update, exposed for the tests. */
void cpd_scene_fit_range(double lo, double hi, double min_span, int nonneg, float out[2]);

#ifdef __cplusplus
}
#endif
#endif
