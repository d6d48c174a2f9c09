/* The scene's own elements, batched on the CPU (no GL header): the heater window, the
 * swing arc, rod and pivot, the magnet (under the bobs), and the impostor quads of the
 * bob and its magnified inset with their draw parameters. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "colormap.h"
#include "render_batch.h"

static void draw_heater(cpdr_batch *b, const cpdr_view *v, const cpd_scene *s)
{
    if (!s->heater_present)
        return;
    /* brighter while the heater is on */
    const cpdr_rgba8 c = cpdr_col8(245, 140, 40, s->heater_on ? 100 : 40);
    const double rw = cpdr_heater_radius_m(s);
    /* one convex polygon per half turn at most (the pivot and its arc points): drawn as
     * one shape, its anti-aliased edges stay on its outline (cpdr_push_poly) */
    const double span = s->heater_max_rad - s->heater_min_rad;
    const int npart = span < CPDR_PI ? 1 : 2, nseg = 24 / npart;
    for (int part = 0; part < npart; part++) {
        double p[26][2]; /* the pivot and nseg + 1 arc points */
        cpdr_world_to_px(v, 0.0, 0.0, p[0]);
        for (int i = 0; i <= nseg; i++) {
            const double a = s->heater_min_rad + span * (part * nseg + i) / (npart * nseg);
            cpdr_world_to_px(v, rw * sin(a), -rw * cos(a), p[1 + i]);
        }
        cpdr_push_poly(b, (const double(*)[2])p, nseg + 2, c);
    }
}

static void draw_swing_arc(cpdr_batch *b, const cpdr_view *v, const cpd_scene *s)
{
    const cpdr_rgba8 c = cpdr_col8(CPDR_RGB_DIM, 60);
    const int nseg = 48;
    const double w = fmax(1.0, 0.0025 * b->h);
    for (int i = 0; i < nseg; i++) {
        const double a0 =
            (CPDR_SWING_MIN_DEG + (CPDR_SWING_MAX_DEG - CPDR_SWING_MIN_DEG) * i / nseg) * CPDR_DEG;
        const double a1 =
            (CPDR_SWING_MIN_DEG + (CPDR_SWING_MAX_DEG - CPDR_SWING_MIN_DEG) * (i + 1) / nseg) * CPDR_DEG;
        double p0[2], p1[2];
        cpdr_world_to_px(v, s->L_m * sin(a0), -s->L_m * cos(a0), p0);
        cpdr_world_to_px(v, s->L_m * sin(a1), -s->L_m * cos(a1), p1);
        cpdr_push_line(b, p0, p1, w, c);
    }
}

static void draw_rod_and_pivot(cpdr_batch *b, const cpdr_view *v, const cpd_scene *s)
{
    const double cx = s->bob_center_m[0], cy = s->bob_center_m[1], d = hypot(cx, cy);
    double o[2], e[2];
    cpdr_world_to_px(v, 0.0, 0.0, o);
    /* the rod ends at the bob surface */
    const double f = d > s->bob_radius_m ? (d - s->bob_radius_m) / d : 0.0;
    cpdr_world_to_px(v, f * cx, f * cy, e);
    cpdr_push_line(b, o, e, fmax(2.0, 0.0016 * v->scale_px_m), cpdr_col8(184, 189, 199, 255));
    const double pr = fmax(3.0, 0.0035 * v->scale_px_m);
    cpdr_push_disc(b, o, pr, cpdr_col8(205, 209, 219, 255));
    cpdr_push_disc(b, o, 0.4 * pr, cpdr_col8(60, 62, 70, 255));
}

/* clip the convex polygon p[0..n-1] to {q : (q - c) . nrm >= 0}; returns the new count */
static int clip_halfplane(const double in[][2], int n, const double c[2], const double nrm[2],
                          double out[][2])
{
    int m = 0;
    for (int i = 0; i < n; i++) {
        const double *a = in[i], *b = in[(i + 1) % n];
        const double da = (a[0] - c[0]) * nrm[0] + (a[1] - c[1]) * nrm[1];
        const double db = (b[0] - c[0]) * nrm[0] + (b[1] - c[1]) * nrm[1];
        if (da >= 0.0) {
            out[m][0] = a[0];
            out[m][1] = a[1];
            m++;
        }
        if ((da >= 0.0) != (db >= 0.0)) {
            const double t = da / (da - db);
            out[m][0] = a[0] + t * (b[0] - a[0]);
            out[m][1] = a[1] + t * (b[1] - a[1]);
            m++;
        }
    }
    return m;
}

