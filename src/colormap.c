/* placeholder: colormap */
typedef int cpd_placeholder_colormap;
