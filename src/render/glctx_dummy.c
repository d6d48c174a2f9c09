/* The recording dummy GL backend (glctx_dummy.h): every entry point the renderer loads
 * is a stub here; names are handed out by a counter, status queries say "complete" /
 * "compiled", draw calls and uploads are counted. Like a real GL, the calls reach the
 * context current on the calling thread (a thread-local pointer, set by make_current). */
#include "glctx_dummy.h"

#include <GL/glcorearb.h>
#include <stdlib.h>
#include <string.h>

#include "glctx.h"

typedef struct dummy_ctx {
    cpdr_dummy_log log;
    GLuint next;         /* the next object name */
    GLuint program, vao; /* bound now */
} dummy_ctx;

static _Thread_local dummy_ctx *cur;

static GLuint next_name(void)
{
    return cur ? ++cur->next : 1;
}

static const GLubyte *d_GetString(GLenum name)
{
    return (const GLubyte *)(name == GL_RENDERER ? "dummy (records, draws nothing)" : "3.3 (dummy)");
}

static GLenum d_GetError(void)
{
    return GL_NO_ERROR;
}

static void d_GetIntegerv(GLenum pname, GLint *data)
{
    /* GL_MAX_TEXTURE_SIZE: llvmpipe's */
    *data = pname == GL_MAJOR_VERSION      ? 3
            : pname == GL_MINOR_VERSION    ? 3
            : pname == GL_MAX_SAMPLES      ? 4
            : pname == GL_MAX_TEXTURE_SIZE ? 16384
                                           : 0;
}

static void d_Viewport(GLint x, GLint y, GLsizei width, GLsizei height)
{
    (void)x;
    (void)y;
    (void)width;
    (void)height;
}

static void d_ClearColor(GLfloat red, GLfloat green, GLfloat blue, GLfloat alpha)
{
    (void)red;
    (void)green;
    (void)blue;
    (void)alpha;
}

static void d_Scissor(GLint x, GLint y, GLsizei width, GLsizei height)
{
    (void)x;
    (void)y;
    (void)width;
    (void)height;
}

static void d_Clear(GLbitfield mask)
{
    (void)mask;
}

static void d_Enable(GLenum cap)
{
    (void)cap;
}

static void d_Disable(GLenum cap)
{
    (void)cap;
}

static void d_BlendFuncSeparate(GLenum sfactorRGB, GLenum dfactorRGB, GLenum sfactorAlpha,
                                GLenum dfactorAlpha)
{
    (void)sfactorRGB;
    (void)dfactorRGB;
    (void)sfactorAlpha;
    (void)dfactorAlpha;
}

static void d_PixelStorei(GLenum pname, GLint param)
{
    (void)pname;
    (void)param;
}

static void d_ReadPixels(GLint x, GLint y, GLsizei width, GLsizei height, GLenum format, GLenum type,
                         void *pixels)
{
    (void)x;
    (void)y;
    (void)format;
    (void)type;
    memset(pixels, 0, (size_t)width * (size_t)height * 4);
    if (cur)
        cur->log.read_pixels++;
}

static void d_ReadBuffer(GLenum src)
{
    (void)src;
}

static void d_Finish(void)
{
}

static void d_GenFramebuffers(GLsizei n, GLuint *framebuffers)
{
    for (GLsizei i = 0; i < n; i++)
        framebuffers[i] = next_name();
}

static void d_DeleteFramebuffers(GLsizei n, const GLuint *framebuffers)
{
    (void)n;
    (void)framebuffers;
}

static void d_BindFramebuffer(GLenum target, GLuint framebuffer)
{
    (void)target;
    (void)framebuffer;
}

static void d_FramebufferRenderbuffer(GLenum target, GLenum attachment, GLenum renderbuffertarget,
                                      GLuint renderbuffer)
{
    (void)target;
    (void)attachment;
    (void)renderbuffertarget;
    (void)renderbuffer;
}

static GLenum d_CheckFramebufferStatus(GLenum target)
{
    (void)target;
    return GL_FRAMEBUFFER_COMPLETE;
}

static void d_BlitFramebuffer(GLint srcX0, GLint srcY0, GLint srcX1, GLint srcY1, GLint dstX0, GLint dstY0,
                              GLint dstX1, GLint dstY1, GLbitfield mask, GLenum filter)
{
    (void)srcX0;
    (void)srcY0;
    (void)srcX1;
    (void)srcY1;
    (void)dstX0;
    (void)dstY0;
    (void)dstX1;
    (void)dstY1;
    (void)mask;
    (void)filter;
}

