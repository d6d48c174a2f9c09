/* The GL side of the renderer (render_gl.h): OpenGL 3.3 core through the context the
 * program made (curiepend/glctx.h), drawing into its own FBO (RGBA8 + depth24, optional
 * MSAA renderbuffers resolved by glBlitFramebuffer), read back with glReadPixels. GL
 * entry points are loaded into a per-renderer table through the backend's
 * get_proc_address (no link-time libGL). Pixel rows are emitted top row first by
 * projecting pixel row 0 to GL row 0 (see shaders/flat.vert), so the read-back needs
 * no flip. The only renderer file besides the context backends with a GL header. */
#include "render_gl.h"

#include <GL/glcorearb.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "colormap.h"
#include "glctx.h"

/* ---- GL function table (GL 3.3 core entry points this file uses) ---- */
#define CPDR_GL_FUNCS(X)                                                       \
    X(PFNGLGETSTRINGPROC, GetString)                                           \
    X(PFNGLGETERRORPROC, GetError)                                             \
    X(PFNGLGETINTEGERVPROC, GetIntegerv)                                       \
    X(PFNGLVIEWPORTPROC, Viewport)                                             \
    X(PFNGLCLEARCOLORPROC, ClearColor)                                         \
    X(PFNGLCLEARPROC, Clear)                                                   \
    X(PFNGLSCISSORPROC, Scissor)                                               \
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
    X(PFNGLUNIFORM3FPROC, Uniform3f)                                           \
    X(PFNGLUNIFORM1FVPROC, Uniform1fv)                                         \
    X(PFNGLUNIFORM3FVPROC, Uniform3fv)                                         \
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

typedef struct prog_bob_loc {
    GLint viewport, theta, radius, range, grid, under, over, field, cmap;
    GLint nlevels, levels, level_rgb, line_px, contour;
} prog_bob_loc;

/* The bob programs: shaders/bob.frag compiled with its variant #defines (the branches
 * are resolved at compile time; llvmpipe would run every side of a uniform branch):
 * the scene's small bob (the surface, shaded, no contour lines), and the inset (the
 * renderer's cutaway) without contour lines, with the lines of the shown field (T), or
 * with the lines of another field (T on the |M| inset). */
enum { BOB_SCENE = 0, BOB_INSET_PLAIN = 1, BOB_INSET_OWN = 2, BOB_INSET_OTHER = 3 };
#define BOB_NPROG 4

struct cpdr_gl {
    cpdr_glctx *ctx; /* not owned */
    gl_fns gl;
    int w, h, samples, flat_cap, text_cap;
    GLint max_tex; /* GL_MAX_TEXTURE_SIZE: the field grids must fit */
    const char *shader_dir;
    char info[384];
    GLuint fbo_ms, rb_color_ms, rb_depth_ms; /* multisampled target (samples > 1) */
    GLuint fbo_rs, rb_color_rs, rb_depth_rs; /* single-sampled resolve / direct target */
    int cutaway;                             /* the insets' mode (cpd_cutaway) */
    GLuint prog_flat, prog_text, prog_bob[BOB_NPROG];
    GLint flat_viewport, text_viewport, text_atlas;
    prog_bob_loc bob_loc[BOB_NPROG];
    GLuint vao[3], vbo[3]; /* flat, text, bob */
    GLuint tex_cmap[2], tex_atlas, tex_field[CPDR_N_FIELD_TEX];
    int field_cols[CPDR_N_FIELD_TEX], field_rows[CPDR_N_FIELD_TEX];
    float *cells; /* upload_field's packed cells (4 floats per node) */
    size_t cells_cap;
    int gl_loaded; /* every entry point of gl_fns is set */
};

static cpd_status gl_check(cpdr_gl *r, const char *where)
{
    const GLenum e = r->gl.GetError();
    if (e != GL_NO_ERROR)
        return cpd_error(CPD_ERR_RUNTIME, "OpenGL error 0x%x %s", (unsigned)e, where);
    return cpd_ok();
}

