/* The CSV trace of a run: one row per output step, SI or the unit in every column
 * name, written atomically (the file appears complete at trace_csv_close). */
#ifndef CURIEPEND_TRACE_CSV_H
#define CURIEPEND_TRACE_CSV_H

#include "curiepend/atomic_file.h"
#include "curiepend/model.h"
#include "curiepend/state.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpdio_trace {
    cpdio_afile file;
    long rows;
} cpdio_trace;

/* The header line (without newline). */
const char *cpdio_trace_header(void);

cpd_status cpdio_trace_open(cpdio_trace *t, const char *path);
/* One row for the current state. */
cpd_status cpdio_trace_row(cpdio_trace *t, const cpd_model *m, const cpd_state *s);
/* Make the file appear (commit), or drop it (abort). */
cpd_status cpdio_trace_close(cpdio_trace *t);
void cpdio_trace_abort(cpdio_trace *t);

#ifdef __cplusplus
}
#endif
#endif
