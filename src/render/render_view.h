/* Frame layout and camera of the renderer (GL-free, private): where the HUD, the
 * views, the colour bars and the strip chart go, and the orthographic camera of each
 * view (looking down -z; world x right, y up -> pixels x right, y down). Exposed so the
 * exact-pixel tests can predict where a world point must land. */
#ifndef CURIEPEND_RENDER_VIEW_H
#define CURIEPEND_RENDER_VIEW_H

#include "curiepend/scene.h"
#include "curiepend/status.h"

typedef enum { CPDR_FIELD_TEMPERATURE = 0, CPDR_FIELD_MAGNETIZATION = 1 } cpdr_field;

typedef struct cpdr_view {
    int x, y, w, h;                     /* view rectangle [px], top-left origin */
    cpdr_field field;                   /* what the bob shows */
    double scale_px_m;                  /* world metres -> pixels */
    double origin_px[2];                /* pixel position of the pivot (world origin), y down */
    int cbar_x, cbar_y, cbar_w, cbar_h; /* colour bar rectangle [px] */
    int cbar_ext_px;                    /* room above and below it for the extend triangles */
    /* magnified close-up of the bob (the inset): a disc in a free corner of the view,
     * clear of the swing sector, heater window, magnet and colour-bar title; the bob
     * drawn there has radius inset_r_px = inset_mag * (bob radius in px), inset_mag a
     * multiple of 0.5 so the "x N" label is exact */
    double inset_c_px[2];     /* centre (continuous pixel coordinates, y down) */
    double inset_r_px;        /* radius of the magnified bob [px] */
    double inset_mag;         /* magnification */
    double inset_outline_px;  /* outline ring width, drawn just outside inset_r_px */
    double inset_mark_px;     /* orientation marks: this far outside the ring, inside the clear gap */
    double inset_label_px[2]; /* centre of the label line under the disc */
    /* boxes [x0, y0, x1, y1] (px): the scene area the world and the inset are fitted
     * into, the colour bar's tick-label column and its title line; every drawn thing of
     * the view lies in one of them (cpdr_layout_boxes) */
    double area[4], cbar_labels[4], cbar_title[4];
} cpdr_view;

typedef struct cpdr_frame_layout {
    int width_px, height_px;
    int nviews;
    cpdr_view view[2];
    int margin_px;
    int hud_h_px;                           /* heads-up band at the top */
    int chart_x, chart_y, chart_w, chart_h; /* theta(t) plot area [px] */
    int font_hud_px, font_label_px;         /* text sizes, from the frame size only */
    /* boxes [x0, y0, x1, y1] (px): the HUD line, the chart's theta labels (right-aligned
     * at x1), its time labels (under the plot), the "theta" and "t" axis titles */
    double hud[4], chart_ylabels[4], chart_xlabels[4], chart_theta_title[4], chart_t_title[4];
} cpdr_frame_layout;

/* Text room in em of the label (or HUD) font, from DejaVu Sans' advances (the default
 * font; measured with FreeType): the renderer measures each text and drops one that would
 * leave its box (another font may be wider), so the boxes hold whatever is drawn. */
#define CPDR_EM_CBAR_LABEL 4.4   /* a colour-bar tick label: "-273.15" 4.34 em */
#define CPDR_EM_CBAR_TITLE_T 3.0 /* "T (degC)" 2.91 em */
#define CPDR_EM_CBAR_TITLE_M 5.3 /* "|M| (kA/m)" 5.21 em */
#define CPDR_EM_CHART_YLABEL 2.8 /* whole degrees: "-180" 2.75 em */
#define CPDR_EM_CHART_TITLE 2.25 /* "theta (deg)" 2.21 em, "t (s)" 2.01 em */
#define CPDR_EM_INSET_LABEL 7.2  /* "slice xz, x12.5" 7.13 em */
#define CPDR_EM_HUD_MIN 11.5     /* the shortest HUD line "t=20.000 s  theta=-60.0 deg" 11.22 em */
#define CPDR_EM_LINE 1.2         /* a text line's height: ascender + descender 1.164 em */

/* A named box of the layout, for the overlap tests. `inside` >= 0: the box must lie in
 * box number `inside` (the inset in its view's scene area), otherwise it must overlap no
 * other box with inside < 0. */
typedef struct cpdr_box {
    double r[4]; /* x0, y0, x1, y1 [px] */
    char name[40];
    int inside;
} cpdr_box;

/* Every box of a computed layout (at most cap; returns the count). */
int cpdr_layout_boxes(const cpdr_frame_layout *lay, cpdr_box *out, int cap);

/* For a size the layout refuses: the smallest frame of the same shape (both sides times
 * 2^(k/8)) that it lays out, in *w, *h; 0 when none up to the largest size does. */
int cpdr_layout_min_size(int width_px, int height_px, int layout, const cpd_scene *s, int *w, int *h);

/* Fixed colours (8-bit RGB) the exact-pixel tests rely on. */
#define CPDR_RGB_BACKGROUND 32, 34, 40    /* #202228, dark neutral for talks */
#define CPDR_RGB_NORTH 214, 56, 56        /* magnet half on the +magnetization side */
#define CPDR_RGB_SOUTH 56, 107, 219       /* the other half */
#define CPDR_RGB_MAGNET_OFF 102, 105, 115 /* magnet with zero remanence */
/* values below / above the colour range, on the bob and on the bar's extend triangles:
 * colours neither inferno nor viridis contains */
#define CPDR_RGB_UNDER 0, 190, 255 /* cyan */
#define CPDR_RGB_OVER 255, 60, 220 /* magenta */

/* Swing range the views are framed for (deg): the whole range stays in view. */
#define CPDR_SWING_MIN_DEG (-60.0)
#define CPDR_SWING_MAX_DEG 90.0

/* Inset radius as a fraction of the view height: at least MIN (the main scene is
 * shrunk until it fits), the largest up to MAX that fits at that scale. */
#define CPDR_INSET_FRAC_MAX 0.35
#define CPDR_INSET_FRAC_MIN 0.25

/* Text sizes for a frame: HUD ~ 3.4% of the height (24 px at 720), labels ~ 2.6%. */
void cpdr_font_sizes(int width_px, int height_px, int *hud_px, int *label_px);

/* The layout of a frame for `layout` (cpd_layout). The camera depends only on the
 * scene's fixed geometry (L, R, magnet), never on theta, so it is the same for every
 * frame of a run. */
cpd_status cpdr_layout_compute(int width_px, int height_px, int layout, const cpd_scene *s,
                               cpdr_frame_layout *out);

/* Magnet corner k (0..3, counter-clockwise from (-x, -y) in the magnet frame), world
 * coordinates [m], with the half sizes grown by pad_m. */
void cpdr_magnet_corner(const cpd_scene *s, int k, double pad_m, double out[2]);

/* Radius of the drawn heater window (a wedge from the pivot) [m]. */
double cpdr_heater_radius_m(const cpd_scene *s);

/* World point (x, y) [m] -> pixel coordinates (continuous; pixel (i, j) spans [i, i+1) x [j, j+1)). */
static inline void cpdr_world_to_px(const cpdr_view *v, double x_m, double y_m, double px[2])
{
    px[0] = v->origin_px[0] + v->scale_px_m * x_m;
    px[1] = v->origin_px[1] - v->scale_px_m * y_m;
}

#endif
