/* Numeric tolerances for comparing runs (trace columns, archive datasets): a default
 * relative/absolute pair and per-name overrides ("theta_deg=1e-9"). Two values match
 * when |a - b| <= atol + rtol * max(|a|, |b|); rtol = atol = 0 is exact equality.
 * NaN matches NaN, and an infinity matches the same infinity. */
#ifndef CURIEPEND_TOLERANCE_H
#define CURIEPEND_TOLERANCE_H

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CPDIO_TOL_MAX_RULES 64

typedef struct cpdio_tol_rule {
    char name[64]; /* a column or dataset name */
    double rtol, atol;
} cpdio_tol_rule;

typedef struct cpdio_tolerances {
    double rtol, atol; /* for names without a rule (default 0, 0: exact) */
    int nrules;
    cpdio_tol_rule rules[CPDIO_TOL_MAX_RULES];
} cpdio_tolerances;

/* Add or replace a rule from "NAME=RTOL" or "NAME=RTOL:ATOL" (finite, >= 0). */
cpd_status cpdio_tol_add_rule(cpdio_tolerances *t, const char *spec);

/* The pair that applies to name (its rule, else the default). */
void cpdio_tol_for(const cpdio_tolerances *t, const char *name, double *rtol, double *atol);

/* 1 when a and b match within rtol/atol (see above). */
int cpdio_tol_close(double a, double b, double rtol, double atol);

#ifdef __cplusplus
}
#endif
#endif
