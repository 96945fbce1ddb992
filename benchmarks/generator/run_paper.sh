#!/usr/bin/env bash
# The generator benchmark on the paper preset (docs/RESULTS.md, Generator).
#   benchmarks/generator/run_paper.sh [BUILD_DIR] [solver_timing options...]
# BUILD_DIR defaults to build/gen. Writes, for other benchmarks to reuse:
#   build/paper/policy.h5    the paper-preset policy (Np = 1000, K = 4, seed 1)
#   build/paper/policy.flkt  its runtime table (flockgen pack)
#   build/paper/solver_timing.txt    everything printed here
# Takes a few minutes on 2 cores (uses both), mostly set by the gather floor it prints (the
# solve alone: 72 s to 6 min, docs/RESULTS.md); peak memory about 1.2 GB.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$ROOT/build/gen}
shift || true
OUT=$ROOT/build/paper
mkdir -p "$OUT"
cmake --build "$BUILD" -j2 --target solver_timing flockgen >/dev/null
{
  echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ) $(uname -n), $(nproc) cores: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)"
  echo "# command: benchmarks/generator/run_paper.sh $*"
  "$BUILD/benchmarks/generator/solver_timing" --preset paper --output "$OUT/policy.h5" "$@"
  if "$BUILD/generator/flockgen" pack "$OUT/policy.h5" -o "$OUT/policy.flkt"; then
    echo "table: $OUT/policy.flkt"
  else
    echo "table: flockgen pack failed (policy.h5 is still valid)"
  fi
} 2>&1 | tee "$OUT/solver_timing.txt"
