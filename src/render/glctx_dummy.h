/* The recording "dummy" GL backend (as sokol_gfx's dummy backend): a context whose GL
 * entry points draw nothing but record what the renderer asked for, so the CPU-side
 * batching, layout and the GL call sequence can be tested in a build without OSMesa.
 * glReadPixels returns zero bytes. Private to the renderer and its tests; GL-free. */
#ifndef CURIEPEND_GLCTX_DUMMY_H
#define CURIEPEND_GLCTX_DUMMY_H

#include "curiepend/glctx.h"

#define CPDR_DUMMY_DRAWS_MAX 64

typedef struct cpdr_dummy_draw {
    unsigned program, vao; /* names current at the call */
    int first, count;      /* glDrawArrays(GL_TRIANGLES, first, count) */
} cpdr_dummy_draw;

typedef struct cpdr_dummy_log {
    long draw_calls;    /* glDrawArrays calls (all, also past CPDR_DUMMY_DRAWS_MAX) */
    long vertices;      /* their vertex counts, summed */
    long buffer_bytes;  /* bytes sent with glBufferSubData */
    long field_uploads; /* glTexImage2D/glTexSubImage2D calls with GL_FLOAT data */
    long read_pixels;   /* glReadPixels calls */
    long shaders;       /* glCompileShader calls */
    int ndraws;         /* entries in draws (reset by cpdr_glctx_dummy_reset) */
    cpdr_dummy_draw draws[CPDR_DUMMY_DRAWS_MAX];
} cpdr_dummy_log;

/* The recording of a dummy context (NULL for any other backend). */
const cpdr_dummy_log *cpdr_glctx_dummy_log(const cpdr_glctx *c);
void cpdr_glctx_dummy_reset(cpdr_glctx *c);

#endif
