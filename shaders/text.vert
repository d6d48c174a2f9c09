#version 330 core
// glyph quads in pixel coordinates (y down, see flat.vert) with atlas coordinates
layout(location = 0) in vec2 a_pos_px;
layout(location = 1) in vec2 a_uv;
layout(location = 2) in vec4 a_color;
uniform vec2 u_viewport_px;
out vec2 v_uv;
out vec4 v_color;
void main()
{
    v_uv = a_uv;
    v_color = a_color;
    gl_Position = vec4(a_pos_px / u_viewport_px * 2.0 - 1.0, 0.0, 1.0);
}
