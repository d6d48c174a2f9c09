/* The off-screen renderer: draws a cpd_scene into RGBA8 pixels through OpenGL
 * (core profile) in an OSMesa or EGL-surfaceless context. Reads only the scene.
 * Built as a stub that fails with a clear message when OSMesa is not available.
 */
#ifndef CURIEPEND_RENDER_H
#define CURIEPEND_RENDER_H

#include <stdint.h>

#include "curiepend/scene.h"
#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cpdr_renderer cpdr_renderer;

typedef enum { CPDR_BACKEND_AUTO = 0, CPDR_BACKEND_OSMESA = 1, CPDR_BACKEND_EGL = 2 } cpdr_backend;

typedef struct cpdr_options {
    int width_px, height_px; /* frame size */
    int msaa_samples;        /* 4 by default; 0 or 1 = off */
    int layout;              /* cpd_layout from scenario.h */
    int cutaway;             /* draw the slice through the plane of motion */
    cpdr_backend backend;    /* AUTO: env CURIEPEND_GL_BACKEND=osmesa|egl, else osmesa */
    const char *font_path;   /* NULL = DejaVu Sans from fonts-dejavu-core */
} cpdr_options;

/* 1 if this build can render (OSMesa found at build time). */
int cpdr_available(void);

cpd_status cpdr_create(const cpdr_options *opt, cpdr_renderer **out);

/* Without GL, what cpdr_create or cpdr_draw would refuse for these options: the frame
 * size for the layout (exit 2), CURIEPEND_GL_BACKEND, the font. `geometry` needs only
 * the fixed geometry of the scene (L, bob radius, magnet, heater window). */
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
