/* Line charts on the CPU (plot.h): layout, ticks, coverage-based antialiased lines,
 * FreeType text. Everything lives in a per-call context; nothing global. */
#include "plot.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "curiepend/png_write.h"

/* ---- colours ---- */

typedef struct rgb8 {
    uint8_t r, g, b;
} rgb8;

/* Okabe & Ito (2008), "Color Universal Design": distinct for the common colour-vision
 * deficiencies; yellow last because it is faint on white */
static const rgb8 palette[8] = { { 0x00, 0x72, 0xB2 }, { 0xD5, 0x5E, 0x00 }, { 0x00, 0x9E, 0x73 },
                                 { 0xCC, 0x79, 0xA7 }, { 0xE6, 0x9F, 0x00 }, { 0x56, 0xB4, 0xE9 },
                                 { 0x00, 0x00, 0x00 }, { 0xF0, 0xE4, 0x42 } };
static const rgb8 col_text = { 0x22, 0x22, 0x22 };
static const rgb8 col_frame = { 0x44, 0x44, 0x44 };
static const rgb8 col_grid = { 0xE4, 0xE4, 0xE4 };
static const rgb8 col_ref = { 0x66, 0x66, 0x66 };
static const rgb8 col_legend_border = { 0xBB, 0xBB, 0xBB };

void cpdio_plot_color(int i, uint8_t rgb[3])
{
    const rgb8 c = palette[((i % 8) + 8) % 8];
    rgb[0] = c.r, rgb[1] = c.g, rgb[2] = c.b;
}

/* ---- canvas ---- */

typedef struct canvas {
    uint8_t *rgba;
    int w, h;
} canvas;

/* alpha 0..255 over the pixel; integer arithmetic keeps the bytes reproducible */
static void blend(const canvas *c, int x, int y, rgb8 col, int a)
{
    if (x < 0 || y < 0 || x >= c->w || y >= c->h || a <= 0)
        return;
    if (a > 255)
        a = 255;
    uint8_t *p = c->rgba + ((size_t)y * (size_t)c->w + (size_t)x) * 4;
    p[0] = (uint8_t)((p[0] * (255 - a) + col.r * a + 127) / 255);
    p[1] = (uint8_t)((p[1] * (255 - a) + col.g * a + 127) / 255);
    p[2] = (uint8_t)((p[2] * (255 - a) + col.b * a + 127) / 255);
    p[3] = 255;
}

static void fill_rect(const canvas *c, int x0, int y0, int x1, int y1, rgb8 col)
{
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++)
            blend(c, x, y, col, 255);
}

/* ---- text (FreeType) ---- */

typedef struct textctx {
    FT_Library lib;
    FT_Face face;
    int size_px; /* the size last set on the face */
} textctx;

static cpd_status text_open(textctx *t, const char *path)
{
    memset(t, 0, sizeof *t);
    FILE *probe = fopen(path, "rb");
    if (!probe)
        return cpd_error(CPD_ERR_RUNTIME, "plot: font %s not found (install fonts-dejavu-core)", path);
    fclose(probe);
    if (FT_Init_FreeType(&t->lib))
        return cpd_error(CPD_ERR_RUNTIME, "plot: FreeType initialisation failed");
    if (FT_New_Face(t->lib, path, 0, &t->face)) {
        FT_Done_FreeType(t->lib);
        t->lib = NULL;
        return cpd_error(CPD_ERR_RUNTIME, "plot: font %s: FreeType cannot read it", path);
    }
    return cpd_ok();
}

static void text_close(textctx *t)
{
    if (t->face)
        FT_Done_Face(t->face);
    if (t->lib)
        FT_Done_FreeType(t->lib);
}

static int set_size(textctx *t, int px)
{
    if (t->size_px == px)
        return 0;
    if (FT_Set_Pixel_Sizes(t->face, 0, (FT_UInt)px))
        return -1;
    t->size_px = px;
    return 0;
}

/* next code point of a UTF-8 string (invalid bytes read as '?') */
static uint32_t utf8_next(const char **sp)
{
    const unsigned char *s = (const unsigned char *)*sp;
    uint32_t cp = '?';
    int n = 1;
    if (s[0] < 0x80)
        cp = s[0];
    else if ((s[0] & 0xE0) == 0xC0 && (s[1] & 0xC0) == 0x80)
        cp = ((uint32_t)(s[0] & 0x1F) << 6) | (s[1] & 0x3F), n = 2;
    else if ((s[0] & 0xF0) == 0xE0 && (s[1] & 0xC0) == 0x80 && (s[2] & 0xC0) == 0x80)
        cp = ((uint32_t)(s[0] & 0x0F) << 12) | ((uint32_t)(s[1] & 0x3F) << 6) | (s[2] & 0x3F), n = 3;
    *sp += n;
    return cp;
}

/* a line of text as an 8-bit coverage bitmap with its baseline row */
typedef struct textbm {
    uint8_t *a;
    int w, h, baseline;
} textbm;

static int sub_px(int size_px)
{
    return (int)lround(0.72 * size_px);
}

/* one pass over the string: measures (bm->a == NULL) or draws; "_{...}" is a subscript */
static int text_pass(textctx *t, const char *s, int size_px, textbm *bm)
{
    const int drop = (int)lround(0.22 * size_px);
    long pen = 0; /* 26.6 fixed point */
    int sub = 0;
    FT_UInt prev = 0;
    while (*s) {
        if (s[0] == '_' && s[1] == '{') {
            sub = 1, s += 2, prev = 0;
            continue;
        }
        if (sub && s[0] == '}') {
            sub = 0, s += 1, prev = 0;
            continue;
        }
        const uint32_t cp = utf8_next(&s);
        if (set_size(t, sub ? sub_px(size_px) : size_px))
            return -1;
        const FT_UInt gi = FT_Get_Char_Index(t->face, cp);
        if (prev && gi && FT_HAS_KERNING(t->face)) {
            FT_Vector k;
            if (!FT_Get_Kerning(t->face, prev, gi, FT_KERNING_DEFAULT, &k))
                pen += k.x;
        }
        if (FT_Load_Glyph(t->face, gi, bm->a ? FT_LOAD_RENDER : FT_LOAD_DEFAULT))
            return -1;
        const FT_GlyphSlot g = t->face->glyph;
        if (bm->a) {
            const int ox = (int)(pen >> 6) + g->bitmap_left;
            const int oy = bm->baseline + (sub ? drop : 0) - g->bitmap_top;
            for (int r = 0; r < (int)g->bitmap.rows; r++)
                for (int c = 0; c < (int)g->bitmap.width; c++) {
                    const int x = ox + c, y = oy + r;
                    if (x < 0 || y < 0 || x >= bm->w || y >= bm->h)
                        continue;
                    const int v = g->bitmap.buffer[(ptrdiff_t)r * g->bitmap.pitch + c];
                    uint8_t *d = &bm->a[(size_t)y * (size_t)bm->w + (size_t)x];
                    if (v > *d)
                        *d = (uint8_t)v;
                }
        }
        pen += g->advance.x;
        prev = gi;
    }
    return (int)((pen + 63) >> 6);
}

