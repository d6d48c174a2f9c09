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
    /* worst cases: chart columns, two colour bars (a strip per row), fixed scene parts;
     * an anti-aliased quad takes up to 30 vertices (cpdr_push_poly) */
    b->flat_cap = 30 * (w + 2 * h) + 30 * 4096;
    b->text_cap = 6 * CPDR_TEXT_GLYPH_CAP;
    b->flat = malloc((size_t)b->flat_cap * sizeof *b->flat);
    b->text = malloc((size_t)b->text_cap * sizeof *b->text);
    b->quads = malloc(CPDR_TEXT_GLYPH_CAP * sizeof *b->quads);
    b->flat_part = malloc((size_t)b->flat_cap);
    b->text_part = malloc((size_t)b->text_cap);
    if (!b->flat || !b->text || !b->quads || !b->flat_part || !b->text_part) {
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
    free(b->flat_part);
    free(b->text_part);
    b->flat = NULL;
    b->text = NULL;
    b->quads = NULL;
    b->flat_part = b->text_part = NULL;
}

static void push_vtx(cpdr_batch *b, double x, double y, cpdr_rgba8 c)
{
    if (b->flat_n >= b->flat_cap) {
        b->overflow = 1;
        return;
    }
    b->flat_part[b->flat_n] = (uint8_t)b->part;
    cpdr_flat_vtx *v = &b->flat[b->flat_n++];
    v->x = (float)x;
    v->y = (float)y;
    memcpy(v->rgba, c.c, 4);
}

static void push_tri_hard(cpdr_batch *b, const double p0[2], const double p1[2], const double p2[2],
                          cpdr_rgba8 c)
{
    push_vtx(b, p0[0], p0[1], c);
    push_vtx(b, p1[0], p1[1], c);
    push_vtx(b, p2[0], p2[1], c);
}

/* the band between two closed outlines a and e of n points (a[i] beside e[i]), with the
 * colours ca on a and ce on e */
static void push_band(cpdr_batch *b, const double a[][2], const double e[][2], int n, cpdr_rgba8 ca,
                      cpdr_rgba8 ce)
{
    for (int i = 0; i < n; i++) {
        const int k = (i + 1) % n;
        push_vtx(b, a[i][0], a[i][1], ca);
        push_vtx(b, a[k][0], a[k][1], ca);
        push_vtx(b, e[k][0], e[k][1], ce);
        push_vtx(b, a[i][0], a[i][1], ca);
        push_vtx(b, e[k][0], e[k][1], ce);
        push_vtx(b, e[i][0], e[i][1], ce);
    }
}

static cpdr_rgba8 with_alpha(cpdr_rgba8 c, double f)
{
    c.c[3] = (uint8_t)lround(c.c[3] * fmin(fmax(f, 0.0), 1.0));
    return c;
}

/* Anti-aliasing without multisampling (README "Speed": 4x MSAA was two thirds of a 720p
 * frame's draw on llvmpipe). A pixel's coverage by a straight edge is taken as
 * clamp(d + 0.5, 0, 1), d = the signed distance of the pixel centre inside the edge: exact
 * for edges along the pixel axes, within 0.05 of the box-filter coverage for any other.
 * The convex polygon is drawn shrunk by half a pixel (coverage 1) inside a one-pixel
 * fringe whose alpha falls linearly to 0 outside (the rasterizer interpolates the vertex
 * colours linearly, hence d too). The corners move along their miters (capped at
 * CPDR_AA_MITER_MAX px for sharp corners). A polygon thinner than a pixel somewhere, whose
 * shrunk outline would turn over, is drawn with hard edges instead. */
#define CPDR_AA_MITER_MAX 4.0
#define CPDR_POLY_MAX 72

