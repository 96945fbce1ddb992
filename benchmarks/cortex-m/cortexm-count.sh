#!/usr/bin/env bash
# Cortex-M4F instruction counts of the policy table (docs/RESULTS.md, "Policy table on the
# Cortex-M4F"): builds cortexm_count and the Cortex-M4F image in build/table, then counts
# flock_table_open, flock_table_decide and flock_table_action for each table given (default:
# the paper tables build/paper/policy.flkt, codec 1, and build/paper/policy-c2.flkt, codec 2,
# written by `flockgen pack --codec 2 build/paper/policy.h5 -o build/paper/policy-c2.flkt`).
# Usage: benchmarks/cortex-m/cortexm-count.sh [TABLE...] [-- cortexm_count options]
set -euo pipefail
cd "$(dirname "$0")/../.."
tables=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do tables+=("$1"); shift; done
[ "${1:-}" = "--" ] && shift
[ ${#tables[@]} -gt 0 ] || tables=(build/paper/policy.flkt build/paper/policy-c2.flkt)
cmake -S . -B build/table -DCMAKE_BUILD_TYPE=Release -DFLOCK_BUILD_GENERATOR=ON -DFLOCK_BUILD_TOOLS=OFF >/dev/null
cmake --build build/table -j2 --target cortexm_count
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); arm-none-eabi-gcc $(arm-none-eabi-gcc -dumpversion)"
for t in "${tables[@]}"; do
  build/table/benchmarks/cortex-m/cortexm_count build/table/benchmarks/cortex-m/flock_target.elf "$t" \
    --states 10000 --count-open --all-groups --check "$@"
  echo
done
