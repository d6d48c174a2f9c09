/* The renderer stub linked when no GL header was found at build time (docs/style.md
 * habit 4): the simulator still builds and runs; every frame call fails at once with the
 * message below. The CPU-side batching and layout are still built and tested. */
#include "curiepend/render.h"

#include <stddef.h>

#include "glctx_dummy.h"
#include "render_batch.h"
#include "render_layer.h"

#define CPDR_NONE_MSG                                                                        \
    "frames need OpenGL headers and OSMesa: this curiepend was built without them (install " \
    "libosmesa6-dev and rebuild)"

int cpdr_available(void)
{
    return 0;
}

cpd_status cpdr_create(const cpdr_options *opt, cpdr_glctx *ctx, cpdr_renderer **out)
{
    (void)opt;
    (void)ctx;
    if (out)
        *out = NULL;
    return cpd_error(CPD_ERR_RUNTIME, CPDR_NONE_MSG);
}

cpd_status cpdr_draw(cpdr_renderer *r, const cpd_scene *scene, uint8_t *rgba)
{
    (void)r;
    (void)scene;
    (void)rgba;
    return cpd_error(CPD_ERR_RUNTIME, CPDR_NONE_MSG);
}

const char *cpdr_info(const cpdr_renderer *r)
{
    (void)r;
    return "none | none | built without OpenGL";
}

void cpdr_destroy(cpdr_renderer *r)
{
    (void)r;
}

int cpdr_glctx_available(cpdr_glctx_kind kind)
{
    (void)kind;
    return 0;
}

cpd_status cpdr_glctx_kind_parse(const char *name, const char *what, cpdr_glctx_kind *out)
{
    (void)name;
    (void)what;
    *out = CPDR_GLCTX_OSMESA;
    return cpd_ok();
}

cpd_status cpdr_glctx_create(cpdr_glctx_kind kind, int width_px, int height_px, cpdr_glctx **out)
{
    (void)kind;
    (void)width_px;
    (void)height_px;
    *out = NULL;
    return cpd_error(CPD_ERR_RUNTIME, CPDR_NONE_MSG);
}

cpd_status cpdr_glctx_make_current(cpdr_glctx *c)
{
    (void)c;
    return cpd_error(CPD_ERR_RUNTIME, CPDR_NONE_MSG);
}

const char *cpdr_glctx_name(const cpdr_glctx *c)
{
    (void)c;
    return "none";
}

void cpdr_glctx_destroy(cpdr_glctx *c)
{
    (void)c;
}

const cpdr_dummy_log *cpdr_glctx_dummy_log(const cpdr_glctx *c)
{
    (void)c;
    return NULL;
}

void cpdr_glctx_dummy_reset(cpdr_glctx *c)
{
    (void)c;
}

const cpdr_batch *cpdr_renderer_batch(const struct cpdr_renderer *r)
{
    (void)r;
    return NULL;
}

const cpdr_frame_layout *cpdr_renderer_layout(const struct cpdr_renderer *r)
{
    (void)r;
    return NULL;
}

const cpdr_layer *cpdr_renderer_layer(const struct cpdr_renderer *r)
{
    (void)r;
    return NULL;
}
