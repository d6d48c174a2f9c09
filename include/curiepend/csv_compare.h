/* Column-by-column comparison of two numeric CSV files with a header line (a run's
 * trace.csv, sweep tables), within the tolerances of curiepend/tolerance.h. Columns
 * are paired by name; a changed header (names, order, count) is a difference. */
#ifndef CURIEPEND_CSV_COMPARE_H
#define CURIEPEND_CSV_COMPARE_H

#include <stddef.h>

#include "curiepend/status.h"
#include "curiepend/tolerance.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpdio_csv_column {
    char name[64];
    int where; /* 0 in both files, 1 only in the baseline (a), 2 only in the candidate (b) */
    double rtol, atol;
    long differing;   /* rows outside the tolerance */
    long first_row;   /* first such row, 1-based data row (0 = none) */
    long worst_row;   /* row of the largest |a - b| (0 = all equal) */
    double worst_abs; /* largest |a - b| (INFINITY for a non-number or NaN against a number) */
    double worst_rel; /* |a - b| / max(|a|, |b|) at worst_row */
    double worst_a, worst_b;
} cpdio_csv_column;

typedef struct cpdio_csv_result {
    int header_same;
    long rows_a, rows_b; /* data rows */
    int ncols;
    cpdio_csv_column *cols; /* ncols, baseline order, then candidate-only columns */
    int match;              /* 1: same header, same row count, every column within tolerance */
} cpdio_csv_result;

/* Compare baseline a with candidate b. Errors: unreadable file (RUNTIME), no header or
 * more than 512 columns (INPUT), each naming the file. Free r with cpdio_csv_result_free. */
cpd_status cpdio_csv_compare(const char *a, const char *b, const cpdio_tolerances *t, cpdio_csv_result *r);
/* The same for two texts in memory (len bytes each, need not be NUL-terminated);
 * name_a/name_b stand for them in messages. */
cpd_status cpdio_csv_compare_mem(const char *name_a, const char *a, size_t len_a, const char *name_b,
                                 const char *b, size_t len_b, const cpdio_tolerances *t, cpdio_csv_result *r);
void cpdio_csv_result_free(cpdio_csv_result *r);

#ifdef __cplusplus
}
#endif
#endif
