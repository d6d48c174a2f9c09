/* The overlays over the bobs, batched on the CPU (no GL header): the inset's outline
 * and label, the colour bars with their ticks (curiepend/ticks.h, the rule the figures
 * use), the view divider, the theta(t) strip chart and the heads-up line. */
#include <math.h>
#include <stdio.h>

#include "colormap.h"
#include "curiepend/ticks.h"
#include "render_batch.h"

void cpdr_inset_direction(int cutaway, double theta_rad, const double d[3], double screen[2],
                          double *toward_viewer)
{
    /* the material x and y axes as the scene shows them (rotated by theta); a slice xz
     * (yz) is turned into the screen about its line in the plane of motion, +z taking
     * the place of material +y (+x): the viewer then sits on the material -y (-x) side
     * (shaders/bob.frag, README "Slices") */
    const double c = cos(theta_rad), s = sin(theta_rad);
    const double ex[2] = { c, s }, ey[2] = { -s, c };
    double u, w;
    if (cutaway == 2) {
        u = d[0], w = d[2], *toward_viewer = -d[1];
    } else if (cutaway == 3) {
        u = d[2], w = d[1], *toward_viewer = -d[0];
    } else {
        u = d[0], w = d[1], *toward_viewer = d[2];
    }
    screen[0] = u * ex[0] + w * ey[0];
    screen[1] = u * ex[1] + w * ey[1];
}

/* one orientation mark of the inset: a triangle on the outside of the ring pointing
 * along the direction's screen projection (when it is not mostly out of the screen),
 * and a dot (toward the viewer) or cross (away) in a small circle at the fixed angle
 * sym_deg when it is mostly out of the screen */
static void draw_mark(cpdr_batch *b, const cpdr_view *v, const double d_material[3], double theta_rad,
                      double sym_deg, cpdr_rgba8 col)
{
    double sc[2], tow;
    cpdr_inset_direction(b->cutaway, theta_rad, d_material, sc, &tow);
    const double r0 = v->inset_r_px + v->inset_outline_px, hgt = v->inset_mark_px;
    const double *c = v->inset_c_px, len = hypot(sc[0], sc[1]);
    if (len >= 0.3) {
        const double ux = sc[0] / len, uy = -sc[1] / len; /* pixels: y down */
        const double tip[2] = { c[0] + (r0 + hgt) * ux, c[1] + (r0 + hgt) * uy };
        const double b0[2] = { c[0] + r0 * ux - 0.6 * hgt * uy, c[1] + r0 * uy + 0.6 * hgt * ux };
        const double b1[2] = { c[0] + r0 * ux + 0.6 * hgt * uy, c[1] + r0 * uy - 0.6 * hgt * ux };
        cpdr_push_tri(b, b0, tip, b1, col);
    }
    if (fabs(tow) > 0.7) {
        const double a = sym_deg * CPDR_DEG, rs = 0.5 * hgt, lw = fmax(1.0, 0.2 * hgt);
        const double o[2] = { c[0] + (r0 + rs) * cos(a), c[1] - (r0 + rs) * sin(a) };
        cpdr_push_ring(b, o, rs - 0.5 * lw, lw, col);
        if (tow > 0)
            cpdr_push_disc(b, o, 0.3 * rs, col);
        else {
            const double k = 0.5 * rs;
            const double a0[2] = { o[0] - k, o[1] - k }, a1[2] = { o[0] + k, o[1] + k };
            const double q0[2] = { o[0] - k, o[1] + k }, q1[2] = { o[0] + k, o[1] - k };
            cpdr_push_line(b, a0, a1, lw, col);
            cpdr_push_line(b, q0, q1, lw, col);
        }
    }
}

/* the marks of every inset: toward the magnet centre (the magnet's N colour) and along
 * the motion (+theta direction times the sign of omega; dimmed at rest, omega = 0) */
static void draw_orientation(cpdr_batch *b, const cpdr_view *v, const cpd_scene *s)
{
    const double c = cos(s->theta_rad), sn = sin(s->theta_rad);
    const double gx = s->magnet_center_m[0] - s->bob_center_m[0],
                 gy = s->magnet_center_m[1] - s->bob_center_m[1];
    const double gl = hypot(gx, gy);
    if (gl > 0.0) {
        /* global -> material: Rz(-theta) (docs/model.md §1) */
        const double dm[3] = { (c * gx + sn * gy) / gl, (-sn * gx + c * gy) / gl, 0.0 };
        draw_mark(b, v, dm, s->theta_rad, 135.0, cpdr_col8(CPDR_RGB_MARK_MAGNET, 255));
    }
    const double dv[3] = { s->omega_rad_s < 0.0 ? -1.0 : 1.0, 0.0, 0.0 };
    draw_mark(b, v, dv, s->theta_rad, 45.0,
              s->omega_rad_s != 0.0 ? cpdr_col8(CPDR_RGB_MARK_MOTION, 255) : cpdr_col8(CPDR_RGB_DIM, 255));
}

