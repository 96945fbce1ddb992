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
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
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
  local t=$1 corpus="$dir/corpus/$1" artifacts="$dir/artifacts/$1" dict=() cmd=("$dir/fuzz/$1")
  [ -f "tests/fuzz/$t.py" ] && cmd=(env PYTHONPATH="python:$dir/python" .venv/bin/python "tests/fuzz/$t.py")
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
