#!/bin/bash
# The archive's writer thread (README "The run archive", "Writer thread"): a run whose
# snapshots are written on the thread gives run.h5, trace.csv and every frame byte for
# byte as one writing them on the run loop (CURIEPEND_ARCHIVE_WRITER=sync); a full disk
# (a file-size limit) met on the thread gives the same exit status, the same message, the
# same run.h5 (every snapshot before the failing one) and the same frames as met
# synchronously; SIGTERM
# writes every snapshot handed over before the file is closed; a bad value is refused
# before any file exists.
# usage: bash cli_archive_writer.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"
py=/usr/bin/python3
nf=""
"$exe" run --quiet --no-frames --out "$tmp/probe" --set time.t_end_s=0.001 2>&1 | grep -q "OSMesa" && nf="--no-frames"
small=(--set mesh.nr=5 --set mesh.ngamma=7 --set mesh.nphi=12 --set output.width_px=256 --set output.height_px=144
    --set pendulum.theta0_deg=20)

# 1. thread against sync: the same bytes (frames drawn from the archive after the run
# too: output.T_range = run by default, read once the thread has written every snapshot)
for what in "frames:$nf" "no frames:--no-frames"; do
    flags=${what#*:}
    for mode in sync thread; do
        # into the same --out (scenario.ini names it), moved aside
        CURIEPEND_ARCHIVE_WRITER=$mode "$exe" run --quiet $flags "${small[@]}" --set time.t_end_s=0.6 \
            --out "$tmp/o" || fail "${what%%:*}: $mode run"
        mv "$tmp/o" "$tmp/$mode"
    done
    d=$(diff -r -x run_info.ini -x .curiepend.lock "$tmp/sync" "$tmp/thread" 2>&1)
    n=$(ls "$tmp/thread/frames" 2>/dev/null | wc -l)
    [ -z "$d" ] && cmp -s "$tmp/sync/run.h5" "$tmp/thread/run.h5" &&
        ok "${what%%:*}: run.h5, trace.csv and $n frames byte-identical, thread and sync" ||
        fail "${what%%:*}: thread and sync differ: $(echo "$d" | head -3)"
    rm -rf "$tmp/sync" "$tmp/thread"
done

# 2. a full disk met on the writer thread: the error of the synchronous writer
for lim in 300 700; do
    for mode in sync thread; do # into the same --out, so the messages name the same file
        (trap '' XFSZ; ulimit -f $lim; CURIEPEND_ARCHIVE_WRITER=$mode "$exe" run --quiet $nf "${small[@]}" \
            --set time.t_end_s=0.6 --out "$tmp/f" 2>&1) | sed 's/\.run\.tmp\.[0-9]*/.run.tmp.PID/' >"$tmp/err_$mode.txt"
        echo "${PIPESTATUS[0]}" >"$tmp/rc_$mode.txt"
        mv "$tmp/f" "$tmp/f_$mode"
    done
    rs=$(cat "$tmp/rc_sync.txt") rt=$(cat "$tmp/rc_thread.txt")
    [ "$rs" = 1 ] && [ "$rt" = 1 ] && cmp -s "$tmp/err_sync.txt" "$tmp/err_thread.txt" &&
        grep -q "File too large" "$tmp/err_thread.txt" &&
        ok "full disk at $lim blocks: exit 1 and the same message: $(head -c 160 "$tmp/err_thread.txt")" ||
        fail "full disk at $lim blocks: sync exit $rs '$(cat "$tmp/err_sync.txt")', thread exit $rt '$(cat "$tmp/err_thread.txt")'"
    # the frames of the snapshots before the failure are drawn from the archive, with its
    # extremes (not those of snapshots handed to the thread and dropped)
    cmp -s "$tmp/f_sync/run.h5" "$tmp/f_thread/run.h5" && diff -r "$tmp/f_sync/frames" "$tmp/f_thread/frames" >/dev/null 2>&1 &&
        ok "full disk at $lim blocks: run.h5 ($(stat -c %s "$tmp/f_thread/run.h5") bytes) and $(ls "$tmp/f_thread/frames" 2>/dev/null | wc -l) frames byte-identical" ||
        fail "full disk at $lim blocks: run.h5 differs: $(ls -l "$tmp/f_sync/run.h5" "$tmp/f_thread/run.h5" 2>&1)"
    rm -rf "$tmp"/f_*
done

# 3. SIGTERM: what was handed over is written, then closed (a longer run, so the signal
# lands inside it; without frames a snapshot every 1/30 s of simulated time)
"$exe" run --quiet --no-frames "${small[@]}" --set time.t_end_s=30 --out "$tmp/t" &
pid=$!
for i in $(seq 100); do # until the run has an archive with a few snapshots in it
    [ "$(stat -c %s "$tmp"/.t.run.tmp.*/run.h5 2>/dev/null | head -1)" -gt 200000 ] 2>/dev/null && break
    sleep 0.05
done
kill -TERM $pid
wait $pid
rc=$?
$py - "$tmp/t/run.h5" "$tmp/t/run_info.ini" <<'PY' && [ "$rc" = 143 ] &&
import sys, h5py, re
f = h5py.File(sys.argv[1], "r")
info = open(sys.argv[2]).read()
steps = int(re.search(r"^steps = (\d+)", info, re.M).group(1))
assert "complete = false" in info, info
st = f["snapshots/step"][...]
# one snapshot per frame time k/30 s (dt = 1 ms): every frame time up to the last step
# done is in the file, none is missing at the end
want = [round(k * 1000 / 30) for k in range(len(st) + 1)]
assert list(st) == want[: len(st)], (list(st)[-3:], want[len(st) - 3 : len(st)])
assert want[len(st)] > steps, (len(st), steps)
assert f["trace/end"].shape[0] == len(st)
print(len(st), "snapshots up to step", steps)
PY
    ok "SIGTERM: exit 143, every snapshot up to the stop is in run.h5" || fail "SIGTERM: exit $rc, archive incomplete"

# 4. a bad value of the knob: exit 2 and no file
CURIEPEND_ARCHIVE_WRITER=later "$exe" run --quiet --no-frames --out "$tmp/b" --set time.t_end_s=0.01 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 2 ] && [ ! -e "$tmp/b" ] && grep -q "CURIEPEND_ARCHIVE_WRITER=later" "$tmp/err.txt" &&
    ok "CURIEPEND_ARCHIVE_WRITER=later: exit 2, no file" || fail "bad knob: exit $rc, $(cat "$tmp/err.txt")"