static cpd_status text_render(textctx *t, const char *s, int size_px, textbm *bm)
{
    memset(bm, 0, sizeof *bm);
    const int w = text_pass(t, s, size_px, bm);
    if (w < 0)
        return cpd_error(CPD_ERR_RUNTIME, "plot: FreeType cannot render \"%s\"", s);
    bm->w = w + 4; /* room for glyphs overhanging the advance */
    bm->baseline = (int)ceil(0.95 * size_px);
    bm->h = bm->baseline + (int)ceil(0.30 * size_px) + (int)lround(0.22 * size_px);
    bm->a = calloc((size_t)bm->w * (size_t)bm->h, 1);
    if (!bm->a)
        return cpd_error(CPD_ERR_RUNTIME, "plot: out of memory (text)");
    if (text_pass(t, s, size_px, bm) < 0) {
        free(bm->a);
        bm->a = NULL;
        return cpd_error(CPD_ERR_RUNTIME, "plot: FreeType cannot render \"%s\"", s);
    }
    bm->w = w; /* the advance is the width for alignment; the overhang stays in the buffer stride */
    return cpd_ok();
}

static cpd_status text_width(textctx *t, const char *s, int size_px, int *w)
{
    textbm m;
    memset(&m, 0, sizeof m);
    *w = text_pass(t, s, size_px, &m);
    return *w < 0 ? cpd_error(CPD_ERR_RUNTIME, "plot: FreeType cannot measure \"%s\"", s) : cpd_ok();
}

enum { AL_START, AL_CENTER, AL_END };

/* Draw s with its advance box aligned at (x, y): halign on x; valign on y where
 * AL_START = the top of the digits, AL_CENTER = their middle, AL_END = the baseline.
 * rotated: turned 90 degrees counter-clockwise (reads bottom to top); the alignment is
 * then of the turned box, with halign along y and valign across x. */
static cpd_status draw_text(const canvas *c, textctx *t, const char *s, int size_px, int x, int y, int halign,
                            int valign, int rotated, rgb8 col)
{
    textbm bm;
    cpd_status st = text_render(t, s, size_px, &bm);
    if (st.code)
        return st;
    const int stride = bm.w + 4;
    const int digit_h = (int)lround(0.73 * size_px);
    const int along = halign == AL_START ? 0 : halign == AL_CENTER ? bm.w / 2 : bm.w;
    const int across = valign == AL_START    ? bm.baseline - digit_h
                       : valign == AL_CENTER ? bm.baseline - digit_h / 2
                                             : bm.baseline;
    for (int r = 0; r < bm.h; r++)
        for (int q = 0; q < stride; q++) {
            const int a = bm.a[(size_t)r * (size_t)stride + (size_t)q];
            if (!a)
                continue;
            if (rotated)
                blend(c, x + (r - across), y + (along - q), col, a);
            else
                blend(c, x + (q - along), y + (r - across), col, a);
        }
    free(bm.a);
    return cpd_ok();
}

/* ---- ticks ---- */

/* the 1/2/5 x 10^k step whose interval count is nearest the target (ties: the larger step) */
static double nice_step(double span, int target)
{
    const double want = (double)(target > 0 ? target : 1);
    const double p = pow(10.0, floor(log10(span / want)));
    static const double mult[5] = { 1.0, 2.0, 5.0, 10.0, 20.0 };
    double best = p, best_err = INFINITY;
    for (int k = 0; k < 5; k++) {
        const double err = fabs(span / (mult[k] * p) - want);
        if (err <= best_err + 1e-9)
            best = mult[k] * p, best_err = err;
    }
    return best;
}

int cpdio_plot_ticks(double lo, double hi, int target, double *ticks, int cap, double *step)
{
    if (!(hi > lo) || !isfinite(lo) || !isfinite(hi)) {
        *step = 0.0;
        return 0;
    }
    const double s = nice_step(hi - lo, target);
    *step = s;
    int n = 0;
    /* k * s, not a running sum, so tick values do not drift */
    for (double k = ceil(lo / s - 1e-9); n < cap && k * s <= hi + 1e-9 * s; k += 1.0) {
        const double v = k * s;
        ticks[n++] = fabs(v) < 1e-9 * s ? 0.0 : v;
    }
    return n;
}

/* a tick label with as many decimals as the step needs and a real minus sign */
static void format_tick(double v, double step, char *buf, size_t cap)
{
    char tmp[64];
    if (step < 1e-4 || step >= 1e6) {
        snprintf(tmp, sizeof tmp, "%.3g", v);
    } else {
        int dec = 0;
        while (dec < 8 &&
               fabs(step * pow(10.0, dec) - nearbyint(step * pow(10.0, dec))) > 1e-6 * step * pow(10.0, dec))
            dec++;
        snprintf(tmp, sizeof tmp, "%.*f", dec, v);
    }
    const char *src = tmp;
    size_t o = 0;
    for (; *src && o + 4 < cap; src++) {
        if (*src == '-') {
            memcpy(buf + o, "\xE2\x88\x92", 3); /* U+2212 minus */
            o += 3;
        } else {
            buf[o++] = *src;
        }
    }
    buf[o] = 0;
}

/* ---- lines ---- */

/* coverage of the pixels of the plot area by one series or layer, kept as the maximum
 * over its segments so that joints do not darken */
typedef struct covbuf {
    float *v;
    int x0, y0, w, h; /* the plot area in canvas pixels */
} covbuf;

/* a round-capped segment of half-width hw: coverage ~ hw + 0.5 - distance (1 px ramp) */
static void cov_segment(covbuf *cb, double ax, double ay, double bx, double by, double hw)
{
    const double m = hw + 1.0;
    int i0 = (int)floor(fmin(ax, bx) - m), i1 = (int)ceil(fmax(ax, bx) + m);
    int j0 = (int)floor(fmin(ay, by) - m), j1 = (int)ceil(fmax(ay, by) + m);
    if (i0 < cb->x0)
        i0 = cb->x0;
    if (j0 < cb->y0)
        j0 = cb->y0;
    if (i1 > cb->x0 + cb->w)
        i1 = cb->x0 + cb->w;
    if (j1 > cb->y0 + cb->h)
        j1 = cb->y0 + cb->h;
    const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
    for (int j = j0; j < j1; j++)
        for (int i = i0; i < i1; i++) {
            const double px = i + 0.5 - ax, py = j + 0.5 - ay;
            double u = len2 > 0.0 ? (px * dx + py * dy) / len2 : 0.0;
            u = u < 0.0 ? 0.0 : u > 1.0 ? 1.0 : u;
            const double ex = px - u * dx, ey = py - u * dy;
            double cov = hw + 0.5 - sqrt(ex * ex + ey * ey);
            if (cov <= 0.0)
                continue;
            if (cov > 1.0)
                cov = 1.0;
            float *p = &cb->v[(size_t)(j - cb->y0) * (size_t)cb->w + (size_t)(i - cb->x0)];
            if ((float)cov > *p)
                *p = (float)cov;
        }
}

static void cov_composite(covbuf *cb, const canvas *c, rgb8 col)
{
    for (int j = 0; j < cb->h; j++)
        for (int i = 0; i < cb->w; i++) {
            float *p = &cb->v[(size_t)j * (size_t)cb->w + (size_t)i];
            if (*p > 0.0f)
                blend(c, cb->x0 + i, cb->y0 + j, col, (int)lround(*p * 255.0f));
            *p = 0.0f;
        }
}

/* a dashed straight line (reference lines) */
static void cov_dashed(covbuf *cb, double ax, double ay, double bx, double by, double hw, double dash,
                       double gap)
{
    const double len = hypot(bx - ax, by - ay);
    if (len <= 0.0)
        return;
    for (double s = 0.0; s < len; s += dash + gap) {
        const double e = fmin(s + dash, len);
        cov_segment(cb, ax + (bx - ax) * s / len, ay + (by - ay) * s / len, ax + (bx - ax) * e / len,
                    ay + (by - ay) * e / len, hw);
    }
}

