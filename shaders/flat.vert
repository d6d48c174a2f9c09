#version 330 core
// flat-coloured 2-D geometry in pixel coordinates (x right, y DOWN from the top row);
// pixel row 0 goes to NDC y = -1, i.e. GL row 0, so glReadPixels yields the top row first
layout(location = 0) in vec2 a_pos_px;
layout(location = 1) in vec4 a_color;
uniform vec2 u_viewport_px;
out vec4 v_color;
void main()
{
    v_color = a_color;
    gl_Position = vec4(a_pos_px / u_viewport_px * 2.0 - 1.0, 0.0, 1.0);
}
