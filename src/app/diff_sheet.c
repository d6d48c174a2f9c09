/* Contact sheet (diff_sheet.h). The few worst frames are decoded again here, so the
 * parallel pass keeps no images. Labels are drawn with the FreeType face of
 * curiepend/text_ft.h (the font the frames use). */
#include "diff_sheet.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "curiepend/png_read.h"
#include "curiepend/png_write.h"
#include "curiepend/text_ft.h"

#define MARGIN_PX 8
#define BACKGROUND 48
#define HEADING_PX 15 /* column headings */
#define LABEL_PX 12   /* the file name and metric above each row */
#define TEXT_GRAY 235
#define LINE_PX(size) ((size) + (size) / 2) /* one text line with its gap */

/* the worst frames: most differing pixels first, then path order */
static int pick_rows(const cpd_diff_run *run, int idx[CPD_DIFF_SHEET_ROWS])
{
    int n = 0;
    for (int i = 0; i < run->n; i++) {
        const cpd_diff_item *it = &run->items[i];
        if (it->kind != CPD_DK_FRAME || it->result != CPD_DR_DIFFER || it->img.total == 0)
            continue;
        int pos = n < CPD_DIFF_SHEET_ROWS ? n++ : CPD_DIFF_SHEET_ROWS;
        while (pos > 0 && run->items[idx[pos - 1]].img.differing < it->img.differing) {
            if (pos < CPD_DIFF_SHEET_ROWS)
                idx[pos] = idx[pos - 1];
            pos--;
        }
        if (pos < CPD_DIFF_SHEET_ROWS)
            idx[pos] = i;
    }
    return n;
}

/* box-filtered thumbnail of src (w x h) into the sheet at (x0, y0), tw x th; with
 * keep_red the most red pixel of each box is kept, so one differing pixel stays visible */
static void thumb(const uint8_t *src, int w, int h, uint8_t *dst, int dw, int x0, int y0, int tw, int th,
                  int keep_red)
{
    for (int ty = 0; ty < th; ty++) {
        const int ya = (int)((long)ty * h / th), yb = (int)((long)(ty + 1) * h / th);
        for (int tx = 0; tx < tw; tx++) {
            const int xa = (int)((long)tx * w / tw), xb = (int)((long)(tx + 1) * w / tw);
            unsigned sum[3] = { 0 }, cnt = 0;
            int red = -1;
            for (int y = ya; y < (yb > ya ? yb : ya + 1); y++)
                for (int x = xa; x < (xb > xa ? xb : xa + 1); x++) {
                    const uint8_t *p = src + 4 * ((long)y * w + x);
                    for (int c = 0; c < 3; c++)
                        sum[c] += p[c];
                    cnt++;
                    if (keep_red && p[1] == 0 && p[2] == 0 && p[0] >= 128 && p[0] > red)
                        red = p[0];
                }
            uint8_t *o = dst + 4 * ((long)(y0 + ty) * dw + x0 + tx);
            for (int c = 0; c < 3; c++)
                o[c] = (uint8_t)(sum[c] / cnt);
            if (red >= 0) {
                o[0] = (uint8_t)red;
                o[1] = o[2] = 0;
            }
            o[3] = 255;
        }
    }
}

/* one line of text; its left edge at x (or its centre, centred), clipped at max_x */
static cpd_status draw_text(cpdio_text *ft, uint8_t *img, int sw, int sh, const char *s, int size_px, int x,
                            int baseline, int max_x, int centred)
{
    cpd_status st = cpdio_text_set_size(ft, size_px);
    if (st.code)
        return st;
    if (centred) { /* measure first */
        long pen = 0;
        unsigned prev = 0;
        for (const char *p = s; *p;) {
            cpdio_glyph g;
            if ((st = cpdio_text_glyph(ft, cpdio_utf8_next(&p), 0, &g)).code)
                return st;
            pen += cpdio_text_kerning(ft, prev, g.index) + g.advance_26_6;
            prev = g.index;
        }
        x -= (int)(pen >> 7);
    }
    long pen = 0;
    unsigned prev = 0;
    while (*s) {
        cpdio_glyph g;
        if ((st = cpdio_text_glyph(ft, cpdio_utf8_next(&s), 1, &g)).code)
            return st;
        pen += cpdio_text_kerning(ft, prev, g.index);
        const int ox = x + (int)(pen >> 6) + g.left, oy = baseline - g.top;
        if (ox + g.width > max_x)
            break; /* a long name is cut, never drawn over the next column */
        for (int r = 0; r < g.rows; r++)
            for (int c = 0; c < g.width; c++) {
                const int px = ox + c, py = oy + r, a = g.bitmap[(long)r * g.pitch + c];
                if (px < 0 || py < 0 || px >= sw || py >= sh || !a)
                    continue;
                uint8_t *o = img + 4 * ((long)py * sw + px);
                for (int k = 0; k < 3; k++)
                    o[k] = (uint8_t)((TEXT_GRAY * a + o[k] * (255 - a) + 127) / 255);
            }
        pen += g.advance_26_6;
        prev = g.index;
    }
    return cpd_ok();
}

typedef struct sheet_row {
    uint8_t *a, *b, *d;
    int w, h, th;
} sheet_row;

