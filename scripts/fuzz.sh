#!/usr/bin/env bash
# Builds every fuzz target of tests/fuzz (libFuzzer + ASan + UBSan, clang) in build/fuzz and
# runs each for SECONDS (default 60; FLOCK_FUZZ_JOBS of them at a time, default 2), starting
# from its committed seed corpus
# tests/fuzz/corpus/<target>/ (copied to build/fuzz/corpus/<target>/, where new inputs go, so
# the repository is not changed). Bounded: each run stops by itself after SECONDS, with a
# 2 s per-input timeout and a 2 GB memory limit. Exits non-zero if any target finds a crash,
# leak or timeout; the reproducer is left in build/fuzz/artifacts/<target>/.
# Seeds: random by default; with CI set (or FLOCK_FUZZ_SEED=N) a fixed seed, so that CI repeats
# the mutation sequence that was checked before a change landed.
# The Python targets tests/fuzz/fuzz_*.py (atheris, the same libFuzzer options) run with the
# project's venv python (.venv, scripts/setup.sh) and the package flock with the modules this
# build generates (python/, build/fuzz/python).
#
# --long: a long campaign. Each target fuzzes until it has used SECONDS of CPU time (user +
# system, measured), niced (FLOCK_FUZZ_NICE, default 15), one at a time unless FLOCK_FUZZ_JOBS.
# Its corpus and crash reproducers live outside the tree, in FLOCK_FUZZ_LONG_DIR (default
# ~/.cache/flock-fuzz)/<target>/{corpus,artifacts}, so a later campaign resumes from what the
# earlier ones found; a crash does not end the target's campaign: the reproducer is kept and the
# target restarted until its CPU time is spent. One line per target and session is appended to
# <dir>/campaign.tsv (UTC start, target, CPU s, wall s, runs, executions, corpus inputs,
# crashes); the summary at the end says the same. FLOCK_FUZZ_MAX_WALL_S caps each target's
# wall time as well (a busy machine): the CPU time it got is what the line records.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]
#        scripts/fuzz.sh --long [CPU_SECONDS_PER_TARGET (3600)] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
long=0
if [ "${1:-}" = --long ]; then
  long=1
  shift
  seconds=${1:-3600}
else
  seconds=${1:-60}
fi
shift || true
dir=build/fuzz
if [ -n "${CI:-}" ]; then fuzz_seed=${FLOCK_FUZZ_SEED:-1}; else fuzz_seed=${FLOCK_FUZZ_SEED:-0}; fi
cc=${FLOCK_FUZZ_CC:-clang}
cxx=${FLOCK_FUZZ_CXX:-clang++}
san="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g"

cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_C_FLAGS="$san" -DCMAKE_CXX_FLAGS="$san" \
  -DFLOCK_BUILD_TESTS=ON -DFLOCK_BUILD_FUZZ=ON -DFLOCK_INSTALL=OFF \
  -DFLOCK_BUILD_GENERATOR="${FLOCK_FUZZ_TOOLS:-ON}" -DFLOCK_BUILD_TOOLS="${FLOCK_FUZZ_TOOLS:-ON}" >/dev/null
