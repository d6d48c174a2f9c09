#version 330 core
// The bob as a ray-cast sphere impostor (CPD_MODE 0: surface field over (gamma, phi))
// or as a slice through its centre (CPD_MODE 1, 2, 3: the plane xy, xz, yz of the bob's
// material axes, README "Slices", sampled from the whole nodal field over (r, gamma, phi)).
// The nodal field (columns = phi_k = 2 pi k / nphi, wrapping; rows = gamma_j = j pi / (ng-1);
// for the volume, ng rows per shell r_i = i R / (nr-1)) is interpolated per fragment from
// texelFetch in full float precision (bilinear on the surface, trilinear in the volume),
// across the phi seam (column nphi-1 to 0) and up to the pole rows and the centre shell,
// then mapped to the NEAREST of the 256 colour-map entries (the rule of colormap.c);
// values below/above the range get the distinct under/over colours.
// The material frame is Rz(theta) (docs/model.md §1): material = Rz(-theta) * global.
// CPD_SHADE 1 (the small bob in the scene): hue-preserving shading colour * (0.75 + 0.25 n.v)
// and a light rim that keeps a black bob visible; CPD_SHADE 0 (the quantitative inset):
// no lighting at all, a point's colour is the map's colour of its value, except on the
// contour lines (isotherms of T, on the |M| view too; CPD_CONTOUR 1: T is the shown field,
// 2: T is u_contour, 0: no lines): where the interpolated T is within u_line_px / 2 pixels
// of a level (its distance |v - level| / |grad v| in pixels, with the exact gradient of the
// interpolant at the fragment: README "Slices and isotherms"), the line colour, blended over
// the last half pixel.
// render_gl.c compiles one program per (CPD_MODE, CPD_SHADE, CPD_CONTOUR) it draws with,
// defining the three after the #version line: llvmpipe runs both sides of a branch, so
// variants chosen by uniforms would pay for every path in every fragment.
in vec2 v_local;
flat in vec2 v_cos_sin;  // cos, sin of u_theta_rad (bob.vert)
uniform float u_radius_px;
uniform vec2 u_range;        // (lo, hi) of the colour bar
uniform vec3 u_grid;         // (nphi, ngamma, nr)
uniform vec3 u_under;        // colour of values below lo
uniform vec3 u_over;         // colour of values above hi
uniform sampler2D u_field;   // RGBA32F, width nphi, height ngamma (surface) or nr * ngamma (volume):
                             // texel (k, j) = the cell's nodes (k, j), (k+1, j), (k, j+1), (k+1, j+1)
                             // (render_gl.c, pack_cells)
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

// the phi column k0 below gx = phi / (2 pi) * nphi (the cell's texel holds k0 + 1 across
// the seam) and the fraction
void column(float gx, out int k0, out float fx)
{
    int nphi = int(u_grid.x);
    float x0 = floor(gx);
    fx = gx - x0;
    k0 = int(mod(x0, u_grid.x)); // GLSL's % is undefined for negative operands
    if (k0 >= nphi) k0 -= nphi;
}

// the bilinear value of one block of ngamma rows (the surface, or shell i of the volume:
// rows i * ngamma + j) and its derivatives along the grid coordinates gx and gy, from
// the cell's four nodes (one texel)
vec3 bilinear(sampler2D f, int base, int k0, float fx, vec2 jy)
{
    vec4 t = texelFetch(f, ivec2(k0, base + int(jy.x)), 0);
    float a = t.x, b = t.y, c = t.z, d = t.w;
    float lo = mix(a, b, fx), hi = mix(c, d, fx);
    return vec3(mix(lo, hi, jy.y), mix(b - a, d - c, jy.y), hi - lo);
}

// the interpolated field at grid point g = (gx, gy, gr): (value, d/dgx, d/dgy, d/dgr)
vec4 field_at(sampler2D f, vec3 g)
{
    int k0;
    float fx;
    column(g.x, k0, fx);
    vec2 jy = axis(g.y, int(u_grid.y));
#if CPD_MODE == 0
    return vec4(bilinear(f, 0, k0, fx, jy), 0.0);
#else
    // trilinear in (phi, gamma, r)
    int ng = int(u_grid.y);
    vec2 ir = axis(g.z, int(u_grid.z));
    int i0 = int(ir.x);
    vec3 s0 = bilinear(f, i0 * ng, k0, fx, jy), s1 = bilinear(f, (i0 + 1) * ng, k0, fx, jy);
    return vec4(mix(s0, s1, ir.y), s1.x - s0.x);
#endif
}

