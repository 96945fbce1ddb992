#!/usr/bin/env bash
# flockgen on MPI (docs/generator.md "On a cluster") with NP ranks on this machine:
#   - policy.h5 and the table are byte-identical to a single-process solve, with
#     the ranks sharing the arrays and with every rank holding its own (the
#     exchange between nodes), for the micro preset;
#   - a rank that fails (an error, or killed) stops the job: non-zero exit, one
#     error line, no output and no temporary file left;
#   - a config error is reported once, usage errors once;
#   - `flockgen sweep` under MPI gives the single-process outputs and a summary table.
# Usage: test_mpi.sh FLOCKGEN MPIEXEC WORKDIR NP
set -euo pipefail
flockgen=$1 mpiexec=$2 work=$3 np=$4
rm -rf "$work"
mkdir -p "$work/ref" "$work/out"
# Root in CI containers: Open MPI refuses it unless told.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# -q: no Open MPI help text; the tests count flockgen's own lines.
mpi() { "$mpiexec" -q --oversubscribe -np "$np" "$@"; }
fail() { echo "FAIL: $*" >&2; exit 1; }

"$flockgen" --preset micro -j 1 -q -o "$work/ref/micro.h5"
"$flockgen" --preset micro --seed 7 --horizon 2 -j 1 -q -o "$work/ref/micro7.h5"

# Bit identity, shared arrays and private ones.
for mode in shared private; do
  extra=()
  [ "$mode" = private ] && extra=(--mpi-private)
  mpi "$flockgen" --preset micro -j 1 -o "$work/out/$mode.h5" "${extra[@]}" 2>"$work/$mode.err"
  cmp "$work/ref/micro.h5" "$work/out/$mode.h5" || fail "$mode: policy.h5 differs from the single process"
  cmp "$work/ref/micro.flkt" "$work/out/$mode.flkt" || fail "$mode: table differs from the single process"
  # Progress and summaries from rank 0 only: one header line.
  [ "$(grep -c '^flockgen: preset micro' "$work/$mode.err")" = 1 ] || fail "$mode: header not printed exactly once"
  grep -q "^flockgen: MPI: $np ranks" "$work/$mode.err" || fail "$mode: no MPI summary"
done
rm -f "$work"/out/*

# A rank that fails in a stage: exit 1, one line naming it, nothing left.
rc=0
FLOCKGEN_FAIL_RANK=1 mpi "$flockgen" --preset micro -j 1 -o "$work/out/f.h5" 2>"$work/fail.err" || rc=$?
[ "$rc" -ne 0 ] || fail "a failing rank left exit status 0"
[ "$(grep -c 'flockgen: error' "$work/fail.err")" = 1 ] || fail "not one error line: $(cat "$work/fail.err")"
grep -q '^flockgen: error: rank 1: injected failure' "$work/fail.err" || fail "error line does not name rank 1"
[ -z "$(ls -A "$work/out")" ] || fail "a failed job left files: $(ls -A "$work/out")"

# A rank killed outright: the launcher stops the others; rank 0 removes its temporary file.
rc=0
FLOCKGEN_FAIL_RANK=1:kill mpi "$flockgen" --preset micro -j 1 -q -o "$work/out/k.h5" 2>/dev/null || rc=$?
[ "$rc" -ne 0 ] || fail "a killed rank left exit status 0"
[ -z "$(ls -A "$work/out")" ] || fail "a killed job left files: $(ls -A "$work/out")"

# Config and usage errors: once, whatever the number of ranks.
rc=0
mpi "$flockgen" --preset micro --set grid.z1.count=0 -o "$work/out/c.h5" 2>"$work/config.err" || rc=$?
[ "$rc" = 2 ] || fail "config error (a --set): exit status $rc, expected 2"
[ "$(grep -c 'grid.z1.count must be >= 1' "$work/config.err")" = 1 ] || fail "config error not once: $(cat "$work/config.err")"
rc=0
mpi "$flockgen" --no-such-option 2>"$work/usage.err" || rc=$?
[ "$rc" = 2 ] || fail "usage error: exit status $rc"
[ "$(grep -c 'no-such-option' "$work/usage.err")" = 1 ] || fail "usage error not once: $(cat "$work/usage.err")"
# --horizons and the stationary mode keep whole arrays in one process: refused under MPI, once.
for opt in "--horizons 2,3" "--solver average"; do
  rc=0
  # shellcheck disable=SC2086
  mpi "$flockgen" --preset micro $opt -q -o "$work/out/h.h5" 2>"$work/single.err" || rc=$?
  [ "$rc" = 2 ] || fail "$opt under MPI: exit status $rc, expected 2"
  [ "$(grep -c 'run in one process, not under MPI' "$work/single.err")" = 1 ] ||
    fail "$opt under MPI: not refused once: $(cat "$work/single.err")"
done
[ -z "$(ls -A "$work/out")" ] || fail "errors left files"

# A sweep of two configs on the ranks: the single-process outputs, one summary row each.
printf '# name preset overrides\nmicro preset=micro\nmicro7 preset=micro solver.seed=7 solver.horizon_k=2\n' >"$work/list.txt"
mpi "$flockgen" sweep "$work/list.txt" -o "$work/out" -j 1 -q >"$work/sweep.txt"
for n in micro micro7; do
  cmp "$work/ref/$n.h5" "$work/out/$n.h5" || fail "sweep: $n.h5 differs from the single process"
  cmp "$work/ref/$n.flkt" "$work/out/$n.flkt" || fail "sweep: $n.flkt differs from the single process"
  grep -q "^$n	micro	498036	" "$work/sweep.txt" || fail "sweep: no summary row for $n: $(cat "$work/sweep.txt")"
done
[ "$(wc -l <"$work/sweep.txt")" = 3 ] || fail "sweep: summary is not a header and two rows"
if ls -A "$work/out" | grep -q tmp; then fail "sweep left a temporary file"; fi
echo "mpi np=$np: ok"
