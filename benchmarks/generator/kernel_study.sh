#!/bin/sh
# The merged kernel against the reference kernel, side by side in one run (docs/generator.md,
# "The merged kernel"). Three rows: the paper preset (K = 4, Np = 1000), the default preset
# `flock` (K = 8, Np = 1000) and the fine grid (2.5 m, 7.5 deg) at Np = 200.
#
# Each row is SAMPLED by default: solver_timing --compare-kernels runs both kernels, and the
# gather floor, interleaved twice on every STRIDE-th slice of one stage (the transition is the
# same every stage, so one stage's slices stand for the solve's), and prints wall and CPU time,
# the reads of V each kernel performed, the floor's time for those reads, the solve's memory
# and the process's peak RSS. WHOLE="paper ..." solves those presets whole instead, once per
# kernel (flockgen --kernel K under /usr/bin/time: wall, peak RSS, reads of V), then compares
# the two policy.h5 (solver_timing --compare-policies: V0, F0 and its ties).
#
# usage: benchmarks/generator/kernel_study.sh [OUTDIR]
# Environment: BUILD (default build/dev), STRIDE_PAPER (default 64), STRIDE_FLOCK (default 64),
#   STRIDE_FINE (default 1024), WHOLE (presets to solve whole, default none),
#   ROWS (default "paper flock fine").
# Memory: the fine row holds one V of 956 M floats (3.8 GB); a whole fine solve 8.6 GB.
set -eu
cd "$(dirname "$0")/../.."
out=${1:-build/kernel-study}
build=${BUILD:-build/dev}
timing=$build/benchmarks/generator/solver_timing
flockgen=$build/generator/flockgen
rows=${ROWS:-paper flock fine}
whole=${WHOLE:-}
mkdir -p "$out"

echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; $(date -u '+%Y-%m-%d %H:%M UTC')"

# One whole solve per kernel: wall, peak RSS, reads of V. $2: "--samples N" or empty.
solve_whole() {
  p=$1
  for k in reference merged; do
    echo "load before $p/$k: $(uptime | sed 's/.*load average: //')"
    # shellcheck disable=SC2086
    /usr/bin/time -f "%e %M" -o "$out/$p-$k.time" "$flockgen" --preset "$p" $2 --kernel "$k" \
      -o "$out/$p-$k.h5" 2>"$out/$p-$k.err"
    read -r wall kib <"$out/$p-$k.time"
    reads=$(sed -n 's/^flockgen: kernel [a-z]*: \([0-9.e+]*\) reads.*/\1/p' "$out/$p-$k.err")
    echo "whole: $p${2:+ ($2)}, kernel $k: wall $wall s, peak RSS $((kib / 1024)) MiB, $reads reads of V" \
      "(load after: $(uptime | sed 's/.*load average: //'))"
  done
  "$timing" --compare-policies "$out/$p-reference.h5" "$out/$p-merged.h5" | sed 's/^/whole: /'
}

for p in $rows; do
  case $p in
    paper) np=1000 stride=${STRIDE_PAPER:-64} ;;
    flock) np=1000 stride=${STRIDE_FLOCK:-64} ;;
    fine) np=200 stride=${STRIDE_FINE:-1024} ;;
    *) np=0 stride=64 ;;
  esac
  samples=""
  [ "$np" -gt 0 ] && samples="--samples $np"
  case " $whole " in
    *" $p "*)
      echo "== $p (whole solves)"
      solve_whole "$p" "$samples"
      continue ;;
  esac
  echo "== $p (sampled: every $stride-th slice of one stage; load $(uptime | sed 's/.*load average: //'))"
  # shellcheck disable=SC2086
  "$timing" --preset "$p" $samples --compare-kernels --floor-stride "$stride" >"$out/$p.txt"
  grep -v '^cpu:\|^machine: 2 OpenMP' "$out/$p.txt" | sed 's/^/   /'
done
echo "machine: load at end $(uptime | sed 's/.*load average: //')"
