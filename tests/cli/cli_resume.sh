#!/bin/bash
# The run archive end to end: h5py (Debian python3-h5py, /usr/bin/python3) reads the
# paths README documents and they agree with trace.csv; `resume` after a kill -9 at
# exact moments (a random step, inside an archive write before and after its flush,
# between a frame's temporary and its rename, an in-place write torn at a page boundary)
# and at random times, and after SIGTERM,
# gives trace.csv, every frame and run.h5 byte-identical to an uninterrupted run;
# resume extends a finished run to a later t_end; changed scenarios, other versions and
# bad archives are refused with exit 2.
# usage: bash cli_resume.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"
py=/usr/bin/python3
frames=1
"$exe" run --quiet --no-frames --out "$tmp/probe" --set time.t_end_s=0.001 2>&1 | grep -q "OSMesa" && frames=0
nf=""
[ "$frames" = 0 ] && nf="--no-frames"
small=(--set mesh.nr=5 --set mesh.ngamma=7 --set mesh.nphi=12 --set output.width_px=256 --set output.height_px=144
    --set pendulum.theta0_deg=20)
args=(--quiet $nf "${small[@]}" --set time.t_end_s=0.6)

# same folder contents, temporaries of a killed process aside (folder hygiene: issue 9)
same_run() { # REF DIR WHAT
    local d
    d=$(diff -r -x '*.tmp.*' -x run_info.ini -x scenario.ini -x .curiepend.lock "$1" "$2" 2>&1)
    cmp -s <(tail -n +2 "$1/scenario.ini") <(tail -n +2 "$2/scenario.ini") || d="$d scenario.ini differs"
    [ -z "$d" ] && ok "$3: trace, frames, scenario and run.h5 byte-identical" || fail "$3: $(echo "$d" | head -3)"
}

t_ref0=$(date +%s%N)
"$exe" run "${args[@]}" --out "$tmp/ref" || fail "reference run"
ref_ms=$((($(date +%s%N) - t_ref0) / 1000000)) # the kills at random times below scale with it
nsnap=$(ls "$tmp/ref/frames" 2>/dev/null | wc -l)
[ "$frames" = 0 ] || [ "$nsnap" = 19 ] && ok "reference: 19 frames" || fail "reference: $nsnap frames"

# 1. h5py reads the documented layout, and it agrees with the trace
$py - "$tmp/ref/run.h5" "$tmp/ref/trace.csv" <<'PY' && ok "h5py reads the documented paths; they match trace.csv" || fail "h5py check"
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
assert f.attrs["format"] == b"curiepend-archive" or f.attrs["format"] == "curiepend-archive"
assert int(f.attrs["format_version"]) == 1
scen = f["scenario_ini"][()]
assert b"[time]" in scen and b"t_end_s = 0.6" in scen, scen[:200]
pos = f["grid/pos0_m"][...]; vol = f["grid/volume_m3"][...]; area = f["grid/area_m2"][...]
n = pos.shape[0]
assert pos.shape == (n, 3) and vol.shape == (n,) and n == 1 + 4 * (2 + 5 * 12)
R = 0.015
assert abs(vol.sum() - 4 / 3 * np.pi * R**3) < 1e-12 and abs(area.sum() - 4 * np.pi * R**2) < 1e-12
assert f["grid/cell_offsets"].shape == f["grid/cell_types"].shape
assert f["magnet/center_m"].shape == (3,) and f["magnet/half_size_m"].shape == (3,)
s = f["snapshots"]
k = s["step"].shape[0]
assert k == 19, k
for name, shape in [("T_K", (k, n)), ("M_A_m", (k, n, 3)), ("Mabs_A_m", (k, n)), ("h_W_m2K", (k, area.shape[0])),
                    ("t_s", (k,)), ("theta_rad", (k,)), ("omega_rad_s", (k,)), ("heater_on", (k,)),
                    ("Q_in_J", (k,)), ("Q_conv_J", (k,)), ("Q_rad_J", (k,)), ("E_stored_J", (k,))]:
    assert s[name].shape == shape, (name, s[name].shape, shape)
    assert s[name].attrs["unit"] is not None
T = s["T_K"][...]; M = s["M_A_m"][...]; Ma = s["Mabs_A_m"][...]
assert np.all(T.max(axis=1) == s["T_max_K"][...]) and np.all(T.min(axis=1) == s["T_min_K"][...])
assert np.allclose(np.sqrt((M**2).sum(axis=2)), Ma, rtol=1e-12, atol=1e-9)
assert np.all(s["t_s"][...] == s["step"][...] * 1e-3)
# each snapshot's step row of trace.csv holds the same theta, T_max and Q_in (10 digits)
rows = np.genfromtxt(sys.argv[2], delimiter=",", names=True)
for j, st in enumerate(s["step"][...]):
    r = rows[st]
    assert abs(r["theta_deg"] - np.degrees(s["theta_rad"][j])) <= 1e-8 * max(1, abs(r["theta_deg"]))
    assert abs(r["T_max_C"] - (s["T_max_K"][j] - 273.15)) <= 1e-6
    assert abs(r["Q_in_J"] - s["Q_in_J"][j]) <= 1e-9 * max(1, abs(r["Q_in_J"]))