/* the inset's outline ring (just outside the magnified bob), its orientation marks and
 * its label: "bob, xN", or "slice xz, xN" when the inset shows a cutaway */
static void draw_inset_frame(cpdr_batch *b, const cpdr_view *v, const cpd_scene *s)
{
    static const char *const planes[4] = { "", "xy", "xz", "yz" };
    const double w = v->inset_outline_px;
    cpdr_batch_part(b, 0);
    cpdr_push_ring(b, v->inset_c_px, v->inset_r_px + 0.5 * w, w, cpdr_col8(CPDR_RGB_DIM, 255));
    cpdr_batch_part(b, 1);
    draw_orientation(b, v, s);
    cpdr_batch_part(b, 0);
    char mag[32], buf[64];
    snprintf(mag, sizeof mag, v->inset_mag == floor(v->inset_mag) ? "%.0f" : "%.1f", v->inset_mag);
    /* a plain "x": the font atlas (render_text.c) has no multiplication sign */
    if (b->cutaway >= 1 && b->cutaway <= 3)
        snprintf(buf, sizeof buf, "slice %s, x%s", planes[b->cutaway], mag);
    else
        snprintf(buf, sizeof buf, "bob, x%s", mag);
    cpdr_push_text(b, CPDR_FONT_LABEL, buf, v->inset_label_px[0],
                   cpdr_centred_baseline(b, CPDR_FONT_LABEL, v->inset_label_px[1]), 1,
                   cpdr_col8(CPDR_RGB_TEXT, 255));
}

static void span_add(double span[2], double x)
{
    span[0] = fmin(span[0], x);
    span[1] = fmax(span[1], x);
}

/* the volume nodes of column k (every shell and row) */
static void span_column(const float *vol, const cpd_scene *s, int k, double span[2])
{
    for (long ij = 0; ij < (long)s->nr * s->ngamma; ij++)
        span_add(span, vol[ij * s->nphi + k]);
}

/* the columns the interpolation at column coordinate gx reads (one when gx is a node) */
static void span_columns_at(const float *vol, const cpd_scene *s, double gx, double span[2])
{
    const double x0 = floor(gx);
    const int k0 = (int)fmod(x0, (double)s->nphi);
    span_column(vol, s, k0, span);
    if (gx > x0)
        span_column(vol, s, (k0 + 1) % s->nphi, span);
}

/* the nodes the slice of the cutaway interpolates from (shaders/bob.frag): xy the
 * gamma = pi/2 row(s), xz the columns at phi = 0 and pi, yz those at phi = +-pi/2 */
static void span_slice(const float *vol, const cpd_scene *s, int cutaway, double span[2])
{
    const int ng = s->ngamma, np = s->nphi;
    if (cutaway == 1) {
        for (int i = 0; i < s->nr; i++)
            for (int j = (ng - 1) / 2; j <= ng / 2; j++)
                for (int k = 0; k < np; k++)
                    span_add(span, vol[((long)i * ng + j) * np + k]);
    } else if (cutaway == 2) {
        span_columns_at(vol, s, 0.0, span);
        span_columns_at(vol, s, 0.5 * np, span);
    } else if (cutaway == 3) {
        span_columns_at(vol, s, 0.25 * np, span);
        span_columns_at(vol, s, 0.75 * np, span);
    }
}

/* min and max of the nodal values the view's bobs show (the surface, and with a
 * cutaway the nodes its slice is interpolated from); NaN-free fields assumed (the
 * scene's contract) */
static void shown_span(const cpdr_batch *b, const cpdr_view *v, const cpd_scene *s, double span[2])
{
    const int mag = v->field == CPDR_FIELD_MAGNETIZATION;
    const float *surf = mag ? s->surface_M_A_m : s->surface_T_C, *vol = mag ? s->volume_M_A_m : s->volume_T_C;
    span[0] = INFINITY;
    span[1] = -INFINITY;
    const long ns = (long)s->ngamma * s->nphi;
    for (long i = 0; surf && i < ns; i++)
        span_add(span, surf[i]);
    if (b->cutaway && vol)
        span_slice(vol, s, b->cutaway, span);
}

