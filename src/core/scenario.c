/* Scenarios (docs/model.md §8): one const table of keys drives defaults, parsing
 * (--set here; INI files in src/io/scenario_ini.c), range checks, validation, writing and
 * the error messages, so that a key exists in exactly one place.
 *
 * Errors never modify the scenario: load and set work on a copy and commit it
 * only when every line was accepted. */
#include "curiepend/scenario.h"

#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "curiepend/grid.h"
#include "curiepend/model.h"
#include "curiepend/scene.h"

/* ---- the key table ---------------------------------------------------- */

typedef enum { KT_DOUBLE, KT_INT, KT_BOOL, KT_ENUM, KT_STRING, KT_LIST } key_type;

enum {
    KF_MIN_OPEN = 1u << 0, /* value must be > min (else >= min) */
    KF_MAX_OPEN = 1u << 1, /* value must be < max (else <= max) */
    KF_AUTO = 1u << 2,     /* "auto" is accepted, stored as NAN */
    KF_UNSET = 1u << 3,    /* NAN means "not set"; written as a comment */
    KF_MESH = 1u << 4,     /* a grid count: also bounded by the node count */
    KF_BOOLS = 1u << 5     /* KT_ENUM: false/true (and their spellings) mean names 0/1 */
};

/* a KT_LIST value as written (comma-separated) stays this short, so the written line
 * reads back whatever the INI reader's line limit */
#define LIST_TEXT_MAX 120

typedef struct key_def {
    const char *section;
    const char *key;
    key_type type;
    size_t offset;   /* offsetof(cpd_scenario, field) */
    double def;      /* default (the paper's case, docs/model.md §8) */
    double min, max; /* range, see KF_MIN_OPEN / KF_MAX_OPEN */
    unsigned flags;
    const char *const *names; /* KT_ENUM: value names, index = stored value */
    int nnames;
    const char *unit; /* unit for messages and comments ("" if none) */
    const char *help; /* one-line meaning, written as a comment */
} key_def;

static const char *const direction_names[] = { "+x", "-x", "+y", "-y", "+z", "-z" };
static const char *const conv_names[] = { "local", "center", "fixed" };
static const char *const layout_names[] = { "split", "temperature", "magnetization" };
static const char *const scheme_names[] = { "paper", "heun" };
static const char *const range_names[] = { "run", "frame", "span", "fixed" };
static const char *const cutaway_names[] = { "none", "xy", "xz", "yz" };

#define ABS_ZERO_C (-273.15)
/* temperatures the model accepts (T0, Tc, ambient): 23 K .. 3273 K; radiation and the
 * magnetization law stay finite and the thermal solve well conditioned there */
#define T_MIN_C (-250.0)
#define T_MAX_C 3000.0
#define ANGLE_MAX_DEG 360.0

/* row builders keep the table readable */
#define OFF(f) offsetof(cpd_scenario, f)
#define D(sec, k, f, d, lo, hi, fl, unit, help)                       \
    {                                                                 \
        sec, k, KT_DOUBLE, OFF(f), d, lo, hi, fl, NULL, 0, unit, help \
    }
#define I(sec, k, f, d, lo, hi, fl, unit, help)                    \
    {                                                              \
        sec, k, KT_INT, OFF(f), d, lo, hi, fl, NULL, 0, unit, help \
    }
#define B(sec, k, f, d, help)                                  \
    {                                                          \
        sec, k, KT_BOOL, OFF(f), d, 0, 1, 0, NULL, 0, "", help \
    }
/* a short text (char[CPD_SCENARIO_TEXT_MAX]); "" is written and read as "none" */
#define S(sec, k, f, help)                                       \
    {                                                            \
        sec, k, KT_STRING, OFF(f), 0, 0, 0, 0, NULL, 0, "", help \
    }
/* a comma-separated list of up to CPD_ISOTHERMS_MAX distinct values in [lo, hi] (cpd_levels) */
#define L(sec, k, f, lo, hi, unit, help)                           \
    {                                                              \
        sec, k, KT_LIST, OFF(f), 0, lo, hi, 0, NULL, 0, unit, help \
    }
#define E(sec, k, f, d, names, help)                                                           \
    {                                                                                          \
        sec, k, KT_ENUM, OFF(f), d, 0, (double)(sizeof names / sizeof names[0]) - 1, 0, names, \
            (int)(sizeof names / sizeof names[0]), "", help                                    \
    }

