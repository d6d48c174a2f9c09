/* Frame layout and orthographic camera of the renderer (render_view.h): GL-free, so
 * it is built with or without OSMesa and the tests can predict pixel positions. */
#include "render_view.h"

#include <math.h>
#include <stdio.h>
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
    if (width_px / 34.0 < hud)
        hud = width_px / 34.0;
    int hp = clampi((int)lround(hud), 9, 72);
    int lp = clampi((int)lround(0.026 * height_px), 8, 56);
    if (lp > hp)
        lp = hp;
    *hud_px = hp;
    *label_px = lp;
}

static void bbox_add(double bb[4], double x, double y)
{
    if (x < bb[0])
        bb[0] = x;
    if (x > bb[1])
        bb[1] = x;
    if (y < bb[2])
        bb[2] = y;
    if (y > bb[3])
        bb[3] = y;
}

void cpdr_magnet_corner(const cpd_scene *s, int k, double pad_m, double out[2])
{
    static const double sx[4] = { -1, 1, 1, -1 }, sy[4] = { -1, -1, 1, 1 };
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

/* ---- inset placement: plain 2-D geometry in pixel coordinates ---- */

#define POLY_MAX 48

typedef struct poly2 {
    int n;
    double p[POLY_MAX][2];
} poly2;

static double point_seg_dist(const double q[2], const double a[2], const double b[2])
{
    const double dx = b[0] - a[0], dy = b[1] - a[1], l2 = dx * dx + dy * dy;
    double t = l2 > 0.0 ? ((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / l2 : 0.0;
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    return hypot(q[0] - a[0] - t * dx, q[1] - a[1] - t * dy);
}

/* crossing-number test (any simple polygon, not only convex ones) */
static int point_in_poly(const double q[2], const poly2 *g)
{
    int in = 0;
    for (int i = 0, j = g->n - 1; i < g->n; j = i++) {
        const double *a = g->p[i], *b = g->p[j];
        if ((a[1] > q[1]) != (b[1] > q[1]) && q[0] < a[0] + (q[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]))
            in = !in;
    }
    return in;
}

/* distance from q to the polygon's region (0 inside) */
static double point_poly_dist(const double q[2], const poly2 *g)
{
    if (point_in_poly(q, g))
        return 0.0;
    double d = INFINITY;
    for (int i = 0, j = g->n - 1; i < g->n; j = i++)
        d = fmin(d, point_seg_dist(q, g->p[j], g->p[i]));
    return d;
}

static double orient(const double a[2], const double b[2], const double c[2])
{
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

static double seg_seg_dist(const double a[2], const double b[2], const double c[2], const double d[2])
{
    const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
    if (((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0)))
        return 0.0;
    return fmin(fmin(point_seg_dist(a, c, d), point_seg_dist(b, c, d)),
                fmin(point_seg_dist(c, a, b), point_seg_dist(d, a, b)));
}

/* distance between two polygons' regions (0 when they overlap) */
static double poly_poly_dist(const poly2 *g, const poly2 *h)
{
    if (point_in_poly(g->p[0], h) || point_in_poly(h->p[0], g))
        return 0.0;
    double d = INFINITY;
    for (int i = 0, j = g->n - 1; i < g->n; j = i++)
        for (int k = 0, l = h->n - 1; k < h->n; l = k++)
            d = fmin(d, seg_seg_dist(g->p[j], g->p[i], h->p[l], h->p[k]));
    return d;
}

static void rect_poly(double x0, double y0, double x1, double y1, poly2 *g)
{
    const double c[4][2] = { { x0, y0 }, { x1, y0 }, { x1, y1 }, { x0, y1 } };
    g->n = 4;
    memcpy(g->p, c, sizeof c);
}

/* pivot plus an arc of radius rad over [a0, a1] (angles from -y toward +x, as theta),
 * world [m]; the arc's vertices lie on a radius grown so the chords enclose the circle */
static void sector_world(double rad, double a0, double a1, poly2 *g)
{
    const int nseg = POLY_MAX - 2;
    const double grow = 1.0 / cos(0.5 * (a1 - a0) / nseg);
    g->n = 0;
    g->p[g->n][0] = 0.0;
    g->p[g->n++][1] = 0.0;
    for (int i = 0; i <= nseg; i++) {
        const double a = a0 + (a1 - a0) * i / nseg;
        g->p[g->n][0] = rad * grow * sin(a);
        g->p[g->n++][1] = -rad * grow * cos(a);
    }
}

/* what the inset must keep clear of, in world [m] (mapped to pixels per candidate) */
typedef struct inset_obstacles {
    poly2 swing;  /* every pivot-rod-bob position over the swing range */
    poly2 heater; /* heater window (n = 0 without a heater) */
    poly2 magnet;
} inset_obstacles;

static void obstacles_world(const cpd_scene *s, inset_obstacles *o)
{
    const double L = s->L_m, R = s->bob_radius_m;
    const double ext = R < L ? asin(R / L) : 0.5 * PI_D; /* the bob reaches past its centre's angle */
    sector_world(L + R, CPDR_SWING_MIN_DEG * DEG - ext, CPDR_SWING_MAX_DEG * DEG + ext, &o->swing);
    o->heater.n = 0;
    if (s->heater_present)
        sector_world(cpdr_heater_radius_m(s), s->heater_min_rad, s->heater_max_rad, &o->heater);
    o->magnet.n = 4;
    for (int k = 0; k < 4; k++)
        cpdr_magnet_corner(s, k, 0.0, o->magnet.p[k]);
}

static void poly_to_px(const cpdr_view *v, const poly2 *w, poly2 *px)
{
    px->n = w->n;
    for (int i = 0; i < w->n; i++)
        cpdr_world_to_px(v, w->p[i][0], w->p[i][1], px->p[i]);
}

/* the inset disc (centre c, radius rad incl. outline) and its label box are at least
 * gap px from every obstacle of view v (camera already set) */
static int inset_clear(const cpdr_view *v, const inset_obstacles *ow, const double title[4],
                       const double c[2], double rad, const double label[4], double gap)
{
    poly2 g, lab, t;
    rect_poly(label[0], label[1], label[2], label[3], &lab);
    rect_poly(title[0], title[1], title[2], title[3], &t);
    if (poly_poly_dist(&lab, &t) < gap)
        return 0;
    if (point_poly_dist(c, &t) < rad + gap)
        return 0;
    const poly2 *list[3] = { &ow->swing, &ow->heater, &ow->magnet };
    for (int i = 0; i < 3; i++) {
        if (list[i]->n == 0)
            continue;
        poly_to_px(v, list[i], &g);
        if (point_poly_dist(c, &g) < rad + gap)
            return 0;
        if (poly_poly_dist(&lab, &g) < gap)
            return 0;
    }
    return 1;
}

/* inset disc + label for the corner k (0 top-left, 1 top-right, 2 bottom-left,
 * 3 bottom-right) of the area (ax, ay, aw, ah): label line under the disc */
static void inset_at_corner(int k, double ax, double ay, double aw, double ah, double rad, double label_w,
                            double label_h, double c[2], double label[4])
{
    c[0] = (k & 1) ? ax + aw - rad : ax + rad;
    c[1] = (k & 2) ? ay + ah - label_h - rad : ay + rad;
    /* a label wider than the disc slides inward, so it stays in the area */
    double lx = c[0];
    if (lx - 0.5 * label_w < ax)
        lx = ax + 0.5 * label_w;
    if (lx + 0.5 * label_w > ax + aw)
        lx = ax + aw - 0.5 * label_w;
    label[0] = lx - 0.5 * label_w;
    label[2] = lx + 0.5 * label_w;
    label[1] = c[1] + rad;
    label[3] = c[1] + rad + label_h;
}

typedef struct view_fit {
    double scale_px_m, origin_px[2], c[2], r_px, mag, label_x;
} view_fit;

typedef struct fit_ctx {
    inset_obstacles ow;
    double bb[4], ax, ay, aw, ah, outline, mark, gap, label_w, label_h, title[4];
} fit_ctx;

/* the inset of magnification mag fits at scale sc, placement pl, corner k */
static int fits(const cpdr_view *v, const cpd_scene *s, const fit_ctx *x, double sc, int pl, int k,
                double mag, view_fit *out)
{
    static const double place[9][2] = { { 0.5, 0.5 }, { 0, 0.5 }, { 1, 0.5 }, { 0.5, 0 }, { 0.5, 1 },
                                        { 0, 0 },     { 1, 0 },   { 0, 1 },   { 1, 1 } };
    cpdr_view t = *v;
    t.scale_px_m = sc;
    t.origin_px[0] = x->ax + place[pl][0] * (x->aw - sc * (x->bb[1] - x->bb[0])) - sc * x->bb[0];
    t.origin_px[1] = x->ay + place[pl][1] * (x->ah - sc * (x->bb[3] - x->bb[2])) + sc * x->bb[3];
    const double rad = mag * s->bob_radius_m * sc;
    double c[2], label[4];
    /* the disc with its ring and orientation marks, and its label, inside the scene area */
    const double outer = rad + x->outline + x->mark;
    inset_at_corner(k, x->ax, x->ay, x->aw, x->ah, outer, x->label_w, x->label_h, c, label);
    if (2.0 * outer > x->aw || 2.0 * outer + x->label_h > x->ah || label[0] < x->ax ||
        label[2] > x->ax + x->aw)
        return 0;
    if (!inset_clear(&t, &x->ow, x->title, c, rad + x->outline, label, x->gap))
        return 0;
    *out = (view_fit){ sc,  { t.origin_px[0], t.origin_px[1] }, { c[0], c[1] }, rad,
                       mag, 0.5 * (label[0] + label[2]) };
    return 1;
}

/* Choose the main scene's scale and placement and the inset's corner and size
 * together: the largest scale (steps of 2 %, down to half the plain framing) at which
 * an inset of radius >= CPDR_INSET_FRAC_MIN of the scene area's smaller side fits; at
 * that scale the largest inset up to CPDR_INSET_FRAC_MAX; ties keep the earlier (more
 * centred) placement. The magnification is a multiple of 0.5 so its label is exact.
 * Returns 0 when no inset fits (the frame is refused). */
static int fit_view(cpdr_view *v, const cpd_scene *s, const double bb[4], int margin, int label_px)
{
    fit_ctx x;
    obstacles_world(s, &x.ow);
    memcpy(x.bb, bb, sizeof x.bb);
    x.ax = v->area[0];
    x.ay = v->area[1];
    x.aw = v->area[2] - v->area[0];
    x.ah = v->area[3] - v->area[1];
    x.outline = fmax(1.0, v->h / 360.0);
    x.gap = fmax(3.0, margin);
    x.mark = 0.8 * x.gap; /* the orientation marks outside the ring, inside the clear gap */
    x.label_h = CPDR_EM_LINE * label_px;
    x.label_w = CPDR_EM_INSET_LABEL * label_px;
    memcpy(x.title, v->cbar_title, sizeof x.title);
    const double side = fmin(x.aw, x.ah);
    const double s_full = fmin(x.aw / (bb[1] - bb[0]), x.ah / (bb[3] - bb[2]));
    view_fit best;
    memset(&best, 0, sizeof best);
    int found = 0;
    for (int step = 0; step <= 25 && !found; step++) {
        const double sc = (1.0 - 0.02 * step) * s_full, bob_px = s->bob_radius_m * sc;
        const double mag0 = fmax(1.5, ceil(2.0 * CPDR_INSET_FRAC_MIN * side / bob_px) / 2.0);
        for (int pl = 0; pl < 9; pl++)
            for (int k = 0; k < 4; k++) {
                view_fit f;
                double mag = found ? best.mag + 0.5 : mag0;
                while (mag * bob_px <= CPDR_INSET_FRAC_MAX * side && fits(v, s, &x, sc, pl, k, mag, &f)) {
                    best = f;
                    found = 1;
                    mag += 0.5;
                }
            }
    }
    if (!found)
        return 0;
    v->scale_px_m = best.scale_px_m;
    v->origin_px[0] = best.origin_px[0];
    v->origin_px[1] = best.origin_px[1];
    v->inset_c_px[0] = best.c[0];
    v->inset_c_px[1] = best.c[1];
    v->inset_r_px = best.r_px;
    v->inset_mag = best.mag;
    v->inset_outline_px = x.outline;
    v->inset_mark_px = x.mark;
    v->inset_label_px[0] = best.label_x;
    v->inset_label_px[1] = best.c[1] + best.r_px + x.outline + x.mark + 0.5 * x.label_h;
    return 1;
}

static void box4(double b[4], double x0, double y0, double x1, double y1)
{
    b[0] = x0, b[1] = y0, b[2] = x1, b[3] = y1;
}

static const char *const layout_label[3] = { "split", "temperature", "magnetization" };

static cpd_status too_small(int W, int H, int layout, const char *why)
{
    return cpd_error(CPD_ERR_INPUT, "render: frame %dx%d is too small for layout %s: %s", W, H,
                     layout_label[layout >= 0 && layout < 3 ? layout : 0], why);
}

/* the strip chart at the bottom: plot area, theta labels left (right-aligned), time
 * labels under it, the axis titles in a column on the right */
static cpd_status chart_layout(cpdr_frame_layout *o, int layout, int *panel_y0)
{
    const int W = o->width_px, H = o->height_px, m = o->margin_px, lab = o->font_label_px;
    const double line = CPDR_EM_LINE * lab, tick = 0.3 * lab;
    /* 22 % of the height, and in a short frame at least room for a plot two labels high */
    const int need = (int)ceil(1.5 * m + 0.5 * line + 2.0 * lab + tick + line) + 1;
    const int total = (int)lround(0.22 * H);
    *panel_y0 = H - (total > need ? total : need);
    const double ylab_w = CPDR_EM_CHART_YLABEL * lab, title_w = 0.5 * lab + CPDR_EM_CHART_TITLE * lab;
    o->chart_x = (int)ceil(m + ylab_w + 0.5 * m);
    o->chart_y = (int)ceil(*panel_y0 + m + 0.5 * line);
    o->chart_w = (int)floor(W - m - title_w) - o->chart_x;
    o->chart_h = (int)floor(H - 0.5 * m - tick - line) - o->chart_y;
    if (o->chart_w < 6 * lab || o->chart_h < 2 * lab)
        return too_small(W, H, layout, "no room for the strip chart and its labels");
    const double x0 = o->chart_x, y0 = o->chart_y, x1 = x0 + o->chart_w, y1 = y0 + o->chart_h;
    box4(o->chart_ylabels, x0 - 0.5 * m - ylab_w, y0 - 0.5 * line, x0 - 0.5 * m, y1 + 0.5 * line);
    box4(o->chart_xlabels, x0, y1, x1, y1 + tick + line);
    box4(o->chart_theta_title, x1 + 0.5 * lab, y0, x1 + title_w, y0 + line);
    box4(o->chart_t_title, x1 + 0.5 * lab, y1 + tick, x1 + title_w, y1 + tick + line);
    return cpd_ok();
}

/* a view's colour-bar column on the right (title line, bar with its extend triangles,
 * tick labels) and the scene area left of it */
static cpd_status view_columns(cpdr_view *v, const cpdr_frame_layout *o, int layout)
{
    const int m = o->margin_px, lab = o->font_label_px, H = o->height_px;
    const double line = CPDR_EM_LINE * lab;
    const double col_x1 = v->x + v->w - m;
    const double title_w =
        (v->field == CPDR_FIELD_MAGNETIZATION ? CPDR_EM_CBAR_TITLE_M : CPDR_EM_CBAR_TITLE_T) * lab;
    v->cbar_w = clampi((int)lround(0.022 * H), 6, 60);
    const int tick = clampi(v->cbar_w / 3, 3, 12);
    v->cbar_x = (int)floor(col_x1 - CPDR_EM_CBAR_LABEL * lab - 2 - tick) - v->cbar_w;
    v->cbar_ext_px = clampi((int)lround(0.8 * v->cbar_w), 4, 48);
    box4(v->cbar_title, col_x1 - title_w, v->y + 0.5 * m, col_x1, v->y + 0.5 * m + line);
    /* the bar's ends leave room for the extend triangles and the end labels' halves */
    const double end = fmax(v->cbar_ext_px + 1, 0.5 * line);
    v->cbar_y = (int)ceil(v->cbar_title[3] + 0.25 * m + end);
    v->cbar_h = (int)floor(v->y + v->h - 0.5 * m - end) - v->cbar_y;
    box4(v->cbar_labels, v->cbar_x + v->cbar_w + 1, v->cbar_y - 0.5 * line, col_x1,
         v->cbar_y + v->cbar_h + 0.5 * line);
    const double col_x0 = fmin(v->cbar_x - 1, v->cbar_title[0]);
    box4(v->area, v->x + m, v->y + 0.5 * m, col_x0 - m, v->y + v->h - m);
    if (v->cbar_h < 2 * lab || v->cbar_x - 1 < v->x + m)
        return too_small(o->width_px, H, layout, "no room for a colour bar and its labels");
    if (v->area[2] - v->area[0] < 8 || v->area[3] - v->area[1] < 8)
        return too_small(o->width_px, H, layout, "no room for the scene beside the colour bar");
    return cpd_ok();
}

cpd_status cpdr_layout_compute(int width_px, int height_px, int layout, const cpd_scene *s,
                               cpdr_frame_layout *out)
{
    memset(out, 0, sizeof *out);
    if (!(s->L_m > 0.0) || !(s->bob_radius_m > 0.0))
        return cpd_error(CPD_ERR_INPUT, "render: scene has L_m = %g, bob_radius_m = %g (need > 0)", s->L_m,
                         s->bob_radius_m);
    const int W = width_px, H = height_px;
    out->width_px = W;
    out->height_px = H;
    cpdr_font_sizes(W, H, &out->font_hud_px, &out->font_label_px);
    const int m = clampi((int)lround(0.012 * H), 3, 40);
    const int lab = out->font_label_px;
    out->margin_px = m;
    out->hud_h_px = (int)lround(1.45 * out->font_hud_px) + m;
    box4(out->hud, m, 0.5 * m, m + CPDR_EM_HUD_MIN * out->font_hud_px,
         0.5 * m + CPDR_EM_LINE * out->font_hud_px);
    if (out->hud[2] > W - m)
        return too_small(W, H, layout, "the heads-up line does not fit its width");
    int panel_y0;
    cpd_status st = chart_layout(out, layout, &panel_y0);
    if (st.code)
        return st;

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
    /* split: side by side in a landscape frame, stacked in a portrait one */
    const int stack = out->nviews == 2 && H > W;
    for (int i = 0; i < out->nviews; i++) {
        cpdr_view *v = &out->view[i];
        if (stack) {
            v->x = 0;
            v->w = W;
            v->y = vy0 + i * (vy1 - vy0) / 2;
            v->h = vy0 + (i + 1) * (vy1 - vy0) / 2 - v->y;
        } else {
            v->x = i * W / out->nviews;
            v->w = (i + 1) * W / out->nviews - v->x;
            v->y = vy0;
            v->h = vy1 - vy0;
        }
        v->field = layout == 2 || (layout == 0 && i == 1) ? CPDR_FIELD_MAGNETIZATION : CPDR_FIELD_TEMPERATURE;
        if (v->h < 4 * lab)
            return too_small(W, H, layout, "no room for the views between the heads-up line and the chart");
        st = view_columns(v, out, layout);
        if (st.code)
            return st;
        if (!fit_view(v, s, bb, m, lab))
            return too_small(W, H, layout, "the close-up of the bob does not fit beside the swing");
    }
    (void)lab;
    return cpd_ok();
}

static int add_box(cpdr_box *out, int n, int cap, const double r[4], const char *name, int view, int inside)
{
    if (n >= cap)
        return n;
    memcpy(out[n].r, r, sizeof out[n].r);
    if (view >= 0)
        snprintf(out[n].name, sizeof out[n].name, "view %d %s", view, name);
    else
        snprintf(out[n].name, sizeof out[n].name, "%s", name);
    out[n].inside = inside;
    return n + 1;
}

int cpdr_layout_boxes(const cpdr_frame_layout *lay, cpdr_box *out, int cap)
{
    int n = 0;
    n = add_box(out, n, cap, lay->hud, "heads-up line", -1, -1);
    const double plot[4] = { lay->chart_x, lay->chart_y, lay->chart_x + lay->chart_w,
                             lay->chart_y + lay->chart_h };
    n = add_box(out, n, cap, plot, "chart", -1, -1);
    n = add_box(out, n, cap, lay->chart_ylabels, "chart theta labels", -1, -1);
    n = add_box(out, n, cap, lay->chart_xlabels, "chart time labels", -1, -1);
    n = add_box(out, n, cap, lay->chart_theta_title, "chart theta title", -1, -1);
    n = add_box(out, n, cap, lay->chart_t_title, "chart time title", -1, -1);
    for (int i = 0; i < lay->nviews; i++) {
        const cpdr_view *v = &lay->view[i];
        const int area = n;
        n = add_box(out, n, cap, v->area, "scene area", i, -1);
        const double bar[4] = { v->cbar_x - 1, v->cbar_y - v->cbar_ext_px - 1, v->cbar_x + v->cbar_w + 1,
                                v->cbar_y + v->cbar_h + v->cbar_ext_px + 1 };
        n = add_box(out, n, cap, bar, "colour bar", i, -1);
        n = add_box(out, n, cap, v->cbar_labels, "colour-bar labels", i, -1);
        n = add_box(out, n, cap, v->cbar_title, "colour-bar title", i, -1);
        const double rr = v->inset_r_px + v->inset_outline_px + v->inset_mark_px;
        const double disc[4] = { v->inset_c_px[0] - rr, v->inset_c_px[1] - rr, v->inset_c_px[0] + rr,
                                 v->inset_c_px[1] + rr };
        n = add_box(out, n, cap, disc, "inset", i, area);
        const double lw = 0.5 * CPDR_EM_INSET_LABEL * lay->font_label_px,
                     lh = 0.5 * CPDR_EM_LINE * lay->font_label_px;
        const double label[4] = { v->inset_label_px[0] - lw, v->inset_label_px[1] - lh,
                                  v->inset_label_px[0] + lw, v->inset_label_px[1] + lh };
        n = add_box(out, n, cap, label, "inset label", i, area);
    }
    return n;
}

int cpdr_layout_min_size(int width_px, int height_px, int layout, const cpd_scene *s, int *w, int *h)
{
    cpdr_frame_layout lay;
    for (int k = 1; k <= 8 * 8; k++) {
        const double f = pow(2.0, k / 8.0);
        const int tw = (int)ceil(width_px * f), th = (int)ceil(height_px * f);
        if (tw > CPD_FRAME_SIDE_MAX_PX || th > CPD_FRAME_SIDE_MAX_PX)
            break;
        if (cpdr_layout_compute(tw, th, layout, s, &lay).code == CPD_OK) {
            *w = tw;
            *h = th;
            return 1;
        }
    }
    *w = *h = 0;
    return 0;
}