/* matplotlib's "extend": a triangle in the under (over) colour below (above) the bar,
 * exactly when some shown value lies below (above) the range */
static void draw_extends(cpdr_batch *b, const cpdr_view *v, const cpd_scene *s, const float range[2])
{
    double span[2];
    shown_span(b, v, s, span);
    const double x0 = v->cbar_x, x1 = v->cbar_x + v->cbar_w, xm = 0.5 * (x0 + x1);
    const double top = v->cbar_y, bot = v->cbar_y + v->cbar_h, e = v->cbar_ext_px;
    if (span[0] < range[0]) {
        const double p0[2] = { x0, bot }, p1[2] = { x1, bot }, p2[2] = { xm, bot + e };
        cpdr_push_tri(b, p0, p1, p2, cpdr_col8(CPDR_RGB_UNDER, 255));
    }
    if (span[1] > range[1]) {
        const double p0[2] = { x0, top }, p1[2] = { xm, top - e }, p2[2] = { x1, top };
        cpdr_push_tri(b, p0, p1, p2, cpdr_col8(CPDR_RGB_OVER, 255));
    }
}

int cpdr_cbar_ticks(const float range[2], cpdr_field f, double *ticks, int cap, double *step)
{
    const double unit = f == CPDR_FIELD_MAGNETIZATION ? 1e-3 : 1.0;
    return cpdio_ticks(range[0] * unit, range[1] * unit, 5, ticks, cap, step);
}

int cpdr_chart_theta_ticks(const double axis[2], double ch_px, int label_px, double *ticks, int cap,
                           double *step)
{
    const double lo = axis[0], hi = axis[1];
    const int target = cpdr_clampi((int)(ch_px / (1.6 * label_px)), 1, 8);
    int nt = cpdio_ticks(lo, hi, target, ticks, cap, step);
    if (*step >= 1.0)
        return nt;
    /* whole degrees at least (the label column is sized for them: render_layout.c) */
    nt = 0;
    *step = 1.0;
    for (double k = ceil(lo); nt < cap && k <= hi; k += 1.0)
        ticks[nt++] = k == 0.0 ? 0.0 : k;
    return nt;
}

int cpdr_chart_time_ticks(double t_end_s, double cw_px, int label_px, double *ticks, int cap, double *step)
{
    const double tstep = cpdio_tick_step(t_end_s, cpdr_clampi((int)(cw_px / (4.0 * label_px)), 2, 10));
    *step = tstep;
    int n = 0;
    /* a running sum (not cpdio_ticks' k * step), as the frames had it */
    for (double t = 0.0; n < cap && t <= t_end_s + 1e-9 * tstep; t += tstep)
        ticks[n++] = t;
    return n;
}

