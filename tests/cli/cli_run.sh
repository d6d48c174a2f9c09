#!/bin/bash
# The program end to end (no frames): run writes trace.csv with the documented
# columns and scenario.ini, the written scenario repeats the run byte for byte,
# config output is itself a valid scenario, the field command reproduces the
# reference field of the default (cube, +y) magnet through its derived pose, and
# the sweeps have their columns and the physics' signs.
# usage: bash cli_run.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tests=$2
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"

# 1. a short run of the paper's case
"$exe" run --quiet --no-frames --out "$tmp/a" --set time.t_end_s=0.2 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 0 ] && ok "run exits 0" || fail "run exit $rc: $(cat "$tmp/err.txt")"
[ ! -s "$tmp/err.txt" ] && ok "--quiet prints nothing" || fail "stderr not empty: $(cat "$tmp/err.txt")"
header=$(head -n 1 "$tmp/a/trace.csv")
for col in t_s theta_deg omega_rad_s tau_mag_Nm tau_gravity_Nm F_mag_x_N F_mag_y_N T_min_C T_mean_C T_max_C \
    T_center_C M_mean_A_m heater_on h_mean_W_m2K Q_in_J Q_conv_J Q_rad_J E_stored_J energy_residual_J; do
    echo "$header" | tr ',' '\n' | grep -qx "$col" || fail "trace lacks column $col"
done
ok "trace has the documented columns"
rows=$(($(wc -l <"$tmp/a/trace.csv") - 1))
[ "$rows" = 201 ] && ok "201 rows for 200 steps plus t = 0" || fail "rows $rows, want 201"
[ -f "$tmp/a/scenario.ini" ] && ok "scenario.ini written" || fail "no scenario.ini"
ls "$tmp/a" | grep -q '\.tmp\.' && fail "temporary files left" || ok "no temporary files"
grep -q "complete = true" "$tmp/a/run_info.ini" && ok "run_info complete" || fail "run_info: $(cat "$tmp/a/run_info.ini")"

# 2. the written scenario repeats the run exactly; the same run twice is identical
"$exe" run --quiet --no-frames --out "$tmp/b" "$tmp/a/scenario.ini"
cmp -s "$tmp/a/trace.csv" "$tmp/b/trace.csv" && ok "scenario.ini repeats the run byte for byte" ||
    fail "trace differs when repeated from scenario.ini"
"$exe" run --quiet --no-frames --out "$tmp/c" --set time.t_end_s=0.2
cmp -s "$tmp/a/trace.csv" "$tmp/c/trace.csv" && ok "deterministic trace" || fail "same scenario, different trace"

# 3. config output is a valid scenario that gives the same config
"$exe" config --set magnet.gap_m=0.015 >"$tmp/config1.ini" && "$exe" config "$tmp/config1.ini" >"$tmp/config2.ini"
cmp -s "$tmp/config1.ini" "$tmp/config2.ini" && ok "config round trip" || fail "config output does not read back the same"
for k in L_m inertia_kg_m2 magnet_center_x_m magnet_center_y_m bob_volume_m3 nodes; do
    grep -q "^$k = " "$tmp/config1.ini" || fail "[derived] lacks $k"
done
ok "[derived] keys present"

# 4. field: default magnet = cube_Jy of the reference, at the derived centre
cx=$(awk -F' = ' '$1=="magnet_center_x_m"{print $2}' "$tmp/config1.ini")
"$exe" config | awk -F' = ' '$1=="magnet_center_x_m"{print $2} $1=="magnet_center_y_m"{print $2}' >"$tmp/centre.txt"
cx=$(sed -n 1p "$tmp/centre.txt")
cy=$(sed -n 2p "$tmp/centre.txt")
awk -F, -v cx="$cx" -v cy="$cy" 'NR>1 && $1=="cube_Jy" {printf "%.17g,%.17g,%.17g\n", $8+cx, $9+cy, $10}' \
    "$tests/data/field_reference.csv" >"$tmp/points.csv"
