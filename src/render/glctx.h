/* The narrow GL context seam (STYLE.md habit 3: the renderer never creates a context
 * itself). A backend gives a current OpenGL >= 3.3 core context with no usable default
 * framebuffer; the renderer draws into its own FBOs. One file per backend:
 * glctx_osmesa.c (the only file that includes <GL/osmesa.h>) and glctx_egl.c
 * (EGL_MESA_platform_surfaceless). No GL headers here. */
#ifndef CURIEPEND_GLCTX_H
#define CURIEPEND_GLCTX_H

#include "curiepend/status.h"

typedef enum { CPD_GLCTX_OSMESA = 1, CPD_GLCTX_EGL = 2 } cpd_glctx_kind;

typedef void (*cpd_glproc)(void);

/* One backend: a const table of functions (STYLE.md habit 7). `impl` is the backend's own state. */
typedef struct cpd_glctx_backend {
    const char *name; /* "osmesa", "egl" */
    cpd_status (*create)(int width_px, int height_px, void **impl);
    cpd_status (*make_current)(void *impl);
    cpd_glproc (*get_proc_address)(const char *name);
    void (*destroy)(void *impl);
} cpd_glctx_backend;

typedef struct cpd_glctx cpd_glctx;

/* The backend for `kind`, or NULL when this build lacks it. */
const cpd_glctx_backend *cpd_glctx_backend_get(cpd_glctx_kind kind);

/* Create a context of `kind` and make it current. */
cpd_status cpd_glctx_create(cpd_glctx_kind kind, int width_px, int height_px, cpd_glctx **out);
cpd_status cpd_glctx_make_current(cpd_glctx *c);
cpd_glproc cpd_glctx_get_proc(const cpd_glctx *c, const char *name);
const char *cpd_glctx_name(const cpd_glctx *c);
void cpd_glctx_destroy(cpd_glctx *c);

/* backend tables, defined in glctx_osmesa.c / glctx_egl.c */
extern const cpd_glctx_backend cpd_glctx_osmesa_backend;
extern const cpd_glctx_backend cpd_glctx_egl_backend;

#endif
