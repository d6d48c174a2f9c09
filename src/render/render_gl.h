/* The GL side of the renderer (private; this header has no GL include): the entry
 * points loaded through the context's get_proc_address, the programs (embedded
 * shaders, or files from a shader folder the program names), the FBOs (RGBA8 + depth24,
 * optional MSAA resolved by glBlitFramebuffer), vertex buffers and textures, and the
 * draw of one batched frame (render_batch.h) read back with glReadPixels. */
#ifndef CURIEPEND_RENDER_GL_H
#define CURIEPEND_RENDER_GL_H

#include <stdint.h>

#include "curiepend/glctx.h"
#include "curiepend/scene.h"
#include "curiepend/status.h"
#include "render_batch.h"
#include "render_layer.h"

typedef struct cpdr_gl cpdr_gl;

typedef struct cpdr_gl_opts {
    int width_px, height_px;
    int msaa_samples;       /* 0 = off; clamped to GL_MAX_SAMPLES */
    int cutaway;            /* the insets' slice (cpd_cutaway; 0: the surface) */
    const char *shader_dir; /* NULL = the embedded shaders */
    const cpdr_font *font;  /* its atlas becomes a texture */
    int flat_cap, text_cap; /* vertex buffer sizes */
} cpdr_gl_opts;

/* Load GL from the current context `ctx` (not owned) and create every resource. */
cpd_status cpdr_gl_create(cpdr_glctx *ctx, const cpdr_gl_opts *o, cpdr_gl **out);

/* Upload the fields the batch's bob draws sample, draw the batch, read back rgba
 * (width*height*4 bytes, top row first). */
cpd_status cpdr_gl_draw(cpdr_gl *g, const cpdr_batch *b, const cpd_scene *s, uint8_t *rgba);

/* The frame from the static layer (render_layer.h): for CPDR_LAYER_BUILD the slot's
 * static lists are drawn and read back into its pixels first; then the layer is copied to
 * rgba and the plan's dirty rectangles are drawn again and read back over it. The same
 * pixels as cpdr_gl_draw (which it falls back to for CPDR_LAYER_WHOLE or with MSAA). */
cpd_status cpdr_gl_draw_layered(cpdr_gl *g, const cpdr_batch *b, const cpd_scene *s, cpdr_layer *c,
                                cpdr_layer_mode mode, int slot, uint8_t *rgba);

/* "GL_RENDERER | GL_VERSION | backend" */
const char *cpdr_gl_info(const cpdr_gl *g);

void cpdr_gl_destroy(cpdr_gl *g);

#endif
