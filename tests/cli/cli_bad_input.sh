#!/bin/bash
# Bad input gives a clear error, exit status 1 or 2, and no partial output:
# every case runs `curiepend run --out DIR` and checks that DIR gets no file.
# usage: bash cli_bad_input.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
fails=0
checks=0

# bad WANT_RC PATTERN ARGS... : run must fail with WANT_RC, stderr must contain PATTERN,
# and the output folder must hold no file
bad() {
    local want=$1 pat=$2
    shift 2
    checks=$((checks + 1))
    local out="$tmp/out$checks"
    "$exe" run --quiet --no-frames --out "$out" "$@" >"$tmp/stdout.txt" 2>"$tmp/stderr.txt"
    local rc=$?
    local files=""
    [ -d "$out" ] && files=$(find "$out" -type f | head -3)
    if [ "$rc" != "$want" ]; then
        echo "FAIL [$*]: exit $rc, want $want: $(cat "$tmp/stderr.txt")"
        fails=$((fails + 1))
    elif ! grep -q -- "$pat" "$tmp/stderr.txt"; then
        echo "FAIL [$*]: stderr lacks '$pat': $(cat "$tmp/stderr.txt")"
        fails=$((fails + 1))
    elif [ -n "$files" ]; then
        echo "FAIL [$*]: partial output left: $files"
        fails=$((fails + 1))
    else
        echo "ok [$*] -> $rc: $(head -c 160 "$tmp/stderr.txt")"
    fi
}

printf '[magnet]\ngap_m = 0.01\nbogus_key = 3\n' >"$tmp/unknown_key.ini"
printf '[magnet]\ngap_m = 0.01\ngap_m = 0.02\n' >"$tmp/dup.ini"
printf '[magnit]\ngap_m = 0.01\n' >"$tmp/unknown_section.ini"
printf '[magnet]\nthis line is not ini\n' >"$tmp/malformed.ini"
printf '[bob]\nradius_m = nan\n' >"$tmp/nan.ini"

bad 2 "unknown_key.ini:3" "$tmp/unknown_key.ini"
bad 2 "bogus_key" "$tmp/unknown_key.ini"
bad 2 "dup.ini:3" "$tmp/dup.ini"
bad 2 "magnit" "$tmp/unknown_section.ini"
bad 2 "malformed.ini:2" "$tmp/malformed.ini"
bad 2 "nan.ini:2" "$tmp/nan.ini"
bad 2 "cannot open" "$tmp/does_not_exist.ini"
bad 2 "magnet.gap_m" --set magnet.gap_m=-0.01
bad 2 "magnet.gap_m" --set magnet.gap_m=nan
bad 2 "bob.radius_m" --set bob.radius_m=inf
bad 2 "time.dt_s" --set time.dt_s=abc
bad 2 "theta_min" --set heater.theta_min_deg=50 --set heater.theta_max_deg=40
bad 2 "h_W_m2K" --set convection.model=fixed
bad 2 "mesh" --set mesh.nr=100000
bad 2 "mesh" --set mesh.nphi=2
bad 2 "intersects" --set magnet.size_x_m=0.3 --set magnet.size_y_m=0.01 --set magnet.tilt_deg=60 --set magnet.gap_m=0.002
bad 2 "unknown" --set nosuch.key=1
bad 2 "output.isotherms_C" --set output.isotherms_C=1,2,3,4,5,6,7,8,9
bad 2 "output.isotherms_C" --set output.isotherms_C=300,nan
bad 2 "output.cutaway" --set output.cutaway=zx
bad 2 "--set" --set magnet.gap_m
bad 2 "unknown option" --frobnicate
bad 2 "emissivity" --set bob.emissivity=1.5
# an output folder that cannot be written: below a regular file, or in /proc
touch "$tmp/regular_file"
checks=$((checks + 1))
"$exe" run --quiet --no-frames --out "$tmp/regular_file/sub" >/dev/null 2>"$tmp/stderr.txt"
rc=$?
if [ "$rc" = 1 ] && grep -q "regular_file/sub" "$tmp/stderr.txt"; then echo "ok [out below a file] -> 1: $(cat "$tmp/stderr.txt")"
else echo "FAIL [out below a file]: exit $rc: $(cat "$tmp/stderr.txt")"; fails=$((fails + 1)); fi
checks=$((checks + 1))
"$exe" run --quiet --no-frames --out /proc/curiepend_test >/dev/null 2>"$tmp/stderr.txt"
rc=$?
if [ "$rc" = 1 ]; then echo "ok [out in /proc] -> 1: $(cat "$tmp/stderr.txt")"
else echo "FAIL [out in /proc]: exit $rc: $(cat "$tmp/stderr.txt")"; fails=$((fails + 1)); fi

