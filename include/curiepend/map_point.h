/* One point of a design-space map (docs/map.md): a full coupled run of a scenario to
 * time.t_end_s (no frames), observed step by step (the energy ledger, temperatures,
 * heater, Reynolds number over the last window), then classified. GL-free and
 * file-free: the map command stores and distributes the results. */
#ifndef CURIEPEND_MAP_POINT_H
#define CURIEPEND_MAP_POINT_H

#include <signal.h>

#include "curiepend/classify.h"
#include "curiepend/scenario.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpd_map_settings {
    double window_s; /* the classified window; NAN = max(t_end / 4, 2 s), never beyond t_end */
    cpd_classify_settings classify;
} cpd_map_settings;

typedef struct cpd_map_result {
    cpd_classification cls;
    double window_s; /* as used */
    /* over the window */
    double T_mean_C, T_min_C, T_max_C; /* time mean of the volume mean; extremes of any node */
    double heater_duty;                /* fraction of the window's steps with the heater on */
    double Re_max;
    /* per cycle over the whole periods of a sustained pattern; NAN otherwise */
    double Q_in_J, Q_lost_J;  /* heat absorbed from the heater; convected + radiated */
    double W_mag_J, W_damp_J; /* work by the magnetic torque; dissipated by damping */
    double dE_mech_J;         /* change of mechanical energy */
    double closure_J;         /* dE_mech - (W_mag - W_damp) */
    double efficiency;        /* W_mag / Q_in */
    double carnot;            /* 1 - T_ambient / T_mean (kelvin) */
    long steps;               /* steps computed */
    int interrupted;          /* *stop was raised: the result is incomplete */
} cpd_map_result;

void cpd_map_settings_defaults(cpd_map_settings *ms);

/* The window a scenario of duration t_end_s gets. */
double cpd_map_window_s(const cpd_map_settings *ms, double t_end_s);

/* Run and classify one point. stop (may be NULL) is polled every step; when raised the
 * run ends with out->interrupted = 1 and an ok status. Errors: the model's (bad input,
 * CPD_ERR_INPUT) or the step's (CPD_ERR_RUNTIME, e.g. Re beyond the correlation). */
cpd_status cpd_map_point_run(const cpd_scenario *sc, const cpd_map_settings *ms,
                             const volatile sig_atomic_t *stop, cpd_map_result *out);

#ifdef __cplusplus
}
#endif
#endif
