/* The off-screen renderer (render.h): OpenGL 3.3 core through the glctx seam,
 * drawing into its own FBO (RGBA8 + depth24, optional MSAA renderbuffers resolved by
 * glBlitFramebuffer), read back with glReadPixels. GL entry points are loaded into a
 * per-renderer table through the backend's get_proc_address (no link-time libGL).
 *
 * A frame is a few batched draw calls: flat 2-D geometry under the bob (heater
 * window, swing arc, rod, pivot, magnet), two sphere impostors per view (per-fragment
 * field lookup + colour map, shaders/bob.frag): the bob in the scene and its
 * magnified close-up (the inset, placed by render_layout.c), flat geometry over them
 * (inset outline, colour bars, strip chart) and one text batch. The inset uses the same
 * shader, field texture, colour map, range and theta as the scene's bob, so a value
 * has the same colour in both and features turn with the material frame alike. With
 * cutaway on, the scene's bob keeps the surface and the inset shows the slice through
 * the plane of motion (material z = 0). Vertex arrays are sized at creation; drawing a
 * frame allocates nothing. Pixel rows are emitted top row first by projecting pixel
 * row 0 to GL row 0 (see shaders/flat.vert), so the read-back needs no flip. */
#include "curiepend/render.h"

#include <GL/glcorearb.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "colormap.h"
#include "glctx.h"
#include "render_text.h"
#include "render_view.h"

#define PI_D 3.14159265358979323846 /* M_PI is not in strict C11 */
#define DEG (PI_D / 180.0)

/* UTF-8 symbols (DejaVu Sans has all of them; render_text.c rasterizes them) */
#define U_THETA "\xCE\xB8"
#define U_DEG "\xC2\xB0"
#define U_MINUS "\xE2\x88\x92"
#define U_PRIME "\xE2\x80\xB2"

/* ---- GL function table (GL 3.3 core entry points this file uses) ---- */
#define CPDR_GL_FUNCS(X)                                                       \
    X(PFNGLGETSTRINGPROC, GetString)                                           \
    X(PFNGLGETERRORPROC, GetError)                                             \
    X(PFNGLGETINTEGERVPROC, GetIntegerv)                                       \
    X(PFNGLVIEWPORTPROC, Viewport)                                             \
    X(PFNGLCLEARCOLORPROC, ClearColor)                                         \
    X(PFNGLCLEARPROC, Clear)                                                   \
    X(PFNGLENABLEPROC, Enable)                                                 \
    X(PFNGLDISABLEPROC, Disable)                                               \
    X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate)                           \
    X(PFNGLPIXELSTOREIPROC, PixelStorei)                                       \
    X(PFNGLREADPIXELSPROC, ReadPixels)                                         \
    X(PFNGLREADBUFFERPROC, ReadBuffer)                                         \
    X(PFNGLFINISHPROC, Finish)                                                 \
    X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                               \
    X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                         \
    X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                               \
    X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)               \
    X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                 \
    X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                               \
    X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                             \
    X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                       \
    X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                             \
    X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                       \
    X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample) \
    X(PFNGLGENTEXTURESPROC, GenTextures)                                       \
    X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                 \
    X(PFNGLBINDTEXTUREPROC, BindTexture)                                       \
    X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                   \
    X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                         \
    X(PFNGLTEXSUBIMAGE2DPROC, TexSubImage2D)                                   \
    X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                   \
    X(PFNGLCREATESHADERPROC, CreateShader)                                     \
    X(PFNGLSHADERSOURCEPROC, ShaderSource)                                     \
    X(PFNGLCOMPILESHADERPROC, CompileShader)                                   \
    X(PFNGLGETSHADERIVPROC, GetShaderiv)                                       \
    X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                             \
    X(PFNGLDELETESHADERPROC, DeleteShader)                                     \
    X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                   \
    X(PFNGLATTACHSHADERPROC, AttachShader)                                     \
    X(PFNGLLINKPROGRAMPROC, LinkProgram)                                       \
    X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                     \
    X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                           \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                   \
    X(PFNGLUSEPROGRAMPROC, UseProgram)                                         \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                         \
    X(PFNGLUNIFORM1IPROC, Uniform1i)                                           \
    X(PFNGLUNIFORM1FPROC, Uniform1f)                                           \
    X(PFNGLUNIFORM2FPROC, Uniform2f)                                           \
    X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                               \
    X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                         \
    X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                               \
    X(PFNGLGENBUFFERSPROC, GenBuffers)                                         \
    X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                   \
    X(PFNGLBINDBUFFERPROC, BindBuffer)                                         \
    X(PFNGLBUFFERDATAPROC, BufferData)                                         \
    X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                   \
    X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                       \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)               \
    X(PFNGLDRAWARRAYSPROC, DrawArrays)

typedef struct gl_fns {
#define CPDR_GL_MEMBER(type, name) type name;
    CPDR_GL_FUNCS(CPDR_GL_MEMBER)
#undef CPDR_GL_MEMBER
} gl_fns;

/* embedded shader sources (generated by cmake/embed_shaders.cmake) */
typedef struct cpdr_shader_entry {
    const char *name;
    const char *src;
} cpdr_shader_entry;
extern const cpdr_shader_entry cpdr_shader_table[];
extern const int cpdr_shader_count;

/* ---- vertex formats ---- */
typedef struct flat_vtx {
    float x, y; /* px, y down */
    uint8_t rgba[4];
} flat_vtx;

typedef struct text_vtx {
    float x, y, u, v;
    uint8_t rgba[4];
} text_vtx;

typedef struct bob_vtx {
    float x, y;   /* px */
    float lx, ly; /* (world - centre) / R, y up */
} bob_vtx;

typedef struct rgba8 {
    uint8_t c[4];
} rgba8;

enum { FIELD_SURF_T = 0, FIELD_SURF_M = 1, FIELD_SLICE_T = 2, FIELD_SLICE_M = 3, N_FIELD_TEX = 4 };
enum { FONT_HUD = 0, FONT_LABEL = 1 };
#define TEXT_GLYPH_CAP 4096

typedef struct prog_bob_loc {
    GLint viewport, mode, theta, radius, range, grid, field, cmap;
} prog_bob_loc;

typedef struct layout_key {
    double L_m, bob_radius_m, magnet_center_m[3], magnet_half_m[3], magnet_tilt_rad, heater_min_rad,
        heater_max_rad;
    double heater_present;
} layout_key;

struct cpdr_renderer {
    cpdr_glctx *ctx;
    gl_fns gl;
    int w, h, samples, layout, cutaway;
    char info[384];

    GLuint fbo_ms, rb_color_ms, rb_depth_ms; /* multisampled target (samples > 1) */
    GLuint fbo_rs, rb_color_rs, rb_depth_rs; /* single-sampled resolve / direct target */
    GLuint prog_flat, prog_text, prog_bob;
    GLint flat_viewport, text_viewport, text_atlas;
    prog_bob_loc bob_loc;
    GLuint vao[3], vbo[3]; /* flat, text, bob */
    GLuint tex_cmap[2], tex_atlas, tex_field[N_FIELD_TEX];
    int field_cols[N_FIELD_TEX], field_rows[N_FIELD_TEX];

    cpdr_font *font;

    flat_vtx *flat;
    int flat_n, flat_cap;
    text_vtx *text;
    int text_n, text_cap;
    cpdr_glyph_quad *quads;
    bob_vtx bob[24]; /* quad 2 i: the bob in view i; quad 2 i + 1: its inset */
    /* the layout depends only on the scene's fixed geometry (render_view.h) and
     * placing the inset costs ~1 ms, so it is kept while that geometry is unchanged */
    layout_key lay_key;
    cpdr_frame_layout lay;
    int lay_valid;
    int overflow;  /* a batch ran out of room (a bug: the capacities are worst cases) */
    int gl_loaded; /* every entry point of gl_fns is set */
};

int cpdr_available(void)
{
    return 1;
}