static cpd_status load_gl(cpdr_gl *r)
{
#define CPDR_GL_LOAD(type, name)                                                                \
    r->gl.name = (type)cpdr_glctx_get_proc(r->ctx, "gl" #name);                                 \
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

/* a shader folder (the program passes CURIEPEND_SHADER_DIR) replaces the embedded
 * copies, to edit shaders without rebuilding; *text is malloc'ed */
static cpd_status read_shader_file(const char *dir, const char *name, char *path, size_t npath, char **text)
{
    snprintf(path, npath, "%s/%s", dir, name);
    FILE *f = fopen(path, "rb");
    if (!f)
        return cpd_error(CPD_ERR_RUNTIME, "shader %s cannot be opened (shader folder %s)", path, dir);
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

/* defines (may be "") go after the source's first line, its #version */
static cpd_status compile_shader(cpdr_gl *r, GLenum type, const char *name, const char *defines, GLuint *out)
{
    char path[512];
    char *owned = NULL;
    const char *dir = r->shader_dir;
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
    const char *eol = strchr(src, '\n');
    const size_t nfirst = eol ? (size_t)(eol - src) + 1 : strlen(src);
    const GLchar *parts[3] = { src, defines, src + nfirst };
    const GLint lens[3] = { (GLint)nfirst, (GLint)strlen(defines), -1 };
    const GLuint sh = r->gl.CreateShader(type);
    r->gl.ShaderSource(sh, 3, parts, lens);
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

static cpd_status build_program(cpdr_gl *r, const char *vs_name, const char *fs_name, const char *fs_defines,
                                GLuint *out)
{
    GLuint vs = 0, fs = 0;
    cpd_status st = compile_shader(r, GL_VERTEX_SHADER, vs_name, "", &vs);
    if (st.code)
        return st;
    st = compile_shader(r, GL_FRAGMENT_SHADER, fs_name, fs_defines, &fs);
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

static cpd_status create_targets(cpdr_gl *r)
{
    gl_fns *gl = &r->gl;
    gl->GetIntegerv(GL_MAX_TEXTURE_SIZE, &r->max_tex);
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

static cpd_status create_buffers(cpdr_gl *r)
{
    gl_fns *gl = &r->gl;
    gl->GenVertexArrays(3, r->vao);
    gl->GenBuffers(3, r->vbo);
    /* flat */
    gl->BindVertexArray(r->vao[0]);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->vbo[0]);
    gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(r->flat_cap * sizeof(cpdr_flat_vtx)), NULL, GL_STREAM_DRAW);
    attrib(gl, 0, 2, GL_FLOAT, GL_FALSE, sizeof(cpdr_flat_vtx), offsetof(cpdr_flat_vtx, x));
    attrib(gl, 1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(cpdr_flat_vtx), offsetof(cpdr_flat_vtx, rgba));
    /* text */
    gl->BindVertexArray(r->vao[1]);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->vbo[1]);
    gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(r->text_cap * sizeof(cpdr_text_vtx)), NULL, GL_STREAM_DRAW);
    attrib(gl, 0, 2, GL_FLOAT, GL_FALSE, sizeof(cpdr_text_vtx), offsetof(cpdr_text_vtx, x));
    attrib(gl, 1, 2, GL_FLOAT, GL_FALSE, sizeof(cpdr_text_vtx), offsetof(cpdr_text_vtx, u));
    attrib(gl, 2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(cpdr_text_vtx), offsetof(cpdr_text_vtx, rgba));
    /* bob */
    gl->BindVertexArray(r->vao[2]);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->vbo[2]);
    gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(sizeof(cpdr_bob_vtx) * 6 * CPDR_BOB_DRAWS_MAX), NULL,
                   GL_STREAM_DRAW);
    attrib(gl, 0, 2, GL_FLOAT, GL_FALSE, sizeof(cpdr_bob_vtx), offsetof(cpdr_bob_vtx, x));
    attrib(gl, 1, 2, GL_FLOAT, GL_FALSE, sizeof(cpdr_bob_vtx), offsetof(cpdr_bob_vtx, lx));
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

static cpd_status create_textures(cpdr_gl *r, const cpdr_font *font)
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
    const uint8_t *atlas = cpdr_font_atlas(font, &aw, &ah);
    gl->GenTextures(1, &r->tex_atlas);
    gl->BindTexture(GL_TEXTURE_2D, r->tex_atlas);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl->TexImage2D(GL_TEXTURE_2D, 0, GL_R8, aw, ah, 0, GL_RED, GL_UNSIGNED_BYTE, atlas);
    gl->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    tex_params(gl, GL_NEAREST, GL_CLAMP_TO_EDGE, GL_CLAMP_TO_EDGE);
    gl->GenTextures(CPDR_N_FIELD_TEX, r->tex_field);
    for (int i = 0; i < CPDR_N_FIELD_TEX; i++) {
        gl->BindTexture(GL_TEXTURE_2D, r->tex_field[i]);
        /* wrap in phi (columns), clamp in gamma / r (rows: the poles and the centre are rows) */
        tex_params(gl, GL_LINEAR, GL_REPEAT, GL_CLAMP_TO_EDGE);
    }
    return gl_check(r, "creating the textures");
}