static void draw_colorbar(cpdr_batch *b, const cpdr_view *v, const cpd_scene *s)
{
    const cpd_cmap map = v->field == CPDR_FIELD_MAGNETIZATION ? CPD_CMAP_VIRIDIS : CPD_CMAP_INFERNO;
    float range[2];
    cpdr_field_range(s, v->field, range);
    const int x0 = v->cbar_x, y0 = v->cbar_y, bw = v->cbar_w, bh = v->cbar_h;
    cpdr_push_rect(b, x0 - 1, y0 - 1, x0 + bw + 1, y0 + bh + 1, cpdr_col8(CPDR_RGB_DIM, 255));
    /* one strip per pixel row, coloured by the same nearest-entry rule as the bob */
    for (int j = 0; j < bh; j++) {
        const float u = ((float)j + 0.5f) / (float)bh;
        uint8_t rgb[3];
        cpdr_colormap_rgb8(map, cpdr_colormap_index(range[0] + u * (range[1] - range[0]), range[0], range[1]),
                           rgb);
        cpdr_push_rect(b, x0, y0 + bh - j - 1, x0 + bw, y0 + bh - j, cpdr_col8(rgb[0], rgb[1], rgb[2], 255));
    }
    draw_extends(b, v, s, range);
    /* ticks in display units: deg C, or kA/m for |M| */
    const double unit = v->field == CPDR_FIELD_MAGNETIZATION ? 1e-3 : 1.0;
    const double lo = range[0] * unit, hi = range[1] * unit;
    const cpdr_rgba8 tc = cpdr_col8(CPDR_RGB_TEXT, 255);
    const int tick = cpdr_clampi(bw / 3, 3, 12);
    double ticks[64], step;
    const int nt = cpdr_cbar_ticks(range, v->field, ticks, 64, &step);
    const double lx = x0 + bw + tick + 2, lw_max = v->cbar_labels[2] - lx;
    for (int k = 0; k < nt; k++) {
        const double t = ticks[k];
        const double y = y0 + bh - (t - lo) / (hi - lo) * bh;
        cpdr_push_rect(b, x0 + bw, y - 0.5 * fmax(1.0, b->h / 480.0), x0 + bw + tick,
                       y + 0.5 * fmax(1.0, b->h / 480.0), tc);
        char buf[64];
        cpdio_tick_label(t, step, buf, sizeof buf);
        if (cpdr_text_width_px(b->font, CPDR_FONT_LABEL, buf) <= lw_max) /* its box: render_view.h */
            cpdr_push_text(b, CPDR_FONT_LABEL, buf, lx, cpdr_centred_baseline(b, CPDR_FONT_LABEL, y), 0, tc);
    }
    const char *title = v->field == CPDR_FIELD_MAGNETIZATION ? "|M| (kA/m)" : "T (" CPDR_U_DEG "C)";
    if (cpdr_text_width_px(b->font, CPDR_FONT_LABEL, title) <= v->cbar_title[2] - v->cbar_title[0])
        cpdr_push_text(b, CPDR_FONT_LABEL, title, v->cbar_title[2],
                       cpdr_centred_baseline(b, CPDR_FONT_LABEL, 0.5 * (v->cbar_title[1] + v->cbar_title[3])),
                       2, tc);
}

/* The strip chart's theta axis [deg]: the run's theta extremes (the whole run's when the
 * frames are drawn after it, else the history's so far), padded by 8 % of their span and
 * at least 2 deg wide, so a 5 deg swing fills the chart; the fixed swing range when the
 * scene has no history. */
void cpdr_chart_theta_axis(const cpd_scene *s, double out[2])
{
    double lo = s->theta_range_deg[0], hi = s->theta_range_deg[1];
    if (s->nhist < 1 || !isfinite(lo) || !isfinite(hi) || hi < lo) {
        lo = CPDR_SWING_MIN_DEG;
        hi = CPDR_SWING_MAX_DEG;
    }
    const double pad = fmax(0.08 * (hi - lo), 0.5 * fmax(0.0, 2.0 - (hi - lo)));
    out[0] = lo - pad;
    out[1] = hi + pad;
}

/* the heated window on the chart's theta axis: a faint band with its edges marked,
 * clipped to the axis */
static void chart_heater(cpdr_batch *b, const cpd_scene *s, double x0, double y0, double cw, double ch,
                         double lo, double hi, double lw)
{
    if (!s->heater_present)
        return;
    const double e[2] = { s->heater_min_rad / CPDR_DEG, s->heater_max_rad / CPDR_DEG };
    const double a = fmax(e[0], lo), z = fmin(e[1], hi);
    if (z > a)
        cpdr_push_rect(b, x0, y0 + ch - (z - lo) / (hi - lo) * ch, x0 + cw,
                       y0 + ch - (a - lo) / (hi - lo) * ch, cpdr_col8(245, 140, 40, 28));
    for (int i = 0; i < 2; i++)
        if (e[i] >= lo && e[i] <= hi) {
            const double y = y0 + ch - (e[i] - lo) / (hi - lo) * ch;
            cpdr_push_rect(b, x0, y - 0.5 * lw, x0 + cw, y + 0.5 * lw, cpdr_col8(245, 140, 40, 170));
        }
}

