/* Colour maps (GL-free): matplotlib's perceptually uniform inferno and viridis,
 * the published 256-entry tables (matplotlib lib/matplotlib/_cm_listed.py, CC0,
 * van der Walt & Smith). A value maps to the NEAREST of the 256 entries, the same
 * rule the fragment shader uses, so a pixel's colour can be predicted exactly. */
#ifndef CURIEPEND_COLORMAP_H
#define CURIEPEND_COLORMAP_H

#include <stdint.h>

typedef enum { CPD_CMAP_INFERNO = 0, CPD_CMAP_VIRIDIS = 1 } cpd_cmap;

#define CPD_CMAP_SIZE 256

/* The published table: CPD_CMAP_SIZE rows of (r, g, b) in [0, 1]; NULL for an unknown map. */
const float (*cpdr_colormap_table(cpd_cmap map))[3];

/* Entry `index` (clamped to 0..255) as 8-bit sRGB-encoded bytes: round(255 * c). */
void cpdr_colormap_rgb8(cpd_cmap map, int index, uint8_t rgb[3]);

/* The table index of `value` on the range [lo, hi]: round(255 * (value - lo) / (hi - lo)),
 * clamped to 0..255, computed in float exactly as the shader does (NaN -> 0). */
int cpdr_colormap_index(float value, float lo, float hi);

/* Fill `rgba` (CPD_CMAP_SIZE * 4 bytes, alpha 255): the texture the renderer uploads. */
void cpdr_colormap_rgba8_table(cpd_cmap map, uint8_t *rgba);

/* Short name ("inferno", "viridis"). */
const char *cpdr_colormap_name(cpd_cmap map);

#endif