/* The field textures hold, at texel (k, j), the four nodes bob.frag's bilinear step
 * reads for a point in the cell from column k to k + 1 (across the phi seam) and row j
 * to j + 1: f(k, j), f(k + 1, j), f(k, j + 1), f(k + 1, j + 1), as RGBA32F. One
 * texelFetch then brings what four did (llvmpipe gathers each fetch lane by lane, about
 * 15 instructions per pixel and fetch), and the values, hence the pixels, are the same
 * floats. Row j + 1 of the last row is never read (the shader's lower row is at most
 * the block's last but one) and repeats row j. */
static void pack_cells(const float *f, int cols, int rows, float *out)
{
    for (int j = 0; j < rows; j++) {
        const float *row0 = f + (size_t)j * cols, *row1 = f + (size_t)(j + 1 < rows ? j + 1 : j) * cols;
        for (int k = 0; k < cols; k++) {
            const int k1 = k + 1 == cols ? 0 : k + 1;
            float *t = out + 4 * ((size_t)j * cols + k);
            t[0] = row0[k], t[1] = row0[k1], t[2] = row1[k], t[3] = row1[k1];
        }
    }
}

/* upload one field grid (rows x cols floats) as its cells (pack_cells); (re)allocates
 * the texture only when the grid changes */
static cpd_status upload_field(cpdr_gl *r, int slot, const float *data, int cols, int rows)
{
    gl_fns *gl = &r->gl;
    const size_t n = 4 * (size_t)cols * (size_t)rows;
    if (n > r->cells_cap) {
        float *p = realloc(r->cells, n * sizeof *p);
        if (!p)
            return cpd_error(CPD_ERR_RUNTIME, "out of memory (a %d x %d field texture)", cols, rows);
        r->cells = p;
        r->cells_cap = n;
    }
    pack_cells(data, cols, rows, r->cells);
    gl->BindTexture(GL_TEXTURE_2D, r->tex_field[slot]);
    if (r->field_cols[slot] != cols || r->field_rows[slot] != rows) {
        gl->TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, cols, rows, 0, GL_RGBA, GL_FLOAT, r->cells);
        r->field_cols[slot] = cols;
        r->field_rows[slot] = rows;
    } else {
        gl->TexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, cols, rows, GL_RGBA, GL_FLOAT, r->cells);
    }
    return cpd_ok();
}

/* a bob program's uniforms, and its constant ones: viewport, texture units, under/over */
static void locate_bob_uniforms(cpdr_gl *r, GLuint prog, prog_bob_loc *b)
{
    gl_fns *gl = &r->gl;
    b->viewport = gl->GetUniformLocation(prog, "u_viewport_px");
    b->under = gl->GetUniformLocation(prog, "u_under");
    b->over = gl->GetUniformLocation(prog, "u_over");
    b->theta = gl->GetUniformLocation(prog, "u_theta_rad");
    b->radius = gl->GetUniformLocation(prog, "u_radius_px");
    b->range = gl->GetUniformLocation(prog, "u_range");
    b->grid = gl->GetUniformLocation(prog, "u_grid");
    b->field = gl->GetUniformLocation(prog, "u_field");
    b->cmap = gl->GetUniformLocation(prog, "u_cmap");
    b->nlevels = gl->GetUniformLocation(prog, "u_nlevels");
    b->levels = gl->GetUniformLocation(prog, "u_levels");
    b->level_rgb = gl->GetUniformLocation(prog, "u_level_rgb");
    b->line_px = gl->GetUniformLocation(prog, "u_line_px");
    b->contour = gl->GetUniformLocation(prog, "u_contour");
    gl->UseProgram(prog);
    gl->Uniform2f(b->viewport, (float)r->w, (float)r->h);
    gl->Uniform1i(b->field, 0);
    gl->Uniform1i(b->cmap, 1);
    gl->Uniform1i(b->contour, 2);
    static const int under[3] = { CPDR_RGB_UNDER }, over[3] = { CPDR_RGB_OVER };
    gl->Uniform3f(b->under, under[0] / 255.0f, under[1] / 255.0f, under[2] / 255.0f);
    gl->Uniform3f(b->over, over[0] / 255.0f, over[1] / 255.0f, over[2] / 255.0f);
}

