/* The CPU side of a frame and the GL call sequence, through the recording dummy GL
 * backend (glctx_dummy.h): runs in every build with a GL header, OSMesa or not.
 * A frame is: the flat batch under the bobs, one impostor per bob and inset, the flat
 * batch over them, one text batch; every vertex lies inside the frame; only the
 * fields the layout shows are uploaded; the bob draws carry the scene's ranges. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "curiepend/glctx.h"
#include "curiepend/render.h"
#include "curiepend/scene.h"
#include "scene_fixture.h"
#include "glctx_dummy.h"
#include "render_batch.h"

#define W 640
#define H 360
#define PI_D 3.14159265358979323846

static uint8_t frame[W * H * 4];

static void check_inside(const cpdr_batch *b, const char *what)
{
    int bad = 0;
    for (int i = 0; i < b->flat_n; i++)
        bad += !(b->flat[i].x >= -0.5f && b->flat[i].x <= W + 0.5f && b->flat[i].y >= -0.5f &&
                 b->flat[i].y <= H + 0.5f);
    CHECK(bad == 0, "%s: %d flat vertices outside the %dx%d frame", what, bad, W, H);
    bad = 0;
    for (int i = 0; i < b->text_n; i++)
        bad += !(b->text[i].x >= 0.0f && b->text[i].x <= W && b->text[i].y >= 0.0f && b->text[i].y <= H);
    CHECK(bad == 0, "%s: %d glyph vertices outside the frame", what, bad);
}

static void test_layout(cpdr_glctx *ctx, int layout, int cutaway)
{
    char what[64];
    snprintf(what, sizeof what, "layout %d cutaway %d", layout, cutaway);
    const cpdr_options o = { W, H, 4, layout, cutaway, CPDIO_FONT_DEFAULT, NULL, 0, { 0 }, 0 };
    cpdr_renderer *r = NULL;
    cpd_status st = cpdr_create(&o, ctx, &r);
    CHECK(st.code == CPD_OK, "%s: cpdr_create on the dummy backend: %s", what, st.msg);
    if (st.code)
        return;
    cpd_scene s;
    st = cpd_test_scene_uniform(6, 13, 24, 20.0 * PI_D / 180.0, 300.0f, 2.0e5f, &s);
    CHECK(st.code == CPD_OK, "scene: %s", st.msg);
    cpdr_glctx_dummy_reset(ctx);
    memset(frame, 0xAB, sizeof frame);
    st = cpdr_draw(r, &s, frame);
    CHECK(st.code == CPD_OK, "%s: draw: %s", what, st.msg);
    const cpdr_dummy_log *log = cpdr_glctx_dummy_log(ctx);
    const cpdr_batch *b = cpdr_renderer_batch(r);
    const int nviews = layout == 0 ? 2 : 1;
    CHECK(b->nbob == 2 * nviews, "%s: %d bob draws, want %d", what, b->nbob, 2 * nviews);
    /* flat under, the bobs, flat over, text */
    CHECK(log->draw_calls == 3 + b->nbob, "%s: %ld draw calls, want %d", what, log->draw_calls, 3 + b->nbob);
    CHECK(log->vertices == b->flat_n + 6L * b->nbob + b->text_n, "%s: %ld vertices drawn, batches hold %d",
          what, log->vertices, b->flat_n + 6 * b->nbob + b->text_n);
    if (log->ndraws == 3 + b->nbob) {
        CHECK(log->draws[0].first == 0 && log->draws[0].count == b->flat_under, "%s: under-batch draw", what);
        for (int i = 0; i < b->nbob; i++)
            CHECK(log->draws[1 + i].first == 6 * b->bob_draw[i].quad && log->draws[1 + i].count == 6,
                  "%s: bob draw %d", what, i);
        CHECK(log->draws[1 + b->nbob].first == b->flat_under &&
                  log->draws[1 + b->nbob].count == b->flat_n - b->flat_under,
              "%s: over-batch draw", what);
        CHECK(log->draws[2 + b->nbob].program != log->draws[0].program, "%s: text uses its own program",
              what);
    }
    /* the fields drawn, and for the |M| layout alone the T field of the inset's isotherms */
    const long want_uploads = (layout != 2) * (1 + cutaway) + (layout != 1) * (1 + cutaway) +
                              (layout == 2 && b->nbob > 1 && b->bob_draw[1].nlevels > 0);
    CHECK(log->field_uploads == want_uploads, "%s: %ld field uploads, want %ld", what, log->field_uploads,
          want_uploads);
    CHECK(log->read_pixels == 1 && frame[0] == 0 && frame[sizeof frame - 1] == 0,
          "%s: one read-back into the caller's buffer", what);
    for (int i = 0; i < b->nbob; i++) {
        const cpdr_bob_draw *d = &b->bob_draw[i];
        const int mag = d->slot == CPDR_FIELD_SURF_M || d->slot == CPDR_FIELD_VOL_M;
        const float *rg = mag ? s.M_range_A_m : s.T_range_C;
        CHECK(d->range[0] == rg[0] && d->range[1] == rg[1] && d->theta_rad == (float)s.theta_rad,
              "%s: bob draw %d has the scene's range and theta", what, i);
        CHECK(d->mode == (i % 2 == 1 ? cutaway : 0), "%s: bob draw %d mode %d", what, i, d->mode);
    }
    check_inside(b, what);
    cpd_scene_destroy(&s);
    cpdr_destroy(r);
}

int main(void)
{
    if (!cpdr_glctx_available(CPDR_GLCTX_DUMMY)) {
        printf("skip: this build has no GL header, so no GL side at all\n");
        return 77;
    }
    cpdr_glctx *ctx = NULL;
    cpd_status st = cpdr_glctx_create(CPDR_GLCTX_DUMMY, W, H, &ctx);
    CHECK(st.code == CPD_OK && strcmp(cpdr_glctx_name(ctx), "dummy") == 0, "dummy context: %s", st.msg);
    if (st.code)
        return check_exit("test_render_batch");
    for (int layout = 0; layout < 3; layout++)
        for (int cutaway = 0; cutaway < 2; cutaway++)
            test_layout(ctx, layout, cutaway);
    const cpdr_options o = { W, H, 4, 0, 0, CPDIO_FONT_DEFAULT, NULL, 0, { 0 }, 0 };
    cpdr_renderer *r = NULL;
    st = cpdr_create(&o, ctx, &r);
    CHECK(st.code == CPD_OK && strstr(cpdr_info(r), "| dummy"), "info '%s'", cpdr_info(r));
    /* flat, text and four bob programs (the scene's bob; the inset without lines, with
     * the lines of its own field, of another: render_gl.c), a vertex and a fragment shader each */
    CHECK(cpdr_glctx_dummy_log(ctx)->shaders == 12, "twelve shaders compiled (%ld)",
          cpdr_glctx_dummy_log(ctx)->shaders);
    cpdr_destroy(r);
    cpdr_glctx_destroy(ctx);
    return check_exit("test_render_batch");
}
