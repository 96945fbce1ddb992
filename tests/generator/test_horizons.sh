#!/usr/bin/env bash
# flockgen solve --horizons: one solve of the largest K writes, per K, a policy.h5
# and table byte for byte equal to a separate `--horizon K` solve (same config, seed;
# docs/generator.md "Many horizons"), with and without --keep-stages; bad lists and bad
# stationary-mode settings fail with one line and leave nothing behind.
# With FLOCK_INSPECT: `flock-inspect verify --against` passes for every horizon's table and the
# stationary mode's, and fails for a table against another horizon's policy.h5.
#   test_horizons.sh FLOCKGEN WORKDIR [FLOCK_INSPECT]
set -u
FLOCKGEN=$1
WORK=$2/horizons_$$
INSPECT=${3:-}
mkdir -p "$WORK"
trap 'rm -rf "$WORK"' EXIT
fails=0
fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); }

# same_as_separate NAME KLIST ARGS...: the fan-out's files equal separate solves.
same_as_separate() {
  local name=$1 list=$2; shift 2
  rm -rf "$WORK/fan" "$WORK/sep"; mkdir -p "$WORK/fan" "$WORK/sep"
  "$FLOCKGEN" solve "$@" -q --horizons "$list" -o "$WORK/fan/policy.h5" || { fail "$name: --horizons $list failed"; return; }
  for k in ${list//,/ }; do
    "$FLOCKGEN" solve "$@" -q --horizon "$k" -o "$WORK/sep/policy.h5" || { fail "$name: --horizon $k failed"; continue; }
    cmp -s "$WORK/sep/policy.h5" "$WORK/fan/policy-k$k.h5" || fail "$name: policy-k$k.h5 differs from a K = $k solve"
    cmp -s "$WORK/sep/policy.flkt" "$WORK/fan/policy-k$k.flkt" || fail "$name: policy-k$k.flkt differs from a K = $k solve"
  done
  local n; n=$(ls "$WORK/fan" | wc -l)
  [ "$n" -eq $((2 * $(echo "${list//,/ }" | wc -w))) ] || fail "$name: $n files in the output directory: $(ls "$WORK/fan")"
  echo "ok   $name: --horizons $list equal to separate solves"
}
same_as_separate micro 4,1,2 --preset micro --samples 20
if [ -n "$INSPECT" ]; then
  for k in 1 2 4; do
    "$INSPECT" verify "$WORK/fan/policy-k$k.flkt" --against "$WORK/fan/policy-k$k.h5" >/dev/null ||
      fail "flock-inspect verify: policy-k$k.flkt against its policy.h5"
  done
  "$INSPECT" verify "$WORK/fan/policy-k2.flkt" --against "$WORK/fan/policy-k4.h5" >/dev/null 2>&1
  [ $? -eq 1 ] && echo "ok   flock-inspect verify: each horizon's table against its own policy.h5 only" ||
    fail "flock-inspect verify accepts the K = 2 table against the K = 4 policy.h5"
fi
same_as_separate micro-stages 3,2 --preset micro --samples 20 --keep-stages --set 'leader.command_weights=[0.2,0.6,0.2]'

# Errors: exit CODE (2 usage, 1 the solve failed), one line, nothing written.
expect_error() {
  local name=$1 code=$2 needle=$3; shift 3
  rm -rf "$WORK/out"; mkdir -p "$WORK/out"
  "$FLOCKGEN" solve --preset micro -q "$@" -o "$WORK/out/policy.h5" >"$WORK/stdout" 2>"$WORK/stderr"
  local rc=$?
  [ "$rc" -eq "$code" ] || fail "$name: exit code $rc, expected $code"
  [ "$(wc -l <"$WORK/stderr")" -eq 1 ] || fail "$name: stderr not one line: $(cat "$WORK/stderr")"
  grep -q -- "$needle" "$WORK/stderr" || fail "$name: message lacks '$needle': $(cat "$WORK/stderr")"
  [ -z "$(ls -A "$WORK/out")" ] || fail "$name: left files behind: $(ls "$WORK/out")"
  echo "ok   $name: $(cat "$WORK/stderr")"
}
expect_error repeated 2 "given twice" --horizons 2,3,2
expect_error with-horizon 2 "exclude each other" --horizons 2,3 --horizon 3
expect_error with-table 2 "--table" --horizons 2,3 --table "$WORK/out/t.flkt"
# The stationary mode (--solver average): its errors, and it must converge.
expect_error average-horizons 2 "needs solver.mode" --solver average --horizons 2,3
expect_error average-stages 2 "keep_stages" --solver average --keep-stages
expect_error bad-mode 2 "solver.mode must be" --solver discounted
expect_error average-cap 1 "after 3 iterations" --solver average --set solver.max_iterations=3
expect_error bad-tolerance 2 "tolerance_m" --solver average --set solver.tolerance_m=0.0
if [ -n "$INSPECT" ]; then
  rm -rf "$WORK/avg"; mkdir -p "$WORK/avg"
  "$FLOCKGEN" solve --preset micro --samples 20 -q --solver average --set solver.tolerance_m=0.5 -o "$WORK/avg/policy.h5" &&
    "$INSPECT" verify "$WORK/avg/policy.flkt" --against "$WORK/avg/policy.h5" >/dev/null &&
    echo "ok   flock-inspect verify: the stationary policy's table" || fail "stationary mode: solve or verify failed"
fi

# The default preset (docs/generator.md, "Defaults"): flock = paper (Table I) but for K and the
# leader model (the bench leader's fitted per-command rows); the paper preset itself keeps K = 4
# and the uniform leader.
"$FLOCKGEN" --print-config >"$WORK/default.toml" && "$FLOCKGEN" --preset flock --print-config >"$WORK/flock.toml" &&
  "$FLOCKGEN" --preset paper --print-config >"$WORK/paper.toml" || fail "print-config of the presets"
cmp -s "$WORK/default.toml" "$WORK/flock.toml" || fail "the default preset is not flock"
diff "$WORK/paper.toml" "$WORK/flock.toml" | grep '^[<>]' | sed 's/ *$//' >"$WORK/presets.diff"
cat >"$WORK/presets.want" <<'TXT'
< preset = "paper"
> preset = "flock"
< horizon_k = 4
> horizon_k = 8
< command_weights = [1.0, 1.0, 1.0]
> command_transitions = [[0.0, 0.28063668675629727, 0.71936331324370273], [0.039277436946148603, 0.31422631220177233, 0.64649625085207907], [0.084039297513475913, 0.73647800382542161, 0.17948269866110242], [0.69716540404040406, 0.29891729797979799, 0.0039172979797979799], [0.55027777777777787, 0.40236111111111117, 0.047361111111111118], [0.2011111111111111, 0.60944444444444446, 0.18944444444444444], [0.2481151473612063, 0.75188485263879368, 0.0]]
TXT
cmp -s "$WORK/presets.diff" "$WORK/presets.want" && echo "ok   default preset flock: paper with K = 8 and the fitted leader rows" ||
  fail "flock vs paper presets differ otherwise: $(cat "$WORK/presets.diff")"
exit $fails
