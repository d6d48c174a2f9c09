#!/bin/bash
# `curiepend diff` on run.h5 (src/io/archive_compare.c): a real short run's archive,
# changed here with h5py (an independent HDF5 writer) one dataset at a time: a value
# moved by 1e-12 relative is caught exactly and forgiven by --rtol / --tol, the first
# (snapshot, node) is named, a shape change, a dataset on one side, the scenario text,
# an attribute, the archived trace; corrupt, truncated and foreign files exit 2 naming
# the file; the JSON report lists every dataset.
# usage: bash cli_diff_archive.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"
py=/usr/bin/python3
if ! "$py" -c 'import h5py, numpy' 2>/dev/null; then
    echo "h5py not available: skipped"
    exit 77
fi

d() {
    out=$("$exe" diff "$@" 2>&1)
    rc=$?
}
expect() { # expect RC PATTERN WHAT
    if [ "$rc" = "$1" ] && { [ -z "$2" ] || echo "$out" | grep -q -- "$2"; }; then
        ok "$3 -> exit $rc: $(echo "$out" | grep -m1 archive || echo "$out" | tail -1)"
    else
        fail "$3: exit $rc (want $1, pattern '$2'): $out"
    fi
}
# h5 DIR PYTHON: run PYTHON with f = h5py.File(DIR/run.h5, "r+"), np = numpy
h5() {
    "$py" - "$1/run.h5" "$2" <<'PY'
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r+")
exec(sys.argv[2])
f.close()
PY
}

base=$tmp/base
"$exe" run --quiet --no-frames --set time.t_end_s=0.2 --out "$base" >/dev/null 2>&1 || fail "run for the baseline"
[ -s "$base/run.h5" ] || fail "the run wrote no run.h5"
fresh() { rm -rf "$tmp/$1" && cp -r "$base" "$tmp/$1"; }

fresh same
d "$base" "$tmp/same" --verbose
expect 0 "^same  *archive  *run.h5: 40 datasets and [0-9]* attributes within tolerance" "identical archives"

# one temperature moved by 1e-12 relative: snapshot 3, node 17
fresh T
h5 "$tmp/T" 'd = f["snapshots/T_K"]; d[3, 17] = d[3, 17] * (1 + 1e-12)'
cmp -s "$base/trace.csv" "$tmp/T/trace.csv" || fail "trace.csv changed"
d "$base" "$tmp/T"
expect 1 "snapshots/T_K: 1 of 14903 values differ, first at (snapshot 3, node 17), worst |d| .* (rel 1.0000[0-9]*e-12) at (snapshot 3, node 17)" \
    "T_K x (1 + 1e-12), exact"
d "$base" "$tmp/T" --rtol 1e-9
expect 0 "0 differ" "T_K x (1 + 1e-12), --rtol 1e-9"
d "$base" "$tmp/T" --tol T_K=1e-9
expect 0 "0 differ" "--tol T_K=1e-9 (the dataset's name)"
d "$base" "$tmp/T" --tol snapshots/T_K=1e-9 --rtol 1
expect 0 "0 differ" "--tol snapshots/T_K=1e-9 (its path)"
d "$base" "$tmp/T" --tol snapshots/T_K=0 --tol T_K=1
expect 1 "snapshots/T_K" "a rule for the path wins over one for the name"
d "$base" "$tmp/T" --tol theta_rad=1e-9
expect 1 "snapshots/T_K" "--tol on another dataset"

# a magnetization component: (snapshot, node, component), worst value, --atol
fresh M
h5 "$tmp/M" 'd = f["snapshots/M_A_m"]; d[2, 5, 1] += 1e-3; d[4, 7, 2] += 2e-3'
d "$base" "$tmp/M"
expect 1 "snapshots/M_A_m: 2 of 44709 values differ, first at (snapshot 2, node 5, component 1), worst |d| 0.002 .* at (snapshot 4, node 7, component 2)" \
    "M_A_m two components"
d "$base" "$tmp/M" --atol 3e-3
expect 0 "0 differ" "M_A_m, --atol 3e-3"

# one snapshot more in one field: a different shape; the common rows still compared
fresh shape
h5 "$tmp/shape" 'd = f["snapshots/T_K"]; d.resize(d.shape[0] + 1, axis=0); d[-1] = d[-2]'
d "$base" "$tmp/shape" --rtol 1
expect 1 "snapshots/T_K: shape (7, 2129) in the baseline, (8, 2129) in the candidate" "one more row (any --rtol)"

# datasets on one side only
fresh missing
h5 "$tmp/missing" 'del f["snapshots/Re_max"]; f["snapshots/extra"] = np.arange(3.0)'
d "$base" "$tmp/missing"
expect 1 "snapshots/Re_max only in the baseline; snapshots/extra only in the candidate" "dataset on one side"

# the scenario text (kept a fixed-length string, as curiepend writes it)
fresh scen
h5 "$tmp/scen" 's = f["scenario_ini"][()].replace(b"gap_m = 0.01\n", b"gap_m = 0.0101\n"); del f["scenario_ini"]; f["scenario_ini"] = np.bytes_(s)'
d "$base" "$tmp/scen" --rtol 1
expect 1 "scenario_ini: text differs from line [0-9]*: 'gap_m = 0.01' -> 'gap_m = 0.0101'" "scenario text"