void cpdr_push_poly(cpdr_batch *b, const double p[][2], int n, cpdr_rgba8 c)
{
    double q[CPDR_POLY_MAX][2], nrm[CPDR_POLY_MAX][2], in[CPDR_POLY_MAX][2], out[CPDR_POLY_MAX][2];
    int m = 0;
    for (int i = 0; i < n && m < CPDR_POLY_MAX; i++) /* drop repeated points */
        if (m == 0 || hypot(p[i][0] - q[m - 1][0], p[i][1] - q[m - 1][1]) > 1e-9) {
            q[m][0] = p[i][0];
            q[m][1] = p[i][1];
            m++;
        }
    while (m > 1 && hypot(q[m - 1][0] - q[0][0], q[m - 1][1] - q[0][1]) <= 1e-9)
        m--;
    if (m < 3)
        return;
    double area2 = 0.0;
    for (int i = 0; i < m; i++) {
        const int k = (i + 1) % m;
        area2 += q[i][0] * q[k][1] - q[k][0] * q[i][1];
    }
    if (!(fabs(area2) > 1e-12))
        return;
    const double side = area2 > 0.0 ? 1.0 : -1.0; /* the outward normal of edge (dx, dy): side (dy, -dx) */
    for (int i = 0; i < m; i++) {
        const int k = (i + 1) % m;
        const double dx = q[k][0] - q[i][0], dy = q[k][1] - q[i][1], len = hypot(dx, dy);
        nrm[i][0] = side * dy / len;
        nrm[i][1] = -side * dx / len;
    }
    for (int i = 0; i < m; i++) {
        const double *n0 = nrm[(i + m - 1) % m], *n1 = nrm[i];
        const double den = 1.0 + n0[0] * n1[0] + n0[1] * n1[1];
        /* the offset whose projection on both edge normals is 1 */
        double mx = den > 1e-6 ? (n0[0] + n1[0]) / den : n1[0],
               my = den > 1e-6 ? (n0[1] + n1[1]) / den : n1[1];
        const double ml = hypot(mx, my);
        if (ml > CPDR_AA_MITER_MAX)
            mx *= CPDR_AA_MITER_MAX / ml, my *= CPDR_AA_MITER_MAX / ml;
        in[i][0] = q[i][0] - 0.5 * mx;
        in[i][1] = q[i][1] - 0.5 * my;
        out[i][0] = q[i][0] + 0.5 * mx;
        out[i][1] = q[i][1] + 0.5 * my;
    }
    for (int i = 0; i < m; i++) {
        const int k = (i + 1) % m;
        const double ox = q[k][0] - q[i][0], oy = q[k][1] - q[i][1];
        if ((in[k][0] - in[i][0]) * ox + (in[k][1] - in[i][1]) * oy < 0.0) { /* turned over */
            for (int j = 1; j + 1 < m; j++)
                push_tri_hard(b, q[0], q[j], q[j + 1], c);
            return;
        }
    }
    for (int j = 1; j + 1 < m; j++)
        push_tri_hard(b, in[0], in[j], in[j + 1], c);
    push_band(b, (const double(*)[2])in, (const double(*)[2])out, m, c, with_alpha(c, 0.0));
}

void cpdr_push_tri(cpdr_batch *b, const double p0[2], const double p1[2], const double p2[2], cpdr_rgba8 c)
{
    const double p[3][2] = { { p0[0], p0[1] }, { p1[0], p1[1] }, { p2[0], p2[1] } };
    cpdr_push_poly(b, p, 3, c);
}

void cpdr_push_quad(cpdr_batch *b, const double p[4][2], cpdr_rgba8 c)
{
    cpdr_push_poly(b, p, 4, c);
}

void cpdr_push_fan(cpdr_batch *b, const double p[][2], int n, cpdr_rgba8 c)
{
    cpdr_push_poly(b, p, n, c);
}

void cpdr_push_rect(cpdr_batch *b, double x0, double y0, double x1, double y1, cpdr_rgba8 c)
{
    const double p[4][2] = { { x0, y0 }, { x1, y0 }, { x1, y1 }, { x0, y1 } };
    if (x0 == floor(x0) && x1 == floor(x1) && y0 == floor(y0) && y1 == floor(y1)) {
        /* on pixel edges: covers whole pixels, no fringe needed (the colour-bar strips) */
        push_tri_hard(b, p[0], p[1], p[2], c);
        push_tri_hard(b, p[0], p[2], p[3], c);
        return;
    }
    cpdr_push_poly(b, p, 4, c);
}

