/* Scenarios (docs/model.md §8): defaults, every key name, write -> load round trip,
 * every error class with file:line/key/value in the message, --set, [derived],
 * number syntax (fractions; nan/inf/hex rejected), validation, example files. */
#include "curiepend/scenario_ini.h"
#include "curiepend/grid.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "check.h"

#define MEDIA CPD_SOURCE_DIR "/media/scenarios/"

static char tmp_path[512];

/* Write text to CPD_TEST_TMP/name; returns the path (static buffer). */
static const char *write_file(const char *name, const char *text)
{
    snprintf(tmp_path, sizeof tmp_path, "%s/%s", CPD_TEST_TMP, name);
    FILE *f = fopen(tmp_path, "wb");
    if (!f) {
        fprintf(stderr, "cannot write %s: %s\n", tmp_path, strerror(errno));
        exit(1);
    }
    fputs(text, f);
    fclose(f);
    return tmp_path;
}

static int contains(const char *hay, const char *needle)
{
    return strstr(hay, needle) != NULL;
}

static int same(const cpd_scenario *a, const cpd_scenario *b)
{
    return memcmp(a, b, sizeof *a) == 0;
}

/* ---- defaults: the values of docs/model.md §8 and the task's project keys ---- */
static void test_defaults(void)
{
    cpd_scenario s;
    memset(&s, 0xab, sizeof s);
    cpd_scenario_defaults(&s);
    CHECK(s.rod_length_m == 0.1, "rod_length_m %g", s.rod_length_m);
    CHECK(s.mass_kg == 0.124, "mass_kg %g", s.mass_kg);
    CHECK(s.damping_kg_m2_s == 0.005, "damping %g", s.damping_kg_m2_s);
    CHECK(isnan(s.inertia_kg_m2), "inertia auto");
    CHECK(s.gravity_m_s2 == 9.81, "g");
    CHECK(s.theta0_deg == 30.0 && s.omega0_rad_s == 0.0 && s.locked == 0, "initial state");
    CHECK(s.radius_m == 0.015 && s.density_kg_m3 == 8765 && s.heat_capacity_J_kgK == 555 &&
              s.conductivity_W_mK == 65 && s.emissivity == 0.8 && s.T0_C == 357.8,
          "bob");
    CHECK(s.Tc_C == 358 && s.beta == 0.36 && s.Ms0_A_m == 5.1e5, "magnetization");
    CHECK(s.demag_factor == 1.0 / 3.0, "demag %.17g", s.demag_factor);
    CHECK(s.tolerance == 1e-12, "tolerance");
    CHECK(s.size_x_m == 0.05 && s.size_y_m == 0.05 && s.size_z_m == 0.05, "magnet size");
    CHECK(s.remanence_T == 1.2 && s.direction == 2, "Br, +y");
    CHECK(strcmp(cpd_direction_name(s.direction), "+y") == 0, "direction name");
    CHECK(s.angle_deg == 30 && s.tilt_deg == 0 && s.gap_m == 0.01, "magnet pose");
    CHECK(s.power_W == 50 && s.theta_min_deg == 20 && s.theta_max_deg == 40, "heater");
    CHECK(s.conv_model == CPD_CONV_LOCAL && isnan(s.h_W_m2K), "convection");
    CHECK(s.ambient_T_C == 25, "ambient");
    CHECK(s.air_density_kg_m3 == 1.1614 && s.air_viscosity_Pa_s == 1.846e-5 &&
              s.air_heat_capacity_J_kgK == 1007 && s.air_conductivity_W_mK == 0.0263,
          "air");
    CHECK(s.dt_s == 0.001 && s.t_end_s == 20, "time");
    CHECK(s.nr == 9 && s.ngamma == 13 && s.nphi == 24, "mesh %d %d %d", s.nr, s.ngamma, s.nphi);
    CHECK(s.picard_max == 1 && s.picard_tol_K == 1e-6 && s.cg_rtol == 1e-11, "solver");
    CHECK(s.trace_every == 1 && s.fps == 30 && s.width_px == 1280 && s.height_px == 720 && s.png_level == 1 &&
              s.layout == CPD_LAYOUT_SPLIT && s.cutaway == 0,
          "output");
    CHECK(isnan(s.T_min_C) && isnan(s.T_max_C) && isnan(s.M_max_A_m), "colour ranges auto");
    cpd_status st = cpd_scenario_validate(&s);
    CHECK(st.code == CPD_OK, "defaults validate: %s", st.msg);
    /* padding is zeroed: two default structs are byte-identical */
    cpd_scenario t;
    memset(&t, 0x5c, sizeof t);
    cpd_scenario_defaults(&t);
    CHECK(same(&s, &t), "defaults are deterministic bytes");
    CHECK(strcmp(cpd_conv_model_name(CPD_CONV_CENTER), "center") == 0 &&
              strcmp(cpd_layout_name(CPD_LAYOUT_MAGNETIZATION), "magnetization") == 0 &&
              strcmp(cpd_direction_name(5), "-z") == 0,
          "enum names");
}

/* ---- every key name of docs/model.md §8 maps to its field (via --set) ---- */
typedef struct {
    const char *assign;
    size_t off;
    char type; /* 'd' double, 'i' int (also bool/enum) */
    double want;
} key_case;

#define KD(a, f, w)                          \
    {                                        \
        a, offsetof(cpd_scenario, f), 'd', w \
    }
#define KI(a, f, w)                          \
    {                                        \
        a, offsetof(cpd_scenario, f), 'i', w \
    }
