#!/bin/bash
# The frame pipeline (src/app/frame_writer.c) does not change a byte: a short paper run
# with one drawing thread, one PNG encoder and no early frames is the reference; two
# drawing threads, three encoders, frames drawn early while the run simulates
# (CURIEPEND_EARLY_FRAMES=wait: deterministic, and some are used), the defaults, a
# user's own LP_NUM_THREADS, frames drawn during the run (span ranges) and `render`
# give the same trace, archive and PNG files. Bad settings exit 2 before any output.
# usage: bash cli_frame_pipeline.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"
small=(--quiet --set output.width_px=320 --set output.height_px=180 --set time.t_end_s=2.2)

# same FOLDER_A FOLDER_B: trace, archive and every frame byte for byte
same() {
    local a=$1 b=$2 n=0 bad=0
    for f in "$a"/frames/frame_*.png; do
        n=$((n + 1))
        cmp -s "$f" "$b/frames/$(basename "$f")" || bad=$((bad + 1))
    done
    [ "$n" -gt 50 ] && [ "$bad" = 0 ] && [ "$(ls "$b/frames" | wc -l)" = "$n" ] &&
        cmp -s "$a/trace.csv" "$b/trace.csv" && cmp -s "$a/run.h5" "$b/run.h5"
}

ref=(env CURIEPEND_DRAW_THREADS=1 CURIEPEND_PNG_THREADS=1 CURIEPEND_EARLY_FRAMES=0)
"${ref[@]}" "$exe" run "${small[@]}" --out "$tmp/ref" 2>"$tmp/err.txt"
rc=$?
if grep -q "OSMesa" "$tmp/err.txt"; then
    echo "skipped: frames need OSMesa"
    exit 77
fi
[ "$rc" = 0 ] && ok "reference run" || fail "reference run: exit $rc: $(cat "$tmp/err.txt")"
grep -q "^frames_early" "$tmp/ref/run_info.ini" && fail "early frames off, yet counted" || ok "no early frames when off"

CURIEPEND_DRAW_THREADS=2 CURIEPEND_PNG_THREADS=3 CURIEPEND_EARLY_FRAMES=wait "$exe" run "${small[@]}" \
    --out "$tmp/wait" 2>"$tmp/err.txt" || fail "run with early frames: $(cat "$tmp/err.txt")"
early=$(sed -n 's/^frames_early = //p' "$tmp/wait/run_info.ini")
[ "${early:-0}" -gt 0 ] && ok "$early frames drawn early were used" || fail "no early frame used: '$early'"
same "$tmp/ref" "$tmp/wait" && ok "2 drawing threads, 3 encoders, early frames: the same files" ||
    fail "2 drawing threads, 3 encoders, early frames: files differ"

"$exe" run "${small[@]}" --out "$tmp/default" 2>"$tmp/err.txt" || fail "default run: $(cat "$tmp/err.txt")"
same "$tmp/ref" "$tmp/default" && ok "default pipeline: the same files" || fail "default pipeline: files differ"

LP_NUM_THREADS=1 CURIEPEND_DRAW_THREADS=2 "$exe" run "${small[@]}" --out "$tmp/lp1" 2>"$tmp/err.txt" ||
    fail "LP_NUM_THREADS=1 run: $(cat "$tmp/err.txt")"
same "$tmp/ref" "$tmp/lp1" && ok "LP_NUM_THREADS=1 with 2 drawing threads: the same files" ||
    fail "LP_NUM_THREADS=1: files differ"

# frames drawn as the run goes (span ranges) on the pipeline's threads
span=("${small[@]}" --set output.T_range=span --set output.M_range=span)
"${ref[@]}" "$exe" run "${span[@]}" --out "$tmp/span1" 2>"$tmp/err.txt" || fail "span run: $(cat "$tmp/err.txt")"
CURIEPEND_DRAW_THREADS=2 CURIEPEND_PNG_THREADS=2 "$exe" run "${span[@]}" --out "$tmp/span2" 2>"$tmp/err.txt" ||
    fail "span run, 2 threads: $(cat "$tmp/err.txt")"
same "$tmp/span1" "$tmp/span2" && ok "frames during the run, 2 drawing threads: the same files" ||
    fail "span ranges, 2 drawing threads: files differ"

CURIEPEND_DRAW_THREADS=2 CURIEPEND_PNG_THREADS=2 "$exe" render "$tmp/ref" --out "$tmp/render" --quiet \
    2>"$tmp/err.txt" || fail "render: $(cat "$tmp/err.txt")"
mkdir -p "$tmp/render_run" && mv "$tmp/render" "$tmp/render_run/frames" &&
    cp "$tmp/ref/trace.csv" "$tmp/ref/run.h5" "$tmp/render_run/"
same "$tmp/ref" "$tmp/render_run" && ok "render with 2 drawing threads: the run's frames" ||
    fail "render with 2 drawing threads: frames differ"

for bad in CURIEPEND_DRAW_THREADS=0 CURIEPEND_PNG_THREADS=x CURIEPEND_EARLY_FRAMES=yes; do
    env "$bad" "$exe" run "${small[@]}" --out "$tmp/bad" 2>"$tmp/err.txt"
    rc=$?
    [ "$rc" = 2 ] && grep -q "${bad%%=*}" "$tmp/err.txt" && [ ! -e "$tmp/bad" ] &&
        ok "$bad: exit 2 before any output" || fail "$bad: exit $rc, $(cat "$tmp/err.txt")"
done
finish cli_frame_pipeline