# attributes: format_version compared, the writing program only shown
fresh attr
h5 "$tmp/attr" 'f.attrs["format_version"] = np.int64(2); f["snapshots/T_K"].attrs["unit"] = "degC"'
d "$base" "$tmp/attr"
expect 1 "@format_version: '1' -> '2'; snapshots/T_K@unit: 'K' -> 'degC'" "format_version and a unit"
fresh prog
h5 "$tmp/prog" 'f.attrs["program"] = np.bytes_("curiepend 9.9.9")'
d "$base" "$tmp/prog" --verbose
expect 0 "run.h5: .*written by curiepend 9.9.9, baseline by curiepend [0-9.]* (not compared)" "another program version"

# the archived trace: row 3's theta_deg by 1e-12 relative (trace/end moved to match), as CSV
fresh trace
h5 "$tmp/trace" '
text = f["trace/csv"][:].tobytes().decode()
rows = text.split("\n"); cells = rows[2].split(",")
cells[1] = repr(float(cells[1]) * (1 + 1e-12)); new = ",".join(cells)
grow = len(new) - len(rows[2]); at = sum(len(r) + 1 for r in rows[:3]); rows[2] = new
del f["trace/csv"]; f["trace/csv"] = np.frombuffer("\n".join(rows).encode(), dtype=np.uint8)
end = f["trace/end"]; e = end[:]; e[e >= at - grow] += grow; end[:] = e'
d "$base" "$tmp/trace"
expect 1 "trace/csv: 201 rows; theta_deg: 1 rows differ, first row 3" "archived trace value, exact"
echo "$out" | grep -q "trace/end" && fail "trace/end differs: $out" || ok "trace/end compared as rows: same"
d "$base" "$tmp/trace" --tol theta_deg=1e-9
expect 0 "0 differ" "archived trace value, --tol theta_deg=1e-9"

# unreadable files: exit 2, the file named
fresh corrupt
"$py" - "$tmp/corrupt/run.h5" <<'PY'
import sys, h5py
p = sys.argv[1]
with h5py.File(p, "r") as f:
    info = f["snapshots/T_K"].id.get_chunk_info(3)  # the compressed, checksummed chunk of snapshot 3
b = bytearray(open(p, "rb").read())
mid = info.byte_offset + info.size // 2
b[mid] ^= 0xFF
open(p, "wb").write(b)
PY
d "$base" "$tmp/corrupt"
expect 2 "^error   archive  run.h5: '$tmp/corrupt/run.h5': cannot read /snapshots/T_K rows" "a flipped byte in a T_K chunk"
fresh trunc
head -c 200000 "$base/run.h5" >"$tmp/trunc/run.h5"
d "$base" "$tmp/trunc"
expect 2 "'$tmp/trunc/run.h5': .*truncated" "a truncated run.h5"
fresh foreign
echo "not hdf5" >"$tmp/foreign/run.h5"
d "$tmp/foreign" "$base"
expect 2 "'$tmp/foreign/run.h5': not an HDF5 file" "a run.h5 that is not HDF5 (baseline side)"

# alternate baselines: the candidate matches the second
d --baseline "$tmp/T" --baseline "$base" "$tmp/same"
expect 0 "0 differ" "--baseline with a matching alternate archive"

# JSON: every dataset and attribute of the archive, with numbers
d "$base" "$tmp/T" --report "$tmp/r.json" --junit "$tmp/r.xml"
"$py" - "$tmp/r.json" "$tmp/r.xml" "$base/run.h5" <<'PY' && ok "JSON lists every dataset; JUnit parses" || fail "reports"
import json, sys, h5py, xml.etree.ElementTree as ET
j = json.load(open(sys.argv[1]))
a = [c for c in j["comparisons"] if c["file"] == "run.h5"][0]
names = set()
with h5py.File(sys.argv[3], "r") as f:
    f.visititems(lambda n, o: names.add(n) if isinstance(o, h5py.Dataset) else None)
    f.visititems(lambda n, o: names.update(n + "@" + k for k in o.attrs))
    names.update("@" + k for k in f.attrs)
got = {e["name"] for e in a["entries"] if e["kind"] != "group"}
assert got == names, (sorted(got ^ names))
t = [e for e in a["entries"] if e["name"] == "snapshots/T_K"][0]
assert t["differ"] and t["differing"] == 1 and t["first_index"] == [3, 17] and t["shape_baseline"] == [7, 2129], t
assert abs(t["worst_rel"] - 1e-12) < 1e-15, t
assert sum(e["differ"] for e in a["entries"]) == 1 and a["result"] == "differ"
r = ET.parse(sys.argv[2]).getroot()
c = [c for c in r.iter("testcase") if c.get("name") == "run.h5"][0]
assert c.get("classname") == "curiepend.diff.archive" and c.find("failure") is not None
print("json: %d archive entries" % len(a["entries"]))
PY

finish cli_diff_archive
