#!/bin/bash
# `curiepend map` end to end (docs/map.md): a small grid of short coarse-mesh runs.
# Serial, --jobs 2, --shard 0/2 + 1/2 + --merge and (in an MPI build) mpirun -np 2 each
# give the serial map.csv byte for byte; a rerun computes nothing; a map killed with -9
# resumes computing only the missing points; a folder of another map is refused; bad
# input exits 2 before anything is written; --plot draws 1-D and 2-D maps.
# usage: bash cli_map.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"
decodes() { "$exe" diff "$1" "$1" >/dev/null 2>&1; }
coarse="--set mesh.nr=5 --set mesh.ngamma=7 --set mesh.nphi=12 --set time.t_end_s=3 --window 1"
grid="--vary heater.power_W=0:50:50 --vary magnet.gap_m=0.01,0.02,0.03"
computed() { sed -nE 's/.*\(([0-9]+) computed now\).*/\1/p' "$1" | tail -1; }

# 1. serial
"$exe" map $coarse $grid --out "$tmp/serial" --quiet 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 0 ] && ok "serial map exits 0" || fail "serial map exit $rc: $(cat "$tmp/err.txt")"
[ "$(wc -l <"$tmp/serial/map.csv")" = 7 ] && ok "map.csv: header + 6 rows" || fail "map.csv: $(wc -l <"$tmp/serial/map.csv") lines"
head -1 "$tmp/serial/map.csv" | grep -q '^point,heater.power_W,magnet.gap_m,outcome,' && ok "header names the keys" ||
    fail "header: $(head -1 "$tmp/serial/map.csv")"
awk -F, 'NR > 1 && ($1 != NR - 2) {bad = 1} END {exit bad}' "$tmp/serial/map.csv" && ok "rows in grid order" ||
    fail "rows out of order"
sed -n 2p "$tmp/serial/map.csv" | grep -q '^0,0,0.01,' && sed -n 4p "$tmp/serial/map.csv" | grep -q '^2,0,0.03,' &&
    sed -n 5p "$tmp/serial/map.csv" | grep -q '^3,50,0.01,' && ok "the first key varies slowest" || fail "grid order"
cut -d, -f4 "$tmp/serial/map.csv" | tail -n +2 | grep -qvE '^(sustained|captured|released|irregular)$' &&
    fail "an outcome outside the four: $(cut -d, -f4 "$tmp/serial/map.csv" | tr '\n' ' ')" || ok "every outcome one of the four"
grep -q '^vary = heater.power_W=0:50:50$' "$tmp/serial/map.ini" && grep -q '^\[classify\]' "$tmp/serial/map.ini" &&
    grep -q '^\[pendulum\]' "$tmp/serial/map.ini" && ok "map.ini: grid, classification, base scenario" || fail "map.ini"
[ "$(wc -l <"$tmp/serial/map_wall.csv")" = 7 ] && ok "map_wall.csv: a wall time per point" || fail "map_wall.csv"

# 2. a rerun computes nothing and rewrites the same bytes
cp "$tmp/serial/map.csv" "$tmp/serial.csv"
"$exe" map $coarse $grid --out "$tmp/serial" 2>"$tmp/err.txt"
[ "$(computed "$tmp/err.txt")" = 0 ] && cmp -s "$tmp/serial.csv" "$tmp/serial/map.csv" &&
    ok "rerun: 0 computed, same map.csv" || fail "rerun: $(cat "$tmp/err.txt")"

# 3. --jobs 2
"$exe" map $coarse $grid --out "$tmp/jobs" --jobs 2 --quiet 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 0 ] && cmp -s "$tmp/serial.csv" "$tmp/jobs/map.csv" && ok "--jobs 2 map.csv = serial" ||
    fail "--jobs 2: exit $rc, $(cat "$tmp/err.txt"; diff "$tmp/serial.csv" "$tmp/jobs/map.csv" | head -4)"

# 4. shards and merge
"$exe" map $coarse $grid --out "$tmp/sh" --shard 0/2 --quiet 2>"$tmp/err.txt" &&
    "$exe" map $coarse $grid --out "$tmp/sh" --shard 1/2 --quiet 2>>"$tmp/err.txt"
rc=$?
[ "$rc" = 0 ] && [ "$(ls "$tmp/sh/shard-0-of-2/points" | wc -l)" = 3 ] && [ ! -e "$tmp/sh/map.csv" ] &&
    ok "two shards of 3 points, no map.csv yet" || fail "shards: exit $rc, $(cat "$tmp/err.txt")"
