/* Scenarios (docs/model.md §8): INI files, built-in defaults = the paper's case,
 * `--set section.key=value` overrides. Every value is checked; unknown sections and
 * keys, duplicate keys and malformed lines are errors that name the file and line
 * (or the --set), the key, the value and what is allowed.
 *
 * Units are in the names. Angles in degrees and temperatures in °C here, as the
 * user writes them; the model (model.h) converts to SI and kelvin.
 */
#ifndef CURIEPEND_SCENARIO_H
#define CURIEPEND_SCENARIO_H

#include <stdio.h>

#include "curiepend/scene.h"
#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { CPD_CONV_LOCAL = 0, CPD_CONV_CENTER = 1, CPD_CONV_FIXED = 2 } cpd_conv_model;
typedef enum { CPD_SCHEME_PAPER = 0, CPD_SCHEME_HEUN = 1 } cpd_scheme;
typedef enum { CPD_LAYOUT_SPLIT = 0, CPD_LAYOUT_TEMPERATURE = 1, CPD_LAYOUT_MAGNETIZATION = 2 } cpd_layout;
/* How a colour range is chosen (output.T_range, output.M_range; README "Frames"):
 * run = the extremes over every snapshot of the run (frames drawn from the archive
 * after the simulation), frame = each frame's own extremes, span = from the scenario
 * (T0 and Tc; |M| up to Ms at the low end), fixed = output.T_min_C/T_max_C,
 * output.M_min_A_m/M_max_A_m. */
typedef enum {
    CPD_RANGE_RUN = 0,
    CPD_RANGE_FRAME = 1,
    CPD_RANGE_SPAN = 2,
    CPD_RANGE_FIXED = 3
} cpd_range_mode;
/* output.cutaway: the inset shows the bob's surface or a slice through its centre, in
 * the bob's material axes (docs/model.md §1; README "Slices"): xy the plane of motion,
 * xz the plane across the rod, yz the plane along the rod */
typedef enum { CPD_CUTAWAY_NONE = 0, CPD_CUTAWAY_XY = 1, CPD_CUTAWAY_XZ = 2, CPD_CUTAWAY_YZ = 3 } cpd_cutaway;

/* a short list of temperatures (output.isotherms_C) [degC] */
typedef struct cpd_levels {
    int n;                       /* 0..CPD_ISOTHERMS_MAX */
    double C[CPD_ISOTHERMS_MAX]; /* the levels, as given (distinct) */
} cpd_levels;

/* Room for a text value (output.video) and its terminating NUL; kept below the 64-byte
 * value buffers of the writer and the error messages. */
#define CPD_SCENARIO_TEXT_MAX 48

typedef struct cpd_scenario {
    /* [pendulum] */
    double rod_length_m;
    double mass_kg;
    double damping_kg_m2_s;
    double inertia_kg_m2; /* NAN = auto: m L^2 + 2/5 m R^2 */
    double gravity_m_s2;
    double theta0_deg;
    double omega0_rad_s;
    int locked; /* hold theta at theta0, omega = 0 */
    /* [bob] */
    double radius_m;
    double density_kg_m3;
    double heat_capacity_J_kgK;
    double conductivity_W_mK;
    double emissivity;
    double T0_C;
    /* [magnetization] */
    double Tc_C;
    double beta;
    double Ms0_A_m;
    double demag_factor;
    double tolerance; /* relative tolerance of the self-consistent |M| solve */
    /* [magnet] */
    double size_x_m, size_y_m, size_z_m;
    double remanence_T; /* 0 turns the magnet off */
    int direction;      /* 0..5 = +x -x +y -y +z -z (magnet frame) */
    double angle_deg;   /* theta_m */
    double tilt_deg;    /* psi */
    double gap_m;
    /* [heater] */
    double power_W;
    double theta_min_deg, theta_max_deg;
    /* [convection] */
    cpd_conv_model conv_model;
    double h_W_m2K; /* NAN unless set; required for fixed */
    /* [ambient] */
    double ambient_T_C;
    /* [air] */
    double air_density_kg_m3;
    double air_viscosity_Pa_s;
    double air_heat_capacity_J_kgK;
    double air_conductivity_W_mK;
    /* [time] */
    double dt_s;
    double t_end_s;
    cpd_scheme
        scheme; /* paper: torque at theta_n held (docs/model.md §5); heun: trapezoid of theta_n and predicted theta_{n+1} */
    /* [mesh] */
    int nr, ngamma, nphi;
    /* [solver] */
    int picard_max; /* radiation re-linearizations per step */
    double picard_tol_K;
    double cg_rtol;
    int threads; /* threads for the step, 0 = auto (decided by the program: run.c) */
    double field_cache_MiB; /* memory of the field's interpolant in theta; 0 = the exact kernel (docs/model.md §6) */
    /* [output] */
    int trace_every; /* write a trace row every N steps */
    double fps;      /* frames per simulated second */
    int width_px, height_px;
    int png_level; /* zlib level 0..9 */
    cpd_layout layout;
    cpd_cutaway cutaway;               /* the inset shows the surface or a slice */
    cpd_levels isotherms_C;            /* isotherms drawn besides Tc's [degC] */
    int archive;                       /* write DIR/run.h5 (curiepend/archive.h) */
    int frames;                        /* write the PNG frames */
    char video[CPD_SCENARIO_TEXT_MAX]; /* "" = none, else a file name in the run folder (.mp4/.webm) */
    int video_crf;                     /* constant rate factor of the video encoder */
    cpd_range_mode T_range;            /* how the temperature colour range is chosen */
    double T_min_C, T_max_C;           /* T_range = fixed: the temperature colour range */
    cpd_range_mode M_range;            /* how the |M| colour range is chosen */
    double M_min_A_m, M_max_A_m;       /* M_range = fixed: the |M| range; M_min NAN = 0 */
    /* [limits] */
    int memory_MiB; /* refuse a run whose memory estimate is above this; 0 = auto (half the RAM) */
} cpd_scenario;

