#!/bin/bash
# Run every libFuzzer target for SECONDS each (default 30) from its seed corpus
# (copied: the repository's corpus is not changed); exit 1 on the first crash, leak,
# timeout or broken invariant, with the reproducer left in WORK/<target>/.
# usage: bash tests/fuzz/run_all.sh BUILD_FUZZ_DIR [SECONDS] [WORK_DIR]
# The mutation seed is FUZZ_SEED (default 1), so a CI failure replays from the same
# seed and corpus; FUZZ_SEED=0 lets libFuzzer pick one from the clock.
set -u
build=${1:?usage: run_all.sh BUILD_FUZZ_DIR [SECONDS] [WORK_DIR]}
secs=${2:-30}
work=${3:-$build/fuzz-work}
here=$(cd "$(dirname "$0")" && pwd)
status=0
for t in scenario set png csv; do
    rm -rf "$work/$t"
    mkdir -p "$work/$t/corpus"
    cp "$here/corpus/$t/"* "$work/$t/corpus/"
    (cd "$work/$t" && "$build/fuzz/fuzz_$t" -seed="${FUZZ_SEED:-1}" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
        -malloc_limit_mb=1100 -print_final_stats=1 corpus >log.txt 2>&1)
    rc=$?
    done_line=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$work/$t/log.txt" | tail -1)
    execs=$(grep -E '^stat::number_of_executed_units' "$work/$t/log.txt" | awk '{print $2}')
    if [ "$rc" = 0 ]; then
        echo "fuzz_$t: ${secs} s, ${execs:-?} executions, no crash: $done_line"
    else
        echo "fuzz_$t: FAILED (exit $rc); reproducer and log in $work/$t:"
        grep -E 'ERROR|invariant|SUMMARY' "$work/$t/log.txt" | head -5
        status=1
    fi
done
exit $status
