#!/bin/bash
# Scenario checks through the program (issue 9 findings 10 and 11):
# - the verdict on --set overrides does not depend on their order (the mesh's node
#   count is judged on the final scenario, as for a file);
# - values that used to be accepted and fail later with exit 1 and a misleading
#   message (1e308 conductivity, temperatures and mass; a 1.3e154 m gap giving an
#   infinite clearance) are refused by `config` with exit 2 and the allowed range.
# usage: bash cli_scenario_checks.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"

# config exit status for a list of --set assignments
cfg() {
    local args=()
    for a in "$@"; do args+=(--set "$a"); done
    "$exe" config "${args[@]}" >"$tmp/out.txt" 2>"$tmp/err.txt"
}

cfg mesh.nr=10000 mesh.ngamma=3 mesh.nphi=3
r1=$?
cfg mesh.nphi=3 mesh.ngamma=3 mesh.nr=10000
r2=$?
printf '[mesh]\nnr = 10000\nngamma = 3\nnphi = 3\n' >"$tmp/mesh.ini"
"$exe" config "$tmp/mesh.ini" >/dev/null 2>&1
r3=$?
[ "$r1" = 0 ] && [ "$r2" = 0 ] && [ "$r3" = 0 ] && ok "10000 x 3 x 3 accepted in any order and from a file" ||
    fail "mesh verdict depends on the order: exit $r1 (nr first), $r2 (nr last), $r3 (file)"
cfg mesh.nr=10000
r1=$?
grep -q 'nodes' "$tmp/err.txt"
g=$?
[ "$r1" = 2 ] && [ "$g" = 0 ] && ok "10000 x 13 x 24 refused on the final scenario: $(head -c 160 "$tmp/err.txt")" ||
    fail "nr = 10000 with the default mesh: exit $r1: $(cat "$tmp/err.txt")"

for a in bob.conductivity_W_mK=1e308 bob.T0_C=1e308 ambient.T_C=1e308 pendulum.mass_kg=1e308 \
    magnet.gap_m=1.3e154 magnet.gap_m=1e200; do
    cfg "$a"
    rc=$?
    if [ "$rc" = 2 ] && grep -q 'must be in \[' "$tmp/err.txt"; then
        ok "$a refused: $(head -c 140 "$tmp/err.txt")"
    else
        fail "$a: exit $rc, want 2 with the allowed range; $(grep -m1 'min_clearance_m' "$tmp/out.txt")$(head -c 200 "$tmp/err.txt")"
    fi
done
# the largest accepted gap still gives a finite clearance
cfg magnet.gap_m=10
rc=$?
clear=$(awk -F' = ' '$1=="min_clearance_m" {print $2}' "$tmp/out.txt")
[ "$rc" = 0 ] && [ -n "$clear" ] && [ "$clear" != inf ] && ok "gap 10 m: min_clearance_m = $clear" ||
    fail "gap 10 m: exit $rc, min_clearance_m = '$clear'"
finish cli_scenario_checks
