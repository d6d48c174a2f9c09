#!/bin/bash
# `curiepend diff`: exit codes (0 match, 1 differ, 2 error), the summary line,
# --out, --tolerance/--tolerant, and that decoded pixels (not bytes) are compared.
# usage: bash cli_diff.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
mkdir -p "$tmp" || exit 1
rm -f "$tmp"/*.png "$tmp"/*.txt

if ! "$exe" diff --help >"$tmp/help.txt" 2>&1; then
    echo "skip: '$exe diff --help' fails (diff subcommand not wired)"
    exit 77
fi

fails=0
checks=0
# expect WANT_RC GREP_PATTERN_OR_EMPTY -- ARGS...
expect() {
    local want=$1 pat=$2
    shift 3
    checks=$((checks + 1))
    "$exe" diff "$@" >"$tmp/out.txt" 2>&1
    local rc=$?
    if [ "$rc" != "$want" ]; then
        echo "FAIL: diff $*: exit $rc, want $want: $(cat "$tmp/out.txt")"
        fails=$((fails + 1))
    elif [ -n "$pat" ] && ! grep -q -- "$pat" "$tmp/out.txt"; then
        echo "FAIL: diff $*: output lacks '$pat': $(cat "$tmp/out.txt")"
        fails=$((fails + 1))
    else
        echo "ok: diff $* -> $rc: $(head -c 200 "$tmp/out.txt" | head -n 1)"
    fi
}

# 4x4 RGBA (A), the same pixels as 8-bit RGB (A_rgb, other bytes), A with one
# green channel +5 (B), and a 3x3 image (C); written with Python's zlib
echo 'iVBORw0KGgoAAAANSUhEUgAAAAQAAAAECAYAAACp8Z5+AAAAK0lEQVR42hXIMQEAMAzDsAArnIEwsPDr3EOPkrwdoSoZQ6hzgSFULmoIVR//GSFx0aGDnQAAAABJRU5ErkJggg==' | base64 -d >"$tmp/A.png"
echo 'iVBORw0KGgoAAAANSUhEUgAAAAQAAAAECAIAAAAmkwkpAAAAKUlEQVR42g3HMQEAAAzCMIQhpyIqDIFbviShwbCQlBbL+pGKMj+jw7Fxe6MRgYRV/eoAAAAASUVORK5CYII=' | base64 -d >"$tmp/A_rgb.png"
echo 'iVBORw0KGgoAAAANSUhEUgAAAAQAAAAECAYAAACp8Z5+AAAAL0lEQVR42hXIQQ0AMAzDwAALnILIZ6zCr3MfJ0uWNGsEhWQGgvpGGI9BmxtlICg+/6UhdnDpsk0AAAAASUVORK5CYII=' | base64 -d >"$tmp/B.png"
echo 'iVBORw0KGgoAAAANSUhEUgAAAAMAAAADCAYAAABWKLW/AAAAEUlEQVR42mPgEpH7D8MMODkAywELFICecIAAAAAASUVORK5CYII=' | base64 -d >"$tmp/C.png"
echo 'not a png' >"$tmp/text.png"
head -c 40 "$tmp/A.png" >"$tmp/cut.png"

checks=$((checks + 1))
if ! grep -q 'Mesa' "$tmp/help.txt" || ! grep -q -- '--tolerant' "$tmp/help.txt"; then
    echo "FAIL: --help does not document --tolerant for other Mesa versions"
    fails=$((fails + 1))
fi

expect 0 'differing_pixels=0 (0.0000%) max_channel_diff=0 psnr_db=inf' -- "$tmp/A.png" "$tmp/A.png"
expect 0 'psnr_db=inf' -- "$tmp/A.png" "$tmp/A_rgb.png"
# one of 16 pixels, max diff 5: MSE = 25 / 64, PSNR = 10 log10(65025 * 64 / 25) = 52.21 dB
expect 1 'differing_pixels=1 (6.2500%) max_channel_diff=5 psnr_db=52.21' -- "$tmp/A.png" "$tmp/B.png"
expect 1 '' -- "$tmp/A.png" "$tmp/B.png" --tolerance 4
expect 0 '' -- "$tmp/A.png" "$tmp/B.png" --tolerance 5
expect 1 '' -- "$tmp/A.png" "$tmp/B.png" --tolerant
expect 0 '' -- "$tmp/A.png" "$tmp/B.png" --max-fraction 0.0625
expect 1 '' -- "$tmp/A.png" "$tmp/B.png" --max-fraction 0.06
expect 1 '' -- "$tmp/A.png" "$tmp/B.png" --out "$tmp/AB_diff.png"
checks=$((checks + 1))
if [ ! -s "$tmp/AB_diff.png" ] || ls "$tmp" | grep -q '\.tmp\.'; then
    echo "FAIL: --out did not leave exactly the diff image"
    fails=$((fails + 1))
fi
expect 0 'psnr_db=inf' -- "$tmp/AB_diff.png" "$tmp/AB_diff.png"
expect 2 '4x4' -- "$tmp/A.png" "$tmp/C.png"
expect 2 '3x3' -- "$tmp/A.png" "$tmp/C.png"
expect 2 'not a PNG' -- "$tmp/A.png" "$tmp/text.png"
expect 2 'cut.png' -- "$tmp/A.png" "$tmp/cut.png"
expect 2 'missing.png' -- "$tmp/A.png" "$tmp/missing.png"
expect 2 '--bogus' -- "$tmp/A.png" "$tmp/B.png" --bogus
expect 2 '' -- "$tmp/A.png" "$tmp/B.png" --tolerance -1
expect 2 '' -- "$tmp/A.png"
expect 2 '' -- "$tmp/A.png" "$tmp/B.png" --out "$tmp/no_such_dir/d.png"

echo "cli_diff: $checks checks, $fails failed"
[ "$fails" = 0 ]