static const key_case every_key[] = {
    KD("pendulum.rod_length_m=0.2", rod_length_m, 0.2),
    KD("pendulum.mass_kg=0.5", mass_kg, 0.5),
    KD("pendulum.damping_kg_m2_s=0", damping_kg_m2_s, 0),
    KD("pendulum.inertia_kg_m2=0.0021", inertia_kg_m2, 0.0021),
    KD("pendulum.gravity_m_s2=1.62", gravity_m_s2, 1.62),
    KD("pendulum.theta0_deg=-12.5", theta0_deg, -12.5),
    KD("pendulum.omega0_rad_s=-1/4", omega0_rad_s, -0.25),
    KI("pendulum.locked=yes", locked, 1),
    KD("bob.radius_m=0.02", radius_m, 0.02),
    KD("bob.density_kg_m3=8900", density_kg_m3, 8900),
    KD("bob.heat_capacity_J_kgK=444", heat_capacity_J_kgK, 444),
    KD("bob.conductivity_W_mK=90.7", conductivity_W_mK, 90.7),
    KD("bob.emissivity=0", emissivity, 0),
    KD("bob.T0_C=25", T0_C, 25),
    KD("magnetization.Tc_C=354", Tc_C, 354),
    KD("magnetization.beta=0.5", beta, 0.5),
    KD("magnetization.Ms0_A_m=4.9e5", Ms0_A_m, 4.9e5),
    KD("magnetization.demag_factor=0", demag_factor, 0),
    KD("magnetization.tolerance=1e-9", tolerance, 1e-9),
    KD("magnet.size_x_m=0.04", size_x_m, 0.04),
    KD("magnet.size_y_m=0.03", size_y_m, 0.03),
    KD("magnet.size_z_m=0.02", size_z_m, 0.02),
    KD("magnet.remanence_T=0", remanence_T, 0),
    KI("magnet.direction=-z", direction, 5),
    KD("magnet.angle_deg=-30", angle_deg, -30),
    KD("magnet.tilt_deg=15", tilt_deg, 15),
    KD("magnet.gap_m=0.015", gap_m, 0.015),
    KD("heater.power_W=0", power_W, 0),
    KD("heater.theta_min_deg=-5", theta_min_deg, -5),
    KD("heater.theta_max_deg=5", theta_max_deg, 5),
    KI("convection.model=fixed", conv_model, CPD_CONV_FIXED),
    KD("convection.h_W_m2K=12.5", h_W_m2K, 12.5),
    KD("ambient.T_C=20", ambient_T_C, 20),
    KD("air.density_kg_m3=1.2", air_density_kg_m3, 1.2),
    KD("air.viscosity_Pa_s=1.8e-5", air_viscosity_Pa_s, 1.8e-5),
    KD("air.heat_capacity_J_kgK=1005", air_heat_capacity_J_kgK, 1005),
    KD("air.conductivity_W_mK=0.025", air_conductivity_W_mK, 0.025),
    KD("time.dt_s=0.0005", dt_s, 0.0005),
    KD("time.t_end_s=3", t_end_s, 3),
    KI("mesh.nr=7", nr, 7),
    KI("mesh.ngamma=9", ngamma, 9),
    KI("mesh.nphi=16", nphi, 16),
    KI("solver.picard_max=5", picard_max, 5),
    KD("solver.picard_tol_K=1e-8", picard_tol_K, 1e-8),
    KD("solver.cg_rtol=1e-10", cg_rtol, 1e-10),
    KI("output.trace_every=10", trace_every, 10),
    KD("output.fps=60", fps, 60),
    KI("output.width_px=640", width_px, 640),
    KI("output.height_px=480", height_px, 480),
    KI("output.png_level=9", png_level, 9),
    KI("output.layout=temperature", layout, CPD_LAYOUT_TEMPERATURE),
    KI("output.cutaway=xz", cutaway, CPD_CUTAWAY_XZ),
    KI("output.T_range=fixed", T_range, CPD_RANGE_FIXED),
    KD("output.T_min_C=100", T_min_C, 100),
    KD("output.T_max_C=400", T_max_C, 400),
    KI("output.M_range=fixed", M_range, CPD_RANGE_FIXED),
    KD("output.M_min_A_m=1e3", M_min_A_m, 1e3),
    KD("output.M_max_A_m=3e5", M_max_A_m, 3e5),
};
enum { NEVERY = (int)(sizeof every_key / sizeof every_key[0]) };

static void set_every_key(cpd_scenario *s)
{
    for (int i = 0; i < NEVERY; i++) {
        const key_case *kc = &every_key[i];
        cpd_scenario before = *s;
        cpd_status st = cpd_scenario_set(s, kc->assign, "--set");
        CHECK(st.code == CPD_OK, "%s: %s", kc->assign, st.msg);
        const char *p = (const char *)s + kc->off;
        double got =
            kc->type == 'd' ? *(const double *)(const void *)p : (double)*(const int *)(const void *)p;
        CHECK(got == kc->want, "%s: field got %.17g want %.17g", kc->assign, got, kc->want);
        /* exactly one field changed: compare everything else with `before` */
        size_t sz = kc->type == 'd' ? sizeof(double) : sizeof(int);
        memcpy((char *)&before + kc->off, p, sz);
        CHECK(same(&before, s), "%s changed another field", kc->assign);
    }
}

static void test_every_key(void)
{
    cpd_scenario s;
    cpd_scenario_defaults(&s);
    set_every_key(&s);
    /* the table above names 56 keys; nothing in the struct was left at its default
     * except by accident of the chosen values */
    cpd_scenario d;
    cpd_scenario_defaults(&d);
    CHECK(!same(&s, &d), "set changed the scenario");
    cpd_status st = cpd_scenario_validate(&s);
    CHECK(st.code == CPD_OK, "every-key scenario validates: %s", st.msg);
}

/* ---- write -> load ---- */

/* write s to a file, load it over `base`, return the loaded scenario */
static cpd_status write_and_load(const cpd_scenario *s, const cpd_scenario *base, const char *name,
                                 cpd_scenario *out)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", CPD_TEST_TMP, name);
    FILE *f = fopen(path, "w");
    CHECK(f != NULL, "open %s", path);
    if (!f)
        return cpd_error(CPD_ERR_RUNTIME, "no file");
    int rc = cpd_scenario_write(s, f);
    CHECK(rc == 0, "write rc %d", rc);
    fclose(f);
    *out = *base;
    return cpdio_scenario_load(out, path);
}

static uint64_t lcg_state = 0x853c49e6748fea9bULL;
static double lcg_unit(void)
{
    lcg_state = lcg_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(lcg_state >> 11) * (1.0 / 9007199254740992.0);
}

