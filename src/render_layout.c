/* Frame layout and orthographic camera of the renderer (render_view.h): GL-free, so
 * it is built with or without OSMesa and the tests can predict pixel positions. */
#include "render_view.h"

#include <math.h>
#include <string.h>

#define PI_D 3.14159265358979323846 /* M_PI is not in strict C11 */
#define DEG (PI_D / 180.0)

static int clampi(int v, int lo, int hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

void cpdr_font_sizes(int width_px, int height_px, int *hud_px, int *label_px)
{
    /* legible from the back of a room at 720p (24 px), readable at 180p (9 px);
     * never so large that the HUD line overflows a narrow frame */
    double hud = 0.034 * height_px;
    if (width_px / 34.0 < hud) hud = width_px / 34.0;
    int hp = clampi((int)lround(hud), 9, 72);
    int lp = clampi((int)lround(0.026 * height_px), 8, 56);
    if (lp > hp) lp = hp;
    *hud_px = hp;
    *label_px = lp;
}

static void bbox_add(double bb[4], double x, double y)
{
    if (x < bb[0]) bb[0] = x;
    if (x > bb[1]) bb[1] = x;
    if (y < bb[2]) bb[2] = y;
    if (y > bb[3]) bb[3] = y;
}

void cpdr_magnet_corner(const cpd_scene *s, int k, double pad_m, double out[2])
{
    static const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
    const double ct = cos(s->magnet_tilt_rad), st = sin(s->magnet_tilt_rad);
    const double lx = sx[k] * (s->magnet_half_m[0] + pad_m), ly = sy[k] * (s->magnet_half_m[1] + pad_m);
    out[0] = s->magnet_center_m[0] + ct * lx - st * ly;
    out[1] = s->magnet_center_m[1] + st * lx + ct * ly;
}

double cpdr_heater_radius_m(const cpd_scene *s)
{
    return s->L_m + 1.8 * s->bob_radius_m;
}

/* world box holding the pivot, the bob over the whole swing range, the magnet and the
 * heater window: fixed geometry only, so the camera never moves during a run */
static void world_bbox(const cpd_scene *s, double bb[4])
{
    const double L = s->L_m, R = s->bob_radius_m;
    bb[0] = bb[2] = -0.005;
    bb[1] = bb[3] = 0.005;
    for (int i = 0; i <= 30; i++) {
        const double th = (CPDR_SWING_MIN_DEG + (CPDR_SWING_MAX_DEG - CPDR_SWING_MIN_DEG) * i / 30.0) * DEG;
        const double cx = L * sin(th), cy = -L * cos(th);
        bbox_add(bb, cx - R, cy - R);
        bbox_add(bb, cx + R, cy + R);
    }
    for (int k = 0; k < 4; k++) {
        double c[2];
        cpdr_magnet_corner(s, k, 0.0, c);
        bbox_add(bb, c[0], c[1]);
    }
    if (s->heater_present)
        for (int i = 0; i <= 8; i++) {
            const double th = s->heater_min_rad + (s->heater_max_rad - s->heater_min_rad) * i / 8.0;
            bbox_add(bb, cpdr_heater_radius_m(s) * sin(th), -cpdr_heater_radius_m(s) * cos(th));
        }
}

cpd_status cpdr_layout_compute(int width_px, int height_px, int layout, const cpd_scene *s, cpdr_frame_layout *out)
{
    memset(out, 0, sizeof *out);
    if (!(s->L_m > 0.0) || !(s->bob_radius_m > 0.0))
        return cpd_error(CPD_ERR_INPUT, "render: scene has L_m = %g, bob_radius_m = %g (need > 0)", s->L_m, s->bob_radius_m);
    const int W = width_px, H = height_px;
    out->width_px = W;
    out->height_px = H;
    cpdr_font_sizes(W, H, &out->font_hud_px, &out->font_label_px);
    const int m = clampi((int)lround(0.012 * H), 3, 40);
    const int lab = out->font_label_px;
    out->margin_px = m;
    out->hud_h_px = (int)lround(1.45 * out->font_hud_px) + m;

    /* strip chart at the bottom: plot area inside a panel, labels left and below */
    const int chart_total = (int)lround(0.22 * H);
    const int panel_y0 = H - chart_total;
    out->chart_x = m + (int)lround(2.6 * lab) + m;
    out->chart_y = panel_y0 + m + lab / 2;
    out->chart_w = W - out->chart_x - m - (int)lround(3.8 * lab);
    out->chart_h = H - m / 2 - (int)lround(1.35 * lab) - out->chart_y;
    if (out->chart_h < 4) out->chart_h = 4;

    /* views between the HUD band and the chart */
    out->nviews = layout == 0 ? 2 : 1;
    const int vy0 = out->hud_h_px, vy1 = panel_y0 - m / 2;
    double bb[4];
    world_bbox(s, bb);
    const double pad = 0.03 * fmax(bb[1] - bb[0], bb[3] - bb[2]);
    bb[0] -= pad;
    bb[1] += pad;
    bb[2] -= pad;
    bb[3] += pad;
    for (int i = 0; i < out->nviews; i++) {
        cpdr_view *v = &out->view[i];
        v->x = i * W / out->nviews;
        v->w = (i + 1) * W / out->nviews - v->x;
        v->y = vy0;
        v->h = vy1 - vy0;
        v->field = layout == 2 || (layout == 0 && i == 1) ? CPDR_FIELD_MAGNETIZATION : CPDR_FIELD_TEMPERATURE;
        /* colour bar on the right: title line above, tick labels to its right */
        const int labels_w = (int)lround(2.5 * lab);
        v->cbar_w = clampi((int)lround(0.022 * H), 6, 60);
        v->cbar_x = v->x + v->w - m - labels_w - m / 2 - v->cbar_w;
        v->cbar_y = v->y + (int)lround(1.5 * lab) + m / 2;
        v->cbar_h = v->y + v->h - m - v->cbar_y;
        if (v->cbar_h < 8) v->cbar_h = 8;
        /* fit the world box into the rest, centred, aspect preserved */
        const double ax = v->x + m, aw = (v->cbar_x - m) - ax;
        const double ay = v->y + m * 0.5, ah = v->h - 1.5 * m;
        if (aw < 8 || ah < 8)
            return cpd_error(CPD_ERR_INPUT, "render: frame %dx%d is too small for layout %d", W, H, layout);
        v->scale_px_m = fmin(aw / (bb[1] - bb[0]), ah / (bb[3] - bb[2]));
        v->origin_px[0] = ax + 0.5 * aw - v->scale_px_m * 0.5 * (bb[0] + bb[1]);
        v->origin_px[1] = ay + 0.5 * ah + v->scale_px_m * 0.5 * (bb[2] + bb[3]);
    }
    return cpd_ok();
}
