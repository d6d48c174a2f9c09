#ifndef CURIEPEND_SCENARIO_INI_H
#define CURIEPEND_SCENARIO_INI_H
/* Reading scenario INI files (io library; libinih). */
#include "curiepend/scenario.h"
#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Read an INI file over sc (defaults should be set first). A [derived] section is
 * skipped. Errors name FILE:LINE, the key, the value and what is allowed; sc is
 * unchanged on error. Does not validate cross-key consistency: call
 * cpd_scenario_validate. */
cpd_status cpdio_scenario_load(cpd_scenario *sc, const char *path);

#ifdef __cplusplus
}
#endif
#endif