static int clampi(int v, int lo, int hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

/* ============================ batch building ============================ */

static rgba8 col8(int r, int g, int b, int a)
{
    rgba8 c = { { (uint8_t)r, (uint8_t)g, (uint8_t)b, (uint8_t)a } };
    return c;
}

static rgba8 col_rgb(const int rgb[3], int a)
{
    return col8(rgb[0], rgb[1], rgb[2], a);
}

static void push_vtx(cpdr_renderer *r, double x, double y, rgba8 c)
{
    if (r->flat_n >= r->flat_cap) {
        r->overflow = 1;
        return;
    }
    flat_vtx *v = &r->flat[r->flat_n++];
    v->x = (float)x;
    v->y = (float)y;
    memcpy(v->rgba, c.c, 4);
}

static void push_tri(cpdr_renderer *r, const double a[2], const double b[2], const double c[2], rgba8 col)
{
    push_vtx(r, a[0], a[1], col);
    push_vtx(r, b[0], b[1], col);
    push_vtx(r, c[0], c[1], col);
}

static void push_quad(cpdr_renderer *r, const double p[4][2], rgba8 col)
{
    push_tri(r, p[0], p[1], p[2], col);
    push_tri(r, p[0], p[2], p[3], col);
}

static void push_rect(cpdr_renderer *r, double x0, double y0, double x1, double y1, rgba8 col)
{
    const double p[4][2] = { { x0, y0 }, { x1, y0 }, { x1, y1 }, { x0, y1 } };
    push_quad(r, p, col);
}

static void push_line(cpdr_renderer *r, const double a[2], const double b[2], double width_px, rgba8 col)
{
    const double dx = b[0] - a[0], dy = b[1] - a[1], len = hypot(dx, dy);
    if (len <= 0.0)
        return;
    const double nx = -dy / len * 0.5 * width_px, ny = dx / len * 0.5 * width_px;
    const double p[4][2] = {
        { a[0] + nx, a[1] + ny }, { b[0] + nx, b[1] + ny }, { b[0] - nx, b[1] - ny }, { a[0] - nx, a[1] - ny }
    };
    push_quad(r, p, col);
}

static void push_disc(cpdr_renderer *r, const double c[2], double radius_px, rgba8 col)
{
    const int nseg = clampi((int)(radius_px * 2.0) + 12, 12, 64);
    for (int i = 0; i < nseg; i++) {
        const double a0 = 2.0 * PI_D * i / nseg, a1 = 2.0 * PI_D * (i + 1) / nseg;
        const double p0[2] = { c[0] + radius_px * cos(a0), c[1] + radius_px * sin(a0) };
        const double p1[2] = { c[0] + radius_px * cos(a1), c[1] + radius_px * sin(a1) };
        push_tri(r, c, p0, p1, col);
    }
}

static void push_ring(cpdr_renderer *r, const double c[2], double radius_px, double width_px, rgba8 col)
{
    const int nseg = clampi((int)(radius_px * 2.0) + 12, 12, 64);
    for (int i = 0; i < nseg; i++) {
        const double a0 = 2.0 * PI_D * i / nseg, a1 = 2.0 * PI_D * (i + 1) / nseg;
        const double p0[2] = { c[0] + radius_px * cos(a0), c[1] + radius_px * sin(a0) };
        const double p1[2] = { c[0] + radius_px * cos(a1), c[1] + radius_px * sin(a1) };
        push_line(r, p0, p1, width_px, col);
    }
}

/* text: align 0 left, 1 centred, 2 right of x; baseline at y */
static void push_text(cpdr_renderer *r, int font, const char *s, double x, double baseline, int align,
                      rgba8 col)
{
    int x0 = (int)lround(x);
    if (align) {
        const int w = cpdr_text_width_px(r->font, font, s);
        x0 -= align == 1 ? w / 2 : w;
    }
    const int room = (r->text_cap - r->text_n) / 6;
    const int n = cpdr_text_layout(r->font, font, s, x0, (int)lround(baseline), r->quads,
                                   room < TEXT_GLYPH_CAP ? room : TEXT_GLYPH_CAP);
    for (int i = 0; i < n; i++) {
        const cpdr_glyph_quad *q = &r->quads[i];
        const float v[4][4] = { { q->x0, q->y0, q->u0, q->v0 },
                                { q->x1, q->y0, q->u1, q->v0 },
                                { q->x1, q->y1, q->u1, q->v1 },
                                { q->x0, q->y1, q->u0, q->v1 } };
        static const int order[6] = { 0, 1, 2, 0, 2, 3 };
        for (int k = 0; k < 6; k++) {
            text_vtx *t = &r->text[r->text_n++];
            t->x = v[order[k]][0];
            t->y = v[order[k]][1];
            t->u = v[order[k]][2];
            t->v = v[order[k]][3];
            memcpy(t->rgba, col.c, 4);
        }
    }
}

/* baseline that centres a line of `font` vertically on y */
static double centred_baseline(const cpdr_renderer *r, int font, double y)
{
    return y + 0.36 * cpdr_font_size_px(r->font, font);
}

/* printf %.*f with a real minus sign and no "-0" */
static void fmt_num(char *out, size_t n, double v, int decimals)
{
    char tmp[48];
    snprintf(tmp, sizeof tmp, "%.*f", decimals, v);
    int nonzero = 0;
    for (const char *p = tmp; *p; p++)
        if (*p >= '1' && *p <= '9')
            nonzero = 1;
    if (tmp[0] == '-' && nonzero)
        snprintf(out, n, U_MINUS "%s", tmp + 1);
    else
        snprintf(out, n, "%s", tmp[0] == '-' ? tmp + 1 : tmp);
}

static double nice_step(double span, int target)
{
    const double raw = span / target, mag = pow(10.0, floor(log10(raw))), norm = raw / mag;
    return (norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0) * mag;
}

static int step_decimals(double step)
{
    const int d = (int)-floor(log10(step) + 1e-9);
    return d > 0 ? d : 0;
}

static const int RGB_TEXT[3] = { 228, 230, 235 };
static const int RGB_DIM[3] = { 150, 154, 164 };

/* ---- scene elements (under the bob) ---- */

static void draw_heater(cpdr_renderer *r, const cpdr_view *v, const cpd_scene *s)
{
    if (!s->heater_present)
        return;
    /* brighter while the heater is on */
    const rgba8 c = col8(245, 140, 40, s->heater_on ? 100 : 40);
    const double rw = cpdr_heater_radius_m(s);
    const int nseg = 24;
    double o[2];
    cpdr_world_to_px(v, 0.0, 0.0, o);
    for (int i = 0; i < nseg; i++) {
        const double a0 = s->heater_min_rad + (s->heater_max_rad - s->heater_min_rad) * i / nseg;
        const double a1 = s->heater_min_rad + (s->heater_max_rad - s->heater_min_rad) * (i + 1) / nseg;
        double p0[2], p1[2];
        cpdr_world_to_px(v, rw * sin(a0), -rw * cos(a0), p0);
        cpdr_world_to_px(v, rw * sin(a1), -rw * cos(a1), p1);
        push_tri(r, o, p0, p1, c);
    }
}

static void draw_swing_arc(cpdr_renderer *r, const cpdr_view *v, const cpd_scene *s)
{
    const rgba8 c = col8(RGB_DIM[0], RGB_DIM[1], RGB_DIM[2], 60);
    const int nseg = 48;
    const double w = fmax(1.0, 0.0025 * r->h);
    for (int i = 0; i < nseg; i++) {
        const double a0 = (CPDR_SWING_MIN_DEG + (CPDR_SWING_MAX_DEG - CPDR_SWING_MIN_DEG) * i / nseg) * DEG;
        const double a1 =
            (CPDR_SWING_MIN_DEG + (CPDR_SWING_MAX_DEG - CPDR_SWING_MIN_DEG) * (i + 1) / nseg) * DEG;
        double p0[2], p1[2];
        cpdr_world_to_px(v, s->L_m * sin(a0), -s->L_m * cos(a0), p0);
        cpdr_world_to_px(v, s->L_m * sin(a1), -s->L_m * cos(a1), p1);
        push_line(r, p0, p1, w, c);
    }
}

static void draw_rod_and_pivot(cpdr_renderer *r, const cpdr_view *v, const cpd_scene *s)
{
    const double cx = s->bob_center_m[0], cy = s->bob_center_m[1], d = hypot(cx, cy);
    double o[2], e[2];
    cpdr_world_to_px(v, 0.0, 0.0, o);
    /* the rod ends at the bob surface */
    const double f = d > s->bob_radius_m ? (d - s->bob_radius_m) / d : 0.0;
    cpdr_world_to_px(v, f * cx, f * cy, e);
    push_line(r, o, e, fmax(2.0, 0.0016 * v->scale_px_m), col8(184, 189, 199, 255));
    const double pr = fmax(3.0, 0.0035 * v->scale_px_m);
    push_disc(r, o, pr, col8(205, 209, 219, 255));
    push_disc(r, o, 0.4 * pr, col8(60, 62, 70, 255));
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

static void push_fan(cpdr_renderer *r, const double p[][2], int n, rgba8 c)
{
    for (int i = 1; i + 1 < n; i++)
        push_tri(r, p[0], p[i], p[i + 1], c);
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
static void draw_magnet(cpdr_renderer *r, const cpdr_view *v, const cpd_scene *s)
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
    push_quad(r, border, col8(12, 12, 16, 255));
    const double *d = s->magnet_dir;
    const double dn = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!s->magnet_on || !(dn > 0.0)) {
        push_quad(r, face, col_rgb(rgb_off, 255));
        return;
    }
    const double hx = s->magnet_half_m[0], hy = s->magnet_half_m[1];
    const double inplane = hypot(d[0], d[1]);
    const rgba8 mark = col8(240, 241, 245, 255);
    double c[2];
    magnet_px(v, s, 0.0, 0.0, c);
    if (inplane < 0.5 * fabs(d[2])) {
        push_quad(r, face, col_rgb(d[2] > 0 ? rgb_n : rgb_s, 255));
        const double rad = 0.35 * fmin(hx, hy) * v->scale_px_m, lw = fmax(1.5, 0.08 * rad);
        push_ring(r, c, rad, lw, mark);
        if (d[2] > 0)
            push_disc(r, c, 0.25 * rad, mark);
        else {
            const double k = 0.62 * rad;
            const double a0[2] = { c[0] - k, c[1] - k }, a1[2] = { c[0] + k, c[1] + k };
            const double b0[2] = { c[0] - k, c[1] + k }, b1[2] = { c[0] + k, c[1] - k };
            push_line(r, a0, a1, lw, mark);
            push_line(r, b0, b1, lw, mark);
        }
        push_text(r, FONT_LABEL, d[2] > 0 ? "N" : "S", c[0],
                  face[3][1] + 1.2 * cpdr_font_size_px(r->font, FONT_LABEL), 1, col_rgb(RGB_TEXT, 255));
        return;
    }
    /* split the face at the neutral plane (through the centre, normal = in-plane direction) */
    const double a[2] = { d[0] / inplane, d[1] / inplane }, e[2] = { -a[1], a[0] };
    double nrm_px[2], p0[2], p1[2];
    magnet_px(v, s, a[0], a[1], p1);
    nrm_px[0] = p1[0] - c[0];
    nrm_px[1] = p1[1] - c[1];
    double half_poly[8][2];
    int n = clip_halfplane((const double(*)[2])face, 4, c, nrm_px, half_poly);
    push_fan(r, (const double(*)[2])half_poly, n, col_rgb(rgb_n, 255));
    const double nrm_s[2] = { -nrm_px[0], -nrm_px[1] };
    n = clip_halfplane((const double(*)[2])face, 4, c, nrm_s, half_poly);
    push_fan(r, (const double(*)[2])half_poly, n, col_rgb(rgb_s, 255));

    /* arrow S -> N, beside the centre line (the centre stays the pure N/S boundary) */
    const double ext_a = fabs(a[0]) * hx + fabs(a[1]) * hy, ext_e = fabs(e[0]) * hx + fabs(e[1]) * hy;
    const double off = 0.5 * ext_e, L0 = -0.62 * ext_a, L1 = 0.62 * ext_a, head = 0.32 * ext_a;
    const double shaft_w = fmax(1.5, 0.10 * ext_e * v->scale_px_m), head_w = 0.20 * ext_e;
    magnet_px(v, s, off * e[0] + L0 * a[0], off * e[1] + L0 * a[1], p0);
    magnet_px(v, s, off * e[0] + (L1 - head) * a[0], off * e[1] + (L1 - head) * a[1], p1);
    push_line(r, p0, p1, shaft_w, mark);
    double tip[2], hl[2], hr[2];
    magnet_px(v, s, off * e[0] + L1 * a[0], off * e[1] + L1 * a[1], tip);
    magnet_px(v, s, (off + head_w) * e[0] + (L1 - head) * a[0], (off + head_w) * e[1] + (L1 - head) * a[1],
              hl);
    magnet_px(v, s, (off - head_w) * e[0] + (L1 - head) * a[0], (off - head_w) * e[1] + (L1 - head) * a[1],
              hr);
    push_tri(r, tip, hl, hr, mark);
    /* letters on the other side of the centre line */
    double ln[2], ls[2];
    magnet_px(v, s, -0.55 * ext_e * e[0] + 0.55 * ext_a * a[0], -0.55 * ext_e * e[1] + 0.55 * ext_a * a[1],
              ln);
    magnet_px(v, s, -0.55 * ext_e * e[0] - 0.55 * ext_a * a[0], -0.55 * ext_e * e[1] - 0.55 * ext_a * a[1],
              ls);
    push_text(r, FONT_LABEL, "N", ln[0], centred_baseline(r, FONT_LABEL, ln[1]), 1, mark);
    push_text(r, FONT_LABEL, "S", ls[0], centred_baseline(r, FONT_LABEL, ls[1]), 1, mark);
}

/* ---- overlays (over the bob) ---- */

static void field_range(const cpd_scene *s, cpdr_field f, float range[2])
{
    const float *src = f == CPDR_FIELD_MAGNETIZATION ? s->M_range_A_m : s->T_range_C;
    range[0] = src[0];
    range[1] = src[1];
}

/* the inset's outline ring (just outside the magnified bob) and its label:
 * "bob, xN", or "slice, xN" when the inset shows the cutaway */
static void draw_inset_frame(cpdr_renderer *r, const cpdr_view *v)
{
    const double w = v->inset_outline_px;
    push_ring(r, v->inset_c_px, v->inset_r_px + 0.5 * w, w, col8(RGB_DIM[0], RGB_DIM[1], RGB_DIM[2], 255));
    char mag[32], buf[64];
    snprintf(mag, sizeof mag, v->inset_mag == floor(v->inset_mag) ? "%.0f" : "%.1f", v->inset_mag);
    /* a plain "x": the font atlas (render_text.c) has no multiplication sign */
    snprintf(buf, sizeof buf, "%s, x%s", r->cutaway ? "slice" : "bob", mag);
    push_text(r, FONT_LABEL, buf, v->inset_label_px[0], centred_baseline(r, FONT_LABEL, v->inset_label_px[1]),
              1, col_rgb(RGB_TEXT, 255));
}

static void draw_colorbar(cpdr_renderer *r, const cpdr_view *v, const cpd_scene *s)
{
    const cpd_cmap map = v->field == CPDR_FIELD_MAGNETIZATION ? CPD_CMAP_VIRIDIS : CPD_CMAP_INFERNO;
    float range[2];
    field_range(s, v->field, range);
    const int x0 = v->cbar_x, y0 = v->cbar_y, bw = v->cbar_w, bh = v->cbar_h;
    push_rect(r, x0 - 1, y0 - 1, x0 + bw + 1, y0 + bh + 1, col8(RGB_DIM[0], RGB_DIM[1], RGB_DIM[2], 255));
    /* one strip per pixel row, coloured by the same nearest-entry rule as the bob */
    for (int j = 0; j < bh; j++) {
        const float u = ((float)j + 0.5f) / (float)bh;
        uint8_t rgb[3];
        cpdr_colormap_rgb8(map, cpdr_colormap_index(range[0] + u * (range[1] - range[0]), range[0], range[1]),
                          rgb);
        push_rect(r, x0, y0 + bh - j - 1, x0 + bw, y0 + bh - j, col8(rgb[0], rgb[1], rgb[2], 255));
    }
    /* ticks in display units: deg C, or kA/m for |M| */
    const double unit = v->field == CPDR_FIELD_MAGNETIZATION ? 1e-3 : 1.0;
    const double lo = range[0] * unit, hi = range[1] * unit;
    const rgba8 tc = col_rgb(RGB_TEXT, 255);
    const int tick = clampi(bw / 3, 3, 12);
    if (hi > lo) {
        const double step = nice_step(hi - lo, 5);
        const int dec = step_decimals(step);
        for (double t = ceil(lo / step - 1e-9) * step; t <= hi + 1e-9 * step; t += step) {
            const double y = y0 + bh - (t - lo) / (hi - lo) * bh;
            push_rect(r, x0 + bw, y - 0.5 * fmax(1.0, r->h / 480.0), x0 + bw + tick,
                      y + 0.5 * fmax(1.0, r->h / 480.0), tc);
            char buf[64];
            fmt_num(buf, sizeof buf, t, dec);
            push_text(r, FONT_LABEL, buf, x0 + bw + tick + 2, centred_baseline(r, FONT_LABEL, y), 0, tc);
        }
    }
    const char *title = v->field == CPDR_FIELD_MAGNETIZATION ? "|M| (kA/m)" : "T (" U_DEG "C)";
    push_text(r, FONT_LABEL, title, v->x + v->w - r->h * 0.012,
              y0 - 0.45 * cpdr_font_size_px(r->font, FONT_LABEL), 2, tc);
}

static void draw_chart(cpdr_renderer *r, const cpdr_frame_layout *lay, const cpd_scene *s)
{
    const double x0 = lay->chart_x, y0 = lay->chart_y, cw = lay->chart_w, ch = lay->chart_h;
    const double lo = CPDR_SWING_MIN_DEG, hi = CPDR_SWING_MAX_DEG;
    const double t_end = s->t_end_s > 0.0 ? s->t_end_s : 1.0;
    const rgba8 grid = col8(RGB_DIM[0], RGB_DIM[1], RGB_DIM[2], 50), tc = col_rgb(RGB_TEXT, 255);
    const double lw = fmax(1.0, r->h / 480.0);
    push_rect(r, x0, y0, x0 + cw, y0 + ch, col8(24, 26, 31, 255));

    /* theta grid every 30 deg; labels at the multiples of the smallest step of 30, 60 or
     * 90 deg whose labels do not crowd (0 is always labelled) */
    const int lab = lay->font_label_px;
    for (double th = lo; th <= hi + 1e-9; th += 30.0) {
        const double y = y0 + ch - (th - lo) / (hi - lo) * ch;
        push_rect(r, x0, y - 0.5 * lw, x0 + cw, y + 0.5 * lw,
                  th == 0.0 ? col8(RGB_DIM[0], RGB_DIM[1], RGB_DIM[2], 140) : grid);
    }
    double label_step = 30.0;
    while (label_step < 90.0 && ch * label_step / (hi - lo) < 1.2 * lab)
        label_step += 30.0;
    for (double th = ceil(lo / label_step) * label_step; th <= hi + 1e-9; th += label_step) {
        const double y = y0 + ch - (th - lo) / (hi - lo) * ch;
        char buf[64];
        fmt_num(buf, sizeof buf, th, 0);
        push_text(r, FONT_LABEL, buf, x0 - 0.5 * lay->margin_px, centred_baseline(r, FONT_LABEL, y), 2, tc);
    }
    /* time ticks */
    const double tstep = nice_step(t_end, clampi((int)(cw / (4.0 * lab)), 2, 10));
    const int tdec = step_decimals(tstep);
    double label_end = x0 + cw;
    for (double t = 0.0; t <= t_end + 1e-9 * tstep; t += tstep) {
        const double x = x0 + t / t_end * cw;
        push_rect(r, x - 0.5 * lw, y0 + ch, x + 0.5 * lw, y0 + ch + 0.3 * lab, tc);
        char buf[64];
        fmt_num(buf, sizeof buf, t, tdec);
        push_text(r, FONT_LABEL, buf, x, y0 + ch + 0.3 * lab + cpdr_font_ascent_px(r->font, FONT_LABEL), 1,
                  tc);
        label_end = x + 0.5 * cpdr_text_width_px(r->font, FONT_LABEL, buf);
    }
    push_text(r, FONT_LABEL, "t (s)", fmax(label_end, x0 + cw) + 0.5 * lab,
              y0 + ch + 0.3 * lab + cpdr_font_ascent_px(r->font, FONT_LABEL), 0, tc);
    /* axis title in the right-hand column, clear of the curve and the tick labels */
    push_text(r, FONT_LABEL, U_THETA " (" U_DEG ")", x0 + cw + 0.5 * lab,
              centred_baseline(r, FONT_LABEL, y0 + 0.5 * lab), 0, tc);

    /* current time */
    const double tx = x0 + fmin(fmax(s->t_s / t_end, 0.0), 1.0) * cw;
    push_rect(r, tx - 0.5 * lw, y0, tx + 0.5 * lw, y0 + ch, col8(RGB_DIM[0], RGB_DIM[1], RGB_DIM[2], 110));

    /* the curve: dense samples (several per pixel column) become one quad per column
     * spanning its values, so the cost is bounded by the chart width, not by nhist;
     * sparse samples (one per frame) are joined by straight segments */
    if (!s->hist_t_s || !s->hist_theta_deg || s->nhist < 1)
        return;
    const rgba8 cc = col8(110, 205, 240, 255);
    const double thick = fmax(1.5, r->h / 360.0);
    const int ncol = (int)cw;
    int cur = -1;
    double ymin = 0, ymax = 0, xprev = 0, yprev = 0;
    for (int i = 0; i <= s->nhist; i++) {
        int col = ncol;
        double x = 0.0, y = 0.0;
        if (i < s->nhist) {
            const double th = fmin(fmax((double)s->hist_theta_deg[i], lo), hi);
            y = y0 + ch - (th - lo) / (hi - lo) * ch;
            x = x0 + fmin(fmax(s->hist_t_s[i] / t_end, 0.0), 1.0) * cw;
            col = clampi((int)floor(x - x0), 0, ncol - 1);
        }
        if (col != cur) {
            if (cur >= 0)
                push_rect(r, x0 + cur - 0.5 * (thick - 1.0), ymin - 0.5 * thick,
                          x0 + cur + 1 + 0.5 * (thick - 1.0), ymax + 0.5 * thick, cc);
            if (i == s->nhist)
                break;
            if (cur >= 0 && col > cur + 1) {
                const double a[2] = { xprev, yprev }, b[2] = { x, y };
                push_line(r, a, b, thick, cc);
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

static void draw_hud(cpdr_renderer *r, const cpdr_frame_layout *lay, const cpd_scene *s)
{
    char th[64], om[64], tmin[64], tmax[64], buf[400];
    fmt_num(th, sizeof th, s->theta_rad / DEG, 1);
    fmt_num(om, sizeof om, s->omega_rad_s, 2);
    fmt_num(tmin, sizeof tmin, s->T_min_C, 1);
    fmt_num(tmax, sizeof tmax, s->T_max_C, 1);
    const char *heater = !s->heater_present ? "no heater" : s->heater_on ? "heater ON" : "heater OFF";
    const char *magnet = s->magnet_on ? "" : "   magnet off";
    snprintf(buf, sizeof buf,
             "t = %.3f s    " U_THETA " = %s" U_DEG "    " U_THETA U_PRIME
             " = %s rad/s    T min/max = %s / %s " U_DEG "C    %s%s",
             s->t_s, th, om, tmin, tmax, heater, magnet);
    const int avail = lay->width_px - 2 * lay->margin_px;
    if (cpdr_text_width_px(r->font, FONT_HUD, buf) > avail)
        snprintf(buf, sizeof buf,
                 "t=%.3f s  " U_THETA "=%s" U_DEG "  " U_THETA U_PRIME "=%s rad/s  T %s/%s " U_DEG "C  %s%s",
                 s->t_s, th, om, tmin, tmax, heater, s->magnet_on ? "" : "  magnet off");
    push_text(r, FONT_HUD, buf, lay->margin_px, 0.5 * lay->margin_px + cpdr_font_ascent_px(r->font, FONT_HUD),
              0, col_rgb(RGB_TEXT, 255));
}

/* ================================ GL side ================================ */

static cpd_status gl_check(cpdr_renderer *r, const char *where)
{
    const GLenum e = r->gl.GetError();
    if (e != GL_NO_ERROR)
        return cpd_error(CPD_ERR_RUNTIME, "OpenGL error 0x%x %s", (unsigned)e, where);
    return cpd_ok();
}

static cpd_status load_gl(cpdr_renderer *r)
{
#define CPDR_GL_LOAD(type, name)                                                                \
    r->gl.name = (type)cpdr_glctx_get_proc(r->ctx, "gl" #name);                                  \
    if (!r->gl.name)                                                                            \
        return cpd_error(CPD_ERR_RUNTIME, "OpenGL function gl%s not found (%s backend)", #name, \
                         cpdr_glctx_name(r->ctx));
    CPDR_GL_FUNCS(CPDR_GL_LOAD)
#undef CPDR_GL_LOAD
    return cpd_ok();
}

static const char *shader_source(const char *name)
{
    for (int i = 0; i < cpdr_shader_count; i++)
        if (strcmp(cpdr_shader_table[i].name, name) == 0)
            return cpdr_shader_table[i].src;
    return NULL;
}

/* CURIEPEND_SHADER_DIR=dir reads the shaders from dir/<name> instead of the embedded
 * copies (to edit shaders without rebuilding); *text is malloc'ed */
static cpd_status read_shader_file(const char *dir, const char *name, char *path, size_t npath, char **text)
{
    snprintf(path, npath, "%s/%s", dir, name);
    FILE *f = fopen(path, "rb");
    if (!f)
        return cpd_error(CPD_ERR_RUNTIME, "shader %s cannot be opened (CURIEPEND_SHADER_DIR=%s)", path, dir);
    char *buf = NULL;
    size_t n = 0, cap = 0;
    for (;;) {
        if (n + 4096 + 1 > cap) {
            char *nb = realloc(buf, cap = 2 * cap + 8192);
            if (!nb) {
                free(buf);
                fclose(f);
                return cpd_error(CPD_ERR_RUNTIME, "out of memory reading shader %s", path);
            }
            buf = nb;
        }
        const size_t got = fread(buf + n, 1, 4096, f);
        n += got;
        if (got < 4096)
            break;
    }
    const int err = ferror(f);
    fclose(f);
    if (err) {
        free(buf);
        return cpd_error(CPD_ERR_RUNTIME, "shader %s: read error", path);
    }
    buf[n] = '\0';
    *text = buf;
    return cpd_ok();
}

static cpd_status compile_shader(cpdr_renderer *r, GLenum type, const char *name, GLuint *out)
{
    char path[512];
    char *owned = NULL;
    const char *dir = getenv("CURIEPEND_SHADER_DIR");
    const char *src;
    if (dir && *dir) {
        cpd_status st = read_shader_file(dir, name, path, sizeof path, &owned);
        if (st.code)
            return st;
        src = owned;
    } else {
        snprintf(path, sizeof path, "shaders/%s", name);
        src = shader_source(name);
        if (!src)
            return cpd_error(CPD_ERR_RUNTIME, "shader %s is not embedded in this build", path);
    }
    const GLuint sh = r->gl.CreateShader(type);
    r->gl.ShaderSource(sh, 1, &src, NULL);
    r->gl.CompileShader(sh);
    free(owned);
    GLint ok = 0;
    r->gl.GetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[400] = "";
        r->gl.GetShaderInfoLog(sh, sizeof log, NULL, log);
        r->gl.DeleteShader(sh);
        return cpd_error(CPD_ERR_RUNTIME, "shader %s failed to compile: %s", path, log);
    }
    *out = sh;
    return cpd_ok();
}

static cpd_status build_program(cpdr_renderer *r, const char *vs_name, const char *fs_name, GLuint *out)
{
    GLuint vs = 0, fs = 0;
    cpd_status st = compile_shader(r, GL_VERTEX_SHADER, vs_name, &vs);
    if (st.code)
        return st;
    st = compile_shader(r, GL_FRAGMENT_SHADER, fs_name, &fs);
    if (st.code) {
        r->gl.DeleteShader(vs);
        return st;
    }
    const GLuint p = r->gl.CreateProgram();
    r->gl.AttachShader(p, vs);
    r->gl.AttachShader(p, fs);
    r->gl.LinkProgram(p);
    r->gl.DeleteShader(vs);
    r->gl.DeleteShader(fs);
    GLint ok = 0;
    r->gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[400] = "";
        r->gl.GetProgramInfoLog(p, sizeof log, NULL, log);
        r->gl.DeleteProgram(p);
        return cpd_error(CPD_ERR_RUNTIME, "shaders shaders/%s + shaders/%s failed to link: %s", vs_name,
                         fs_name, log);
    }
    *out = p;
    return cpd_ok();
}

static cpd_status create_targets(cpdr_renderer *r)
{
    gl_fns *gl = &r->gl;
    GLint max_samples = 0;
    gl->GetIntegerv(GL_MAX_SAMPLES, &max_samples);
    if (r->samples > max_samples)
        r->samples = max_samples;
    if (r->samples <= 1)
        r->samples = 0;

    gl->GenFramebuffers(1, &r->fbo_rs);
    gl->GenRenderbuffers(1, &r->rb_color_rs);
    gl->GenRenderbuffers(1, &r->rb_depth_rs);
    gl->BindRenderbuffer(GL_RENDERBUFFER, r->rb_color_rs);
    gl->RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, r->w, r->h);
    gl->BindRenderbuffer(GL_RENDERBUFFER, r->rb_depth_rs);
    gl->RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, r->w, r->h);
    gl->BindFramebuffer(GL_FRAMEBUFFER, r->fbo_rs);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, r->rb_color_rs);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, r->rb_depth_rs);
    if (gl->CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        return cpd_error(CPD_ERR_RUNTIME, "render: %dx%d RGBA8/depth24 framebuffer is incomplete", r->w,
                         r->h);
    if (r->samples) {
        gl->GenFramebuffers(1, &r->fbo_ms);
        gl->GenRenderbuffers(1, &r->rb_color_ms);
        gl->GenRenderbuffers(1, &r->rb_depth_ms);
        gl->BindRenderbuffer(GL_RENDERBUFFER, r->rb_color_ms);
        gl->RenderbufferStorageMultisample(GL_RENDERBUFFER, r->samples, GL_RGBA8, r->w, r->h);
        gl->BindRenderbuffer(GL_RENDERBUFFER, r->rb_depth_ms);
        gl->RenderbufferStorageMultisample(GL_RENDERBUFFER, r->samples, GL_DEPTH_COMPONENT24, r->w, r->h);
        gl->BindFramebuffer(GL_FRAMEBUFFER, r->fbo_ms);
        gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, r->rb_color_ms);
        gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, r->rb_depth_ms);
        if (gl->CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
            return cpd_error(CPD_ERR_RUNTIME, "render: %dx%d %dx MSAA framebuffer is incomplete", r->w, r->h,
                             r->samples);
    }
    return gl_check(r, "creating the framebuffers");
}

