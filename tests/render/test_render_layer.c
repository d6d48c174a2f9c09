/* The static layer (src/render/render_layer.h) changes no pixel: sequences of frames of a
 * real run (the simulation stepped between frames, as `curiepend run` draws them) are
 * drawn by a renderer with the layer and by one without it (cpdr_options.no_static_layer),
 * and every frame must be byte-identical. The sequences cross what the layer must notice:
 * the heater turning on and off (two layers), the strip chart's theta axis growing with
 * the history, a range change mid-run (the run's ranges set at a frame, as `run` does once
 * it knows them: colour bars, tick labels and the chart's axis change at once), colour
 * ranges that change every frame (T_range = frame), the |M| layout alone, a cutaway
 * inset, and a portrait frame. The layer must also be used (frames from a layer, layers
 * drawn, frames with a stale static part redrawn in place), or the test proves nothing. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "curiepend/model.h"
#include "curiepend/render.h"
#include "curiepend/scenario.h"
#include "curiepend/scene.h"
#include "curiepend/state.h"
#include "curiepend/step.h"
#include "render_layer.h"

#define PI_D 3.14159265358979323846

typedef struct seq {
    const char *what;
    int w, h, layout, cutaway;
    cpd_range_mode T_range, M_range;
    int frames;
    int run_ranges_at; /* the frame at which the run's ranges are set (-1: never) */
} seq;

static cpdr_glctx *ctx_whole, *ctx_layer;

static cpd_status renderer(const seq *q, int no_layer, cpdr_renderer **r)
{
    cpdr_options o = { q->w, q->h, 0, q->layout, q->cutaway, CPDIO_FONT_DEFAULT, NULL, 0, { 0 }, no_layer };
    o.n_isotherms = 1;
    o.isotherms_C[0] = 357.9; /* inside the paper case's temperatures: a contour that moves */
    return cpdr_create(&o, no_layer ? ctx_whole : ctx_layer, r);
}

/* the index of the first differing byte, -1 when equal */
static long first_diff(const uint8_t *a, const uint8_t *e, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (a[i] != e[i])
            return (long)i;
    return -1;
}

/* The plan of the frame just drawn from a layer: its rectangles inside the frame and
 * pairwise disjoint (render_gl.c clears the target once, so a pixel in two would be drawn
 * twice); 1 when an inset (an unshaded bob draw) is in more than one of them (bands). */
static int check_rects(const seq *q, int k, const cpdr_layer *L, const cpdr_batch *b)
{
    int bad = 0;
    for (int i = 0; i < L->nrect; i++) {
        const cpdr_layer_rect *r = &L->rect[i];
        bad |=
            !(0 <= r->x0 && r->x0 < r->x1 && r->x1 <= q->w && 0 <= r->y0 && r->y0 < r->y1 && r->y1 <= q->h);
        for (int j = i + 1; j < L->nrect; j++) {
            const cpdr_layer_rect *e = &L->rect[j];
            bad |= r->x0 < e->x1 && e->x0 < r->x1 && r->y0 < e->y1 && e->y0 < r->y1;
        }
    }
    CHECK(!bad, "%s: frame %d: %d dirty rectangles, not disjoint inside the frame", q->what, k, L->nrect);
    /* their groups (the flat parts and text are drawn per group) disjoint too, each
     * rectangle inside one */
    bad = 0;
    for (int i = 0; i < L->ngroup; i++)
        for (int j = i + 1; j < L->ngroup; j++) {
            const cpdr_layer_rect *r = &L->group[i], *e = &L->group[j];
            bad |= r->x0 < e->x1 && e->x0 < r->x1 && r->y0 < e->y1 && e->y0 < r->y1;
        }
    for (int i = 0; i < L->nrect; i++) {
        const cpdr_layer_rect *r = &L->rect[i];
        int in = 0;
        for (int j = 0; j < L->ngroup; j++) {
            const cpdr_layer_rect *g = &L->group[j];
            in += g->x0 <= r->x0 && r->x1 <= g->x1 && g->y0 <= r->y0 && r->y1 <= g->y1;
        }
        bad |= in != 1;
    }
    CHECK(!bad && L->ngroup <= L->nrect,
          "%s: frame %d: %d groups of %d rectangles, overlapping or not one each", q->what, k, L->ngroup,
          L->nrect);
    int banded = 0;
    for (int i = 0; i < b->nbob; i++) {
        int n = 0;
        for (int j = 0; j < L->nrect; j++)
            n += !b->bob_draw[i].shade && (L->rect[j].bobs & (1u << i));
        banded |= n > 1;
    }
    return banded;
}

