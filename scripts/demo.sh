#!/usr/bin/env bash
# The main job on its default: set up, build, generate a quick policy (policy.h5 and its table),
# fly the paper's 3-minute scenario on the HIL bench (each follower its own process, LCM inside a
# private network namespace), print the metrics and say where the figures are.
# Environment: FLOCK_PRESET (quick; 'paper' solves the full 120.5 M-state problem, ~5 min),
#              FLOCK_OUT (out/demo), FLOCK_SEED (bench seed, 1).
set -euo pipefail
cd "$(dirname "$0")/.."

preset=${FLOCK_PRESET:-quick}
out=${FLOCK_OUT:-out/demo}
build=build/release
step() { printf '\n==== %s ====\n' "$*"; }

step "set-up (system packages)"
bash scripts/setup.sh

step "build"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLOCK_BUILD_TESTS=OFF
cmake --build "$build" -j "$(nproc)"

mkdir -p "$out"
gen="$build/generator/flockgen"

step "roll-response data (synthetic roll-loop model; the bench flies another draw of it)"
"$gen" roll-model --seed 11 -o "$out/roll-model.h5"
"$gen" roll-model --seed 12 -o "$out/roll-aircraft.h5"

step "generate the follower policy (preset $preset)"
"$gen" solve --preset "$preset" --roll-data "$out/roll-model.h5" -o "$out/policy.h5"

step "the policy table"
"$build/tools/inspect/flock-inspect" info "$out/policy.flkt"
"$build/tools/inspect/flock-inspect" verify "$out/policy.flkt" --against "$out/policy.h5"

step "fly the paper's scenario on the HIL bench"
FLOCK_BENCH="$build/tools/hil/flock-bench" bash scripts/fly.sh "$out/policy.flkt" "$out/roll-aircraft.h5" "$out/flight"