static const key_def keys[] = {
    /* [pendulum] (docs/model.md §2) */
    D("pendulum", "rod_length_m", rod_length_m, 0.1, 0, 10, 0, "m",
      "rod length l, pivot to bob surface (L = l + R)"),
    D("pendulum", "mass_kg", mass_kg, 0.124, 1e-2, 1e3, 0, "kg", "mass m of the bob (Table 2)"),
    D("pendulum", "damping_kg_m2_s", damping_kg_m2_s, 0.005, 0, 1, 0, "kg m^2/s",
      "c, viscous damping at the pivot"),
    D("pendulum", "inertia_kg_m2", inertia_kg_m2, NAN, 1e-5, 1e3, KF_AUTO, "kg m^2",
      "I about the pivot; auto = m L^2 + 2/5 m R^2"),
    D("pendulum", "gravity_m_s2", gravity_m_s2, 9.81, 0, 100, 0, "m/s^2", "gravity g"),
    D("pendulum", "theta0_deg", theta0_deg, 30, -ANGLE_MAX_DEG, ANGLE_MAX_DEG, 0, "deg",
      "initial angle, counter-clockwise from the downward vertical"),
    D("pendulum", "omega0_rad_s", omega0_rad_s, 0, -100, 100, 0, "rad/s", "initial angular velocity"),
    B("pendulum", "locked", locked, 0, "hold theta at theta0 (omega = 0): thermal and magnetic parts only"),
    /* [bob] (docs/model.md §3) */
    D("bob", "radius_m", radius_m, 0.015, 1e-3, 0.1, 0, "m", "bob radius R"),
    D("bob", "density_kg_m3", density_kg_m3, 8765, 100, 3e4, 0, "kg/m^3", "bob density rho"),
    D("bob", "heat_capacity_J_kgK", heat_capacity_J_kgK, 555, 10, 1e5, 0, "J/(kg K)", "bob heat capacity Cp"),
    D("bob", "conductivity_W_mK", conductivity_W_mK, 65, 1e-2, 5e3, 0, "W/(m K)", "bob conductivity k"),
    D("bob", "emissivity", emissivity, 0.8, 0, 1, 0, "", "emissivity epsilon (0 turns radiation off)"),
    D("bob", "T0_C", T0_C, 357.8, T_MIN_C, T_MAX_C, 0, "degC", "initial uniform temperature"),
    /* [magnetization] (docs/model.md §4) */
    D("magnetization", "Tc_C", Tc_C, 358, T_MIN_C, T_MAX_C, 0, "degC", "Curie temperature Tc"),
    D("magnetization", "beta", beta, 0.36, 0.05, 1, 0, "",
      "critical exponent of Ms(T) = Ms0 (1 - T/Tc)^beta"),
    D("magnetization", "Ms0_A_m", Ms0_A_m, 5.1e5, 0, 1e7, 0, "A/m", "Ms0, saturation magnetization at 0 K"),
    D("magnetization", "demag_factor", demag_factor, 1.0 / 3.0, 0, 1, 0, "",
      "N in H_eff = H_ext - N M (sphere: 1/3)"),
    D("magnetization", "tolerance", tolerance, 1e-12, 1e-15, 1e-3, 0, "",
      "relative tolerance of the self-consistent |M| solve"),
    /* [magnet] (docs/model.md §1) */
    D("magnet", "size_x_m", size_x_m, 0.05, 1e-4, 1, 0, "m", "full side length along x, magnet frame"),
    D("magnet", "size_y_m", size_y_m, 0.05, 1e-4, 1, 0, "m", "full side length along y, magnet frame"),
    D("magnet", "size_z_m", size_z_m, 0.05, 1e-4, 1, 0, "m", "full side length along z, magnet frame"),
    D("magnet", "remanence_T", remanence_T, 1.2, 0, 5, 0, "T",
      "remanence Br, |J| of the magnet (0 turns the magnet off)"),
    E("magnet", "direction", direction, 2, direction_names,
      "magnetization axis in the magnet frame: +x -x +y -y +z -z"),
    D("magnet", "angle_deg", angle_deg, 30, -ANGLE_MAX_DEG, ANGLE_MAX_DEG, 0, "deg",
      "theta_m, ray from the pivot through the magnet centre"),
    D("magnet", "tilt_deg", tilt_deg, 0, -ANGLE_MAX_DEG, ANGLE_MAX_DEG, 0, "deg",
      "psi, rotation of the magnet body about z"),
    D("magnet", "gap_m", gap_m, 0.01, 1e-5, 10, 0, "m",
      "L_gap, closest bob-magnet surface distance at theta = theta_m"),
    /* [heater] (docs/model.md §3) */
    D("heater", "power_W", power_W, 50, 0, 1e4, 0, "W",
      "heating power P, uniform over the bob surface (0 turns heating off)"),
    D("heater", "theta_min_deg", theta_min_deg, 20, -ANGLE_MAX_DEG, ANGLE_MAX_DEG, 0, "deg",
      "heated window, lower end"),
    D("heater", "theta_max_deg", theta_max_deg, 40, -ANGLE_MAX_DEG, ANGLE_MAX_DEG, 0, "deg",
      "heated window, upper end"),
    /* [convection] (docs/model.md §3) */
    E("convection", "model", conv_model, CPD_CONV_LOCAL, conv_names,
      "local (surface-point speed), center (bob-centre speed), fixed (h below)"),
    D("convection", "h_W_m2K", h_W_m2K, NAN, 0, 1e5, KF_UNSET, "W/(m^2 K)",
      "heat transfer coefficient h, used by model = fixed"),
    /* [ambient] */
    D("ambient", "T_C", ambient_T_C, 25, T_MIN_C, T_MAX_C, 0, "degC",
      "T_inf of the air and the surroundings"),
    /* [air] (dry air at 300 K, docs/model.md §3) */
    D("air", "density_kg_m3", air_density_kg_m3, 1.1614, 1e-3, 10, 0, "kg/m^3", "air density rho_f"),
    D("air", "viscosity_Pa_s", air_viscosity_Pa_s, 1.846e-5, 1e-6, 1e-2, 0, "Pa s",
      "air dynamic viscosity mu_f"),
    D("air", "heat_capacity_J_kgK", air_heat_capacity_J_kgK, 1007, 100, 1e5, 0, "J/(kg K)",
      "air heat capacity Cp_f"),
    D("air", "conductivity_W_mK", air_conductivity_W_mK, 0.0263, 1e-3, 10, 0, "W/(m K)",
      "air conductivity k_inf"),
    /* [time] */
    D("time", "dt_s", dt_s, 0.001, 1e-7, 0.1, 0, "s", "time step"),
    D("time", "t_end_s", t_end_s, 20, 0, HUGE_VAL, KF_MIN_OPEN, "s", "duration"),
    E("time", "scheme", scheme, CPD_SCHEME_PAPER, scheme_names,
      "paper (torque at theta_n held, docs/model.md §5) or heun (stricter, see README)"),
    /* [mesh] (docs/model.md §3, grid.h); upper bounds come from the node count */
    I("mesh", "nr", nr, 9, 2, INT_MAX, KF_MESH, "", "radial nodes, centre and surface included"),
    I("mesh", "ngamma", ngamma, 13, 3, INT_MAX, KF_MESH, "", "polar nodes, both poles included"),
    I("mesh", "nphi", nphi, 24, 3, INT_MAX, KF_MESH, "", "azimuthal nodes"),
    /* [solver] */
    I("solver", "picard_max", picard_max, 1, 1, 50, 0, "", "radiation re-linearizations per step"),
    D("solver", "picard_tol_K", picard_tol_K, 1e-6, 1e-12, 1e3, 0, "K",
      "Picard stop when max |dT| falls below this"),
    D("solver", "cg_rtol", cg_rtol, 1e-11, 1e-16, 1e-6, 0, "",
      "relative residual tolerance of iterative solves"),
    I("solver", "threads", threads, 0, 0, CPD_THREADS_MAX, 0, "",
      "threads for the step, results unchanged; 0 = auto: 2 if run has no frames/video/archive"),
    D("solver", "field_cache_MiB", field_cache_MiB, 64, 0, 1 << 20, 0, "MiB",
      "memory of the field's checked interpolant in theta (docs/model.md §6); 0 = exact kernel each step"),
    /* [output] */
    I("output", "trace_every", trace_every, 1, 1, INT_MAX, 0, "steps", "write a trace row every N steps"),
    D("output", "fps", fps, 30, 0, 1000, KF_MIN_OPEN, "1/s", "frames per simulated second"),
    I("output", "width_px", width_px, 1280, CPD_FRAME_WIDTH_MIN_PX, CPD_FRAME_SIDE_MAX_PX, 0, "px",
      "frame width (the renderer's range)"),
    I("output", "height_px", height_px, 720, CPD_FRAME_HEIGHT_MIN_PX, CPD_FRAME_SIDE_MAX_PX, 0, "px",
      "frame height (the renderer's range)"),
    I("output", "png_level", png_level, 1, 0, 9, 0, "",
      "deflate level of the frames (libdeflate): 0 stored, 1 fastest, 2..9 smaller and slower"),
    E("output", "layout", layout, CPD_LAYOUT_SPLIT, layout_names, "split, temperature or magnetization"),
    { "output", "cutaway", KT_ENUM, OFF(cutaway), CPD_CUTAWAY_NONE, 0, 3, KF_BOOLS, cutaway_names, 4, "",
      "inset: none (the surface), or the slice xy (plane of motion), xz (across the rod), yz (along it)" },
    L("output", "isotherms_C", isotherms_C, ABS_ZERO_C, 1e5, "degC",
      "isotherms drawn on the insets besides Tc's: none or up to 8 values, comma-separated"),
    B("output", "archive", archive, 1, "write DIR/run.h5 (every snapshot: resume, render, export)"),
    B("output", "frames", frames, 1, "write frames/frame_NNNNN.png (false: only the video, if any)"),
    S("output", "video", video,
      "none, or a file name in the --out folder ending in .mp4 (H.264) or .webm (VP9), encoded by ffmpeg"),
    I("output", "video_crf", video_crf, 18, 0, 51, 0, "",
      "video quality: constant rate factor (lower = better)"),
    E("output", "T_range", T_range, CPD_RANGE_RUN, range_names,
      "temperature colour range: run (whole run, needs the archive), frame, span (T0..Tc) or fixed"),
    D("output", "T_min_C", T_min_C, NAN, ABS_ZERO_C, 1e5, KF_MIN_OPEN | KF_AUTO, "degC",
      "T_range = fixed: temperature colour range, low end"),
    D("output", "T_max_C", T_max_C, NAN, ABS_ZERO_C, 1e5, KF_MIN_OPEN | KF_AUTO, "degC",
      "T_range = fixed: temperature colour range, high end"),
    E("output", "M_range", M_range, CPD_RANGE_RUN, range_names,
      "|M| colour range: run, frame, span ([0, Ms at the low T end]) or fixed (M_min..M_max)"),
    D("output", "M_min_A_m", M_min_A_m, NAN, 0, 1e9, KF_AUTO, "A/m",
      "M_range = fixed: |M| colour range, low end; auto = 0"),
    D("output", "M_max_A_m", M_max_A_m, NAN, 0, 1e9, KF_MIN_OPEN | KF_AUTO, "A/m",
      "M_range = fixed: |M| colour range, high end"),
    /* [limits] (README "Limits") */
    I("limits", "memory_MiB", memory_MiB, 0, 0, INT_MAX, 0, "MiB",
      "refuse a run whose memory estimate is above this; 0 = auto, half the machine's RAM"),
};

