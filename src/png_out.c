/* placeholder: png_out */
typedef int cpd_placeholder_png_out;
