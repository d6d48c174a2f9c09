/* placeholder: glctx */
typedef int cpd_placeholder_glctx;
