#!/bin/bash
# Frames and ParaView files from the archive, without simulating: `render` with the
# run's own output keys reproduces every frame byte for byte, with another size and
# layout gives valid PNGs of that size, splits into disjoint time ranges with global
# frame numbers; `export --format vtk` is read by VTK's own XML reader (Debian
# python3-vtk9) with point data equal to the archive's (h5py) to the last bit, every
# cell with a positive volume and the cells' total the ball's; neither writes into the
# run folder; bad archives exit 2.
# usage: bash cli_render_export.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"
py=/usr/bin/python3
small=(--quiet --set mesh.nr=5 --set mesh.ngamma=7 --set mesh.nphi=12 --set output.width_px=256
    --set output.height_px=144 --set pendulum.theta0_deg=20 --set time.t_end_s=0.4)
frames=1
"$exe" run "${small[@]}" --out "$tmp/run" 2>"$tmp/err.txt" || fail "run: $(cat "$tmp/err.txt")"
grep -q "OSMesa" "$tmp/err.txt" && frames=0
before=$(cd "$tmp/run" && find . -type f ! -name .curiepend.lock | sort | xargs cksum)

if [ "$frames" = 1 ]; then
    # 1. the run's own keys: the same PNG files
    "$exe" render "$tmp/run" --out "$tmp/r1" --quiet 2>"$tmp/err.txt" || fail "render: $(cat "$tmp/err.txt")"
    n=$(ls "$tmp/run/frames" | wc -l)
    m=0
    for f in "$tmp/run/frames"/frame_*.png; do cmp -s "$f" "$tmp/r1/$(basename "$f")" && m=$((m + 1)); done
    [ "$n" -gt 5 ] && [ "$m" = "$n" ] && [ "$(ls "$tmp/r1" | wc -l)" = "$n" ] &&
        ok "render with the run's keys: all $n frames byte-identical" || fail "render: $m of $n frames identical"
    # 2. two jobs, disjoint time ranges, one folder: the same set as one job
    "$exe" render "$tmp/run" --out "$tmp/r2" --to 0.2 --quiet && "$exe" render "$tmp/run" --out "$tmp/r2" --from 0.2001 --quiet
    diff -r "$tmp/r1" "$tmp/r2" >/dev/null && ok "two time ranges into one folder = one job" || fail "split render differs"
    # 3. another size and layout, every 2nd snapshot: valid PNGs of that size, numbered k/2
    "$exe" render "$tmp/run" --out "$tmp/r3" --every 2 --set output.width_px=320 --set output.height_px=240 \
        --set output.layout=temperature --set output.cutaway=true --quiet 2>"$tmp/err.txt" || fail "render 320x240: $(cat "$tmp/err.txt")"
    want=$(((n + 1) / 2))
    got=$(ls "$tmp/r3" | wc -l)
    size=$($py -c "import sys,struct; d=open(sys.argv[1],'rb').read(24); print(*struct.unpack('>II', d[16:24]))" "$tmp/r3/frame_00001.png")
    [ "$got" = "$want" ] && [ "$size" = "320 240" ] && ! cmp -s "$tmp/r3/frame_00001.png" "$tmp/run/frames/frame_00002.png" &&
        "$exe" diff "$tmp/r3/frame_00001.png" "$tmp/r3/frame_00001.png" >/dev/null &&
        ok "render 320x240 temperature cut-away, every 2nd: $got frames of $size" ||
        fail "render 320x240: $got frames (want $want), size '$size'"
    # 4. colour ranges (README "Colour ranges"): run_info.ini's range = the archive's extremes
    # (float32 of T - 273.15, over every node of every snapshot); a run with frame ranges
    # draws as it goes and render gives its frames again; another range gives other frames
    $py - "$tmp/run/run.h5" "$tmp/run/run_info.ini" <<'PY' && ok "run_info.ini T_range_C, M_range_A_m = the run's extremes" || fail "run_info ranges"
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
T = f["snapshots/T_K"][...]; M = f["snapshots/Mabs_A_m"][...]
info = dict(l.split(" = ", 1) for l in open(sys.argv[2]).read().splitlines() if " = " in l and not l.startswith(";"))
assert info["T_range"] == "run" and info["M_range"] == "run", info
lo, hi = (float(x) for x in info["T_range_C"].split(","))
want = np.float32(T.min() - 273.15), np.float32(T.max() - 273.15)
assert (np.float32(lo), np.float32(hi)) == want, (lo, hi, want)
mlo, mhi = (float(x) for x in info["M_range_A_m"].split(","))
if M.max() - M.min() >= 1.0:
    assert (np.float32(mlo), np.float32(mhi)) == (np.float32(M.min()), np.float32(M.max())), (mlo, mhi)
