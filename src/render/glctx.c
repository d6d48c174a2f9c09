/* Backend dispatch for the GL context seam (glctx.h). */
#include "glctx.h"

#include <stdlib.h>

struct cpd_glctx {
    const cpd_glctx_backend *be;
    void *impl;
};

const cpd_glctx_backend *cpd_glctx_backend_get(cpd_glctx_kind kind)
{
    switch (kind) {
    case CPD_GLCTX_OSMESA:
        return &cpd_glctx_osmesa_backend;
    case CPD_GLCTX_EGL:
#ifdef CPD_HAVE_EGL
        return &cpd_glctx_egl_backend;
#else
        return NULL;
#endif
    }
    return NULL;
}

cpd_status cpd_glctx_create(cpd_glctx_kind kind, int width_px, int height_px, cpd_glctx **out)
{
    *out = NULL;
    const cpd_glctx_backend *be = cpd_glctx_backend_get(kind);
    if (!be)
        return cpd_error(CPD_ERR_RUNTIME, "GL backend %s is not available in this build",
                         kind == CPD_GLCTX_EGL ? "egl (libegl-dev was missing at build time)" : "?");
    cpd_glctx *c = calloc(1, sizeof *c);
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

cpd_status cpd_glctx_make_current(cpd_glctx *c)
{
    return c->be->make_current(c->impl);
}

cpd_glproc cpd_glctx_get_proc(const cpd_glctx *c, const char *name)
{
    return c->be->get_proc_address(name);
}

const char *cpd_glctx_name(const cpd_glctx *c)
{
    return c->be->name;
}

void cpd_glctx_destroy(cpd_glctx *c)
{
    if (!c)
        return;
    c->be->destroy(c->impl);
    free(c);
}
