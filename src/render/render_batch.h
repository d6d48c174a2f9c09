/* The CPU side of a frame (no GL header): the scene and its overlays turned into
 * vertex arrays in pixel coordinates (x right, y down from the top row) plus a short
 * list of bob impostor draws with their uniforms. render_gl.c uploads and draws them;
 * the tests read them directly, in any build. Arrays are sized at creation; building a
 * frame allocates nothing. Private to the renderer. */
#ifndef CURIEPEND_RENDER_BATCH_H
#define CURIEPEND_RENDER_BATCH_H

#include <stddef.h>
#include <stdint.h>

#include "curiepend/scene.h"
#include "curiepend/status.h"
#include "render_text.h"
#include "render_view.h"

#define CPDR_PI 3.14159265358979323846 /* M_PI is not in strict C11 */
#define CPDR_DEG (CPDR_PI / 180.0)

/* UTF-8 symbols (DejaVu Sans has all of them; render_text.c rasterizes them) */
#define CPDR_U_THETA "\xCE\xB8"
#define CPDR_U_DEG "\xC2\xB0"
#define CPDR_U_PRIME "\xE2\x80\xB2"

typedef struct cpdr_flat_vtx {
    float x, y; /* px, y down */
    uint8_t rgba[4];
} cpdr_flat_vtx;

typedef struct cpdr_text_vtx {
    float x, y, u, v;
    uint8_t rgba[4];
} cpdr_text_vtx;

typedef struct cpdr_bob_vtx {
    float x, y;   /* px */
    float lx, ly; /* (world - centre) / R, y up */
} cpdr_bob_vtx;

typedef struct cpdr_rgba8 {
    uint8_t c[4];
} cpdr_rgba8;

/* field textures: which grid a bob draw samples (the surface, or the whole volume for
 * the slices: cpd_scene.volume_*) */
enum { CPDR_FIELD_SURF_T = 0, CPDR_FIELD_SURF_M = 1, CPDR_FIELD_VOL_T = 2, CPDR_FIELD_VOL_M = 3 };
#define CPDR_N_FIELD_TEX 4
/* contour levels one bob draw can carry: Tc's and output.isotherms_C */
#define CPDR_LEVELS_MAX (CPD_ISOTHERMS_MAX + 1)
enum { CPDR_FONT_HUD = 0, CPDR_FONT_LABEL = 1 };
#define CPDR_TEXT_GLYPH_CAP 4096
#define CPDR_BOB_DRAWS_MAX 4

/* one impostor quad (6 vertices at bob[6 * quad]) drawn with bob.frag */
typedef struct cpdr_bob_draw {
    int quad;
    int slot;         /* CPDR_FIELD_* texture */
    int contour_slot; /* the texture of the contour levels' field (T), when nlevels > 0 */
    int cmap;         /* cpd_cmap */
    int mode;         /* 0 surface, 1..3 the slice xy, xz, yz (cpd_cutaway) */
    int shade;        /* 1: the scene's small bob (hue-preserving shading); 0: the inset, exact colours */
    float theta_rad, radius_px;
    float range[2]; /* colour range (lo, hi) */
    float grid[3];  /* (nphi, ngamma or rows, nr) */
    /* contour lines (isotherms) of the shown field: where its interpolated value
     * crosses level l, a line line_px wide in colour level_rgb[l] */
    int nlevels;
    float levels[CPDR_LEVELS_MAX];
    float level_rgb[CPDR_LEVELS_MAX][3]; /* 0..1 */
    float line_px;
} cpdr_bob_draw;

#define CPDR_PARTS_MAX 256

typedef struct cpdr_batch {
    int w, h, cutaway; /* cutaway: cpd_cutaway */
    int n_isotherms;   /* output.isotherms_C */
    float isotherms_C[CPD_ISOTHERMS_MAX];
    const cpdr_font *font; /* not owned */
    cpdr_flat_vtx *flat;
    int flat_n, flat_cap, flat_under; /* [0, flat_under) is drawn under the bobs */
    cpdr_text_vtx *text;
    int text_n, text_cap;
    /* the frame's parts (render_layer.h): the part of each vertex, in the order the
     * builders begin them (cpdr_batch_part); a part is static or moving */
    uint8_t *flat_part; /* (flat_cap) */
    uint8_t *text_part; /* (text_cap) */
    int part, nparts;   /* the part pushes go to now; parts begun this frame */
    uint8_t part_moving[CPDR_PARTS_MAX];
    cpdr_glyph_quad *quads;
    cpdr_bob_vtx bob[6 * CPDR_BOB_DRAWS_MAX];
    cpdr_bob_draw bob_draw[CPDR_BOB_DRAWS_MAX];
    int nbob;
    int overflow; /* a batch ran out of room (a bug: the capacities are worst cases) */
} cpdr_batch;

/* Arrays for a w x h frame (worst-case sizes). */
cpd_status cpdr_batch_init(cpdr_batch *b, int w, int h, int cutaway, const cpdr_font *font);
void cpdr_batch_free(cpdr_batch *b);

/* Begin the next part of the frame: what is pushed up to the next call. A moving part
 * changes from frame to frame (the rod, the inset's marks, the strip chart's curve and
 * time line, the heads-up line) and is always drawn again, in its bounding rectangle; a
 * static part is taken from the static layer while its vertices are the same
 * (render_layer.h). Parts are kept small so that a changed one dirties little. */