static void test_round_trip(void)
{
    cpd_scenario d, s, got, other;
    cpd_scenario_defaults(&d);
    cpd_status st = write_and_load(&d, &d, "defaults.ini", &got);
    CHECK(st.code == CPD_OK, "load defaults: %s", st.msg);
    CHECK(same(&d, &got), "defaults round trip");

    /* every key changed; loaded over the defaults and over another scenario */
    s = d;
    set_every_key(&s);
    st = write_and_load(&s, &d, "every.ini", &got);
    CHECK(st.code == CPD_OK, "load every: %s", st.msg);
    CHECK(same(&s, &got), "every-key round trip");
    other = d;
    cpd_scenario_set(&other, "magnet.gap_m=0.03", "--set");
    cpd_scenario_set(&other, "mesh.nphi=5", "--set");
    cpd_scenario_set(&other, "convection.h_W_m2K=3", "--set");
    st = write_and_load(&s, &other, "every2.ini", &got);
    CHECK(st.code == CPD_OK && same(&s, &got), "every-key file loaded over another scenario");

    /* `curiepend config` output: written scenario + [derived] reads back exactly */
    {
        FILE *fc = fopen(CPD_TEST_TMP "/config.ini", "w");
        CHECK(fc != NULL, "open config.ini");
        if (fc) {
            cpd_scenario_write(&s, fc);
            fputs("\n[derived]\nL_m = 0.115\ninertia_kg_m2 = 0.00165\nmagnet_center_x_m = 0.07\n"
                  "magnet_center_y_m = -0.12\nbob_volume_m3 = 1.4e-05\nnodes = 2905\n",
                  fc);
            fclose(fc);
        }
        got = d;
        st = cpdio_scenario_load(&got, CPD_TEST_TMP "/config.ini");
        CHECK(st.code == CPD_OK && same(&s, &got), "config output with [derived] reads back: %s", st.msg);
    }

    /* awkward doubles: shortest repr must still be exact */
    s = d;
    s.mass_kg = 0.1 + 0.2;
    s.rod_length_m = nextafter(0.1, 1.0);
    s.damping_kg_m2_s = 5e-324;             /* subnormal */
    s.gravity_m_s2 = nextafter(100.0, 0.0); /* the largest accepted values */
    s.omega0_rad_s = -DBL_MIN;
    s.theta0_deg = -1.0 / 3.0;
    s.inertia_kg_m2 = nextafter(2.9e-3, 0.0);
    s.M_max_A_m = 123456789.123456789;
    s.h_W_m2K = 0.0;
    s.Ms0_A_m = nextafter(1e7, 0.0);
    st = write_and_load(&s, &d, "awkward.ini", &got);
    CHECK(st.code == CPD_OK, "load awkward: %s", st.msg);
    CHECK(same(&s, &got), "awkward doubles round trip");

    /* random doubles over many magnitudes in the double-valued positive keys */
    int bad = 0;
    for (int rep = 0; rep < 200; rep++) {
        s = d;
        /* log-uniform over each key's range (scenario.c), every bit of the mantissa random */
        struct {
            double *f, lo, hi;
        } f[] = { { &s.rod_length_m, 1e-6, 10 }, { &s.mass_kg, 1e-2, 1e3 },
                  { &s.radius_m, 1e-3, 0.1 },    { &s.density_kg_m3, 100, 3e4 },
                  { &s.gap_m, 1e-5, 10 },        { &s.air_viscosity_Pa_s, 1e-6, 1e-2 },
                  { &s.Ms0_A_m, 1e-6, 1e7 },     { &s.T0_C, 1e-6, 3000 } };
        for (size_t i = 0; i < sizeof f / sizeof f[0]; i++)
            *f[i].f = f[i].lo * pow(f[i].hi / f[i].lo, lcg_unit());
        s.emissivity = lcg_unit();
        s.demag_factor = lcg_unit();
        st = write_and_load(&s, &d, "random.ini", &got);
        if (st.code != CPD_OK || !same(&s, &got)) {
            if (!bad)
                fprintf(stderr, "random round trip rep %d: %s\n", rep, st.msg);
            bad++;
        }
    }
    CHECK(bad == 0, "%d of 200 random scenarios did not round-trip", bad);

    /* the written text: auto, unset h as a comment, set h as a key */
    FILE *f = fopen(CPD_TEST_TMP "/defaults.ini", "r");
    char text[16384];
    size_t n = f ? fread(text, 1, sizeof text - 1, f) : 0;
    if (f)
        fclose(f);
    text[n] = '\0';
    CHECK(contains(text, "\ninertia_kg_m2 = auto\n"), "inertia written as auto");
    CHECK(contains(text, "\nM_max_A_m = auto\n"), "M_max written as auto");
    CHECK(contains(text, "\n; h_W_m2K = (unset)\n"), "unset h written as a comment");
    CHECK(!contains(text, "\nh_W_m2K"), "unset h not written as a key");
    CHECK(contains(text, "\ndemag_factor = 0.3333333333333333\n"), "1/3 shortest form");
    CHECK(contains(text, "\ndt_s = 0.001\n") && contains(text, "\nMs0_A_m = 510000\n"), "short forms");
    CHECK(contains(text, "\n[magnet]\n") && contains(text, "\ndirection = +y\n"), "magnet section");
    int lines = 0, longest = 0, len = 0;
    for (const char *p = text; *p; p++) {
        if (*p == '\n') {
            lines++;
            if (len > longest)
                longest = len;
            len = 0;
        } else {
            len++;
        }
    }
    printf("defaults.ini: %d lines, longest %d characters\n", lines, longest);
    CHECK(longest < 120, "written lines stay short (%d)", longest);
    FILE *f2 = fopen(CPD_TEST_TMP "/every.ini", "r");
    n = f2 ? fread(text, 1, sizeof text - 1, f2) : 0;
    if (f2)
        fclose(f2);
    text[n] = '\0';
    CHECK(contains(text, "\nh_W_m2K = 12.5\n") && contains(text, "\nmodel = fixed\n"), "h written when set");
    CHECK(contains(text, "\nlocked = true\n") && contains(text, "\ncutaway = xz\n"), "bools");
}

/* ---- error classes: code, file, line, key, value in the message ---- */
static void expect_file_error(const char *name, const char *text, int line, const char *key,
                              const char *value, const char *also)
{
    cpd_scenario s, before;
    cpd_scenario_defaults(&s);
    before = s;
    const char *path = write_file(name, text);
    char where[600];
    snprintf(where, sizeof where, "%s:%d: ", path, line);
    cpd_status st = cpdio_scenario_load(&s, path);
    CHECK(st.code == CPD_ERR_INPUT, "%s: code %d (%s)", name, st.code, st.msg);
    CHECK(strncmp(st.msg, where, strlen(where)) == 0, "%s: want prefix '%s', got '%s'", name, where, st.msg);
    CHECK(!key || contains(st.msg, key), "%s: key %s missing in '%s'", name, key, st.msg);
    CHECK(!value || contains(st.msg, value), "%s: value %s missing in '%s'", name, value, st.msg);
    CHECK(!also || contains(st.msg, also), "%s: '%s' missing in '%s'", name, also, st.msg);
    CHECK(same(&s, &before), "%s: failed load changed the scenario", name);
}

