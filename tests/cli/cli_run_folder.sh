#!/bin/bash
# The output folder is one unit (README "The output folder"; issue 9 findings 1-5):
# - fault test: a run B into a folder holding a complete run A, killed with SIGKILL,
#   SIGHUP or SIGTERM at random moments: after every kill the folder holds A unchanged
#   or B whole and marked (run_id, complete, counts that match the files) - never a mix;
#   the next start leaves no temporary (staging folders, *.tmp.PID) behind;
# - two concurrent runs into one folder: the second is refused at once naming the
#   first's pid, the first completes untouched;
# - a full disk (file-size limit) keeps the previous run whole, run_info.ini included;
# - a folder that is not a run folder is refused, not emptied.
# usage: bash cli_run_folder.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"

frames=1
"$exe" run --quiet --out "$tmp/probe" --set time.t_end_s=0.001 --set output.width_px=256 \
    --set output.height_px=144 2>"$tmp/probe.txt" || frames=0
grep -q "frames need OSMesa" "$tmp/probe.txt" && frames=0
A=(--quiet --set time.t_end_s=0.04 --set output.width_px=256 --set output.height_px=144)
B=(--quiet --set time.t_end_s=0.2 --set magnet.gap_m=0.015 --set output.width_px=256 --set output.height_px=144)
if [ "$frames" = 0 ]; then
    echo "note: no frames in this build; the folder checks run on trace, scenario and run_info"
    A+=(--no-frames)
    B+=(--no-frames)
fi

# every file of the folder with its checksum (the lock file is not part of a run)
snap() { (cd "$1" && find . -type f ! -name .curiepend.lock | sort | xargs -r cksum); }
info() { awk -F' = ' -v k="$2" '$1==k {print $2}' "$1/run_info.ini" 2>/dev/null; }
png_width() { od -An -tu1 -j16 -N4 "$1" | awk '{print $1*16777216 + $2*65536 + $3*256 + $4}'; }
temporaries() { { ls -a "$tmp" | grep "^\.$1\.run\.tmp\."; find "$tmp/$1" -name '*.tmp.*'; } 2>/dev/null; }

# the folder holds run B whole: its scenario, its frames only, counts matching run_info
check_b_whole() {
    local d=$1 why=""
    [ -f "$d/run_info.ini" ] || why="no run_info.ini"
    grep -q '^gap_m = 0.015$' "$d/scenario.ini" 2>/dev/null || why="$why; scenario.ini is not B's"
    local rows=$(($(wc -l <"$d/trace.csv") - 1))
    [ "$rows" = "$(info "$d" trace_rows)" ] || why="$why; trace has $rows rows, run_info says $(info "$d" trace_rows)"
    local nf
    nf=$(find "$d/frames" -name 'frame_*.png' 2>/dev/null | wc -l)
    [ "$nf" = "$(info "$d" frames)" ] || why="$why; $nf PNGs, run_info says frames = $(info "$d" frames)"
    for f in "$d"/frames/frame_*.png; do
        [ -f "$f" ] || continue
        [ "$(png_width "$f")" = 256 ] || why="$why; $(basename "$f") is not B's"
    done
    local complete steps planned
    complete=$(info "$d" complete)
    steps=$(info "$d" steps)
    planned=$(info "$d" steps_planned)
    if [ "$complete" = true ]; then
        [ "$steps" = "$planned" ] || why="$why; complete with $steps of $planned steps"
    else
        [ "$complete" = false ] && [ "$steps" -lt "$planned" ] || why="$why; complete = '$complete', $steps of $planned steps"
    fi
    echo "$why"
}

# 1. fault test
seed=${CPD_FAULT_SEED:-$$}
RANDOM=$seed
echo "note: fault test seed $seed (CPD_FAULT_SEED=$seed repeats the delays)"
start=$(date +%s.%N)
"$exe" run "${B[@]}" --out "$tmp/timing" || fail "run B alone"
b_ms=$(awk -v s="$start" -v e="$(date +%s.%N)" 'BEGIN {printf "%d", (e - s) * 1000}')
sigs=(KILL HUP TERM)
trials=20
old=0
new=0
mixed=0
left=0
for i in $(seq $trials); do
    # the next start after a kill: a complete run A (and it must clean up)
    "$exe" run "${A[@]}" --out "$tmp/D" || fail "trial $i: run A"
    t=$(temporaries D)
    [ -z "$t" ] || { left=$((left + 1)); echo "trial $i: temporaries after a complete run: $t"; }
    [ "$(info "$tmp/D" complete)" = true ] || fail "trial $i: run A not complete"
    before=$(snap "$tmp/D")
    a_id=$(info "$tmp/D" run_id)
    sig=${sigs[$((i % 3))]}
    delay_ms=$((RANDOM % (b_ms + 50)))
    "$exe" run "${B[@]}" --out "$tmp/D" &
    pid=$!
    sleep "$(awk -v d="$delay_ms" 'BEGIN {printf "%.3f", d / 1000}')"
    kill -s "$sig" $pid 2>/dev/null
    wait $pid
    rc=$?
    if [ "$(snap "$tmp/D")" = "$before" ]; then
        old=$((old + 1))
    else
        why=$(check_b_whole "$tmp/D")
        [ "$(info "$tmp/D" run_id)" != "$a_id" ] || why="$why; run_id is still A's"
        if [ -n "$why" ]; then
            mixed=$((mixed + 1))
            echo "trial $i (SIG$sig after $delay_ms ms, exit $rc): mixed folder:$why"
            ls -la "$tmp/D" "$tmp/D/frames" 2>&1 | head -40
        else
            new=$((new + 1))
        fi
    fi
    case $rc in
    0 | 137 | 129 | 143) ;;
    *) fail "trial $i: SIG$sig exit $rc (want 128 + signal, or 0 when B had finished)" ;;
    esac