#undef D
#undef I
#undef B
#undef E
#undef S
#undef L
#undef OFF

enum { NKEYS = (int)(sizeof keys / sizeof keys[0]) };

/* the value stores behind an enum field are int-sized (read and written as int) */
_Static_assert(sizeof(cpd_conv_model) == sizeof(int), "enum field size");
_Static_assert(sizeof(cpd_layout) == sizeof(int), "enum field size");
_Static_assert(sizeof(cpd_scheme) == sizeof(int), "enum field size");
_Static_assert(sizeof(cpd_range_mode) == sizeof(int), "enum field size");
_Static_assert(sizeof(cpd_cutaway) == sizeof(int), "enum field size");

#define DERIVED_SECTION CPD_SCENARIO_DERIVED_SECTION
#define MAX_STEPS 1e8

static double *dfield(cpd_scenario *sc, const key_def *k)
{
    return (double *)(void *)((char *)sc + k->offset);
}
static int *ifield(cpd_scenario *sc, const key_def *k)
{
    return (int *)(void *)((char *)sc + k->offset);
}
static double dget(const cpd_scenario *sc, const key_def *k)
{
    return *(const double *)(const void *)((const char *)sc + k->offset);
}
static int iget(const cpd_scenario *sc, const key_def *k)
{
    return *(const int *)(const void *)((const char *)sc + k->offset);
}

/* ---- names ------------------------------------------------------------ */

const char *cpd_direction_name(int direction)
{
    return direction >= 0 && direction < 6 ? direction_names[direction] : "?";
}

const char *cpd_conv_model_name(cpd_conv_model m)
{
    return (int)m >= 0 && (int)m < 3 ? conv_names[m] : "?";
}

const char *cpd_layout_name(cpd_layout l)
{
    return (int)l >= 0 && (int)l < 3 ? layout_names[l] : "?";
}

const char *cpd_range_mode_name(cpd_range_mode r)
{
    return (int)r >= 0 && (int)r < 4 ? range_names[r] : "?";
}

const char *cpd_cutaway_name(cpd_cutaway c)
{
    return (int)c >= 0 && (int)c < 4 ? cutaway_names[c] : "?";
}

/* ---- defaults --------------------------------------------------------- */

void cpd_scenario_defaults(cpd_scenario *sc)
{
    /* zero first so padding is deterministic (written structs compare with memcmp) */
    memset(sc, 0, sizeof *sc);
    for (int i = 0; i < NKEYS; i++) {
        const key_def *k = &keys[i];
        if (k->type == KT_DOUBLE)
            *dfield(sc, k) = k->def;
        else if (k->type != KT_STRING && k->type != KT_LIST) /* "" and n = 0 from the memset */
            *ifield(sc, k) = (int)k->def;
    }
}

