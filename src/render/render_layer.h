/* The static layer of a frame (private, no GL header; README "Speed", the frame draw).
 * Most pixels of a frame do not change from one frame to the next: the
 * background, the heater window, the swing arc, the magnet, the colour bars, the chart's
 * axes and the labels. They are drawn once into a layer kept as pixels, and each frame
 * redraws only its dirty rectangles: the bounding boxes of what moves (the batch's moving
 * groups, render_batch.h, and the bob impostors: a large one in bands around its disc),
 * merged where that adds no pixels, then cut so that none overlap.
 *
 * Why the pixels are the same as drawing the whole frame. A pixel's value is the clear
 * colour blended with every primitive covering it, in the batch's order. The batch is cut
 * into parts (cpdr_batch_part), each static or moving. Outside every dirty rectangle no
 * moving part and no changed static part covers the pixel, so its value is that of the
 * unchanged static parts alone, in their order: the layer's. Inside a rectangle the frame
 * is drawn again from the clear, every primitive that reaches the rectangle in the batch's
 * order, static or moving, under the scissor: so a static part drawn over a moving one
 * (the magnet over the rod, the ring over the inset) is drawn over it again there, never
 * cached under it.
 *
 * The key of a layer is explicit and complete: its static parts themselves, i.e. the exact
 * vertex arrays GL drew for it (positions, colours, glyph coordinates), compared byte for
 * byte part by part with this frame's. Whatever a static part depends on (size, layout,
 * colour ranges and their extend triangles, heater on or off, magnet pose, the chart's
 * theta axis, the labels' text) changes its bytes. A static part that differs from the
 * layer's is dirty: its rectangle in the layer and its rectangle now are drawn again, so
 * a stale part never shows. Two layers are kept (the heater window is brighter while the
 * heater is on, and it turns on and off every swing). A layer is drawn again when its
 * stale parts that are the same as in the frame before (a finished stretch of the strip
 * chart's curve, the heater window after it turned on) cover CPDR_LAYER_REBUILD of the
 * frame: into an empty slot, else over the least recently used. A part that changes every
 * frame (the curve's last stretch; the colour bars with T_range = frame) stays dirty
 * instead. */
#ifndef CURIEPEND_RENDER_LAYER_H
#define CURIEPEND_RENDER_LAYER_H

#include <stdint.h>

#include "curiepend/status.h"
#include "render_batch.h"

#define CPDR_LAYER_SLOTS 2
#define CPDR_LAYER_RECTS_MAX 64
/* A bob impostor whose quad is at least CPDR_LAYER_BAND_MIN_PX wide (the insets) is dirty
 * in about CPDR_LAYER_BANDS_PER_DISC bands of rows (at least CPDR_LAYER_BAND_MIN_ROWS
 * each), each as wide as the disc there, instead of in its whole quad: bob.frag runs its
 * whole body on every 4x4 block the quad covers, the fragments outside the disc discarded
 * only at the end (llvmpipe has no early exit), and 21 % of a square is outside its disc.
 * Band edges lie on multiples of 4 pixels, the rasterizer's blocks, so no block is shaded
 * in two bands. A fixed band height would multiply the rectangles with the frame's size:
 * bands of 16 rows gave 1080p frames more than CPDR_LAYER_RECTS_MAX (drawn whole); 16, 24
 * or 32 rows cost the same at 720p (callgrind, within 0.4 %). */
#define CPDR_LAYER_BAND_MIN_PX 64
#define CPDR_LAYER_BANDS_PER_DISC 12
#define CPDR_LAYER_BAND_MIN_ROWS 16
#define CPDR_LAYER_BANDS_MAX 64
/* above this share of the frame in dirty rectangles the frame is drawn whole */
#define CPDR_LAYER_MAX_DIRTY 0.6
/* a layer is drawn again when its stale static parts that were the same in the frame
 * before cover this share of the frame */
#define CPDR_LAYER_REBUILD 0.03

