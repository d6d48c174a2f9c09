/* The renderer's API (render.h), with no GL header: options are checked, the font
 * atlas is made, and a frame is laid out (render_layout.c, kept while the scene's fixed
 * geometry is unchanged), batched on the CPU (render_batch.c, render_scene_batch.c,
 * render_overlay.c) and handed to the GL side (render_gl.c) in the context the program
 * made and passed in.
 *
 * A frame is a few batched draw calls: flat 2-D geometry under the bob (heater
 * window, swing arc, rod, pivot, magnet), two sphere impostors per view (per-fragment
 * field lookup + colour map, shaders/bob.frag): the bob in the scene and its
 * magnified close-up (the inset), flat geometry over them (inset outline, colour bars,
 * strip chart) and one text batch. The inset uses the same shader, field texture,
 * colour map, range and theta as the scene's bob, so a value has the same colour in
 * both and features turn with the material frame alike. With a cutaway the scene's
 * bob keeps the surface and the inset shows a slice through the bob's centre (xy, xz
 * or yz in its material axes, README "Slices"), sampled from the whole nodal field.
 * Both insets carry the isotherms of T (Tc's when Tc is inside the temperature colour
 * range, and output.isotherms_C) as contour lines of the interpolated field, and every
 * inset has marks toward the magnet and along the motion. */
#include "curiepend/render.h"

#include <stdlib.h>
#include <string.h>

#include "render_batch.h"
#include "render_gl.h"
#include "render_layer.h"

typedef struct layout_key {
    double L_m, bob_radius_m, magnet_center_m[3], magnet_half_m[3], magnet_tilt_rad, heater_min_rad,
        heater_max_rad;
    double heater_present;
} layout_key;

struct cpdr_renderer {
    int w, h, samples, layout, cutaway;
    cpdr_font *font;
    cpdr_batch batch;
    cpdr_gl *gl;
    /* the layout depends only on the scene's fixed geometry (render_view.h) and
     * placing the inset costs ~1 ms, so it is kept while that geometry is unchanged */
    layout_key lay_key;
    cpdr_frame_layout lay;
    int lay_valid;
    int use_layer; /* the static layer (render_layer.h): on unless no_static_layer or MSAA */
    cpdr_layer layer;
};

int cpdr_available(void)
{
    return cpdr_glctx_available(CPDR_GLCTX_OSMESA) || cpdr_glctx_available(CPDR_GLCTX_EGL);
}

static cpd_status renderer_init(cpdr_renderer *r, const cpdr_options *opt, cpdr_glctx *ctx)
{
    int hud_px, label_px;
    cpdr_font_sizes(r->w, r->h, &hud_px, &label_px);
    const int sizes[2] = { hud_px, label_px };
    cpd_status st = cpdr_font_create(opt->font_path, sizes, 2, &r->font);
    if (st.code)
        return st;
    if ((st = cpdr_batch_init(&r->batch, r->w, r->h, r->cutaway, r->font)).code)
        return st;
    if ((st = cpdr_layer_init(&r->layer, &r->batch)).code)
        return st;
    /* with MSAA a pixel's samples would have to be kept, not its colour */
    r->use_layer = !opt->no_static_layer && r->samples <= 1;
    r->batch.n_isotherms = opt->n_isotherms;
    for (int i = 0; i < opt->n_isotherms; i++)
        r->batch.isotherms_C[i] = (float)opt->isotherms_C[i];
    const cpdr_gl_opts go = { .width_px = r->w,
                              .height_px = r->h,
                              .msaa_samples = r->samples,
                              .cutaway = r->cutaway,
                              .shader_dir = opt->shader_dir,
                              .font = r->font,
                              .flat_cap = r->batch.flat_cap,
                              .text_cap = r->batch.text_cap };
    return cpdr_gl_create(ctx, &go, &r->gl);
}

cpd_status cpdr_create(const cpdr_options *opt, cpdr_glctx *ctx, cpdr_renderer **out)
{
    *out = NULL;
    cpd_status st = cpdr_check_options(opt);
    if (st.code)
        return st;
    if (!ctx)
        return cpd_error(CPD_ERR_INPUT, "render: no GL context (create one with cpdr_glctx_create)");
    cpdr_renderer *r = calloc(1, sizeof *r);
    if (!r)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory (renderer)");
    r->w = opt->width_px;
    r->h = opt->height_px;
    r->samples = opt->msaa_samples < 0 ? 4 : opt->msaa_samples;
    r->layout = opt->layout;
    r->cutaway = opt->cutaway;
    st = renderer_init(r, opt, ctx);
    if (st.code) {
        cpdr_destroy(r);
        return st;
    }
    *out = r;
    return cpd_ok();
}