/* magnet frame (mx, my) [m] -> pixels */
static void magnet_px(const cpdr_view *v, const cpd_scene *s, double mx, double my, double out[2])
{
    const double ct = cos(s->magnet_tilt_rad), st = sin(s->magnet_tilt_rad);
    cpdr_world_to_px(v, s->magnet_center_m[0] + ct * mx - st * my, s->magnet_center_m[1] + st * mx + ct * my,
                     out);
}

/* The magnet seen from +z: its front face, painted like a bar magnet, the half on the
 * +magnetization side red (N) and the other blue (S), with an arrow along the
 * magnetization and N/S letters. Magnetization along +-z: the whole face is N or S
 * with a dot (toward the viewer) or cross (away) symbol. */
static void draw_magnet(cpdr_batch *b, const cpdr_view *v, const cpd_scene *s)
{
    static const int rgb_n[3] = { CPDR_RGB_NORTH }, rgb_s[3] = { CPDR_RGB_SOUTH },
                     rgb_off[3] = { CPDR_RGB_MAGNET_OFF };
    double face[4][2], border[4][2];
    const double pad_m = 1.5 / v->scale_px_m;
    for (int k = 0; k < 4; k++) {
        double wpt[2];
        cpdr_magnet_corner(s, k, pad_m, wpt);
        cpdr_world_to_px(v, wpt[0], wpt[1], border[k]);
        cpdr_magnet_corner(s, k, 0.0, wpt);
        cpdr_world_to_px(v, wpt[0], wpt[1], face[k]);
    }
    cpdr_push_quad(b, border, cpdr_col8(12, 12, 16, 255));
    const double *d = s->magnet_dir;
    const double dn = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!s->magnet_on || !(dn > 0.0)) {
        cpdr_push_quad(b, face, cpdr_col_rgb(rgb_off, 255));
        return;
    }
    const double hx = s->magnet_half_m[0], hy = s->magnet_half_m[1];
    const double inplane = hypot(d[0], d[1]);
    const cpdr_rgba8 mark = cpdr_col8(240, 241, 245, 255);
    double c[2];
    magnet_px(v, s, 0.0, 0.0, c);
    if (inplane < 0.5 * fabs(d[2])) {
        cpdr_push_quad(b, face, cpdr_col_rgb(d[2] > 0 ? rgb_n : rgb_s, 255));
        const double rad = 0.35 * fmin(hx, hy) * v->scale_px_m, lw = fmax(1.5, 0.08 * rad);
        cpdr_push_ring(b, c, rad, lw, mark);
        if (d[2] > 0)
            cpdr_push_disc(b, c, 0.25 * rad, mark);
        else {
            const double k = 0.62 * rad;
            const double a0[2] = { c[0] - k, c[1] - k }, a1[2] = { c[0] + k, c[1] + k };
            const double b0[2] = { c[0] - k, c[1] + k }, b1[2] = { c[0] + k, c[1] - k };
            cpdr_push_line(b, a0, a1, lw, mark);
            cpdr_push_line(b, b0, b1, lw, mark);
        }
        cpdr_push_text(b, CPDR_FONT_LABEL, d[2] > 0 ? "N" : "S", c[0],
                       face[3][1] + 1.2 * cpdr_font_size_px(b->font, CPDR_FONT_LABEL), 1,
                       cpdr_col8(CPDR_RGB_TEXT, 255));
        return;
    }
    /* split the face at the neutral plane (through the centre, normal = in-plane direction) */
    const double a[2] = { d[0] / inplane, d[1] / inplane }, e[2] = { -a[1], a[0] };
    double nrm_px[2], p0[2], p1[2];
    magnet_px(v, s, a[0], a[1], p1);
    nrm_px[0] = p1[0] - c[0];
    nrm_px[1] = p1[1] - c[1];
    double half_poly[8][2];
    /* the S half reaches a pixel under the N half, so the N half's anti-aliased edge
     * on the neutral line is blended over S, not over the border (cpdr_push_poly) */
    const double nl = hypot(nrm_px[0], nrm_px[1]);
    const double c_s[2] = { c[0] + nrm_px[0] / nl, c[1] + nrm_px[1] / nl };
    const double nrm_s[2] = { -nrm_px[0], -nrm_px[1] };
    int n = clip_halfplane((const double(*)[2])face, 4, c_s, nrm_s, half_poly);
    cpdr_push_fan(b, (const double(*)[2])half_poly, n, cpdr_col_rgb(rgb_s, 255));
    n = clip_halfplane((const double(*)[2])face, 4, c, nrm_px, half_poly);
    cpdr_push_fan(b, (const double(*)[2])half_poly, n, cpdr_col_rgb(rgb_n, 255));

    /* arrow S -> N, beside the centre line (the centre stays the pure N/S boundary) */
    const double ext_a = fabs(a[0]) * hx + fabs(a[1]) * hy, ext_e = fabs(e[0]) * hx + fabs(e[1]) * hy;
    const double off = 0.5 * ext_e, L0 = -0.62 * ext_a, L1 = 0.62 * ext_a, head = 0.32 * ext_a;
    const double shaft_w = fmax(1.5, 0.10 * ext_e * v->scale_px_m), head_w = 0.20 * ext_e;
    magnet_px(v, s, off * e[0] + L0 * a[0], off * e[1] + L0 * a[1], p0);
    magnet_px(v, s, off * e[0] + (L1 - head) * a[0], off * e[1] + (L1 - head) * a[1], p1);
    cpdr_push_line(b, p0, p1, shaft_w, mark);
    double tip[2], hl[2], hr[2];
    magnet_px(v, s, off * e[0] + L1 * a[0], off * e[1] + L1 * a[1], tip);
    magnet_px(v, s, (off + head_w) * e[0] + (L1 - head) * a[0], (off + head_w) * e[1] + (L1 - head) * a[1],
              hl);
    magnet_px(v, s, (off - head_w) * e[0] + (L1 - head) * a[0], (off - head_w) * e[1] + (L1 - head) * a[1],
              hr);
    cpdr_push_tri(b, tip, hl, hr, mark);
    /* letters on the other side of the centre line */
    double ln[2], ls[2];
    magnet_px(v, s, -0.55 * ext_e * e[0] + 0.55 * ext_a * a[0], -0.55 * ext_e * e[1] + 0.55 * ext_a * a[1],
              ln);
    magnet_px(v, s, -0.55 * ext_e * e[0] - 0.55 * ext_a * a[0], -0.55 * ext_e * e[1] - 0.55 * ext_a * a[1],
              ls);
    cpdr_push_text(b, CPDR_FONT_LABEL, "N", ln[0], cpdr_centred_baseline(b, CPDR_FONT_LABEL, ln[1]), 1, mark);
    cpdr_push_text(b, CPDR_FONT_LABEL, "S", ls[0], cpdr_centred_baseline(b, CPDR_FONT_LABEL, ls[1]), 1, mark);
}