void cpdr_batch_chart(cpdr_batch *b, const cpdr_frame_layout *lay, const cpd_scene *s)
{
    const double x0 = lay->chart_x, y0 = lay->chart_y, cw = lay->chart_w, ch = lay->chart_h;
    double axis[2];
    cpdr_chart_theta_axis(s, axis);
    const double lo = axis[0], hi = axis[1];
    const double t_end = s->t_end_s > 0.0 ? s->t_end_s : 1.0;
    const cpdr_rgba8 grid = cpdr_col8(CPDR_RGB_DIM, 50), tc = cpdr_col8(CPDR_RGB_TEXT, 255);
    const double lw = fmax(1.0, b->h / 480.0);
    cpdr_push_rect(b, x0, y0, x0 + cw, y0 + ch, cpdr_col8(24, 26, 31, 255));
    chart_heater(b, s, x0, y0, cw, ch, lo, hi, lw);

    /* theta grid and labels at nice ticks (curiepend/ticks.h), as many as fit one label
     * height and a half apart */
    const int lab = lay->font_label_px;
    double ticks[64], tstep_deg;
    const int nt = cpdr_chart_theta_ticks(axis, ch, lab, ticks, 64, &tstep_deg);
    for (int k = 0; k < nt; k++) {
        const double y = y0 + ch - (ticks[k] - lo) / (hi - lo) * ch;
        cpdr_push_rect(b, x0, y - 0.5 * lw, x0 + cw, y + 0.5 * lw,
                       ticks[k] == 0.0 ? cpdr_col8(CPDR_RGB_DIM, 140) : grid);
        char buf[64];
        cpdio_tick_label(ticks[k], tstep_deg, buf, sizeof buf);
        if (cpdr_text_width_px(b->font, CPDR_FONT_LABEL, buf) <=
            lay->chart_ylabels[2] - lay->chart_ylabels[0])
            cpdr_push_text(b, CPDR_FONT_LABEL, buf, lay->chart_ylabels[2],
                           cpdr_centred_baseline(b, CPDR_FONT_LABEL, y), 2, tc);
    }
    /* time ticks; labels inside the plot's width (the first left-aligned, one that would
     * pass the right end right-aligned, one that would touch its neighbour dropped) */
    double tt[256], tstep;
    const int ntt = cpdr_chart_time_ticks(t_end, cw, lab, tt, 256, &tstep);
    const double base = lay->chart_xlabels[1] + 0.3 * lab + cpdr_font_ascent_px(b->font, CPDR_FONT_LABEL);
    double prev_end = -INFINITY;
    for (int k = 0; k < ntt; k++) {
        const double t = tt[k], x = x0 + t / t_end * cw;
        cpdr_push_rect(b, x - 0.5 * lw, y0 + ch, x + 0.5 * lw, y0 + ch + 0.3 * lab, tc);
        char buf[64];
        cpdio_tick_label(t, tstep, buf, sizeof buf);
        const double w = cpdr_text_width_px(b->font, CPDR_FONT_LABEL, buf);
        double left = k == 0 ? x : x - 0.5 * w;
        if (left + w > x0 + cw)
            left = x0 + cw - w;
        if (left < prev_end + 0.5 * lab || left < x0)
            continue;
        cpdr_push_text(b, CPDR_FONT_LABEL, buf, left, base, 0, tc);
        prev_end = left + w;
    }
    cpdr_push_text(b, CPDR_FONT_LABEL, "t (s)", lay->chart_t_title[0], base, 0, tc);
    /* axis title in the right-hand column, clear of the curve and the tick labels */
    cpdr_push_text(b, CPDR_FONT_LABEL, CPDR_U_THETA " (" CPDR_U_DEG ")", lay->chart_theta_title[0],
                   cpdr_centred_baseline(b, CPDR_FONT_LABEL,
                                         0.5 * (lay->chart_theta_title[1] + lay->chart_theta_title[3])),
                   0, tc);

    /* the time line moves; the curve after it is drawn in static parts */
    cpdr_batch_part(b, 1);
    const double tx = x0 + fmin(fmax(s->t_s / t_end, 0.0), 1.0) * cw;
    cpdr_push_rect(b, tx - 0.5 * lw, y0, tx + 0.5 * lw, y0 + ch, cpdr_col8(CPDR_RGB_DIM, 110));

    /* the curve: dense samples (several per pixel column) become one quad per column
     * spanning its values, so the cost is bounded by the chart width, not by nhist;
     * sparse samples (one per frame) are joined by straight segments */
    if (!s->hist_t_s || !s->hist_theta_deg || s->nhist < 1)
        return;
    const cpdr_rgba8 cc = cpdr_col8(110, 205, 240, 255);
    const double thick = fmax(1.5, b->h / 360.0);
    const int ncol = (int)cw;
    /* the curve in static parts of `chunk` columns (render_layer.h): a finished stretch
     * stays the same from frame to frame and goes into the static layer; at most 128 */
    const int chunk = ncol / 128 > 32 ? ncol / 128 + 1 : 32;
    int cur = -1, part_chunk = -1;
    double ymin = 0, ymax = 0, xprev = 0, yprev = 0;
    for (int i = 0; i <= s->nhist; i++) {
        int col = ncol;
        double x = 0.0, y = 0.0;
        if (i < s->nhist) {
            const double th = fmin(fmax((double)s->hist_theta_deg[i], lo), hi);
            y = y0 + ch - (th - lo) / (hi - lo) * ch;
            x = x0 + fmin(fmax(s->hist_t_s[i] / t_end, 0.0), 1.0) * cw;
            col = cpdr_clampi((int)floor(x - x0), 0, ncol - 1);
        }
        if (col != cur) {
            if (cur >= 0 && cur / chunk != part_chunk) {
                part_chunk = cur / chunk;
                cpdr_batch_part(b, 0);
            }
            if (cur >= 0)
                cpdr_push_rect(b, x0 + cur - 0.5 * (thick - 1.0), ymin - 0.5 * thick,
                               x0 + cur + 1 + 0.5 * (thick - 1.0), ymax + 0.5 * thick, cc);
            if (i == s->nhist)
                break;
            if (cur >= 0 && col > cur + 1) {
                const double a[2] = { xprev, yprev }, e[2] = { x, y };
                cpdr_push_line(b, a, e, thick, cc);
                ymin = ymax = y;
            } else
                ymin = ymax = cur >= 0 ? yprev : y;
            cur = col;
        }
        if (y < ymin)
            ymin = y;
        if (y > ymax)
            ymax = y;
        xprev = x;
        yprev = y;
    }
}

