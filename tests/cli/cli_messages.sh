#!/bin/bash
# Messages and strict inputs (issue 9 findings 13, 14): a 128-digit number is "too long";
# plot quotes a short escaped excerpt of a binary file, never raw bytes; diff on a folder
# says why (errno text); field --points rejects an unparsable first line unless it is the
# documented header; sweep uses --set magnet.gap_m when --gaps is absent, refuses both.
# usage: bash cli_messages.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"

long=$(printf '1%.0s' $(seq 128))
"$exe" config --set magnet.gap_m="$long" >/dev/null 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 2 ] && grep -q "too long" "$tmp/err.txt" && ok "128 digits: too long" || fail "128 digits: exit $rc: $(cat "$tmp/err.txt")"

# a binary file: the message is short and printable
head -c 2000 /dev/zero | tr '\0' '\001' >"$tmp/bin.csv"
printf '\x89PNG\r\n\x1a\n\xff\xfe\x00garbage\x07\x08' >>"$tmp/bin.csv"
"$exe" plot "$tmp/bin.csv" --out "$tmp/p.png" 2>"$tmp/err.txt"
rc=$?
bytes=$(wc -c <"$tmp/err.txt")
[ "$rc" = 2 ] && [ "$bytes" -lt 400 ] && ! LC_ALL=C grep -q '[^[:print:]]' "$tmp/err.txt" &&
    ok "plot on a binary file: exit 2, $bytes printable bytes: $(cut -c1-100 "$tmp/err.txt")..." ||
    fail "plot binary: exit $rc, $bytes bytes"
printf 't_s,theta_deg,omega_rad_s\n0,1,2\n1,\001\002x,3\n' >"$tmp/b2.csv"
"$exe" plot "$tmp/b2.csv" --out "$tmp/p.png" 2>"$tmp/err.txt"
grep -qF "'\\x01\\x02x' is not a finite number" "$tmp/err.txt" && ok "bad field quoted escaped: $(cat "$tmp/err.txt")" ||
    fail "bad field: $(cat "$tmp/err.txt")"

# diff on a folder: errno text
mkdir -p "$tmp/dir"
"$exe" diff "$2/data/golden/split.png" "$tmp/dir/" >/dev/null 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 2 ] && grep -q "Is a directory\|is a folder\|directory" "$tmp/err.txt" && ok "diff on a folder: $(cat "$tmp/err.txt")" ||
    fail "diff folder: exit $rc: $(cat "$tmp/err.txt")"

# field --points: an unparsable first line is an error, the documented header is not
echo "0 -0.05 0" | "$exe" field --points - >"$tmp/out.txt" 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 2 ] && [ ! -s "$tmp/out.txt" ] && ok "field: unparsable first line refused: $(cat "$tmp/err.txt")" ||
    fail "field first line: exit $rc: $(cat "$tmp/out.txt")"
printf 'x,y\n0.1,-0.2,0\n' | "$exe" field --points - >/dev/null 2>&1
[ $? = 2 ] && ok "field: a header other than x_m,y_m,z_m refused" || fail "field: odd header accepted"
printf 'x_m,y_m,z_m\n0.1,-0.2,0\n' | "$exe" field --points - >"$tmp/out.txt" 2>"$tmp/err.txt"
[ $? = 0 ] && [ "$(wc -l <"$tmp/out.txt")" = 2 ] && ok "field: the documented header is skipped" ||
    fail "field header: $(cat "$tmp/err.txt")"
printf '0.1,-0.2,0\n0.1,-0.2\n' | "$exe" field --points - >/dev/null 2>&1
[ $? = 2 ] && ok "field: an unparsable later line refused" || fail "field: later bad line accepted"

# sweep: --set magnet.gap_m without --gaps is the one gap; with --gaps a conflict
"$exe" sweep force-temperature --set magnet.gap_m=0.012 --from 300 --to 310 --step 10 >"$tmp/sw.csv" 2>"$tmp/err.txt"
rc=$?
gaps=$(tail -n +2 "$tmp/sw.csv" | cut -d, -f1 | sort -u | tr '\n' ' ')
[ "$rc" = 0 ] && [ "$gaps" = "0.012 " ] && ok "sweep uses --set magnet.gap_m when --gaps is absent" ||
    fail "sweep gap: exit $rc, gaps '$gaps': $(cat "$tmp/err.txt")"
"$exe" sweep force-temperature --set magnet.gap_m=0.012 --gaps 0.01 >/dev/null 2>"$tmp/err.txt"
[ $? = 2 ] && ok "sweep refuses --set magnet.gap_m with --gaps: $(cat "$tmp/err.txt")" || fail "sweep gap conflict accepted"

finish cli_messages
