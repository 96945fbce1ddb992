#!/usr/bin/env bash
# solver_timing --floor-only: the machine description and the gather floor, quickly, and
# nothing of the full benchmark (no kernel rounds, solve or speed-up, no file written).
#   test_solver_timing.sh SOLVER_TIMING WORKDIR
set -u
BENCH=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
WORK=$2/solver_timing_$$
mkdir -p "$WORK"
trap 'rm -rf "$WORK"' EXIT
fails=0
fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); }

cd "$WORK" || exit 1
out=$("$BENCH" --floor-only --preset tiny 2>"$WORK/stderr")
status=$?
[ $status -eq 0 ] || fail "exit status $status ($(cat "$WORK/stderr"))"
echo "$out"
grep -qE '^cpu: .+, [0-9]+ logical CPUs, AVX-512 (yes|no), AVX-512 VNNI (yes|no); this build.s hot loop: (AVX-512 with VNNI|AVX-512|portable)$' <<<"$out" ||
  fail "no machine description line"
grep -qE '^machine: [0-9]+ OpenMP threads, load average at start ' <<<"$out" || fail "no threads/load line"
[ "$(grep -cE '^round [12]: floor [0-9.e+]+ gather-accumulates in [0-9.]+ s = [0-9.e+]+ /s$' <<<"$out")" = 2 ] ||
  fail "not two floor rounds"
grep -qE '^floor: [0-9.e+]+ gather-accumulates/s \([0-9]+ threads, every 64-th slice' <<<"$out" || fail "no floor line"
grep -qE '^(kernel|solve|ratio|speedup):|solver backup' <<<"$out" && fail "more than the floor was run"
[ -z "$(ls -A "$WORK" | grep -v '^stderr$')" ] || fail "files written: $(ls "$WORK")"
# A stride of 0 would never finish: refused with usage status 2.
"$BENCH" --floor-only --preset tiny --floor-stride 0 >/dev/null 2>&1
[ $? -eq 2 ] || fail "--floor-stride 0 not refused with status 2"

[ $fails -eq 0 ] && echo "solver_timing --floor-only: ok"
exit $fails
