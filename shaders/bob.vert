#version 330 core
// one screen-aligned quad around the bob; a_local = (world - bob centre) / R, y up
layout(location = 0) in vec2 a_pos_px;
layout(location = 1) in vec2 a_local;
uniform vec2 u_viewport_px;
uniform float u_theta_rad;
out vec2 v_local;
// cos and sin of theta, the same for every fragment: computed here, per vertex, as
// llvmpipe does not hoist them out of the fragment shader (the same code on the same
// float gives the same bits; the frames are byte for byte those of the fragment's own)
flat out vec2 v_cos_sin;
void main()
{
    v_local = a_local;
    v_cos_sin = vec2(cos(u_theta_rad), sin(u_theta_rad));
    gl_Position = vec4(a_pos_px / u_viewport_px * 2.0 - 1.0, 0.0, 1.0);
}