/* impostor quad q (6 vertices at b->bob + 6 q): a disc of radius rad_px around c */
static void build_bob_quad(cpdr_batch *b, int q, const double c[2], double rad_px)
{
    const double R = rad_px, e = R + 1.5;
    const double px[4][2] = {
        { c[0] - e, c[1] - e }, { c[0] + e, c[1] - e }, { c[0] + e, c[1] + e }, { c[0] - e, c[1] + e }
    };
    static const int order[6] = { 0, 1, 2, 0, 2, 3 };
    for (int k = 0; k < 6; k++) {
        cpdr_bob_vtx *o = &b->bob[6 * q + k];
        o->x = (float)px[order[k]][0];
        o->y = (float)px[order[k]][1];
        o->lx = (float)((px[order[k]][0] - c[0]) / R);
        o->ly = (float)(-(px[order[k]][1] - c[1]) / R);
    }
}

_Static_assert(CPDR_LEVELS_MAX == 9, "shaders/bob.frag declares u_levels[9] and u_level_rgb[9]");

double cpdr_isotherm_width_px(int height_px)
{
    /* 2.5 px up to 720p, 3.75 at 1080p: a crossing between two pixel centres lies within
     * half a pixel of one of them, and a line 2.5 px wide covers that pixel fully with
     * a quarter pixel to spare for the screen-derivative estimate of the distance */
    return fmax(2.5, height_px / 288.0);
}

