/* What cpdr_create and the first cpdr_draw would refuse, found without GL (a run
 * calls it before its first file, `config` too): the options, the frame size for the
 * layout, the font file. GL-free, built in every configuration. */
#include <math.h>

#include "curiepend/render.h"
#include "curiepend/text_ft.h"
#include "render_view.h"

cpd_status cpdr_check_options(const cpdr_options *opt)
{
    if (!opt)
        return cpd_error(CPD_ERR_INPUT, "render: options are NULL");
    const int w = opt->width_px, h = opt->height_px;
    if (w < CPD_FRAME_WIDTH_MIN_PX || h < CPD_FRAME_HEIGHT_MIN_PX || w > CPD_FRAME_SIDE_MAX_PX ||
        h > CPD_FRAME_SIDE_MAX_PX)
        return cpd_error(CPD_ERR_INPUT, "render: frame size %dx%d out of range (%dx%d .. %dx%d)", w, h,
                         CPD_FRAME_WIDTH_MIN_PX, CPD_FRAME_HEIGHT_MIN_PX, CPD_FRAME_SIDE_MAX_PX,
                         CPD_FRAME_SIDE_MAX_PX);
    if (opt->layout < 0 || opt->layout > 2)
        return cpd_error(CPD_ERR_INPUT, "render: layout %d unknown (0 split, 1 temperature, 2 magnetization)",
                         opt->layout);
    if (opt->cutaway < 0 || opt->cutaway > 3)
        return cpd_error(CPD_ERR_INPUT, "render: cutaway %d unknown (0 none, 1 xy, 2 xz, 3 yz)",
                         opt->cutaway);
    if (opt->n_isotherms < 0 || opt->n_isotherms > CPD_ISOTHERMS_MAX)
        return cpd_error(CPD_ERR_INPUT, "render: %d isotherms (at most %d)", opt->n_isotherms,
                         CPD_ISOTHERMS_MAX);
    for (int i = 0; i < opt->n_isotherms; i++)
        if (!isfinite(opt->isotherms_C[i]))
            return cpd_error(CPD_ERR_INPUT, "render: isotherm %d is not a finite temperature", i + 1);
    if (opt->msaa_samples > 16)
        return cpd_error(CPD_ERR_INPUT, "render: msaa_samples %d out of range (0..16)", opt->msaa_samples);
    if (!opt->font_path || !*opt->font_path)
        return cpd_error(CPD_ERR_INPUT, "render: no font file given (the program passes one, e.g. %s)",
                         CPDIO_FONT_DEFAULT);
    return cpd_ok();
}

cpd_status cpdr_check(const cpdr_options *opt, const cpd_scene *geometry)
{
    cpd_status st = cpdr_check_options(opt);
    if (st.code)
        return st;
    if (geometry->nphi > CPDR_FIELD_TEX_MAX)
        return cpd_error(CPD_ERR_INPUT,
                         "render: mesh.nphi = %d is more than the renderer's field textures hold (%d); "
                         "a smaller mesh.nphi, or no frames (--no-frames)",
                         geometry->nphi, CPDR_FIELD_TEX_MAX);
    if (opt->cutaway && (long)geometry->nr * geometry->ngamma > CPDR_FIELD_TEX_MAX)
        return cpd_error(CPD_ERR_INPUT,
                         "render: output.cutaway = %s needs mesh.nr * mesh.ngamma = %ld <= %d (the volume "
                         "texture); a smaller mesh, or output.cutaway = none",
                         opt->cutaway == 1   ? "xy"
                         : opt->cutaway == 2 ? "xz"
                                             : "yz",
                         (long)geometry->nr * geometry->ngamma, CPDR_FIELD_TEX_MAX);
    cpdr_frame_layout lay;
    st = cpdr_layout_compute(opt->width_px, opt->height_px, opt->layout, geometry, &lay);
    if (st.code) {
        int w, h;
        if (cpdr_layout_min_size(opt->width_px, opt->height_px, opt->layout, geometry, &w, &h))
            return cpd_error(CPD_ERR_INPUT,
                             "%s; the smallest frame of this shape it lays out is %dx%d (output.width_px x "
                             "output.height_px; or another output.layout)",
                             st.msg, w, h);
        return cpd_error(CPD_ERR_INPUT,
                         "%s, nor any larger frame of this shape up to %d px (output.width_px x "
                         "output.height_px: another shape, or another output.layout)",
                         st.msg, CPD_FRAME_SIDE_MAX_PX);
    }
    return cpdio_text_check(opt->font_path);
}