/* ---- number formatting ------------------------------------------------ */

/* Shortest of %.15g/%.16g/%.17g that reads back to the same double
 * (%.17g always does for finite doubles). */
static void format_double(char *buf, size_t n, double x)
{
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, x);
        if (prec == 17 || strtod(buf, NULL) == x)
            return;
    }
}

/* The value of key k as written in a scenario file. */
static void format_value(char *buf, size_t n, const cpd_scenario *sc, const key_def *k)
{
    switch (k->type) {
    case KT_DOUBLE: {
        double x = dget(sc, k);
        if (isnan(x) && (k->flags & KF_AUTO))
            snprintf(buf, n, "auto");
        else if (isnan(x) && (k->flags & KF_UNSET))
            snprintf(buf, n, "(unset)");
        else
            format_double(buf, n, x);
        break;
    }
    case KT_INT:
        snprintf(buf, n, "%d", iget(sc, k));
        break;
    case KT_BOOL:
        snprintf(buf, n, "%s", iget(sc, k) ? "true" : "false");
        break;
    case KT_ENUM: {
        int v = iget(sc, k);
        snprintf(buf, n, "%s", v >= 0 && v < k->nnames ? k->names[v] : "?");
        break;
    }
    case KT_STRING: {
        const char *t = (const char *)sc + k->offset;
        snprintf(buf, n, "%s", t[0] ? t : "none");
        break;
    }
    case KT_LIST: {
        const cpd_levels *l = (const cpd_levels *)(const void *)((const char *)sc + k->offset);
        size_t used = 0;
        buf[0] = '\0';
        if (l->n <= 0)
            snprintf(buf, n, "none");
        for (int i = 0; i < l->n && i < CPD_ISOTHERMS_MAX && used < n; i++) {
            char one[32];
            format_double(one, sizeof one, l->C[i]);
            used += (size_t)snprintf(buf + used, n - used, "%s%s", i ? ", " : "", one);
        }
        break;
    }
    }
}

/* "must be ..." text for a key's allowed values. */
static void format_allowed(char *buf, size_t n, const key_def *k)
{
    char lo[32], hi[32], unit[48] = "";
    if (k->unit[0])
        snprintf(unit, sizeof unit, " (%s)", k->unit);
    if (k->type == KT_BOOL) {
        snprintf(buf, n, "must be true/false, yes/no, on/off or 1/0");
        return;
    }
    if (k->type == KT_STRING) {
        snprintf(buf, n,
                 "must be none or a file name (letters, digits, . _ -; at most %d characters) "
                 "ending in .mp4 or .webm",
                 CPD_SCENARIO_TEXT_MAX - 1);
        return;
    }
    if (k->type == KT_LIST) {
        format_double(lo, sizeof lo, k->min);
        format_double(hi, sizeof hi, k->max);
        snprintf(buf, n,
                 "must be none or up to %d distinct numbers in [%s, %s]%s, comma-separated "
                 "(at most %d characters as written)",
                 CPD_ISOTHERMS_MAX, lo, hi, unit, LIST_TEXT_MAX);
        return;
    }
    if (k->type == KT_ENUM) {
        size_t used = (size_t)snprintf(buf, n, "must be one of");
        for (int i = 0; i < k->nnames && used < n; i++)
            used += (size_t)snprintf(buf + used, n - used, "%s %s", i ? "," : "", k->names[i]);
        return;
    }
    format_double(lo, sizeof lo, k->min);
    format_double(hi, sizeof hi, k->max);
    const char *what = k->type == KT_INT ? "an integer " : "";
    const char *alt = (k->flags & KF_AUTO) ? " or auto" : "";
    int has_lo = isfinite(k->min) && !(k->type == KT_INT && k->min <= INT_MIN);
    int has_hi = isfinite(k->max) && !(k->type == KT_INT && k->max >= INT_MAX);
    if (has_lo && has_hi)
        snprintf(buf, n, "must be %sin %c%s, %s%c%s%s", what, (k->flags & KF_MIN_OPEN) ? '(' : '[', lo, hi,
                 (k->flags & KF_MAX_OPEN) ? ')' : ']', unit, alt);
    else if (has_lo)
        snprintf(buf, n, "must be %s%s %s%s%s", what, (k->flags & KF_MIN_OPEN) ? ">" : ">=", lo, unit, alt);
    else if (has_hi)
        snprintf(buf, n, "must be %s%s %s%s%s", what, (k->flags & KF_MAX_OPEN) ? "<" : "<=", hi, unit, alt);
    else
        snprintf(buf, n, "must be a finite %snumber%s%s", what, unit, alt);
}

/* ---- value parsing ---------------------------------------------------- */

/* A plain decimal: [+-] digits [. digits] [e [+-] digits], at least one mantissa
 * digit. Rejects nan, inf, hex floats and anything strtod would accept beyond that. */
static int is_plain_decimal(const char *s, size_t len)
{
    size_t i = 0, digits = 0;
    if (i < len && (s[i] == '+' || s[i] == '-'))
        i++;
    while (i < len && isdigit((unsigned char)s[i]))
        i++, digits++;
    if (i < len && s[i] == '.') {
        i++;
        while (i < len && isdigit((unsigned char)s[i]))
            i++, digits++;
    }
    if (digits == 0)
        return 0;
    if (i < len && (s[i] == 'e' || s[i] == 'E')) {
        size_t edigits = 0;
        i++;
        if (i < len && (s[i] == '+' || s[i] == '-'))
            i++;
        while (i < len && isdigit((unsigned char)s[i]))
            i++, edigits++;
        if (edigits == 0)
            return 0;
    }
    return i == len;
}

/* Decimal s[0..len) to a finite double; 0 on failure (msg says why). */
static int parse_decimal(const char *s, size_t len, double *out, char *msg, size_t n)
{
    char tmp[128];
    if (len >= sizeof tmp) {
        snprintf(msg, n, "too long (%zu characters; at most %zu for a number)", len, sizeof tmp - 1);
        return 0;
    }
    if (len == 0 || !is_plain_decimal(s, len)) {
        snprintf(msg, n, "not a number (expected a decimal like 0.01, 5.1e5 or a fraction 1/3)");
        return 0;
    }
    memcpy(tmp, s, len);
    tmp[len] = '\0';
    errno = 0;
    double x = strtod(tmp, NULL);
    /* ERANGE with a finite non-zero result is a subnormal: exact enough, keep it */
    if (!isfinite(x) || (errno == ERANGE && x == 0.0 && strspn(tmp, "+-0.eE") != len)) {
        snprintf(msg, n, "number out of the representable range");
        return 0;
    }
    *out = x;
    return 1;
}

