#!/bin/bash
# The seams of docs/style.md, checked on every file the tree holds (globs, no file list):
# - the simulation core (src/core) includes no GL, EGL, OSMesa, libpng, FreeType or libinih
#   header, and no header of the io or render layer (a public header that declares cpdio_
#   or cpdr_ names), and its library references none of their symbols;
# - public headers include no GL, libpng, FreeType or libinih header;
# - only glctx_osmesa.c includes <GL/osmesa.h>;
# - each library exports only its own prefix: core cpd_, io cpdio_, render cpdr_
#   (every defined global symbol nm lists, weak and indirect ones included).
# usage: bash cli_layering.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
src=$(cd "$2/../.." && pwd)
build=$(cd "$(dirname "$exe")" && pwd)
. "$(dirname "$0")/../support/lib_check.sh"

forbidden='#include *[<"](GL/|EGL/|GLES|png\.h|pngconf\.h|osmesa|ft2build\.h|freetype/|ini\.h)'
core_files=$(ls "$src"/src/core/*.[ch] 2>/dev/null)
[ -n "$core_files" ] && ok "core sources found: $(echo $core_files | wc -w) files" || fail "no sources in src/core"
bad=$(grep -EHn "$forbidden" $core_files 2>/dev/null | sed "s|$src/||" | tr '\n' ' ')
[ -z "$bad" ] && ok "core sources include no GL/EGL/OSMesa/libpng/FreeType/libinih header" ||
    fail "forbidden include in the core: $bad"

# headers of the upper layers: the public headers that declare io or render names
upper=$(grep -El '\b(cpdio|cpdr)_[a-z]' "$src"/include/curiepend/*.h | xargs -rn1 basename | tr '\n' '|')
upper=${upper%|}
if [ -n "$upper" ]; then
    bad=$(grep -EHn "#include *[<\"]curiepend/($upper)[\">]" $core_files 2>/dev/null | sed "s|$src/||" | tr '\n' ' ')
    [ -z "$bad" ] && ok "core includes no io/render header (${upper//|/ })" || fail "core includes an upper layer: $bad"
fi

hdr=$(grep -EHn "$forbidden" "$src"/include/curiepend/*.h 2>/dev/null | sed "s|$src/||" | tr '\n' ' ')
[ -z "$hdr" ] && ok "public headers include no GL/libpng/FreeType/libinih header" || fail "public headers: $hdr"
osm=$(grep -El '#include *[<"]GL/osmesa.h' "$src"/src/*/*.c "$src"/src/*/*.h 2>/dev/null | xargs -rn1 basename | tr '\n' ' ')
[ "$osm" = "glctx_osmesa.c " ] || [ -z "$osm" ] && ok "only glctx_osmesa.c includes <GL/osmesa.h> (${osm:-none})" ||
    fail "osmesa.h included by: $osm"

command -v nm >/dev/null || { fail "nm not found: the symbol checks cannot run"; finish cli_layering; exit; }
# defined global symbols: T/D/B/R/C/G/S/V/W and i (GNU indirect functions); clone suffixes
# (.avx2, .resolver, .cold) stripped; compiler-made __ names (sanitizer builds) are not exports
exports() { nm -g --defined-only "$1" | awk 'NF==3 && $2 ~ /^[BCDGRSTVWi]$/ {print $3}' | sed 's/\..*//' |
    grep -v '^__' | sort -u; }
for pair in core:cpd_ io:cpdio_ render:cpdr_; do
    l=${pair%%:*} p=${pair#*:}
    f="$build/src/$l/libcuriepend_$l.a"
    if [ ! -f "$f" ]; then
        fail "libcuriepend_$l.a not found at ${f#$build/} (build tree of $exe)"
        continue
    fi
    n=$(exports "$f" | wc -l)
    off=$(exports "$f" | grep -v "^$p" | head -20 | tr '\n' ' ')
    [ -z "$off" ] && ok "libcuriepend_$l.a: all $n exported names start with $p" ||
        fail "libcuriepend_$l.a exports names outside $p*: $off"
done
f="$build/src/core/libcuriepend_core.a"
if [ -f "$f" ]; then
    undef=$(nm -u "$f" | awk '{print $NF}' | grep -E '^(gl[A-Z]|egl[A-Z]|OSMesa|png_|FT_|ini_parse|cpdio_|cpdr_)' |
        sort -u | head | tr '\n' ' ')
    [ -z "$undef" ] && ok "libcuriepend_core.a references no GL/EGL/OSMesa/libpng/FreeType/libinih/io/render symbol" ||
        fail "core needs: $undef"
fi
finish cli_layering