/* a marker of radius r centred at (cx, cy); hw = the outline's half width */
static void cov_marker(covbuf *cb, int kind, double cx, double cy, double r, double hw)
{
    if (kind == CPDIO_MARK_CROSS) {
        const double d = r * 0.8;
        cov_segment(cb, cx - d, cy - d, cx + d, cy + d, hw);
        cov_segment(cb, cx - d, cy + d, cx + d, cy - d, hw);
        return;
    }
    const int i0 = (int)floor(cx - r - 2.0), i1 = (int)ceil(cx + r + 2.0);
    const int j0 = (int)floor(cy - r - 2.0), j1 = (int)ceil(cy + r + 2.0);
    for (int j = j0 < cb->y0 ? cb->y0 : j0; j < j1 && j < cb->y0 + cb->h; j++)
        for (int i = i0 < cb->x0 ? cb->x0 : i0; i < i1 && i < cb->x0 + cb->w; i++) {
            const double dx = i + 0.5 - cx, dy = j + 0.5 - cy;
            const double dc = hypot(dx, dy), ds = fmax(fabs(dx), fabs(dy));
            double cov = 0.0;
            if (kind == CPDIO_MARK_DISC)
                cov = r + 0.5 - dc;
            else if (kind == CPDIO_MARK_RING)
                cov = hw + 0.5 - fabs(dc - r);
            else if (kind == CPDIO_MARK_SQUARE)
                cov = 0.85 * r + 0.5 - ds;
            else if (kind == CPDIO_MARK_BOX)
                cov = hw + 0.5 - fabs(ds - 0.85 * r);
            cov = cov > 1.0 ? 1.0 : cov;
            float *p = &cb->v[(size_t)(j - cb->y0) * (size_t)cb->w + (size_t)(i - cb->x0)];
            if (cov > 0.0 && (float)cov > *p)
                *p = (float)cov;
        }
}

/* ---- validation and ranges ---- */

static cpd_status check_figure(const cpdio_plot_figure *f)
{
    if (!f)
        return cpd_error(CPD_ERR_INPUT, "plot: no figure");
    if (f->width_px < 200 || f->width_px > 8000 || f->height_px < 200 || f->height_px > 8000)
        return cpd_error(CPD_ERR_INPUT, "plot: size %dx%d px (allowed 200..8000 each)", f->width_px,
                         f->height_px);
    if (f->npanels < 1 || f->npanels > CPDIO_PLOT_MAX_PANELS || !f->panels)
        return cpd_error(CPD_ERR_INPUT, "plot: %d panels (allowed 1..%d)", f->npanels, CPDIO_PLOT_MAX_PANELS);
    if (f->x_fixed && !(isfinite(f->x_min) && isfinite(f->x_max) && f->x_max > f->x_min))
        return cpd_error(CPD_ERR_INPUT, "plot: x range %g..%g: need finite x_min < x_max", f->x_min,
                         f->x_max);
    for (int p = 0; p < f->npanels; p++) {
        const cpdio_plot_panel *pn = &f->panels[p];
        if (pn->color_offset < 0)
            return cpd_error(CPD_ERR_INPUT, "plot: panel %d: colour offset %d < 0", p + 1, pn->color_offset);
        if (pn->nseries < 1 || pn->nseries > CPDIO_PLOT_MAX_SERIES || !pn->series)
            return cpd_error(CPD_ERR_INPUT, "plot: panel %d has %d series (allowed 1..%d)", p + 1,
                             pn->nseries, CPDIO_PLOT_MAX_SERIES);
        if (pn->nrefs < 0 || pn->nrefs > CPDIO_PLOT_MAX_REFS || (pn->nrefs && !pn->refs))
            return cpd_error(CPD_ERR_INPUT, "plot: panel %d has %d reference lines (allowed 0..%d)", p + 1,
                             pn->nrefs, CPDIO_PLOT_MAX_REFS);
        if (pn->y_fixed && !(isfinite(pn->y_min) && isfinite(pn->y_max) && pn->y_max > pn->y_min))
            return cpd_error(CPD_ERR_INPUT, "plot: panel %d: y range %g..%g: need finite y_min < y_max",
                             p + 1, pn->y_min, pn->y_max);
        for (int r = 0; r < pn->nrefs; r++)
            if (!isfinite(pn->refs[r].value))
                return cpd_error(CPD_ERR_INPUT, "plot: panel %d: reference line %d is not finite", p + 1,
                                 r + 1);
        for (int s = 0; s < pn->nseries; s++) {
            const cpdio_plot_series *se = &pn->series[s];
            const char *name = se->label ? se->label : "(unlabelled)";
            if (se->n < 1 || !se->x || !se->y)
                return cpd_error(CPD_ERR_INPUT, "plot: panel %d, series %d %s: no data points", p + 1, s + 1,
                                 name);
            for (long i = 0; i < se->n; i++)
                if (!isfinite(se->x[i]) || !isfinite(se->y[i]))
                    return cpd_error(CPD_ERR_INPUT,
                                     "plot: panel %d, series %d %s: point %ld is (%g, %g), not finite", p + 1,
                                     s + 1, name, i + 1, se->x[i], se->y[i]);
        }
    }
    return cpd_ok();
}

static cpd_status x_range(const cpdio_plot_figure *f, double *lo, double *hi)
{
    if (f->x_fixed) {
        *lo = f->x_min, *hi = f->x_max;
        return cpd_ok();
    }
    *lo = INFINITY, *hi = -INFINITY;
    for (int p = 0; p < f->npanels; p++) {
        const cpdio_plot_panel *pn = &f->panels[p];
        for (int s = 0; s < pn->nseries; s++)
            for (long i = 0; i < pn->series[s].n; i++)
                *lo = fmin(*lo, pn->series[s].x[i]), *hi = fmax(*hi, pn->series[s].x[i]);
        for (int r = 0; r < pn->nrefs; r++)
            if (pn->refs[r].vertical)
                *lo = fmin(*lo, pn->refs[r].value), *hi = fmax(*hi, pn->refs[r].value);
    }
    if (!(*hi > *lo))
        return cpd_error(CPD_ERR_INPUT,
                         "plot: every x value is %g: a zero x range (need two distinct x values)", *lo);
    return cpd_ok();
}

/* data range (points inside the x range, and horizontal reference lines) plus 5 % each side */
static void y_range(const cpdio_plot_panel *pn, double xlo, double xhi, double *lo, double *hi)
{
    if (pn->y_fixed) {
        *lo = pn->y_min, *hi = pn->y_max;
        return;
    }
    *lo = INFINITY, *hi = -INFINITY;
    for (int s = 0; s < pn->nseries; s++)
        for (long i = 0; i < pn->series[s].n; i++)
            if (pn->series[s].x[i] >= xlo && pn->series[s].x[i] <= xhi)
                *lo = fmin(*lo, pn->series[s].y[i]), *hi = fmax(*hi, pn->series[s].y[i]);
    for (int r = 0; r < pn->nrefs; r++)
        if (!pn->refs[r].vertical)
            *lo = fmin(*lo, pn->refs[r].value), *hi = fmax(*hi, pn->refs[r].value);
    if (!(*hi >= *lo)) /* no point in the x range */
        *lo = 0.0, *hi = 1.0;
    if (*hi == *lo) {
        /* a constant series is still a plot: a unit-wide (or 10 %) band around it */
        const double d = *lo != 0.0 ? 0.1 * fabs(*lo) : 1.0;
        *lo -= d, *hi += d;
        return;
    }
    const double pad = 0.05 * (*hi - *lo);
    *lo -= pad, *hi += pad;
}

/* ---- layout ---- */

