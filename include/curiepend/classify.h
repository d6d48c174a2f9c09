/* Long-time behaviour of a run from its last window (docs/map.md "Classification"):
 * sustained (a repeating swing pattern: amplitude, period, distinct swing maxima),
 * captured (at rest, held by the magnet), released (at rest, the magnet not holding it,
 * e.g. the whole bob above Tc), irregular (neither). Pure functions on sampled arrays:
 * no files, no model. */
#ifndef CURIEPEND_CLASSIFY_H
#define CURIEPEND_CLASSIFY_H

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    CPD_OUTCOME_SUSTAINED = 0,
    CPD_OUTCOME_CAPTURED = 1,
    CPD_OUTCOME_RELEASED = 2,
    CPD_OUTCOME_IRREGULAR = 3
} cpd_outcome;

#define CPD_CLASSIFY_MAX_PATTERN 12

typedef struct cpd_classify_settings {
    double rest_deg;         /* at rest: peak-to-peak theta over the rest span at most this */
    double rest_span_frac;   /* the rest span: this last fraction of the window */
    double turn_frac;        /* a turning point counts once theta moves back by this fraction of the
                               window's peak-to-peak range (and by at least rest_deg / 2) */
    double repeat_frac;      /* a pattern repeats when its maxima and minima agree within this fraction
                               of the range and its repeat times within this fraction of the period */
    int max_pattern;         /* most swing maxima per period looked for (<= CPD_CLASSIFY_MAX_PATTERN) */
    double capture_frac;     /* at rest and |tau_mag| >= this * m g L: captured, else released */
    double decay_limit_frac; /* decaying to rest: the geometric (Aitken) limit of the swing amplitude
                                is below this fraction of the last amplitude */
} cpd_classify_settings;

/* The documented defaults (docs/map.md). */
void cpd_classify_defaults(cpd_classify_settings *cs);

/* Check ranges (CPD_ERR_INPUT naming the setting). */
cpd_status cpd_classify_check(const cpd_classify_settings *cs);

/* A window of samples, oldest first, uniformly or not in t. */
typedef struct cpd_classify_input {
    const double *t_s;
    const double *theta_rad;
    const double *tau_mag_Nm; /* magnetic torque at each sample; NULL = no magnet */
    long n;
    double mgL_Nm; /* scale of the capture test */
} cpd_classify_input;

typedef struct cpd_classification {
    cpd_outcome outcome;
    double theta_min_deg, theta_max_deg; /* over the window */
    double amplitude_deg;                /* half the window's peak-to-peak range; at rest: of the rest span */
    double period_s;                     /* of the whole repeating pattern (sustained); NAN otherwise */
    int n_maxima;                        /* distinct swing maxima per period (sustained); 0 otherwise */
    double rest_deg;                     /* rest angle (captured/released); NAN otherwise */
    int settling;                        /* 1: at rest by extrapolation of a geometric decay */
    double decay_ratio;                  /* last swing amplitude ratio when settling; NAN otherwise */
    int n_turns;                         /* swing maxima found in the window */
    long cycle_i0, cycle_i1;             /* samples nearest the first and last maxima bounding whole
                                            periods (sustained); -1 otherwise */
    int n_cycles;                        /* periods between them */
} cpd_classification;

/* Classify the window (at least 3 samples). */
cpd_status cpd_classify_window(const cpd_classify_settings *cs, const cpd_classify_input *in,
                               cpd_classification *out);

/* "sustained", "captured", "released", "irregular". */
const char *cpd_outcome_name(cpd_outcome o);

#ifdef __cplusplus
}
#endif
#endif