static void attrib(gl_fns *gl, GLuint index, GLint size, GLenum type, GLboolean norm, GLsizei stride,
                   size_t offset)
{
    gl->VertexAttribPointer(index, size, type, norm, stride, (const void *)offset);
    gl->EnableVertexAttribArray(index);
}

static cpd_status create_buffers(cpdr_renderer *r)
{
    gl_fns *gl = &r->gl;
    gl->GenVertexArrays(3, r->vao);
    gl->GenBuffers(3, r->vbo);
    /* flat */
    gl->BindVertexArray(r->vao[0]);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->vbo[0]);
    gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(r->flat_cap * sizeof(flat_vtx)), NULL, GL_STREAM_DRAW);
    attrib(gl, 0, 2, GL_FLOAT, GL_FALSE, sizeof(flat_vtx), offsetof(flat_vtx, x));
    attrib(gl, 1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(flat_vtx), offsetof(flat_vtx, rgba));
    /* text */
    gl->BindVertexArray(r->vao[1]);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->vbo[1]);
    gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(r->text_cap * sizeof(text_vtx)), NULL, GL_STREAM_DRAW);
    attrib(gl, 0, 2, GL_FLOAT, GL_FALSE, sizeof(text_vtx), offsetof(text_vtx, x));
    attrib(gl, 1, 2, GL_FLOAT, GL_FALSE, sizeof(text_vtx), offsetof(text_vtx, u));
    attrib(gl, 2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(text_vtx), offsetof(text_vtx, rgba));
    /* bob */
    gl->BindVertexArray(r->vao[2]);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->vbo[2]);
    gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)sizeof r->bob, NULL, GL_STREAM_DRAW);
    attrib(gl, 0, 2, GL_FLOAT, GL_FALSE, sizeof(bob_vtx), offsetof(bob_vtx, x));
    attrib(gl, 1, 2, GL_FLOAT, GL_FALSE, sizeof(bob_vtx), offsetof(bob_vtx, lx));
    gl->BindVertexArray(0);
    return gl_check(r, "creating the vertex buffers");
}

