#!/bin/bash
# The seams of docs/style.md, checked: the simulation core includes no GL, EGL, OSMesa or
# libpng header and links none of their symbols; only glctx_osmesa.c includes
# <GL/osmesa.h>; every symbol the libraries export carries the project prefix.
# usage: bash cli_layering.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
src=$(cd "$2/../.." && pwd)
build=$(dirname "$exe")
. "$(dirname "$0")/../support/lib_check.sh"

bad=$(grep -El '#include *[<"](GL/|EGL/|GLES|png\.h|osmesa|ft2build|ini\.h)' "$src"/src/core/*.[ch] 2>/dev/null | xargs -rn1 basename | tr '\n' ' ')
[ -z "$bad" ] && ok "core sources include no GL/EGL/OSMesa/libpng header" || fail "GL or PNG include in:$bad"
hdr=$(grep -El '#include *[<"](GL/|EGL/|png\.h)' "$src"/include/curiepend/*.h 2>/dev/null)
[ -z "$hdr" ] && ok "public headers include no GL/PNG header" || fail "public headers with GL/PNG: $hdr"
osm=$(grep -El '#include *[<"]GL/osmesa.h' "$src"/src/*/*.c "$src"/src/*/*.h 2>/dev/null | xargs -n1 basename | tr '\n' ' ')
[ "$osm" = "glctx_osmesa.c " ] && ok "only glctx_osmesa.c includes <GL/osmesa.h>" || fail "osmesa.h included by: $osm"

lib=$(find "$build/.." -name libcuriepend_core.a | head -1)
libdir=$(dirname "$lib")
if [ -f "$lib" ] && command -v nm >/dev/null; then
    undef=$(nm -u "$lib" | grep -E ' (gl[A-Z]|egl|OSMesa|png_)' | sort -u | head)
    [ -z "$undef" ] && ok "libcuriepend_core.a references no GL/EGL/OSMesa/libpng symbol" || fail "core needs: $undef"
    for l in core io render; do
        f=$(find "$build/.." -name "libcuriepend_$l.a" | head -1)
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
