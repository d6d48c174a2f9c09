/* The off-screen renderer: draws a cpd_scene into RGBA8 pixels through OpenGL (core
 * profile) in a context the program creates (curiepend/glctx.h) and passes in. Reads
 * only the scene and its options: never the environment, never a compiled-in path.
 * In a build without any GL header it is a stub whose creation fails with a clear
 * message. */
#ifndef CURIEPEND_RENDER_H
#define CURIEPEND_RENDER_H

#include <stdint.h>

#include "curiepend/glctx.h"
#include "curiepend/scene.h"
#include "curiepend/status.h"
#include "curiepend/text_ft.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpdr_renderer cpdr_renderer;

typedef struct cpdr_options {
    int width_px, height_px; /* frame size */
    int msaa_samples;        /* 0 or 1 = off (the program's: flat shapes carry their own coverage); < 0 = 4 */
    int layout;              /* cpd_layout from scenario.h */
    int cutaway;             /* cpd_cutaway from scenario.h: the insets show the surface (0) or a slice */
    const char *font_path;   /* required: the program decides (CPDIO_FONT_DEFAULT, --font) */
    const char *shader_dir;  /* NULL = the shaders embedded at build time */
    /* isotherms of T on both insets besides the Curie point's, which is drawn
     * whenever Tc (cpd_scene.Tc_C) lies inside the colour range */
    int n_isotherms;                       /* 0..CPD_ISOTHERMS_MAX */
    double isotherms_C[CPD_ISOTHERMS_MAX]; /* [degC], finite */
    /* 1: draw every frame whole. 0 (the default): draw the frame's static parts once into
     * a layer and each frame only what moves over it (README "Speed"); the pixels are the
     * same either way (test_render_layer). */
    int no_static_layer;
} cpdr_options;

/* 1 if this build has a real (drawing) GL backend: OSMesa or EGL. */
int cpdr_available(void);

/* The option checks cpdr_create makes (size, layout, samples, a font path given). */
cpd_status cpdr_check_options(const cpdr_options *opt);

/* ctx: current context from cpdr_glctx_create, not owned; it must outlive the renderer. */
cpd_status cpdr_create(const cpdr_options *opt, cpdr_glctx *ctx, cpdr_renderer **out);

/* The largest field grid side the renderer draws (its field textures): nphi, and with
 * a cutaway nr * ngamma (llvmpipe's GL_MAX_TEXTURE_SIZE; a GL with smaller textures is
 * refused at the first frame). */
#define CPDR_FIELD_TEX_MAX 16384

/* Without GL, what cpdr_create or cpdr_draw would refuse for these options: the
 * options (cpdr_check_options), the frame size for the layout (exit 2), the field
 * grid against CPDR_FIELD_TEX_MAX when `geometry` gives its sizes (nr, ngamma, nphi >
 * 0), the font file (FreeType opens it). `geometry` needs only the fixed geometry of
 * the scene (L, bob radius, magnet, heater window) and the grid sizes. The GL backend
 * is the program's choice, checked there. */
cpd_status cpdr_check(const cpdr_options *opt, const cpd_scene *geometry);

/* Draw one frame; rgba receives width*height*4 bytes, top row first. */
cpd_status cpdr_draw(cpdr_renderer *r, const cpd_scene *scene, uint8_t *rgba);

/* "GL_RENDERER | GL_VERSION | backend" for the run's metadata. */
const char *cpdr_info(const cpdr_renderer *r);

void cpdr_destroy(cpdr_renderer *r);

#ifdef __cplusplus
}
#endif
#endif
