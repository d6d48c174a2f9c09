/* Backend dispatch for the GL context seam (curiepend/glctx.h, glctx.h). */
#include "glctx.h"

#include <stdlib.h>
#include <string.h>

struct cpdr_glctx {
    const cpdr_glctx_backend *be;
    void *impl;
};

const cpdr_glctx_backend *cpdr_glctx_backend_get(cpdr_glctx_kind kind)
{
    switch (kind) {
    case CPDR_GLCTX_OSMESA:
#ifdef CPD_HAVE_OSMESA
        return &cpdr_glctx_osmesa_backend;
#else
        return NULL;
#endif
    case CPDR_GLCTX_EGL:
#ifdef CPD_HAVE_EGL
        return &cpdr_glctx_egl_backend;
#else
        return NULL;
#endif
    case CPDR_GLCTX_DUMMY:
        return &cpdr_glctx_dummy_backend;
    }
    return NULL;
}

int cpdr_glctx_available(cpdr_glctx_kind kind)
{
    return cpdr_glctx_backend_get(kind) != NULL;
}

cpd_status cpdr_glctx_kind_parse(const char *name, const char *what, cpdr_glctx_kind *out)
{
    if (!name || !*name || strcmp(name, "osmesa") == 0)
        *out = CPDR_GLCTX_OSMESA;
    else if (strcmp(name, "egl") == 0)
        *out = CPDR_GLCTX_EGL;
    else if (strcmp(name, "dummy") == 0)
        *out = CPDR_GLCTX_DUMMY;
    else
        return cpd_error(CPD_ERR_INPUT, "%s=%s: allowed values are osmesa, egl and dummy (draws nothing)",
                         what ? what : "GL backend", name);
    return cpd_ok();
}

static const char *kind_name(cpdr_glctx_kind kind)
{
    return kind == CPDR_GLCTX_EGL      ? "egl (libegl-dev was missing at build time)"
           : kind == CPDR_GLCTX_OSMESA ? "osmesa (libosmesa6-dev was missing at build time)"
                                       : "?";
}

cpd_status cpdr_glctx_create(cpdr_glctx_kind kind, int width_px, int height_px, cpdr_glctx **out)
{
    *out = NULL;
    const cpdr_glctx_backend *be = cpdr_glctx_backend_get(kind);
    if (!be)
        return cpd_error(CPD_ERR_RUNTIME, "GL backend %s is not available in this build", kind_name(kind));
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
    return c->be->get_proc_address(c->impl, name);
}

void *cpdr_glctx_impl(const cpdr_glctx *c)
{
    return c->impl;
}

const char *cpdr_glctx_name(const cpdr_glctx *c)
{
    return c ? c->be->name : "none";
}

void cpdr_glctx_destroy(cpdr_glctx *c)
{
    if (!c)
        return;
    c->be->destroy(c->impl);
    free(c);
}