text = bytes(f["trace/csv"][: f["trace/end"][-1]])
assert open(sys.argv[2], "rb").read().split(b"\n", 1)[1].startswith(text)
PY

# 2. kill -9 at exact moments, then resume
kill_resume() { # SITE:N
    rm -rf "$tmp/k" "$tmp"/.k.run.tmp.*
    CURIEPEND_FAULT_KILL=$1 "$exe" run "${args[@]}" --out "$tmp/k" 2>/dev/null
    local rc=$?
    [ "$rc" = 137 ] || { fail "$1: run exit $rc, expected 137 (SIGKILL)"; return; }
    local killed
    killed=$(ls -d "$tmp"/.k.run.tmp.* 2>/dev/null | head -1)
    if [ "${1%%:*}" = archive_tear ]; then # the torn write was journaled first (h5_journal.h)
        local jl
        jl=$(stat -c %s "$killed/run.h5.journal" 2>/dev/null || echo 0)
        [ "$jl" -gt 32 ] && ok "$1: the journal holds what the torn write replaced ($jl bytes)" ||
            fail "$1: journal of $jl bytes after a torn write"
    fi
    "$exe" resume "$tmp/k" --quiet 2>"$tmp/err.txt" || { fail "$1: resume: $(cat "$tmp/err.txt")"; return; }
    same_run "$tmp/ref" "$tmp/k" "kill at $1"
}
step=$((RANDOM % 590 + 5))
kill_resume "step:$step"
kill_resume "step:1"
kill_resume "archive_rows:$((RANDOM % 17 + 2))"
kill_resume "archive_commit:$((RANDOM % 17 + 2))"
kill_resume "archive_commit:1"
# SIGKILL from the PNG worker while the main thread is inside the archive's flush: a
# multi-page in-place write cut at a page boundary (the failure of issue 7), and the same
# cut made deterministically (this run makes more than 200 such writes)
[ "$frames" = 1 ] && kill_resume "frame_write:$((RANDOM % 19 + 1))"
kill_resume "archive_tear:1"
kill_resume "archive_tear:$((RANDOM % 150 + 2))"

# 1b. `curiepend diff` reads a torn archive as resume does, with the journal laid over it:
# the snapshots before the kill compare (exit 1: fewer rows), not "corrupted" (exit 2;
# without the journal, archive_tear:1 leaves row 0 of a dataset failing its checksum)
rm -rf "$tmp/k" "$tmp"/.k.run.tmp.*
CURIEPEND_FAULT_KILL=archive_tear:1 "$exe" run "${args[@]}" --out "$tmp/k" 2>/dev/null
torn=$(ls -d "$tmp"/.k.run.tmp.* 2>/dev/null | head -1)
"$exe" diff "$tmp/ref" "$torn" --exclude 'frames/*' >"$tmp/diff_torn.txt" 2>&1
rc=$?
grep -q '^differ  archive  run.h5: .*snapshots/T_K: shape' "$tmp/diff_torn.txt" && [ "$rc" = 1 ] &&
    ok "diff on a torn archive: exit 1, shapes differ, the shared snapshots read" ||
    fail "diff on a torn archive: exit $rc: $(grep run.h5 "$tmp/diff_torn.txt" | head -2)"

# 2a. a resume that is refused keeps the interrupted run (its staging folder holds the
# only archive); the next resume finishes it
rm -rf "$tmp/k" "$tmp"/.k.run.tmp.*
CURIEPEND_FAULT_KILL=archive_tear:40 "$exe" run "${args[@]}" --out "$tmp/k" 2>/dev/null
"$exe" resume "$tmp/k" --quiet --set mesh.nr=6 >/dev/null 2>&1
rc=$?
ls "$tmp"/.k.run.tmp.*/run.h5 >/dev/null 2>&1 && [ "$rc" = 2 ] && ok "refused resume (exit 2) keeps the killed run" ||
    fail "refused resume: exit $rc, staging folder: $(ls -d "$tmp"/.k.run.tmp.* 2>&1)"
"$exe" resume "$tmp/k" --quiet 2>"$tmp/err.txt" || fail "resume after a refused one: $(cat "$tmp/err.txt")"
same_run "$tmp/ref" "$tmp/k" "resumed after a refused resume"

