/* placeholder: glctx_osmesa */
typedef int cpd_placeholder_glctx_osmesa;
