#!/bin/bash
# The program decides what the renderer uses, and checks it before the first byte:
# a missing --font or an unknown CURIEPEND_GL_BACKEND is an error naming the file or
# the variable, and the output folder is not even created; CURIEPEND_GL_BACKEND=dummy
# (the recording backend, draws nothing) gives a complete run with frames.
# usage: bash cli_render_opts.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp" || exit 1
. "$(dirname "$0")/../support/lib_check.sh"

"$exe" run --quiet --out "$tmp/nofont" --font /nonexistent/font.ttf --set time.t_end_s=0.05 2>"$tmp/err1.txt"
rc=$?
if [ "$rc" != 0 ] && grep -q "/nonexistent/font.ttf" "$tmp/err1.txt" && [ ! -e "$tmp/nofont" ]; then
    ok "missing --font: exit $rc before any output: $(head -n 1 "$tmp/err1.txt")"
else
    fail "missing --font: exit $rc, folder $(ls -d "$tmp/nofont" 2>/dev/null), stderr: $(cat "$tmp/err1.txt")"
fi

CURIEPEND_GL_BACKEND=vulkan "$exe" run --quiet --out "$tmp/badgl" --set time.t_end_s=0.05 2>"$tmp/err2.txt"
rc=$?
if [ "$rc" = 2 ] && grep -q "CURIEPEND_GL_BACKEND=vulkan" "$tmp/err2.txt" && [ ! -e "$tmp/badgl" ]; then
    ok "unknown CURIEPEND_GL_BACKEND: exit 2 before any output"
else
    fail "unknown CURIEPEND_GL_BACKEND: exit $rc, stderr: $(cat "$tmp/err2.txt")"
fi

if "$exe" run --help | grep -q -- "--font FILE"; then ok "run --help documents --font"; else fail "no --font in run --help"; fi

if grep -q "CPD_HAVE_GL_HEADER:INTERNAL=1" "$(dirname "$exe")/CMakeCache.txt" 2>/dev/null; then
    CURIEPEND_GL_BACKEND=dummy "$exe" run --quiet --out "$tmp/dummy" --set time.t_end_s=0.1 --set output.fps=20 \
        2>"$tmp/err3.txt"
    rc=$?
    n=$(ls "$tmp/dummy/frames" 2>/dev/null | wc -l)
    if [ "$rc" = 0 ] && [ "$n" = 3 ] && grep -q "gl = .*| dummy" "$tmp/dummy/run_info.ini"; then
        ok "CURIEPEND_GL_BACKEND=dummy: complete run, $n frames, run_info names the dummy backend"
    else
        fail "dummy backend: exit $rc, $n frames, $(cat "$tmp/err3.txt")"
    fi
fi
finish cli_render_opts
