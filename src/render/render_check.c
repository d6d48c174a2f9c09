/* What cpdr_create and the first cpdr_draw would refuse, found without GL (a run
 * calls it before its first file, `config` too): the frame size for the layout, the
 * backend named by CURIEPEND_GL_BACKEND, the font file. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "curiepend/render.h"
#include "render_view.h"

#ifndef CPD_FONT_DEFAULT
#define CPD_FONT_DEFAULT "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
#endif

cpd_status cpdr_check(const cpdr_options *opt, const cpd_scene *geometry)
{
    cpdr_frame_layout lay;
    cpd_status st = cpdr_layout_compute(opt->width_px, opt->height_px, opt->layout, geometry, &lay);
    if (st.code)
        return cpd_error(CPD_ERR_INPUT,
                         "%s (output.width_px x output.height_px; a larger frame or another output.layout)",
                         st.msg);
    const char *env = getenv("CURIEPEND_GL_BACKEND");
    if (opt->backend == CPDR_BACKEND_AUTO && env && *env && strcmp(env, "osmesa") != 0 &&
        strcmp(env, "egl") != 0)
        return cpd_error(CPD_ERR_INPUT, "CURIEPEND_GL_BACKEND=%s: allowed values are osmesa and egl", env);
    const char *font = opt->font_path ? opt->font_path : CPD_FONT_DEFAULT;
    FILE *f = fopen(font, "rb");
    if (!f)
        return cpd_error(CPD_ERR_RUNTIME, "render: font %s cannot be read (install fonts-dejavu-core)", font);
    fclose(f);
    return cpd_ok();
}
