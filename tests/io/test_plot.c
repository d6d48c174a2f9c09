/* The CPU line charts (src/plot.c), checked on exact pixels without golden images: a
 * horizontal series lands on the row the documented mapping predicts, in its palette
 * colour, with white 3 rows away; the background is white; a dashed reference line
 * sits on its predicted column; the same figure gives the same bytes twice and in the
 * PNG; nice ticks; and every kind of bad data is a clean error. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "check.h"
#include "curiepend/png_read.h"
#include "curiepend/ticks.h"
#include "plot.h"

#define W 1200
#define H 800

static const uint8_t *px(const uint8_t *img, int x, int y)
{
    return img + ((size_t)y * W + (size_t)x) * 4;
}

static int is_rgb(const uint8_t *p, const uint8_t c[3])
{
    return p[0] == c[0] && p[1] == c[1] && p[2] == c[2];
}

static int is_white(const uint8_t *p)
{
    return p[0] == 255 && p[1] == 255 && p[2] == 255 && p[3] == 255;
}

static double map_x(const cpdio_plot_area *A, double x)
{
    return A->x0 + (x - A->x_min) / (A->x_max - A->x_min) * (A->x1 - A->x0);
}

static double map_y(const cpdio_plot_area *A, double y)
{
    return A->y0 + (A->y_max - y) / (A->y_max - A->y_min) * (A->y1 - A->y0);
}

static void test_ticks(void)
{
    double t[64], step;
    int n = cpdio_ticks(25.0, 365.0, 8, t, 64, &step);
    CHECK(step == 50.0 && n == 7 && t[0] == 50.0 && t[6] == 350.0, "25..365: step %g, %d ticks %g..%g", step,
          n, t[0], t[n - 1]);
    n = cpdio_ticks(-10.0, 70.0, 8, t, 64, &step);
    CHECK(step == 10.0 && n == 9 && t[0] == -10.0 && t[8] == 70.0, "-10..70: step %g, %d ticks", step, n);
    n = cpdio_ticks(-0.2, 0.26, 7, t, 64, &step);
    CHECK(fabs(step - 0.05) < 1e-15 && n == 10 && t[4] == 0.0, "-0.2..0.26: step %g, %d ticks, t[4] %g", step,
          n, t[4]);
    n = cpdio_ticks(0.0, 7.3, 7, t, 64, &step);
    CHECK(step == 1.0 && n == 8 && t[7] == 7.0, "0..7.3: step %g, %d ticks", step, n);
    n = cpdio_ticks(0.0, 10.0, 4, t, 64, &step);
    CHECK(step == 2.0 && n == 6, "0..10 in about 4: step %g (2.5 is not a 1/2/5 step), %d ticks", step, n);
    n = cpdio_ticks(1.0, 1.0, 7, t, 64, &step);
    CHECK(n == 0, "zero range gives no ticks (%d)", n);
}

int main(void)
{
    test_ticks();
    mkdir(CPD_TEST_TMP, 0777);

    /* two horizontal series at y = 2.5 and 7.5 on a fixed 0..10 range, x 0..10; a
     * vertical reference line at x = 5 */
    double x[11], y1[11], y2[11];
    for (int i = 0; i <= 10; i++)
        x[i] = i, y1[i] = 2.5, y2[i] = 7.5;
    cpdio_plot_series se[2] = { { x, y1, 11, NULL }, { x, y2, 11, NULL } };
    cpdio_plot_ref ref = { 1, 5.0, NULL };
    cpdio_plot_panel pn = { "y (m)", se, 2, &ref, 1, 1, 0.0, 10.0, 0 };
    cpdio_plot_figure fig = { W, H, "title", "x (s)", &pn, 1, 0, 0.0, 0.0, NULL };

    uint8_t *a = malloc((size_t)W * H * 4), *b = malloc((size_t)W * H * 4);
    cpdio_plot_layout L;
    cpd_status st = cpdio_plot_draw(&fig, a, &L);
    if (st.code == CPD_ERR_RUNTIME && strstr(st.msg, "font")) {
        printf("test_plot: skipped: %s\n", st.msg);
        return 77;
    }
    CHECK(st.code == 0, "draw: %s", st.msg);
    const cpdio_plot_area *A = &L.panel[0];
    CHECK(L.npanels == 1 && A->x0 > 50 && A->x1 < W - 10 && A->y0 > 20 && A->y1 < H - 50 && A->y_min == 0.0 &&
              A->y_max == 10.0 && A->x_min == 0.0 && A->x_max == 10.0,
          "layout %d..%d x %d..%d, x %g..%g, y %g..%g", A->x0, A->x1, A->y0, A->y1, A->x_min, A->x_max,
          A->y_min, A->y_max);

    /* each series' predicted row is exactly its colour (2 px line: the row holding the
     * mapped y is fully covered); 3 rows away is white; column at x = 3.5 (no grid line) */
    const int col = (int)floor(map_x(A, 3.5));
    for (int s = 0; s < 2; s++) {
        uint8_t c[3];
        cpdio_plot_color(s, c);
        const double yv = s ? 7.5 : 2.5;
        const int row = (int)floor(map_y(A, yv));
        CHECK(is_rgb(px(a, col, row), c), "series %d at y %g: row %d col %d is %d,%d,%d, want %d,%d,%d", s,
              yv, row, col, px(a, col, row)[0], px(a, col, row)[1], px(a, col, row)[2], c[0], c[1], c[2]);
        CHECK(is_white(px(a, col, row - 3)) && is_white(px(a, col, row + 3)),
              "series %d: rows %d and %d not white", s, row - 3, row + 3);
        /* and nowhere else in that column is this colour exactly */
        int other = 0;
        for (int j = A->y0; j < A->y1; j++)
            other += abs(j - row) > 2 && is_rgb(px(a, col, j), c);
        CHECK(other == 0, "series %d colour found %d times away from its row", s, other);
    }
    uint8_t c0[3], c1[3];
    cpdio_plot_color(0, c0);
    cpdio_plot_color(1, c1);
    CHECK(!is_rgb(c0, c1), "series colours distinct");

    /* white background: a corner, and the inside of the plot area between the lines */
    CHECK(is_white(px(a, 1, 1)) && is_white(px(a, W - 2, H - 2)), "corners not white");
    CHECK(is_white(px(a, col, (int)floor(map_y(A, 5.0)))), "plot area between the lines not white");

    /* the dashed reference line on its column: about 60 % of the column is dash (9 on,
     * 6 off); two columns away is white */
    const int rc = (int)floor(map_x(A, 5.0));
    int dash = 0, away = 0;
    for (int j = A->y0; j < A->y1; j++) {
        const uint8_t *p = px(a, rc, j);
        dash += p[0] < 200 && p[0] == p[1] && p[1] == p[2];
        const uint8_t *q = px(a, rc + 3, j);
        away += q[0] < 200 && q[0] == q[1] && q[1] == q[2];
    }
    const double frac = (double)dash / (A->y1 - A->y0);
    CHECK(frac > 0.45 && frac < 0.75, "reference line column %d: grey fraction %.3f", rc, frac);
    CHECK(away == 0, "column %d, 3 px right of the reference line: %d grey pixels", rc + 3, away);

    /* the same figure twice: the same bytes; and the PNG decodes to them */
    CHECK(cpdio_plot_draw(&fig, b, NULL).code == 0, "second draw");
    CHECK(memcmp(a, b, (size_t)W * H * 4) == 0, "two draws differ");
    char path[512];
    snprintf(path, sizeof path, "%s/plot.png", CPD_TEST_TMP);
    st = cpdio_plot_write_png(path, &fig);
    CHECK(st.code == 0, "write png: %s", st.msg);
    uint8_t *rd = NULL;
    int rw = 0, rh = 0;
    st = cpdio_png_read(path, &rd, &rw, &rh);
    CHECK(st.code == 0 && rw == W && rh == H && memcmp(rd, a, (size_t)W * H * 4) == 0,
          "PNG read back: %s %dx%d", st.msg, rw, rh);
    free(rd);

    /* auto range: data 0..10 plus 5 % */
    cpdio_plot_panel auto_pn = pn;
    auto_pn.y_fixed = 0;
    auto_pn.nrefs = 0; /* a vertical reference line would widen the x range */
    double yr[11];
    for (int i = 0; i <= 10; i++)
        yr[i] = i;
    cpdio_plot_series ramp = { x, yr, 11, "ramp" };
    auto_pn.series = &ramp, auto_pn.nseries = 1;
    fig.panels = &auto_pn;
    st = cpdio_plot_draw(&fig, b, &L);
    CHECK(st.code == 0 && fabs(L.panel[0].y_min + 0.5) < 1e-12 && fabs(L.panel[0].y_max - 10.5) < 1e-12,
          "auto y range %g..%g (%s)", L.panel[0].y_min, L.panel[0].y_max, st.msg);

    /* errors */
    cpdio_plot_series bad = { x, y1, 0, "empty" };
    auto_pn.series = &bad;
    st = cpdio_plot_draw(&fig, b, NULL);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "no data"), "empty series: %d %s", st.code, st.msg);
    double ynan[11];
    memcpy(ynan, y1, sizeof ynan);
    ynan[4] = NAN;
    bad = (cpdio_plot_series){ x, ynan, 11, "nan" };
    st = cpdio_plot_draw(&fig, b, NULL);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "point 5") && strstr(st.msg, "not finite"), "NaN: %d %s",
          st.code, st.msg);
    ynan[4] = INFINITY;
    st = cpdio_plot_draw(&fig, b, NULL);
    CHECK(st.code == CPD_ERR_INPUT, "inf: %d %s", st.code, st.msg);
    double xs[3] = { 2.0, 2.0, 2.0 };
    bad = (cpdio_plot_series){ xs, y1, 3, "one x" };
    st = cpdio_plot_draw(&fig, b, NULL);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "zero x range"), "single x: %d %s", st.code, st.msg);
    auto_pn.series = &ramp;
    auto_pn.y_fixed = 1, auto_pn.y_min = 3.0, auto_pn.y_max = 3.0;
    st = cpdio_plot_draw(&fig, b, NULL);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "y range"), "zero fixed y range: %d %s", st.code,
          st.msg);
    auto_pn.y_fixed = 0;
    auto_pn.nseries = 0;
    st = cpdio_plot_draw(&fig, b, NULL);
    CHECK(st.code == CPD_ERR_INPUT, "no series: %d %s", st.code, st.msg);
    auto_pn.nseries = 1;
    fig.npanels = 0;
    CHECK(cpdio_plot_draw(&fig, b, NULL).code == CPD_ERR_INPUT, "no panels");
    fig.npanels = 1;
    fig.width_px = 10;
    CHECK(cpdio_plot_draw(&fig, b, NULL).code == CPD_ERR_INPUT, "10 px wide");
    fig.width_px = W;
    fig.font_path = "/nonexistent/font.ttf";
    st = cpdio_plot_draw(&fig, b, NULL);
    CHECK(st.code == CPD_ERR_RUNTIME && strstr(st.msg, "/nonexistent/font.ttf"), "missing font: %d %s",
          st.code, st.msg);
    snprintf(path, sizeof path, "%s/never.png", CPD_TEST_TMP);
    remove(path);
    fig.font_path = NULL;
    auto_pn.series = &bad;
    CHECK(cpdio_plot_write_png(path, &fig).code == CPD_ERR_INPUT, "write with bad data fails");
    FILE *f = fopen(path, "rb");
    CHECK(!f, "a failed plot leaves no file");
    if (f)
        fclose(f);

    free(a);
    free(b);
    return check_exit("test_plot");
}