static const char *skip_space(const char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    return s;
}

static size_t trimmed_len(const char *s, size_t len)
{
    while (len > 0 && (s[len - 1] == ' ' || s[len - 1] == '\t'))
        len--;
    return len;
}

/* A double: a plain decimal or a fraction "a/b" of two plain decimals. */
static int parse_double(const char *s, double *out, char *msg, size_t n)
{
    const char *slash = strchr(s, '/');
    if (!slash)
        return parse_decimal(s, strlen(s), out, msg, n);
    double num, den;
    const char *d = skip_space(slash + 1);
    if (!parse_decimal(s, trimmed_len(s, (size_t)(slash - s)), &num, msg, n) ||
        !parse_decimal(d, strlen(d), &den, msg, n)) {
        snprintf(msg, n, "not a number or fraction (expected e.g. 1/3)");
        return 0;
    }
    if (den == 0.0 || !isfinite(num / den) || (num != 0.0 && num / den == 0.0)) {
        snprintf(msg, n, "fraction with a zero or too small denominator");
        return 0;
    }
    *out = num / den;
    return 1;
}

static int parse_int(const char *s, int *out, char *msg, size_t n)
{
    size_t i = (s[0] == '+' || s[0] == '-') ? 1 : 0;
    if (s[i] == '\0' || strspn(s + i, "0123456789") != strlen(s + i)) {
        snprintf(msg, n, "not an integer");
        return 0;
    }
    errno = 0;
    long v = strtol(s, NULL, 10);
    if (errno == ERANGE || v < INT_MIN || v > INT_MAX) {
        snprintf(msg, n, "integer out of range");
        return 0;
    }
    *out = (int)v;
    return 1;
}

static int str_ieq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
            return 0;
    return *a == *b;
}

static int parse_bool(const char *s, int *out)
{
    static const char *const yes[] = { "true", "yes", "on", "1" };
    static const char *const no[] = { "false", "no", "off", "0" };
    for (int i = 0; i < 4; i++) {
        if (str_ieq(s, yes[i])) {
            *out = 1;
            return 1;
        }
        if (str_ieq(s, no[i])) {
            *out = 0;
            return 1;
        }
    }
    return 0;
}

static int parse_enum(const key_def *k, const char *s, int *out)
{
    /* an old boolean key that became an enum (output.cutaway: true was the xy slice) */
    if ((k->flags & KF_BOOLS) && parse_bool(s, out))
        return 1;
    for (int i = 0; i < k->nnames; i++) {
        /* a direction may omit its + sign */
        const char *name = k->names[i];
        if (str_ieq(s, name) || (name[0] == '+' && str_ieq(s, name + 1))) {
            *out = i;
            return 1;
        }
    }
    return 0;
}

/* Node count of a mesh, -1 if out of range (cpd_grid_node_count, grid.h). */
static long mesh_nodes(int nr, int ngamma, int nphi)
{
    return cpd_grid_node_count(nr, ngamma, nphi);
}

/* Is x inside the key's range? */
static int in_range(const key_def *k, double x)
{
    if (!isfinite(x))
        return 0;
    if ((k->flags & KF_MIN_OPEN) ? !(x > k->min) : !(x >= k->min))
        return 0;
    return (k->flags & KF_MAX_OPEN) ? x < k->max : x <= k->max;
}

/* output.video: "" (none) or a plain file name ending in .mp4/.webm, written inside the run
 * folder (no path: the folder is the unit of a run) */
static int video_name_ok(const char *t)
{
    const size_t len = strlen(t);
    if (len == 0)
        return 1;
    if (len >= CPD_SCENARIO_TEXT_MAX || t[0] == '.')
        return 0;
    for (size_t i = 0; i < len; i++)
        if (!isalnum((unsigned char)t[i]) && t[i] != '.' && t[i] != '_' && t[i] != '-')
            return 0;
    const char *dot = strrchr(t, '.');
    return dot && dot != t && (strcmp(dot, ".mp4") == 0 || strcmp(dot, ".webm") == 0);
}

/* a KT_LIST value: count, each value finite and in range, distinct, short when written */
static int check_list(const cpd_scenario *sc, const key_def *k, char *msg, size_t n)
{
    const cpd_levels *l = (const cpd_levels *)(const void *)((const char *)sc + k->offset);
    if (l->n < 0 || l->n > CPD_ISOTHERMS_MAX) {
        format_allowed(msg, n, k);
        return 0;
    }
    for (int i = 0; i < l->n; i++) {
        char one[32], allowed[224];
        format_double(one, sizeof one, l->C[i]);
        if (!in_range(k, l->C[i])) {
            format_allowed(allowed, sizeof allowed, k);
            snprintf(msg, n, "value %d (%s) out of range; %s", i + 1, one, allowed);
            return 0;
        }
        for (int j = 0; j < i; j++)
            if (l->C[j] == l->C[i]) {
                format_allowed(allowed, sizeof allowed, k);
                snprintf(msg, n, "value %s is given twice; %s", one, allowed);
                return 0;
            }
    }
    char text[4 * LIST_TEXT_MAX];
    format_value(text, sizeof text, sc, k);
    if (strlen(text) > LIST_TEXT_MAX) {
        format_allowed(msg, n, k);
        return 0;
    }
    return 1;
}

