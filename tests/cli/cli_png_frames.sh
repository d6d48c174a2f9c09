#!/bin/bash
# The frames' PNGs (libdeflate, src/io/png_deflate.c) read by a decoder of our own
# (tests/support/png_decode.py: Python's zlib, every chunk's CRC, the chunk order, the row
# filters), not by libpng: every frame of a short run and of `render` at png_level 0, 1, 9
# decodes, and all levels give the same pixels; the Python-decoded pixels, written back as
# a stored PNG, are the pixels libpng reads from the frame (`curiepend diff` exits 0); a
# frame with one flipped byte in its IDAT is refused by both decoders.
# usage: bash cli_png_frames.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
support=$2
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"
py=/usr/bin/python3
[ -x "$py" ] || py=python3
dec() { "$py" "$support/png_decode.py" "$@"; }

small=(--set time.t_end_s=0.1 --set output.width_px=640 --set output.height_px=360 --quiet)
"$exe" run "${small[@]}" --out "$tmp/run" 2>"$tmp/err.txt" || fail "run: $(cat "$tmp/err.txt")"
n=$(ls "$tmp/run/frames" | grep -c '^frame_.*\.png$')
[ "$n" = 4 ] && ok "run wrote 4 frames" || fail "run wrote $n frames, want 4"
dec check "$tmp"/run/frames/*.png >"$tmp/check.txt" && ok "every frame decodes (own decoder): $(head -1 "$tmp/check.txt")" ||
    fail "own decoder: $(cat "$tmp/check.txt")"
grep -q "colour type 2, 1 IDAT" "$tmp/check.txt" && ok "frames are RGB in one IDAT" || fail "$(cat "$tmp/check.txt")"

for lv in 0 1 9; do
    "$exe" render "$tmp/run" --out "$tmp/render$lv" --set output.png_level=$lv --quiet 2>"$tmp/err.txt" ||
        fail "render png_level=$lv: $(cat "$tmp/err.txt")"
done
cmp -s "$tmp/run/frames/frame_00002.png" "$tmp/render1/frame_00002.png" && ok "render at level 1 = the run's bytes" ||
    fail "render at level 1 differs from the run's frame"
s0=$(stat -c %s "$tmp/render0/frame_00002.png") s1=$(stat -c %s "$tmp/render1/frame_00002.png")
s9=$(stat -c %s "$tmp/render9/frame_00002.png")
[ "$s0" -gt $((640 * 360 * 3)) ] && [ "$s9" -lt "$s1" ] && [ "$s1" -lt "$s0" ] &&
    ok "sizes follow the level: 0 $s0 B (stored), 1 $s1 B, 9 $s9 B" || fail "sizes: 0 $s0, 1 $s1, 9 $s9"
all_same=1
for k in 00000 00001 00002 00003; do
    dec same "$tmp/run/frames/frame_$k.png" "$tmp/render0/frame_$k.png" "$tmp/render1/frame_$k.png" \
        "$tmp/render9/frame_$k.png" >"$tmp/same.txt" || { all_same=0; fail "frame $k: $(cat "$tmp/same.txt")"; }
done
[ "$all_same" = 1 ] && ok "levels 0, 1, 9 decode to the same pixels (own decoder), 4 frames" || true

dec restore "$tmp/run/frames/frame_00003.png" "$tmp/restored.png" || fail "restore failed"
"$exe" diff "$tmp/run/frames/frame_00003.png" "$tmp/restored.png" >"$tmp/diff.txt" 2>&1 &&
    ok "libpng reads the pixels the own decoder reads ($(head -1 "$tmp/diff.txt"))" ||
    fail "libpng and the own decoder disagree: $(cat "$tmp/diff.txt")"

# one flipped byte inside the IDAT data: both decoders refuse the file
cp "$tmp/run/frames/frame_00003.png" "$tmp/bad.png"
off=$((8 + 25 + 30 + 8 + 100))
printf '\x55' | dd of="$tmp/bad.png" bs=1 seek=$off conv=notrunc status=none
dec check "$tmp/bad.png" >"$tmp/bad.txt" && fail "own decoder accepted a flipped byte" ||
    ok "own decoder refuses a flipped byte: $(cat "$tmp/bad.txt")"
"$exe" diff "$tmp/bad.png" "$tmp/bad.png" >/dev/null 2>&1
rc=$?
[ "$rc" = 2 ] && ok "libpng refuses it too (diff exit 2)" || fail "diff on the bad file exit $rc"

finish cli_png_frames