typedef struct sizes {
    int title, label, tick, legend, ref; /* font sizes, px */
    int pad, tick_len, panel_gap;
    double line_hw; /* half width of data lines, px */
} sizes;

static sizes figure_sizes(const cpdio_plot_figure *f)
{
    double s = fmin(f->width_px / 1200.0, f->height_px / 800.0);
    if (s < 0.5)
        s = 0.5;
    sizes z;
    z.title = (int)lround(27 * s), z.label = (int)lround(22 * s), z.tick = (int)lround(18 * s);
    z.legend = (int)lround(19 * s), z.ref = (int)lround(17 * s);
    z.pad = (int)lround(14 * s), z.tick_len = (int)lround(6 * s), z.panel_gap = (int)lround(22 * s);
    z.line_hw = 1.0 * s; /* 2 px at 1200 px wide */
    return z;
}

#define MAX_TICKS 64

typedef struct axis {
    double lo, hi, step;
    double t[MAX_TICKS];
    int n;
} axis;

static void make_axis(axis *a, double lo, double hi, int target)
{
    a->lo = lo, a->hi = hi;
    a->n = cpdio_plot_ticks(lo, hi, target, a->t, MAX_TICKS, &a->step);
}

static double map_x(const cpdio_plot_area *A, double x)
{
    return A->x0 + (x - A->x_min) / (A->x_max - A->x_min) * (A->x1 - A->x0);
}

static double map_y(const cpdio_plot_area *A, double y)
{
    return A->y0 + (A->y_max - y) / (A->y_max - A->y_min) * (A->y1 - A->y0);
}

/* ---- drawing steps ---- */

typedef struct fig_ctx {
    const cpdio_plot_figure *f;
    canvas c;
    textctx t;
    sizes z;
    covbuf cb;
    axis xa;
    axis ya[CPDIO_PLOT_MAX_PANELS];
    cpdio_plot_layout L;
    const cpdio_plot_extras *ex; /* NULL = no markers */
} fig_ctx;

/* the marks of series s in panel p, or NULL */
static const cpdio_plot_marks *marks_of(const fig_ctx *g, int p, int s)
{
    for (int k = 0; g->ex && k < g->ex->nmarks; k++)
        if (g->ex->marks[k].panel == p && g->ex->marks[k].series == s)
            return &g->ex->marks[k];
    return NULL;
}

static const char *marker_label(const fig_ctx *g, int kind)
{
    return g->ex ? g->ex->marker_labels[kind] : NULL;
}

static int pixel_of(double v, int lo, int hi) /* the pixel holding continuous coordinate v, clamped */
{
    int i = (int)floor(v);
    return i < lo ? lo : i >= hi ? hi - 1 : i;
}

static void draw_grid_and_frame(fig_ctx *g, int p)
{
    const cpdio_plot_area *A = &g->L.panel[p];
    for (int k = 0; k < g->xa.n; k++) {
        const int i = pixel_of(map_x(A, g->xa.t[k]), A->x0, A->x1);
        fill_rect(&g->c, i, A->y0, i + 1, A->y1, col_grid);
    }
    for (int k = 0; k < g->ya[p].n; k++) {
        const int j = pixel_of(map_y(A, g->ya[p].t[k]), A->y0, A->y1);
        fill_rect(&g->c, A->x0, j, A->x1, j + 1, col_grid);
    }
}

static void draw_frame_and_ticks(fig_ctx *g, int p)
{
    const cpdio_plot_area *A = &g->L.panel[p];
    const int tl = g->z.tick_len;
    fill_rect(&g->c, A->x0 - 1, A->y0 - 1, A->x1 + 1, A->y0, col_frame);
    fill_rect(&g->c, A->x0 - 1, A->y1, A->x1 + 1, A->y1 + 1, col_frame);
    fill_rect(&g->c, A->x0 - 1, A->y0 - 1, A->x0, A->y1 + 1, col_frame);
    fill_rect(&g->c, A->x1, A->y0 - 1, A->x1 + 1, A->y1 + 1, col_frame);
    for (int k = 0; k < g->xa.n; k++) {
        const int i = pixel_of(map_x(A, g->xa.t[k]), A->x0, A->x1);
        fill_rect(&g->c, i, A->y1 + 1, i + 1, A->y1 + 1 + tl, col_frame);
    }
    for (int k = 0; k < g->ya[p].n; k++) {
        const int j = pixel_of(map_y(A, g->ya[p].t[k]), A->y0, A->y1);
        fill_rect(&g->c, A->x0 - 1 - tl, j, A->x0 - 1, j + 1, col_frame);
    }
}

static cpd_status draw_tick_labels(fig_ctx *g, int p)
{
    const cpdio_plot_area *A = &g->L.panel[p];
    char buf[96];
    cpd_status st = cpd_ok();
    for (int k = 0; !st.code && k < g->ya[p].n; k++) {
        format_tick(g->ya[p].t[k], g->ya[p].step, buf, sizeof buf);
        const int j = pixel_of(map_y(A, g->ya[p].t[k]), A->y0, A->y1);
        st = draw_text(&g->c, &g->t, buf, g->z.tick, A->x0 - 1 - g->z.tick_len - g->z.pad / 2, j, AL_END,
                       AL_CENTER, 0, col_text);
    }
    if (p != g->f->npanels - 1)
        return st;
    for (int k = 0; !st.code && k < g->xa.n; k++) {
        format_tick(g->xa.t[k], g->xa.step, buf, sizeof buf);
        const int i = pixel_of(map_x(A, g->xa.t[k]), A->x0, A->x1);
        st = draw_text(&g->c, &g->t, buf, g->z.tick, i, A->y1 + 1 + g->z.tick_len + g->z.pad / 2, AL_CENTER,
                       AL_START, 0, col_text);
    }
    return st;
}

static cpd_status draw_refs(fig_ctx *g, int p)
{
    const cpdio_plot_area *A = &g->L.panel[p];
    const cpdio_plot_panel *pn = &g->f->panels[p];
    const double hw = 0.75 * g->z.line_hw, dash = 9.0 * g->z.line_hw, gap = 6.0 * g->z.line_hw;
    for (int r = 0; r < pn->nrefs; r++) {
        const cpdio_plot_ref *rf = &pn->refs[r];
        if (rf->vertical) {
            const double x = map_x(A, rf->value);
            cov_dashed(&g->cb, x, A->y0, x, A->y1, hw, dash, gap);
        } else {
            const double y = map_y(A, rf->value);
            cov_dashed(&g->cb, A->x0, y, A->x1, y, hw, dash, gap);
        }
    }
    cov_composite(&g->cb, &g->c, col_ref);
    cpd_status st = cpd_ok();
    for (int r = 0; !st.code && r < pn->nrefs; r++) {
        const cpdio_plot_ref *rf = &pn->refs[r];
        if (!rf->label)
            continue;
        int w;
        if ((st = text_width(&g->t, rf->label, g->z.ref, &w)).code)
            return st;
        if (rf->vertical) {
            /* beside the line near the top, on whichever side has room */
            const int x = (int)lround(map_x(A, rf->value));
            const int left = x + g->z.pad / 2 + w > A->x1 - 2;
            st = draw_text(&g->c, &g->t, rf->label, g->z.ref, left ? x - g->z.pad / 2 : x + g->z.pad / 2,
                           A->y0 + g->z.pad / 2, left ? AL_END : AL_START, AL_START, 0, col_ref);
        } else {
            const int y = (int)lround(map_y(A, rf->value));
            st = draw_text(&g->c, &g->t, rf->label, g->z.ref, A->x1 - g->z.pad / 2, y - g->z.pad / 3, AL_END,
                           AL_END, 0, col_ref);
        }
    }
    return st;
}