// The grid point g that local disc coordinates q show (|q| <= 1 on the disc; outside, the
// rim's), and w = the lengths of the gradients of (gx, gy, gr) with respect to q: the
// coordinates that vary are polar ones about the disc centre (an angle and a radius), so
// their gradients are orthogonal and |grad v| = |(dv/dg) * w|. nz = the surface normal's z.
void locate(vec2 q, out vec3 g, out vec3 w, out float nz)
{
    float rr = length(q);
    vec2 p = q / max(rr, 1.0);
    float c = v_cos_sin.x, s = v_cos_sin.y;
#if CPD_MODE == 0
    vec3 n = vec3(p, sqrt(max(1.0 - dot(p, p), 0.0)));
    vec3 m = vec3(c * n.x + s * n.y, -s * n.x + c * n.y, n.z);
    // atan, not acos: accurate near the poles
    float gamma = atan(length(m.xy), m.z);
    float phi = atan(m.y, m.x);
    nz = n.z;
    g = vec3(phi / (2.0 * PI) * u_grid.x, gamma / PI * (u_grid.y - 1.0), 0.0);
    // phi = (polar angle of p) - theta: |grad phi| = 1 / rho; gamma = asin(rho):
    // |grad gamma| = 1 / nz, which grows without bound at the rim, so it is held at its
    // value half a pixel inside (nz = sqrt(1 / R_px)); dv/dgx vanishes at the pole
    // (rho = 0: one node), so the floor of rho only avoids 0 / 0
    float rho = min(rr, 1.0);
    w = vec3(u_grid.x / (2.0 * PI) / max(rho, 1e-20),
             (u_grid.y - 1.0) / PI / max(nz, inversesqrt(u_radius_px)), 0.0);
#else
    // screen point -> material: (a, b) are its components along the material x and y
    // axes as the scene shows them (rotated by theta); the xz and yz slices are turned
    // into the screen about their line in the plane of motion, +z taking the place of
    // the material +y (xz) or +x (yz) axis
    float a = c * p.x + s * p.y, b = -s * p.x + c * p.y;
#if CPD_MODE == 1
    vec3 m = vec3(a, b, 0.0);
#elif CPD_MODE == 2
    vec3 m = vec3(a, 0.0, b);
#else
    vec3 m = vec3(0.0, b, a);
#endif
    float r = min(length(m), 1.0);
    float phi = r > 0.0 ? atan(m.y, m.x) : 0.0; // atan(0, 0) is undefined; the centre is one value
    nz = 1.0;
    // r = |p|, gr = r (nr - 1); the angle in the plane is phi (xy: the equator row) or
    // gamma (xz, yz: phi is 0 or pi on either side of the z axis), |grad| = 1 / r; at the
    // centre dv/d(angle) vanishes with the interpolation weight of the first shell
    float rinv = 1.0 / max(r, 1e-20);
#if CPD_MODE == 1
    float gy = 0.5 * (u_grid.y - 1.0);
    w = vec3(u_grid.x / (2.0 * PI) * rinv, 0.0, u_grid.z - 1.0);
#else
    float gy = atan(length(m.xy), m.z) / PI * (u_grid.y - 1.0);
    w = vec3(0.0, (u_grid.y - 1.0) / PI * rinv, u_grid.z - 1.0);
#endif
    g = vec3(phi / (2.0 * PI) * u_grid.x, gy, r * (u_grid.z - 1.0));
#endif
}

void main()
{
    float rr = length(v_local);
    // analytic coverage of the rim (one pixel wide), so the edge is smooth with or without MSAA
    float alpha = clamp((1.0 - rr) * u_radius_px + 0.5, 0.0, 1.0);
    if (alpha <= 0.0) discard;
    vec3 g, w;
    float nz;
    locate(v_local, g, w, nz);
    vec4 f = field_at(u_field, g);
    vec3 col = cmap(f.x);
#if CPD_CONTOUR != 0
    // the contour field (T, also on the |M| view) and |grad T| per pixel (q changes by
    // 1 / R_px per pixel), at the same grid point
#if CPD_CONTOUR == 1
    vec4 t = f;
#else
    vec4 t = field_at(u_contour, g);
#endif
    float gpx = length(t.yzw * w) / u_radius_px;
    for (int l = 0; l < u_nlevels; l++) {
        if (gpx > 0.0) {
            float d = abs(t.x - u_levels[l]) / gpx;
            col = mix(col, u_level_rgb[l], clamp(0.5 * u_line_px - d + 0.5, 0.0, 1.0));
        }
    }
#endif
#if CPD_SHADE
    col *= 0.75 + 0.25 * nz;
    // a light rim in the outermost 1.5 px keeps a black (cold, inferno) bob visible on
    // the dark background; it never reaches the centre
    float rim = smoothstep(1.0 - 1.5 / u_radius_px, 1.0 - 0.5 / u_radius_px, rr);
    col = mix(col, vec3(0.62, 0.64, 0.70), 0.85 * rim);
#endif
    o_color = vec4(col, alpha);
}