void cpdr_batch_hud(cpdr_batch *b, const cpdr_frame_layout *lay, const cpd_scene *s)
{
    char th[64], om[64], tmin[64], tmax[64], buf[400];
    cpdio_format_fixed(s->theta_rad / CPDR_DEG, 1, th, sizeof th);
    cpdio_format_fixed(s->omega_rad_s, 2, om, sizeof om);
    cpdio_format_fixed(s->T_min_C, 1, tmin, sizeof tmin);
    cpdio_format_fixed(s->T_max_C, 1, tmax, sizeof tmax);
    const char *heater = !s->heater_present ? "no heater" : s->heater_on ? "heater ON" : "heater OFF";
    const char *magnet = s->magnet_on ? "" : "   magnet off";
    snprintf(buf, sizeof buf,
             "t = %.3f s    " CPDR_U_THETA " = %s" CPDR_U_DEG "    " CPDR_U_THETA CPDR_U_PRIME
             " = %s rad/s    T min/max = %s / %s " CPDR_U_DEG "C    %s%s",
             s->t_s, th, om, tmin, tmax, heater, magnet);
    const int avail = lay->width_px - 2 * lay->margin_px;
    if (cpdr_text_width_px(b->font, CPDR_FONT_HUD, buf) > avail)
        snprintf(buf, sizeof buf,
                 "t=%.3f s  " CPDR_U_THETA "=%s" CPDR_U_DEG "  " CPDR_U_THETA CPDR_U_PRIME
                 "=%s rad/s  T %s/%s " CPDR_U_DEG "C  %s%s",
                 s->t_s, th, om, tmin, tmax, heater, s->magnet_on ? "" : "  magnet off");
    /* the shortest line, whose room the layout keeps (CPDR_EM_HUD_MIN) */
    if (cpdr_text_width_px(b->font, CPDR_FONT_HUD, buf) > avail)
        snprintf(buf, sizeof buf, "t=%.3f s  " CPDR_U_THETA "=%s" CPDR_U_DEG, s->t_s, th);
    cpdr_push_text(b, CPDR_FONT_HUD, buf, lay->margin_px,
                   0.5 * lay->margin_px + cpdr_font_ascent_px(b->font, CPDR_FONT_HUD), 0,
                   cpdr_col8(CPDR_RGB_TEXT, 255));
}

void cpdr_batch_view_overlays(cpdr_batch *b, int i, const cpdr_view *v, const cpd_scene *s)
{
    draw_inset_frame(b, v, s);
    cpdr_batch_part(b, 0);
    draw_colorbar(b, v, s);
    cpdr_batch_part(b, 0);
    if (i > 0 && v->x > 0) /* side by side */
        cpdr_push_rect(b, v->x - 0.5, v->y, v->x + 0.5, v->y + v->h, cpdr_col8(CPDR_RGB_DIM, 80));
    else if (i > 0) /* stacked (a portrait frame) */
        cpdr_push_rect(b, v->x, v->y - 0.5, v->x + v->w, v->y + 0.5, cpdr_col8(CPDR_RGB_DIM, 80));
}