static cpd_status locate_uniforms(cpdr_gl *r)
{
    gl_fns *gl = &r->gl;
    r->flat_viewport = gl->GetUniformLocation(r->prog_flat, "u_viewport_px");
    r->text_viewport = gl->GetUniformLocation(r->prog_text, "u_viewport_px");
    r->text_atlas = gl->GetUniformLocation(r->prog_text, "u_atlas");
    gl->UseProgram(r->prog_flat);
    gl->Uniform2f(r->flat_viewport, (float)r->w, (float)r->h);
    gl->UseProgram(r->prog_text);
    gl->Uniform2f(r->text_viewport, (float)r->w, (float)r->h);
    gl->Uniform1i(r->text_atlas, 0);
    for (int i = 0; i < BOB_NPROG; i++)
        locate_bob_uniforms(r, r->prog_bob[i], &r->bob_loc[i]);
    gl->UseProgram(0);
    return gl_check(r, "setting up the shaders");
}

static cpd_status gl_init(cpdr_gl *r, const cpdr_gl_opts *o)
{
    cpd_status st = load_gl(r);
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
    if ((st = build_program(r, "flat.vert", "flat.frag", "", &r->prog_flat)).code)
        return st;
    if ((st = build_program(r, "text.vert", "text.frag", "", &r->prog_text)).code)
        return st;
    for (int i = 0; i < BOB_NPROG; i++) {
        char defines[96];
        snprintf(defines, sizeof defines,
                 "#define CPD_MODE %d\n#define CPD_SHADE %d\n#define CPD_CONTOUR %d\n",
                 i == BOB_SCENE ? 0 : r->cutaway, i == BOB_SCENE, i == BOB_SCENE ? 0 : i - BOB_INSET_PLAIN);
        if ((st = build_program(r, "bob.vert", "bob.frag", defines, &r->prog_bob[i])).code)
            return st;
    }
    if ((st = locate_uniforms(r)).code)
        return st;
    if ((st = create_targets(r)).code)
        return st;
    if ((st = create_buffers(r)).code)
        return st;
    return create_textures(r, o->font);
}

cpd_status cpdr_gl_create(cpdr_glctx *ctx, const cpdr_gl_opts *o, cpdr_gl **out)
{
    *out = NULL;
    if (!ctx)
        return cpd_error(CPD_ERR_INPUT,
                         "render: no GL context (the program creates one with cpdr_glctx_create)");
    cpdr_gl *r = calloc(1, sizeof *r);
    if (!r)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory (GL state)");
    r->ctx = ctx;
    r->w = o->width_px;
    r->h = o->height_px;
    r->samples = o->msaa_samples;
    r->cutaway = o->cutaway;
    r->flat_cap = o->flat_cap;
    r->text_cap = o->text_cap;
    r->shader_dir = o->shader_dir && *o->shader_dir ? o->shader_dir : NULL;
    cpd_status st = cpdr_glctx_make_current(ctx);
    if (!st.code)
        st = gl_init(r, o);
    if (st.code) {
        cpdr_gl_destroy(r);
        return st;
    }
    *out = r;
    return cpd_ok();
}

const char *cpdr_gl_info(const cpdr_gl *g)
{
    return g ? g->info : "";
}

