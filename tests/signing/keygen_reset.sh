#!/bin/sh
# flock-keygen --reset-counter (docs/security.md, "Recovering from a legitimately signed
# counter jump") on the command line, and flock-follower's refusal of a replay state file
# whose counter is beyond INT64_MAX (exit 3, the file left as it was).
# usage: keygen_reset.sh FLOCK_KEYGEN FLOCK_FOLLOWER WORKDIR
set -eu
keygen=$1
follower=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
a=$("$keygen" "$work/a" 2>/dev/null)
b=$("$keygen" "$work/b" 2>/dev/null)
state=$work/f1.replay
printf 'flock-replay 1\n%s 1099511627876\n%s 7\n' "$a" "$b" >"$state"
# by .pub file, to a counter
"$keygen" --reset-counter "$state" "$work/a.pub" 150 2>/dev/null || fail "reset by .pub"
[ "$(cat "$state")" = "$(printf 'flock-replay 1\n%s 150\n%s 7' "$a" "$b")" ] || fail "after reset to 150: $(cat "$state")"
[ "$(stat -c %a "$state")" = 600 ] || fail "state file mode $(stat -c %a "$state")"
# by key id, forgotten
"$keygen" --reset-counter "$state" "$a" 2>/dev/null || fail "reset by id"
[ "$(cat "$state")" = "$(printf 'flock-replay 1\n%s 7' "$b")" ] || fail "after forgetting: $(cat "$state")"
# refusals (docs/architecture.md): unknown key or missing file (3), bad counter or usage (2); the file kept
expect() {  # RC ARGS...
  want=$1; shift
  set +e; "$keygen" --reset-counter "$@" 2>"$work/err"; rc=$?; set -e
  [ "$rc" = "$want" ] || fail "--reset-counter $*: exit $rc, wanted $want"
  [ -s "$work/err" ] || fail "--reset-counter $*: no message"
}
expect 3 "$state" "$a" 5
expect 3 "$work/missing.replay" "$b"
expect 2 "$state" "$b" -3
expect 2 "$state" "$b" 9223372036854775808
expect 2 "$state"
expect 3 "$state" "$work/a.key"
[ "$(cat "$state")" = "$(printf 'flock-replay 1\n%s 7' "$b")" ] || fail "a refused reset changed the file"
# the follower: a counter beyond INT64_MAX stops it (exit 3, a bad input file) and the file is left alone
printf 'flock-replay 1\n%s 9223372036854775808\n' "$b" >"$state"
cp "$state" "$work/before"
set +e
"$follower" --id 1 --leader 0 --controller pursuit --lcm-url memq:// --max-runtime-s 1 \
  --trust "$work/b.pub" --replay-state "$state" 2>"$work/err"
rc=$?
set -e
[ "$rc" = 3 ] || fail "follower with a counter beyond INT64_MAX: exit $rc, wanted 3"
grep -q "f1.replay:2:" "$work/err" || fail "no line naming the file and line: $(cat "$work/err")"
cmp -s "$state" "$work/before" || fail "the follower changed a refused state file"
# INT64_MAX itself is a valid (locked) counter
printf 'flock-replay 1\n%s 9223372036854775807\n' "$b" >"$state"
"$follower" --id 1 --leader 0 --controller pursuit --lcm-url memq:// --max-runtime-s 0.3 \
  --trust "$work/b.pub" --replay-state "$state" 2>/dev/null || fail "follower refused INT64_MAX"
echo "keygen_reset: ok"