PY
    "$exe" run "${small[@]}" --set output.T_range=frame --set output.M_range=frame --out "$tmp/fr" 2>"$tmp/err.txt" &&
        "$exe" render "$tmp/fr" --out "$tmp/fr_r" --quiet 2>"$tmp/err.txt" && diff -r "$tmp/fr/frames" "$tmp/fr_r" >/dev/null &&
        grep -q "^T_range_C = per frame" "$tmp/fr/run_info.ini" &&
        ok "frame ranges: drawn as the run goes, render gives the same frames" || fail "frame ranges: $(cat "$tmp/err.txt")"
    "$exe" render "$tmp/run" --out "$tmp/r5" --set output.T_range=fixed --set output.T_min_C=300 --set output.T_max_C=400 \
        --quiet 2>"$tmp/err.txt" && ! cmp -s "$tmp/r5/frame_00003.png" "$tmp/run/frames/frame_00003.png" &&
        ok "render --set output.T_range=fixed: other frames" || fail "render fixed range: $(cat "$tmp/err.txt")"
    "$exe" render "$tmp/run" --out "$tmp/r6" --set output.T_min_C=300 --set output.T_max_C=400 >"$tmp/out.txt" 2>&1
    [ $? = 2 ] && grep -q "only with output.T_range = fixed" "$tmp/out.txt" && ok "T_min_C without T_range = fixed refused" ||
        fail "T_min_C without fixed: $(cat "$tmp/out.txt")"
    # refused: a non-output key, --out inside the run folder
    # output.video from the archive (issue 8): H.264 at output.fps / N, no PNG with
    # output.frames=false; nothing to draw is refused before DIR2 exists
    if command -v ffprobe >/dev/null; then
        "$exe" render "$tmp/run" --out "$tmp/rv" --every 2 --set output.video=talk.mp4 --set output.frames=false \
            --quiet 2>"$tmp/err.txt" || fail "render video: $(cat "$tmp/err.txt")"
        want=$(((n + 1) / 2))
        got=$(ffprobe -v error -count_frames -select_streams v:0 \
            -show_entries stream=codec_name,pix_fmt,r_frame_rate,nb_read_frames -of csv=p=0 "$tmp/rv/talk.mp4" 2>&1)
        [ "$got" = "h264,yuv420p,15/1,$want" ] && [ "$(ls "$tmp/rv")" = talk.mp4 ] &&
            ok "render --set output.video, every 2nd: ffprobe '$got'; no PNG" ||
            fail "render video: ffprobe '$got' (want h264,yuv420p,15/1,$want), folder: $(ls "$tmp/rv" | head -3)"
    fi
    "$exe" render "$tmp/run" --out "$tmp/rn" --set output.frames=false >"$tmp/out.txt" 2>&1
    [ $? = 2 ] && [ ! -e "$tmp/rn" ] && ok "render with neither frames nor video refused: $(head -c 90 "$tmp/out.txt")" ||
        fail "render, frames=false and no video: $(cat "$tmp/out.txt")"
    "$exe" render "$tmp/run" --out "$tmp/r4" --set mesh.nr=6 >"$tmp/out.txt" 2>&1
    [ $? = 2 ] && ok "render --set mesh.nr refused: $(head -c 100 "$tmp/out.txt")" || fail "render --set mesh.nr: $(cat "$tmp/out.txt")"
    "$exe" render "$tmp/run" --out "$tmp/run/frames2" >"$tmp/out.txt" 2>&1
    [ $? = 2 ] && [ ! -e "$tmp/run/frames2" ] && ok "render into the run folder refused" || fail "render into the run folder: $(cat "$tmp/out.txt")"
else
    echo "note: no OSMesa in this build: render checks skipped, export checked"
fi

