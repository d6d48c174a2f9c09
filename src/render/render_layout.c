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
    label[0] = c[0] - 0.5 * label_w;
    label[2] = c[0] + 0.5 * label_w;
    label[1] = c[1] + rad;
    label[3] = c[1] + rad + label_h;
}

typedef struct view_fit {
    double scale_px_m, origin_px[2], c[2], r_px, mag;
} view_fit;

typedef struct fit_ctx {
    inset_obstacles ow;
    double bb[4], ax, ay, aw, ah, outline, gap, label_w, label_h, title[4];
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
    inset_at_corner(k, x->ax, x->ay, x->aw, x->ah, rad + x->outline, x->label_w, x->label_h, c, label);
    if (!inset_clear(&t, &x->ow, x->title, c, rad + x->outline, label, x->gap))
        return 0;
    *out = (view_fit){ sc, { t.origin_px[0], t.origin_px[1] }, { c[0], c[1] }, rad, mag };
    return 1;
}

/* Choose the main scene's scale and placement and the inset's corner and size
 * together: the largest scale (steps of 2 %, down to half the plain framing) at which
 * an inset of radius >= CPDR_INSET_FRAC_MIN of the view height fits; at that scale
 * the largest inset up to CPDR_INSET_FRAC_MAX; ties keep the earlier (more centred)
 * placement. The magnification is a multiple of 0.5 so its label is exact. */
static void fit_view(cpdr_view *v, const cpd_scene *s, const double bb[4], double ax, double ay, double aw,
                     double ah, int margin, int label_px)
{
    fit_ctx x;
    obstacles_world(s, &x.ow);
    memcpy(x.bb, bb, sizeof x.bb);
    x.ax = ax;
    x.ay = ay;
    x.aw = aw;
    x.ah = ah;
    x.outline = fmax(1.0, v->h / 360.0);
    x.gap = fmax(3.0, margin);
    x.label_h = 1.35 * label_px;
    x.label_w = 7.0 * label_px; /* "slice xz, x3.5" */
    const double title[4] = { v->x + v->w - 6.0 * label_px, v->y, v->x + v->w,
                              v->cbar_y - v->cbar_ext_px - 0.25 * margin };
    memcpy(x.title, title, sizeof title);
    const double s_full = fmin(aw / (bb[1] - bb[0]), ah / (bb[3] - bb[2]));
    view_fit best;
    memset(&best, 0, sizeof best);
    int found = 0;
    for (int step = 0; step <= 25 && !found; step++) {
        const double sc = (1.0 - 0.02 * step) * s_full, bob_px = s->bob_radius_m * sc;
        const double mag0 = fmax(1.5, ceil(2.0 * CPDR_INSET_FRAC_MIN * v->h / bob_px) / 2.0);
        for (int pl = 0; pl < 9; pl++)
            for (int k = 0; k < 4; k++) {
                view_fit f;
                double mag = found ? best.mag + 0.5 : mag0;
                while (mag * bob_px <= CPDR_INSET_FRAC_MAX * v->h && fits(v, s, &x, sc, pl, k, mag, &f)) {
                    best = f;
                    found = 1;
                    mag += 0.5;
                }
            }
    }
    if (!found) {
        /* nothing fits (an odd geometry): centred scene, a small inset top-left */
        best.scale_px_m = s_full;
        best.origin_px[0] = ax + 0.5 * aw - s_full * 0.5 * (bb[0] + bb[1]);
        best.origin_px[1] = ay + 0.5 * ah + s_full * 0.5 * (bb[2] + bb[3]);
        best.mag = 1.5;
        best.r_px = 1.5 * s->bob_radius_m * s_full;
        double label[4];
        inset_at_corner(0, ax, ay, aw, ah, best.r_px + x.outline, x.label_w, x.label_h, best.c, label);
    }
    v->scale_px_m = best.scale_px_m;
    v->origin_px[0] = best.origin_px[0];
    v->origin_px[1] = best.origin_px[1];
    v->inset_c_px[0] = best.c[0];
    v->inset_c_px[1] = best.c[1];
    v->inset_r_px = best.r_px;
    v->inset_mag = best.mag;
    v->inset_outline_px = x.outline;
    v->inset_mark_px = 0.8 * x.gap;
    v->inset_label_px[0] = best.c[0];
    v->inset_label_px[1] = best.c[1] + best.r_px + x.outline + 0.5 * x.label_h;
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

    /* strip chart at the bottom: plot area inside a panel, labels left and below */
    const int chart_total = (int)lround(0.22 * H);
    const int panel_y0 = H - chart_total;
    out->chart_x = m + (int)lround(2.6 * lab) + m;
    out->chart_y = panel_y0 + m + lab / 2;
    out->chart_w = W - out->chart_x - m - (int)lround(3.8 * lab);
    out->chart_h = H - m / 2 - (int)lround(1.35 * lab) - out->chart_y;
    if (out->chart_h < 4)
        out->chart_h = 4;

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
        v->cbar_ext_px = clampi((int)lround(0.8 * v->cbar_w), 4, 48);
        v->cbar_y = v->y + (int)lround(1.5 * lab) + m / 2 + v->cbar_ext_px;
        v->cbar_h = v->y + v->h - m - v->cbar_ext_px - v->cbar_y;
        if (v->cbar_h < 8)
            v->cbar_h = 8;
        /* fit the world box into the rest, centred, aspect preserved */
        const double ax = v->x + m, aw = (v->cbar_x - m) - ax;
        const double ay = v->y + m * 0.5, ah = v->h - 1.5 * m;
        if (aw < 8 || ah < 8)
            return cpd_error(CPD_ERR_INPUT, "render: frame %dx%d is too small for layout %d", W, H, layout);
        fit_view(v, s, bb, ax, ay, aw, ah, m, lab);
    }
    return cpd_ok();
}