static void tex_params(gl_fns *gl, GLint filter, GLint wrap_s, GLint wrap_t)
{
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap_s);
    gl->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap_t);
}

static cpd_status create_textures(cpdr_renderer *r)
{
    gl_fns *gl = &r->gl;
    gl->GenTextures(2, r->tex_cmap);
    for (int m = 0; m < 2; m++) {
        uint8_t rgba[CPD_CMAP_SIZE * 4];
        cpdr_colormap_rgba8_table(m == 0 ? CPD_CMAP_INFERNO : CPD_CMAP_VIRIDIS, rgba);
        gl->BindTexture(GL_TEXTURE_2D, r->tex_cmap[m]);
        gl->TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, CPD_CMAP_SIZE, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
        tex_params(gl, GL_NEAREST, GL_CLAMP_TO_EDGE, GL_CLAMP_TO_EDGE);
    }
    int aw, ah;
    const uint8_t *atlas = cpdr_font_atlas(r->font, &aw, &ah);
    gl->GenTextures(1, &r->tex_atlas);
    gl->BindTexture(GL_TEXTURE_2D, r->tex_atlas);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl->TexImage2D(GL_TEXTURE_2D, 0, GL_R8, aw, ah, 0, GL_RED, GL_UNSIGNED_BYTE, atlas);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    tex_params(gl, GL_NEAREST, GL_CLAMP_TO_EDGE, GL_CLAMP_TO_EDGE);
    gl->GenTextures(N_FIELD_TEX, r->tex_field);
    for (int i = 0; i < N_FIELD_TEX; i++) {
        gl->BindTexture(GL_TEXTURE_2D, r->tex_field[i]);
        /* wrap in phi (columns), clamp in gamma / r (rows: the poles and the centre are rows) */
        tex_params(gl, GL_LINEAR, GL_REPEAT, GL_CLAMP_TO_EDGE);
    }
    return gl_check(r, "creating the textures");
}