done
"$exe" run "${A[@]}" --out "$tmp/D" || fail "run A after the last trial"
t=$(temporaries D)
[ -z "$t" ] || left=$((left + 1))
echo "note: $trials kills: $old left A unchanged, $new left B whole, $mixed mixed; $left with temporaries"
[ "$mixed" = 0 ] && ok "after $trials kills the folder holds A unchanged ($old) or B whole ($new), never a mix" ||
    fail "$mixed of $trials kills left a mixed folder"
[ "$left" = 0 ] && ok "no temporary survives the next start" || fail "temporaries survived $left starts"
[ "$old" -gt 0 ] && [ "$new" -gt 0 ] && ok "kills landed before and after the commit" ||
    echo "note: all kills on one side of the commit ($old old, $new new)"

# 2. two concurrent runs: the second is refused at once, the first completes untouched
# X must still hold the lock when the second run reaches it (~0.1 s after its start): a
# 0.4-s X ran on for only ~0.09 s after its staging folder appeared once the archive was
# written on its own thread, so X simulates 2 s
X=(--quiet --set time.t_end_s=2 --set output.width_px=256 --set output.height_px=144)
[ "$frames" = 0 ] && X+=(--no-frames)
"$exe" run "${X[@]}" --out "$tmp/E" &
xpid=$!
# X holds the lock once its staging folder exists (model and renderer come first: wait up to 30 s)
for _ in $(seq 1500); do ls -a "$tmp" | grep -q '^\.E\.run\.tmp\.' && break; sleep 0.02; done
ls -a "$tmp" | grep -q '^\.E\.run\.tmp\.' || fail "the first run did not start within 30 s"
s0=$(date +%s%N)
"$exe" run --quiet --no-frames --set time.t_end_s=0.01 --out "$tmp/E" 2>"$tmp/second.txt"
rc=$?
ms=$((($(date +%s%N) - s0) / 1000000))
grep -q "in use by another curiepend run (pid $xpid)" "$tmp/second.txt" && [ "$rc" = 1 ] &&
    ok "second run refused in $ms ms, exit 1: $(cat "$tmp/second.txt")" ||
    fail "second run: exit $rc: $(cat "$tmp/second.txt")"
wait $xpid
rc=$?
rows=$(($(wc -l <"$tmp/E/trace.csv") - 1))
nf=$(find "$tmp/E/frames" -name 'frame_*.png' 2>/dev/null | wc -l)
want_nf=61
[ "$frames" = 0 ] && want_nf=0
[ "$rc" = 0 ] && [ "$rows" = 2001 ] && [ "$nf" = "$want_nf" ] && [ "$(info "$tmp/E" complete)" = true ] &&
    [ "$(info "$tmp/E" frames)" = "$want_nf" ] && [ "$(info "$tmp/E" trace_rows)" = 2001 ] &&
    ok "first run completed untouched: 2001 rows, $nf frames" ||
    fail "first run: exit $rc, $rows rows, $nf frames: $(cat "$tmp/E/run_info.ini")"

# 3. full disk (file-size limit) into a complete run: the whole folder is kept, run_info.ini too
before=$(snap "$tmp/D")
(trap '' XFSZ; ulimit -f 16; "$exe" run "${A[@]}" --set time.t_end_s=0.5 --out "$tmp/D") 2>"$tmp/full.txt"
rc=$?
[ "$rc" = 1 ] && [ "$(snap "$tmp/D")" = "$before" ] && [ -z "$(temporaries D)" ] &&
    ok "full disk: exit 1, previous run kept whole: $(cat "$tmp/full.txt")" ||
    fail "full disk: exit $rc, folder changed or temporaries left: $(cat "$tmp/full.txt")"
(trap '' XFSZ; ulimit -f 16; "$exe" run "${A[@]}" --set time.t_end_s=0.5 --out "$tmp/G") 2>/dev/null
[ -z "$(ls "$tmp/G")" ] && ok "full disk into a new folder: no run_info.ini claiming rows or frames" ||
    fail "full disk, new folder holds: $(ls "$tmp/G")"

# 4. dead runs' temporaries are removed at the next start
mkdir -p "$tmp/D/frames" "$tmp/.D.run.tmp.999999"
touch "$tmp/D/trace.csv.tmp.999999" "$tmp/D/frames/frame_00001.png.tmp.999999" "$tmp/.D.run.tmp.999999/trace.csv"
"$exe" run "${A[@]}" --out "$tmp/D" && [ -z "$(temporaries D)" ] &&
    ok "dead runs' temporaries removed at the next start" || fail "temporaries left: $(temporaries D)"

# 5. a folder that is not a run folder is refused, not emptied
mkdir -p "$tmp/docs" "$tmp/o/frames/frame_00000.png"
echo "my notes" >"$tmp/docs/notes.txt"
"$exe" run "${A[@]}" --out "$tmp/docs" 2>"$tmp/docs.txt"
rc=$?
[ "$rc" = 2 ] && [ "$(cat "$tmp/docs/notes.txt")" = "my notes" ] && grep -q "not a curiepend run folder" "$tmp/docs.txt" &&
    ok "a folder with other files is refused: $(cat "$tmp/docs.txt")" || fail "docs folder: exit $rc: $(cat "$tmp/docs.txt")"
"$exe" run "${A[@]}" --out "$tmp/o" 2>/dev/null
rc=$?
[ "$rc" = 2 ] && [ -d "$tmp/o/frames/frame_00000.png" ] && [ ! -e "$tmp/o/run_info.ini" ] &&
    ok "frames/frame_00000.png a folder: refused, no run_info.ini counting a frame" || fail "o: exit $rc"

finish cli_run_folder
