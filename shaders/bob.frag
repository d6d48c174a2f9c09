#version 330 core
// The bob as a ray-cast sphere impostor (u_mode 0: surface field over (gamma, phi))
// or as the slice through the plane of motion (u_mode 1: field over (r, phi)).
// The field is sampled per fragment from a float texture (columns = phi_k = 2 pi k / nphi,
// wrapping; rows = gamma_j = j pi / (n-1) or r_i = i R / (n-1)), linearly filtered, then
// mapped to the NEAREST of the 256 colour-map entries (the rule of src/colormap.c).
// The material frame is Rz(theta) (MODEL.md section 1): material = Rz(-theta) * global.
// Shading: colour * (0.75 + 0.25 n.v) with the view direction v = +z, plus a specular
// highlight from an upper-left light that is exactly zero where n = v, so the centre
// of the disc shows the colour map's colour unchanged. A light rim outlines the disc.
in vec2 v_local;
uniform int u_mode;
uniform float u_theta_rad;
uniform float u_radius_px;
uniform vec2 u_range;        // (lo, hi) of the colour bar
uniform vec2 u_grid;         // (nphi, rows)
uniform sampler2D u_field;   // R32F, width nphi, height rows
uniform sampler2D u_cmap;    // RGBA8 256 x 1
out vec4 o_color;

const float PI = 3.14159265358979;

vec3 cmap(float v)
{
    float u = (v - u_range.x) / (u_range.y - u_range.x);
    int idx = int(clamp(floor(u * 255.0 + 0.5), 0.0, 255.0));
    return texelFetch(u_cmap, ivec2(idx, 0), 0).rgb;
}

void main()
{
    float rr = length(v_local);
    // analytic coverage of the rim (one pixel wide), so the edge is smooth with or without MSAA
    float alpha = clamp((1.0 - rr) * u_radius_px + 0.5, 0.0, 1.0);
    if (alpha <= 0.0) discard;
    vec2 p = v_local / max(rr, 1.0);
    float c = cos(u_theta_rad), s = sin(u_theta_rad);
    vec3 col;
    if (u_mode == 0) {
        vec3 n = vec3(p, sqrt(max(1.0 - dot(p, p), 0.0)));
        vec3 m = vec3(c * n.x + s * n.y, -s * n.x + c * n.y, n.z);
        float gamma = acos(clamp(m.z, -1.0, 1.0));
        float phi = atan(m.y, m.x);
        vec2 st = vec2(phi / (2.0 * PI) + 0.5 / u_grid.x,
                       (gamma / PI * (u_grid.y - 1.0) + 0.5) / u_grid.y);
        vec3 base = cmap(texture(u_field, st).r);
        vec3 l = normalize(vec3(-0.45, 0.55, 0.70));
        vec3 h = normalize(l + vec3(0.0, 0.0, 1.0));
        float spec = 0.16 * smoothstep(0.985, 0.999, dot(n, h)); // small and dim: colours stay readable
        col = base * (0.75 + 0.25 * n.z) + vec3(spec);
    } else {
        vec2 m = vec2(c * p.x + s * p.y, -s * p.x + c * p.y);
        float r = min(length(m), 1.0);
        float phi = atan(m.y, m.x);
        vec2 st = vec2(phi / (2.0 * PI) + 0.5 / u_grid.x,
                       (r * (u_grid.y - 1.0) + 0.5) / u_grid.y);
        col = cmap(texture(u_field, st).r);
    }
    // a light rim in the outermost 1.5 px keeps a black (cold, inferno) bob visible on
    // the dark background; it never reaches the centre
    float rim = smoothstep(1.0 - 1.5 / u_radius_px, 1.0 - 0.5 / u_radius_px, rr);
    col = mix(col, vec3(0.62, 0.64, 0.70), 0.85 * rim);
    o_color = vec4(col, alpha);
}
