/* Backend dispatch for the GL context seam (glctx.h). */
#include "glctx.h"

#include <stdlib.h>

struct cpdr_glctx {
    const cpdr_glctx_backend *be;
    void *impl;
};

const cpdr_glctx_backend *cpdr_glctx_backend_get(cpdr_glctx_kind kind)
{
    switch (kind) {
    case CPD_GLCTX_OSMESA:
        return &cpdr_glctx_osmesa_backend;
    case CPD_GLCTX_EGL:
#ifdef CPD_HAVE_EGL
        return &cpdr_glctx_egl_backend;
#else
        return NULL;
#endif
    }
    return NULL;
}

cpd_status cpdr_glctx_create(cpdr_glctx_kind kind, int width_px, int height_px, cpdr_glctx **out)
{
    *out = NULL;
    const cpdr_glctx_backend *be = cpdr_glctx_backend_get(kind);
    if (!be)
        return cpd_error(CPD_ERR_RUNTIME, "GL backend %s is not available in this build",
                         kind == CPD_GLCTX_EGL ? "egl (libegl-dev was missing at build time)" : "?");
    cpdr_glctx *c = calloc(1, sizeof *c);
    if (!c)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory (GL context)");
    c->be = be;
    cpd_status st = be->create(width_px, height_px, &c->impl);
    if (st.code) {
        free(c);
        return st;
    }
    *out = c;
    return cpd_ok();
}

cpd_status cpdr_glctx_make_current(cpdr_glctx *c)
{
    return c->be->make_current(c->impl);
}

cpd_glproc cpdr_glctx_get_proc(const cpdr_glctx *c, const char *name)
{
    return c->be->get_proc_address(name);
}

const char *cpdr_glctx_name(const cpdr_glctx *c)
{
    return c->be->name;
}

void cpdr_glctx_destroy(cpdr_glctx *c)
{
    if (!c)
        return;
    c->be->destroy(c->impl);
    free(c);
}
