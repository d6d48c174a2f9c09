/* placeholder: glctx_egl */
typedef int cpd_placeholder_glctx_egl;
