#!/bin/bash
# A build without OSMesa still gives a working curiepend: `run` says that frames need
# OSMesa, writes the trace, and exits 0; and the renderer's CPU side (layout, batching,
# GL call sequence on the recording dummy backend) is tested there too. Configures and
# builds in TMP_DIR with -DCPD_WITH_OSMESA=OFF (about 40 s on two cores).
# usage: bash cli_no_osmesa.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
src=$(cd "$2/../.." && pwd)
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
if ! cmake -S "$src" -B "$tmp/build" -DCPD_WITH_OSMESA=OFF -DCPD_BUILD_TESTS=ON -DCPD_WERROR=ON >"$tmp/cfg.log" 2>&1 ||
    ! cmake --build "$tmp/build" --target curiepend test_render_batch test_render_layout -j2 >"$tmp/build.log" 2>&1; then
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
passed=$((1 - fails))
for t in test_render_batch test_render_layout; do
    if "$tmp/build/tests/$t" >"$tmp/$t.log" 2>&1; then
        echo "ok: $t in the build without OSMesa: $(tail -n 1 "$tmp/$t.log")"; passed=$((passed + 1))
    else
        echo "FAIL: $t in the build without OSMesa:"; tail -5 "$tmp/$t.log"; fails=$((fails + 1))
    fi
done
echo "cli_no_osmesa: $passed passed, $fails failed"
[ "$fails" = 0 ]
