#!/usr/bin/env bash
# Runs a built tree's tests N times in a row with `ctest -j J` while H competing CPU hogs keep
# the machine busy, and counts the failures of each test: a test that fails only when the machine
# is busy shows up here (DEVELOPERS.md, "Tests and time"). Bounded: at most N runs, and no new
# run starts after --max-minutes; the hogs end with the script.
#
# usage: scripts/stress-tests.sh [--build DIR] [--repeat N] [--load H] [--jobs J]
#                                [--max-minutes M] [--logs DIR] [CTEST ARGS...]
#   --build DIR      the tree to test (default build/test, the one scripts/test.sh builds)
#   --repeat N       runs (default 20)
#   --load H         CPU hogs next to the tests (default 2)
#   --jobs J         ctest -j (default 2, as CI)
#   --max-minutes M  start no run after M minutes (default 120)
#   --logs DIR       each run's ctest output (default DIR/stress)
#   CTEST ARGS       passed to ctest: a subset (-L timing, -R '^mavlink\.') or -LE slow
# Examples:
#   scripts/stress-tests.sh --repeat 20 --load 2                  # the whole release suite
#   scripts/stress-tests.sh --repeat 10 --load 2 -L timing        # the wall-clock-sensitive tests
#   ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
#     scripts/stress-tests.sh --build build/asan --repeat 1 -LE slow  # the sanitizer run
# Prints one line per run and a table of failures per test; exits 1 if any run failed.
set -euo pipefail
cd "$(dirname "$0")/.."

build=build/test repeat=20 load=2 jobs=2 max_minutes=120 logs=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    --load) load=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --max-minutes) max_minutes=$2; shift 2 ;;
    --logs) logs=$2; shift 2 ;;
    -h|--help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) break ;;
  esac
done
for v in "$repeat" "$load" "$jobs" "$max_minutes"; do
  case "$v" in ''|*[!0-9]*) echo "stress-tests.sh: --repeat, --load, --jobs and --max-minutes take whole numbers" >&2; exit 2 ;; esac
done
if [ ! -f "$build/CTestTestfile.cmake" ]; then
  echo "stress-tests.sh: no tests in $build (build it first: scripts/test.sh, or cmake with -DFLOCK_BUILD_TESTS=ON)" >&2
  exit 2
fi
logs=${logs:-$build/stress}
mkdir -p "$logs"

hogs=()
stop_hogs() {
  for pid in "${hogs[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${hogs[@]}"; do wait "$pid" 2>/dev/null || true; done
  hogs=()
}
trap stop_hogs EXIT
trap 'exit 130' INT TERM
for _ in $(seq "$load"); do
  sh -c 'while :; do :; done' &
  hogs+=($!)
done

cpu=$(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -n 1)
echo "stress-tests: $repeat runs of ctest -j $jobs $* in $build, $load CPU hogs, $(nproc) cores (${cpu:-unknown CPU})"
start=$(date +%s)
declare -A failed=()
runs=0 bad_runs=0
for k in $(seq "$repeat"); do
  if [ $(( $(date +%s) - start )) -ge $(( max_minutes * 60 )) ]; then
    echo "stress-tests: --max-minutes $max_minutes reached, stopping after $runs runs"
    break
  fi
  t0=$(date +%s)
  rc=0
  ctest --test-dir "$build" -j "$jobs" --output-on-failure --no-tests=error "$@" >"$logs/run-$k.log" 2>&1 || rc=$?
  runs=$k
  names=$(sed -n 's/^[[:space:]]*[0-9]\{1,\} - \([^ ]*\) (.*)$/\1/p' "$logs/run-$k.log" | sort -u)
  if [ $rc -ne 0 ]; then
    bad_runs=$((bad_runs + 1))
    [ -n "$names" ] || names="(ctest exit $rc)"
    for n in $names; do failed[$n]=$(( ${failed[$n]:-0} + 1 )); done
  fi
  summary=$(grep -E '^[0-9]+% tests passed' "$logs/run-$k.log" || echo "ctest exit $rc")
  printf 'run %d: %s, %d s, load %s, failed: %s\n' "$k" "$summary" $(( $(date +%s) - t0 )) \
    "$(cut -d' ' -f1-3 /proc/loadavg)" "$( [ $rc -eq 0 ] && echo none || echo $names)"
done
stop_hogs
echo "stress-tests: $runs runs in $(( $(date +%s) - start )) s, $bad_runs with a failure (logs in $logs)"
for n in "${!failed[@]}"; do printf '  %-32s failed %d of %d runs\n' "$n" "${failed[$n]}" "$runs"; done
[ "$bad_runs" -eq 0 ]