void cpdr_batch_part(cpdr_batch *b, int moving);

/* The whole frame: scene elements under the bob, the bobs, the overlays and the text. */
cpd_status cpdr_batch_frame(cpdr_batch *b, const cpdr_frame_layout *lay, const cpd_scene *s);

/* The last frame's batch and layout of a renderer (for the tests; layout NULL
 * before the first frame). */
struct cpdr_renderer;
const cpdr_batch *cpdr_renderer_batch(const struct cpdr_renderer *r);
const cpdr_frame_layout *cpdr_renderer_layout(const struct cpdr_renderer *r);

/* ---- primitives (render_batch.c), for the scene and overlay builders ---- */
cpdr_rgba8 cpdr_col8(int r, int g, int b, int a);
cpdr_rgba8 cpdr_col_rgb(const int rgb[3], int a);
/* Flat shapes, anti-aliased by their own coverage (cpdr_push_poly: a convex polygon of at
 * most 72 points; a rect on whole pixels is drawn as it is). */
void cpdr_push_poly(cpdr_batch *b, const double p[][2], int n, cpdr_rgba8 c);
void cpdr_push_tri(cpdr_batch *b, const double p0[2], const double p1[2], const double p2[2], cpdr_rgba8 c);
void cpdr_push_quad(cpdr_batch *b, const double p[4][2], cpdr_rgba8 c);
void cpdr_push_fan(cpdr_batch *b, const double p[][2], int n, cpdr_rgba8 c);
void cpdr_push_rect(cpdr_batch *b, double x0, double y0, double x1, double y1, cpdr_rgba8 c);
void cpdr_push_line(cpdr_batch *b, const double a[2], const double e[2], double width_px, cpdr_rgba8 c);
void cpdr_push_disc(cpdr_batch *b, const double c[2], double radius_px, cpdr_rgba8 col);
void cpdr_push_ring(cpdr_batch *b, const double c[2], double radius_px, double width_px, cpdr_rgba8 col);
/* text: align 0 left, 1 centred, 2 right of x; baseline at y */
void cpdr_push_text(cpdr_batch *b, int font, const char *s, double x, double baseline, int align,
                    cpdr_rgba8 col);
/* baseline that centres a line of `font` vertically on y */
double cpdr_centred_baseline(const cpdr_batch *b, int font, double y);
int cpdr_clampi(int v, int lo, int hi);
/* the colour range of the field a view shows */
void cpdr_field_range(const cpd_scene *s, cpdr_field f, float range[2]);

/* ---- the two halves of a frame ---- */
/* render_scene_batch.c: heater, swing arc, rod and pivot, magnet of view i, and the
 * impostor quads of its bob and inset */
void cpdr_batch_scene_view(cpdr_batch *b, int i, const cpdr_view *v, const cpd_scene *s);
/* render_overlay.c: inset outline and label, colour bar, view divider of view i */
void cpdr_batch_view_overlays(cpdr_batch *b, int i, const cpdr_view *v, const cpd_scene *s);
/* render_overlay.c: the theta(t) strip chart and the heads-up line */
void cpdr_batch_chart(cpdr_batch *b, const cpdr_frame_layout *lay, const cpd_scene *s);
/* Tick values (display units: deg C, kA/m) of a colour bar over range (render_overlay.c). */
int cpdr_cbar_ticks(const float range[2], cpdr_field f, double *ticks, int cap, double *step);
/* The strip chart's theta ticks over axis [deg] in a plot ch_px high, and its time ticks
 * over [0, t_end_s] in a plot cw_px wide (labels: cpdio_tick_label with *step). */
int cpdr_chart_theta_ticks(const double axis[2], double ch_px, int label_px, double *ticks, int cap,
                           double *step);
int cpdr_chart_time_ticks(double t_end_s, double cw_px, int label_px, double *ticks, int cap, double *step);
/* The chart's theta axis [lo, hi] in deg for this scene (render_overlay.c). */
void cpdr_chart_theta_axis(const cpd_scene *s, double out[2]);
void cpdr_batch_hud(cpdr_batch *b, const cpdr_frame_layout *lay, const cpd_scene *s);

/* isotherm lines on the insets: the Curie point's, and the others; neither colour is
 * in inferno or viridis (test_render_colours checks) */
#define CPDR_RGB_ISO_TC 255, 255, 255
#define CPDR_RGB_ISO 170, 210, 255
/* the inset's orientation marks: toward the magnet, and the direction of motion */
#define CPDR_RGB_MARK_MAGNET CPDR_RGB_NORTH
#define CPDR_RGB_MARK_MOTION 110, 205, 240

/* Width of the isotherm lines for a frame height [px] (the same all over the frame). */
double cpdr_isotherm_width_px(int height_px);

/* Screen direction (x right, y up) of a direction d in the bob's material frame as
 * the inset of the given cutaway shows it, and its component toward the viewer
 * (docs: README "Slices"). */
void cpdr_inset_direction(int cutaway, double theta_rad, const double d_material[3], double screen[2],
                          double *toward_viewer);

/* overlay text and dimmed lines (8-bit RGB) */
#define CPDR_RGB_TEXT 228, 230, 235
#define CPDR_RGB_DIM 150, 154, 164

#endif