/* upload one field grid (rows x cols floats); (re)allocates only when the grid changes */
static void upload_field(cpdr_renderer *r, int slot, const float *data, int cols, int rows)
{
    gl_fns *gl = &r->gl;
    gl->BindTexture(GL_TEXTURE_2D, r->tex_field[slot]);
    if (r->field_cols[slot] != cols || r->field_rows[slot] != rows) {
        gl->TexImage2D(GL_TEXTURE_2D, 0, GL_R32F, cols, rows, 0, GL_RED, GL_FLOAT, data);
        r->field_cols[slot] = cols;
        r->field_rows[slot] = rows;
    } else {
        gl->TexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, cols, rows, GL_RED, GL_FLOAT, data);
    }
}

static cpd_status choose_backend(const cpdr_options *opt, cpdr_glctx_kind *kind)
{
    if (opt->backend == CPDR_BACKEND_OSMESA)
        *kind = CPD_GLCTX_OSMESA;
    else if (opt->backend == CPDR_BACKEND_EGL)
        *kind = CPD_GLCTX_EGL;
    else if (opt->backend == CPDR_BACKEND_AUTO) {
        const char *env = getenv("CURIEPEND_GL_BACKEND");
        if (!env || !*env || strcmp(env, "osmesa") == 0)
            *kind = CPD_GLCTX_OSMESA;
        else if (strcmp(env, "egl") == 0)
            *kind = CPD_GLCTX_EGL;
        else
            return cpd_error(CPD_ERR_INPUT, "CURIEPEND_GL_BACKEND=%s: allowed values are osmesa and egl",
                             env);
    } else
        return cpd_error(CPD_ERR_INPUT, "render: backend %d unknown (0 auto, 1 osmesa, 2 egl)",
                         (int)opt->backend);
    return cpd_ok();
}

