/* The renderer stub linked when OSMesa was not found or not wanted at build time
 * (-DCPD_WITH_OSMESA=OFF; docs/style.md habit 4): the simulator still builds and runs,
 * every frame call fails at once with the message below. */
#include "curiepend/render.h"

#include <stddef.h>

#define CPDR_NONE_MSG \
    "frames need OSMesa: this curiepend was built without it (install libosmesa6-dev and rebuild)"

int cpdr_available(void)
{
    return 0;
}

cpd_status cpdr_create(const cpdr_options *opt, cpdr_renderer **out)
{
    (void)opt;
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
    return "none | none | built without OSMesa";
}

void cpdr_destroy(cpdr_renderer *r)
{
    (void)r;
}