# ... and for resume, before its rebuild writes anything: the folder as it was
"$exe" run --quiet --no-frames "${small[@]}" --out "$tmp/r" --set time.t_end_s=0.1 || fail "resume's run"
cp -r "$tmp/r" "$tmp/r0"
CURIEPEND_ARCHIVE_WRITER=later "$exe" resume "$tmp/r" --set time.t_end_s=0.2 2>"$tmp/err.txt"
rc=$?
d=$(diff -r -x .curiepend.lock "$tmp/r0" "$tmp/r" 2>&1; ls -a "$(dirname "$tmp/r")" | grep -c "^\.r\.")
[ "$rc" = 2 ] && [ "$d" = 0 ] && grep -q "CURIEPEND_ARCHIVE_WRITER=later" "$tmp/err.txt" &&
    ok "resume with CURIEPEND_ARCHIVE_WRITER=later: exit 2, the folder unchanged" ||
    fail "resume, bad knob: exit $rc, $d, $(cat "$tmp/err.txt")"
# the same resume with the knob unset runs to its end (from an earlier snapshot than the
# last: its column of trace ends holds more values than the replay uses)
"$exe" resume --quiet "$tmp/r" --set time.t_end_s=0.2 && [ "$(($(wc -l <"$tmp/r/trace.csv")))" -gt 150 ] &&
    ok "resume to 0.2 s after the refused one" || fail "resume to 0.2 s"
finish cli_archive_writer
