#!/bin/bash
# `curiepend diff BASELINE_DIR CANDIDATE_DIR`: run folders compared file by file.
# A real short run gives trace.csv, scenario.ini and run_info.ini; the frames are made
# here (64x48 RGBA, a box that moves) so that single pixels and shifts are controlled.
# usage: bash cli_diff_folders.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"
py=/usr/bin/python3

# frames DIR: frames/frame_0000K.png, K = 0..5, a 12x10 box at x = 10 + 3K
frames() {
    "$py" - "$1" <<'PY'
import os, struct, sys, zlib
d = os.path.join(sys.argv[1], "frames"); os.makedirs(d, exist_ok=True)
def png(path, w, h, px):
    def chunk(t, b):
        return struct.pack(">I", len(b)) + t + b + struct.pack(">I", zlib.crc32(t + b) & 0xffffffff)
    raw = b"".join(b"\x00" + bytes(px[y * w * 4:(y + 1) * w * 4]) for y in range(h))
    open(path, "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
                           + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
w, h = 64, 48
for k in range(6):
    px = bytearray([20, 30, 40, 255] * (w * h))
    for y in range(15, 25):
        for x in range(10 + 3 * k, 22 + 3 * k):
            px[4 * (y * w + x):4 * (y * w + x) + 4] = bytes([230, 120, 30, 255])
    png(os.path.join(d, "frame_%05d.png" % k), w, h, px)
PY
}
# edit_png FILE PYTHON_EXPR_ON_px(w, h): rewrite a frame with changed pixels
edit_png() {
    "$py" - "$1" "$2" <<'PY'
import struct, sys, zlib
path, expr = sys.argv[1], sys.argv[2]
b = open(path, "rb").read()
w, h = struct.unpack(">II", b[16:24])
i = b.index(b"IDAT"); n = struct.unpack(">I", b[i - 4:i])[0]
raw = zlib.decompress(b[i + 4:i + 4 + n])
px = bytearray(b"".join(raw[y * (4 * w + 1) + 1:(y + 1) * (4 * w + 1)] for y in range(h)))
exec(expr)
def chunk(t, d):
    return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
raw = b"".join(b"\x00" + bytes(px[y * w * 4:(y + 1) * w * 4]) for y in range(h))
open(path, "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
                       + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
PY
}
# d ARGS...: run curiepend diff, sets rc and out (stdout+stderr)
d() {
    out=$("$exe" diff "$@" 2>&1)
    rc=$?
}
expect() { # expect RC PATTERN WHAT
    if [ "$rc" = "$1" ] && { [ -z "$2" ] || echo "$out" | grep -q -- "$2"; }; then
        ok "$3 -> exit $rc: $(echo "$out" | tail -1)"
    else
        fail "$3: exit $rc (want $1, pattern '$2'): $out"
    fi
}

base=$tmp/base
"$exe" run --quiet --no-frames --set time.t_end_s=0.2 --out "$base" >/dev/null 2>&1 || fail "run for the baseline"
frames "$base"
nfiles=$(find "$base" -type f ! -name '.*' | wc -l)
fresh() { rm -rf "$tmp/$1" && cp -r "$base" "$tmp/$1"; }

fresh same
d "$base" "$tmp/same"
expect 0 "^$nfiles files compared, 0 differ, 0 missing$" "identical folders"

# decoded pixels, not bytes: the same frame recompressed is the same
fresh recomp
edit_png "$tmp/recomp/frames/frame_00001.png" "pass"
cmp -s "$base/frames/frame_00001.png" "$tmp/recomp/frames/frame_00001.png" && fail "recompressed file has the same bytes"
d "$base" "$tmp/recomp"
expect 0 "0 differ" "same pixels, other bytes"

fresh pixel
edit_png "$tmp/pixel/frames/frame_00003.png" "px[4 * (40 * w + 50)] ^= 1"
d "$base" "$tmp/pixel"
expect 1 "1 differ, 0 missing" "one changed pixel"
echo "$out" | grep -q "^differ  *frame  *frames/frame_00003.png: 1 of 3072 px differ" && ok "the frame is named: $(echo "$out" | head -1)" ||
    fail "frame_00003 not named: $out"
[ "$(echo "$out" | wc -l)" = 2 ] && ok "one line per differing file + summary" || fail "lines: $out"

fresh shift
edit_png "$tmp/shift/frames/frame_00002.png" "px[:] = b''.join(px[y*w*4:(y+1)*w*4][-4:] + px[y*w*4:(y+1)*w*4][:-4] for y in range(h))"
d "$base" "$tmp/shift"
expect 1 "frame_00002.png" "one-pixel shift, exact"
d "$base" "$tmp/shift" --shift 1
expect 0 "0 differ" "one-pixel shift, --shift 1"
edit_png "$tmp/shift/frames/frame_00002.png" "px[:] = b''.join(px[y*w*4:(y+1)*w*4][-4:] + px[y*w*4:(y+1)*w*4][:-4] for y in range(h))"
d "$base" "$tmp/shift" --shift 1
expect 1 "frame_00002.png" "two-pixel shift, --shift 1"

# the trace: theta_deg of data row 3 changed by 1e-12 relative
fresh trace
"$py" - "$tmp/trace/trace.csv" <<'PY'
import sys
p = sys.argv[1]; lines = open(p).read().split("\n")
head = lines[0].split(","); j = head.index("theta_deg")
cells = lines[3].split(","); cells[j] = repr(float(cells[j]) * (1 + 1e-12)); lines[3] = ",".join(cells)
open(p, "w").write("\n".join(lines))
PY
d "$base" "$tmp/trace"
expect 1 "theta_deg: 1 rows differ, first row 3" "trace value x (1 + 1e-12), exact"
d "$base" "$tmp/trace" --rtol 1e-9
expect 0 "0 differ" "trace value x (1 + 1e-12), --rtol 1e-9"
d "$base" "$tmp/trace" --tol theta_deg=1e-9
expect 0 "0 differ" "--tol theta_deg=1e-9"
d "$base" "$tmp/trace" --tol omega_rad_s=1e-9
expect 1 "theta_deg" "--tol on another column"
fresh header
sed -i '1s/theta_deg/theta_rad/' "$tmp/header/trace.csv"
d "$base" "$tmp/header" --rtol 1
expect 1 "header changed" "renamed trace column"

fresh missing
rm "$tmp/missing/frames/frame_00004.png"
d "$base" "$tmp/missing"
expect 1 "0 differ, 1 missing" "missing frame"
echo "$out" | grep -q "^missing frame  *frames/frame_00004.png: only in the baseline" && ok "missing frame listed" ||
    fail "missing frame not listed: $out"
touch "$tmp/missing/extra.txt"
d "$base" "$tmp/missing"
expect 1 "2 missing" "a file only in the candidate"

fresh broken
head -c 60 "$base/frames/frame_00005.png" >"$tmp/broken/frames/frame_00005.png"
d "$base" "$tmp/broken"
expect 2 "frames/frame_00005.png" "unreadable (truncated) frame"
echo "$out" | grep -q "^error .*frame_00005.png.*truncated" && ok "error line names the file" || fail "error line: $out"

fresh scen
sed -i '1i ; another comment' "$tmp/scen/scenario.ini"
d "$base" "$tmp/scen"
expect 0 "0 differ" "scenario.ini comments changed"
sed -i 's/^gap_m *=.*/gap_m = 0.0101/' "$tmp/scen/scenario.ini"
d "$base" "$tmp/scen"
expect 1 "magnet.gap_m: 0.01 -> 0.0101" "scenario.ini key changed"

fresh info
sed -i 's/^run_id *=.*/run_id = another/; s/^wall_s *=.*/wall_s = 99/' "$tmp/info/run_info.ini"
d "$base" "$tmp/info"
expect 0 "0 differ" "run_info.ini: other run id and wall time"
sed -i 's/^complete *=.*/complete = false/' "$tmp/info/run_info.ini"
d "$base" "$tmp/info"
expect 1 "complete = false, baseline true" "run_info.ini: complete changed"

# alternate baselines: the candidate matches the second
d --baseline "$tmp/pixel" --baseline "$base" "$tmp/same"
expect 0 "0 differ" "--baseline with a matching alternate"
fresh pixel2
edit_png "$tmp/pixel2/frames/frame_00003.png" "px[4 * (5 * w + 5) + 1] ^= 8"
d --baseline "$tmp/pixel" --baseline "$tmp/pixel2" "$tmp/same"
expect 1 "frame_00003.png: 1 of 3072 px differ.*\[baseline $tmp/pixel\]" "--baseline, no alternate matches"

# reports: every comparison in JSON, one JUnit test case per file
d "$base" "$tmp/missing" --report "$tmp/r.json" --junit "$tmp/r.xml" --rtol 1e-9
"$py" - "$tmp/r.json" "$tmp/r.xml" "$((nfiles + 1))" <<'PY' && ok "JSON and JUnit parse and hold every file" || fail "reports"
import json, sys, xml.etree.ElementTree as ET
j = json.load(open(sys.argv[1])); n = int(sys.argv[3])
assert len(j["comparisons"]) == n, (len(j["comparisons"]), n)
assert j["summary"]["missing"] == 2 and j["summary"]["differ"] == 0, j["summary"]
kinds = {c["kind"] for c in j["comparisons"]}
assert {"frame", "csv", "scenario", "run_info"} <= kinds, kinds
t = [c for c in j["comparisons"] if c["kind"] == "csv"][0]
assert t["result"] == "same" and t["rows_baseline"] == t["rows_candidate"] > 0 and len(t["columns"]) > 10, t
f = [c for c in j["comparisons"] if c["file"] == "frames/frame_00000.png"][0]
assert f["differing_pixels"] == 0 and f["total_pixels"] == 3072, f
r = ET.parse(sys.argv[2]).getroot()
cases = r.findall("./testsuite/testcase")
assert len(cases) == n and int(r.get("tests")) == n and int(r.get("failures")) == 2, (len(cases), r.attrib)
assert len([c for c in cases if c.find("failure") is not None]) == 2
# what the common JUnit schema (Jenkins' junit-10.xsd, as GitLab and ctest read it) requires
for s in r.findall("testsuite"):
    assert s.get("name") and all(s.get(k) is not None for k in ("tests", "failures", "errors", "skipped", "time"))
    float(s.get("time")); int(s.get("tests")); int(s.get("skipped"))
for c in cases:
    assert c.get("name") and c.get("classname") and float(c.get("time")) >= 0, c.attrib
    assert set(ch.tag for ch in c) <= {"failure", "error", "skipped", "system-out", "system-err"}, c
    for f in c:
        assert f.get("message") and f.get("type"), f.attrib
print("json: %d comparisons, junit: %d test cases" % (len(j["comparisons"]), len(cases)))
PY

# --out: diff images of the differing frames and the contact sheet
d "$base" "$tmp/pixel" --out "$tmp/diffs"
expect 1 "contact sheet: $tmp/diffs/index.png" "--out DIR"
[ -s "$tmp/diffs/frames/frame_00003.png" ] && [ ! -e "$tmp/diffs/frames/frame_00002.png" ] &&
    ok "diff image for the differing frame only" || fail "diff images: $(ls -R "$tmp/diffs")"
"$exe" diff "$tmp/diffs/index.png" "$tmp/diffs/index.png" >/dev/null 2>&1 && ok "index.png is a PNG" || fail "index.png"
# the labels: light text (FreeType) in the headings band and in the row's label band,
# none in the thumbnails' margin between them; a missing font is refused before anything
"$py" - "$tmp/diffs/index.png" <<'PY' && ok "index.png has column headings and a row label" || fail "contact sheet labels"
import struct, sys, zlib
b = open(sys.argv[1], "rb").read()
w, h, depth, ctype = struct.unpack(">IIBB", b[16:26])
assert depth == 8 and ctype == 6, (depth, ctype)
data, i = b"", 8
while i < len(b):
    n, t = struct.unpack(">I4s", b[i:i + 8])
    data += b[i + 8:i + 8 + n] if t == b"IDAT" else b""
    i += 12 + n
raw = zlib.decompress(data); stride = 4 * w + 1
prev, rows = bytearray(stride - 1), []
for y in range(h):  # undo the PNG filters
    f, line = raw[y * stride], bytearray(raw[y * stride + 1:(y + 1) * stride])
    for x in range(len(line)):
        a = line[x - 4] if x >= 4 else 0; up = prev[x]; c = prev[x - 4] if x >= 4 else 0
        p = a + up - c; pa, pb, pc = abs(p - a), abs(p - up), abs(p - c)
        pred = [0, a, up, (a + up) // 2, a if pa <= pb and pa <= pc else up if pb <= pc else c][f]
        line[x] = (line[x] + pred) & 255
    rows.append(line); prev = line
bright = lambda y0, y1: sum(1 for y in range(y0, y1) for x in range(0, 4 * w, 4) if rows[y][x] > 150)
assert w >= 3 * 160 and bright(0, 24) > 50 and bright(24, 42) > 50, (w, h, bright(0, 24), bright(24, 42))
print("index.png %dx%d: %d light px in the headings, %d in the label" % (w, h, bright(0, 24), bright(24, 42)))
PY
d "$base" "$tmp/pixel" --out "$tmp/diffs2" --font "$tmp/no_such_font.ttf"
expect 2 "no_such_font.ttf" "--out with a missing font"
[ ! -e "$tmp/diffs2" ] && ok "nothing written before the font is found" || fail "diffs2 written"

# --exclude: a path pattern or a name
d "$base" "$tmp/pixel" --exclude frame_00003.png
expect 0 "^$((nfiles - 1)) files compared, 0 differ" "--exclude a name"
d "$base" "$tmp/pixel" --exclude 'frames/*' --exclude '*.h5'
expect 0 "^$((nfiles - 7)) files compared, 0 differ" "--exclude 'frames/*' --exclude '*.h5'"

d "$base" "$tmp/pixel" --out "$tmp/pixel/diffs"
expect 2 "inside the input folder" "--out inside the candidate"
d "$base" "$base/frames/frame_00000.png"
expect 2 "not a folder" "a folder and a file"

finish cli_diff_folders