/* Parse "none" or "a, b, c" into a cpd_levels; 0 with msg on a malformed item or too many */
static int parse_list(const key_def *k, const char *s, cpd_levels *out, char *msg, size_t n)
{
    char allowed[224], why[160];
    memset(out, 0, sizeof *out);
    if (str_ieq(s, "none"))
        return 1;
    const char *p = s;
    for (;;) {
        const char *comma = strchr(p, ',');
        const size_t len = comma ? (size_t)(comma - p) : strlen(p);
        char item[128];
        const char *a = skip_space(p);
        const size_t alen = trimmed_len(a, len - (size_t)(a - p));
        format_allowed(allowed, sizeof allowed, k);
        if (out->n >= CPD_ISOTHERMS_MAX) {
            snprintf(msg, n, "more than %d values; %s", CPD_ISOTHERMS_MAX, allowed);
            return 0;
        }
        if (alen >= sizeof item || alen == 0) {
            snprintf(msg, n, "value %d is %s; %s", out->n + 1, alen ? "too long" : "empty", allowed);
            return 0;
        }
        memcpy(item, a, alen);
        item[alen] = '\0';
        if (!parse_double(item, &out->C[out->n], why, sizeof why)) {
            snprintf(msg, n, "value %d (%s): %s; %s", out->n + 1, item, why, allowed);
            return 0;
        }
        out->n++;
        if (!comma)
            return 1;
        p = comma + 1;
    }
}

/* Check a stored value of key k (after parsing, or in validate). msg gets the
 * reason, without the key = value prefix. */
static int check_value(const cpd_scenario *sc, const key_def *k, char *msg, size_t n)
{
    switch (k->type) {
    case KT_DOUBLE: {
        double x = dget(sc, k);
        if (isnan(x) && (k->flags & (KF_AUTO | KF_UNSET)))
            return 1;
        if (!in_range(k, x)) {
            format_allowed(msg, n, k);
            return 0;
        }
        return 1;
    }
    case KT_INT: {
        int v = iget(sc, k);
        if (!in_range(k, (double)v)) {
            format_allowed(msg, n, k);
            return 0;
        }
        if (k->flags & KF_MESH) {
            /* alone, with the other two counts at their minimum: bounds each count
             * whatever order the keys come in (the combination is checked later) */
            int c[3] = { 2, 3, 3 };
            c[k->offset == offsetof(cpd_scenario, nr)       ? 0
              : k->offset == offsetof(cpd_scenario, ngamma) ? 1
                                                            : 2] = v;
            if (mesh_nodes(c[0], c[1], c[2]) < 0) {
                snprintf(
                    msg, n,
                    "too large: the grid would exceed %d nodes even with the other counts at their minimum",
                    CPD_GRID_MAX_NODES);
                return 0;
            }
        }
        return 1;
    }
    case KT_BOOL:
    case KT_ENUM: {
        int v = iget(sc, k);
        if (v < 0 || v > (int)k->max) {
            format_allowed(msg, n, k);
            return 0;
        }
        return 1;
    }
    case KT_STRING:
        if (!video_name_ok((const char *)sc + k->offset)) {
            format_allowed(msg, n, k);
            return 0;
        }
        return 1;
    case KT_LIST:
        return check_list(sc, k, msg, n);
    }
    return 0;
}

/* Parse value text s into key k of sc, then range-check it. 0 on error. */
static int apply_value(cpd_scenario *sc, const key_def *k, const char *s, char *msg, size_t n)
{
    char why[160], allowed[224];
    if (s[0] == '\0') {
        format_allowed(allowed, sizeof allowed, k);
        snprintf(msg, n, "empty value (%s)", allowed);
        return 0;
    }
    switch (k->type) {
    case KT_DOUBLE: {
        double x;
        if ((k->flags & KF_AUTO) && str_ieq(s, "auto")) {
            *dfield(sc, k) = NAN;
            return 1;
        }
        if (!parse_double(s, &x, why, sizeof why)) {
            format_allowed(allowed, sizeof allowed, k);
            snprintf(msg, n, "%s; %s", why, allowed);
            return 0;
        }
        *dfield(sc, k) = x;
        break;
    }
    case KT_INT: {
        int v;
        if (!parse_int(s, &v, why, sizeof why)) {
            format_allowed(allowed, sizeof allowed, k);
            snprintf(msg, n, "%s; %s", why, allowed);
            return 0;
        }
        *ifield(sc, k) = v;
        break;
    }
    case KT_BOOL:
    case KT_ENUM: {
        int v;
        if (!(k->type == KT_BOOL ? parse_bool(s, &v) : parse_enum(k, s, &v))) {
            format_allowed(msg, n, k);
            return 0;
        }
        *ifield(sc, k) = v;
        break;
    }
    case KT_STRING: {
        char *t = (char *)sc + k->offset;
        const size_t len = strlen(s);
        if (len >= CPD_SCENARIO_TEXT_MAX) {
            format_allowed(msg, n, k);
            return 0;
        }
        if (str_ieq(s, "none"))
            t[0] = '\0';
        else
            memcpy(t, s, len + 1);
        break;
    }
    case KT_LIST: {
        cpd_levels l;
        if (!parse_list(k, s, &l, msg, n))
            return 0;
        *(cpd_levels *)(void *)((char *)sc + k->offset) = l;
        break;
    }
    }
    return check_value(sc, k, msg, n);
}

/* The combination of the three mesh counts; 0 with msg if too large. */
static int check_mesh(const cpd_scenario *sc, char *msg, size_t n)
{
    if (mesh_nodes(sc->nr, sc->ngamma, sc->nphi) < 0) {
        double nodes = 1.0 + (sc->nr - 1.0) * (2.0 + (sc->ngamma - 2.0) * sc->nphi);
        snprintf(msg, n, "mesh nr x ngamma x nphi = %d x %d x %d gives %.0f nodes; at most %d allowed",
                 sc->nr, sc->ngamma, sc->nphi, nodes, CPD_GRID_MAX_NODES);
        return 0;
    }
    return 1;
}

/* ---- key lookup and suggestions --------------------------------------- */

static int is_section(const char *s)
{
    for (int i = 0; i < NKEYS; i++)
        if (strcmp(keys[i].section, s) == 0)
            return 1;
    return 0;
}

static int find_key(const char *section, const char *key)
{
    for (int i = 0; i < NKEYS; i++)
        if (strcmp(keys[i].section, section) == 0 && strcmp(keys[i].key, key) == 0)
            return i;
    return -1;
}

