/* EGL context backend: EGL_MESA_platform_surfaceless (no window system, no surface),
 * desktop OpenGL 3.3 core context made current with EGL_NO_SURFACE
 * (EGL_KHR_surfaceless_context); the renderer draws into its own FBOs. */
#include "glctx.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <stdlib.h>
#include <string.h>

typedef struct egl_ctx {
    EGLDisplay dpy;
    EGLContext ctx;
} egl_ctx;

static int has_ext(const char *list, const char *ext)
{
    if (!list)
        return 0;
    const size_t n = strlen(ext);
    for (const char *p = list; (p = strstr(p, ext)) != NULL; p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0'))
            return 1;
    return 0;
}

static cpd_status egl_make_current(void *impl)
{
    egl_ctx *e = impl;
    if (!eglMakeCurrent(e->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, e->ctx))
        return cpd_error(CPD_ERR_RUNTIME, "eglMakeCurrent (surfaceless) failed: EGL error 0x%x",
                         (unsigned)eglGetError());
    return cpd_ok();
}

static void egl_destroy(void *impl)
{
    egl_ctx *e = impl;
    if (!e)
        return;
    if (e->dpy != EGL_NO_DISPLAY) {
        eglMakeCurrent(e->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (e->ctx != EGL_NO_CONTEXT)
            eglDestroyContext(e->dpy, e->ctx);
        /* no eglTerminate: the surfaceless display is one per process, shared by every
         * renderer, and terminating it would destroy the other renderers' contexts */
    }
    free(e);
}

static cpd_status egl_fail(egl_ctx *e, const char *what)
{
    const unsigned err = (unsigned)eglGetError();
    egl_destroy(e);
    return cpd_error(CPD_ERR_RUNTIME, "EGL surfaceless: %s (EGL error 0x%x)", what, err);
}

static cpd_status egl_create(int width_px, int height_px, void **impl)
{
    (void)width_px;
    (void)height_px;
    *impl = NULL;
    const char *client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!has_ext(client_ext, "EGL_MESA_platform_surfaceless"))
        return cpd_error(CPD_ERR_RUNTIME, "EGL surfaceless: EGL_MESA_platform_surfaceless is not supported");
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display =
        (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    if (!get_platform_display)
        return cpd_error(CPD_ERR_RUNTIME, "EGL surfaceless: no eglGetPlatformDisplayEXT");

    egl_ctx *e = calloc(1, sizeof *e);
    if (!e)
        return cpd_error(CPD_ERR_RUNTIME, "out of memory (EGL context)");
    e->dpy = EGL_NO_DISPLAY;
    e->ctx = EGL_NO_CONTEXT;
    e->dpy = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    if (e->dpy == EGL_NO_DISPLAY)
        return egl_fail(e, "eglGetPlatformDisplayEXT returned no display");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(e->dpy, &major, &minor)) {
        e->dpy = EGL_NO_DISPLAY;
        return egl_fail(e, "eglInitialize failed");
    }
    if (!has_ext(eglQueryString(e->dpy, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context"))
        return egl_fail(e, "EGL_KHR_surfaceless_context is not supported");
    if (!eglBindAPI(EGL_OPENGL_API))
        return egl_fail(e, "eglBindAPI(EGL_OPENGL_API) failed");

    const EGLint cfg_attribs[] = { EGL_SURFACE_TYPE,
                                   EGL_PBUFFER_BIT,
                                   EGL_RENDERABLE_TYPE,
                                   EGL_OPENGL_BIT,
                                   EGL_RED_SIZE,
                                   8,
                                   EGL_GREEN_SIZE,
                                   8,
                                   EGL_BLUE_SIZE,
                                   8,
                                   EGL_NONE };
    EGLConfig cfg = NULL;
    EGLint ncfg = 0;
    if (!eglChooseConfig(e->dpy, cfg_attribs, &cfg, 1, &ncfg) || ncfg < 1) {
        /* some surfaceless drivers expose configs without pbuffer support */
        const EGLint cfg2[] = { EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE };
        if (!eglChooseConfig(e->dpy, cfg2, &cfg, 1, &ncfg) || ncfg < 1)
            return egl_fail(e, "no EGL config with EGL_OPENGL_BIT");
    }
    const EGLint ctx_attribs[] = { EGL_CONTEXT_MAJOR_VERSION,
                                   3,
                                   EGL_CONTEXT_MINOR_VERSION,
                                   3,
                                   EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                   EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                   EGL_NONE };
    e->ctx = eglCreateContext(e->dpy, cfg, EGL_NO_CONTEXT, ctx_attribs);
    if (e->ctx == EGL_NO_CONTEXT)
        return egl_fail(e, "eglCreateContext (OpenGL 3.3 core) failed");
    cpd_status st = egl_make_current(e);
    if (st.code) {
        egl_destroy(e);
        return st;
    }
    *impl = e;
    return cpd_ok();
}

static cpd_glproc egl_get_proc(void *impl, const char *name)
{
    (void)impl;
    return (cpd_glproc)eglGetProcAddress(name);
}

const cpdr_glctx_backend cpdr_glctx_egl_backend = {
    .name = "egl",
    .create = egl_create,
    .make_current = egl_make_current,
    .get_proc_address = egl_get_proc,
    .destroy = egl_destroy,
};
