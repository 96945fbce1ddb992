#!/usr/bin/env bash
# Cross-builds the runtime (flock_runtime, libflock.a) for a Cortex-M4F with
# cmake/arm-none-eabi.cmake in build/arm, warning-free (-Werror), with
# -fstack-usage and -fcallgraph-info, and prints the code size of each object (text =
# code + constants, data, bss), the total, the largest stack frames from the .su files,
# and the deepest call chain of each public function (scripts/stack-depth.py).
# Fails if the runtime code exceeds FLOCK_ARM_MAX_TEXT (12288 bytes: both table codecs), the deepest call
# chain exceeds FLOCK_ARM_MAX_STACK (512 bytes), any frame is dynamic/unbounded, or the
# library references a heap function (malloc, free, ...): the runtime uses no heap.
# Usage: scripts/arm-size.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build/arm}
max_text=${FLOCK_ARM_MAX_TEXT:-12288}
max_stack=${FLOCK_ARM_MAX_STACK:-512}

# A fresh configure, so the toolchain file applies (its CPU/FPU flags are CMAKE_C_FLAGS_INIT; the
# release flags are given here in full so that -Os is not overridden by CMake's default -O3).
rm -f "$dir/CMakeCache.txt"
cmake -S . -B "$dir" -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake -DCMAKE_BUILD_TYPE=Release \
  -DFLOCK_BUILD_GENERATOR=OFF -DFLOCK_BUILD_TOOLS=OFF -DFLOCK_BUILD_TESTS=OFF -DFLOCK_INSTALL=OFF \
  -DCMAKE_C_FLAGS_RELEASE="-Os -DNDEBUG -fstack-usage -fcallgraph-info=su" >/dev/null
grep -q -- '-mcpu=cortex-m4' "$dir/CMakeCache.txt" || { echo "arm-size: toolchain flags missing" >&2; exit 1; }
cmake --build "$dir" --target flock_runtime -j2 -- 2>&1 | grep -v '^\[' || true
lib="$dir/runtime/libflock.a"
[ -f "$lib" ] || { echo "arm-size: $lib was not built" >&2; exit 1; }

echo "Cortex-M4F code size per object (arm-none-eabi-gcc $(arm-none-eabi-gcc -dumpversion), -Os):"
arm-none-eabi-size -t "$lib" | sed 's/ (ex .*)//'
text=$(arm-none-eabi-size -t "$lib" | awk 'END { print $1 }')

echo
echo "Largest stack frames (-fstack-usage, bytes):"
mapfile -t su < <(find "$dir/runtime" -name '*.su' | sort)
[ ${#su[@]} -gt 0 ] || { echo "arm-size: no .su files found" >&2; exit 1; }
cat "${su[@]}" | sed 's/^.*\///' | sort -t$'\t' -k2,2nr | head -n 12 | awk -F'\t' '{ printf "  %6s  %-10s %s\n", $2, $3, $1 }'
worst=$(cat "${su[@]}" | awk -F'\t' 'BEGIN { m = 0 } { if ($2 + 0 > m) m = $2 + 0 } END { print m }')
dynamic=$(cat "${su[@]}" | awk -F'\t' '$3 !~ /^static/' | wc -l)

echo
echo "Deepest call chain per public function (sum of frames, -fcallgraph-info; libm/libc calls excluded):"
mapfile -t ci < <(find "$dir/runtime" -name '*.ci' | sort)
/usr/bin/python3 scripts/stack-depth.py "${ci[@]}" | tee "$dir/stack-depth.txt"
chain=$(awk '/^worst call chain:/ { print $4 }' "$dir/stack-depth.txt")

echo
undef=$(comm -23 <(arm-none-eabi-nm -u "$lib" | awk 'NF == 2 { print $2 }' | sort -u) \
  <(arm-none-eabi-nm --defined-only "$lib" | awk 'NF == 3 { print $3 }' | sort -u) | tr '\n' ' ')
echo "symbols the runtime needs from libc/libm: $undef"
heap=$(echo " $undef " | grep -oE ' (malloc|calloc|realloc|free|_sbrk|_malloc_r|_free_r) ' || true)

echo
echo "runtime code (text): $text bytes (limit $max_text); worst stack frame: $worst bytes;" \
  "worst call chain: $chain bytes (limit $max_stack); frames not static: $dynamic"
status=0
[ "$text" -le "$max_text" ] || { echo "arm-size: code size over the limit" >&2; status=1; }
[ "$chain" -le "$max_stack" ] || { echo "arm-size: stack use over the limit" >&2; status=1; }
[ -z "$heap" ] || { echo "arm-size: the runtime references heap functions:$heap" >&2; status=1; }
[ "$dynamic" -eq 0 ] || { echo "arm-size: dynamic or unbounded stack frames" >&2; status=1; }
exit $status