# 2b. a killed run's archive opens as it is: h5py without swmr=True, h5dump, and it holds
# every snapshot before the kill with the reference run's values
rm -rf "$tmp/o" "$tmp"/.o.run.tmp.*
CURIEPEND_FAULT_KILL=step:400 "$exe" run "${args[@]}" --out "$tmp/o" 2>/dev/null
killed=$(ls "$tmp"/.o.run.tmp.*/run.h5 2>/dev/null | head -1)
jl=$(stat -c %s "$killed.journal" 2>/dev/null || echo none)
[ "$jl" = 32 ] && ok "killed between two snapshots' writes: run.h5.journal is its 32-byte header" ||
    fail "killed between two snapshots' writes: run.h5.journal has $jl bytes"
$py - "$killed" "$tmp/ref/run.h5" <<'PY' && ok "killed run: h5py opens run.h5 without swmr=True; its 12 snapshots equal the reference's" || fail "h5py on a killed run's archive"
import sys, h5py, numpy as np
f, r = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
k = f["snapshots/step"].shape[0]
assert k == 12, k  # frame times 0, 1/30, ..., 11/30 s (step 367) come before the kill
for name in ("T_K", "M_A_m", "theta_rad", "Q_in_J"):
    assert f["snapshots/" + name].shape[0] >= k
    assert np.array_equal(f["snapshots/" + name][:k], r["snapshots/" + name][:k]), name
PY
if command -v h5dump >/dev/null; then
    h5dump -d /snapshots/step "$killed" >"$tmp/h5dump.txt" 2>&1 && grep -q "( 12 ) / ( H5S_UNLIMITED )" "$tmp/h5dump.txt" &&
        grep -q "333, 367" "$tmp/h5dump.txt" &&
        ok "killed run: h5dump reads /snapshots/step" || fail "h5dump on a killed run: $(head -c 300 "$tmp/h5dump.txt")"
else
    fail "h5dump missing (Debian hdf5-tools)"
fi

# 2c. output.video with output.frames = false: resume encodes the video again from frame
# 0 (the killed run's encoder died with it) and writes no PNG; the folder, video
# included, is byte-identical to an uninterrupted run's
if [ "$frames" = 1 ]; then
    vargs=("${args[@]}" --set output.video=v.mp4 --set output.frames=false)
    "$exe" run "${vargs[@]}" --out "$tmp/vref" || fail "video reference run"
    for kp in "step:$((RANDOM % 590 + 5))" "archive_tear:$((RANDOM % 100 + 1))"; do
        rm -rf "$tmp/v" "$tmp"/.v.run.tmp.*
        CURIEPEND_FAULT_KILL=$kp "$exe" run "${vargs[@]}" --out "$tmp/v" 2>/dev/null
        "$exe" resume "$tmp/v" --quiet 2>"$tmp/err.txt" || fail "video, kill at $kp: resume: $(cat "$tmp/err.txt")"
        n=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 \
            "$tmp/v/v.mp4" 2>&1)
        [ "$n" = 19 ] && [ ! -e "$tmp/v/frames" ] && ok "video only, kill at $kp: ffprobe counts 19 frames; no PNG" ||
            fail "video only, kill at $kp: ffprobe '$n', frames folder: $(ls -d "$tmp/v/frames" 2>&1)"
        same_run "$tmp/vref" "$tmp/v" "video only, kill at $kp"
    done
fi

# the frames of ranges = run are drawn after the simulation: killed in the middle of them
[ "$frames" = 1 ] && kill_resume "frame_draw:$((RANDOM % 17 + 2))"

# 3. kill -9 and SIGTERM at random times (what HDF5 was doing is unknown)
for i in 1 2 3; do
    # a random moment inside the run: a fraction of the reference run's wall time (an idle
    # machine finishes in well under a second); if the run still got to its end first,
    # try again earlier, so the kill always lands inside a run
    frac=$((5 + RANDOM % 70))
    for attempt in 1 2 3 4; do
        rm -rf "$tmp/r" "$tmp"/.r.run.tmp.*
        "$exe" run "${args[@]}" --out "$tmp/r" 2>/dev/null &
        pid=$!
        sleep "$(awk -v ms="$ref_ms" -v f="$frac" 'BEGIN {printf "%.3f", ms * f / 100000}')"
        sig=KILL
        [ "$i" = 3 ] && sig=TERM
        kill -s $sig $pid 2>/dev/null
        wait $pid 2>/dev/null
        [ -f "$tmp/r/run_info.ini" ] && grep -q "complete = true" "$tmp/r/run_info.ini" || break
        frac=$((frac / 2))
    done
    if [ -f "$tmp/r/run_info.ini" ] && grep -q "complete = true" "$tmp/r/run_info.ini"; then
        fail "SIG$sig $i came after the run had finished in 4 tries: not a test of resume"
    elif ls -d "$tmp"/.r.run.tmp.*/run.h5 "$tmp/r/run.h5" 2>/dev/null | grep -q .; then
        "$exe" resume "$tmp/r" --quiet 2>"$tmp/err.txt" || fail "SIG$sig $i: resume: $(cat "$tmp/err.txt")"
        same_run "$tmp/ref" "$tmp/r" "SIG$sig at a random time ($i, $frac % of the run)"
    else
        ok "SIG$sig $i came before the archive existed"
    fi