static void test_file_errors(void)
{
    expect_file_error("range.ini", "[magnet]\nangle_deg = 20\n\n; a comment\ngap_m = -0.01\n", 5,
                      "magnet.gap_m = -0.01", "-0.01", "must be in [1e-05, 10] (m)");
    expect_file_error("section.ini", "[pendulum]\nmass_kg = 0.1\n[magnit]\ngap_m = 0.02\n", 4, "magnit.gap_m",
                      "0.02", "did you mean [magnet]?");
    expect_file_error("key.ini", "[magnet]\ngapm = 0.02\n", 2, "magnet.gapm", "0.02",
                      "did you mean magnet.gap_m?");
    expect_file_error("key2.ini", "[bob]\nT_C = 30\n", 2, "bob.T_C", "30", "ambient.T_C");
    expect_file_error("key3.ini", "[magnet]\nsize_m = 0.02\n", 2, "magnet.size_m", "0.02", "unknown key");
    expect_file_error("key4.ini", "[magnet]\ncolour = red\n", 2, "magnet.colour", "red", "unknown key");
    {
        cpd_scenario s0;
        cpd_scenario_defaults(&s0);
        cpd_status st0 = cpdio_scenario_load(&s0, CPD_TEST_TMP "/key4.ini");
        CHECK(!contains(st0.msg, "did you mean"), "no suggestion for a far name: %s", st0.msg);
    }
    expect_file_error("dup.ini", "[magnet]\ngap_m = 0.02\n[bob]\nradius_m=0.01\n[magnet]\ngap_m = 0.03\n", 6,
                      "magnet.gap_m", "0.03", "line 2");
    expect_file_error("noeq.ini", "[magnet]\ngap_m 0.02\n", 2, NULL, "gap_m 0.02", "malformed");
    expect_file_error("bracket.ini", "[magnet\ngap_m = 0.02\n", 1, NULL, "[magnet", "malformed");
    expect_file_error("noname.ini", "[magnet]\n= 0.02\n", 2, NULL, "0.02", "malformed");
    expect_file_error("empty.ini", "[time]\ndt_s =\n", 2, "time.dt_s", NULL, "empty value");
    expect_file_error("outside.ini", "gap_m = 0.02\n[magnet]\n", 1, "gap_m", "0.02", "magnet.gap_m");
    expect_file_error("bad_num.ini", "[time]\ndt_s = 0.001s\n", 2, "time.dt_s", "0.001s", "not a number");
    expect_file_error("nan.ini", "[time]\nt_end_s = nan\n", 2, "time.t_end_s", "nan", "not a number");
    expect_file_error("inf.ini", "[bob]\nradius_m = inf\n", 2, "bob.radius_m", "inf", NULL);
    expect_file_error("ninf.ini", "[pendulum]\nomega0_rad_s = -Infinity\n", 2, "pendulum.omega0_rad_s",
                      "-Infinity", NULL);
    expect_file_error("hex.ini", "[magnet]\ngap_m = 0x1p-6\n", 2, "magnet.gap_m", "0x1p-6", NULL);
    expect_file_error("huge.ini", "[bob]\nradius_m = 1e999\n", 2, "bob.radius_m", "1e999", "range");
    expect_file_error("tiny.ini", "[bob]\nradius_m = 1e-400\n", 2, "bob.radius_m", "1e-400", "range");
    expect_file_error("div0.ini", "[magnetization]\ndemag_factor = 1/0\n", 2, "magnetization.demag_factor",
                      "1/0", "fraction");
    expect_file_error("frac3.ini", "[magnetization]\ndemag_factor = 1/3/4\n", 2, "magnetization.demag_factor",
                      "1/3/4", NULL);
    expect_file_error("frac_range.ini", "[magnetization]\ndemag_factor = 4/3\n", 2,
                      "magnetization.demag_factor", "4/3", "[0, 1]");
    expect_file_error("int.ini", "[mesh]\nnr = 2.5\n", 2, "mesh.nr", "2.5", "integer");
    expect_file_error("int_big.ini", "[output]\ntrace_every = 99999999999\n", 2, "output.trace_every",
                      "99999999999", "integer");
    expect_file_error("int_range.ini", "[solver]\npicard_max = 51\n", 2, "solver.picard_max", "51",
                      "[1, 50]");
    expect_file_error("bool.ini", "[pendulum]\nlocked = maybe\n", 2, "pendulum.locked", "maybe",
                      "true/false");
    expect_file_error("enum.ini", "[magnet]\ndirection = up\n", 2, "magnet.direction", "up",
                      "+x, -x, +y, -y, +z, -z");
    expect_file_error("enum2.ini", "[convection]\nmodel = global\n", 2, "convection.model", "global",
                      "local, center, fixed");
    expect_file_error("auto.ini", "[bob]\nradius_m = auto\n", 2, "bob.radius_m", "auto", NULL);
    expect_file_error("T0.ini", "[bob]\nT0_C = -300\n", 2, "bob.T0_C", "-300", "[-250, 3000]");
    expect_file_error("emis.ini", "[bob]\nemissivity = 1.5\n", 2, "bob.emissivity", "1.5", "[0, 1]");
    expect_file_error("tol.ini", "[magnetization]\ntolerance = 0\n", 2, "magnetization.tolerance", "0",
                      "[1e-15, 0.001]");
    expect_file_error("cg.ini", "[solver]\ncg_rtol = 1e-17\n", 2, "solver.cg_rtol", "1e-17", NULL);
    expect_file_error("fps.ini", "[output]\nfps = 1001\n", 2, "output.fps", "1001", NULL);
    expect_file_error("px.ini", "[output]\nwidth_px = 63\n", 2, "output.width_px", "63", "[64, 8192]");
    expect_file_error("png.ini", "[output]\npng_level = 10\n", 2, "output.png_level", "10", NULL);
    /* absurd meshes: alone, and as a combination reported at the last mesh line */
    expect_file_error("mesh_abs.ini", "[mesh]\nnr = 100000000\n", 2, "mesh.nr", "100000000", NULL);
    expect_file_error("mesh_big.ini", "[mesh]\nnr = 100000\nngamma = 13\n", 3, "mesh.ngamma", "13",
                      "2000000");
    expect_file_error("mesh_min.ini", "[mesh]\nnphi = 2\n", 2, "mesh.nphi", "2", ">= 3");
    /* the first error wins, whichever kind */
    expect_file_error("first.ini", "[time]\ndt_s = -1\nbroken line\n", 2, "time.dt_s", "-1", NULL);
    expect_file_error("first2.ini", "[time]\nbroken line\ndt_s = -1\n", 2, NULL, "broken line", NULL);
    /* an over-long line (inih's 200-byte buffer must not split it into two lines) */
    char longline[400];
    snprintf(longline, sizeof longline, "[magnet]\n; %0300d\ngap_m = 0.02\n", 0);
    expect_file_error("long.ini", longline, 2, NULL, NULL, "too long");
    /* derived is output only: --set refuses it (files skip it, below) */
    cpd_scenario s;
    cpd_scenario_defaults(&s);
    cpd_status st = cpd_scenario_set(&s, "derived.nodes=5", "--set");
    CHECK(st.code == CPD_ERR_INPUT && contains(st.msg, "derived"), "set derived: %s", st.msg);

    /* unreadable files name the path and the system's reason */
    st = cpdio_scenario_load(&s, CPD_TEST_TMP "/does_not_exist.ini");
    CHECK(st.code == CPD_ERR_INPUT && contains(st.msg, CPD_TEST_TMP "/does_not_exist.ini") &&
              contains(st.msg, strerror(ENOENT)),
          "missing file: %s", st.msg);
    st = cpdio_scenario_load(&s, CPD_TEST_TMP);
    CHECK(st.code == CPD_ERR_INPUT && contains(st.msg, CPD_TEST_TMP) && contains(st.msg, strerror(EISDIR)),
          "directory: %s", st.msg);
    st = cpdio_scenario_load(&s, "");
    CHECK(st.code == CPD_ERR_INPUT, "empty path: %s", st.msg);
    printf("sample messages:\n  %s\n", st.msg);
    st = cpdio_scenario_load(&s, write_file("show1.ini", "[magnet]\ngap_m = -0.01\n"));
    printf("  %s\n", st.msg);
    st = cpdio_scenario_load(&s, write_file("show2.ini", "[magnet]\ngapm = 0.01\n"));
    printf("  %s\n", st.msg);
    st = cpdio_scenario_load(&s, write_file("show3.ini", "[mesh]\nnr = 100000\n"));
    printf("  %s\n", st.msg);
}

