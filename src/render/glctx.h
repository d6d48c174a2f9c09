/* The backend table behind curiepend/glctx.h (private). A backend gives a current
 * OpenGL >= 3.3 core context with no usable default framebuffer; the renderer draws
 * into its own FBOs. One file per backend: glctx_osmesa.c (the only file that includes
 * <GL/osmesa.h>), glctx_egl.c (EGL_MESA_platform_surfaceless) and glctx_dummy.c (the
 * recording backend). No GL headers here. */
#ifndef CURIEPEND_GLCTX_BACKEND_H
#define CURIEPEND_GLCTX_BACKEND_H

#include "curiepend/glctx.h"
#include "curiepend/status.h"

typedef void (*cpd_glproc)(void);

/* One backend: a const table of functions (docs/style.md habit 7). `impl` is the backend's own state. */
typedef struct cpdr_glctx_backend {
    const char *name; /* "osmesa", "egl", "dummy" */
    cpd_status (*create)(int width_px, int height_px, void **impl);
    cpd_status (*make_current)(void *impl);
    cpd_glproc (*get_proc_address)(void *impl, const char *name);
    void (*destroy)(void *impl);
} cpdr_glctx_backend;

/* The backend for `kind`, or NULL when this build lacks it. */
const cpdr_glctx_backend *cpdr_glctx_backend_get(cpdr_glctx_kind kind);

cpd_glproc cpdr_glctx_get_proc(const cpdr_glctx *c, const char *name);
/* the backend's own state (the dummy's recording) */
void *cpdr_glctx_impl(const cpdr_glctx *c);

/* backend tables, defined in glctx_osmesa.c / glctx_egl.c / glctx_dummy.c */
extern const cpdr_glctx_backend cpdr_glctx_osmesa_backend;
extern const cpdr_glctx_backend cpdr_glctx_egl_backend;
extern const cpdr_glctx_backend cpdr_glctx_dummy_backend;

#endif