/* the contour levels of an inset of view v, on either field: isotherms, Tc's when Tc
 * lies inside the temperature colour range (README "Slices and isotherms"), then
 * output.isotherms_C */
static void set_levels(const cpdr_batch *b, const cpdr_view *v, const cpd_scene *s, cpdr_bob_draw *d)
{
    static const int tc_rgb[3] = { CPDR_RGB_ISO_TC }, iso_rgb[3] = { CPDR_RGB_ISO };
    d->nlevels = 0;
    d->line_px = (float)cpdr_isotherm_width_px(b->h);
    (void)v;
    if (!(d->contour_slot == CPDR_FIELD_VOL_T ? s->volume_T_C : s->surface_T_C))
        return; /* a scene for the |M| layout alone may come without T */
    const float tc = (float)s->Tc_C;
    const int has_tc = isfinite(s->Tc_C) && tc >= s->T_range_C[0] && tc <= s->T_range_C[1];
    if (has_tc) {
        d->levels[d->nlevels] = tc;
        for (int c = 0; c < 3; c++)
            d->level_rgb[d->nlevels][c] = (float)tc_rgb[c] / 255.0f;
        d->nlevels++;
    }
    for (int i = 0; i < b->n_isotherms && d->nlevels < CPDR_LEVELS_MAX; i++) {
        if (has_tc && b->isotherms_C[i] == tc)
            continue; /* Tc given again: drawn once, as Tc's */
        d->levels[d->nlevels] = b->isotherms_C[i];
        for (int c = 0; c < 3; c++)
            d->level_rgb[d->nlevels][c] = (float)iso_rgb[c] / 255.0f;
        d->nlevels++;
    }
}

/* quad q with the field of view v: the surface (slice = 0) or a slice (1..3, cpd_cutaway);
 * the inset (shade = 0) carries the isotherms */
static void add_bob_draw(cpdr_batch *b, int q, const cpdr_view *v, const cpd_scene *s, int slice, int shade,
                         double rad_px)
{
    if (b->nbob >= CPDR_BOB_DRAWS_MAX) {
        b->overflow = 1;
        return;
    }
    const int mag = v->field == CPDR_FIELD_MAGNETIZATION;
    cpdr_bob_draw *d = &b->bob_draw[b->nbob++];
    memset(d, 0, sizeof *d);
    d->quad = q;
    d->slot =
        slice ? (mag ? CPDR_FIELD_VOL_M : CPDR_FIELD_VOL_T) : (mag ? CPDR_FIELD_SURF_M : CPDR_FIELD_SURF_T);
    d->contour_slot = slice ? CPDR_FIELD_VOL_T : CPDR_FIELD_SURF_T;
    d->cmap = mag ? CPD_CMAP_VIRIDIS : CPD_CMAP_INFERNO;
    d->mode = slice;
    d->shade = shade;
    d->theta_rad = (float)s->theta_rad;
    d->radius_px = (float)rad_px;
    cpdr_field_range(s, v->field, d->range);
    d->grid[0] = (float)s->nphi;
    d->grid[1] = (float)s->ngamma;
    d->grid[2] = (float)s->nr;
    if (!shade)
        set_levels(b, v, s, d);
}

/* the bob of view i (quad 2 i) and its inset (quad 2 i + 1) */
void cpdr_batch_scene_view(cpdr_batch *b, int i, const cpdr_view *v, const cpd_scene *s)
{
    cpdr_batch_part(b, 0);
    draw_heater(b, v, s);
    cpdr_batch_part(b, 0);
    draw_swing_arc(b, v, s);
    cpdr_batch_part(b, 1);
    draw_rod_and_pivot(b, v, s);
    cpdr_batch_part(b, 0);
    draw_magnet(b, v, s);
    double c[2];
    cpdr_world_to_px(v, s->bob_center_m[0], s->bob_center_m[1], c);
    build_bob_quad(b, 2 * i, c, s->bob_radius_m * v->scale_px_m);
    build_bob_quad(b, 2 * i + 1, v->inset_c_px, v->inset_r_px);
    add_bob_draw(b, 2 * i, v, s, 0, 1, s->bob_radius_m * v->scale_px_m);
    add_bob_draw(b, 2 * i + 1, v, s, b->cutaway, 0, v->inset_r_px);
}