static void draw_series(fig_ctx *g, int p)
{
    const cpdio_plot_area *A = &g->L.panel[p];
    const cpdio_plot_panel *pn = &g->f->panels[p];
    for (int s = 0; s < pn->nseries; s++) {
        const cpdio_plot_series *se = &pn->series[s];
        const cpdio_plot_marks *mk = marks_of(g, p, s);
        if (se->n == 1 && !mk)
            cov_segment(&g->cb, map_x(A, se->x[0]), map_y(A, se->y[0]), map_x(A, se->x[0]),
                        map_y(A, se->y[0]), 2.0 * g->z.line_hw);
        for (long i = 1; i < se->n && !(mk && mk->markers_only); i++)
            cov_segment(&g->cb, map_x(A, se->x[i - 1]), map_y(A, se->y[i - 1]), map_x(A, se->x[i]),
                        map_y(A, se->y[i]), g->z.line_hw);
        cov_composite(&g->cb, &g->c, palette[(s + pn->color_offset) % 8]);
        for (long i = 0; mk && mk->marker && i < se->n; i++)
            if (mk->marker[i] > CPDIO_MARK_NONE && mk->marker[i] < CPDIO_MARK_COUNT)
                cov_marker(&g->cb, mk->marker[i], map_x(A, se->x[i]), map_y(A, se->y[i]), 5.0 * g->z.line_hw,
                           g->z.line_hw);
        cov_composite(&g->cb, &g->c, palette[(s + pn->color_offset) % 8]);
    }
}

/* how much of the data a legend box at (bx, by, bw, bh) would hide: samples along
 * every segment, every few pixels */
static long legend_overlap(const fig_ctx *g, int p, int bx, int by, int bw, int bh)
{
    const cpdio_plot_area *A = &g->L.panel[p];
    const cpdio_plot_panel *pn = &g->f->panels[p];
    long hits = 0;
    for (int s = 0; s < pn->nseries; s++) {
        const cpdio_plot_series *se = &pn->series[s];
        for (long i = 0; i < se->n; i++) {
            const double ax = map_x(A, se->x[i > 0 ? i - 1 : 0]), ay = map_y(A, se->y[i > 0 ? i - 1 : 0]);
            const double qx = map_x(A, se->x[i]), qy = map_y(A, se->y[i]);
            const int m = 1 + (int)fmin(hypot(qx - ax, qy - ay) / 3.0, 2000.0);
            for (int k = 0; k < m; k++) {
                const double u = (double)(k + 1) / m, x = ax + (qx - ax) * u, y = ay + (qy - ay) * u;
                hits += x >= bx - 4 && x < bx + bw + 4 && y >= by - 4 && y < by + bh + 4;
            }
        }
    }
    /* reference lines (and their labels near them) count like data */
    for (int r = 0; r < pn->nrefs; r++) {
        const int vert = pn->refs[r].vertical;
        const double at = vert ? map_x(A, pn->refs[r].value) : map_y(A, pn->refs[r].value);
        const int crosses = vert ? at >= bx - 40 && at < bx + bw + 40 : at >= by - 20 && at < by + bh + 20;
        if (crosses)
            hits += vert ? bh / 3 : bw / 3;
    }
    return hits;
}

static cpd_status draw_legend(fig_ctx *g, int p)
{
    const cpdio_plot_area *A = &g->L.panel[p];
    const cpdio_plot_panel *pn = &g->f->panels[p];
    const sizes *z = &g->z;
    int nl = 0, wmax = 0;
    cpd_status st = cpd_ok();
    for (int s = 0; s < pn->nseries; s++) {
        if (!pn->series[s].label)
            continue;
        int w;
        if ((st = text_width(&g->t, pn->series[s].label, z->legend, &w)).code)
            return st;
        wmax = w > wmax ? w : wmax;
        nl++;
    }
    for (int k = 1; p == 0 && k < CPDIO_MARK_COUNT; k++) {
        if (!marker_label(g, k))
            continue;
        int w;
        if ((st = text_width(&g->t, marker_label(g, k), z->legend, &w)).code)
            return st;
        wmax = w > wmax ? w : wmax;
        nl++;
    }
    if (!nl)
        return st;
    const int sample = (int)lround(2.0 * z->legend), row = (int)lround(1.45 * z->legend);
    const int bw = z->pad + sample + z->pad / 2 + wmax + z->pad, bh = nl * row + z->pad;
    const int m = z->pad;
    const int cx[4] = { A->x1 - m - bw, A->x0 + m, A->x1 - m - bw, A->x0 + m };
    const int cy[4] = { A->y0 + m, A->y0 + m, A->y1 - m - bh, A->y1 - m - bh };
    int best = 0;
    long best_hits = -1;
    for (int k = 0; k < 4; k++) {
        const long h = legend_overlap(g, p, cx[k], cy[k], bw, bh);
        if (best_hits < 0 || h < best_hits)
            best = k, best_hits = h;
    }
    const int bx = cx[best], by = cy[best];
    fill_rect(&g->c, bx, by, bx + bw, by + bh, (rgb8){ 255, 255, 255 });
    fill_rect(&g->c, bx, by, bx + bw, by + 1, col_legend_border);
    fill_rect(&g->c, bx, by + bh - 1, bx + bw, by + bh, col_legend_border);
    fill_rect(&g->c, bx, by, bx + 1, by + bh, col_legend_border);
    fill_rect(&g->c, bx + bw - 1, by, bx + bw, by + bh, col_legend_border);
    int k = 0;
    for (int s = 0; !st.code && s < pn->nseries; s++) {
        if (!pn->series[s].label)
            continue;
        const int yc = by + z->pad / 2 + k * row + row / 2;
        cov_segment(&g->cb, bx + z->pad, yc, bx + z->pad + sample, yc, z->line_hw * 1.25);
        cov_composite(&g->cb, &g->c, palette[(s + pn->color_offset) % 8]);
        st = draw_text(&g->c, &g->t, pn->series[s].label, z->legend, bx + z->pad + sample + z->pad / 2, yc,
                       AL_START, AL_CENTER, 0, col_text);
        k++;
    }
    for (int mk = 1; !st.code && p == 0 && mk < CPDIO_MARK_COUNT; mk++) {
        if (!marker_label(g, mk))
            continue;
        const int yc = by + z->pad / 2 + k * row + row / 2;
        cov_marker(&g->cb, mk, bx + z->pad + sample / 2.0, yc, 5.0 * z->line_hw, z->line_hw);
        cov_composite(&g->cb, &g->c, col_text);
        st = draw_text(&g->c, &g->t, marker_label(g, mk), z->legend, bx + z->pad + sample + z->pad / 2, yc,
                       AL_START, AL_CENTER, 0, col_text);
        k++;
    }
    return st;
}

/* margins from the text sizes: the y tick labels' widest, the rotated y label, the x
 * ticks and label below, the title above */