static cpd_status upload_fields(cpdr_gl *r, const cpdr_batch *b, const cpd_scene *s)
{
    int done[CPDR_N_FIELD_TEX] = { 0 };
    /* in slot order, as the bob draws of a layout need them */
    for (int slot = 0; slot < CPDR_N_FIELD_TEX; slot++)
        for (int i = 0; i < b->nbob; i++) {
            const cpdr_bob_draw *d = &b->bob_draw[i];
            const int used = d->slot == slot || (d->nlevels > 0 && d->contour_slot == slot);
            if (!used || done[slot])
                continue;
            done[slot] = 1;
            /* the volume: nr blocks of ngamma rows (render_batch.h, cpd_scene.volume_*) */
            const int vol = slot == CPDR_FIELD_VOL_T || slot == CPDR_FIELD_VOL_M;
            const float *data = slot == CPDR_FIELD_SURF_T   ? s->surface_T_C
                                : slot == CPDR_FIELD_SURF_M ? s->surface_M_A_m
                                : slot == CPDR_FIELD_VOL_T  ? s->volume_T_C
                                                            : s->volume_M_A_m;
            const long rows = vol ? (long)s->nr * s->ngamma : s->ngamma;
            if (s->nphi > r->max_tex || rows > r->max_tex)
                return cpd_error(CPD_ERR_INPUT,
                                 "render: the %s field grid (%d x %ld: nphi x %s) is larger than this GL's "
                                 "textures (%d); a smaller mesh%s",
                                 vol ? "volume" : "surface", s->nphi, rows, vol ? "nr*ngamma" : "ngamma",
                                 (int)r->max_tex, vol ? " or output.cutaway = none" : "");
            cpd_status st = upload_field(r, slot, data, s->nphi, (int)rows);
            if (st.code)
                return st;
        }
    return cpd_ok();
}

/* the program of a bob draw (BOB_*): the draws are the scene's bob (mode 0, shaded) and
 * the insets (the renderer's cutaway), render_scene_batch.c */
static int bob_program(const cpdr_gl *r, const cpdr_bob_draw *d)
{
    if (d->shade)
        return d->mode == 0 && d->nlevels == 0 ? BOB_SCENE : -1;
    if (d->mode != r->cutaway)
        return -1;
    return d->nlevels == 0 ? BOB_INSET_PLAIN : d->contour_slot == d->slot ? BOB_INSET_OWN : BOB_INSET_OTHER;
}

/* bob draw d's program, textures and uniforms (prog = bob_program) */
static void bob_state(cpdr_gl *r, const cpdr_bob_draw *d, int prog)
{
    gl_fns *gl = &r->gl;
    const prog_bob_loc *loc = &r->bob_loc[prog];
    gl->UseProgram(r->prog_bob[prog]);
    gl->ActiveTexture(GL_TEXTURE0);
    gl->BindTexture(GL_TEXTURE_2D, r->tex_field[d->slot]);
    gl->ActiveTexture(GL_TEXTURE1);
    gl->BindTexture(GL_TEXTURE_2D, r->tex_cmap[d->cmap == CPD_CMAP_VIRIDIS ? 1 : 0]);
    gl->ActiveTexture(GL_TEXTURE2);
    gl->BindTexture(GL_TEXTURE_2D, r->tex_field[d->nlevels > 0 ? d->contour_slot : d->slot]);
    gl->ActiveTexture(GL_TEXTURE0);
    gl->Uniform1f(loc->theta, d->theta_rad);
    gl->Uniform1f(loc->radius, d->radius_px);
    gl->Uniform2f(loc->range, d->range[0], d->range[1]);
    gl->Uniform3f(loc->grid, d->grid[0], d->grid[1], d->grid[2]);
    gl->Uniform1i(loc->nlevels, d->nlevels);
    if (d->nlevels > 0) {
        gl->Uniform1fv(loc->levels, d->nlevels, d->levels);
        gl->Uniform3fv(loc->level_rgb, d->nlevels, &d->level_rgb[0][0]);
    }
    gl->Uniform1f(loc->line_px, d->line_px);
}

static void draw_bob(cpdr_gl *r, const cpdr_bob_draw *d, int prog)
{
    bob_state(r, d, prog);
    r->gl.DrawArrays(GL_TRIANGLES, 6 * d->quad, 6);
}