static void d_GenRenderbuffers(GLsizei n, GLuint *renderbuffers)
{
    for (GLsizei i = 0; i < n; i++)
        renderbuffers[i] = next_name();
}

static void d_DeleteRenderbuffers(GLsizei n, const GLuint *renderbuffers)
{
    (void)n;
    (void)renderbuffers;
}

static void d_BindRenderbuffer(GLenum target, GLuint renderbuffer)
{
    (void)target;
    (void)renderbuffer;
}

static void d_RenderbufferStorage(GLenum target, GLenum internalformat, GLsizei width, GLsizei height)
{
    (void)target;
    (void)internalformat;
    (void)width;
    (void)height;
}

static void d_RenderbufferStorageMultisample(GLenum target, GLsizei samples, GLenum internalformat,
                                             GLsizei width, GLsizei height)
{
    (void)target;
    (void)samples;
    (void)internalformat;
    (void)width;
    (void)height;
}

static void d_GenTextures(GLsizei n, GLuint *textures)
{
    for (GLsizei i = 0; i < n; i++)
        textures[i] = next_name();
}

static void d_DeleteTextures(GLsizei n, const GLuint *textures)
{
    (void)n;
    (void)textures;
}

static void d_BindTexture(GLenum target, GLuint texture)
{
    (void)target;
    (void)texture;
}

static void d_ActiveTexture(GLenum texture)
{
    (void)texture;
}

static void d_TexImage2D(GLenum target, GLint level, GLint internalformat, GLsizei width, GLsizei height,
                         GLint border, GLenum format, GLenum type, const void *pixels)
{
    (void)target;
    (void)level;
    (void)internalformat;
    (void)width;
    (void)height;
    (void)border;
    (void)format;
    (void)pixels;
    if (cur && type == GL_FLOAT)
        cur->log.field_uploads++;
}

static void d_TexSubImage2D(GLenum target, GLint level, GLint xoffset, GLint yoffset, GLsizei width,
                            GLsizei height, GLenum format, GLenum type, const void *pixels)
{
    (void)target;
    (void)level;
    (void)xoffset;
    (void)yoffset;
    (void)width;
    (void)height;
    (void)format;
    (void)pixels;
    if (cur && type == GL_FLOAT)
        cur->log.field_uploads++;
}

static void d_TexParameteri(GLenum target, GLenum pname, GLint param)
{
    (void)target;
    (void)pname;
    (void)param;
}

static GLuint d_CreateShader(GLenum type)
{
    (void)type;
    return next_name();
}

static void d_ShaderSource(GLuint shader, GLsizei count, const GLchar *const *string, const GLint *length)
{
    (void)shader;
    (void)count;
    (void)string;
    (void)length;
}

static void d_CompileShader(GLuint shader)
{
    (void)shader;
    if (cur)
        cur->log.shaders++;
}

static void d_GetShaderiv(GLuint shader, GLenum pname, GLint *params)
{
    (void)shader;
    *params = pname == GL_COMPILE_STATUS ? GL_TRUE : 0;
}

static void d_GetShaderInfoLog(GLuint shader, GLsizei bufSize, GLsizei *length, GLchar *infoLog)
{
    (void)shader;
    (void)bufSize;
    (void)length;
    (void)infoLog;
}

static void d_DeleteShader(GLuint shader)
{
    (void)shader;
}

static GLuint d_CreateProgram(void)
{
    return next_name();
}

static void d_AttachShader(GLuint program, GLuint shader)
{
    (void)program;
    (void)shader;
}

static void d_LinkProgram(GLuint program)
{
    (void)program;
}

static void d_GetProgramiv(GLuint program, GLenum pname, GLint *params)
{
    (void)program;
    *params = pname == GL_LINK_STATUS ? GL_TRUE : 0;
}

static void d_GetProgramInfoLog(GLuint program, GLsizei bufSize, GLsizei *length, GLchar *infoLog)
{
    (void)program;
    (void)bufSize;
    (void)length;
    (void)infoLog;
}

static void d_DeleteProgram(GLuint program)
{
    (void)program;
}

static void d_UseProgram(GLuint program)
{
    if (cur)
        cur->program = program;
}

static GLint d_GetUniformLocation(GLuint program, const GLchar *name)
{
    (void)program;
    (void)name;
    return (GLint)next_name();
}

static void d_Uniform1i(GLint location, GLint v0)
{
    (void)location;
    (void)v0;
}

static void d_Uniform1f(GLint location, GLfloat v0)
{
    (void)location;
    (void)v0;
}

static void d_Uniform2f(GLint location, GLfloat v0, GLfloat v1)
{
    (void)location;
    (void)v0;
    (void)v1;
}

