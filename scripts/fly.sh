#!/bin/sh
# Flies the paper's 3-minute scenario (leader at 170 m, followers at 200 and 230 m,
# 18 m/s, followers starting badly placed) with a policy table, in lock-step, each
# follower a flock-follower process talking LCM over udpm:// inside a private network
# namespace that flock-bench makes for itself; then the same seed with the baseline
# pursuit law; analyzes both logs, prints the metrics and says where the figures are.
#
# usage: scripts/fly.sh TABLE [ROLL_H5] [OUTDIR]
#   TABLE    policy table (.flkt), e.g. from `flockgen pack policy.h5 -o policy.flkt`
#   ROLL_H5  roll-response data the aircraft fly ("" or absent: the synthetic roll model)
#   OUTDIR   output directory (default: flight/)
# Environment: FLOCK_BENCH (path to flock-bench), FLOCK_SEED (default 1).
set -eu
if [ $# -lt 1 ] || [ "$1" = "-h" ] || [ "$1" = "--help" ]; then
  sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'
  exit 1
fi
table=$1
roll=${2:-}
out=${3:-flight}
seed=${FLOCK_SEED:-1}
root=$(cd "$(dirname "$0")/.." && pwd)

bench=${FLOCK_BENCH:-}
if [ -z "$bench" ]; then
  for c in "$root"/build/lcm/tools/hil/flock-bench "$root"/build/*/tools/hil/flock-bench; do
    if [ -x "$c" ]; then bench=$c; break; fi
  done
fi
if [ -z "$bench" ]; then bench=$(command -v flock-bench || true); fi
[ -n "$bench" ] && [ -x "$bench" ] || { echo "fly.sh: flock-bench not found; build the tools or set FLOCK_BENCH" >&2; exit 1; }
[ -f "$table" ] || { echo "fly.sh: no table '$table'" >&2; exit 1; }
[ -z "$roll" ] || [ -f "$roll" ] || { echo "fly.sh: no roll-response file '$roll'" >&2; exit 1; }
mkdir -p "$out"

# flock-bench makes the private network namespace itself (inside a user namespace of
# its own when it is not run as root).
rollopt=""
[ -n "$roll" ] && rollopt="--roll $roll"

echo "== flying the paper scenario, seed $seed: policy table $table =="
# shellcheck disable=SC2086
"$bench" run -t "$table" $rollopt -s "$seed" -d 180 -c table -o "$out/table.lcmlog" \
  --follower-log-dir "$out" --analyze "$out/table"
echo
echo "== the same seed with the baseline pursuit law =="
# shellcheck disable=SC2086
"$bench" run -t "$table" $rollopt -s "$seed" -d 180 -c pursuit -o "$out/pursuit.lcmlog" \
  --analyze "$out/pursuit"
echo
echo "Figures: $out/table/trajectories.png, $out/table/flocking.png, $out/table/sensing.png"
echo "         (baseline: $out/pursuit/*.png); metrics: $out/*/metrics.json; logs: $out/*.lcmlog"
echo "Replay a log: flock-bench analyze $out/table.lcmlog -o DIR"
