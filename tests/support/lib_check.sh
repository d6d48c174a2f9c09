# Shared by the tests/cli_*.sh scripts (sourced, not a test itself): check counters,
# ok/fail lines, and the closing "N passed, M failed" line that CI reads.
fails=0
checks=0
ok() { checks=$((checks + 1)); echo "ok: $*"; }
fail() { checks=$((checks + 1)); fails=$((fails + 1)); echo "FAIL: $*"; }
# finish NAME: print the closing line; exit status 0 only when something was checked and
# nothing failed (a test that checked nothing proved nothing)
finish() {
    echo "$1: $((checks - fails)) passed, $fails failed"
    [ "$checks" -gt 0 ] || echo "FAIL: $1: no check ran"
    [ "$fails" = 0 ] && [ "$checks" -gt 0 ]
}