static void d_GenVertexArrays(GLsizei n, GLuint *arrays)
{
    for (GLsizei i = 0; i < n; i++)
        arrays[i] = next_name();
}

static void d_DeleteVertexArrays(GLsizei n, const GLuint *arrays)
{
    (void)n;
    (void)arrays;
}

static void d_BindVertexArray(GLuint array)
{
    if (cur)
        cur->vao = array;
}

static void d_GenBuffers(GLsizei n, GLuint *buffers)
{
    for (GLsizei i = 0; i < n; i++)
        buffers[i] = next_name();
}

static void d_DeleteBuffers(GLsizei n, const GLuint *buffers)
{
    (void)n;
    (void)buffers;
}

static void d_BindBuffer(GLenum target, GLuint buffer)
{
    (void)target;
    (void)buffer;
}

static void d_BufferData(GLenum target, GLsizeiptr size, const void *data, GLenum usage)
{
    (void)target;
    (void)size;
    (void)data;
    (void)usage;
}

static void d_BufferSubData(GLenum target, GLintptr offset, GLsizeiptr size, const void *data)
{
    (void)target;
    (void)offset;
    (void)data;
    if (cur)
        cur->log.buffer_bytes += (long)size;
}

static void d_Uniform3f(GLint location, GLfloat v0, GLfloat v1, GLfloat v2)
{
    (void)location;
    (void)v0;
    (void)v1;
    (void)v2;
}

static void d_Uniform1fv(GLint location, GLsizei count, const GLfloat *value)
{
    (void)location;
    (void)count;
    (void)value;
}

static void d_Uniform3fv(GLint location, GLsizei count, const GLfloat *value)
{
    (void)location;
    (void)count;
    (void)value;
}

static void d_VertexAttribPointer(GLuint index, GLint size, GLenum type, GLboolean normalized, GLsizei stride,
                                  const void *pointer)
{
    (void)index;
    (void)size;
    (void)type;
    (void)normalized;
    (void)stride;
    (void)pointer;
}

static void d_EnableVertexAttribArray(GLuint index)
{
    (void)index;
}

static void d_DrawArrays(GLenum mode, GLint first, GLsizei count)
{
    (void)mode;
    if (!cur)
        return;
    cpdr_dummy_log *l = &cur->log;
    l->draw_calls++;
    l->vertices += count;
    if (l->ndraws < CPDR_DUMMY_DRAWS_MAX)
        l->draws[l->ndraws++] = (cpdr_dummy_draw){ cur->program, cur->vao, first, count };
}

