#!/bin/bash
# The seams of STYLE.md, checked: the simulation core includes no GL, EGL, OSMesa or
# libpng header and links none of their symbols; only glctx_osmesa.c includes
# <GL/osmesa.h>; every symbol the libraries export carries the project prefix.
# usage: bash cli_layering.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
src=$(cd "$2/.." && pwd)
build=$(dirname "$exe")
. "$(dirname "$0")/lib_check.sh"

core="status scenario grid thermal thermal_direct magnet_field magnetization pendulum model coupled scene scene_fill sweep"
bad=""
for m in $core; do
    grep -Eq '#include *[<"](GL/|EGL/|GLES|png\.h|osmesa)' "$src/src/$m.c" && bad="$bad $m.c"
done
[ -z "$bad" ] && ok "core sources include no GL/EGL/OSMesa/libpng header" || fail "GL or PNG include in:$bad"
hdr=$(grep -El '#include *[<"](GL/|EGL/|png\.h)' "$src"/include/curiepend/*.h 2>/dev/null)
[ -z "$hdr" ] && ok "public headers include no GL/PNG header" || fail "public headers with GL/PNG: $hdr"
osm=$(grep -El '#include *[<"]GL/osmesa.h' "$src"/src/*.c "$src"/src/*.h 2>/dev/null | xargs -n1 basename | tr '\n' ' ')
[ "$osm" = "glctx_osmesa.c " ] && ok "only glctx_osmesa.c includes <GL/osmesa.h>" || fail "osmesa.h included by: $osm"

lib="$build/libcuriepend_core.a"
if [ -f "$lib" ] && command -v nm >/dev/null; then
    undef=$(nm -u "$lib" | grep -E ' (gl[A-Z]|egl|OSMesa|png_)' | sort -u | head)
    [ -z "$undef" ] && ok "libcuriepend_core.a references no GL/EGL/OSMesa/libpng symbol" || fail "core needs: $undef"
    for l in core io render; do
        f="$build/libcuriepend_$l.a"
        [ -f "$f" ] || continue
        # defined global symbols (T/D/B/R), minus clone suffixes and compiler-made __ names
        offp=$(nm -g --defined-only "$f" | awk 'NF==3 && $2 ~ /[TDBR]/ {print $3}' | sed 's/\..*//' |
            grep -Ev '^(cpd_|cpdr_|cpdio_|cpdu_|__)' | sort -u | head)
        [ -z "$offp" ] && ok "libcuriepend_$l.a exports only cpd_/cpdr_/cpdio_ names" ||
            fail "libcuriepend_$l.a exports unprefixed: $(echo $offp)"
    done
else
    echo "note: $lib or nm not found; symbol checks skipped"
fi
finish cli_layering
