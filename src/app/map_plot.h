/* The figure of a map (docs/map.md "Figure"): one key - amplitude and period against
 * it, one marker per point by outcome; two keys - a heat map of the amplitude over the
 * grid with an outcome symbol in every cell and a legend. CPU-drawn (src/io/plot.c). */
#ifndef CPD_MAP_PLOT_H
#define CPD_MAP_PLOT_H

#include "map_store.h"

/* A figure is possible: one or two keys, each with increasing numbers (checked before
 * the map starts). */
cpd_status map_plot_check(const cpd_map_grid *g);

cpd_status map_plot_write(const char *path, const cpd_map_grid *g, const map_figures *fig);

#endif
