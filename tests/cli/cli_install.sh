#!/bin/bash
# Installed like a library: `cmake --install BUILD --prefix P` into a scratch prefix, then a
# program outside the tree (tests/support/consumer) is built against P twice, once with
# `pkg-config --cflags --libs curiepend` and once with find_package(curiepend), and run:
# it makes a model from the default scenario and runs one step, whose theta must equal the
# installed program's own trace row after one step. The version must be the project()'s.
# usage: bash cli_install.sh CURIEPEND_EXE TESTS_DIR TMP_DIR
set -u
exe=$1
support=$2
tmp=$3
build=$(dirname "$exe")
. "$(dirname "$0")/../support/lib_check.sh"
rm -rf "$tmp" && mkdir -p "$tmp"
P=$tmp/prefix

if cmake --install "$build" --prefix "$P" >"$tmp/install.log" 2>&1; then
    ok "cmake --install into $P"
else
    fail "cmake --install failed: $(tail -3 "$tmp/install.log")"
    finish cli_install
    exit 1
fi
for f in bin/curiepend include/curiepend/version.h include/curiepend/step.h \
    lib/libcuriepend_core.a lib/libcuriepend_io.a lib/libcuriepend_render.a \
    lib/pkgconfig/curiepend.pc lib/cmake/curiepend/curiependConfig.cmake \
    lib/cmake/curiepend/curiependConfigVersion.cmake share/curiepend/scenarios/paper.ini \
    share/doc/curiepend/model.md; do
    [ -e "$P/$f" ] || fail "not installed: $f"
done
ok "installed tree has the program, libraries, headers, pkg-config file, CMake package"

# the version: one place (project()), seen by the program, the header and both packages
ver=$(sed -n 's/^project(curiepend VERSION \([0-9.]*\).*/\1/p' "$support/../../CMakeLists.txt")
[ -n "$ver" ] || fail "no project(curiepend VERSION ...) in CMakeLists.txt"
[ "$("$P/bin/curiepend" --version)" = "curiepend $ver" ] && ok "installed curiepend --version = $ver" ||
    fail "curiepend --version: $("$P/bin/curiepend" --version)"
export PKG_CONFIG_PATH=$P/lib/pkgconfig
[ "$(pkg-config --modversion curiepend)" = "$ver" ] && ok "pkg-config --modversion = $ver" ||
    fail "pkg-config --modversion: $(pkg-config --modversion curiepend 2>&1)"

# what the installed program computes for one step of the default scenario
"$P/bin/curiepend" run --no-frames --quiet --set time.t_end_s=0.001 --out "$tmp/run" >/dev/null 2>&1 ||
    fail "installed curiepend run failed"
want=$(awk -F, 'NR == 3 {printf "%.6f", $2}' "$tmp/run/trace.csv")
[ -n "$want" ] || fail "no row after one step in the installed program's trace"

check_consumer() { # LABEL BINARY
    local out
    if ! out=$("$2" 2>&1); then
        fail "$1: consumer failed: $out"
        return
    fi
    local got
    got=$(echo "$out" | sed -n 's/^step 1 t_s=0.001000 theta_deg=\([-0-9.]*\)$/\1/p')
    [ -n "$got" ] || {
        fail "$1: no 'step 1' line in: $out"
        return
    }
    [ "$(printf '%.6f' "$got")" = "$want" ] && ok "$1: one step, theta = $got deg (the program's trace: $want)" ||
        fail "$1: theta after one step $got, the installed program's trace says $want"
    echo "$out" | grep -qx "version $ver" && ok "$1: CPD_VERSION = $ver" || fail "$1: version line: $out"
    echo "$out" | grep -q '^header t_s,theta_deg,' && ok "$1: io library linked (trace header)" ||
        fail "$1: no trace header"
}

# 1. pkg-config
src=$support/consumer/consumer.c
if cc -std=c11 -Wall -Wextra -Werror -o "$tmp/consumer_pc" "$src" $(pkg-config --cflags --libs curiepend) \
    >"$tmp/pc.log" 2>&1; then
    ok "built with: cc consumer.c \$(pkg-config --cflags --libs curiepend)"
    check_consumer pkg-config "$tmp/consumer_pc"
else
    fail "pkg-config build failed: $(head -c 1500 "$tmp/pc.log")"
fi

# 2. find_package
if cmake -S "$support/consumer" -B "$tmp/consumer_build" -DCMAKE_PREFIX_PATH="$P" \
    -DCMAKE_C_FLAGS="-Wall -Wextra -Werror" >"$tmp/fp.log" 2>&1 &&
    cmake --build "$tmp/consumer_build" >>"$tmp/fp.log" 2>&1; then
    ok "built with find_package(curiepend) -> curiepend::render/io/core"
    check_consumer find_package "$tmp/consumer_build/consumer"
else
    fail "find_package build failed: $(tail -c 1500 "$tmp/fp.log")"
fi

finish cli_install