/* Levenshtein distance, case-insensitive, capped for long strings. */
static int edit_distance(const char *a, const char *b)
{
    enum { MAXL = 64 };
    size_t la = strlen(a), lb = strlen(b);
    if (la >= MAXL || lb >= MAXL)
        return MAXL;
    int row[MAXL + 1];
    for (size_t j = 0; j <= lb; j++)
        row[j] = (int)j;
    for (size_t i = 1; i <= la; i++) {
        int diag = row[0];
        row[0] = (int)i;
        for (size_t j = 1; j <= lb; j++) {
            int up = row[j];
            int cost = tolower((unsigned char)a[i - 1]) != tolower((unsigned char)b[j - 1]);
            int best = diag + cost;
            if (up + 1 < best)
                best = up + 1;
            if (row[j - 1] + 1 < best)
                best = row[j - 1] + 1;
            row[j] = best;
            diag = up;
        }
    }
    return row[lb];
}

/* Close enough to be a typo of each other? */
static int near_name(const char *name, int dist)
{
    int limit = (int)strlen(name) / 3;
    return dist <= (limit < 2 ? 2 : limit) && dist < (int)strlen(name);
}

/* " (did you mean [magnet]?)" or "" */
static void suggest_section(char *buf, size_t n, const char *section)
{
    int best = INT_MAX, bi = -1;
    buf[0] = '\0';
    for (int i = 0; i < NKEYS; i++) {
        if (i > 0 && strcmp(keys[i].section, keys[i - 1].section) == 0)
            continue;
        int d = edit_distance(section, keys[i].section);
        if (d < best)
            best = d, bi = i;
    }
    if (bi >= 0 && near_name(keys[bi].section, best))
        snprintf(buf, n, " (did you mean [%s]?)", keys[bi].section);
}

/* " (did you mean magnet.gap_m?)" or "": the closest full name, first the
 * same key in another section, else by edit distance of section.key. */
static void suggest_key(char *buf, size_t n, const char *section, const char *key)
{
    char typed[160], full[96];
    int best = INT_MAX, bi = -1;
    buf[0] = '\0';
    for (int i = 0; i < NKEYS; i++)
        if (strcmp(keys[i].key, key) == 0) {
            snprintf(buf, n, " (did you mean %s.%s?)", keys[i].section, keys[i].key);
            return;
        }
    snprintf(typed, sizeof typed, "%s.%s", section, key);
    for (int i = 0; i < NKEYS; i++) {
        snprintf(full, sizeof full, "%s.%s", keys[i].section, keys[i].key);
        int d = edit_distance(typed, full);
        /* a key of the same section is compared by its own name too */
        if (strcmp(keys[i].section, section) == 0) {
            int dk = edit_distance(key, keys[i].key);
            if (dk < d && near_name(keys[i].key, dk))
                d = dk;
        }
        if (d < best)
            best = d, bi = i;
    }
    if (bi < 0)
        return;
    snprintf(full, sizeof full, "%s.%s", keys[bi].section, keys[bi].key);
    if (near_name(full, best))
        snprintf(buf, n, " (did you mean %s?)", full);
}

/* Why section.key is not a settable key (unknown section/key); msg gets it. */
static int lookup(const char *section, const char *key, char *msg, size_t n)
{
    char hint[128];
    if (strcmp(section, DERIVED_SECTION) == 0) {
        snprintf(msg, n, "[derived] values are computed, not set");
        return -1;
    }
    if (!is_section(section)) {
        suggest_section(hint, sizeof hint, section);
        snprintf(msg, n, "unknown section [%s]%s", section, hint);
        return -1;
    }
    int i = find_key(section, key);
    if (i < 0) {
        suggest_key(hint, sizeof hint, section, key);
        snprintf(msg, n, "unknown key %s in [%s]%s", key, section, hint);
    }
    return i;
}

/* ---- key-level access for file loaders (src/io/scenario_ini.c) ------- */

int cpd_scenario_key_count(void)
{
    return NKEYS;
}

int cpd_scenario_key_index(const char *section, const char *key, char *why, size_t n)
{
    return lookup(section, key, why, n);
}

int cpd_scenario_key_is_mesh(int index)
{
    return index >= 0 && index < NKEYS && (keys[index].flags & KF_MESH) != 0;
}

int cpd_scenario_key_apply(cpd_scenario *sc, int index, const char *value, char *why, size_t n)
{
    if (index < 0 || index >= NKEYS) {
        snprintf(why, n, "no such key");
        return 0;
    }
    cpd_scenario tmp = *sc;
    if (!apply_value(&tmp, &keys[index], value, why, n))
        return 0;
    *sc = tmp;
    return 1;
}

int cpd_scenario_key_limits(int index, double *lo, double *hi)
{
    if (index < 0 || index >= NKEYS || (keys[index].type != KT_DOUBLE && keys[index].type != KT_INT))
        return 0;
    const key_def *k = &keys[index];
    *lo = (k->flags & KF_MIN_OPEN) ? nextafter(k->min, HUGE_VAL) : k->min;
    *hi = (k->flags & KF_MAX_OPEN) ? nextafter(k->max, -HUGE_VAL) : k->max;
    return 1;
}

void cpd_scenario_key_text(const cpd_scenario *sc, int index, char *buf, size_t n)
{
    char value[4 * LIST_TEXT_MAX];
    if (index < 0 || index >= NKEYS) {
        snprintf(buf, n, "?");
        return;
    }
    format_value(value, sizeof value, sc, &keys[index]);
    snprintf(buf, n, "%s.%s = %s", keys[index].section, keys[index].key, value);
}

int cpd_scenario_mesh_ok(const cpd_scenario *sc, char *why, size_t n)
{
    return check_mesh(sc, why, n);
}

void cpd_scenario_suggest_key(char *buf, size_t n, const char *section, const char *key)
{
    suggest_key(buf, n, section, key);
}

/* ---- --set ------------------------------------------------------------ */

