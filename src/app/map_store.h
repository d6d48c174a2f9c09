/* The folder of a map (docs/map.md "Files"): DIR/map.ini (what the map is), one file
 * per finished point DIR/points/NNNNNNN.row (its map.csv row and its wall time, written
 * atomically as the point completes), and, once every point is there, DIR/map.csv and
 * DIR/map_wall.csv. A shard K/N keeps the same layout in DIR/shard-K-of-N/. */
#ifndef CPD_MAP_STORE_H
#define CPD_MAP_STORE_H

#include <stdio.h>

#include "curiepend/map_grid.h"
#include "curiepend/map_point.h"

/* the columns of map.csv after the point number and the varied keys */
enum {
    MAP_COL_OUTCOME,
    MAP_COL_THETA_MIN,
    MAP_COL_THETA_MAX,
    MAP_COL_AMPLITUDE,
    MAP_COL_PERIOD,
    MAP_COL_NMAXIMA,
    MAP_COL_REST,
    MAP_COL_SETTLING,
    MAP_COL_T_MEAN,
    MAP_COL_T_MIN,
    MAP_COL_T_MAX,
    MAP_COL_DUTY,
    MAP_COL_RE_MAX,
    MAP_COL_CYCLES,
    MAP_COL_Q_IN,
    MAP_COL_Q_LOST,
    MAP_COL_W_MAG,
    MAP_COL_W_DAMP,
    MAP_COL_DE_MECH,
    MAP_COL_CLOSURE,
    MAP_COL_EFFICIENCY,
    MAP_COL_CARNOT,
    MAP_COL_WINDOW,
    MAP_COL_ERROR,
    MAP_NCOLS
};

#define MAP_ROW_MAX 4096

/* The header line of map.csv (with '\n'). */
void map_csv_header(const cpd_map_grid *g, FILE *f);

/* Point p's row (no '\n'): its inputs, outcome and figures; error != NULL marks a
 * point that has none: outcome `kind` ("failed": the run failed; "invalid": its values
 * do not fit together), the message in the last column. */
void map_row_format(const cpd_map_grid *g, long p, const cpd_map_result *r, const char *kind, const char *error,
                    char *buf, size_t n);

/* Column `col` (MAP_COL_*) of a row as text (copied into buf); 0 when absent. */
int map_row_field(const char *row, int naxes, int col, char *buf, size_t n);

/* map.ini's text for the map (and, when shard_n > 0, the shard's section). */
cpd_status map_ini_text(const cpd_map_grid *g, const cpd_scenario *base, const cpd_map_settings *ms,
                        double settle_s, int shard_k, int shard_n, char **text);

/* Prepare DIR: create it and DIR/points, write map.ini, or when one is already there
 * check that it is the same map (resume) - else CPD_ERR_INPUT naming the first
 * differing line. */
cpd_status map_store_open(const char *dir, const char *ini_text);

/* DIR/points/NNNNNNN.row for point p. */
void map_point_path(const char *dir, long p, char *buf, size_t n);

/* Store point p atomically. */
cpd_status map_store_point(const char *dir, long p, const char *row, double wall_s);

/* Read a stored point: 1 when present and whole (row and wall time), 0 when absent. */
int map_load_point(const char *dir, long p, char *row, size_t n, double *wall_s);

/* What the figure needs of each point (arrays of npoints, filled by map_write_csv). */
typedef struct map_figures {
    double *amplitude_deg, *period_s, *efficiency;
    int *outcome; /* cpd_outcome, -1 for a failed point, -2 for an invalid one */
} map_figures;

cpd_status map_figures_alloc(long npoints, map_figures *f);
void map_figures_free(map_figures *f);

/* Write DIR/map.csv and DIR/map_wall.csv atomically from the stored points, in grid
 * order; point p is read from src[p]. Fails (CPD_ERR_RUNTIME) naming the first missing
 * point. fig may be NULL. */
cpd_status map_write_csv(const char *dir, const cpd_map_grid *g, const char *const *src, map_figures *fig);

#endif
