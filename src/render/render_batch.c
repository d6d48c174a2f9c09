/* CPU vertex batching (render_batch.h): primitives, text quads and the frame's order
 * (scene under the bobs, the bobs, overlays over them, text last). No GL header. */
#include "render_batch.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int cpdr_clampi(int v, int lo, int hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

cpdr_rgba8 cpdr_col8(int r, int g, int b, int a)
{
    cpdr_rgba8 c = { { (uint8_t)r, (uint8_t)g, (uint8_t)b, (uint8_t)a } };
    return c;
}

cpdr_rgba8 cpdr_col_rgb(const int rgb[3], int a)
{
    return cpdr_col8(rgb[0], rgb[1], rgb[2], a);
}

cpd_status cpdr_batch_init(cpdr_batch *b, int w, int h, int cutaway, const cpdr_font *font)
{
    memset(b, 0, sizeof *b);
    b->w = w;
    b->h = h;
    b->cutaway = cutaway;
    b->font = font;
    /* worst cases: chart columns, two colour bars (a strip per row), fixed scene parts */
    b->flat_cap = 6 * (w + 2 * h) + 6 * 4096;
    b->text_cap = 6 * CPDR_TEXT_GLYPH_CAP;
    b->flat = malloc((size_t)b->flat_cap * sizeof *b->flat);
    b->text = malloc((size_t)b->text_cap * sizeof *b->text);
    b->quads = malloc(CPDR_TEXT_GLYPH_CAP * sizeof *b->quads);
    if (!b->flat || !b->text || !b->quads) {
        cpdr_batch_free(b);
        return cpd_error(CPD_ERR_RUNTIME, "out of memory (render batches)");
    }
    return cpd_ok();
}

void cpdr_batch_free(cpdr_batch *b)
{
    free(b->flat);
    free(b->text);
    free(b->quads);
    b->flat = NULL;
    b->text = NULL;
    b->quads = NULL;
}

static void push_vtx(cpdr_batch *b, double x, double y, cpdr_rgba8 c)
{
    if (b->flat_n >= b->flat_cap) {
        b->overflow = 1;
        return;
    }
    cpdr_flat_vtx *v = &b->flat[b->flat_n++];
    v->x = (float)x;
    v->y = (float)y;
    memcpy(v->rgba, c.c, 4);
}

void cpdr_push_tri(cpdr_batch *b, const double p0[2], const double p1[2], const double p2[2], cpdr_rgba8 c)
{
    push_vtx(b, p0[0], p0[1], c);
    push_vtx(b, p1[0], p1[1], c);
    push_vtx(b, p2[0], p2[1], c);
}

void cpdr_push_quad(cpdr_batch *b, const double p[4][2], cpdr_rgba8 c)
{
    cpdr_push_tri(b, p[0], p[1], p[2], c);
    cpdr_push_tri(b, p[0], p[2], p[3], c);
}

void cpdr_push_fan(cpdr_batch *b, const double p[][2], int n, cpdr_rgba8 c)
{
    for (int i = 1; i + 1 < n; i++)
        cpdr_push_tri(b, p[0], p[i], p[i + 1], c);
}

void cpdr_push_rect(cpdr_batch *b, double x0, double y0, double x1, double y1, cpdr_rgba8 c)
{
    const double p[4][2] = { { x0, y0 }, { x1, y0 }, { x1, y1 }, { x0, y1 } };
    cpdr_push_quad(b, p, c);
}

void cpdr_push_line(cpdr_batch *b, const double a[2], const double e[2], double width_px, cpdr_rgba8 c)
{
    const double dx = e[0] - a[0], dy = e[1] - a[1], len = hypot(dx, dy);
    if (len <= 0.0)
        return;
    const double nx = -dy / len * 0.5 * width_px, ny = dx / len * 0.5 * width_px;
    const double p[4][2] = {
        { a[0] + nx, a[1] + ny }, { e[0] + nx, e[1] + ny }, { e[0] - nx, e[1] - ny }, { a[0] - nx, a[1] - ny }
    };
    cpdr_push_quad(b, p, c);
}