/* ---- files that must load ---- */
static void test_file_ok(void)
{
    cpd_scenario d, s;
    cpd_scenario_defaults(&d);

    /* [derived] is skipped entirely: unknown keys, garbage, duplicates */
    s = d;
    cpd_status st =
        cpdio_scenario_load(&s, write_file("derived.ini", "[magnet]\ngap_m = 0.02\n[derived]\nL_m = 0.115\n"
                                                          "nodes = 2905\nnodes = 3\nwhatever = not a number\n"
                                                          "gap_m =\n[time]\nt_end_s = 5\n"));
    CHECK(st.code == CPD_OK, "derived: %s", st.msg);
    CHECK(s.gap_m == 0.02 && s.t_end_s == 5, "keys around [derived] applied");
    s.gap_m = d.gap_m;
    s.t_end_s = d.t_end_s;
    CHECK(same(&s, &d), "[derived] changed nothing");

    /* comments, inline comments, blank lines, indentation, CRLF, spacing, case */
    s = d;
    st = cpdio_scenario_load(&s, write_file("layout.ini",
                                            "\xef\xbb\xbf; leading BOM and comment\r\n# hash comment\r\n"
                                            "[magnet]\r\n  gap_m=0.015 ; inline\r\n\tdirection = X\r\n"
                                            "\r\n[pendulum]\r\n    locked = ON\r\n  mass_kg   :  0.2\r\n"
                                            "[magnetization]\ndemag_factor = 1 / 4\n"));
    CHECK(st.code == CPD_OK, "layout: %s", st.msg);
    CHECK(s.gap_m == 0.015 && s.direction == 0 && s.locked == 1 && s.mass_kg == 0.2 && s.demag_factor == 0.25,
          "layout values %g %d %d %g %g", s.gap_m, s.direction, s.locked, s.mass_kg, s.demag_factor);

    /* an empty file and a comment-only file change nothing */
    s = d;
    st = cpdio_scenario_load(&s, write_file("empty_file.ini", ""));
    CHECK(st.code == CPD_OK && same(&s, &d), "empty file: %s", st.msg);
    st = cpdio_scenario_load(&s, write_file("comments.ini", "; nothing\n\n[magnet]\n; here\n"));
    CHECK(st.code == CPD_OK && same(&s, &d), "comment file: %s", st.msg);

    /* load does not validate cross-key consistency (validate does) */
    s = d;
    st = cpdio_scenario_load(&s, write_file("inverted.ini", "[heater]\ntheta_min_deg = 50\n"));
    CHECK(st.code == CPD_OK, "inverted window loads: %s", st.msg);
    st = cpd_scenario_validate(&s);
    CHECK(st.code == CPD_ERR_INPUT && contains(st.msg, "theta_m"), "inverted window: %s", st.msg);

    /* mesh combination is checked after the whole file: order does not matter */
    s = d;
    st = cpdio_scenario_load(&s, write_file("mesh_order.ini", "[mesh]\nnr = 50000\nngamma = 3\nnphi = 3\n"));
    CHECK(st.code == CPD_OK && s.nr == 50000, "small combined mesh in any order: %s", st.msg);
}

