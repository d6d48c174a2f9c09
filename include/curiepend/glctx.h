/* OpenGL contexts for the renderer. The program creates one (OSMesa, EGL surfaceless,
 * or the recording "dummy" backend that draws nothing) and passes it to cpdr_create:
 * the renderer never makes a context itself and never reads the environment (as
 * sokol_gfx: "does NOT create the 3D-API context"). No GL header here. */
#ifndef CURIEPEND_GLCTX_H
#define CURIEPEND_GLCTX_H

#include "curiepend/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { CPDR_GLCTX_OSMESA = 1, CPDR_GLCTX_EGL = 2, CPDR_GLCTX_DUMMY = 3 } cpdr_glctx_kind;

typedef struct cpdr_glctx cpdr_glctx;

/* "osmesa", "egl" or "dummy" -> kind; NULL or "" = osmesa. The message names `what`
 * (e.g. "CURIEPEND_GL_BACKEND") and the allowed values. CPD_ERR_INPUT when unknown. */
cpd_status cpdr_glctx_kind_parse(const char *name, const char *what, cpdr_glctx_kind *out);

/* 1 if this build has the backend. */
int cpdr_glctx_available(cpdr_glctx_kind kind);

/* Create a context of `kind` for frames of this size and make it current. */
cpd_status cpdr_glctx_create(cpdr_glctx_kind kind, int width_px, int height_px, cpdr_glctx **out);
cpd_status cpdr_glctx_make_current(cpdr_glctx *c);
const char *cpdr_glctx_name(const cpdr_glctx *c);
void cpdr_glctx_destroy(cpdr_glctx *c);

#ifdef __cplusplus
}
#endif
#endif
