#version 330 core
// The bob as a ray-cast sphere impostor (u_mode 0: surface field over (gamma, phi))
// or as a slice through its centre (u_mode 1, 2, 3: the plane xy, xz, yz of the bob's
// material axes, README "Slices", sampled from the whole nodal field over (r, gamma, phi)).
// The nodal field (columns = phi_k = 2 pi k / nphi, wrapping; rows = gamma_j = j pi / (ng-1);
// for the volume, ng rows per shell r_i = i R / (nr-1)) is interpolated per fragment from
// texelFetch in full float precision (bilinear on the surface, trilinear in the volume),
// across the phi seam (column nphi-1 to 0) and up to the pole rows and the centre shell,
// then mapped to the NEAREST of the 256 colour-map entries (the rule of colormap.c);
// values below/above the range get the distinct under/over colours.
// The material frame is Rz(theta) (docs/model.md §1): material = Rz(-theta) * global.
// u_shade 1 (the small bob in the scene): hue-preserving shading colour * (0.75 + 0.25 n.v)
// and a light rim that keeps a black bob visible; u_shade 0 (the quantitative inset):
// no lighting at all, a point's colour is the map's colour of its value, except on the
// contour lines (isotherms of T, on the |M| view too): where the interpolated T is within u_line_px / 2 pixels
// of a level (its distance |v - level| / |grad v| in pixels, the gradient by central
// differences one pixel either way), the line colour, blended over the last half pixel.
in vec2 v_local;
uniform int u_mode;
uniform int u_shade;
uniform float u_theta_rad;
uniform float u_radius_px;
uniform vec2 u_range;        // (lo, hi) of the colour bar
uniform vec3 u_grid;         // (nphi, ngamma, nr)
uniform vec3 u_under;        // colour of values below lo
uniform vec3 u_over;         // colour of values above hi
uniform sampler2D u_field;   // R32F, width nphi, height ngamma (surface) or nr * ngamma (volume)
uniform sampler2D u_contour; // the field the contour levels belong to (T), the same grid
uniform sampler2D u_cmap;    // RGBA8 256 x 1
uniform int u_nlevels;       // contour levels (0..9)
uniform float u_levels[9];
uniform vec3 u_level_rgb[9];
uniform float u_line_px;     // contour line width [px]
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

// linear interpolation weights along a clamped row axis of n nodes: (lower node, fraction)
vec2 axis(float g, int n)
{
    float y = clamp(g, 0.0, float(n - 1));
    float y0 = min(floor(y), float(n - 2));
    return vec2(y0, y - y0);
}

// phi columns around the seam: (k0, k1) and the fraction, gx = phi / (2 pi) * nphi
void columns(float gx, out int k0, out int k1, out float fx)
{
    int nphi = int(u_grid.x);
    float x0 = floor(gx);
    fx = gx - x0;
    k0 = int(mod(x0, u_grid.x)); // GLSL's % is undefined for negative operands
    if (k0 >= nphi) k0 -= nphi;
    k1 = k0 + 1 == nphi ? 0 : k0 + 1;
}

// bilinear on the surface grid: gy = gamma row coordinate
float surface_at(sampler2D f, float gx, float gy)
{
    int k0, k1;
    float fx;
    columns(gx, k0, k1, fx);
    vec2 jy = axis(gy, int(u_grid.y));
    int j0 = int(jy.x), j1 = j0 + 1;
    float a = texelFetch(f, ivec2(k0, j0), 0).r, b = texelFetch(f, ivec2(k1, j0), 0).r;
    float c = texelFetch(f, ivec2(k0, j1), 0).r, d = texelFetch(f, ivec2(k1, j1), 0).r;
    return mix(mix(a, b, fx), mix(c, d, fx), jy.y);
}

// one shell's bilinear value in the volume texture (rows i * ngamma + j)
float shell_at(sampler2D f, int i, int k0, int k1, float fx, vec2 jy)
{
    int ng = int(u_grid.y);
    int j0 = i * ng + int(jy.x), j1 = j0 + 1;
    float a = texelFetch(f, ivec2(k0, j0), 0).r, b = texelFetch(f, ivec2(k1, j0), 0).r;
    float c = texelFetch(f, ivec2(k0, j1), 0).r, d = texelFetch(f, ivec2(k1, j1), 0).r;
    return mix(mix(a, b, fx), mix(c, d, fx), jy.y);
}