/* The built-in defaults: the paper's case (Tables 1-2, docs/model.md §8). */
void cpd_scenario_defaults(cpd_scenario *sc);

/* Output-only section of a written scenario ([derived]); loaders skip it. */
#define CPD_SCENARIO_DERIVED_SECTION "derived"

/* Key-level access for file loaders (the INI loader lives in the io library,
 * curiepend/scenario_ini.h): the key table stays here, in one place.
 * cpd_scenario_key_index: index of section.key, or -1 with a did-you-mean `why`.
 * cpd_scenario_key_apply: parse and range-check a value into sc; 0 with `why`
 * on error (sc unchanged then). cpd_scenario_key_text: "section.key = value". */
int cpd_scenario_key_count(void);
int cpd_scenario_key_index(const char *section, const char *key, char *why, size_t n);
int cpd_scenario_key_is_mesh(int index);
int cpd_scenario_key_apply(cpd_scenario *sc, int index, const char *value, char *why, size_t n);
void cpd_scenario_key_text(const cpd_scenario *sc, int index, char *buf, size_t n);
/* The extremes a numeric key accepts (closed: the values nearest an open bound); 0 for
 * bool, enum and string keys. Every range keeps the model's solvers finite (tests/core
 * test_scenario_ranges.c steps at each extreme). */
int cpd_scenario_key_limits(int index, double *lo, double *hi);
int cpd_scenario_mesh_ok(const cpd_scenario *sc, char *why, size_t n);
void cpd_scenario_suggest_key(char *buf, size_t n, const char *section, const char *key);

/* Apply one "section.key=value" override; `origin` names it in errors (e.g. "--set").
 * Checks the value alone (type, range); combinations are left to cpd_scenario_validate,
 * to be called once after the last override. */
cpd_status cpd_scenario_set(cpd_scenario *sc, const char *assignment, const char *origin);

/* Check ranges and consistency (heater window order, fixed convection needs h,
 * mesh size, finite values...). Geometric checks that need the derived model
 * (magnet intersecting the bob) are done by cpd_model_create. */
cpd_status cpd_scenario_validate(const cpd_scenario *sc);

/* Write the scenario as INI (every key, values round-trip exactly). */
int cpd_scenario_write(const cpd_scenario *sc, FILE *f);

/* Names for enums (for writing and messages). */
const char *cpd_direction_name(int direction);
const char *cpd_conv_model_name(cpd_conv_model m);
const char *cpd_layout_name(cpd_layout l);
const char *cpd_range_mode_name(cpd_range_mode r);
const char *cpd_cutaway_name(cpd_cutaway c);

#ifdef __cplusplus
}
#endif
#endif