# 4. VTK export read by VTK's reader, equal to the archive
"$exe" export "$tmp/run" --format vtk --out "$tmp/vtk" --quiet 2>"$tmp/err.txt" || fail "export: $(cat "$tmp/err.txt")"
$py - "$tmp/run/run.h5" "$tmp/vtk" <<'PY' >"$tmp/vtk.txt" 2>&1 && ok "VTK: $(tail -1 "$tmp/vtk.txt")" || fail "VTK check: $(tail -5 "$tmp/vtk.txt")"
import sys, os, xml.etree.ElementTree as ET
import numpy as np, h5py
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
from vtkmodules.vtkFiltersVerdict import vtkCellSizeFilter
from vtkmodules.util.numpy_support import vtk_to_numpy
f = h5py.File(sys.argv[1], "r")
s = f["snapshots"]
pvd = ET.parse(os.path.join(sys.argv[2], "bob.pvd")).getroot()
sets = pvd.find("Collection").findall("DataSet")
assert len(sets) == s["step"].shape[0], (len(sets), s["step"].shape)
pos0 = f["grid/pos0_m"][...]
L = 0.115
for k, d in enumerate(sets):
    t = float(d.get("timestep"))
    assert t == s["t_s"][k], (t, s["t_s"][k])
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(os.path.join(sys.argv[2], d.get("file")))
    r.Update()
    g = r.GetOutput()
    assert g.GetNumberOfPoints() == pos0.shape[0] and g.GetNumberOfCells() == f["grid/cell_types"].shape[0]
    pd = g.GetPointData()
    T = vtk_to_numpy(pd.GetArray("T_C")); M = vtk_to_numpy(pd.GetArray("M_A_m")); A = vtk_to_numpy(pd.GetArray("absM_A_m"))
    assert T.dtype == np.float64 and M.shape == (pos0.shape[0], 3)
    assert np.array_equal(T, s["T_K"][k] - 273.15), "T_C differs"
    assert np.array_equal(M, s["M_A_m"][k]) and np.array_equal(A, s["Mabs_A_m"][k]), "M differs"
    th = s["theta_rad"][k]
    P = vtk_to_numpy(g.GetPoints().GetData())
    c = np.array([L * np.sin(th), -L * np.cos(th), 0])
    R = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
    assert np.allclose(P, c + pos0 @ R.T, rtol=0, atol=1e-15), "points not in the global frame"
    tv = vtk_to_numpy(g.GetFieldData().GetArray("TimeValue"))[0]
    assert tv == t
    if k == 0:
        cs = vtkCellSizeFilter(); cs.SetInputData(g); cs.SetComputeVolume(True); cs.Update()
        vol = vtk_to_numpy(cs.GetOutput().GetCellData().GetArray("Volume"))
        assert np.all(vol > 0), "%d cells with volume <= 0" % np.sum(vol <= 0)
        ball = 4 / 3 * np.pi * 0.015**3
        assert 0.8 * ball < vol.sum() <= ball, (vol.sum(), ball)
        T0 = (vol.min(), vol.sum() / ball)
r = vtkXMLUnstructuredGridReader(); r.SetFileName(os.path.join(sys.argv[2], "magnet.vtu")); r.Update()
assert r.GetOutput().GetNumberOfCells() == 1
print("%d steps, t %.4g..%.4g s, arrays T_C/M_A_m/absM_A_m bit-equal to run.h5, cells fill %.4f of the ball"
      % (len(sets), s["t_s"][0], s["t_s"][-1], T0[1]))
PY

# 5. the run folder is untouched; bad archives exit 2
after=$(cd "$tmp/run" && find . -type f ! -name .curiepend.lock | sort | xargs cksum)
[ "$before" = "$after" ] && ok "run folder unchanged by render and export" || fail "run folder changed"
cp -r "$tmp/run" "$tmp/bad"
for what in missing truncated text; do
    case $what in
    missing) rm -f "$tmp/bad/run.h5" ;;
    truncated) head -c 3000 "$tmp/run/run.h5" >"$tmp/bad/run.h5" ;;
    text) echo "x" >"$tmp/bad/run.h5" ;;
    esac
    for cmd in render export; do
        "$exe" $cmd "$tmp/bad" --format vtk --out "$tmp/bad_out_$cmd" >"$tmp/out.txt" 2>&1
        rc=$?
        [ "$cmd" = render ] && { "$exe" render "$tmp/bad" --out "$tmp/bad_out_$cmd" >"$tmp/out.txt" 2>&1; rc=$?; }
        [ "$rc" = 2 ] && grep -q "run.h5" "$tmp/out.txt" && ok "$cmd, $what run.h5: exit 2" ||
            fail "$cmd, $what run.h5: exit $rc $(head -c 200 "$tmp/out.txt")"
    done
done
finish cli_render_export
