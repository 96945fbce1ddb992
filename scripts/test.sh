#!/usr/bin/env bash
# Builds flock and runs every test: set-up, the house rules (scripts/check-tree.sh), release build + all tests, an AddressSanitizer +
# UndefinedBehaviorSanitizer build + the same tests (minus label 'slow'), the Cortex-M4F cross build
# with its code size and stack use, and a bounded fuzzing run (every target replays its whole seed
# corpus and fuzzes until FLOCK_FUZZ_SECONDS, default 30, have passed; scripts/fuzz.sh --long is
# the long campaign). Exits non-zero on the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."

jobs=$(nproc)
start=$(date +%s)
step() { printf '\n==== %s (at %ds) ====\n' "$*" "$(( $(date +%s) - start ))"; }

step "set-up (system packages)"
bash scripts/setup.sh

step "house rules (function length, duplicated blocks)"
bash scripts/check-tree.sh

step "release build"
cmake -S . -B build/test -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLOCK_BUILD_TESTS=ON
cmake --build build/test -j "$jobs"

step "tests (release)"
ctest --test-dir build/test --output-on-failure -j "$jobs"

step "sanitizer build (ASan + UBSan)"
san="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFLOCK_BUILD_TESTS=ON \
  -DCMAKE_C_FLAGS="$san" -DCMAKE_CXX_FLAGS="$san" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined"
cmake --build build/asan -j "$jobs"

step "tests (ASan + UBSan)"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build/asan --output-on-failure -j "$jobs" -LE slow

step "Cortex-M4F cross build of the runtime"
bash scripts/arm-size.sh

step "fuzzing (bounded)"
bash scripts/fuzz.sh "${FLOCK_FUZZ_SECONDS:-30}"

step "all tests passed"