static cpd_status renderer_init(cpdr_renderer *r, const cpdr_options *opt)
{
    cpdr_glctx_kind kind = CPD_GLCTX_OSMESA;
    cpd_status st = choose_backend(opt, &kind);
    if (st.code)
        return st;

    int hud_px, label_px;
    cpdr_font_sizes(r->w, r->h, &hud_px, &label_px);
    const int sizes[2] = { hud_px, label_px };
    st = cpdr_font_create(opt->font_path ? opt->font_path : CPD_FONT_DEFAULT, sizes, 2, &r->font);
    if (st.code)
        return st;

    /* worst cases: chart columns, two colour bars (a strip per row), fixed scene parts */
    r->flat_cap = 6 * (r->w + 2 * r->h) + 6 * 4096;
    r->text_cap = 6 * TEXT_GLYPH_CAP;
    r->flat = malloc((size_t)r->flat_cap * sizeof *r->flat);
    r->text = malloc((size_t)r->text_cap * sizeof *r->text);
    r->quads = malloc(TEXT_GLYPH_CAP * sizeof *r->quads);
    if (!r->flat || !r->text || !r->quads)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory (render batches)");

    st = cpdr_glctx_create(kind, r->w, r->h, &r->ctx);
    if (st.code)
        return st;
    st = load_gl(r);
    if (st.code)
        return st;
    r->gl_loaded = 1;
    GLint major = 0, minor = 0;
    r->gl.GetIntegerv(GL_MAJOR_VERSION, &major);
    r->gl.GetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 33)
        return cpd_error(CPD_ERR_RUNTIME, "render: OpenGL %d.%d from %s, need 3.3 core", (int)major,
                         (int)minor, cpdr_glctx_name(r->ctx));
    const char *renderer = (const char *)r->gl.GetString(GL_RENDERER);
    const char *version = (const char *)r->gl.GetString(GL_VERSION);
    snprintf(r->info, sizeof r->info, "%s | %s | %s", renderer ? renderer : "?", version ? version : "?",
             cpdr_glctx_name(r->ctx));

    if ((st = build_program(r, "flat.vert", "flat.frag", &r->prog_flat)).code)
        return st;
    if ((st = build_program(r, "text.vert", "text.frag", &r->prog_text)).code)
        return st;
    if ((st = build_program(r, "bob.vert", "bob.frag", &r->prog_bob)).code)
        return st;
    gl_fns *gl = &r->gl;
    r->flat_viewport = gl->GetUniformLocation(r->prog_flat, "u_viewport_px");
    r->text_viewport = gl->GetUniformLocation(r->prog_text, "u_viewport_px");
    r->text_atlas = gl->GetUniformLocation(r->prog_text, "u_atlas");
    prog_bob_loc *b = &r->bob_loc;
    b->viewport = gl->GetUniformLocation(r->prog_bob, "u_viewport_px");
    b->mode = gl->GetUniformLocation(r->prog_bob, "u_mode");
    b->theta = gl->GetUniformLocation(r->prog_bob, "u_theta_rad");
    b->radius = gl->GetUniformLocation(r->prog_bob, "u_radius_px");
    b->range = gl->GetUniformLocation(r->prog_bob, "u_range");
    b->grid = gl->GetUniformLocation(r->prog_bob, "u_grid");
    b->field = gl->GetUniformLocation(r->prog_bob, "u_field");
    b->cmap = gl->GetUniformLocation(r->prog_bob, "u_cmap");
    /* constant uniforms: viewport, texture units */
    gl->UseProgram(r->prog_flat);
    gl->Uniform2f(r->flat_viewport, (float)r->w, (float)r->h);
    gl->UseProgram(r->prog_text);
    gl->Uniform2f(r->text_viewport, (float)r->w, (float)r->h);
    gl->Uniform1i(r->text_atlas, 0);
    gl->UseProgram(r->prog_bob);
    gl->Uniform2f(b->viewport, (float)r->w, (float)r->h);
    gl->Uniform1i(b->field, 0);
    gl->Uniform1i(b->cmap, 1);
    gl->UseProgram(0);
    if ((st = gl_check(r, "setting up the shaders")).code)
        return st;

    if ((st = create_targets(r)).code)
        return st;
    if ((st = create_buffers(r)).code)
        return st;
    return create_textures(r);
}