static cpd_status layout(fig_ctx *g)
{
    const cpdio_plot_figure *f = g->f;
    const sizes *z = &g->z;
    double xlo, xhi;
    cpd_status st = x_range(f, &xlo, &xhi);
    if (st.code)
        return st;
    const int target_x = f->width_px >= 900 ? 8 : 5;
    make_axis(&g->xa, xlo, xhi, target_x);
    int tick_w = 0;
    char buf[96];
    const double avail_h = f->height_px / (double)f->npanels;
    const int target_y = avail_h >= 500 ? 7 : avail_h >= 300 ? 5 : 4;
    for (int p = 0; p < f->npanels; p++) {
        double lo, hi;
        y_range(&f->panels[p], xlo, xhi, &lo, &hi);
        make_axis(&g->ya[p], lo, hi, target_y);
        for (int k = 0; k < g->ya[p].n; k++) {
            int w;
            format_tick(g->ya[p].t[k], g->ya[p].step, buf, sizeof buf);
            if ((st = text_width(&g->t, buf, z->tick, &w)).code)
                return st;
            tick_w = w > tick_w ? w : tick_w;
        }
    }
    const int label_line = (int)lround(1.2 * z->label);
    const int left = z->pad + label_line + z->pad + tick_w + z->pad / 2 + z->tick_len + 1;
    const int right = (int)lround(2.2 * z->pad);
    const int top = f->title ? z->pad + (int)lround(1.35 * z->title) + z->pad / 2 : 2 * z->pad;
    const int bottom = z->tick_len + z->pad / 2 + (int)lround(1.1 * z->tick) + z->pad / 2 +
                       (f->x_label ? label_line : 0) + z->pad;
    const int ph = (f->height_px - top - bottom - (f->npanels - 1) * z->panel_gap) / f->npanels;
    if (ph < 40 || f->width_px - left - right < 60)
        return cpd_error(CPD_ERR_INPUT, "plot: %dx%d px is too small for %d panels", f->width_px,
                         f->height_px, f->npanels);
    g->L.npanels = f->npanels;
    for (int p = 0; p < f->npanels; p++) {
        cpdio_plot_area *A = &g->L.panel[p];
        A->x0 = left, A->x1 = f->width_px - right;
        A->y0 = top + p * (ph + z->panel_gap), A->y1 = A->y0 + ph;
        A->x_min = xlo, A->x_max = xhi, A->y_min = g->ya[p].lo, A->y_max = g->ya[p].hi;
    }
    return cpd_ok();
}

static cpd_status draw_labels(fig_ctx *g)
{
    const cpdio_plot_figure *f = g->f;
    const sizes *z = &g->z;
    cpd_status st = cpd_ok();
    const cpdio_plot_area *first = &g->L.panel[0], *last = &g->L.panel[f->npanels - 1];
    if (f->title)
        st = draw_text(&g->c, &g->t, f->title, z->title, (first->x0 + first->x1) / 2,
                       z->pad + (int)lround(0.95 * z->title), AL_CENTER, AL_END, 0, col_text);
    if (!st.code && f->x_label)
        st = draw_text(&g->c, &g->t, f->x_label, z->label, (last->x0 + last->x1) / 2,
                       f->height_px - z->pad - z->label / 4, AL_CENTER, AL_END, 0, col_text);
    for (int p = 0; !st.code && p < f->npanels; p++) {
        const cpdio_plot_area *A = &g->L.panel[p];
        if (f->panels[p].y_label)
            st =
                draw_text(&g->c, &g->t, f->panels[p].y_label, z->label, z->pad + (int)lround(0.95 * z->label),
                          (A->y0 + A->y1) / 2, AL_CENTER, AL_END, 1, col_text);
    }
    return st;
}

cpd_status cpdio_plot_draw(const cpdio_plot_figure *fig, uint8_t *rgba, cpdio_plot_layout *out_layout)
{
    return cpdio_plot_draw_ex(fig, NULL, rgba, out_layout);
}

cpd_status cpdio_plot_draw_ex(const cpdio_plot_figure *fig, const cpdio_plot_extras *ex, uint8_t *rgba,
                              cpdio_plot_layout *out_layout)
{
    cpd_status st = check_figure(fig);
    if (st.code)
        return st;
    fig_ctx *g = calloc(1, sizeof *g);
    if (!g)
        return cpd_error(CPD_ERR_RUNTIME, "plot: out of memory");
    g->f = fig;
    g->ex = ex;
    g->c = (canvas){ rgba, fig->width_px, fig->height_px };
    g->z = figure_sizes(fig);
    memset(rgba, 255, (size_t)fig->width_px * (size_t)fig->height_px * 4);
    st = text_open(&g->t, fig->font_path ? fig->font_path : CPDIO_PLOT_FONT_DEFAULT);
    if (!st.code)
        st = layout(g);
    if (!st.code) {
        /* one coverage buffer sized to the figure: legends and labels use it too */
        g->cb = (covbuf){ calloc((size_t)fig->width_px * (size_t)fig->height_px, sizeof(float)), 0, 0,
                          fig->width_px, fig->height_px };
        if (!g->cb.v)
            st = cpd_error(CPD_ERR_RUNTIME, "plot: out of memory (%dx%d)", fig->width_px, fig->height_px);
    }
    for (int p = 0; !st.code && p < fig->npanels; p++) {
        const cpdio_plot_area *A = &g->L.panel[p];
        covbuf full = g->cb;
        /* data and reference lines are clipped to the plot area */
        g->cb = (covbuf){ full.v, A->x0, A->y0, A->x1 - A->x0, A->y1 - A->y0 };
        draw_grid_and_frame(g, p);
        st = draw_refs(g, p);
        if (!st.code)
            draw_series(g, p);
        g->cb = full;
        if (!st.code) {
            draw_frame_and_ticks(g, p);
            st = draw_tick_labels(g, p);
        }
        if (!st.code)
            st = draw_legend(g, p);
    }
    if (!st.code)
        st = draw_labels(g);
    if (!st.code && out_layout)
        *out_layout = g->L;
    free(g->cb.v);
    text_close(&g->t);
    free(g);
    return st;
}

cpd_status cpdio_plot_write_png(const char *path, const cpdio_plot_figure *fig)
{
    return cpdio_plot_write_png_ex(path, fig, NULL);
}

cpd_status cpdio_plot_write_png_ex(const char *path, const cpdio_plot_figure *fig,
                                   const cpdio_plot_extras *ex)
{
    cpd_status st = check_figure(fig);
    if (st.code)
        return st;
    uint8_t *rgba = malloc((size_t)fig->width_px * (size_t)fig->height_px * 4);
    if (!rgba)
        return cpd_error(CPD_ERR_RUNTIME, "plot: out of memory (%dx%d)", fig->width_px, fig->height_px);
    st = cpdio_plot_draw_ex(fig, ex, rgba, NULL);
    /* line art compresses well with every filter and the best zlib level */
    const cpdio_png_opts o = { 9, 2 };
    if (!st.code)
        st = cpdio_png_write(path, rgba, fig->width_px, fig->height_px, &o);
    free(rgba);
    return st;
}

/* ---- heat maps ---- */

/* viridis (van der Walt & Smith, matplotlib), 9 anchors, linear between them */
static rgb8 viridis(double u)
{
    static const rgb8 a[9] = { { 68, 1, 84 },    { 71, 44, 122 },  { 59, 81, 139 },
                               { 44, 113, 142 }, { 33, 144, 141 }, { 39, 173, 129 },
                               { 92, 200, 99 },  { 170, 220, 50 }, { 253, 231, 37 } };
    u = u < 0.0 ? 0.0 : u > 1.0 ? 1.0 : u;
    const double f = u * 8.0;
    const int k = f >= 8.0 ? 7 : (int)f;
    const double w = f - k;
    return (rgb8){ (uint8_t)lround(a[k].r + w * (a[k + 1].r - a[k].r)),
                   (uint8_t)lround(a[k].g + w * (a[k + 1].g - a[k].g)),
                   (uint8_t)lround(a[k].b + w * (a[k + 1].b - a[k].b)) };
}