/* the frame's target and state: painter's order, blending, no depth test */
static void begin_frame(cpdr_gl *r, GLuint fbo, int clear)
{
    gl_fns *gl = &r->gl;
    gl->BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl->Viewport(0, 0, r->w, r->h);
    gl->Disable(GL_DEPTH_TEST);
    gl->ClearColor(32.0f / 255.0f, 34.0f / 255.0f, 40.0f / 255.0f, 1.0f); /* CPDR_RGB_BACKGROUND */
    /* the depth buffer is attached but unused (everything is drawn in painter's order,
     * depth test off), so clearing it would only cost time (~1 ms at 720p, 4x MSAA) */
    if (clear)
        gl->Clear(GL_COLOR_BUFFER_BIT);
    gl->Enable(GL_BLEND);
    /* straight alpha for colour; destination alpha stays 1 */
    gl->BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
}

static void draw_passes(cpdr_gl *r, const cpdr_batch *b)
{
    gl_fns *gl = &r->gl;
    begin_frame(r, r->samples ? r->fbo_ms : r->fbo_rs, 1);

    gl->UseProgram(r->prog_flat);
    gl->BindVertexArray(r->vao[0]);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->vbo[0]);
    gl->BufferSubData(GL_ARRAY_BUFFER, 0, (GLsizeiptr)(b->flat_n * sizeof(cpdr_flat_vtx)), b->flat);
    gl->DrawArrays(GL_TRIANGLES, 0, b->flat_under);

    gl->BindVertexArray(r->vao[2]);
    gl->BindBuffer(GL_ARRAY_BUFFER, r->vbo[2]);
    gl->BufferSubData(GL_ARRAY_BUFFER, 0, (GLsizeiptr)(6 * b->nbob * sizeof(cpdr_bob_vtx)), b->bob);
    for (int i = 0; i < b->nbob; i++)
        draw_bob(r, &b->bob_draw[i], bob_program(r, &b->bob_draw[i]));

    gl->UseProgram(r->prog_flat);
    gl->BindVertexArray(r->vao[0]);
    gl->DrawArrays(GL_TRIANGLES, b->flat_under, b->flat_n - b->flat_under);

    if (b->text_n > 0) {
        gl->UseProgram(r->prog_text);
        gl->BindVertexArray(r->vao[1]);
        gl->BindBuffer(GL_ARRAY_BUFFER, r->vbo[1]);
        gl->BufferSubData(GL_ARRAY_BUFFER, 0, (GLsizeiptr)(b->text_n * sizeof(cpdr_text_vtx)), b->text);
        gl->ActiveTexture(GL_TEXTURE0);
        gl->BindTexture(GL_TEXTURE_2D, r->tex_atlas);
        gl->DrawArrays(GL_TRIANGLES, 0, b->text_n);
    }
    gl->BindVertexArray(0);
    gl->UseProgram(0);
    gl->Disable(GL_BLEND);
}

/* what every draw does first: the batch fits the buffers, the context is current, every bob
 * draw has its program, the fields are uploaded */
static cpd_status begin_draw(cpdr_gl *r, const cpdr_batch *b, const cpd_scene *s)
{
    if (b->flat_n > r->flat_cap || b->text_n > r->text_cap)
        return cpd_error(CPD_ERR_RUNTIME, "render: batch larger than the vertex buffers (a bug)");
    cpd_status st = cpdr_glctx_make_current(r->ctx);
    if (st.code)
        return st;
    for (int i = 0; i < b->nbob; i++)
        if (bob_program(r, &b->bob_draw[i]) < 0)
            return cpd_error(CPD_ERR_RUNTIME,
                             "render: bob draw %d (mode %d, shade %d) has no program (a bug)", i,
                             b->bob_draw[i].mode, b->bob_draw[i].shade);
    return upload_fields(r, b, s);
}

