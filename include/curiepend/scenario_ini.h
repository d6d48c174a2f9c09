#ifndef CURIEPEND_SCENARIO_INI_H
#define CURIEPEND_SCENARIO_INI_H
/* Reading scenario INI files (io library; libinih). */
#include <stddef.h>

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

/* The same for a scenario held in memory (len bytes of text); path names it in errors. */
cpd_status cpdio_scenario_load_text(cpd_scenario *sc, const char *path, const char *text, size_t len);

#ifdef __cplusplus
}
#endif
#endif
