/* placeholder: render_text */
typedef int cpd_placeholder_render_text;
