/* The narrow GL context seam (docs/style.md habit 3: the renderer never creates a context
 * itself). A backend gives a current OpenGL >= 3.3 core context with no usable default
 * framebuffer; the renderer draws into its own FBOs. One file per backend:
 * glctx_osmesa.c (the only file that includes <GL/osmesa.h>) and glctx_egl.c
 * (EGL_MESA_platform_surfaceless). No GL headers here. */
#ifndef CURIEPEND_GLCTX_H
#define CURIEPEND_GLCTX_H

#include "curiepend/status.h"

typedef enum { CPD_GLCTX_OSMESA = 1, CPD_GLCTX_EGL = 2 } cpdr_glctx_kind;

typedef void (*cpd_glproc)(void);

/* One backend: a const table of functions (docs/style.md habit 7). `impl` is the backend's own state. */
typedef struct cpdr_glctx_backend {
    const char *name; /* "osmesa", "egl" */
    cpd_status (*create)(int width_px, int height_px, void **impl);
    cpd_status (*make_current)(void *impl);
    cpd_glproc (*get_proc_address)(const char *name);
    void (*destroy)(void *impl);
} cpdr_glctx_backend;

typedef struct cpdr_glctx cpdr_glctx;

/* The backend for `kind`, or NULL when this build lacks it. */
const cpdr_glctx_backend *cpdr_glctx_backend_get(cpdr_glctx_kind kind);

/* Create a context of `kind` and make it current. */
cpd_status cpdr_glctx_create(cpdr_glctx_kind kind, int width_px, int height_px, cpdr_glctx **out);
cpd_status cpdr_glctx_make_current(cpdr_glctx *c);
cpd_glproc cpdr_glctx_get_proc(const cpdr_glctx *c, const char *name);
const char *cpdr_glctx_name(const cpdr_glctx *c);
void cpdr_glctx_destroy(cpdr_glctx *c);

/* backend tables, defined in glctx_osmesa.c / glctx_egl.c */
extern const cpdr_glctx_backend cpdr_glctx_osmesa_backend;
extern const cpdr_glctx_backend cpdr_glctx_egl_backend;

#endif