static const struct {
    const char *name;
    cpd_glproc fn;
} dummy_fns[] = {
    { "glGetString", (cpd_glproc)d_GetString },
    { "glGetError", (cpd_glproc)d_GetError },
    { "glGetIntegerv", (cpd_glproc)d_GetIntegerv },
    { "glViewport", (cpd_glproc)d_Viewport },
    { "glClearColor", (cpd_glproc)d_ClearColor },
    { "glClear", (cpd_glproc)d_Clear },
    { "glScissor", (cpd_glproc)d_Scissor },
    { "glEnable", (cpd_glproc)d_Enable },
    { "glDisable", (cpd_glproc)d_Disable },
    { "glBlendFuncSeparate", (cpd_glproc)d_BlendFuncSeparate },
    { "glPixelStorei", (cpd_glproc)d_PixelStorei },
    { "glReadPixels", (cpd_glproc)d_ReadPixels },
    { "glReadBuffer", (cpd_glproc)d_ReadBuffer },
    { "glFinish", (cpd_glproc)d_Finish },
    { "glGenFramebuffers", (cpd_glproc)d_GenFramebuffers },
    { "glDeleteFramebuffers", (cpd_glproc)d_DeleteFramebuffers },
    { "glBindFramebuffer", (cpd_glproc)d_BindFramebuffer },
    { "glFramebufferRenderbuffer", (cpd_glproc)d_FramebufferRenderbuffer },
    { "glCheckFramebufferStatus", (cpd_glproc)d_CheckFramebufferStatus },
    { "glBlitFramebuffer", (cpd_glproc)d_BlitFramebuffer },
    { "glGenRenderbuffers", (cpd_glproc)d_GenRenderbuffers },
    { "glDeleteRenderbuffers", (cpd_glproc)d_DeleteRenderbuffers },
    { "glBindRenderbuffer", (cpd_glproc)d_BindRenderbuffer },
    { "glRenderbufferStorage", (cpd_glproc)d_RenderbufferStorage },
    { "glRenderbufferStorageMultisample", (cpd_glproc)d_RenderbufferStorageMultisample },
    { "glGenTextures", (cpd_glproc)d_GenTextures },
    { "glDeleteTextures", (cpd_glproc)d_DeleteTextures },
    { "glBindTexture", (cpd_glproc)d_BindTexture },
    { "glActiveTexture", (cpd_glproc)d_ActiveTexture },
    { "glTexImage2D", (cpd_glproc)d_TexImage2D },
    { "glTexSubImage2D", (cpd_glproc)d_TexSubImage2D },
    { "glTexParameteri", (cpd_glproc)d_TexParameteri },
    { "glCreateShader", (cpd_glproc)d_CreateShader },
    { "glShaderSource", (cpd_glproc)d_ShaderSource },
    { "glCompileShader", (cpd_glproc)d_CompileShader },
    { "glGetShaderiv", (cpd_glproc)d_GetShaderiv },
    { "glGetShaderInfoLog", (cpd_glproc)d_GetShaderInfoLog },
    { "glDeleteShader", (cpd_glproc)d_DeleteShader },
    { "glCreateProgram", (cpd_glproc)d_CreateProgram },
    { "glAttachShader", (cpd_glproc)d_AttachShader },
    { "glLinkProgram", (cpd_glproc)d_LinkProgram },
    { "glGetProgramiv", (cpd_glproc)d_GetProgramiv },
    { "glGetProgramInfoLog", (cpd_glproc)d_GetProgramInfoLog },
    { "glDeleteProgram", (cpd_glproc)d_DeleteProgram },
    { "glUseProgram", (cpd_glproc)d_UseProgram },
    { "glGetUniformLocation", (cpd_glproc)d_GetUniformLocation },
    { "glUniform1i", (cpd_glproc)d_Uniform1i },
    { "glUniform1f", (cpd_glproc)d_Uniform1f },
    { "glUniform2f", (cpd_glproc)d_Uniform2f },
    { "glUniform3f", (cpd_glproc)d_Uniform3f },
    { "glUniform1fv", (cpd_glproc)d_Uniform1fv },
    { "glUniform3fv", (cpd_glproc)d_Uniform3fv },
    { "glGenVertexArrays", (cpd_glproc)d_GenVertexArrays },
    { "glDeleteVertexArrays", (cpd_glproc)d_DeleteVertexArrays },
    { "glBindVertexArray", (cpd_glproc)d_BindVertexArray },
    { "glGenBuffers", (cpd_glproc)d_GenBuffers },
    { "glDeleteBuffers", (cpd_glproc)d_DeleteBuffers },
    { "glBindBuffer", (cpd_glproc)d_BindBuffer },
    { "glBufferData", (cpd_glproc)d_BufferData },
    { "glBufferSubData", (cpd_glproc)d_BufferSubData },
    { "glVertexAttribPointer", (cpd_glproc)d_VertexAttribPointer },
    { "glEnableVertexAttribArray", (cpd_glproc)d_EnableVertexAttribArray },
    { "glDrawArrays", (cpd_glproc)d_DrawArrays },
};

static cpd_status dummy_make_current(void *impl)
{
    cur = impl;
    return cpd_ok();
}

static cpd_status dummy_create(int width_px, int height_px, void **impl)
{
    (void)width_px;
    (void)height_px;
    dummy_ctx *d = calloc(1, sizeof *d);
    if (!d)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory (dummy GL context)");
    *impl = d;
    return dummy_make_current(d);
}

static cpd_glproc dummy_get_proc(void *impl, const char *name)
{
    (void)impl;
    for (size_t i = 0; i < sizeof dummy_fns / sizeof dummy_fns[0]; i++)
        if (strcmp(dummy_fns[i].name, name) == 0)
            return dummy_fns[i].fn;
    return NULL;
}

static void dummy_destroy(void *impl)
{
    if (cur == impl)
        cur = NULL;
    free(impl);
}

const cpdr_glctx_backend cpdr_glctx_dummy_backend = {
    .name = "dummy",
    .create = dummy_create,
    .make_current = dummy_make_current,
    .get_proc_address = dummy_get_proc,
    .destroy = dummy_destroy,
};

const cpdr_dummy_log *cpdr_glctx_dummy_log(const cpdr_glctx *c)
{
    if (!c || strcmp(cpdr_glctx_name(c), "dummy") != 0)
        return NULL;
    return &((const dummy_ctx *)cpdr_glctx_impl(c))->log;
}

void cpdr_glctx_dummy_reset(cpdr_glctx *c)
{
    if (c && strcmp(cpdr_glctx_name(c), "dummy") == 0)
        memset(&((dummy_ctx *)cpdr_glctx_impl(c))->log, 0, sizeof(cpdr_dummy_log));
}