const char *cpdr_info(const cpdr_renderer *r)
{
    return r ? cpdr_gl_info(r->gl) : "";
}

static cpd_status check_scene(const cpdr_renderer *r, const cpd_scene *s)
{
    if (!s)
        return cpd_error(CPD_ERR_INPUT, "render: scene is NULL");
    if (s->nphi < 1 || s->ngamma < 2 || (r->cutaway && s->nr < 2))
        return cpd_error(CPD_ERR_INPUT, "render: scene grid ngamma=%d nphi=%d nr=%d too small", s->ngamma,
                         s->nphi, s->nr);
    const int need_T = r->layout != 2, need_M = r->layout != 1;
    if ((need_T && !s->surface_T_C) || (need_M && !s->surface_M_A_m))
        return cpd_error(CPD_ERR_INPUT, "render: scene has no surface field to draw");
    if (r->cutaway && ((need_T && !s->volume_T_C) || (need_M && !s->volume_M_A_m)))
        return cpd_error(CPD_ERR_INPUT, "render: scene has no volume field for the cutaway view");
    if ((need_T && !(s->T_range_C[1] > s->T_range_C[0])) ||
        (need_M && !(s->M_range_A_m[1] > s->M_range_A_m[0])))
        return cpd_error(CPD_ERR_INPUT, "render: colour range T [%g, %g] C / |M| [%g, %g] A/m is empty",
                         s->T_range_C[0], s->T_range_C[1], s->M_range_A_m[0], s->M_range_A_m[1]);
    return cpd_ok();
}

/* every scene field cpdr_layout_compute reads */
static layout_key key_of(const cpd_scene *s)
{
    layout_key k;
    memset(&k, 0, sizeof k);
    k.L_m = s->L_m;
    k.bob_radius_m = s->bob_radius_m;
    memcpy(k.magnet_center_m, s->magnet_center_m, sizeof k.magnet_center_m);
    memcpy(k.magnet_half_m, s->magnet_half_m, sizeof k.magnet_half_m);
    k.magnet_tilt_rad = s->magnet_tilt_rad;
    k.heater_min_rad = s->heater_min_rad;
    k.heater_max_rad = s->heater_max_rad;
    k.heater_present = s->heater_present;
    return k;
}

static cpd_status frame_layout(cpdr_renderer *r, const cpd_scene *s)
{
    const layout_key k = key_of(s);
    if (r->lay_valid && memcmp(&k, &r->lay_key, sizeof k) == 0)
        return cpd_ok();
    r->lay_valid = 0;
    cpd_status st = cpdr_layout_compute(r->w, r->h, r->layout, s, &r->lay);
    if (st.code)
        return st;
    r->lay_key = k;
    r->lay_valid = 1;
    return cpd_ok();
}

cpd_status cpdr_draw(cpdr_renderer *r, const cpd_scene *scene, uint8_t *rgba)
{
    if (!r || !rgba)
        return cpd_error(CPD_ERR_INPUT, "render: renderer or pixel buffer is NULL");
    cpd_status st = check_scene(r, scene);
    if (st.code)
        return st;
    if ((st = frame_layout(r, scene)).code)
        return st;
    if ((st = cpdr_batch_frame(&r->batch, &r->lay, scene)).code)
        return st;
    if (!r->use_layer)
        return cpdr_gl_draw(r->gl, &r->batch, scene, rgba);
    cpdr_layer_mode mode;
    int slot;
    if ((st = cpdr_layer_plan(&r->layer, &r->batch, &mode, &slot)).code)
        return st;
    return cpdr_gl_draw_layered(r->gl, &r->batch, scene, &r->layer, mode, slot, rgba);
}

const cpdr_batch *cpdr_renderer_batch(const cpdr_renderer *r)
{
    return &r->batch;
}

const cpdr_layer *cpdr_renderer_layer(const cpdr_renderer *r)
{
    return &r->layer;
}

const cpdr_frame_layout *cpdr_renderer_layout(const cpdr_renderer *r)
{
    return r->lay_valid ? &r->lay : NULL;
}

void cpdr_destroy(cpdr_renderer *r)
{
    if (!r)
        return;
    cpdr_gl_destroy(r->gl);
    cpdr_font_destroy(r->font);
    cpdr_batch_free(&r->batch);
    cpdr_layer_free(&r->layer);
    free(r);
}
