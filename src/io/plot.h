/* Line charts rasterized on the CPU (no GL): white background, light grid, numeric
 * ticks at 1/2/5 x 10^k steps, antialiased 2 px lines in the Okabe-Ito colour-blind-safe
 * palette, a legend, dashed reference lines, text with FreeType (DejaVu Sans). Panels
 * stack vertically and share the x axis (the paper's Fig. 4 a/b). The same figure gives
 * the same pixels; nothing is kept between calls.
 *
 * Text may carry subscripts as "_{...}" ("L_{gap} = 1 cm", "τ_{z} (N·m)"). Private to
 * the program and the tests. */
#ifndef CPD_PLOT_H
#define CPD_PLOT_H

#include <stdint.h>

#include "curiepend/status.h"

#define CPDIO_PLOT_MAX_PANELS 6
#define CPDIO_PLOT_MAX_SERIES 8
#define CPDIO_PLOT_MAX_REFS 4
#define CPDIO_PLOT_FONT_DEFAULT "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"

/* point markers (maps: one shape per outcome) */
enum {
    CPDIO_MARK_NONE = 0,
    CPDIO_MARK_DISC,   /* filled circle */
    CPDIO_MARK_SQUARE, /* filled square */
    CPDIO_MARK_RING,   /* open circle */
    CPDIO_MARK_CROSS,  /* x */
    CPDIO_MARK_BOX,    /* open square */
    CPDIO_MARK_COUNT
};

typedef struct cpdio_plot_series {
    const double *x, *y; /* n points each, all finite */
    long n;
    const char *label; /* legend text; NULL = not in the legend */
} cpdio_plot_series;

typedef struct cpdio_plot_ref {
    int vertical; /* 1: x = value (e.g. T = Tc); 0: y = value (e.g. tau = 0) */
    double value;
    const char *label; /* drawn beside the line; NULL = none */
} cpdio_plot_ref;

typedef struct cpdio_plot_panel {
    const char *y_label;             /* with units: "|F| (N)" */
    const cpdio_plot_series *series; /* 1..CPDIO_PLOT_MAX_SERIES */
    int nseries;
    const cpdio_plot_ref *refs; /* 0..CPDIO_PLOT_MAX_REFS */
    int nrefs;
    int y_fixed; /* 1: use y_min..y_max; 0: data range + 5 % */
    double y_min, y_max;
    int color_offset; /* palette index of the first series (stacked panels differ) */
} cpdio_plot_panel;

typedef struct cpdio_plot_figure {
    int width_px, height_px;        /* 200..8000 each */
    const char *title;              /* NULL = none */
    const char *x_label;            /* below the bottom panel */
    const cpdio_plot_panel *panels; /* stacked top to bottom, 1..CPDIO_PLOT_MAX_PANELS */
    int npanels;
    int x_fixed; /* 1: use x_min..x_max; 0: data range */
    double x_min, x_max;
    const char *font_path; /* NULL = CPDIO_PLOT_FONT_DEFAULT */
} cpdio_plot_figure;

/* Markers on a figure's points (maps), kept apart from the figure so line charts stay
 * as they are: per series, one CPDIO_MARK_* per point in the series colour, optionally
 * without the line; legend entries for the shapes in the top panel's legend. */
typedef struct cpdio_plot_marks {
    int panel, series;
    const unsigned char *marker; /* the series' n points */
    int markers_only;            /* 1: no line between the points */
} cpdio_plot_marks;

typedef struct cpdio_plot_extras {
    const cpdio_plot_marks *marks;
    int nmarks;
    const char *marker_labels[CPDIO_MARK_COUNT]; /* NULL = no legend entry for that shape */
} cpdio_plot_extras;

/* Where each panel's plot area landed: pixel edges (x0,y0 inclusive top-left, x1,y1
 * exclusive) and the data range mapped onto them. x maps to x0 + (x - x_min) / (x_max -
 * x_min) * (x1 - x0) in continuous pixel coordinates (pixel i covers [i, i+1)), y to
 * y0 + (y_max - y) / (y_max - y_min) * (y1 - y0). */
typedef struct cpdio_plot_area {
    int x0, y0, x1, y1;
    double x_min, x_max, y_min, y_max;
} cpdio_plot_area;

typedef struct cpdio_plot_layout {
    int npanels;
    cpdio_plot_area panel[CPDIO_PLOT_MAX_PANELS];
} cpdio_plot_layout;

/* Draw into rgba (width_px * height_px * 4 bytes, top row first); layout may be NULL.
 * Errors (CPD_ERR_INPUT): no series or points, a non-finite value, a zero or reversed
 * range, too many panels/series/refs, a bad size; (CPD_ERR_RUNTIME) a missing font. */
cpd_status cpdio_plot_draw(const cpdio_plot_figure *fig, uint8_t *rgba, cpdio_plot_layout *layout);

/* Draw and write a PNG atomically (cpdio_png_write). */
cpd_status cpdio_plot_write_png(const char *path, const cpdio_plot_figure *fig);

/* The same with markers (ex may be NULL). */
cpd_status cpdio_plot_draw_ex(const cpdio_plot_figure *fig, const cpdio_plot_extras *ex, uint8_t *rgba,
                              cpdio_plot_layout *layout);
cpd_status cpdio_plot_write_png_ex(const char *path, const cpdio_plot_figure *fig,
                                   const cpdio_plot_extras *ex);

/* A heat map: cells over an nx x ny grid of (x, y) centres, coloured by value on a
 * perceptual blue-green-yellow scale (viridis) with a colour bar, an optional marker
 * per cell (black on a white halo) and a legend row of the marker shapes under the
 * title. Cell edges lie halfway between centres (the outer ones half a spacing out). */
typedef struct cpdio_plot_heatmap {
    int width_px, height_px; /* 200..8000 each */
    const char *title;       /* NULL = none */
    const char *x_label, *y_label, *value_label;
    int nx, ny;                  /* 1..1000 each */
    const double *x, *y;         /* centres, strictly increasing, finite */
    const double *value;         /* nx * ny, cell (i, j) at j * nx + i; NAN = no value (grey) */
    const unsigned char *marker; /* nx * ny CPDIO_MARK_*, or NULL */
    const char *marker_labels[CPDIO_MARK_COUNT];
    const char *font_path; /* NULL = CPDIO_PLOT_FONT_DEFAULT */
} cpdio_plot_heatmap;

/* Draw into rgba (width_px * height_px * 4); where the cells landed (may be NULL).
 * Errors as cpdio_plot_draw's. */
cpd_status cpdio_plot_heatmap_draw(const cpdio_plot_heatmap *h, uint8_t *rgba, cpdio_plot_area *area);
cpd_status cpdio_plot_heatmap_write_png(const char *path, const cpdio_plot_heatmap *h);

/* Series colour i (Okabe-Ito order: blue, vermillion, bluish green, reddish purple,
 * orange, sky blue, black, yellow), cycling. */
void cpdio_plot_color(int i, uint8_t rgb[3]);

/* Tick values in [lo, hi] at a 1/2/5 x 10^k step giving about `target` intervals;
 * returns the count (at most cap) and the step. */
int cpdio_plot_ticks(double lo, double hi, int target, double *ticks, int cap, double *step);

#endif