cpd_status cpdr_create(const cpdr_options *opt, cpdr_renderer **out)
{
    *out = NULL;
    if (!opt)
        return cpd_error(CPD_ERR_INPUT, "render: options are NULL");
    const int w = opt->width_px > 0 ? opt->width_px : 1280, h = opt->height_px > 0 ? opt->height_px : 720;
    if (w < CPD_FRAME_WIDTH_MIN_PX || h < CPD_FRAME_HEIGHT_MIN_PX || w > CPD_FRAME_SIDE_MAX_PX ||
        h > CPD_FRAME_SIDE_MAX_PX)
        return cpd_error(CPD_ERR_INPUT, "render: frame size %dx%d out of range (%dx%d .. %dx%d)", w, h,
                         CPD_FRAME_WIDTH_MIN_PX, CPD_FRAME_HEIGHT_MIN_PX, CPD_FRAME_SIDE_MAX_PX,
                         CPD_FRAME_SIDE_MAX_PX);
    if (opt->layout < 0 || opt->layout > 2)
        return cpd_error(CPD_ERR_INPUT, "render: layout %d unknown (0 split, 1 temperature, 2 magnetization)",
                         opt->layout);
    if (opt->msaa_samples > 16)
        return cpd_error(CPD_ERR_INPUT, "render: msaa_samples %d out of range (0..16)", opt->msaa_samples);
    cpdr_renderer *r = calloc(1, sizeof *r);
    if (!r)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory (renderer)");
    r->w = w;
    r->h = h;
    r->samples = opt->msaa_samples < 0 ? 4 : opt->msaa_samples;
    r->layout = opt->layout;
    r->cutaway = opt->cutaway != 0;
    cpd_status st = renderer_init(r, opt);
    if (st.code) {
        cpdr_destroy(r);
        return st;
    }
    *out = r;
    return cpd_ok();
}

const char *cpdr_info(const cpdr_renderer *r)
{
    return r ? r->info : "";
}

static cpd_status check_scene(const cpdr_renderer *r, const cpd_scene *s)
{
    if (!s)
        return cpd_error(CPD_ERR_INPUT, "render: scene is NULL");
    if (s->nphi < 1 || s->ngamma < 2 || (r->cutaway && s->nr < 2))
        return cpd_error(CPD_ERR_INPUT, "render: scene grid ngamma=%d nphi=%d nr=%d too small", s->ngamma,
                         s->nphi, s->nr);
    const int need_T = r->layout != 2, need_M = r->layout != 1;
    if ((need_T && !s->surface_T_C) || (need_M && !s->surface_M_A_m))
        return cpd_error(CPD_ERR_INPUT, "render: scene has no surface field to draw");
    if (r->cutaway && ((need_T && !s->slice_T_C) || (need_M && !s->slice_M_A_m)))
        return cpd_error(CPD_ERR_INPUT, "render: scene has no slice field for the cutaway view");
    if ((need_T && !(s->T_range_C[1] > s->T_range_C[0])) ||
        (need_M && !(s->M_range_A_m[1] > s->M_range_A_m[0])))
        return cpd_error(CPD_ERR_INPUT, "render: colour range T [%g, %g] C / |M| [%g, %g] A/m is empty",
                         s->T_range_C[0], s->T_range_C[1], s->M_range_A_m[0], s->M_range_A_m[1]);
    return cpd_ok();
}

/* impostor quad q (6 vertices at r->bob + 6 q): a disc of radius rad_px around c */
static void build_bob_quad(cpdr_renderer *r, int q, const double c[2], double rad_px)
{
    const double R = rad_px, e = R + 1.5;
    const double px[4][2] = {
        { c[0] - e, c[1] - e }, { c[0] + e, c[1] - e }, { c[0] + e, c[1] + e }, { c[0] - e, c[1] + e }
    };
    static const int order[6] = { 0, 1, 2, 0, 2, 3 };
    for (int k = 0; k < 6; k++) {
        bob_vtx *b = &r->bob[6 * q + k];
        b->x = (float)px[order[k]][0];
        b->y = (float)px[order[k]][1];
        b->lx = (float)((px[order[k]][0] - c[0]) / R);
        b->ly = (float)(-(px[order[k]][1] - c[1]) / R);
    }
}

/* the bob of view i (quad 2 i) and its inset (quad 2 i + 1) */
static void build_bob_quads(cpdr_renderer *r, int i, const cpdr_view *v, const cpd_scene *s)
{
    double c[2];
    cpdr_world_to_px(v, s->bob_center_m[0], s->bob_center_m[1], c);
    build_bob_quad(r, 2 * i, c, s->bob_radius_m * v->scale_px_m);
    build_bob_quad(r, 2 * i + 1, v->inset_c_px, v->inset_r_px);
}

/* quad q with the field of view v: the surface (slice = 0) or the slice (slice = 1) */
static void draw_bob(cpdr_renderer *r, int q, const cpdr_view *v, const cpd_scene *s, int slice,
                     double rad_px)
{
    gl_fns *gl = &r->gl;
    const int mag = v->field == CPDR_FIELD_MAGNETIZATION;
    const int slot = slice ? (mag ? FIELD_SLICE_M : FIELD_SLICE_T) : (mag ? FIELD_SURF_M : FIELD_SURF_T);
    float range[2];
    field_range(s, v->field, range);
    gl->ActiveTexture(GL_TEXTURE0);
    gl->BindTexture(GL_TEXTURE_2D, r->tex_field[slot]);
    gl->ActiveTexture(GL_TEXTURE1);
    gl->BindTexture(GL_TEXTURE_2D, r->tex_cmap[mag ? 1 : 0]);
    gl->ActiveTexture(GL_TEXTURE0);
    gl->Uniform1i(r->bob_loc.mode, slice);
    gl->Uniform1f(r->bob_loc.theta, (float)s->theta_rad);
    gl->Uniform1f(r->bob_loc.radius, (float)rad_px);
    gl->Uniform2f(r->bob_loc.range, range[0], range[1]);
    gl->Uniform2f(r->bob_loc.grid, (float)s->nphi, (float)(slice ? s->nr : s->ngamma));
    gl->DrawArrays(GL_TRIANGLES, 6 * q, 6);
}