done

# 3b. a full disk (a file-size limit) stops the run with exit 1 before HDF5 writes into
# space the file does not own; resume finishes it
for lim in 300 700; do
    rm -rf "$tmp/f"
    (trap '' XFSZ; ulimit -f $lim; "$exe" run "${args[@]}" --out "$tmp/f" 2>"$tmp/err.txt")
    rc=$?
    [ "$rc" = 1 ] && grep -q "File too large" "$tmp/err.txt" && ok "full disk at $lim blocks: exit 1" ||
        fail "full disk at $lim blocks: exit $rc $(cat "$tmp/err.txt")"
    "$exe" resume "$tmp/f" --quiet 2>"$tmp/err.txt" || fail "full disk $lim: resume: $(cat "$tmp/err.txt")"
    same_run "$tmp/ref" "$tmp/f" "resumed after a full disk ($lim blocks)"
done

# 4. a finished shorter run extended to the reference's end
"$exe" run --quiet $nf "${small[@]}" --set time.t_end_s=0.25 --out "$tmp/e" || fail "short run"
"$exe" resume "$tmp/e" --quiet --set time.t_end_s=0.6 2>"$tmp/err.txt" || fail "extend: $(cat "$tmp/err.txt")"
same_run "$tmp/ref" "$tmp/e" "0.25 s run extended to 0.6 s"

# 5. refused: other keys, another scenario in the folder, another version, bad archives
expect2() { # WHAT PATTERN CMD...
    local what=$1 pat=$2
    shift 2
    "$@" >"$tmp/out.txt" 2>&1
    local rc=$?
    [ "$rc" = 2 ] && grep -qi -- "$pat" "$tmp/out.txt" && ok "$what: exit 2" ||
        fail "$what: exit $rc, message: $(head -c 300 "$tmp/out.txt")"
}
cp -r "$tmp/ref" "$tmp/x"
expect2 "resume --set mesh.nr" "only time.t_end_s" "$exe" resume "$tmp/x" --set mesh.nr=6
sed -i 's/^T0_C = .*/T0_C = 300/' "$tmp/x/scenario.ini"
expect2 "scenario.ini of another run" "another scenario" "$exe" resume "$tmp/x"
cp "$tmp/ref/scenario.ini" "$tmp/x/scenario.ini"
$py -c "import h5py,sys; f=h5py.File(sys.argv[1],'a'); f.attrs.modify('program', b'curiepend 0.0.9')" "$tmp/x/run.h5"
expect2 "archive of another version" "curiepend 0.0.9" "$exe" resume "$tmp/x"
rm "$tmp/x/run.h5"
expect2 "missing run.h5" "run.h5" "$exe" resume "$tmp/x"
head -c 5000 "$tmp/ref/run.h5" >"$tmp/x/run.h5"
expect2 "truncated run.h5" "run.h5" "$exe" resume "$tmp/x"
echo "not hdf5" >"$tmp/x/run.h5"
expect2 "text as run.h5" "not an HDF5 file" "$exe" resume "$tmp/x"
$py -c "import h5py,sys; f=h5py.File(sys.argv[1],'w'); f['x']=[1,2,3]" "$tmp/x/run.h5"
expect2 "foreign HDF5 file" "not a curiepend archive" "$exe" resume "$tmp/x"
# corrupted: bytes flipped inside the snapshot data (chunks carry Fletcher-32 checksums)
size=$(stat -c %s "$tmp/ref/run.h5")
for frac in 30 55 80; do
    cp "$tmp/ref/run.h5" "$tmp/x/run.h5"
    printf '\xff\x00\xff\x00\xff\x00\xff\x00' | dd of="$tmp/x/run.h5" bs=1 seek=$((size * frac / 100)) conv=notrunc status=none
    "$exe" resume "$tmp/x" --quiet >"$tmp/out.txt" 2>&1
    rc=$?
    [ "$rc" = 2 ] && ok "corrupted at $frac %: exit 2 ($(head -c 120 "$tmp/out.txt"))" ||
        fail "corrupted at $frac %: exit $rc $(head -c 300 "$tmp/out.txt")"
done
finish cli_resume