static int circle_segments(double radius_px)
{
    return cpdr_clampi((int)(radius_px * 2.0) + 12, 12, 64);
}

void cpdr_push_disc(cpdr_batch *b, const double c[2], double radius_px, cpdr_rgba8 col)
{
    const int nseg = circle_segments(radius_px);
    for (int i = 0; i < nseg; i++) {
        const double a0 = 2.0 * CPDR_PI * i / nseg, a1 = 2.0 * CPDR_PI * (i + 1) / nseg;
        const double p0[2] = { c[0] + radius_px * cos(a0), c[1] + radius_px * sin(a0) };
        const double p1[2] = { c[0] + radius_px * cos(a1), c[1] + radius_px * sin(a1) };
        cpdr_push_tri(b, c, p0, p1, col);
    }
}

void cpdr_push_ring(cpdr_batch *b, const double c[2], double radius_px, double width_px, cpdr_rgba8 col)
{
    const int nseg = circle_segments(radius_px);
    for (int i = 0; i < nseg; i++) {
        const double a0 = 2.0 * CPDR_PI * i / nseg, a1 = 2.0 * CPDR_PI * (i + 1) / nseg;
        const double p0[2] = { c[0] + radius_px * cos(a0), c[1] + radius_px * sin(a0) };
        const double p1[2] = { c[0] + radius_px * cos(a1), c[1] + radius_px * sin(a1) };
        cpdr_push_line(b, p0, p1, width_px, col);
    }
}

void cpdr_push_text(cpdr_batch *b, int font, const char *s, double x, double baseline, int align,
                    cpdr_rgba8 col)
{
    int x0 = (int)lround(x);
    if (align) {
        const int w = cpdr_text_width_px(b->font, font, s);
        x0 -= align == 1 ? w / 2 : w;
    }
    const int room = (b->text_cap - b->text_n) / 6;
    const int n = cpdr_text_layout(b->font, font, s, x0, (int)lround(baseline), b->quads,
                                   room < CPDR_TEXT_GLYPH_CAP ? room : CPDR_TEXT_GLYPH_CAP);
    for (int i = 0; i < n; i++) {
        const cpdr_glyph_quad *q = &b->quads[i];
        const float v[4][4] = { { q->x0, q->y0, q->u0, q->v0 },
                                { q->x1, q->y0, q->u1, q->v0 },
                                { q->x1, q->y1, q->u1, q->v1 },
                                { q->x0, q->y1, q->u0, q->v1 } };
        static const int order[6] = { 0, 1, 2, 0, 2, 3 };
        for (int k = 0; k < 6; k++) {
            cpdr_text_vtx *t = &b->text[b->text_n++];
            t->x = v[order[k]][0];
            t->y = v[order[k]][1];
            t->u = v[order[k]][2];
            t->v = v[order[k]][3];
            memcpy(t->rgba, col.c, 4);
        }
    }
}

double cpdr_centred_baseline(const cpdr_batch *b, int font, double y)
{
    return y + 0.36 * cpdr_font_size_px(b->font, font);
}

void cpdr_field_range(const cpd_scene *s, cpdr_field f, float range[2])
{
    const float *src = f == CPDR_FIELD_MAGNETIZATION ? s->M_range_A_m : s->T_range_C;
    range[0] = src[0];
    range[1] = src[1];
}

cpd_status cpdr_batch_frame(cpdr_batch *b, const cpdr_frame_layout *lay, const cpd_scene *s)
{
    b->flat_n = b->text_n = b->nbob = 0;
    b->overflow = 0;
    for (int i = 0; i < lay->nviews; i++)
        cpdr_batch_scene_view(b, i, &lay->view[i], s);
    b->flat_under = b->flat_n;
    for (int i = 0; i < lay->nviews; i++)
        cpdr_batch_view_overlays(b, i, &lay->view[i], s);
    cpdr_batch_chart(b, lay, s);
    cpdr_batch_hud(b, lay, s);
    if (b->overflow || b->text_n >= b->text_cap)
        return cpd_error(CPD_ERR_RUNTIME, "render: vertex batch overflow (a bug)");
    return cpd_ok();
}