cpd_status cpdr_gl_draw(cpdr_gl *r, const cpdr_batch *b, const cpd_scene *s, uint8_t *rgba)
{
    cpd_status st = begin_draw(r, b, s);
    if (st.code)
        return st;
    draw_passes(r, b);
    gl_fns *gl = &r->gl;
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

static void draw_flat(cpdr_gl *r, int first, int n)
{
    gl_fns *gl = &r->gl;
    if (n <= 0)
        return;
    gl->UseProgram(r->prog_flat);
    gl->BindVertexArray(r->vao[0]);
    gl->DrawArrays(GL_TRIANGLES, first, n);
}

static void draw_text(cpdr_gl *r, int first, int n)
{
    gl_fns *gl = &r->gl;
    if (n <= 0)
        return;
    gl->UseProgram(r->prog_text);
    gl->BindVertexArray(r->vao[1]);
    gl->ActiveTexture(GL_TEXTURE0);
    gl->BindTexture(GL_TEXTURE_2D, r->tex_atlas);
    gl->DrawArrays(GL_TRIANGLES, first, n);
}

static void upload(cpdr_gl *r, int i, const void *data, size_t bytes)
{
    gl_fns *gl = &r->gl;
    gl->BindBuffer(GL_ARRAY_BUFFER, r->vbo[i]);
    if (bytes)
        gl->BufferSubData(GL_ARRAY_BUFFER, 0, (GLsizeiptr)bytes, data);
}

/* the static lists from the clear, read back into the slot's pixels (render_layer.h) */
static void draw_layer(cpdr_gl *r, const cpdr_layer_key *k, uint8_t *px)
{
    gl_fns *gl = &r->gl;
    begin_frame(r, r->fbo_rs, 1);
    upload(r, 0, k->flat, (size_t)k->nflat * sizeof *k->flat);
    draw_flat(r, 0, k->nflat);
    upload(r, 1, k->text, (size_t)k->ntext * sizeof *k->text);
    draw_text(r, 0, k->ntext);
    gl->BindFramebuffer(GL_READ_FRAMEBUFFER, r->fbo_rs);
    gl->ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl->PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl->ReadPixels(0, 0, r->w, r->h, GL_RGBA, GL_UNSIGNED_BYTE, px);
}

static void scissor(cpdr_gl *r, const cpdr_layer_rect *q)
{
    /* pixel row y is GL row y (render_gl.c's header) */
    r->gl.Scissor(q->x0, q->y0, q->x1 - q->x0, q->y1 - q->y0);
}

/* Each dirty rectangle drawn again from the clear (of the whole target, before), under
 * the scissor, with everything that reaches it in the batch's order (render_layer.h), and
 * read back into its place. The rectangles do not overlap, nor do their groups
 * (render_layer.c), so the passes go over all of them in turn (the flat parts under the
 * bobs, per group; each bob, per rectangle; the flat parts over them and the text, per
 * group) and every pixel of a rectangle still gets the primitives that reach it once, in
 * the batch's order: a bob's program and uniforms are set once for all its bands (the
 * inset is in about 12), and a flat pass is one draw call per group. A pixel in
 * two rectangles, or groups, would be drawn twice. */
static void draw_rects(cpdr_gl *r, const cpdr_batch *b, const cpdr_layer *c, uint8_t *rgba)
{
    gl_fns *gl = &r->gl;
    upload(r, 0, c->sub_flat, (size_t)c->nsub_flat * sizeof *c->sub_flat);
    upload(r, 1, c->sub_text, (size_t)c->nsub_text * sizeof *c->sub_text);
    upload(r, 2, b->bob, (size_t)(6 * b->nbob) * sizeof *b->bob);
    gl->Enable(GL_SCISSOR_TEST);
    for (int k = 0; k < c->ngroup; k++)
        if (c->group[k].under1 > c->group[k].under0) {
            scissor(r, &c->group[k]);
            draw_flat(r, c->group[k].under0, c->group[k].under1 - c->group[k].under0);
        }
    gl->BindVertexArray(r->vao[2]);
    for (int i = 0; i < b->nbob; i++) {
        int set = 0;
        for (int k = 0; k < c->nrect; k++)
            if (c->rect[k].bobs & (1u << i)) {
                if (!set)
                    bob_state(r, &b->bob_draw[i], bob_program(r, &b->bob_draw[i]));
                set = 1;
                scissor(r, &c->rect[k]);
                gl->DrawArrays(GL_TRIANGLES, 6 * b->bob_draw[i].quad, 6);
            }
    }
    for (int k = 0; k < c->ngroup; k++)
        if (c->group[k].over1 > c->group[k].over0) {
            scissor(r, &c->group[k]);
            draw_flat(r, c->group[k].over0, c->group[k].over1 - c->group[k].over0);
        }
    for (int k = 0; k < c->ngroup; k++)
        if (c->group[k].text1 > c->group[k].text0) {
            scissor(r, &c->group[k]);
            draw_text(r, c->group[k].text0, c->group[k].text1 - c->group[k].text0);
        }
    gl->Disable(GL_SCISSOR_TEST);
    gl->BindVertexArray(0);
    gl->UseProgram(0);
    gl->Disable(GL_BLEND);
    gl->BindFramebuffer(GL_READ_FRAMEBUFFER, r->fbo_rs);
    gl->ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl->PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl->PixelStorei(GL_PACK_ROW_LENGTH, r->w);
    for (int k = 0; k < c->nrect; k++) {
        const cpdr_layer_rect *q = &c->rect[k];
        gl->PixelStorei(GL_PACK_SKIP_PIXELS, q->x0);
        gl->PixelStorei(GL_PACK_SKIP_ROWS, q->y0);
        gl->ReadPixels(q->x0, q->y0, q->x1 - q->x0, q->y1 - q->y0, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
    }
    gl->PixelStorei(GL_PACK_ROW_LENGTH, 0);
    gl->PixelStorei(GL_PACK_SKIP_PIXELS, 0);
    gl->PixelStorei(GL_PACK_SKIP_ROWS, 0);
}

cpd_status cpdr_gl_draw_layered(cpdr_gl *r, const cpdr_batch *b, const cpd_scene *s, cpdr_layer *c,
                                cpdr_layer_mode mode, int slot, uint8_t *rgba)
{
    if (r->samples || slot < 0 || slot >= CPDR_LAYER_SLOTS || mode == CPDR_LAYER_WHOLE)
        return cpdr_gl_draw(r, b, s, rgba);
    cpd_status st = begin_draw(r, b, s);
    if (st.code)
        return st;
    cpdr_layer_slot *ls = &c->slot[slot];
    if (mode == CPDR_LAYER_BUILD) {
        draw_layer(r, &ls->key, ls->px);
        if ((st = gl_check(r, "drawing the static layer")).code) {
            ls->valid = 0;
            return st;
        }
    }
    /* one clear of the whole target: llvmpipe clears a scissored rectangle by drawing a
     * quad (about 0.1 M instructions a call and 30 per pixel), the whole target by filling
     * its tiles; the rectangles' pixels start from the same clear colour either way */
    begin_frame(r, r->fbo_rs, 1);
    memcpy(rgba, ls->px, (size_t)r->w * r->h * 4);
    draw_rects(r, b, c, rgba);
    return gl_check(r, "drawing the frame's dirty rectangles");
}

void cpdr_gl_destroy(cpdr_gl *r)
{
    if (!r)
        return;
    if (r->ctx && r->gl_loaded && cpdr_glctx_make_current(r->ctx).code == CPD_OK) {
        /* names never generated are 0, which GL ignores */
        gl_fns *gl = &r->gl;
        gl->DeleteProgram(r->prog_flat);
        gl->DeleteProgram(r->prog_text);
        for (int i = 0; i < BOB_NPROG; i++)
            gl->DeleteProgram(r->prog_bob[i]);
        gl->DeleteBuffers(3, r->vbo);
        gl->DeleteVertexArrays(3, r->vao);
        gl->DeleteTextures(2, r->tex_cmap);
        gl->DeleteTextures(1, &r->tex_atlas);
        gl->DeleteTextures(CPDR_N_FIELD_TEX, r->tex_field);
        const GLuint fb[2] = { r->fbo_ms, r->fbo_rs };
        const GLuint rb[4] = { r->rb_color_ms, r->rb_depth_ms, r->rb_color_rs, r->rb_depth_rs };
        gl->DeleteFramebuffers(2, fb);
        gl->DeleteRenderbuffers(4, rb);
    }
    free(r->cells);
    free(r);
}
