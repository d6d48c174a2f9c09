#!/bin/bash
# A build without OSMesa still gives a working curiepend: `run` says that frames need
# OSMesa, writes the trace, and exits 0. Configures and builds the program alone in
# TMP_DIR with -DCPD_WITH_OSMESA=OFF (about 20 s on two cores).
# usage: bash cli_no_osmesa.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
src=$(cd "$2/../.." && pwd)
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
if ! cmake -S "$src" -B "$tmp/build" -DCPD_WITH_OSMESA=OFF -DCPD_BUILD_TESTS=OFF -DCPD_WERROR=ON >"$tmp/cfg.log" 2>&1 ||
    ! cmake --build "$tmp/build" --target curiepend -j2 >"$tmp/build.log" 2>&1; then
    echo "FAIL: the build without OSMesa does not build:"; tail -20 "$tmp/cfg.log" "$tmp/build.log"
    echo "cli_no_osmesa: 0 passed, 1 failed"
    exit 1
fi
fails=0
"$tmp/build/curiepend" run --out "$tmp/out" --set time.t_end_s=0.05 2>"$tmp/err.txt"
rc=$?
if [ "$rc" = 0 ] && grep -q "frames need OSMesa" "$tmp/err.txt" && [ -f "$tmp/out/trace.csv" ] && [ ! -d "$tmp/out/frames" ]; then
    echo "ok: run without OSMesa -> 0: $(head -n 1 "$tmp/err.txt")"
else
    echo "FAIL: exit $rc: $(cat "$tmp/err.txt")"; fails=1
fi
echo "cli_no_osmesa: $((1 - fails)) passed, $fails failed"
[ "$fails" = 0 ]
