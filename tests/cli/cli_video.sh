#!/bin/bash
# output.video: `run` pipes its frames to Debian's ffmpeg while it runs. ffprobe reads the file
# with the frame count, size, rate, codec and pixel format asked for; the decoded video matches
# the PNG frames of the same run frame by frame (PSNR, which drops below 30 dB if the order is
# off by a few frames); odd sizes are padded to even; output.frames = false leaves no PNGs; the same
# scenario gives the same bytes; a missing ffmpeg, a failing ffmpeg and a bad file name are
# clear errors before (or instead of) any output.
# usage: bash cli_video.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
. "$(dirname "$0")/../support/lib_check.sh"
rm -rf "$tmp" && mkdir -p "$tmp"
cd "$tmp" || exit 1
small=(--quiet --set time.t_end_s=0.5 --set output.width_px=320 --set output.height_px=180)

# checked before anything is written: no ffmpeg on PATH (the program itself needs no PATH)
msg=$(PATH=/nonexistent "$exe" run "${small[@]}" --set output.video=v.mp4 --out nof 2>&1)
rc=$?
[ $rc = 1 ] && echo "$msg" | grep -q "needs the program 'ffmpeg'.*apt-get install ffmpeg" &&
    ok "no ffmpeg on PATH: exit 1, '$msg'" || fail "no ffmpeg: rc=$rc: $msg"
[ ! -e nof ] && ok "no ffmpeg: --out was not created" || fail "no ffmpeg: --out exists: $(ls -A nof)"
# a bad name is bad input, found when the scenario is read
for bad in /tmp/v.mp4 ../v.mp4 v.avi .mp4 'a b.mp4'; do
    msg=$("$exe" run "${small[@]}" --set "output.video=$bad" --out badn 2>&1)
    rc=$?
    [ $rc = 2 ] && echo "$msg" | grep -q 'output.video' && [ ! -e badn ] && ok "output.video=$bad: exit 2, nothing written" ||
        fail "output.video=$bad: rc=$rc, $(ls -A badn 2>&1): $msg"
done

if ! command -v ffmpeg >/dev/null || ! command -v ffprobe >/dev/null; then
    echo "skipped: ffmpeg/ffprobe not installed (Debian: apt-get install ffmpeg)"
    finish cli_video && exit 77
    exit 1
fi
"$exe" run "${small[@]}" --set time.t_end_s=0.001 --out probe >/dev/null 2>&1
if [ ! -e probe/frames/frame_00000.png ]; then
    echo "skipped: this build or machine cannot render frames"
    finish cli_video && exit 77
    exit 1
fi

probe() { # FILE -> codec,width,height,pix_fmt,rate,frames
    ffprobe -v error -count_frames -select_streams v:0 \
        -show_entries stream=codec_name,width,height,pix_fmt,r_frame_rate,nb_read_frames -of csv=p=0 "$1"
}
psnr_min() { # VIDEO FRAMES_DIR FPS -> the smallest per-frame PSNR (dB) against the PNGs
    ffmpeg -hide_banner -nostats -i "$1" -framerate "$3" -i "$2/frame_%05d.png" -lavfi '[0:v][1:v]psnr' \
        -f null - 2>&1 | sed -n 's/.*PSNR .* min:\([0-9.]*\).*/\1/p'
}

# 1. mp4 (H.264 yuv420p), with the PNGs: 0.5 s at 30/s = frames at t = 0, 1/30, ..., 15/30
"$exe" run "${small[@]}" --set output.video=v.mp4 --out a >a.log 2>&1 || fail "run with video: $(cat a.log)"
got=$(probe a/v.mp4)
[ "$got" = "h264,320,180,yuv420p,30/1,16" ] && ok "ffprobe a/v.mp4: $got" ||
    fail "ffprobe a/v.mp4: '$got', want h264,320,180,yuv420p,30/1,16"
