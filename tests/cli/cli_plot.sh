#!/bin/bash
# Figures from the program: `sweep ... --plot` writes the CSV and a PNG; `plot` draws a
# run's trace; the PNGs decode (diff against themselves), are 1200 px wide, are the same
# bytes when drawn again; bad input (missing file, unknown column, malformed row, bad
# options) exits 2 with a message naming the problem and writes no PNG.
# usage: bash cli_plot.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"
# width and height from the PNG header (bytes 16..23, big-endian)
png_size() { od -An -tu1 -j16 -N8 "$1" | awk '{printf "%dx%d", $1*16777216+$2*65536+$3*256+$4, $5*16777216+$6*65536+$7*256+$8}'; }
decodes() { "$exe" diff "$1" "$1" >/dev/null 2>&1; }

# 1. sweeps with --plot: CSV as without --plot, plus a PNG
"$exe" sweep force-temperature --from 300 --to 365 --step 5 --plot "$tmp/ft.png" >"$tmp/ft.csv" 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 0 ] && ok "force-temperature --plot exits 0" || fail "force-temperature --plot exit $rc: $(cat "$tmp/err.txt")"
"$exe" sweep force-temperature --from 300 --to 365 --step 5 >"$tmp/ft_noplot.csv"
cmp -s "$tmp/ft.csv" "$tmp/ft_noplot.csv" && ok "--plot leaves the CSV unchanged" || fail "CSV differs with --plot"
[ -s "$tmp/ft.png" ] && decodes "$tmp/ft.png" && ok "force-temperature PNG decodes" || fail "force-temperature PNG"
[ "$(png_size "$tmp/ft.png")" = 1200x800 ] && ok "force-temperature PNG 1200x800" || fail "size $(png_size "$tmp/ft.png")"
"$exe" sweep force-temperature --from 300 --to 365 --step 5 --plot "$tmp/ft2.png" >/dev/null
cmp -s "$tmp/ft.png" "$tmp/ft2.png" && ok "the same sweep gives the same PNG bytes" || fail "PNG differs between runs"
"$exe" sweep torque-angle --from 0 --to 60 --step 2 --out "$tmp/ta.csv" --plot "$tmp/ta.png" 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 0 ] && [ -s "$tmp/ta.csv" ] && [ -s "$tmp/ta.png" ] && decodes "$tmp/ta.png" &&
    ok "torque-angle --out --plot: CSV and PNG" || fail "torque-angle --plot exit $rc: $(cat "$tmp/err.txt")"
ls "$tmp" | grep -q '\.tmp' && fail "temporary files left" || ok "no temporary files"

# 2. sweep --plot bad input: exit 2, no PNG
"$exe" sweep force-temperature --from 300 --to 300 --plot "$tmp/one.png" >/dev/null 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 2 ] && [ ! -e "$tmp/one.png" ] && grep -q "one point" "$tmp/err.txt" && ok "one-point sweep --plot -> 2" ||
    fail "one-point sweep --plot: exit $rc, $(cat "$tmp/err.txt")"
"$exe" sweep torque-angle --gaps 0.01,0.011,0.012,0.013,0.014,0.015,0.016,0.017,0.018 --plot "$tmp/nine.png" \
    >/dev/null 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 2 ] && [ ! -e "$tmp/nine.png" ] && ok "nine gaps --plot -> 2: $(cat "$tmp/err.txt")" ||
    fail "nine gaps --plot: exit $rc"

# 3. plot a short run's trace
"$exe" run --quiet --no-frames --out "$tmp/run" --set time.t_end_s=0.3 || fail "run"
"$exe" plot "$tmp/run/trace.csv" --out "$tmp/trace.png" 2>"$tmp/err.txt"
rc=$?
[ "$rc" = 0 ] && decodes "$tmp/trace.png" && ok "plot: default columns" || fail "plot exit $rc: $(cat "$tmp/err.txt")"
[ "$(png_size "$tmp/trace.png")" = 1200x900 ] && ok "two panels: 1200x900" || fail "size $(png_size "$tmp/trace.png")"
"$exe" plot "$tmp/run/trace.csv" --out "$tmp/trace3.png" --columns T_mean_C,tau_mag_Nm,heater_on --title "three" &&
    [ "$(png_size "$tmp/trace3.png")" = 1200x1200 ] && decodes "$tmp/trace3.png" && ok "plot: three columns, 1200x1200" ||
    fail "plot three columns: $(png_size "$tmp/trace3.png")"
"$exe" plot "$tmp/run/trace.csv" --out "$tmp/trace_b.png"
cmp -s "$tmp/trace.png" "$tmp/trace_b.png" && ok "plot: same bytes twice" || fail "plot: PNG differs between runs"

# 4. plot bad input: exit 2, a clear message, no PNG
expect2() { # name, grep pattern, args...
    local name=$1 pat=$2
    shift 2
    rm -f "$tmp/bad.png"
    "$exe" plot "$@" >/dev/null 2>"$tmp/err.txt"
    local rc=$?
    if [ "$rc" = 2 ] && grep -q -- "$pat" "$tmp/err.txt" && [ ! -e "$tmp/bad.png" ]; then
        ok "$name -> 2: $(head -n 1 "$tmp/err.txt")"
    else
        fail "$name: exit $rc, stderr: $(cat "$tmp/err.txt")"
    fi
}
expect2 "missing file" "nonexistent.csv" "$tmp/nonexistent.csv" --out "$tmp/bad.png"
expect2 "unknown column" "the columns are t_s,theta_deg" "$tmp/run/trace.csv" --out "$tmp/bad.png" --columns theta_deg,nope
{ head -n 5 "$tmp/run/trace.csv"; echo "0.1,2,3"; tail -n +6 "$tmp/run/trace.csv"; } >"$tmp/short_row.csv"
expect2 "short row" "short_row.csv:6: 3 fields" "$tmp/short_row.csv" --out "$tmp/bad.png"
{ head -n 3 "$tmp/run/trace.csv"; sed -n 4p "$tmp/run/trace.csv" | sed 's/^\([^,]*\),[^,]*/\1,abc/'; tail -n +5 "$tmp/run/trace.csv"; } \
    >"$tmp/bad_value.csv"
expect2 "non-numeric value" "bad_value.csv:4: column theta_deg: 'abc'" "$tmp/bad_value.csv" --out "$tmp/bad.png"
head -n 1 "$tmp/run/trace.csv" >"$tmp/header_only.csv"
expect2 "no data rows" "0 data rows" "$tmp/header_only.csv" --out "$tmp/bad.png"
expect2 "no --out" "--out" "$tmp/run/trace.csv"
expect2 "no trace" "which trace" --out "$tmp/bad.png"
expect2 "seven columns" "at most 6" "$tmp/run/trace.csv" --out "$tmp/bad.png" --columns t_s,t_s,t_s,t_s,t_s,t_s,t_s
expect2 "unknown option" "unknown option" "$tmp/run/trace.csv" --out "$tmp/bad.png" --bogus

# 5. help texts
"$exe" plot --help | grep -q "usage" && "$exe" sweep --help | grep -q -- "--plot" && "$exe" --help | grep -q "  plot " &&
    ok "help texts mention plot" || fail "help texts"

finish cli_plot