static void run_seq(const seq *q)
{
    cpd_scenario sc;
    cpd_scenario_defaults(&sc);
    sc.nr = 5, sc.ngamma = 9, sc.nphi = 16; /* small and quick; the frames are what is tested */
    sc.width_px = q->w, sc.height_px = q->h;
    sc.layout = (cpd_layout)q->layout;
    sc.cutaway = (cpd_cutaway)q->cutaway;
    sc.T_range = q->T_range, sc.M_range = q->M_range;
    sc.fps = 30.0;
    sc.t_end_s = q->frames / sc.fps;
    cpd_model m;
    cpd_state s;
    cpd_scene scn;
    memset(&scn, 0, sizeof scn);
    cpd_status st = cpd_model_create(&sc, &m);
    CHECK(st.code == 0, "%s: model: %s", q->what, st.msg);
    if (st.code)
        return;
    st = cpd_state_create(&m, &s);
    CHECK(st.code == 0, "%s: state: %s", q->what, st.msg);
    if (st.code) {
        cpd_model_destroy(&m);
        return;
    }
    cpdr_renderer *rw = NULL, *rl = NULL;
    st = renderer(q, 1, &rw);
    if (!st.code)
        st = renderer(q, 0, &rl);
    CHECK(st.code == 0, "%s: renderers: %s", q->what, st.msg);
    const size_t npx = (size_t)q->w * q->h * 4;
    uint8_t *a = malloc(npx), *e = malloc(npx);
    CHECK(a && e, "%s: frame buffers", q->what);
    const long every = lround(1.0 / (sc.fps * m.dt_s));
    int same = 0, heater_changes = 0, heater_prev = -1, banded = 0;
    long layered = 0;
    for (int k = 0; k < q->frames && !st.code && a && e; k++) {
        for (long i = 0; k > 0 && i < every && !st.code; i++)
            st = cpd_step(&m, &s);
        if (k == q->run_ranges_at) {
            /* as `run` once the run's extremes are known (and wider than the frames so far) */
            const double T_K[2] = { 357.5 + 273.15, 358.6 + 273.15 }, M[2] = { 0.0, 6.0e4 };
            const double th[2] = { -20.0 * PI_D / 180.0, 35.0 * PI_D / 180.0 };
            cpd_scene_set_run_ranges(&scn, T_K, M, th);
        }
        if (!st.code)
            st = cpd_scene_update(&m, &s, &scn);
        if (st.code)
            break;
        heater_changes += heater_prev >= 0 && scn.heater_on != heater_prev;
        heater_prev = scn.heater_on;
        /* fresh garbage each time: every byte must be written */
        memset(a, 0x5A ^ k, npx);
        memset(e, 0xA5 ^ k, npx);
        st = cpdr_draw(rw, &scn, e);
        if (!st.code)
            st = cpdr_draw(rl, &scn, a);
        if (st.code)
            break;
        const cpdr_layer *L = cpdr_renderer_layer(rl);
        if (L->hits + L->builds > layered) /* this frame came from a layer */
            banded += check_rects(q, k, L, cpdr_renderer_batch(rl));
        layered = L->hits + L->builds;
        const long d = first_diff(a, e, npx);
        CHECK(d < 0, "%s: frame %d differs with the layer at pixel (%ld, %ld) channel %ld: %d, whole %d",
              q->what, k, d / 4 % q->w, d / 4 / q->w, d % 4, d < 0 ? 0 : a[d], d < 0 ? 0 : e[d]);
        same += d < 0;
    }
    CHECK(st.code == 0, "%s: %s", q->what, st.msg);
    if (rl) {
        const cpdr_layer *L = cpdr_renderer_layer(rl);
        printf(
            "%s: %d frames byte-identical; with the layer %ld whole, %ld from a layer (%ld with stale parts "
            "redrawn), %ld layers drawn; heater changes %d\n",
            q->what, same, L->whole, L->hits + L->builds, L->stale, L->builds, heater_changes);
        CHECK(L->hits + L->builds >= q->frames - 6, "%s: only %ld of %d frames drawn from a layer", q->what,
              L->hits + L->builds, q->frames);
        CHECK(heater_changes >= 2 && L->builds >= 2, "%s: heater changes %d, layers drawn %ld (want 2+ each)",
              q->what, heater_changes, L->builds);
        if (q->run_ranges_at > 0 || q->T_range == CPD_RANGE_FRAME)
            CHECK(L->stale >= 1, "%s: no frame with a stale static part", q->what);
        CHECK(banded >= L->hits + L->builds - 1, "%s: the insets in bands in %d of %ld frames from a layer",
              q->what, banded, L->hits + L->builds);
    }
    free(a);
    free(e);
    cpdr_destroy(rw);
    cpdr_destroy(rl);
    cpd_scene_destroy(&scn);
    cpd_state_destroy(&s);
    cpd_model_destroy(&m);
}

int main(void)
{
    if (!cpdr_available()) {
        printf("skip: this curiepend was built without OSMesa\n");
        return 77;
    }
    cpd_status st = cpdr_glctx_create(CPDR_GLCTX_OSMESA, 640, 640, &ctx_whole);
    if (!st.code)
        st = cpdr_glctx_create(CPDR_GLCTX_OSMESA, 640, 640, &ctx_layer);
    if (st.code) {
        printf("skip: no OSMesa context on this machine: %s\n", st.msg);
        cpdr_glctx_destroy(ctx_whole);
        return 77;
    }
    const seq seqs[] = {
        { "640x360 split, run ranges from frame 24", 640, 360, 0, 0, CPD_RANGE_RUN, CPD_RANGE_RUN, 60, 24 },
        { "640x360 split, T and |M| ranges per frame", 640, 360, 0, 0, CPD_RANGE_FRAME, CPD_RANGE_FRAME, 60,
          -1 },
        { "480x270 |M| alone, cutaway xz", 480, 270, 2, 2, CPD_RANGE_SPAN, CPD_RANGE_RUN, 60, 20 },
        { "360x640 portrait, T alone, cutaway xy", 360, 640, 1, 1, CPD_RANGE_RUN, CPD_RANGE_SPAN, 60, 12 },
        /* large insets: many bands, still within the plan's rectangles (none drawn whole) */
        { "1920x1080 split, run ranges from frame 24", 1920, 1080, 0, 0, CPD_RANGE_RUN, CPD_RANGE_RUN, 60,
          24 },
    };
    for (size_t i = 0; i < sizeof seqs / sizeof seqs[0]; i++)
        run_seq(&seqs[i]);
    cpdr_glctx_destroy(ctx_layer);
    cpdr_glctx_destroy(ctx_whole);
    return check_exit("test_render_layer");
}
