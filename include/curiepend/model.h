/* The constant model: the scenario compiled once (MuJoCo's mjSpec -> mjModel). Every
 * value the step, the solvers and the scene need is resolved here, converted to SI and
 * kelvin, with its one default applied (the key table in scenario.c): L, I, the magnet's
 * pose from the gap, the grid, the convection constants, the solver knobs, the colour
 * ranges. Data flows one way: scenario -> model (const) + state -> step -> observers.
 * The step and the scene never read m->sc; it is kept only to be written back out. */
#ifndef CURIEPEND_MODEL_H
#define CURIEPEND_MODEL_H

#include "curiepend/grid.h"
#include "curiepend/magnet_field.h"
#include "curiepend/magnetization.h"
#include "curiepend/pendulum.h"
#include "curiepend/scenario.h"
#include "curiepend/status.h"
#include "curiepend/thermal.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Largest solver.threads (the fork-join keeps per-part results in arrays of this size). */
#define CPD_THREADS_MAX 64

typedef struct cpd_model {
    cpd_scenario sc; /* the effective scenario, as the user gave it: only for writing it out */
    /* mechanics (docs/model.md §2) */
    double L_m;        /* pivot to bob centre, l + R */
    double R_m;        /* bob radius */
    cpd_pendulum pend; /* I, c, m g L */
    double mass_kg;
    double theta0_rad, omega0_rad_s;
    int locked;        /* theta held at theta0 (pendulum.locked) */
    cpd_scheme scheme; /* time.scheme (docs/model.md §5) */
    /* thermal (docs/model.md §3) */
    double density_kg_m3;
    double rho_cp_J_m3K, k_W_mK;
    double T0_K, T_inf_K, emissivity;
    int heater_present;   /* heater.power_W > 0 */
    double q_heater_W_m2; /* P / (4 pi R^2) */
    double heater_min_rad, heater_max_rad;
    /* convection (docs/model.md §3, eq:Nusselt, eq:Re_Pr) */
    cpd_conv_model conv_model;
    double h_fixed_W_m2K;     /* convection.model = fixed */
    double Re_per_speed_s_m;  /* rho_f D / mu_f: Reynolds number per m/s of speed */
    double k_air_per_D_W_m2K; /* k_inf / D: h = Nu * this */
    double Pr;                /* air Prandtl number */
    /* per surface node (nsurf): its distance from the pivot axis, which the rigid bob
     * keeps at every theta, and the powers of it eq:Nusselt takes (convection.c) */
    double *conv_dist_m, *conv_sqrt_dist, *conv_dist_p06;
    /* solvers */
    int picard_max;      /* radiation re-linearizations per step */
    double picard_tol_K; /* Picard stop */
    double cg_rtol;      /* relative residual of the thermal CG solve */
    int cg_max_iter;     /* CG iterations before the step fails (CPD_THERMAL_CG_MAX_ITER) */
    int threads;         /* 1 .. CPD_THREADS_MAX, the step's threads (solver.threads = 0, auto: 1) */
    double
        field_cache_MiB; /* the stepped state's interpolant of the field in theta (field_cache.h); 0: none */
    /* magnetics (docs/model.md §4, §6) */
    cpd_magnetization_law law;
    cpd_magnet magnet;        /* pose derived from the gap */
    int magnet_on;            /* remanence > 0 */
    double magnet_distance_m; /* pivot to magnet centre along the theta_m ray */
    double min_clearance_m;   /* smallest bob-surface to magnet distance over a full turn */
    double min_clearance_theta_rad;
    /* mirror symmetry about the plane of motion z = 0 (docs/model.md §5 "Mirror symmetry"):
     * mirror = 1 when cpd_model_mirror_detect found it; then cpd_step solves the field,
     * magnetization and force on the half z >= 0 and mirrors the rest */
    int mirror;
    double mirror_sign;   /* M at the mirror node = mirror_sign * diag(1, 1, -1) M */
    int *mirror_of;       /* mirror node of each node (n) */
    int *mirror_node;     /* the nodes of the half z >= 0, plane included, ascending (mirror_nhalf) */
    double *mirror_wV_m3; /* their volumes, doubled off the plane (mirror_nhalf) */
    int mirror_nhalf;     /* nodes in the half */
    int thermal_mirror;   /* 1: the thermal step may be solved on the half when its data are symmetric
                           * (every scenario's grid; cpd_thermal checks T_old and h each step) */
    int thermal_quarter;  /* 1: and on the quarter (x -> -x in the material frame too, docs/model.md §5) */
    /* time */
    double dt_s;
    long nsteps; /* round(t_end / dt) */
    /* grid */
    cpd_grid grid;
    double bob_volume_m3;
    /* the scene's colour ranges of output.T_range/M_range = span or fixed (resolved
     * here; run and frame ranges come from the data, cpd_scene_update) */
    double scene_T_range_C[2];
    double scene_M_range_A_m[2];
} cpd_model;

/* Derive the model; fails (CPD_ERR_INPUT) for impossible geometry, e.g. a magnet
 * that the bob would hit. The model owns its grid: free with cpd_model_destroy. */
cpd_status cpd_model_create(const cpd_scenario *sc, cpd_model *m);
void cpd_model_destroy(cpd_model *m);

/* Magnet centre distance along the theta_m ray for a given gap (closest point of the
 * box to the bob's surface at theta = theta_m equals gap). */
cpd_status cpd_model_magnet_for_gap(const cpd_scenario *sc, double L_m, double R_m, double gap_m,
                                    cpd_magnet *mag, double *distance_m);

/* Write the [derived] section (docs/model.md §8). */
void cpd_model_write_derived(const cpd_model *m, FILE *f);

/* x, y of c(theta) + Rz(theta) r0 for a material offset (x0, y0), with c = cos theta,
 * s = sin theta and (cx, cy) = c(theta) = L (s, -c) (docs/model.md §1): the one formula,
 * so every caller gets the same bits. */
static inline void cpd_model_position_xy(double c, double s, double cx, double cy, double x0, double y0,
                                         double *x, double *y)
{
    *x = cx + c * x0 - s * y0;
    *y = cy + s * x0 + c * y0;
}

/* Node positions in the global frame at angle theta: c(theta) + Rz(theta) r0 (pos_m: 3n). */
void cpd_model_node_positions(const cpd_model *m, double theta_rad, double *pos_m);
/* The same for the count nodes node[0..count) into pos_m (3 count), the same bits. */
void cpd_model_node_positions_of(const cpd_model *m, double theta_rad, int count, const int *node,
                                 double *pos_m);

/* 1 if the model is mirror-symmetric about z = 0 (docs/model.md §5 "Mirror symmetry"): the
 * magnet on, centred on the plane, J in the plane (sign +1) or normal to it (sign -1), and
 * every node's mirror image a node of the grid to within 4 eps R. The thermal part has the
 * symmetry in every scenario. Sets *sign. */
int cpd_model_mirror_detect(const cpd_model *m, double *sign);

/* 1 if the heater is on at theta (power > 0 and theta inside the heated window). */
int cpd_model_heater_on(const cpd_model *m, double theta_rad);

#ifdef __cplusplus
}
#endif
#endif
