#!/usr/bin/env bash
# Times flock-inspect's subcommands on a real table and prints one line per subcommand:
# median wall and CPU (user + sys) seconds over REPEATS runs, and entries per second.
#
#   benchmarks/inspect/inspect-timing.sh [BUILD_DIR] [PRESET] [REPEATS]
#
# BUILD_DIR (default build/inspect-timing) is configured and built here (Release) if needed.
# PRESET (default quick) is solved twice with flockgen (seeds 1 and 2) and packed; for
# PRESET=paper, an existing build/paper/policy.h5 (and policy.flkt) is used if present
# instead of solving. The machine may be shared: CPU seconds are the steadier figure.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build/inspect-timing}
preset=${2:-quick}
repeats=${3:-3}

if [ ! -x "$build/tools/inspect/flock-inspect" ] || [ ! -x "$build/generator/flockgen" ]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DFLOCK_BUILD_TESTS=OFF >/dev/null
  cmake --build "$build" -j2 --target flock-inspect flockgen >/dev/null
fi
inspect="$build/tools/inspect/flock-inspect"
flockgen="$build/generator/flockgen"
work="$build/inspect-timing-$preset"
mkdir -p "$work"

a_h5="$work/a.h5"; a="$work/a.flkt"; b_h5="$work/b.h5"; b="$work/b.flkt"
if [ "$preset" = paper ] && [ -f build/paper/policy.h5 ]; then
  a_h5=build/paper/policy.h5
  a=build/paper/policy.flkt
  [ -f "$a" ] || "$flockgen" pack "$a_h5" -o "$a" -q
  b="$a"  # one paper solve only: diff compares the table with itself
else
  [ -f "$a" ] || { "$flockgen" solve --preset "$preset" --seed 1 -q -o "$a_h5"; "$flockgen" pack "$a_h5" -o "$a" -q; }
  [ -f "$b" ] || { "$flockgen" solve --preset "$preset" --seed 2 -q -o "$b_h5"; "$flockgen" pack "$b_h5" -o "$b" -q; }
fi
entries=$("$inspect" info --json "$a" | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["size"]["entries"])')
echo "flock-inspect timings: preset $preset, $entries entries, $(stat -c %s "$a") bytes, $repeats runs each"
echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-44s %10s %10s %14s\n' "command" "wall_s" "cpu_s" "entries_per_s"

# measure NAME WALKS_ALL CMD...: WALKS_ALL=1 when the command visits every entry (rate shown).
measure() {
  local name=$1 walks=$2; shift 2
  local walls=() cpus=() t w u sy
  for _ in $(seq "$repeats"); do
    t=$( { TIMEFORMAT='%R %U %S'; time "$@" >/dev/null 2>&1; } 2>&1 | tail -1)  || true  # diff exits 1 when tables differ
    read -r w u sy <<<"$t"
    walls+=("$w"); cpus+=("$(awk "BEGIN{print $u + $sy}")")
  done
  local mid=$(( (repeats + 1) / 2 )) wm cm rate="-"
  wm=$(printf '%s\n' "${walls[@]}" | sort -g | sed -n "${mid}p")
  cm=$(printf '%s\n' "${cpus[@]}" | sort -g | sed -n "${mid}p")
  if [ "$walks" = 1 ]; then rate=$(awk "BEGIN{ if ($cm > 0) printf \"%.3g\", $entries / $cm; else print \"-\" }"); fi
  printf '%-44s %10s %10.2f %14s\n' "$name" "$wm" "$cm" "$rate"
}

measure "info" 0 "$inspect" info "$a"
measure "verify (every entry, CRC)" 1 "$inspect" verify "$a"
measure "verify --against policy.h5" 1 "$inspect" verify --against "$a_h5" "$a"
measure "stats" 1 "$inspect" stats "$a"
if [ "$a" = "$b" ]; then diff_name="diff (the table with itself)"; else diff_name="diff (seed 1 vs seed 2)"; fi
measure "$diff_name" 1 "$inspect" diff "$a" "$b"
measure "slice -o (640 px)" 0 "$inspect" slice --z3 30 -o "$work/slice.png" "$a"
measure "export whole table, HDF5" 1 "$inspect" export -o "$work/export.h5" "$a"