# a full disk mid-run (simulated with a file-size limit): exit 1, the previous good
# trace and scenario stay byte-identical, no temporary is left
"$exe" run --quiet --no-frames --out "$tmp/full" --set time.t_end_s=0.01 2>/dev/null
sum_before=$(cat "$tmp/full/trace.csv" "$tmp/full/scenario.ini" | cksum)
checks=$((checks + 1))
(trap '' XFSZ; ulimit -f 200; "$exe" run --quiet --no-frames --out "$tmp/full" --set time.t_end_s=2) 2>"$tmp/stderr.txt"
rc=$?
sum_after=$(cat "$tmp/full/trace.csv" "$tmp/full/scenario.ini" | cksum)
if [ "$rc" = 1 ] && [ "$sum_before" = "$sum_after" ] && ! ls "$tmp/full" | grep -q '\.tmp\.' &&
    grep -q "File too large" "$tmp/stderr.txt"; then
    echo "ok [full disk] -> 1, previous files kept: $(cat "$tmp/stderr.txt")"
else
    echo "FAIL [full disk]: exit $rc, files changed: $([ "$sum_before" = "$sum_after" ] && echo no || echo yes), $(ls "$tmp/full"): $(cat "$tmp/stderr.txt")"
    fails=$((fails + 1))
fi

# field: a bad points file prints no CSV
printf 'x,y,z\n0.1,0.2,0\n0.1,oops,0\n' >"$tmp/bad_points.csv"
checks=$((checks + 1))
"$exe" field --points "$tmp/bad_points.csv" >"$tmp/stdout.txt" 2>"$tmp/stderr.txt"
rc=$?
if [ "$rc" = 2 ] && [ ! -s "$tmp/stdout.txt" ] && grep -q "bad_points.csv:3" "$tmp/stderr.txt"; then
    echo "ok [field bad points] -> 2: $(cat "$tmp/stderr.txt")"
else echo "FAIL [field bad points]: exit $rc, stdout $(wc -c <"$tmp/stdout.txt") bytes: $(cat "$tmp/stderr.txt")"; fails=$((fails + 1)); fi
printf '0.0862,-0.1493,0\n' >"$tmp/inside.csv"
checks=$((checks + 1))
"$exe" field --points "$tmp/inside.csv" >"$tmp/stdout.txt" 2>"$tmp/stderr.txt"
rc=$?
if [ "$rc" = 2 ] && grep -q "inside the magnet" "$tmp/stderr.txt"; then echo "ok [field inside magnet] -> 2"
else echo "FAIL [field inside magnet]: exit $rc: $(cat "$tmp/stderr.txt")"; fails=$((fails + 1)); fi
# sweep: a point inside the magnet fails the whole sweep with no partial CSV
checks=$((checks + 1))
"$exe" sweep torque-angle --gaps 0.01,0.001 --set magnet.size_x_m=0.2 --from 20 --to 80 --step 10 >"$tmp/stdout.txt" 2>"$tmp/stderr.txt"
rc=$?
if [ "$rc" = 2 ] && [ ! -s "$tmp/stdout.txt" ] && grep -q "intersects" "$tmp/stderr.txt"; then
    echo "ok [sweep into the magnet] -> 2, no CSV: $(cat "$tmp/stderr.txt")"
else echo "FAIL [sweep into the magnet]: exit $rc, stdout $(wc -c <"$tmp/stdout.txt") bytes: $(cat "$tmp/stderr.txt")"; fails=$((fails + 1)); fi
# sweep: bad ranges
for args in "force-temperature --step 0" "torque-angle --from 10 --to 0" "force-temperature --gaps 0.01,-1" "nonsense"; do
    checks=$((checks + 1))
    # shellcheck disable=SC2086
    "$exe" sweep $args >"$tmp/stdout.txt" 2>"$tmp/stderr.txt"
    rc=$?
    if [ "$rc" = 2 ]; then echo "ok [sweep $args] -> 2: $(cat "$tmp/stderr.txt")"
    else echo "FAIL [sweep $args]: exit $rc"; fails=$((fails + 1)); fi
done

echo "cli_bad_input: $((checks - fails)) passed, $fails failed"
[ "$fails" = 0 ]
