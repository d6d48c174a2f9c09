/* `curiepend diff` on run folders: files paired by relative path between one or more
 * baselines and a candidate, each compared by kind (PNG frames by decoded pixels,
 * CSV column by column, run.h5 dataset by dataset, scenario.ini key by key,
 * run_info.ini `complete`, other files by bytes), in parallel over files, results in sorted path order. */
#ifndef CPD_DIFF_FOLDER_H
#define CPD_DIFF_FOLDER_H

#include "curiepend/archive_compare.h"
#include "curiepend/csv_compare.h"
#include "curiepend/image_diff.h"
#include "curiepend/ini_compare.h"
#include "curiepend/status.h"
#include "curiepend/tolerance.h"

#define CPD_DIFF_MAX_BASELINES 8
#define CPD_DIFF_MAX_EXCLUDES 16

typedef enum {
    CPD_DK_FRAME,
    CPD_DK_CSV,
    CPD_DK_SCENARIO,
    CPD_DK_RUN_INFO,
    CPD_DK_ARCHIVE,
    CPD_DK_BYTES
} cpd_diff_kind;
typedef enum { CPD_DR_SAME, CPD_DR_DIFFER, CPD_DR_MISSING, CPD_DR_ERROR } cpd_diff_result;

typedef struct cpd_diff_config {
    const char *baselines[CPD_DIFF_MAX_BASELINES];
    int nbaselines;
    const char *candidate;
    cpdio_diff_opts image;                       /* frames */
    long long max_pixels;                        /* decoded-image cap (0 = default) */
    cpdio_tolerances tol;                        /* CSV columns (and archive datasets) */
    int threads;                                 /* 0 = one per online CPU */
    const char *out_dir;                         /* diff images and index.png, or NULL */
    const char *excludes[CPD_DIFF_MAX_EXCLUDES]; /* --exclude patterns (fnmatch) */
    int nexcludes;
} cpd_diff_config;

typedef struct cpd_diff_item {
    char rel[1024];
    cpd_diff_kind kind;
    cpd_diff_result result;
    int baseline;      /* index into baselines of the one compared (-1 none) */
    int where;         /* MISSING: 1 only in the baseline(s), 2 only in the candidate */
    char summary[600]; /* the metric (or the error) in one line */
    double seconds;
    /* frames */
    int w, h, bytes_same;
    cpdio_diff_result img;
    /* CSV */
    cpdio_csv_result csv;
    /* scenario.ini (heap; NULL otherwise) */
    cpdio_ini_scenario_diff *ini;
    /* *.h5 (heap; NULL otherwise) */
    cpdio_archive_diff *h5;
    /* run_info.ini */
    char complete_a[32], complete_b[32];
} cpd_diff_item;

typedef struct cpd_diff_run {
    cpd_diff_item *items;
    int n;
    int ncompared, ndiffer, nmissing, nerrors;
    int threads;
    double wall_s;
} cpd_diff_run;

/* Compare; fills run (free with cpd_diff_run_free). An error status only for a
 * problem with the folders themselves (unreadable baseline, ...); per-file problems
 * are items with CPD_DR_ERROR. */
cpd_status cpd_diff_folders(const cpd_diff_config *cfg, cpd_diff_run *run);
void cpd_diff_run_free(cpd_diff_run *run);

const char *cpd_diff_kind_name(cpd_diff_kind k);
const char *cpd_diff_result_name(cpd_diff_result r);

#endif
