#version 330 core
// The bob as a ray-cast sphere impostor (u_mode 0: surface field over (gamma, phi))
// or as the slice through the plane of motion (u_mode 1: field over (r, phi)).
// The nodal field (columns = phi_k = 2 pi k / nphi, wrapping; rows = gamma_j = j pi / (n-1)
// or r_i = i R / (n-1)) is interpolated bilinearly per fragment from texelFetch in full
// float precision, across the phi seam (column nphi-1 to 0) and up to the pole/centre
// rows, then mapped to the NEAREST of the 256 colour-map entries (the rule of
// colormap.c); values below/above the range get the distinct under/over colours.
// The material frame is Rz(theta) (docs/model.md §1): material = Rz(-theta) * global.
// u_shade 1 (the small bob in the scene): hue-preserving shading colour * (0.75 + 0.25 n.v)
// and a light rim that keeps a black bob visible; u_shade 0 (the quantitative inset):
// no lighting at all, a point's colour is the map's colour of its value.
in vec2 v_local;
uniform int u_mode;
uniform int u_shade;
uniform float u_theta_rad;
uniform float u_radius_px;
uniform vec2 u_range;        // (lo, hi) of the colour bar
uniform vec2 u_grid;         // (nphi, rows)
uniform vec3 u_under;        // colour of values below lo
uniform vec3 u_over;         // colour of values above hi
uniform sampler2D u_field;   // R32F, width nphi, height rows
uniform sampler2D u_cmap;    // RGBA8 256 x 1
out vec4 o_color;

const float PI = 3.14159265358979;

vec3 cmap(float v)
{
    float u = (v - u_range.x) / (u_range.y - u_range.x);
    if (u < 0.0) return u_under;
    if (u > 1.0) return u_over;
    int idx = int(clamp(floor(u * 255.0 + 0.5), 0.0, 255.0));
    return texelFetch(u_cmap, ivec2(idx, 0), 0).rgb;
}

// bilinear in (column, row) grid coordinates: gx = phi / (2 pi) * nphi, gy = row
float field_at(float gx, float gy)
{
    int nphi = int(u_grid.x), rows = int(u_grid.y);
    float x0 = floor(gx);
    float fx = gx - x0;
    int k0 = int(mod(x0, u_grid.x)); // GLSL's % is undefined for negative operands
    if (k0 >= nphi) k0 -= nphi;
    int k1 = k0 + 1 == nphi ? 0 : k0 + 1;
    float y = clamp(gy, 0.0, float(rows - 1));
    float y0 = min(floor(y), float(rows - 2));
    float fy = y - y0;
    int j0 = int(y0), j1 = j0 + 1;
    float a = texelFetch(u_field, ivec2(k0, j0), 0).r, b = texelFetch(u_field, ivec2(k1, j0), 0).r;
    float c = texelFetch(u_field, ivec2(k0, j1), 0).r, d = texelFetch(u_field, ivec2(k1, j1), 0).r;
    return mix(mix(a, b, fx), mix(c, d, fx), fy);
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
    float nz = 1.0;
    if (u_mode == 0) {
        vec3 n = vec3(p, sqrt(max(1.0 - dot(p, p), 0.0)));
        vec3 m = vec3(c * n.x + s * n.y, -s * n.x + c * n.y, n.z);
        float gamma = acos(clamp(m.z, -1.0, 1.0));
        float phi = atan(m.y, m.x);
        col = cmap(field_at(phi / (2.0 * PI) * u_grid.x, gamma / PI * (u_grid.y - 1.0)));
        nz = n.z;
    } else {
        vec2 m = vec2(c * p.x + s * p.y, -s * p.x + c * p.y);
        float r = min(length(m), 1.0);
        float phi = atan(m.y, m.x);
        col = cmap(field_at(phi / (2.0 * PI) * u_grid.x, r * (u_grid.y - 1.0)));
    }
    if (u_shade != 0) {
        col *= 0.75 + 0.25 * nz;
        // a light rim in the outermost 1.5 px keeps a black (cold, inferno) bob visible on
        // the dark background; it never reaches the centre
        float rim = smoothstep(1.0 - 1.5 / u_radius_px, 1.0 - 0.5 / u_radius_px, rr);
        col = mix(col, vec3(0.62, 0.64, 0.70), 0.85 * rim);
    }
    o_color = vec4(col, alpha);
}