cp -r "$tmp/sh" "$tmp/sh_dup"
"$exe" map --merge "$tmp/sh" 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 0 ] && cmp -s "$tmp/serial.csv" "$tmp/sh/map.csv" && cmp -s "$tmp/serial/map.ini" "$tmp/sh/map.ini" &&
    ok "--merge: map.csv and map.ini = serial" || fail "--merge: exit $rc, $(cat "$tmp/err.txt")"
cp "$tmp/sh_dup/shard-0-of-2/points/0000000.row" "$tmp/sh_dup/shard-1-of-2/points/"
"$exe" map --merge "$tmp/sh_dup" 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 2 ] && grep -q "point 0" "$tmp/err.txt" && [ ! -e "$tmp/sh_dup/map.csv" ] &&
    ok "--merge refuses a point stored twice" || fail "duplicate point: exit $rc, $(cat "$tmp/err.txt")"
rm "$tmp/sh_dup/shard-1-of-2/points/0000000.row" "$tmp/sh_dup/shard-1-of-2/points/0000003.row"
"$exe" map --merge "$tmp/sh_dup" 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 2 ] && grep -q "missing" "$tmp/err.txt" && [ ! -e "$tmp/sh_dup/map.csv" ] &&
    ok "--merge refuses a missing point" || fail "missing point: exit $rc, $(cat "$tmp/err.txt")"

# 5. MPI (only in a build with MPI and with mpirun installed)
if "$exe" map --help | grep -q "built with MPI" && command -v mpirun >/dev/null; then
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -np 2 --oversubscribe \
        "$exe" map $coarse $grid --out "$tmp/mpi" --quiet >"$tmp/mpi.txt" 2>&1
    rc=$?
    [ "$rc" = 0 ] && cmp -s "$tmp/serial.csv" "$tmp/mpi/map.csv" && ok "mpirun -np 2 map.csv = serial" ||
        fail "mpirun -np 2: exit $rc, $(cat "$tmp/mpi.txt")"
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -np 3 --oversubscribe \
        "$exe" map $coarse $grid --out "$tmp/mpi3" --quiet >"$tmp/mpi.txt" 2>&1
    rc=$?
    [ "$rc" = 0 ] && cmp -s "$tmp/serial.csv" "$tmp/mpi3/map.csv" && ok "mpirun -np 3 map.csv = serial" ||
        fail "mpirun -np 3: exit $rc, $(cat "$tmp/mpi.txt")"
else
    echo "note: MPI part not run (this build is without MPI, or no mpirun); CI runs it in its MPI build"
fi

# 6. resume after kill -9: only the missing points are computed
slow="--set mesh.nr=5 --set mesh.ngamma=7 --set mesh.nphi=12 --set time.t_end_s=5"
sgrid="--vary heater.power_W=30,50 --vary magnet.gap_m=0.01,0.015,0.02"
"$exe" map $slow $sgrid --out "$tmp/res" --quiet 2>/dev/null &
pid=$!
for _ in $(seq 1 600); do
    [ "$(ls "$tmp/res/points" 2>/dev/null | grep -c '\.row$')" -ge 1 ] && break
    sleep 0.05
done
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
have=$(ls "$tmp/res/points" | grep -c '\.row$')
ls "$tmp/res/points" | grep -qv '\.row$' && echo "note: a torn temporary was left by the kill (ignored on resume)"
[ ! -e "$tmp/res/map.csv" ] && [ "$have" -ge 1 ] && [ "$have" -lt 6 ] && ok "killed with $have of 6 points stored" ||
    fail "kill: $have points stored, map.csv $( [ -e "$tmp/res/map.csv" ] && echo present || echo absent)"
"$exe" map $slow $sgrid --out "$tmp/res" 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 0 ] && [ "$(computed "$tmp/err.txt")" = $((6 - have)) ] && ok "resume computed only the $((6 - have)) missing" ||
    fail "resume: exit $rc, $(cat "$tmp/err.txt")"
"$exe" map $slow $sgrid --out "$tmp/res_ref" --jobs 2 --quiet 2>/dev/null
cmp -s "$tmp/res/map.csv" "$tmp/res_ref/map.csv" && ok "resumed map.csv = an uninterrupted one (--jobs 2)" ||
    fail "resumed map.csv differs"

# Ctrl-C (SIGINT) of a --jobs 2 map: the workers stop, exit 130, the rerun completes it
"$exe" map $slow $sgrid --out "$tmp/int" --jobs 2 --quiet 2>"$tmp/int.txt" &
pid=$!
for _ in $(seq 1 600); do
    [ "$(ls "$tmp/int/points" 2>/dev/null | grep -c '\.row$')" -ge 1 ] && break
    sleep 0.05
