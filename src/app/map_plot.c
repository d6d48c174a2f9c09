/* The figure of a map (map_plot.h, docs/map.md "Figure"). */
#include "map_plot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"

/* one shape per outcome; a failed run gets an open square */
static unsigned char mark_of(int outcome)
{
    switch (outcome) {
    case CPD_OUTCOME_SUSTAINED:
        return CPDIO_MARK_DISC;
    case CPD_OUTCOME_CAPTURED:
        return CPDIO_MARK_SQUARE;
    case CPD_OUTCOME_RELEASED:
        return CPDIO_MARK_RING;
    case CPD_OUTCOME_IRREGULAR:
        return CPDIO_MARK_CROSS;
    case -2:
        return CPDIO_MARK_NONE; /* invalid: an empty grey cell */
    default:
        return CPDIO_MARK_BOX;
    }
}

static void outcome_labels(const char **labels)
{
    labels[CPDIO_MARK_DISC] = "sustained";
    labels[CPDIO_MARK_SQUARE] = "captured";
    labels[CPDIO_MARK_RING] = "released";
    labels[CPDIO_MARK_CROSS] = "irregular";
    labels[CPDIO_MARK_BOX] = "failed";
}

cpd_status map_plot_check(const cpd_map_grid *g)
{
    if (g->naxes > 2)
        return cpd_error(CPD_ERR_INPUT, "--plot: %d varied keys (a figure shows one or two)", g->naxes);
    for (int a = 0; a < g->naxes; a++)
        for (int i = 0; i < g->axis[a].n; i++)
            if (isnan(g->axis[a].number[i]) || (i > 0 && !(g->axis[a].number[i] > g->axis[a].number[i - 1])))
                return cpd_error(CPD_ERR_INPUT,
                                 "--plot: --vary %s=%s: a figure needs increasing numbers (value %d is '%s')",
                                 g->axis[a].key, g->axis[a].spec, i + 1, g->axis[a].value[i]);
    if (g->naxes == 1 && g->axis[0].n < 2)
        return cpd_error(CPD_ERR_INPUT, "--plot: --vary %s has one value: a line needs two", g->axis[0].key);
    return cpd_ok();
}

/* the points with a finite y: x, y and markers compacted */
typedef struct column {
    double *x, *y;
    unsigned char *mk;
    long n;
} column;

static void gather(const cpd_map_grid *g, const map_figures *f, const double *y, column *c)
{
    c->n = 0;
    for (long p = 0; p < g->npoints; p++)
        if (isfinite(y[p])) {
            c->x[c->n] = g->axis[0].number[p];
            c->y[c->n] = y[p];
            c->mk[c->n++] = mark_of(f->outcome[p]);
        }
}

static cpd_status plot_1d(const char *path, const cpd_map_grid *g, const map_figures *f)
{
    const long n = g->npoints;
    double *buf = malloc(sizeof(double) * 6 * (size_t)n);
    unsigned char *mk = malloc(3 * (size_t)n);
    if (!buf || !mk) {
        free(buf);
        free(mk);
        return cpd_error(CPD_ERR_RUNTIME, "--plot: out of memory");
    }
    column col[3];
    const double *ys[3] = { f->amplitude_deg, f->period_s, f->efficiency };
    const char *ylab[3] = { "amplitude (deg)", "period (s)", "efficiency W_{mag} / Q_{in}" };
    cpdio_plot_series se[3];
    cpdio_plot_panel pn[3];
    cpdio_plot_marks marks[3];
    int np = 0;
    for (int k = 0; k < 3; k++) {
        col[k] = (column){ buf + (size_t)(2 * k) * (size_t)n, buf + (size_t)(2 * k + 1) * (size_t)n,
                           mk + (size_t)k * (size_t)n, 0 };
        gather(g, f, ys[k], &col[k]);
        if (col[k].n == 0)
            continue; /* e.g. no sustained point: no period panel */
        se[np] = (cpdio_plot_series){ col[k].x, col[k].y, col[k].n, NULL };
        pn[np] = (cpdio_plot_panel){ ylab[k], &se[np], 1, NULL, 0, 0, 0.0, 0.0, np };
        marks[np] = (cpdio_plot_marks){ np, 0, col[k].mk, k > 0 };
        np++;
    }
    char title[300];
    snprintf(title, sizeof title, "curiepend map over %s (%ld runs)", g->axis[0].key, n);
    const double x0 = g->axis[0].number[0], x1 = g->axis[0].number[g->axis[0].n - 1];
    const cpdio_plot_figure fig = { 1200, 300 + 250 * np, title, g->axis[0].key, pn, np, 1, x0, x1, NULL };
    cpdio_plot_extras ex = { marks, np, { NULL } };
    outcome_labels(ex.marker_labels);
    cpd_status st =
        np ? cpdio_plot_write_png_ex(path, &fig, &ex)
           : cpd_error(CPD_ERR_RUNTIME, "--plot: no point has a value to draw (every run failed)");
    free(buf);
    free(mk);
    return st;
}

static cpd_status plot_2d(const char *path, const cpd_map_grid *g, const map_figures *f)
{
    const int nx = g->axis[0].n, ny = g->axis[1].n;
    double *v = malloc(sizeof(double) * (size_t)nx * (size_t)ny);
    unsigned char *mk = malloc((size_t)nx * (size_t)ny);
    if (!v || !mk) {
        free(v);
        free(mk);
        return cpd_error(CPD_ERR_RUNTIME, "--plot: out of memory");
    }
    /* point p = i * ny + j (the first key slowest) is cell (i, j) */
    for (int i = 0; i < nx; i++)
        for (int j = 0; j < ny; j++) {
            const long p = (long)i * ny + j;
            v[(size_t)j * (size_t)nx + (size_t)i] = f->amplitude_deg[p];
            mk[(size_t)j * (size_t)nx + (size_t)i] = mark_of(f->outcome[p]);
        }
    char title[400];
    snprintf(title, sizeof title, "Swing amplitude over %s × %s (%ld runs)", g->axis[0].key, g->axis[1].key,
             g->npoints);
    cpdio_plot_heatmap h = { .width_px = 1200,
                             .height_px = 900,
                             .title = title,
                             .x_label = g->axis[0].key,
                             .y_label = g->axis[1].key,
                             .value_label = "amplitude (deg)",
                             .nx = nx,
                             .ny = ny,
                             .x = g->axis[0].number,
                             .y = g->axis[1].number,
                             .value = v,
                             .marker = mk };
    outcome_labels(h.marker_labels);
    cpd_status st = cpdio_plot_heatmap_write_png(path, &h);
    free(v);
    free(mk);
    return st;
}

cpd_status map_plot_write(const char *path, const cpd_map_grid *g, const map_figures *fig)
{
    cpd_status st = map_plot_check(g);
    if (st.code)
        return st;
    return g->naxes == 1 ? plot_1d(path, g, fig) : plot_2d(path, g, fig);
}
