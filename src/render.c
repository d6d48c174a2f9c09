/* placeholder: render */
typedef int cpd_placeholder_render;
