#version 330 core
// one screen-aligned quad around the bob; a_local = (world - bob centre) / R, y up
layout(location = 0) in vec2 a_pos_px;
layout(location = 1) in vec2 a_local;
uniform vec2 u_viewport_px;
out vec2 v_local;
void main()
{
    v_local = a_local;
    gl_Position = vec4(a_pos_px / u_viewport_px * 2.0 - 1.0, 0.0, 1.0);
}