// trilinear in (phi, gamma, r) grid coordinates
float volume_at(sampler2D f, float gx, float gy, float gr)
{
    int k0, k1;
    float fx;
    columns(gx, k0, k1, fx);
    vec2 jy = axis(gy, int(u_grid.y));
    vec2 ir = axis(gr, int(u_grid.z));
    int i0 = int(ir.x);
    return mix(shell_at(f, i0, k0, k1, fx, jy), shell_at(f, i0 + 1, k0, k1, fx, jy), ir.y);
}

// the field value at local disc coordinates q (|q| <= 1 on the disc; outside, the rim's);
// nz = the surface normal's z (the shading)
float value_at(sampler2D f, vec2 q, out float nz)
{
    float rr = length(q);
    vec2 p = q / max(rr, 1.0);
    float c = cos(u_theta_rad), s = sin(u_theta_rad);
    nz = 1.0;
    if (u_mode == 0) {
        vec3 n = vec3(p, sqrt(max(1.0 - dot(p, p), 0.0)));
        vec3 m = vec3(c * n.x + s * n.y, -s * n.x + c * n.y, n.z);
        // atan, not acos: accurate near the poles
        float gamma = atan(length(m.xy), m.z);
        float phi = atan(m.y, m.x);
        nz = n.z;
        return surface_at(f, phi / (2.0 * PI) * u_grid.x, gamma / PI * (u_grid.y - 1.0));
    }
    // screen point -> material: (a, b) are its components along the material x and y
    // axes as the scene shows them (rotated by theta); the xz and yz slices are turned
    // into the screen about their line in the plane of motion, +z taking the place of
    // the material +y (xz) or +x (yz) axis
    float a = c * p.x + s * p.y, b = -s * p.x + c * p.y;
    vec3 m = u_mode == 1 ? vec3(a, b, 0.0) : (u_mode == 2 ? vec3(a, 0.0, b) : vec3(0.0, b, a));
    float r = min(length(m), 1.0);
    float gy = u_mode == 1 ? 0.5 * (u_grid.y - 1.0) : atan(length(m.xy), m.z) / PI * (u_grid.y - 1.0);
    float phi = r > 0.0 ? atan(m.y, m.x) : 0.0; // atan(0, 0) is undefined; the centre is one value
    return volume_at(f, phi / (2.0 * PI) * u_grid.x, gy, r * (u_grid.z - 1.0));
}

void main()
{
    float rr = length(v_local);
    // analytic coverage of the rim (one pixel wide), so the edge is smooth with or without MSAA
    float alpha = clamp((1.0 - rr) * u_radius_px + 0.5, 0.0, 1.0);
    if (alpha <= 0.0) discard;
    float nz;
    vec3 col = cmap(value_at(u_field, v_local, nz));
    if (u_nlevels > 0) {
        // the contour field (T, also on the |M| view); |grad t| per pixel by central
        // differences one pixel either way (second order, and the same everywhere: the
        // screen derivatives of a 2x2 quad are one-sided)
        float h = 1.0 / u_radius_px, dummy;
        float t = value_at(u_contour, v_local, dummy);
        float gx = value_at(u_contour, v_local + vec2(h, 0.0), dummy) - value_at(u_contour, v_local - vec2(h, 0.0), dummy);
        float gy = value_at(u_contour, v_local + vec2(0.0, h), dummy) - value_at(u_contour, v_local - vec2(0.0, h), dummy);
        float g = 0.5 * length(vec2(gx, gy));
        for (int l = 0; l < u_nlevels; l++) {
            if (g > 0.0) {
                float d = abs(t - u_levels[l]) / g;
                col = mix(col, u_level_rgb[l], clamp(0.5 * u_line_px - d + 0.5, 0.0, 1.0));
            }
        }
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
