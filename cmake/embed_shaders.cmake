# embed shaders placeholder
file(WRITE ${OUT} "const char *cpd_placeholder_shader = \"\";\n")
