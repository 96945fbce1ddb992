#!/usr/bin/env bash
# Policy table benchmark (docs/RESULTS.md, "Policy table"): builds table_size_latency in build/table
# and runs it on a policy.h5 (default: the paper preset's, build/paper/policy.h5, else
# build/table/paper/policy.h5; with --solve, solves the paper preset into build/table/paper
# first: about 5-8 minutes on 2 cores), then prints the Cortex-M4F code size and stack use.
# Usage: benchmarks/table/table-size-latency.sh [--solve] [POLICY_H5] [table_size_latency options...]
set -euo pipefail
cd "$(dirname "$0")/../.."
solve=0
if [ "${1:-}" = "--solve" ]; then solve=1; shift; fi
policy=${1:-}
[ $# -gt 0 ] && shift
cmake -S . -B build/table -DCMAKE_BUILD_TYPE=Release -DFLOCK_BUILD_GENERATOR=ON -DFLOCK_BUILD_TOOLS=OFF >/dev/null
cmake --build build/table -j2 --target table_size_latency flockgen
if [ -z "$policy" ]; then
  if [ $solve -eq 1 ]; then
    mkdir -p build/table/paper
    build/table/generator/flockgen --preset paper -o build/table/paper/policy.h5
    policy=build/table/paper/policy.h5
  elif [ -f build/paper/policy.h5 ]; then
    policy=build/paper/policy.h5
  elif [ -f build/table/paper/policy.h5 ]; then
    policy=build/table/paper/policy.h5
  else
    echo "table-size-latency.sh: no paper policy found; run with --solve or give POLICY_H5" >&2
    exit 1
  fi
fi
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); load: $(cut -d' ' -f1-3 /proc/loadavg)"
build/table/benchmarks/table/table_size_latency "$policy" "$@"
echo
bash scripts/arm-size.sh