void cpdr_push_line(cpdr_batch *b, const double a[2], const double e[2], double width_px, cpdr_rgba8 c)
{
    const double dx = e[0] - a[0], dy = e[1] - a[1], len = hypot(dx, dy);
    if (len <= 0.0)
        return;
    /* thinner than a pixel: a pixel wide at the coverage it would have */
    const double w = fmax(width_px, 1.0);
    if (width_px < 1.0)
        c = with_alpha(c, width_px);
    const double nx = -dy / len * 0.5 * w, ny = dx / len * 0.5 * w;
    const double p[4][2] = {
        { a[0] + nx, a[1] + ny }, { e[0] + nx, e[1] + ny }, { e[0] - nx, e[1] - ny }, { a[0] - nx, a[1] - ny }
    };
    cpdr_push_poly(b, p, 4, c);
}

static int circle_segments(double radius_px)
{
    return cpdr_clampi((int)(radius_px * 2.0) + 12, 12, 64);
}

static void circle(const double c[2], double radius_px, int nseg, double out[][2])
{
    for (int i = 0; i < nseg; i++) {
        const double a = 2.0 * CPDR_PI * i / nseg;
        out[i][0] = c[0] + radius_px * cos(a);
        out[i][1] = c[1] + radius_px * sin(a);
    }
}

void cpdr_push_disc(cpdr_batch *b, const double c[2], double radius_px, cpdr_rgba8 col)
{
    const int nseg = circle_segments(radius_px);
    double p[64][2];
    circle(c, radius_px, nseg, p);
    cpdr_push_poly(b, (const double(*)[2])p, nseg, col);
}

/* the annulus radius_px -+ width_px / 2 with both circles anti-aliased like cpdr_push_poly's
 * edges (a ring thinner than a pixel: a pixel wide at its coverage) */
void cpdr_push_ring(cpdr_batch *b, const double c[2], double radius_px, double width_px, cpdr_rgba8 col)
{
    const int nseg = circle_segments(radius_px);
    const double w = fmax(width_px, 1.0);
    if (width_px < 1.0)
        col = with_alpha(col, width_px);
    const double ri = radius_px - 0.5 * w, ro = radius_px + 0.5 * w;
    double c0[64][2], c1[64][2], c2[64][2], c3[64][2];
    circle(c, fmax(ri - 0.5, 0.0), nseg, c0);
    circle(c, ri + 0.5, nseg, c1);
    circle(c, ro - 0.5, nseg, c2);
    circle(c, ro + 0.5, nseg, c3);
    const cpdr_rgba8 clear = with_alpha(col, 0.0);
    push_band(b, (const double(*)[2])c0, (const double(*)[2])c1, nseg, clear, col);
    push_band(b, (const double(*)[2])c1, (const double(*)[2])c2, nseg, col, col);
    push_band(b, (const double(*)[2])c2, (const double(*)[2])c3, nseg, col, clear);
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
            b->text_part[b->text_n] = (uint8_t)b->part;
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

void cpdr_batch_part(cpdr_batch *b, int moving)
{
    if (b->nparts >= CPDR_PARTS_MAX) {
        b->overflow = 1;
        return;
    }
    b->part = b->nparts++;
    b->part_moving[b->part] = (uint8_t)(moving != 0);
}

cpd_status cpdr_batch_frame(cpdr_batch *b, const cpdr_frame_layout *lay, const cpd_scene *s)
{
    b->flat_n = b->text_n = b->nbob = 0;
    b->overflow = 0;
    b->part = b->nparts = 0;
    cpdr_batch_part(b, 0);
    for (int i = 0; i < lay->nviews; i++)
        cpdr_batch_scene_view(b, i, &lay->view[i], s);
    b->flat_under = b->flat_n;
    for (int i = 0; i < lay->nviews; i++)
        cpdr_batch_view_overlays(b, i, &lay->view[i], s);
    cpdr_batch_part(b, 0);
    cpdr_batch_chart(b, lay, s); /* its time line and curve are a moving part */
    cpdr_batch_part(b, 1);       /* the heads-up line: time, theta, T */
    cpdr_batch_hud(b, lay, s);
    if (b->overflow || b->text_n >= b->text_cap)
        return cpd_error(CPD_ERR_RUNTIME, "render: vertex batch overflow (a bug)");
    return cpd_ok();
}