static cpd_status check_centres(const double *c, int n, const char *what)
{
    if (n < 1 || n > 1000 || !c)
        return cpd_error(CPD_ERR_INPUT, "heat map: %d %s values (allowed 1..1000)", n, what);
    for (int i = 0; i < n; i++)
        if (!isfinite(c[i]) || (i > 0 && !(c[i] > c[i - 1])))
            return cpd_error(CPD_ERR_INPUT, "heat map: %s value %d (%g) is not finite or not increasing",
                             what, i + 1, c[i]);
    return cpd_ok();
}

static cpd_status check_heatmap(const cpdio_plot_heatmap *h)
{
    if (!h || h->width_px < 200 || h->width_px > 8000 || h->height_px < 200 || h->height_px > 8000)
        return cpd_error(CPD_ERR_INPUT, "heat map: size %dx%d px (allowed 200..8000 each)",
                         h ? h->width_px : 0, h ? h->height_px : 0);
    cpd_status st = check_centres(h->x, h->nx, "x");
    if (!st.code)
        st = check_centres(h->y, h->ny, "y");
    if (!st.code && !h->value)
        st = cpd_error(CPD_ERR_INPUT, "heat map: no values");
    for (long k = 0; !st.code && k < (long)h->nx * h->ny; k++)
        if (isinf(h->value[k]))
            st = cpd_error(CPD_ERR_INPUT, "heat map: cell %ld is infinite", k);
    return st;
}

/* cell edges halfway between centres, the outer ones half a spacing out */
static void cell_edges(const double *c, int n, double *e)
{
    if (n == 1) {
        const double d = c[0] != 0.0 ? 0.1 * fabs(c[0]) : 0.5;
        e[0] = c[0] - d, e[1] = c[0] + d;
        return;
    }
    for (int i = 1; i < n; i++)
        e[i] = 0.5 * (c[i - 1] + c[i]);
    e[0] = c[0] - (e[1] - c[0]);
    e[n] = c[n - 1] + (c[n - 1] - e[n - 1]);
}

static void value_range(const cpdio_plot_heatmap *h, double *lo, double *hi)
{
    *lo = INFINITY, *hi = -INFINITY;
    for (long k = 0; k < (long)h->nx * h->ny; k++)
        if (isfinite(h->value[k]))
            *lo = fmin(*lo, h->value[k]), *hi = fmax(*hi, h->value[k]);
    if (!(*hi >= *lo))
        *lo = 0.0, *hi = 1.0;
    if (*hi == *lo) {
        const double d = *lo != 0.0 ? 0.1 * fabs(*lo) : 1.0;
        *lo -= d, *hi += d;
    }
}

typedef struct heat_ctx {
    fig_ctx g; /* the line chart's context, one panel: frame, ticks and labels are shared */
    cpdio_plot_figure fake;
    cpdio_plot_panel panel;
    const cpdio_plot_heatmap *h;
    double *xe, *ye;
    axis va; /* the colour bar's axis */
    int bar_x0, bar_x1, legend_y;
} heat_ctx;

static cpd_status widest_tick(heat_ctx *c, const axis *a, int *w)
{
    char buf[96];
    *w = 0;
    for (int k = 0; k < a->n; k++) {
        int tw;
        format_tick(a->t[k], a->step, buf, sizeof buf);
        cpd_status st = text_width(&c->g.t, buf, c->g.z.tick, &tw);
        if (st.code)
            return st;
        *w = tw > *w ? tw : *w;
    }
    return cpd_ok();
}

static cpd_status heat_layout(heat_ctx *c)
{
    const cpdio_plot_heatmap *h = c->h;
    const sizes *z = &c->g.z;
    cell_edges(h->x, h->nx, c->xe);
    cell_edges(h->y, h->ny, c->ye);
    make_axis(&c->g.xa, c->xe[0], c->xe[h->nx], h->width_px >= 900 ? 8 : 5);
    make_axis(&c->g.ya[0], c->ye[0], c->ye[h->ny], h->height_px >= 700 ? 7 : 5);
    double vlo, vhi;
    value_range(h, &vlo, &vhi);
    make_axis(&c->va, vlo, vhi, 6);
    int yw, vw;
    cpd_status st = widest_tick(c, &c->g.ya[0], &yw);
    if (!st.code)
        st = widest_tick(c, &c->va, &vw);
    if (st.code)
        return st;
    const int label_line = (int)lround(1.2 * z->label), bar_w = (int)lround(2.2 * z->pad);
    const int left = z->pad + label_line + z->pad + yw + z->pad / 2 + z->tick_len + 1;
    const int right = 2 * z->pad + bar_w + z->tick_len + z->pad / 2 + vw + z->pad + label_line + z->pad / 2;
    int has_legend = 0;
    for (int k = 1; k < CPDIO_MARK_COUNT; k++)
        has_legend |= h->marker_labels[k] != NULL;
    const int title_h = h->title ? z->pad + (int)lround(1.35 * z->title) : z->pad;
    c->legend_y = title_h + (int)lround(0.9 * z->legend);
    const int top = title_h + (has_legend ? (int)lround(1.9 * z->legend) : z->pad);
    const int bottom = z->tick_len + z->pad / 2 + (int)lround(1.1 * z->tick) + z->pad / 2 +
                       (h->x_label ? label_line : 0) + z->pad;
    cpdio_plot_area *A = &c->g.L.panel[0];
    A->x0 = left, A->x1 = h->width_px - right, A->y0 = top, A->y1 = h->height_px - bottom;
    if (A->x1 - A->x0 < 60 || A->y1 - A->y0 < 60)
        return cpd_error(CPD_ERR_INPUT, "heat map: %dx%d px is too small", h->width_px, h->height_px);
    A->x_min = c->xe[0], A->x_max = c->xe[h->nx], A->y_min = c->ye[0], A->y_max = c->ye[h->ny];
    c->g.L.npanels = 1;
    c->bar_x0 = A->x1 + 2 * z->pad, c->bar_x1 = c->bar_x0 + bar_w;
    return cpd_ok();
}

static void heat_cells(heat_ctx *c)
{
    const cpdio_plot_heatmap *h = c->h;
    const cpdio_plot_area *A = &c->g.L.panel[0];
    for (int j = 0; j < h->ny; j++)
        for (int i = 0; i < h->nx; i++) {
            const double v = h->value[(size_t)j * (size_t)h->nx + (size_t)i];
            const rgb8 col =
                isnan(v) ? (rgb8){ 0xD0, 0xD0, 0xD0 } : viridis((v - c->va.lo) / (c->va.hi - c->va.lo));
            const int x0 = (int)lround(map_x(A, c->xe[i])), x1 = (int)lround(map_x(A, c->xe[i + 1]));
            const int y0 = (int)lround(map_y(A, c->ye[j + 1])), y1 = (int)lround(map_y(A, c->ye[j]));
            fill_rect(&c->g.c, x0, y0, x1, y1, col);
        }
}

/* a marker: a white halo, then the black shape */
static void heat_marker(heat_ctx *c, int kind, double x, double y, double r)
{
    const double hw = fmax(0.8, 0.16 * r);
    cov_marker(&c->g.cb, kind, x, y, r + 1.5 * hw, 2.5 * hw);
    if (kind == CPDIO_MARK_DISC || kind == CPDIO_MARK_SQUARE)
        cov_marker(&c->g.cb, kind, x, y, r + 1.5 * hw, hw);
    cov_composite(&c->g.cb, &c->g.c, (rgb8){ 255, 255, 255 });
    cov_marker(&c->g.cb, kind, x, y, r, hw);
    cov_composite(&c->g.cb, &c->g.c, (rgb8){ 0, 0, 0 });
}