cpd_status cpd_scenario_set(cpd_scenario *sc, const char *assignment, const char *origin)
{
    char text[256], why[400], hint[96];
    const char *who = origin && origin[0] ? origin : "--set";
    if (!assignment)
        assignment = "";
    if (strlen(assignment) >= sizeof text)
        return cpd_error(CPD_ERR_INPUT, "%s %.60s...: assignment too long", who, assignment);
    /* trim the whole assignment, then split at the first '=' and the first '.' */
    const char *a = skip_space(assignment);
    snprintf(text, sizeof text, "%.*s", (int)trimmed_len(a, strlen(a)), a);
    char *eq = strchr(text, '=');
    if (!eq)
        return cpd_error(CPD_ERR_INPUT, "%s %s: expected section.key=value", who, text);
    char *value = (char *)skip_space(eq + 1);
    *eq = '\0';
    text[trimmed_len(text, strlen(text))] = '\0';
    char *dot = strchr(text, '.');
    if (!dot || dot == text || dot[1] == '\0') {
        suggest_key(hint, sizeof hint, "", dot ? dot + 1 : text);
        return cpd_error(CPD_ERR_INPUT, "%s %s=%s: expected section.key=value%s", who, text, value, hint);
    }
    *dot = '\0';
    const char *section = text, *key = dot + 1;
    int i = lookup(section, key, why, sizeof why);
    if (i < 0)
        return cpd_error(CPD_ERR_INPUT, "%s %s.%s=%s: %s", who, section, key, value, why);
    cpd_scenario tmp = *sc;
    /* the single value only: combinations (the mesh's node count, the heater window, ...)
     * are checked by cpd_scenario_validate on the final scenario, so the order of the
     * assignments does not matter */
    if (!apply_value(&tmp, &keys[i], value, why, sizeof why))
        return cpd_error(CPD_ERR_INPUT, "%s %s.%s=%s: %s", who, section, key, value, why);
    *sc = tmp;
    return cpd_ok();
}

/* ---- validation ------------------------------------------------------- */

/* "scenario: section.key = value: why" */
static cpd_status key_error(const cpd_scenario *sc, const char *section, const char *key, const char *why)
{
    char value[4 * LIST_TEXT_MAX] = "?";
    int i = find_key(section, key);
    if (i >= 0)
        format_value(value, sizeof value, sc, &keys[i]);
    return cpd_error(CPD_ERR_INPUT, "scenario: %s.%s = %s: %s", section, key, value, why);
}

cpd_status cpd_scenario_validate(const cpd_scenario *sc)
{
    char why[400];
    /* every single value again: a scenario built in code skips the parser */
    for (int i = 0; i < NKEYS; i++)
        if (!check_value(sc, &keys[i], why, sizeof why))
            return key_error(sc, keys[i].section, keys[i].key, why);
    /* cross-key consistency: only true impossibilities */
    if (!(sc->theta_min_deg < sc->theta_max_deg))
        return key_error(sc, "heater", "theta_max_deg",
                         "the heated window needs theta_min_deg < theta_max_deg");
    if (sc->conv_model == CPD_CONV_FIXED && isnan(sc->h_W_m2K))
        return key_error(sc, "convection", "h_W_m2K", "convection.model = fixed needs convection.h_W_m2K");
    if (isnan(sc->T_min_C) != isnan(sc->T_max_C))
        return key_error(sc, "output", isnan(sc->T_min_C) ? "T_min_C" : "T_max_C",
                         "set both ends of the colour range, or neither (auto)");
    if (!isnan(sc->T_min_C) && !(sc->T_min_C < sc->T_max_C))
        return key_error(sc, "output", "T_max_C", "the colour range needs T_min_C < T_max_C");
    /* the ends of a range are used only by a fixed range: never silently ignored */
    if ((sc->T_range == CPD_RANGE_FIXED) == isnan(sc->T_min_C))
        return key_error(sc, "output", "T_range",
                         sc->T_range == CPD_RANGE_FIXED
                             ? "a fixed colour range needs output.T_min_C and output.T_max_C"
                             : "output.T_min_C/T_max_C set a colour range only with output.T_range = fixed");
    if (sc->M_range == CPD_RANGE_FIXED && isnan(sc->M_max_A_m))
        return key_error(sc, "output", "M_range", "a fixed |M| colour range needs output.M_max_A_m");
    if (sc->M_range != CPD_RANGE_FIXED && (!isnan(sc->M_max_A_m) || !isnan(sc->M_min_A_m)))
        return key_error(sc, "output", "M_range",
                         "output.M_min_A_m/M_max_A_m set a colour range only with output.M_range = fixed");
    if (!isnan(sc->M_min_A_m) && !(sc->M_min_A_m < sc->M_max_A_m))
        return key_error(sc, "output", "M_max_A_m", "the |M| colour range needs M_min_A_m < M_max_A_m");
    if (!(sc->dt_s <= sc->t_end_s))
        return key_error(sc, "time", "dt_s", "the time step must not exceed time.t_end_s");
    if (!(sc->t_end_s / sc->dt_s <= MAX_STEPS)) {
        snprintf(why, sizeof why,
                 "t_end_s / dt_s = %.3g steps; at most %.0e allowed (shorten t_end_s or raise dt_s)",
                 sc->t_end_s / sc->dt_s, MAX_STEPS);
        return key_error(sc, "time", "t_end_s", why);
    }
    if (!check_mesh(sc, why, sizeof why))
        return key_error(sc, "mesh", "nr", why);
    /* frames at k / fps, one step at most each: a second frame in one step would repeat it */
    if (!(sc->fps * sc->dt_s <= 1.0 + 1e-12)) {
        snprintf(why, sizeof why,
                 "%g frames per simulated second is more than one per time step (1 / dt_s = %g)", sc->fps,
                 1.0 / sc->dt_s);
        return key_error(sc, "output", "fps", why);
    }
    return cpd_ok();
}

/* ---- writing ---------------------------------------------------------- */

int cpd_scenario_write(const cpd_scenario *sc, FILE *f)
{
    char value[4 * LIST_TEXT_MAX];
    fprintf(f, "; curiepend scenario (docs/model.md section 8): every key, units in the names\n");
    for (int i = 0; i < NKEYS; i++) {
        const key_def *k = &keys[i];
        if (i == 0 || strcmp(k->section, keys[i - 1].section) != 0)
            fprintf(f, "%s[%s]\n", i ? "\n" : "", k->section);
        if (k->unit[0])
            fprintf(f, "; %s [%s]\n", k->help, k->unit);
        else
            fprintf(f, "; %s\n", k->help);
        if (k->type == KT_DOUBLE && (k->flags & KF_UNSET) && isnan(dget(sc, k))) {
            fprintf(f, "; %s = (unset)\n", k->key);
            continue;
        }
        format_value(value, sizeof value, sc, k);
        fprintf(f, "%s = %s\n", k->key, value);
    }
    return ferror(f) ? -1 : 0;
}
