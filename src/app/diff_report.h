/* The results of `curiepend diff` on folders, for people (one line per differing file
 * and a summary line on stdout) and for machines (a JSON report with every comparison
 * and its numbers; a JUnit XML file with one test case per file). */
#ifndef CPD_DIFF_REPORT_H
#define CPD_DIFF_REPORT_H

#include <stdio.h>

#include "diff_folder.h"

/* the per-file lines (differing, missing, error; all with verbose) and the summary */
void cpd_diff_print(FILE *f, const cpd_diff_config *cfg, const cpd_diff_run *run, int verbose);

/* written atomically; sheet = the contact sheet's path or NULL */
cpd_status cpd_diff_write_json(const char *path, const cpd_diff_config *cfg, const cpd_diff_run *run,
                               const char *sheet);
cpd_status cpd_diff_write_junit(const char *path, const cpd_diff_config *cfg, const cpd_diff_run *run);

#endif
