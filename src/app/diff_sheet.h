/* The contact sheet of `curiepend diff --out DIR`: DIR/index.png, one row per frame
 * among the worst (most differing pixels), baseline | candidate | diff thumbnails under
 * column headings, each row labelled with the file's name and metric. */
#ifndef CPD_DIFF_SHEET_H
#define CPD_DIFF_SHEET_H

#include "diff_folder.h"

#define CPD_DIFF_SHEET_ROWS 6
#define CPD_DIFF_SHEET_THUMB_PX 320 /* thumbnail width */

/* Writes path (a PNG) when at least one frame differs in pixels; *rows = the rows drawn
 * (0: nothing written). names[] gets the item index of each row. font_path: the labels'
 * TrueType/OpenType font. */
cpd_status cpd_diff_sheet_write(const char *path, const cpd_diff_config *cfg, const cpd_diff_run *run,
                                const char *font_path, int *rows, int names[CPD_DIFF_SHEET_ROWS]);

#endif
