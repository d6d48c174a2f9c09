/* Comparing the INI files of two run folders: scenario.ini key by key after parsing
 * (comments, spacing, order and the [derived] section do not matter), and single
 * values of run_info.ini (only `complete` is compared by `curiepend diff`). */
#ifndef CURIEPEND_INI_COMPARE_H
#define CURIEPEND_INI_COMPARE_H

#include <stddef.h>

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CPDIO_INI_MAX_CHANGES 16

typedef struct cpdio_ini_change {
    char key[96];        /* section.key */
    char a[160], b[160]; /* the values as the scenario writer prints them */
} cpdio_ini_change;

typedef struct cpdio_ini_scenario_diff {
    int nkeys;    /* keys compared (every key of the table) */
    int nchanged; /* keys whose values differ */
    int nstored;  /* the first min(nchanged, CPDIO_INI_MAX_CHANGES) are in changes[] */
    cpdio_ini_change changes[CPDIO_INI_MAX_CHANGES];
} cpdio_ini_scenario_diff;

/* Load both over the built-in defaults (cpdio_scenario_load) and compare every key.
 * A file that does not load is an error naming it (FILE:LINE, key). */
cpd_status cpdio_ini_compare_scenario(const char *a, const char *b, cpdio_ini_scenario_diff *r);

/* The value of `key` in `[section]` of a simple INI file ("" when absent). */
cpd_status cpdio_ini_value(const char *path, const char *section, const char *key, char *value, size_t n);

#ifdef __cplusplus
}
#endif
#endif
