#!/usr/bin/env bash
# Builds the Cortex-M4F image of the instruction-count harness: the runtime (runtime/src/*.c)
# and target.c with the flags of scripts/arm-size.sh (arm-none-eabi-gcc, -Os, Cortex-M4F,
# hard float), linked with newlib's libm/libc for sinf, cosf, sqrtf, floorf.
# Usage: benchmarks/cortex-m/build-target.sh OUT_ELF
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:?usage: build-target.sh OUT_ELF}
flags="-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -ffunction-sections -fdata-sections -Os -DNDEBUG"
# shellcheck disable=SC2086
arm-none-eabi-gcc $flags -std=c99 -Wall -Wextra -Werror -I"$root/runtime/include" -I"$root/runtime/src" \
  "$root"/runtime/src/*.c "$root/benchmarks/cortex-m/target.c" \
  -nostartfiles -Wl,-T,"$root/benchmarks/cortex-m/target.ld" -lm -lc -lgcc -o "$out"