/* ---- numbers ---- */
static void test_numbers(void)
{
    cpd_scenario s;
    cpd_scenario_defaults(&s);
    struct {
        const char *a;
        double want;
    } ok[] = {
        { "magnetization.demag_factor=1/3", 1.0 / 3.0 },
        { "magnetization.demag_factor=2/3", 2.0 / 3.0 },
        { "magnetization.demag_factor=0.5/2", 0.25 },
        { "magnetization.demag_factor=1e-1/4e-1", 0.25 },
        { "magnetization.demag_factor=+1/+7", 1.0 / 7.0 },
        { "pendulum.omega0_rad_s=-1/3", -1.0 / 3.0 },
        { "pendulum.omega0_rad_s=1/-3", -1.0 / 3.0 },
        { "pendulum.omega0_rad_s=.5", 0.5 },
        { "pendulum.omega0_rad_s=5.", 5.0 },
        { "pendulum.omega0_rad_s=-2E+1", -20.0 },
        { "pendulum.omega0_rad_s=  7  ", 7.0 },
        { "pendulum.inertia_kg_m2=AUTO", NAN },
        { "output.M_max_A_m=auto", NAN },
    };
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
        cpd_status st = cpd_scenario_set(&s, ok[i].a, "--set");
        double got = strstr(ok[i].a, "demag")     ? s.demag_factor
                     : strstr(ok[i].a, "omega0")  ? s.omega0_rad_s
                     : strstr(ok[i].a, "inertia") ? s.inertia_kg_m2
                                                  : s.M_max_A_m;
        CHECK(st.code == CPD_OK, "%s: %s", ok[i].a, st.msg);
        CHECK(isnan(ok[i].want) ? isnan(got) : got == ok[i].want, "%s: got %.17g", ok[i].a, got);
    }
    const char *bad[] = { "nan",   "NaN",   "-nan",         "inf",  "+inf", "INF", "infinity", "0x10",
                          "0x1p3", "1e",    "e5",           ".",    "-",    "+",   "1..2",     "1.2.3",
                          "1e5.5", "1/",    "/2",           "1//2", "1/0",  "0/0", "1/nan",    "1,5",
                          "1 2",   "1e400", "1e-310/1e300", "5%",   "--1",  "auto" };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char a[64];
        snprintf(a, sizeof a, "pendulum.omega0_rad_s=%s", bad[i]);
        cpd_scenario before = s;
        cpd_status st = cpd_scenario_set(&s, a, "--set");
        CHECK(st.code == CPD_ERR_INPUT, "%s accepted (%.17g)", a, s.omega0_rad_s);
        CHECK(same(&s, &before), "%s changed the scenario", a);
        char want[96];
        snprintf(want, sizeof want, "--set pendulum.omega0_rad_s=%s: ", bad[i]);
        CHECK(strncmp(st.msg, want, strlen(want)) == 0, "%s: message '%s'", a, st.msg);
    }
    /* integers: signs ok, anything else not */
    cpd_status st = cpd_scenario_set(&s, "output.trace_every=+3", "--set");
    CHECK(st.code == CPD_OK && s.trace_every == 3, "+3: %s", st.msg);
    const char *badint[] = { "3.0", "1e2", "0x10", " ", "3 4", "-", "2147483648", "0" };
    for (size_t i = 0; i < sizeof badint / sizeof badint[0]; i++) {
        char a[64];
        snprintf(a, sizeof a, "output.trace_every=%s", badint[i]);
        st = cpd_scenario_set(&s, a, "--set");
        CHECK(st.code == CPD_ERR_INPUT && s.trace_every == 3, "%s accepted", a);
    }
    /* bools and enums */
    const char *yes[] = { "true", "yes", "on", "1", "TRUE", "Yes" };
    const char *no[] = { "false", "no", "off", "0", "False", "OFF" };
    for (int i = 0; i < 6; i++) {
        char a[64];
        snprintf(a, sizeof a, "output.cutaway=%s", yes[i]);
        st = cpd_scenario_set(&s, a, "--set");
        CHECK(st.code == CPD_OK && s.cutaway == 1, "%s", a);
        snprintf(a, sizeof a, "output.cutaway=%s", no[i]);
        st = cpd_scenario_set(&s, a, "--set");
        CHECK(st.code == CPD_OK && s.cutaway == 0, "%s", a);
    }
    st = cpd_scenario_set(&s, "output.cutaway=2", "--set");
    CHECK(st.code == CPD_ERR_INPUT, "cutaway=2 accepted");
    const char *dirs[] = { "+x", "-x", "+y", "-y", "+z", "-z" };
    for (int i = 0; i < 6; i++) {
        char a[64];
        snprintf(a, sizeof a, "magnet.direction=%s", dirs[i]);
        st = cpd_scenario_set(&s, a, "--set");
        CHECK(st.code == CPD_OK && s.direction == i, "%s -> %d", a, s.direction);
    }
    st = cpd_scenario_set(&s, "convection.model=center", "--set");
    CHECK(st.code == CPD_OK && s.conv_model == CPD_CONV_CENTER, "center");
    st = cpd_scenario_set(&s, "output.layout=magnetization", "--set");
    CHECK(st.code == CPD_OK && s.layout == CPD_LAYOUT_MAGNETIZATION, "layout");
}

/* ---- --set syntax and messages ---- */
static void expect_set_error(const char *assign, const char *prefix, const char *also)
{
    cpd_scenario s, before;
    cpd_scenario_defaults(&s);
    before = s;
    cpd_status st = cpd_scenario_set(&s, assign, "--set");
    CHECK(st.code == CPD_ERR_INPUT, "'%s' accepted", assign);
    CHECK(strncmp(st.msg, prefix, strlen(prefix)) == 0, "'%s': want prefix '%s', got '%s'", assign, prefix,
          st.msg);
    CHECK(!also || contains(st.msg, also), "'%s': '%s' missing in '%s'", assign, also, st.msg);
    CHECK(same(&s, &before), "'%s' changed the scenario", assign);
}

