#!/bin/bash
# Checked before the first byte (issue 9 findings 6, 7, 12, 13): what a run would fail
# on later is refused before any file or folder exists, `config` refuses it too; the
# memory estimate against limits.memory_MiB; fps above 1/dt refused, frames at k/fps
# never past t_end; the t_end error names t_end_s; run_info.ini keeps t_end_s and
# t_reached_s apart; SIGTERM and SIGHUP stop cleanly with 128 + signal.
# usage: bash cli_preflight.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"
small=(--set output.width_px=256 --set output.height_px=144)
frames=1
"$exe" run --quiet "${small[@]}" --set time.t_end_s=0.001 --out "$tmp/probe" 2>"$tmp/probe.txt" || frames=0
grep -q "frames need OSMesa" "$tmp/probe.txt" && frames=0

# refused with exit 2, nothing written: $1 = label, the rest = run arguments
refused() {
    local label=$1
    shift
    rm -rf "$tmp/new"
    "$exe" run --quiet "$@" --out "$tmp/new" 2>"$tmp/err.txt"
    local rc=$?
    [ "$rc" = 2 ] && [ ! -e "$tmp/new" ] && ! ls -a "$tmp" | grep -q '^\.new\.' &&
        ok "$label: exit 2 before any file: $(cat "$tmp/err.txt")" ||
        fail "$label: exit $rc, $(ls -a "$tmp/new" 2>&1 | tr '\n' ' '): $(cat "$tmp/err.txt")"
}

# finding 6: the renderer's layout limit and backend, before the first file; config agrees
if [ "$frames" = 1 ]; then
    refused "output.width_px=100" --set output.width_px=100
    "$exe" config --set output.width_px=100 >/dev/null 2>"$tmp/err.txt"
    rc=$?
    [ "$rc" = 2 ] && grep -q "too small" "$tmp/err.txt" && ok "config refuses output.width_px=100" ||
        fail "config width 100: exit $rc"
    "$exe" run --quiet --no-frames --set time.t_end_s=0.01 --out "$tmp/prev" || fail "previous run"
    before=$(cksum "$tmp/prev/trace.csv" "$tmp/prev/run_info.ini")
    "$exe" run --quiet --set output.width_px=100 --out "$tmp/prev" 2>/dev/null
    [ "$(cksum "$tmp/prev/trace.csv" "$tmp/prev/run_info.ini")" = "$before" ] &&
        ok "a refused run leaves the previous run folder untouched" || fail "previous run changed"
    CURIEPEND_GL_BACKEND=vulkan refused "CURIEPEND_GL_BACKEND=vulkan" "${small[@]}"
    # a size the layout cannot hold: refused naming the layout and the smallest size of its shape
    refused "160x90 split" --set output.width_px=160 --set output.height_px=90
    grep -q "too small for layout split" "$tmp/err.txt" && grep -q "smallest frame of this shape it lays out is [0-9]*x[0-9]*" "$tmp/err.txt" &&
        ok "the message names the layout and the smallest size" || fail "160x90 message: $(cat "$tmp/err.txt")"
    # colour ranges = run need the archive: refused before any file, not re-ranged
    refused "output.T_range=run without the archive" "${small[@]}" --set output.archive=false
    grep -q "output.T_range = run .*needs the run archive" "$tmp/err.txt" && ok "the message says why" ||
        fail "T_range = run without archive: $(cat "$tmp/err.txt")"
    "$exe" run --quiet "${small[@]}" --set time.t_end_s=0.05 --set output.archive=false --set output.T_range=frame \
        --set output.M_range=span --out "$tmp/noarch" && [ "$(ls "$tmp/noarch/frames" | wc -l)" = 2 ] &&
        ok "frame/span ranges without the archive: frames drawn as the run goes" || fail "no-archive run with frame ranges"
else
    echo "note: no frames in this build; layout and backend checks skipped"
fi
"$exe" run --quiet --no-frames --set output.width_px=100 --set time.t_end_s=0.01 --out "$tmp/nf" &&
    ok "--no-frames: the frame size does not matter" || fail "--no-frames with width 100 refused"