typedef enum {
    CPDR_LAYER_WHOLE = 0, /* draw the whole frame (cpdr_gl_draw) */
    CPDR_LAYER_HIT = 1,   /* slot's layer + the dirty rectangles */
    CPDR_LAYER_BUILD = 2, /* draw the static lists into slot's layer first, then as HIT */
} cpdr_layer_mode;

/* one dirty rectangle (the bobs drawn in it) or group of them (the flat parts and text
 * drawn in it: ranges of the plan's sub arrays), in the batch's order */
typedef struct cpdr_layer_rect {
    int x0, y0, x1, y1; /* [x0, x1) x [y0, y1) px, y down from the top row */
    int under0, under1; /* group: sub_flat's flat triangles under the bobs */
    int over0, over1;   /* group: sub_flat's flat triangles over the bobs */
    int text0, text1;   /* group: sub_text */
    unsigned bobs;      /* rectangle: bit i, bob draw i reaches it */
} cpdr_layer_rect;

/* the static primitives of a frame, in order: what GL draws for its layer */
typedef struct cpdr_layer_key {
    cpdr_flat_vtx *flat; /* static flat vertices (under the bobs, then over them) */
    int nflat, cap_flat;
    cpdr_text_vtx *text; /* static glyph vertices */
    int ntext, cap_text;
    int nparts;
    uint8_t moving[CPDR_PARTS_MAX]; /* the batch's part_moving */
    int flat0[CPDR_PARTS_MAX + 1];  /* part p's static flat vertices: [flat0[p], flat0[p+1]) */
    int text0[CPDR_PARTS_MAX + 1];  /* and glyph vertices */
    float box[CPDR_PARTS_MAX][4];   /* every part's vertex box x0, y0, x1, y1 [px] */
} cpdr_layer_key;

typedef struct cpdr_layer_slot {
    cpdr_layer_key key;
    uint8_t *px;        /* w * h * 4 RGBA, top row first */
    unsigned long used; /* the plan count at its last use (least recently used goes) */
    int valid;
} cpdr_layer_slot;

typedef struct cpdr_layer {
    int w, h;
    cpdr_layer_key cur; /* this frame's static lists */
    /* this frame's parts in the batch: part p's flat vertices [bflat0[p], bflat0[p+1]),
     * its glyph vertices [btext0[p], btext0[p+1]) */
    int bflat0[CPDR_PARTS_MAX + 1], btext0[CPDR_PARTS_MAX + 1];
    cpdr_layer_key prev; /* the previous frame's, when it had no layer */
    int prev_valid;
    cpdr_layer_slot slot[CPDR_LAYER_SLOTS];
    unsigned long plans;
    int nrect; /* the dirty rectangles (disjoint): the bobs are drawn and the pixels read in them */
    cpdr_layer_rect rect[CPDR_LAYER_RECTS_MAX];
    int ngroup; /* boxes around them (disjoint): the flat parts and the text are drawn in them */
    cpdr_layer_rect group[CPDR_LAYER_RECTS_MAX];
    cpdr_flat_vtx *sub_flat; /* the rectangles' flat triangles (cap: the batch's flat_cap) */
    int nsub_flat, cap_sub_flat;
    cpdr_text_vtx *sub_text;
    int nsub_text, cap_sub_text;
    long whole, hits, builds; /* frames by mode, for the tests */
    long stale;               /* frames from a layer with a static part redrawn in place */
} cpdr_layer;

/* Buffers for w x h frames of batches made by cpdr_batch_init (its capacities). */
cpd_status cpdr_layer_init(cpdr_layer *c, const cpdr_batch *b);
void cpdr_layer_free(cpdr_layer *c);

/* Plan a frame of batch b: the mode, and for HIT and BUILD the slot and the rectangles
 * with their sub arrays. */
cpd_status cpdr_layer_plan(cpdr_layer *c, const cpdr_batch *b, cpdr_layer_mode *mode, int *slot);

/* The layer of a renderer (for the tests: its frame counts by mode). */
struct cpdr_renderer;
const cpdr_layer *cpdr_renderer_layer(const struct cpdr_renderer *r);

#endif