/* every scene field cpdr_layout_compute reads */
static layout_key key_of(const cpd_scene *s)
{
    layout_key k;
    memset(&k, 0, sizeof k);
    k.L_m = s->L_m;
    k.bob_radius_m = s->bob_radius_m;
    memcpy(k.magnet_center_m, s->magnet_center_m, sizeof k.magnet_center_m);
    memcpy(k.magnet_half_m, s->magnet_half_m, sizeof k.magnet_half_m);
    k.magnet_tilt_rad = s->magnet_tilt_rad;
    k.heater_min_rad = s->heater_min_rad;
    k.heater_max_rad = s->heater_max_rad;
    k.heater_present = s->heater_present;
    return k;
}

static cpd_status frame_layout(cpdr_renderer *r, const cpd_scene *s)
{
    const layout_key k = key_of(s);
    if (r->lay_valid && memcmp(&k, &r->lay_key, sizeof k) == 0)
        return cpd_ok();
    r->lay_valid = 0;
    cpd_status st = cpdr_layout_compute(r->w, r->h, r->layout, s, &r->lay);
    if (st.code)
        return st;
    r->lay_key = k;
    r->lay_valid = 1;
    return cpd_ok();
}

cpd_status cpdr_draw(cpdr_renderer *r, const cpd_scene *scene, uint8_t *rgba)
{
    if (!r || !rgba)
        return cpd_error(CPD_ERR_INPUT, "render: renderer or pixel buffer is NULL");
    cpd_status st = check_scene(r, scene);
    if (st.code)
        return st;
    if ((st = frame_layout(r, scene)).code)
        return st;
    const cpdr_frame_layout lay = r->lay;
    if ((st = cpdr_glctx_make_current(r->ctx)).code)
        return st;
    gl_fns *gl = &r->gl;

    /* CPU batches: under the bob, then over it, then text */
    r->flat_n = r->text_n = 0;
    r->overflow = 0;
    for (int i = 0; i < lay.nviews; i++) {
        draw_heater(r, &lay.view[i], scene);
        draw_swing_arc(r, &lay.view[i], scene);
        draw_rod_and_pivot(r, &lay.view[i], scene);
        draw_magnet(r, &lay.view[i], scene);
        build_bob_quads(r, i, &lay.view[i], scene);
    }
    const int n_under = r->flat_n;
    for (int i = 0; i < lay.nviews; i++) {
        draw_inset_frame(r, &lay.view[i]);
        draw_colorbar(r, &lay.view[i], scene);
        if (i > 0)
            push_rect(r, lay.view[i].x - 0.5, lay.view[i].y, lay.view[i].x + 0.5,
                      lay.view[i].y + lay.view[i].h, col8(RGB_DIM[0], RGB_DIM[1], RGB_DIM[2], 80));
    }
    draw_chart(r, &lay, scene);
    draw_hud(r, &lay, scene);
    if (r->overflow || r->text_n >= r->text_cap)
        return cpd_error(CPD_ERR_RUNTIME, "render: vertex batch overflow (a bug)");

    /* field textures: only the ones this layout shows */
    const int need_T = r->layout != 2, need_M = r->layout != 1;
    if (need_T)
        upload_field(r, FIELD_SURF_T, scene->surface_T_C, scene->nphi, scene->ngamma);
    if (need_M)
        upload_field(r, FIELD_SURF_M, scene->surface_M_A_m, scene->nphi, scene->ngamma);
    if (r->cutaway) {
        if (need_T)
            upload_field(r, FIELD_SLICE_T, scene->slice_T_C, scene->nphi, scene->nr);
        if (need_M)
            upload_field(r, FIELD_SLICE_M, scene->slice_M_A_m, scene->nphi, scene->nr);
    }

    gl->BindFramebuffer(GL_FRAMEBUFFER, r->samples ? r->fbo_ms : r->fbo_rs);
    gl->Viewport(0, 0, r->w, r->h);
    gl->Disable(GL_DEPTH_TEST);
    gl->ClearColor(32.0f / 255.0f, 34.0f / 255.0f, 40.0f / 255.0f, 1.0f); /* CPDR_RGB_BACKGROUND */
    /* the depth buffer is attached but unused (everything is drawn in painter's order,
     * depth test off), so clearing it would only cost time (~1 ms at 720p, 4x MSAA) */
    gl->Clear(GL_COLOR_BUFFER_BIT);
    gl->Enable(GL_BLEND);
    /* straight alpha for colour; destination alpha stays 1 */
    gl->BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);

    gl->UseProgram(r->prog_flat);
    gl->BindVertexArray(r->vao[0]);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->vbo[0]);
    gl->BufferSubData(GL_ARRAY_BUFFER, 0, (GLsizeiptr)(r->flat_n * sizeof(flat_vtx)), r->flat);
    gl->DrawArrays(GL_TRIANGLES, 0, n_under);

    gl->UseProgram(r->prog_bob);
    gl->BindVertexArray(r->vao[2]);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->vbo[2]);
    gl->BufferSubData(GL_ARRAY_BUFFER, 0, (GLsizeiptr)(12 * lay.nviews * sizeof(bob_vtx)), r->bob);
    for (int i = 0; i < lay.nviews; i++) {
        const cpdr_view *v = &lay.view[i];
        draw_bob(r, 2 * i, v, scene, 0, scene->bob_radius_m * v->scale_px_m);
        draw_bob(r, 2 * i + 1, v, scene, r->cutaway, v->inset_r_px);
    }

    gl->UseProgram(r->prog_flat);
    gl->BindVertexArray(r->vao[0]);
    gl->DrawArrays(GL_TRIANGLES, n_under, r->flat_n - n_under);

    if (r->text_n > 0) {
        gl->UseProgram(r->prog_text);
        gl->BindVertexArray(r->vao[1]);
        gl->BindBuffer(GL_ARRAY_BUFFER, r->vbo[1]);
        gl->BufferSubData(GL_ARRAY_BUFFER, 0, (GLsizeiptr)(r->text_n * sizeof(text_vtx)), r->text);
        gl->ActiveTexture(GL_TEXTURE0);
        gl->BindTexture(GL_TEXTURE_2D, r->tex_atlas);
        gl->DrawArrays(GL_TRIANGLES, 0, r->text_n);
    }
    gl->BindVertexArray(0);
    gl->UseProgram(0);
    gl->Disable(GL_BLEND);

    if (r->samples) {
        gl->BindFramebuffer(GL_READ_FRAMEBUFFER, r->fbo_ms);
        gl->BindFramebuffer(GL_DRAW_FRAMEBUFFER, r->fbo_rs);
        gl->BlitFramebuffer(0, 0, r->w, r->h, 0, 0, r->w, r->h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    gl->BindFramebuffer(GL_READ_FRAMEBUFFER, r->fbo_rs);
    gl->ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl->PixelStorei(GL_PACK_ALIGNMENT, 1);
    /* pixel row 0 (the top) was drawn to GL row 0, so this is already top row first */
    gl->ReadPixels(0, 0, r->w, r->h, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
    return gl_check(r, "drawing the frame");
}

void cpdr_destroy(cpdr_renderer *r)
{
    if (!r)
        return;
    if (r->ctx && r->gl_loaded && cpdr_glctx_make_current(r->ctx).code == CPD_OK) {
        /* names never generated are 0, which GL ignores */
        gl_fns *gl = &r->gl;
        gl->DeleteProgram(r->prog_flat);
        gl->DeleteProgram(r->prog_text);
        gl->DeleteProgram(r->prog_bob);
        gl->DeleteBuffers(3, r->vbo);
        gl->DeleteVertexArrays(3, r->vao);
        gl->DeleteTextures(2, r->tex_cmap);
        gl->DeleteTextures(1, &r->tex_atlas);
        gl->DeleteTextures(N_FIELD_TEX, r->tex_field);
        const GLuint fb[2] = { r->fbo_ms, r->fbo_rs };
        const GLuint rb[4] = { r->rb_color_ms, r->rb_depth_ms, r->rb_color_rs, r->rb_depth_rs };
        gl->DeleteFramebuffers(2, fb);
        gl->DeleteRenderbuffers(4, rb);
    }
    cpdr_glctx_destroy(r->ctx);
    cpdr_font_destroy(r->font);
    free(r->flat);
    free(r->text);
    free(r->quads);
    free(r);
}
