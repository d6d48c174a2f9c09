/* Reading columns of a CSV trace (trace.csv of a run, or any comma-separated file with
 * a header line): what `plot` draws. Every data row must have the header's field count
 * and a finite number in each wanted column; errors name FILE:LINE and quote at most
 * a short, escaped excerpt of the bad input (never raw bytes). */
#ifndef CURIEPEND_TRACE_READ_H
#define CURIEPEND_TRACE_READ_H

#include <stddef.h>

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CPDIO_TRACE_READ_MAX_NAMES 8  /* wanted columns besides t_s */
#define CPDIO_TRACE_READ_MAX_COLS 256 /* fields in the header */

typedef struct cpdio_trace_columns {
    int nwant;                                 /* 1 + nnames: t_s first */
    int want[CPDIO_TRACE_READ_MAX_NAMES + 1];  /* header index of each */
    double *v[CPDIO_TRACE_READ_MAX_NAMES + 1]; /* n values each */
    long n, cap;
} cpdio_trace_columns;

/* t_s and the named columns of the file at path (at least 2 data rows). On failure
 * the columns are freed and zeroed. */
cpd_status cpdio_trace_read(const char *path, const char *const *names, int nnames, cpdio_trace_columns *out);

/* The same from memory; `name` stands for the file in messages. */
cpd_status cpdio_trace_read_mem(const char *data, size_t len, const char *name, const char *const *names,
                                int nnames, cpdio_trace_columns *out);

void cpdio_trace_columns_free(cpdio_trace_columns *c);

/* Split line in place at commas (the trace never quotes), after cutting it at the
 * first CR or LF; fields gets the first cap field starts. Returns the field count,
 * which may exceed cap. */
int cpdio_split_commas(char *line, char **fields, int cap);

/* At most max_chars of s (len bytes) for a message: printable ASCII as is, any other
 * byte as \xNN, "..." when cut. out gets at most 4 * max_chars + 4 bytes. */
void cpdio_excerpt(char *out, size_t n, const char *s, size_t len, size_t max_chars);

#ifdef __cplusplus
}
#endif
#endif