static void test_set(void)
{
    cpd_scenario s, d;
    cpd_scenario_defaults(&d);
    s = d;
    cpd_status st = cpd_scenario_set(&s, "magnet.gap_m=0.02", "--set");
    CHECK(st.code == CPD_OK && s.gap_m == 0.02, "set gap: %s", st.msg);
    st = cpd_scenario_set(&s, "  magnet.gap_m = 0.015  ", "--set");
    CHECK(st.code == CPD_OK && s.gap_m == 0.015, "set with spaces: %s", st.msg);
    st = cpd_scenario_set(&s, "magnet.gap_m=0.03", "--set");
    CHECK(st.code == CPD_OK && s.gap_m == 0.03, "set twice: last wins");
    s.gap_m = d.gap_m;
    CHECK(same(&s, &d), "only gap changed");
    /* --set after load overrides the file */
    st = cpdio_scenario_load(&s, write_file("set_over.ini", "[magnet]\ngap_m = 0.02\n"));
    CHECK(st.code == CPD_OK && s.gap_m == 0.02, "load: %s", st.msg);
    st = cpd_scenario_set(&s, "magnet.gap_m=0.025", "--set");
    CHECK(st.code == CPD_OK && s.gap_m == 0.025, "set over file");

    expect_set_error("magnet.gap_m=-0.01", "--set magnet.gap_m=-0.01: ", "must be in [1e-05, 10] (m)");
    expect_set_error("magnet.gap_m", "--set magnet.gap_m: ", "section.key=value");
    expect_set_error("gap_m=0.01", "--set gap_m=0.01: ", "did you mean magnet.gap_m?");
    expect_set_error("", "--set : ", "section.key=value");
    expect_set_error("=", "--set =: ", "section.key=value");
    expect_set_error(".=1", "--set .=1: ", "section.key=value");
    expect_set_error("magnet.=1", "--set magnet.=1: ", "section.key=value");
    expect_set_error("magnet.gap_m=", "--set magnet.gap_m=: ", "empty value");
    expect_set_error("magnet.gap_m=nan", "--set magnet.gap_m=nan: ", "not a number");
    expect_set_error("magnet.gap_m=inf", "--set magnet.gap_m=inf: ", NULL);
    expect_set_error("magnet.gapm=0.01", "--set magnet.gapm=0.01: ", "did you mean magnet.gap_m?");
    expect_set_error("magnit.gap_m=0.01", "--set magnit.gap_m=0.01: ", "did you mean [magnet]?");
    expect_set_error("mesh.nr=100000000", "--set mesh.nr=100000000: ", NULL);
    expect_set_error("heater.power_W=-5", "--set heater.power_W=-5: ", "in [0, 10000] (W)");
    cpd_scenario_defaults(&s);
    st = cpd_scenario_set(&s, "magnet.gap_m=-1", "-s");
    CHECK(strncmp(st.msg, "-s magnet.gap_m=-1: ", 20) == 0, "origin named: %s", st.msg);
}

/* ---- validate: cross-key checks and re-checks of code-built scenarios ---- */
static void expect_invalid(const cpd_scenario *s, const char *what, const char *also)
{
    cpd_status st = cpd_scenario_validate(s);
    CHECK(st.code == CPD_ERR_INPUT, "%s: accepted", what);
    CHECK(!also || contains(st.msg, also), "%s: '%s' missing in '%s'", what, also, st.msg);
}

static void test_validate(void)
{
    cpd_scenario d, s;
    cpd_scenario_defaults(&d);
    s = d, s.theta_min_deg = 40;
    expect_invalid(&s, "empty heater window", "theta_min_deg < theta_max_deg");
    s = d, s.theta_min_deg = 41;
    expect_invalid(&s, "inverted heater window", "heater.theta_max_deg");
    s = d, s.conv_model = CPD_CONV_FIXED;
    expect_invalid(&s, "fixed without h", "convection.h_W_m2K");
    s.h_W_m2K = 10;
    CHECK(cpd_scenario_validate(&s).code == CPD_OK, "fixed with h validates");
    s = d, s.T_min_C = 360, s.T_max_C = 300;
    expect_invalid(&s, "colour range", "T_min_C < T_max_C");
    s = d, s.T_min_C = 360;
    expect_invalid(&s, "half-set colour range", "both ends");
    s = d, s.T_min_C = 300, s.T_max_C = 360;
    expect_invalid(&s, "T_min/T_max with T_range = run", "only with output.T_range = fixed");
    s.T_range = CPD_RANGE_FIXED;
    CHECK(cpd_scenario_validate(&s).code == CPD_OK, "T_range = fixed with both ends validates");
    s = d, s.T_range = CPD_RANGE_FIXED;
    expect_invalid(&s, "fixed T range without ends", "needs output.T_min_C");
    s = d, s.M_max_A_m = 1e5;
    expect_invalid(&s, "M_max with M_range = run", "only with output.M_range = fixed");
    s = d, s.M_range = CPD_RANGE_FIXED;
    expect_invalid(&s, "fixed |M| range without M_max", "needs output.M_max_A_m");
    s.M_max_A_m = 1e5, s.M_min_A_m = 2e5;
    expect_invalid(&s, "inverted |M| range", "M_min_A_m < M_max_A_m");
    s.M_min_A_m = 1e4;
    CHECK(cpd_scenario_validate(&s).code == CPD_OK, "M_range = fixed with both ends validates");
    s = d, s.dt_s = 21;
    expect_invalid(&s, "dt > t_end", "time.dt_s = 21");
    s = d, s.dt_s = 0.1, s.t_end_s = 0.1, s.fps = 10;
    CHECK(cpd_scenario_validate(&s).code == CPD_OK, "dt == t_end is one step");
    s = d, s.dt_s = 0.01, s.fps = 1000;
    expect_invalid(&s, "two frames in one step", "output.fps = 1000");
    s = d, s.dt_s = 0.01, s.fps = 100;
    CHECK(cpd_scenario_validate(&s).code == CPD_OK, "one frame per step is allowed");
    s = d, s.dt_s = 1e-7;
    expect_invalid(&s, "2e8 steps", "steps");
    s = d, s.dt_s = 4e-7;
    CHECK(cpd_scenario_validate(&s).code == CPD_OK, "5e7 steps are allowed");
    s = d, s.nr = 100000;
    expect_invalid(&s, "absurd mesh", "2000000");
    s = d, s.nphi = 2;
    expect_invalid(&s, "nphi below 3", "mesh.nphi = 2");
    s = d, s.mass_kg = NAN;
    expect_invalid(&s, "NaN mass", "pendulum.mass_kg = nan");
    s = d, s.gap_m = INFINITY;
    expect_invalid(&s, "infinite gap", "magnet.gap_m");
    s = d, s.t_end_s = NAN;
    expect_invalid(&s, "NaN t_end", "time.t_end_s");
    s = d, s.T0_C = -273.15;
    expect_invalid(&s, "T0 at absolute zero", "bob.T0_C");
    s = d, s.direction = 6;
    expect_invalid(&s, "direction out of range", "magnet.direction");
    s = d, s.conv_model = (cpd_conv_model)3;
    expect_invalid(&s, "conv model out of range", "convection.model");
    s = d, s.layout = (cpd_layout)-1;
    expect_invalid(&s, "layout out of range", "output.layout");
    s = d, s.locked = 2;
    expect_invalid(&s, "locked = 2", "pendulum.locked");
    s = d, s.h_W_m2K = -1;
    expect_invalid(&s, "negative h", "convection.h_W_m2K");
    s = d, s.inertia_kg_m2 = 0;
    expect_invalid(&s, "zero inertia", "pendulum.inertia_kg_m2");
    s = d, s.png_level = -1;
    expect_invalid(&s, "png level", "output.png_level");
    /* zeros that turn a part off are allowed */
    s = d, s.remanence_T = 0, s.power_W = 0, s.emissivity = 0, s.damping_kg_m2_s = 0, s.gravity_m_s2 = 0,
    s.rod_length_m = 0, s.Ms0_A_m = 0;
    cpd_status st = cpd_scenario_validate(&s);
    CHECK(st.code == CPD_OK, "zeros that switch parts off: %s", st.msg);
    printf("  validate: %s\n", cpd_scenario_validate(&(cpd_scenario){ 0 }).msg);
}