npng=$(ls a/frames | grep -c '^frame_.*\.png$')
[ "$npng" = 16 ] && grep -q '^video_frames = 16$' a/run_info.ini && grep -q '^frames = 16$' a/run_info.ini &&
    ok "16 PNGs beside it; run_info.ini says frames = 16, video_frames = 16" ||
    fail "PNGs $npng; run_info: $(grep frames a/run_info.ini | tr '\n' ' ')"
p=$(psnr_min a/v.mp4 a/frames 30)
awk -v p="$p" 'BEGIN { exit !(p > 40) }' && ok "every video frame matches its PNG: min PSNR $p dB (> 40)" ||
    fail "video against PNGs: min PSNR '$p' dB"
ls -A a | grep -q 'tmp' && fail "temporary left: $(ls -A a)" || ok "no temporary file left"

# 2. the same scenario, the same bytes
"$exe" run "${small[@]}" --set output.video=v.mp4 --set output.frames=false --out b >b.log 2>&1 ||
    fail "second run: $(cat b.log)"
cmp -s a/v.mp4 b/v.mp4 && ok "same scenario, byte-identical mp4 ($(stat -c %s a/v.mp4) bytes)" ||
    fail "the two mp4 files differ"
[ ! -e b/frames ] && grep -q '^frames = 0$' b/run_info.ini && ok "output.frames = false: no frames/, frames = 0" ||
    fail "output.frames = false: $(ls -A b)"

# 3. odd size: padded to even by one black column and row; webm (VP9); another rate and crf
"$exe" run --quiet --set time.t_end_s=0.5 --set output.width_px=321 --set output.height_px=181 --set output.fps=10 \
    --set output.video=odd.webm --set output.video_crf=30 --out c >c.log 2>&1 || fail "odd-size run: $(cat c.log)"
got=$(probe c/odd.webm)
[ "$got" = "vp9,322,182,yuv420p,10/1,6" ] && ok "321x181 at 10/s -> ffprobe c/odd.webm: $got" ||
    fail "ffprobe c/odd.webm: '$got', want vp9,322,182,yuv420p,10/1,6"
p=$(ffmpeg -hide_banner -nostats -i c/odd.webm -framerate 10 -i c/frames/frame_%05d.png \
    -lavfi '[0:v]format=rgb24,crop=321:181:0:0[v];[1:v]format=rgb24[p];[v][p]psnr' -f null - 2>&1 | sed -n 's/.*PSNR .* min:\([0-9.]*\).*/\1/p')
awk -v p="$p" 'BEGIN { exit !(p > 28) }' && ok "odd size: the video's top-left 321x181 matches the PNGs (min PSNR $p dB > 28; 16 dB if shifted by 1 px)" ||
    fail "odd size against PNGs: min PSNR '$p'"

# 4. an ffmpeg that fails: a clear error quoting it, and --out keeps what it had (here: nothing)
mkdir -p fake
cat >fake/ffmpeg <<'EOF'
#!/bin/sh
# lists the encoder, then reads one frame's worth and fails
[ "$4" = "-encoders" ] && { echo " V....D libx264              fake"; exit 0; }
head -c 230400 >/dev/null
echo "fake ffmpeg: disk on fire" >&2
exit 3
EOF
chmod +x fake/ffmpeg
msg=$(PATH="$tmp/fake:/usr/bin:/bin" "$exe" run "${small[@]}" --set output.video=v.mp4 --out d 2>&1)
rc=$?
[ $rc = 1 ] && echo "$msg" | grep -q 'ffmpeg stopped reading its input after [0-9]* frames (exit status 3): fake ffmpeg: disk on fire' &&
    ok "failing ffmpeg: exit 1, '$msg'" || fail "failing ffmpeg: rc=$rc: $msg"
left=$(find d -name '*.mp4*' -o -name 'trace.csv' 2>/dev/null)
[ -z "$left" ] && ok "failing ffmpeg: no video, no trace left in --out" || fail "left behind: $left"
finish cli_video