static cpd_status load_row(const cpd_diff_config *cfg, const cpd_diff_item *it, sheet_row *r, int tw)
{
    char pa[2048], pb[2048];
    snprintf(pa, sizeof pa, "%s/%s", cfg->baselines[it->baseline], it->rel);
    snprintf(pb, sizeof pb, "%s/%s", cfg->candidate, it->rel);
    size_t ca = 0, cb = 0;
    int wb, hb;
    cpd_status st = cpdio_png_read_into(pa, cfg->max_pixels, &r->a, &ca, &r->w, &r->h);
    if (st.code == CPD_OK)
        st = cpdio_png_read_into(pb, cfg->max_pixels, &r->b, &cb, &wb, &hb);
    if (st.code == CPD_OK && (wb != r->w || hb != r->h))
        st = cpd_error(CPD_ERR_INPUT, "'%s': size changed while comparing", pb);
    if (st.code == CPD_OK && !(r->d = malloc((size_t)r->w * r->h * 4)))
        st = cpd_error(CPD_ERR_RUNTIME, "out of memory");
    cpdio_diff_result res;
    if (st.code == CPD_OK)
        st = cpdio_diff(r->a, r->b, r->w, r->h, &cfg->image, &res, r->d);
    r->th = (int)((long)r->h * tw / r->w);
    if (r->th < 1)
        r->th = 1;
    return st;
}

static cpd_status draw_labels(cpdio_text *ft, uint8_t *img, int sw, int sh, const cpd_diff_run *run,
                              const int *names, int rows, const sheet_row *r, int tw)
{
    static const char *heads[3] = { "baseline", "candidate", "diff (red: differs)" };
    cpd_status st = cpd_ok();
    for (int c = 0; c < 3 && st.code == CPD_OK; c++) {
        const int x0 = MARGIN_PX + c * (tw + MARGIN_PX);
        st =
            draw_text(ft, img, sw, sh, heads[c], HEADING_PX, x0 + tw / 2, MARGIN_PX + HEADING_PX, x0 + tw, 1);
    }
    int y = MARGIN_PX + LINE_PX(HEADING_PX);
    for (int i = 0; i < rows && st.code == CPD_OK; i++) {
        const cpd_diff_item *it = &run->items[names[i]];
        char line[sizeof it->rel + sizeof it->summary + 8];
        snprintf(line, sizeof line, "%s: %s", it->rel, it->summary);
        st = draw_text(ft, img, sw, sh, line, LABEL_PX, MARGIN_PX, y + LABEL_PX, sw - MARGIN_PX, 0);
        y += LINE_PX(LABEL_PX) + r[i].th + MARGIN_PX;
    }
    return st;
}

cpd_status cpd_diff_sheet_write(const char *path, const cpd_diff_config *cfg, const cpd_diff_run *run,
                                const char *font_path, int *rows, int names[CPD_DIFF_SHEET_ROWS])
{
    *rows = pick_rows(run, names);
    if (*rows == 0)
        return cpd_ok();
    sheet_row r[CPD_DIFF_SHEET_ROWS] = { { 0 } };
    int maxw = 0;
    for (int i = 0; i < *rows; i++)
        if (run->items[names[i]].w > maxw)
            maxw = run->items[names[i]].w;
    const int tw = maxw < CPD_DIFF_SHEET_THUMB_PX ? maxw : CPD_DIFF_SHEET_THUMB_PX;
    cpdio_text *ft = NULL;
    cpd_status st = cpdio_text_open(font_path, &ft);
    int sh = MARGIN_PX + LINE_PX(HEADING_PX);
    for (int i = 0; i < *rows && st.code == CPD_OK; i++) {
        st = load_row(cfg, &run->items[names[i]], &r[i], tw);
        sh += LINE_PX(LABEL_PX) + r[i].th + MARGIN_PX;
    }
    /* at least wide enough for the headings of thumbnails of narrow frames */
    const int sw = 3 * (tw > 160 ? tw : 160) + 4 * MARGIN_PX;
    uint8_t *img = st.code == CPD_OK ? malloc((size_t)sw * sh * 4) : NULL;
    if (st.code == CPD_OK && !img)
        st = cpd_error(CPD_ERR_RUNTIME, "out of memory");
    if (st.code == CPD_OK) {
        memset(img, BACKGROUND, (size_t)sw * sh * 4);
        const int cw = (sw - 4 * MARGIN_PX) / 3; /* column pitch */
        int y = MARGIN_PX + LINE_PX(HEADING_PX);
        for (int i = 0; i < *rows; i++) {
            y += LINE_PX(LABEL_PX);
            const uint8_t *src[3] = { r[i].a, r[i].b, r[i].d };
            for (int c = 0; c < 3; c++)
                thumb(src[c], r[i].w, r[i].h, img, sw, MARGIN_PX + c * (cw + MARGIN_PX), y, tw, r[i].th,
                      c == 2);
            y += r[i].th + MARGIN_PX;
        }
        st = draw_labels(ft, img, sw, sh, run, names, *rows, r, cw);
        for (long p = 0; p < (long)sw * sh; p++)
            img[4 * p + 3] = 255;
    }
    if (st.code == CPD_OK)
        st = cpdio_png_write(path, img, sw, sh, NULL);
    free(img);
    cpdio_text_close(ft);
    for (int i = 0; i < CPD_DIFF_SHEET_ROWS; i++) {
        free(r[i].a);
        free(r[i].b);
        free(r[i].d);
    }
    return st;
}
