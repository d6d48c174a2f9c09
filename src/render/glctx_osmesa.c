/* OSMesa context backend: an OpenGL core-profile context on Mesa's software
 * rasterizer (llvmpipe). The only file that includes <GL/osmesa.h>.
 * OSMesaMakeCurrent needs a client colour buffer; the renderer draws into its own
 * FBOs, so the buffer is a 1x1 placeholder that is never read. */
#include "glctx.h"

#include <GL/osmesa.h>
#include <stdlib.h>

typedef struct osmesa_ctx {
    OSMesaContext ctx;
    unsigned char buf[4 * 4]; /* placeholder default framebuffer (never drawn to) */
} osmesa_ctx;

static cpd_status osmesa_make_current(void *impl)
{
    osmesa_ctx *o = impl;
    if (!OSMesaMakeCurrent(o->ctx, o->buf, GL_UNSIGNED_BYTE, 1, 1))
        return cpd_error(CPD_ERR_RUNTIME, "OSMesaMakeCurrent failed");
    return cpd_ok();
}

static cpd_status osmesa_create(int width_px, int height_px, void **impl)
{
    (void)width_px;
    (void)height_px;
    *impl = NULL;
    osmesa_ctx *o = calloc(1, sizeof *o);
    if (!o)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory (OSMesa context)");
    /* core profile 3.3: the renderer uses only core GL 3.3 */
    const int attribs[] = { OSMESA_FORMAT,
                            OSMESA_RGBA,
                            OSMESA_DEPTH_BITS,
                            0,
                            OSMESA_STENCIL_BITS,
                            0,
                            OSMESA_ACCUM_BITS,
                            0,
                            OSMESA_PROFILE,
                            OSMESA_CORE_PROFILE,
                            OSMESA_CONTEXT_MAJOR_VERSION,
                            3,
                            OSMESA_CONTEXT_MINOR_VERSION,
                            3,
                            0 };
    o->ctx = OSMesaCreateContextAttribs(attribs, NULL);
    if (!o->ctx) {
        free(o);
        return cpd_error(CPD_ERR_RUNTIME,
                         "OSMesaCreateContextAttribs failed: no OpenGL 3.3 core profile from OSMesa "
                         "(Mesa too old or built without llvmpipe?)");
    }
    cpd_status st = osmesa_make_current(o);
    if (st.code) {
        OSMesaDestroyContext(o->ctx);
        free(o);
        return st;
    }
    *impl = o;
    return cpd_ok();
}

static cpd_glproc osmesa_get_proc(void *impl, const char *name)
{
    (void)impl;
    return (cpd_glproc)OSMesaGetProcAddress(name);
}

static void osmesa_destroy(void *impl)
{
    osmesa_ctx *o = impl;
    if (!o)
        return;
    OSMesaDestroyContext(o->ctx);
    free(o);
}

const cpdr_glctx_backend cpdr_glctx_osmesa_backend = {
    .name = "osmesa",
    .create = osmesa_create,
    .make_current = osmesa_make_current,
    .get_proc_address = osmesa_get_proc,
    .destroy = osmesa_destroy,
};
