#!/bin/sh
# Every C and C++ program refuses a bad number in an option with exactly one line on stderr,
# nothing on stdout, and exit status 2 (HOST_EXIT_USAGE, docs/architecture.md).
# usage: bad_numbers.sh WORKDIR NAME=PATH...   (NAME: follower mavlink bench inspect flockgen keygen,
#        and the benchmarks' state_publisher forge_flood solver_timing table_size_latency
#        cortexm_count; a program that was not built is left out of the list by CMake)
set -u
work=$1
shift
rm -rf "$work" && mkdir -p "$work"
fails=0 checks=0

# refused WANT-LINE PROGRAM ARGS...: exit 2, one line on stderr that starts with WANT-LINE, no stdout
refused() {
  want=$1
  shift
  "$@" >"$work/out" 2>"$work/err" </dev/null
  rc=$?
  checks=$((checks + 1))
  lines=$(wc -l <"$work/err")
  if [ "$rc" != 2 ] || [ "$lines" != 1 ] || [ -s "$work/out" ] || ! head -n 1 "$work/err" | grep -qF -- "$want"; then
    echo "FAIL: $* -> exit $rc (want 2), $lines line(s) on stderr (want 1 starting '$want'):"
    cat "$work/err" "$work/out"
    fails=$((fails + 1))
  fi
}

for arg in "$@"; do
  name=${arg%%=*} exe=${arg#*=}
  case $name in
  follower)
    refused "flock-follower: --step-s: 'abc' is not a number" \
      "$exe" --id 1 --leader 0 --controller pursuit --step-s abc
    refused "flock-follower: --leader-timeout-s: '1e400' is out of range (0 .. 3600)" \
      "$exe" --id 1 --leader 0 --controller pursuit --leader-timeout-s 1e400
    refused "flock-follower: --id: '1.5' is not a number" "$exe" --id 1.5 --leader 0 --controller pursuit
    refused "flock-follower: --leader: '-1' is out of range" "$exe" --id 1 --leader -1 --controller pursuit
    refused "flock-follower: --max-runtime-s: 'nan' is out of range" \
      "$exe" --id 1 --leader 0 --controller pursuit --max-runtime-s nan
    refused "flock-follower: --drift-lead-s: '31' is out of range (0 .. 30)" \
      "$exe" --id 1 --leader 0 --controller pursuit --drift-lead-s 31
    refused "flock-follower: --drift-rho: '1' is out of range (0 .. 1)" \
      "$exe" --id 1 --leader 0 --controller pursuit --drift-rho 1
    refused "flock-follower: --replay-lease-s: '-1' is out of range (0 .. 3600)" \
      "$exe" --id 1 --leader 0 --controller pursuit --replay-lease-s -1
    # ...and the same options with good numbers are taken (they once lacked a range and were refused)
    checks=$((checks + 1))
    if ! "$exe" --id 1 --leader 0 --controller pursuit -u memq:// --max-runtime-s 0.1 --drift-lead-s 4 \
        --drift-rho 0.8 --drift-sigma-m 3 --drift-noise-m 0.5 --replay-lease-s 5 >"$work/out" 2>"$work/err"; then
      echo "FAIL: flock-follower refused good drift and replay-lease numbers:"
      cat "$work/err"
      fails=$((fails + 1))
    fi
    ;;
  mavlink)
    set -- --id 1 --origin 46.5,6.6,380 --udp-listen 127.0.0.1:14550 --lcm-url memq://
    refused "flock-mavlink: --cmd-timeout-s: '5s' is not a number" "$exe" "$@" --cmd-timeout-s 5s
    refused "flock-mavlink: --cmd-timeout-s: '1e300' is out of range (0.1 .. 3600)" "$exe" "$@" --cmd-timeout-s 1e300
    refused "flock-mavlink: --roll-limit-deg: 'x' is not a number" "$exe" "$@" --roll-limit-deg x
    refused "flock-mavlink: --max-runtime-s: '-1' is out of range" "$exe" "$@" --max-runtime-s -1
    refused "flock-mavlink: --sysid: '256' is out of range (1 .. 255)" "$exe" "$@" --sysid 256
    ;;
  bench)
    refused "flock-bench: Could not convert: --duration-s = abc" "$exe" run --table "$work/none.flkt" --duration-s abc
    refused "flock-bench: Could not convert: --followers = 2x" "$exe" run --table "$work/none.flkt" --followers 2x
    ;;
  inspect)
    refused "flock-inspect: query: --z1 needs a number, not 'abc'" "$exe" query --z1 abc "$work/none.flkt"
    refused "flock-inspect: slice: --size needs a number of pixels" "$exe" slice --size 1e999 "$work/none.flkt"
    ;;
  flockgen)
    refused "flockgen: --seed: Value abc not in range" "$exe" solve --preset tiny --seed abc -o "$work/x.h5"
    refused "flockgen: --seed: Value -3 not in range" "$exe" solve --preset tiny --seed -3 -o "$work/x.h5"
    ;;
  state_publisher)
    refused "state_publisher: RATE: 'fast' is not a number" "$exe" fast 1
    refused "state_publisher: SECONDS: '0' is out of range" "$exe" 10 0
    ;;
  keygen)
    refused "flock-keygen: COUNTER: 'abc' is not a number" "$exe" --reset-counter "$work/state" 0123456789abcdef abc
    refused "flock-keygen: COUNTER: '-5' is out of range" "$exe" --reset-counter "$work/state" 0123456789abcdef -5
    ;;
  forge_flood)
    refused "forge_flood: ID: 'x' is not a number" "$exe" x "$work/none.pub" 10 1
    refused "forge_flood: RATE: '0' is out of range" "$exe" 0 "$work/none.pub" 0 1
    ;;
  solver_timing)
    refused "solver_timing: --floor-stride: 'abc' is not a number" "$exe" --floor-only --floor-stride abc
    refused "solver_timing: --samples: '0' is out of range" "$exe" --compare-kernels --samples 0
    ;;
  table_size_latency)
    refused "table_size_latency: --lookups: '1e3x' is not a number" "$exe" "$work/none.h5" --lookups 1e3x
    refused "table_size_latency: --lookups: '10' is out of range (1000 .. " "$exe" "$work/none.h5" --lookups 10
    ;;
  cortexm_count)
    refused "cortexm_count: --states: 'many' is not a number" "$exe" "$work/none.elf" "$work/none.flkt" --states many
    refused "cortexm_count: --mhz: 'nan' is out of range" "$exe" "$work/none.elf" "$work/none.flkt" --mhz nan
    ;;
  *) echo "bad_numbers.sh: unknown program name '$name'"; exit 2 ;;
  esac
done
[ "$checks" -gt 0 ] || { echo "no program to check"; exit 1; }
echo "$checks checks, $fails failed"
[ "$fails" = 0 ]
