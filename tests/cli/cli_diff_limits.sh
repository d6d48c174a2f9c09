#!/bin/bash
# `curiepend diff` on hostile input (the hardening review's findings 8 and 9):
# a PNG that declares a huge image is refused from its header, before any pixel
# memory is allocated (checked under a 512 MB address-space limit), and --out may
# not name an input (same inode: the path itself, a symbolic link, a ./ spelling).
# usage: bash cli_diff_limits.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"
py=/usr/bin/python3

# header_png W H FILE: signature + IHDR (RGBA8) + a one-row IDAT + IEND: a decoder
# that trusts the header allocates W*H*4 bytes before it finds the data missing
header_png() {
    "$py" - "$1" "$2" "$3" <<'PY'
import struct, sys, zlib
w, h, path = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
def chunk(t, d):
    return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
ihdr = struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)
idat = zlib.compress(b"\x00" * (1 + 4 * min(w, 4096)))
open(path, "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", idat) + chunk(b"IEND", b""))
PY
}
# tiny_png FILE VALUE: a valid 4x4 RGBA PNG, every channel VALUE
tiny_png() {
    "$py" - "$1" "$2" <<'PY'
import struct, sys, zlib
path, v = sys.argv[1], int(sys.argv[2])
def chunk(t, d):
    return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
raw = b"".join(b"\x00" + bytes([v]) * 16 for _ in range(4))
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 4, 4, 8, 6, 0, 0, 0))
open(path, "wb").write(png + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
PY
}

# run_limited ARGS...: curiepend diff under ulimit -v 512 MB; sets rc, out. An ASan build
# reserves terabytes of address space and cannot start under the limit: then no limit
# (the refusal message still shows that nothing was decoded).
limit="ulimit -v 524288"
if ! (ulimit -v 524288 && "$exe" --version) >/dev/null 2>&1; then
    limit=true
    echo "note: '$exe' does not start under ulimit -v 512 MB (sanitizer build?); checks run without it"
fi
run_limited() {
    out=$( ($limit && "$exe" diff "$@") 2>&1)
    rc=$?
}

tiny_png "$tmp/a.png" 10
tiny_png "$tmp/b.png" 20
header_png 100000 100000 "$tmp/huge.png"
header_png 20000 20000 "$tmp/big.png"
header_png 8192 8192 "$tmp/max.png"

for f in huge big; do
    start=$(date +%s%N)
    run_limited "$tmp/a.png" "$tmp/$f.png"
    ms=$((($(date +%s%N) - start) / 1000000))
    if [ "$rc" = 2 ] && echo "$out" | grep -q "pixel limit" && echo "$out" | grep -q -- "--max-pixels"; then
        ok "$f.png ($(stat -c %s "$tmp/$f.png") bytes) refused from its header in $ms ms: $(echo "$out" | head -1)"
    else
        fail "$f.png: exit $rc: $out"
    fi
done
# 8192x8192 is within the default cap: refused later, for its missing pixel data
run_limited "$tmp/a.png" "$tmp/max.png"
echo "$out" | grep -q "pixel limit" && fail "8192x8192 refused by the cap: $out" ||
    ok "8192x8192 passes the cap (then: $(echo "$out" | head -1))"
# the cap is an option: raised, the 20000x20000 header passes it (and fails on the data)
if [ "$limit" != true ]; then # it would allocate 1.6 GB without the limit
    run_limited "$tmp/a.png" "$tmp/big.png" --max-pixels 400000000
    [ "$rc" = 2 ] && ! echo "$out" | grep -q "pixel limit" && ok "--max-pixels 4e8 lets 20000x20000 past the cap" ||
        fail "--max-pixels 4e8: exit $rc: $out"
fi
run_limited "$tmp/a.png" "$tmp/b.png" --max-pixels 15
[ "$rc" = 2 ] && echo "$out" | grep -q "pixel limit" && ok "--max-pixels 15 refuses a 4x4 image" ||
    fail "--max-pixels 15: exit $rc: $out"
run_limited "$tmp/a.png" "$tmp/b.png" --max-pixels 16
[ "$rc" = 1 ] && ok "--max-pixels 16 accepts a 4x4 image" || fail "--max-pixels 16: exit $rc: $out"

# --out naming an input: refused, the input unchanged
cp "$tmp/a.png" "$tmp/a_orig.png"
ln -sf a.png "$tmp/link.png"
for o in "$tmp/a.png" "$tmp/b.png" "$tmp/./a.png" "$tmp/link.png"; do
    out=$("$exe" diff "$tmp/a.png" "$tmp/b.png" --out "$o" 2>&1)
    rc=$?
    if [ "$rc" = 2 ] && echo "$out" | grep -q "names an input" && cmp -s "$tmp/a.png" "$tmp/a_orig.png"; then
        ok "--out $o refused: $out"
    else
        fail "--out $o: exit $rc: $out"
    fi
done
cmp -s "$tmp/b.png" "$tmp/a.png" && fail "b.png overwritten"
"$exe" diff "$tmp/a.png" "$tmp/b.png" --out "$tmp/d.png" >/dev/null 2>&1
[ $? = 1 ] && [ -s "$tmp/d.png" ] && ok "--out to a new file still works" || fail "--out d.png"
finish cli_diff_limits