/* ---- example scenarios ---- */
/* output.isotherms_C: a list of up to CPD_ISOTHERMS_MAX distinct finite temperatures
 * [degC], comma-separated; round-trips exactly; every bad list is refused with the key
 * and the reason, and leaves the scenario unchanged */
static void test_isotherms(void)
{
    cpd_scenario d, s, got;
    cpd_scenario_defaults(&d);
    CHECK(d.isotherms_C.n == 0, "default: none");
    s = d;
    cpd_status st = cpd_scenario_set(&s, "output.isotherms_C= 357.9 ,1/3,-12.5e1", "--set");
    CHECK(st.code == CPD_OK && s.isotherms_C.n == 3 && s.isotherms_C.C[0] == 357.9 &&
              s.isotherms_C.C[1] == 1.0 / 3.0 && s.isotherms_C.C[2] == -125.0,
          "three values: %s (n = %d)", st.msg, s.isotherms_C.n);
    char text[256];
    cpd_scenario_key_text(&s, cpd_scenario_key_index("output", "isotherms_C", text, sizeof text), text,
                          sizeof text);
    CHECK(strcmp(text, "output.isotherms_C = 357.9, 0.3333333333333333, -125") == 0, "written as '%s'", text);
    st = write_and_load(&s, &d, "isotherms.ini", &got);
    CHECK(st.code == CPD_OK && same(&s, &got), "round trip: %s", st.msg);
    st = cpd_scenario_set(&s, "output.isotherms_C=none", "--set");
    CHECK(st.code == CPD_OK && same(&s, &d), "none clears the list");
    st = cpd_scenario_set(&s, "output.isotherms_C=1,2,3,4,5,6,7,8", "--set");
    CHECK(st.code == CPD_OK && s.isotherms_C.n == CPD_ISOTHERMS_MAX, "eight values: %s", st.msg);
    const char *bad[] = {
        "1,2,3,4,5,6,7,8,9", "300,", ",300",    "300,,310", "nan", "300, inf", "0x10", "-300", "1e6",
        "300, 300",          "abc",  "300 310", ""
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char a[128];
        cpd_scenario before = s;
        snprintf(a, sizeof a, "output.isotherms_C=%s", bad[i]);
        st = cpd_scenario_set(&s, a, "--set");
        CHECK(st.code == CPD_ERR_INPUT && same(&s, &before) && strstr(st.msg, "output.isotherms_C") &&
                  strstr(st.msg, "degC"),
              "%s: code %d, message '%s'", a, st.code, st.msg);
    }
    /* a list too long to write back on one short line is refused, not truncated */
    st = cpd_scenario_set(&s,
                          "output.isotherms_C=1.0000000000000002,2.0000000000000004,3.0000000000000004,"
                          "4.000000000000001,5.000000000000001,6.000000000000001,7.000000000000001",
                          "--set");
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "characters"), "over-long list: %s", st.msg);
    /* validate catches a list built in code */
    s = d;
    s.isotherms_C.n = 2;
    s.isotherms_C.C[0] = 300.0;
    s.isotherms_C.C[1] = NAN;
    st = cpd_scenario_validate(&s);
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "isotherms_C"), "validate: %s", st.msg);
    /* output.cutaway: the four planes by name, the old booleans */
    const char *cut[] = { "none", "xy", "xz", "yz", "false", "true" };
    const int want[] = { 0, 1, 2, 3, 0, 1 };
    for (int i = 0; i < 6; i++) {
        char a[64];
        snprintf(a, sizeof a, "output.cutaway=%s", cut[i]);
        st = cpd_scenario_set(&s, a, "--set");
        CHECK(st.code == CPD_OK && (int)s.cutaway == want[i], "%s -> %d", a, (int)s.cutaway);
    }
    st = cpd_scenario_set(&s, "output.cutaway=zx", "--set");
    CHECK(st.code == CPD_ERR_INPUT && strstr(st.msg, "none, xy, xz, yz"), "cutaway=zx: %s", st.msg);
}

static void test_examples(void)
{
    const char *names[] = { "paper.ini",   "wide_gap.ini",     "mid_gap.ini", "locked_conduction.ini",
                            "fixed_h.ini", "free_pendulum.ini" };
    cpd_scenario d;
    cpd_scenario_defaults(&d);
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        char path[512];
        snprintf(path, sizeof path, "%s%s", MEDIA, names[i]);
        cpd_scenario s = d;
        cpd_status st = cpdio_scenario_load(&s, path);
        CHECK(st.code == CPD_OK, "%s: %s", names[i], st.msg);
        st = cpd_scenario_validate(&s);
        CHECK(st.code == CPD_OK, "%s validate: %s", names[i], st.msg);
        if (i == 0) {
            /* paper.ini is the defaults written out (mesh excepted: its defaults
             * follow the convergence study and may move) */
            s.nr = d.nr, s.ngamma = d.ngamma, s.nphi = d.nphi;
            CHECK(same(&s, &d), "paper.ini equals the built-in defaults");
        }
    }
    cpd_scenario s = d;
    cpdio_scenario_load(&s, MEDIA "wide_gap.ini");
    CHECK(s.gap_m == 0.02, "wide gap %g", s.gap_m);
    s = d;
    cpdio_scenario_load(&s, MEDIA "locked_conduction.ini");
    CHECK(s.locked == 1, "locked");
    s = d;
    cpdio_scenario_load(&s, MEDIA "fixed_h.ini");
    CHECK(s.conv_model == CPD_CONV_FIXED && s.h_W_m2K > 0, "fixed h");
}

int main(void)
{
    mkdir(CPD_TEST_TMP, 0777);
    test_defaults();
    test_every_key();
    test_round_trip();
    test_file_errors();
    test_file_ok();
    test_numbers();
    test_set();
    test_validate();
    test_isotherms();
    test_examples();
    return check_exit("test_scenario");
}