if [ $# -gt 0 ]; then
  targets=("$@")
  native=()
  for t in "${targets[@]}"; do [ -f "tests/fuzz/$t.py" ] || native+=("$t"); done
  [ ${#native[@]} -eq 0 ] || cmake --build "$dir" --target "${native[@]}" -j2
else
  cmake --build "$dir" --target flock_fuzz_all -j2
  mapfile -t targets < <(find "$dir/fuzz" -maxdepth 1 -type f -perm -u+x -printf '%f\n' | sort)
  for f in tests/fuzz/fuzz_*.py; do targets+=("$(basename "$f" .py)"); done
fi
[ ${#targets[@]} -gt 0 ] || { echo "fuzz.sh: no fuzz targets built" >&2; exit 1; }
if [ "${FLOCK_FUZZ_TOOLS:-ON}" = ON ]; then cmake --build "$dir" --target flock_python >/dev/null; fi

# One target: prepare its corpus, fuzz, write its verdict to $dir/$t.result.
run_one() {
  local t=$1 corpus="$dir/corpus/$1" artifacts="$dir/artifacts/$1" dict=() cmd
  read -r -a cmd <<<"$(target_cmd "$t")"
  mkdir -p "$corpus" "$artifacts"
  if [ -d "tests/fuzz/corpus/$t" ]; then
    cp -n tests/fuzz/corpus/"$t"/* "$corpus"/ 2>/dev/null || true
  fi
  [ -f "tests/fuzz/$t.dict" ] && dict=(-dict="tests/fuzz/$t.dict")
  if ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "${cmd[@]}" -max_total_time="$seconds" -seed="$fuzz_seed" -timeout=2 -rss_limit_mb=2048 -max_len=65536 \
      -print_final_stats=1 -artifact_prefix="$artifacts/" "${dict[@]}" "$corpus" 2>"$dir/$t.log"; then
    echo ok >"$dir/$t.result"
  else
    echo failed >"$dir/$t.result"
  fi
}

# The command line of target t (native or Python).
target_cmd() {
  if [ -f "tests/fuzz/$1.py" ]; then echo "env PYTHONPATH=python:$dir/python .venv/bin/python tests/fuzz/$1.py"; else echo "$dir/fuzz/$1"; fi
}

# --long: one target until it has used $seconds of CPU time; appends its line to campaign.tsv.
long_one() {
  local t=$1 base=$2 start cpu=0 wall0 runs=0 execs=0 crashes=0 left dict=() cmd
  local corpus="$base/$t/corpus" artifacts="$base/$t/artifacts"
  read -r -a cmd <<<"$(target_cmd "$t")"
  mkdir -p "$corpus" "$artifacts"
  [ -d "tests/fuzz/corpus/$t" ] && cp -n tests/fuzz/corpus/"$t"/* "$corpus"/ 2>/dev/null || true
  [ -f "tests/fuzz/$t.dict" ] && dict=(-dict="tests/fuzz/$t.dict")
  start=$(date -u +%Y-%m-%dT%H:%M:%SZ)
  wall0=$(date +%s)
  while :; do
    left=$(awk -v s="$seconds" -v c="$cpu" -v w="${FLOCK_FUZZ_MAX_WALL_S:-0}" -v e="$(($(date +%s) - wall0))" \
      'BEGIN { l = s - c; if (w > 0 && w - e < l) l = w - e; print (l > 1 ? int(l + 0.5) : 0) }')
    [ "$left" -gt 0 ] || break
    runs=$((runs + 1))
    # libFuzzer's -max_total_time is wall time: a niced run on a busy machine gets less CPU,
    # so the loop runs again until the measured CPU time reaches the target's share
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      /usr/bin/time -f "%U %S" -o "$base/$t/run.time" nice -n "${FLOCK_FUZZ_NICE:-15}" \
      "${cmd[@]}" -max_total_time="$left" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
      -print_final_stats=1 -artifact_prefix="$artifacts/" "${dict[@]}" "$corpus" \
      >"$base/$t/run.log" 2>&1 || crashes=$((crashes + 1))
    cat "$base/$t/run.log" >>"$base/$t/campaign.log"
    cpu=$(awk -v c="$cpu" '{ c += $1 + $2 } END { printf "%.1f", c }' "$base/$t/run.time" 2>/dev/null || echo "$cpu")
    execs=$((execs + $(sed -n 's/^stat::number_of_executed_units: *//p' "$base/$t/run.log" | tail -1 | grep . || echo 0)))
    [ "$runs" -lt 1000 ] || break  # a target that dies at once must not loop for ever
  done
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$start" "$t" "$cpu" "$(($(date +%s) - wall0))" "$runs" "$execs" \
    "$(find "$corpus" -type f | wc -l)" "$crashes" >>"$base/campaign.tsv"
}

if [ "$long" = 1 ]; then
  base=${FLOCK_FUZZ_LONG_DIR:-$HOME/.cache/flock-fuzz}
  mkdir -p "$base"
  base=$(cd "$base" && pwd)
  jobs=${FLOCK_FUZZ_JOBS:-1}
  echo "fuzz.sh --long: ${#targets[@]} target(s), ${seconds} CPU s each, $jobs at a time, corpora in $base"
  [ -f "$base/campaign.tsv" ] || printf 'start_utc\ttarget\tcpu_s\twall_s\truns\texecutions\tcorpus\tcrashes\n' >"$base/campaign.tsv"
  first=$(($(wc -l <"$base/campaign.tsv") + 1))
  running=0
  for t in "${targets[@]}"; do
    long_one "$t" "$base" &
    running=$((running + 1))
    if [ "$running" -ge "$jobs" ]; then
      wait -n || true
      running=$((running - 1))
    fi
  done
  wait || true
  echo "campaign (this session):"
  head -1 "$base/campaign.tsv"
  tail -n +"$first" "$base/campaign.tsv"
  awk -F'\t' -v f="$first" 'NR >= f { c += $8 } END { exit c > 0 }' "$base/campaign.tsv" ||
    { echo "fuzz.sh --long: crashes found; reproducers in $base/<target>/artifacts/" >&2; exit 1; }
  exit 0
fi

# Up to FLOCK_FUZZ_JOBS targets at once (default 2, the machine's cores); each stops by itself.
jobs=${FLOCK_FUZZ_JOBS:-2}
echo "fuzz.sh: ${#targets[@]} target(s), ${seconds}s each, $jobs at a time: ${targets[*]}"
running=0
for t in "${targets[@]}"; do
  rm -f "$dir/$t.result"
  run_one "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n || true
    running=$((running - 1))
  fi
done
wait || true

failed=0
for t in "${targets[@]}"; do
  echo "==== $t ($(ls "$dir/corpus/$t" | wc -l) corpus inputs now) ===="
  if [ "$(cat "$dir/$t.result" 2>/dev/null)" = ok ]; then
    grep -E '^stat::number_of_executed_units|^stat::peak_rss_mb|^stat::new_units_added' "$dir/$t.log" || true
    echo "$t: no crash in ${seconds}s"
  else
    echo "fuzz.sh: $t FAILED; log: $dir/$t.log, reproducer(s): $dir/artifacts/$t/" >&2
    tail -n 40 "$dir/$t.log" >&2
    failed=1
  fi
done
exit $failed
