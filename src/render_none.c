/* placeholder: render_none */
typedef int cpd_placeholder_render_none;