static void heat_markers(heat_ctx *c)
{
    const cpdio_plot_heatmap *h = c->h;
    const cpdio_plot_area *A = &c->g.L.panel[0];
    if (!h->marker)
        return;
    const double cw = (A->x1 - A->x0) / (double)h->nx, ch = (A->y1 - A->y0) / (double)h->ny;
    const double r = fmin(7.0 * c->g.z.line_hw, 0.28 * fmin(cw, ch));
    for (int j = 0; j < h->ny; j++)
        for (int i = 0; i < h->nx; i++) {
            const int kind = h->marker[(size_t)j * (size_t)h->nx + (size_t)i];
            if (kind > CPDIO_MARK_NONE && kind < CPDIO_MARK_COUNT)
                heat_marker(c, kind, map_x(A, h->x[i]), map_y(A, h->y[j]), r);
        }
}

static cpd_status heat_bar(heat_ctx *c)
{
    const cpdio_plot_area *A = &c->g.L.panel[0];
    const sizes *z = &c->g.z;
    for (int y = A->y0; y < A->y1; y++)
        fill_rect(&c->g.c, c->bar_x0, y, c->bar_x1, y + 1,
                  viridis((A->y1 - 0.5 - y) / (double)(A->y1 - A->y0)));
    fill_rect(&c->g.c, c->bar_x0 - 1, A->y0 - 1, c->bar_x1 + 1, A->y0, col_frame);
    fill_rect(&c->g.c, c->bar_x0 - 1, A->y1, c->bar_x1 + 1, A->y1 + 1, col_frame);
    fill_rect(&c->g.c, c->bar_x0 - 1, A->y0, c->bar_x0, A->y1, col_frame);
    fill_rect(&c->g.c, c->bar_x1, A->y0, c->bar_x1 + 1, A->y1, col_frame);
    cpd_status st = cpd_ok();
    char buf[96];
    int vw = 0;
    for (int k = 0; !st.code && k < c->va.n; k++) {
        const double u = (c->va.t[k] - c->va.lo) / (c->va.hi - c->va.lo);
        const int j = pixel_of(A->y1 - u * (A->y1 - A->y0), A->y0, A->y1);
        fill_rect(&c->g.c, c->bar_x1 + 1, j, c->bar_x1 + 1 + z->tick_len, j + 1, col_frame);
        format_tick(c->va.t[k], c->va.step, buf, sizeof buf);
        int w;
        if ((st = text_width(&c->g.t, buf, z->tick, &w)).code)
            return st;
        vw = w > vw ? w : vw;
        st = draw_text(&c->g.c, &c->g.t, buf, z->tick, c->bar_x1 + 1 + z->tick_len + z->pad / 2, j, AL_START,
                       AL_CENTER, 0, col_text);
    }
    if (!st.code && c->h->value_label)
        st = draw_text(&c->g.c, &c->g.t, c->h->value_label, z->label,
                       c->bar_x1 + 1 + z->tick_len + z->pad / 2 + vw + z->pad, (A->y0 + A->y1) / 2, AL_CENTER,
                       AL_START, 1, col_text);
    return st;
}

/* the marker shapes in one row under the title */
static cpd_status heat_legend(heat_ctx *c)
{
    const sizes *z = &c->g.z;
    const cpdio_plot_area *A = &c->g.L.panel[0];
    int total = 0, w[CPDIO_MARK_COUNT] = { 0 };
    const int sym = (int)lround(1.4 * z->legend), gap = (int)lround(1.5 * z->legend);
    cpd_status st = cpd_ok();
    for (int k = 1; !st.code && k < CPDIO_MARK_COUNT; k++)
        if (c->h->marker_labels[k]) {
            st = text_width(&c->g.t, c->h->marker_labels[k], z->legend, &w[k]);
            total += (total ? gap : 0) + sym + w[k];
        }
    int x = (A->x0 + A->x1) / 2 - total / 2;
    for (int k = 1; !st.code && k < CPDIO_MARK_COUNT; k++) {
        if (!c->h->marker_labels[k])
            continue;
        heat_marker(c, k, x + 0.35 * sym, c->legend_y, 0.32 * z->legend);
        st = draw_text(&c->g.c, &c->g.t, c->h->marker_labels[k], z->legend, x + sym, c->legend_y, AL_START,
                       AL_CENTER, 0, col_text);
        x += sym + w[k] + gap;
    }
    return st;
}

static cpd_status heat_draw(heat_ctx *c)
{
    cpd_status st = heat_layout(c);
    if (st.code)
        return st;
    c->g.cb = (covbuf){ calloc((size_t)c->h->width_px * (size_t)c->h->height_px, sizeof(float)), 0, 0,
                        c->h->width_px, c->h->height_px };
    if (!c->g.cb.v)
        return cpd_error(CPD_ERR_RUNTIME, "heat map: out of memory");
    heat_cells(c);
    const cpdio_plot_area *A = &c->g.L.panel[0];
    covbuf full = c->g.cb;
    c->g.cb = (covbuf){ full.v, A->x0, A->y0, A->x1 - A->x0, A->y1 - A->y0 };
    heat_markers(c);
    c->g.cb = full;
    draw_frame_and_ticks(&c->g, 0);
    st = draw_tick_labels(&c->g, 0);
    if (!st.code)
        st = heat_bar(c);
    if (!st.code)
        st = heat_legend(c);
    if (!st.code)
        st = draw_labels(&c->g);
    return st;
}

cpd_status cpdio_plot_heatmap_draw(const cpdio_plot_heatmap *h, uint8_t *rgba, cpdio_plot_area *area)
{
    cpd_status st = check_heatmap(h);
    if (st.code)
        return st;
    heat_ctx *c = calloc(1, sizeof *c);
    double *edges = malloc(sizeof(double) * (size_t)(h->nx + h->ny + 2));
    if (!c || !edges) {
        free(c);
        free(edges);
        return cpd_error(CPD_ERR_RUNTIME, "heat map: out of memory");
    }
    c->h = h, c->xe = edges, c->ye = edges + h->nx + 1;
    c->panel = (cpdio_plot_panel){ .y_label = h->y_label };
    c->fake = (cpdio_plot_figure){ .width_px = h->width_px,
                                   .height_px = h->height_px,
                                   .title = h->title,
                                   .x_label = h->x_label,
                                   .panels = &c->panel,
                                   .npanels = 1 };
    c->g.f = &c->fake;
    c->g.c = (canvas){ rgba, h->width_px, h->height_px };
    c->g.z = figure_sizes(&c->fake);
    memset(rgba, 255, (size_t)h->width_px * (size_t)h->height_px * 4);
    st = text_open(&c->g.t, h->font_path ? h->font_path : CPDIO_PLOT_FONT_DEFAULT);
    if (!st.code)
        st = heat_draw(c);
    if (!st.code && area)
        *area = c->g.L.panel[0];
    free(c->g.cb.v);
    text_close(&c->g.t);
    free(edges);
    free(c);
    return st;
}

cpd_status cpdio_plot_heatmap_write_png(const char *path, const cpdio_plot_heatmap *h)
{
    cpd_status st = check_heatmap(h);
    if (st.code)
        return st;
    uint8_t *rgba = malloc((size_t)h->width_px * (size_t)h->height_px * 4);
    if (!rgba)
        return cpd_error(CPD_ERR_RUNTIME, "heat map: out of memory (%dx%d)", h->width_px, h->height_px);
    st = cpdio_plot_heatmap_draw(h, rgba, NULL);
    const cpdio_png_opts o = { 9, 2 };
    if (!st.code)
        st = cpdio_png_write(path, rgba, h->width_px, h->height_px, &o);
    free(rgba);
    return st;
}