awk -F, 'NR>1 && $1=="cube_Jy" {print $11","$12","$13}' "$tests/data/field_reference.csv" >"$tmp/want.csv"
"$exe" field --points "$tmp/points.csv" >"$tmp/field.csv"
n=$(($(wc -l <"$tmp/field.csv") - 1))
bad=$(tail -n +2 "$tmp/field.csv" | cut -d, -f4-6 | paste -d, - "$tmp/want.csv" | awk -F, '
    { d = sqrt(($1-$4)^2 + ($2-$5)^2 + ($3-$6)^2); b = sqrt($4^2 + $5^2 + $6^2);
      if (d > 1e-8 * b + 1e-12) { bad++; print "row " NR ": got " $1 "," $2 "," $3 " want " $4 "," $5 "," $6 > "/dev/stderr" } }
    END { print bad + 0 }')
[ "$n" -gt 40 ] && [ "$bad" = 0 ] && ok "field command reproduces $n reference rows" || fail "field: $bad of $n rows off"
head -n 1 "$tmp/field.csv" | grep -qx "x_m,y_m,z_m,Bx_T,By_T,Bz_T" && ok "field header" || fail "field header"

# 5. sweeps
"$exe" sweep force-temperature --from 300 --to 365 --step 5 >"$tmp/ft.csv" || fail "force-temperature sweep"
head -n 1 "$tmp/ft.csv" | grep -qx "gap_m,T_C,F_x_N,F_y_N,F_z_N,F_abs_N" && ok "force-temperature header" || fail "ft header"
awk -F, 'NR>1 && $2>=358 && $6!=0 {exit 1}' "$tmp/ft.csv" && ok "F = 0 at and above Tc" || fail "F nonzero above Tc"
awk -F, 'NR>1 && $2==300 {print $6}' "$tmp/ft.csv" | awk 'NR>1 && $1>=prev {exit 1} {prev=$1}' &&
    ok "F at 300 C falls with the gap" || fail "F does not fall with the gap"
"$exe" sweep torque-angle --from 20 --to 40 --step 10 --out "$tmp/ta.csv" >"$tmp/ta_stdout.txt" || fail "torque-angle"
[ ! -s "$tmp/ta_stdout.txt" ] && [ "$(wc -l <"$tmp/ta.csv")" = 10 ] && ok "torque-angle --out writes 9 rows" ||
    fail "torque-angle --out: $(cat "$tmp/ta.csv")"

# 6. Ctrl-C: the run stops cleanly, the trace holds whole rows, run_info says incomplete
"$exe" run --quiet --no-frames --out "$tmp/int" --set time.t_end_s=1000 &
pid=$!
# the run writes into a staging folder beside --out until it ends (README "The output folder")
for _ in $(seq 50); do ls "$tmp"/.int.run.tmp.*/ 2>/dev/null | grep -q 'trace.csv.tmp' && break; sleep 0.1; done
sleep 0.5
kill -INT $pid
wait $pid
rc=$?
[ "$rc" = 130 ] && ok "SIGINT exits 130" || fail "SIGINT exit $rc"
if [ -f "$tmp/int/trace.csv" ] && awk -F, -v n="$(head -n1 "$tmp/int/trace.csv" | awk -F, '{print NF}')" \
    'NF != n {exit 1}' "$tmp/int/trace.csv" && [ "$(wc -l <"$tmp/int/trace.csv")" -gt 2 ]; then
    ok "interrupted trace has $(($(wc -l <"$tmp/int/trace.csv") - 1)) whole rows"
else
    fail "interrupted trace missing or torn"
fi
grep -q "complete = false" "$tmp/int/run_info.ini" && ok "run_info complete = false" || fail "run_info after SIGINT"
[ -f "$tmp/int/scenario.ini" ] && ok "scenario.ini written with the interrupted trace" || fail "no scenario.ini after SIGINT"
ls "$tmp/int" | grep -q '\.tmp\.' && fail "temporary left after SIGINT" || ok "no temporary after SIGINT"

# 7. frames: count, names, and byte-identical PNGs across runs and llvmpipe thread counts
frames_args=(--quiet --set time.t_end_s=0.1 --set output.width_px=256 --set output.height_px=144)
LP_NUM_THREADS=1 "$exe" run "${frames_args[@]}" --out "$tmp/f1" 2>"$tmp/ferr.txt"
if grep -q "frames need OSMesa" "$tmp/ferr.txt"; then
    echo "note: this build has no OSMesa; frame checks skipped"
else
    nf=$(ls "$tmp/f1/frames" | grep -c '^frame_[0-9]\{5\}\.png$')
    [ "$nf" = 4 ] && ok "4 frames for 0.1 s at 30 fps (t = 0, 1/30, 2/30, 3/30)" || fail "frames: $nf, want 4"
    LP_NUM_THREADS=4 "$exe" run "${frames_args[@]}" --out "$tmp/f2"
    same=1
    for f in "$tmp"/f1/frames/*.png; do cmp -s "$f" "$tmp/f2/frames/$(basename "$f")" || same=0; done
    [ "$same" = 1 ] && ok "frames byte-identical with LP_NUM_THREADS 1 and 4" || fail "frames differ between runs"
    cmp -s "$tmp/f1/trace.csv" "$tmp/f2/trace.csv" && ok "trace identical with frames" || fail "trace differs"
    grep -q "^gl = .*llvmpipe\|^gl = .*Mesa" "$tmp/f1/run_info.ini" && ok "GL renderer recorded" ||
        fail "run_info gl: $(grep '^gl' "$tmp/f1/run_info.ini")"
    "$exe" diff "$tmp/f1/frames/frame_00000.png" "$tmp/f2/frames/frame_00000.png" >/dev/null && ok "diff: frames match" ||
        fail "diff says frames differ"
    # a shorter run into the same folder removes the now stale frames
    "$exe" run "${frames_args[@]}" --set time.t_end_s=0.05 --out "$tmp/f1"
    nf=$(ls "$tmp/f1/frames" | grep -c '^frame_')
    [ "$nf" = 2 ] && ok "stale frames removed" || fail "frames after shorter rerun: $nf, want 2"
fi

# 8. help texts
for c in run config field sweep bench diff; do
    "$exe" $c --help >"$tmp/help.txt" 2>&1 && grep -qi "usage" "$tmp/help.txt" || fail "$c --help"
done
"$exe" --help | grep -q "commands:" && ok "help texts" || fail "curiepend --help"

finish cli_run