# finding 7: memory estimate against limits.memory_MiB, before allocating
refused "limits.memory_MiB=50" --no-frames --set limits.memory_MiB=50
grep -q "needs about [0-9]* MiB" "$tmp/err.txt" && ok "the estimate is in the message" || fail "no estimate"
s0=$(date +%s)
refused "1.9M nodes above 1024 MiB" --no-frames --set mesh.nr=100 --set mesh.ngamma=101 --set mesh.nphi=200 \
    --set limits.memory_MiB=1024
[ $(($(date +%s) - s0)) -lt 20 ] && ok "refused without allocating" || fail "1.9M nodes took $(($(date +%s) - s0)) s"
[ "$frames" = 1 ] && refused "8192x8192 frames above 2048 MiB" --set output.width_px=8192 --set output.height_px=8192 \
    --set limits.memory_MiB=2048
"$exe" config --set limits.memory_MiB=50 >/dev/null 2>&1
[ $? = 2 ] && ok "config applies the memory limit too" || fail "config memory limit"
"$exe" config | grep -q '^memory_MiB = 0' && ok "limits.memory_MiB defaults to 0 (auto)" || fail "memory_MiB key"

# finding 12: fps above 1/dt refused; frames at k/fps, none past t_end, none twice
refused "fps 1000 > 1/dt" --no-frames --set output.fps=1000 --set time.dt_s=0.01 --set time.t_end_s=0.1
grep -q "output.fps" "$tmp/err.txt" && ok "the error names output.fps" || fail "fps error: $(cat "$tmp/err.txt")"
if [ "$frames" = 1 ]; then
    for c in "100 0.01 0.1 11" "25 0.01 0.1 3" "7 0.001 1 8"; do
        set -- $c
        "$exe" run --quiet "${small[@]}" --set output.fps=$1 --set time.dt_s=$2 --set time.t_end_s=$3 --out "$tmp/fr"
        nf=$(ls "$tmp/fr/frames" | wc -l)
        dup=$(cksum "$tmp"/fr/frames/*.png | awk '{print $1}' | sort | uniq -d | wc -l)
        [ "$nf" = "$4" ] && [ "$dup" = 0 ] && ok "fps $1, dt $2, t_end $3: $nf frames (k/fps <= t_end), none repeated" ||
            fail "fps $1 dt $2 t_end $3: $nf frames (want $4), $dup repeated"
    done
fi

# finding 13: t_end = 1e9 blames time.t_end_s
"$exe" config --set time.t_end_s=1e9 >/dev/null 2>"$tmp/err.txt"
grep -q "time.t_end_s = 1000000000" "$tmp/err.txt" && ok "t_end_s = 1e9: $(cat "$tmp/err.txt")" ||
    fail "t_end error: $(cat "$tmp/err.txt")"

# finding 13: SIGTERM 143, SIGHUP 129, run_info t_end_s = the scenario's, t_reached_s = how far
for sig in TERM HUP; do
    "$exe" run --quiet --no-frames --set time.t_end_s=1000 --out "$tmp/sig$sig" &
    pid=$!
    for _ in $(seq 100); do ls "$tmp"/.sig$sig.run.tmp.*/ 2>/dev/null | grep -q trace.csv && break; sleep 0.05; done
    sleep 0.3
    kill -s $sig $pid
    wait $pid
    rc=$?
    want=$((128 + $(kill -l $sig)))
    te=$(awk -F' = ' '$1=="t_end_s" {print $2}' "$tmp/sig$sig/run_info.ini")
    tr=$(awk -F' = ' '$1=="t_reached_s" {print $2}' "$tmp/sig$sig/run_info.ini")
    [ "$rc" = "$want" ] && [ "$te" = 1000 ] && awk -v t="$tr" 'BEGIN {exit !(t > 0 && t < 1000)}' &&
        grep -q "^stopped_by_signal = $(kill -l $sig)$" "$tmp/sig$sig/run_info.ini" &&
        ok "SIG$sig: exit $rc, t_end_s = $te, t_reached_s = $tr" || fail "SIG$sig: exit $rc, t_end_s $te, t_reached_s $tr"
done

finish cli_preflight
