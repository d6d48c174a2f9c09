/* Dataset-by-dataset comparison of two HDF5 files, made for run archives (run.h5,
 * curiepend/archive.h; layout in README "The run archive"): every object of either
 * file is paired by path. Numeric datasets (the fields T_K, M_A_m, theta_rad, ... and
 * the grid) are compared value by value within the tolerances of curiepend/tolerance.h
 * (a rule names the path, "snapshots/T_K", or the dataset, "T_K"); text datasets
 * (/scenario_ini) and every attribute (format, format_version, units, ...) exactly;
 * the archived trace (/trace/csv, /trace/end) as the CSV it is, with the trace's
 * column names and tolerances, and as rows per snapshot. A different shape, type or an
 * object on one side only is a difference. The root attribute `program` (the name
 * and version that wrote the file) is reported, not compared: a new build must be
 * able to match an old baseline. */
#ifndef CURIEPEND_ARCHIVE_COMPARE_H
#define CURIEPEND_ARCHIVE_COMPARE_H

#include "curiepend/status.h"
#include "curiepend/tolerance.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CPDIO_AC_MAX_RANK 4

typedef enum {
    CPDIO_AC_NUMBERS,   /* integer or float dataset */
    CPDIO_AC_TEXT,      /* fixed-length string dataset */
    CPDIO_AC_TRACE,     /* /trace/csv or /trace/end */
    CPDIO_AC_GROUP,     /* a group (present on one side only, or a dataset on the other) */
    CPDIO_AC_ATTRIBUTE, /* "path@name", "@name" for the root */
    CPDIO_AC_OTHER      /* another type class: compared as bytes */
} cpdio_ac_kind;

typedef struct cpdio_ac_entry {
    char name[160]; /* path without the leading '/', e.g. "snapshots/T_K", "@format_version" */
    cpdio_ac_kind kind;
    int where;  /* 0 in both files, 1 only in the baseline (a), 2 only in the candidate (b) */
    int differ; /* 1: outside tolerance, other shape or type, or on one side only */
    int rank_a, rank_b;
    long long dims_a[CPDIO_AC_MAX_RANK], dims_b[CPDIO_AC_MAX_RANK];
    int shape_same;
    double rtol, atol;
    long long values;    /* values compared (the common leading rows when only axis 0 differs) */
    long long differing; /* values outside the tolerance */
    long long first[CPDIO_AC_MAX_RANK]; /* index of the first of them */
    long long worst[CPDIO_AC_MAX_RANK]; /* index of the largest |a - b| */
    double worst_abs, worst_rel, worst_a, worst_b;
    char note[400]; /* what differs, in words (text, attributes, trace, type, shape) */
} cpdio_ac_entry;

typedef struct cpdio_archive_diff {
    int n, cap;
    cpdio_ac_entry *e; /* n entries, sorted by name */
    int ndiffer;
    int match;                           /* 1 when no entry differs */
    char program_a[128], program_b[128]; /* the root attribute `program`, "" when absent */
} cpdio_archive_diff;

/* Compare baseline a with candidate b. Errors (CPD_ERR_INPUT, naming the file and,
 * where it applies, the dataset): not an HDF5 file, truncated, a checksum that fails
 * (the archive's chunks carry Fletcher-32), unreadable objects; CPD_ERR_RUNTIME for
 * a file that cannot be opened at all or out of memory. Free r with
 * cpdio_archive_diff_free (also after an error). */
cpd_status cpdio_archive_compare(const char *a, const char *b, const cpdio_tolerances *t,
                                 cpdio_archive_diff *r);
void cpdio_archive_diff_free(cpdio_archive_diff *r);

/* 1 when comparisons may run in several threads at once (the HDF5 library was built
 * thread-safe, as Debian's is); otherwise the caller runs them one at a time. */
int cpdio_archive_compare_threadsafe(void);

#ifdef __cplusplus
}
#endif
#endif