done
kill -INT $pid
wait $pid
rc=$?
have=$(ls "$tmp/int/points" | grep -c '\.row$')
[ "$rc" = 130 ] && grep -q "interrupted" "$tmp/int.txt" && [ ! -e "$tmp/int/map.csv" ] &&
    ok "SIGINT of --jobs 2: exit 130 with $have points stored" || fail "SIGINT: exit $rc, $(cat "$tmp/int.txt")"
"$exe" map $slow $sgrid --out "$tmp/int" --jobs 2 2>"$tmp/err.txt"
[ "$?" = 0 ] && [ "$(computed "$tmp/err.txt")" = $((6 - have)) ] && cmp -s "$tmp/int/map.csv" "$tmp/res_ref/map.csv" &&
    ok "rerun after SIGINT computed the $((6 - have)) missing, map.csv = uninterrupted" ||
    fail "rerun after SIGINT: $(cat "$tmp/err.txt")"

# 7. another map in the same folder is refused, nothing changes
"$exe" map $coarse --vary heater.power_W=0,10 --out "$tmp/serial" 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 2 ] && grep -q "different map" "$tmp/err.txt" && cmp -s "$tmp/serial.csv" "$tmp/serial/map.csv" &&
    ok "a different map into the folder -> 2" || fail "different map: exit $rc, $(cat "$tmp/err.txt")"

# 8. bad input: exit 2, no folder
bad() {
    local want=$1
    shift
    "$exe" map $coarse "$@" --out "$tmp/bad" >/dev/null 2>"$tmp/err.txt"
    local rc=$?
    [ "$rc" = 2 ] && [ ! -e "$tmp/bad" ] && grep -q -- "$want" "$tmp/err.txt" && ok "bad: $* -> 2" ||
        fail "bad: $*: exit $rc, $(cat "$tmp/err.txt")"
}
bad "unknown key" --vary heater.powr_W=1,2
bad "step" --vary heater.power_W=0:50:0
bad "map point 1" --vary magnet.gap_m=0.01,0
bad "allowed" --vary heater.power_W=1,2 --jobs 0
bad "K/N" --vary heater.power_W=1,2 --shard 2/2
"$exe" map $coarse --out "$tmp/bad" >/dev/null 2>"$tmp/err.txt"
[ "$?" = 2 ] && [ ! -e "$tmp/bad" ] && ok "no --vary -> 2" || fail "no --vary"

# a point whose values do not fit together (heater window min >= max) is reported, not run
"$exe" map $coarse --vary heater.theta_min_deg=20,45 --out "$tmp/inv" --quiet 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 0 ] && sed -n 3p "$tmp/inv/map.csv" | grep -q '^1,45,invalid,.*theta_min_deg < theta_max_deg' &&
    sed -n 2p "$tmp/inv/map.csv" | grep -qv invalid && ok "an inconsistent point: outcome invalid, the reason given" ||
    fail "invalid point: exit $rc, $(cat "$tmp/err.txt" "$tmp/inv/map.csv")"
"$exe" map $coarse --vary heater.theta_min_deg=45,50 --out "$tmp/bad" 2>"$tmp/err.txt"
[ "$?" = 2 ] && [ ! -e "$tmp/bad" ] && grep -q "no point of the map is valid" "$tmp/err.txt" &&
    ok "no valid point -> 2, nothing written" || fail "all invalid: $(cat "$tmp/err.txt")"

# 9. figures
"$exe" map $coarse $grid --out "$tmp/serial" --plot "$tmp/map2d.png" --quiet 2>"$tmp/err.txt"
[ "$?" = 0 ] && decodes "$tmp/map2d.png" && ok "2-D --plot PNG" || fail "2-D plot: $(cat "$tmp/err.txt")"
"$exe" map --merge "$tmp/sh" --plot "$tmp/map2d_merge.png" 2>"$tmp/err.txt"
cmp -s "$tmp/map2d.png" "$tmp/map2d_merge.png" && ok "--merge --plot draws the same PNG" || fail "merge plot differs"
"$exe" map $coarse --vary heater.power_W=0:50/3 --out "$tmp/one" --plot "$tmp/map1d.png" --quiet 2>"$tmp/err.txt"
[ "$?" = 0 ] && decodes "$tmp/map1d.png" && ok "1-D --plot PNG" || fail "1-D plot: $(cat "$tmp/err.txt")"
find "$tmp" -name '*.tmp.*' | grep -v '/res/' | grep -q . && fail "temporary files left" || ok "no temporary files"
finish cli_map
