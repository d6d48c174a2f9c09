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
    /* rows since the last cpdio_trace_take_pending, kept when mirror is set (the run
     * archive stores them with each snapshot) */
    int mirror;
    char *pending;
    size_t pending_len, pending_cap;
} cpdio_trace;

/* The header line (without newline). */
const char *cpdio_trace_header(void);

cpd_status cpdio_trace_open(cpdio_trace *t, const char *path);
/* Open and write the header followed by earlier rows (text as written by
 * cpdio_trace_row, len bytes; counted into rows), e.g. a resumed run's trace. */
cpd_status cpdio_trace_open_with(cpdio_trace *t, const char *path, const char *rows_text, size_t len);
/* The rows written since the previous call (mirror must be set); the text stays valid
 * until the next row. */
void cpdio_trace_take_pending(cpdio_trace *t, const char **text, size_t *len);
/* One row for the current state. */
cpd_status cpdio_trace_row(cpdio_trace *t, const cpd_model *m, const cpd_state *s);
/* Make the file appear (commit), or drop it (abort). */
cpd_status cpdio_trace_close(cpdio_trace *t);
void cpdio_trace_abort(cpdio_trace *t);

#ifdef __cplusplus
}
#endif
#endif
