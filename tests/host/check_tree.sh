#!/bin/sh
# scripts/check-tree.sh finds what it must and only that: on a scratch tree with a 121-line
# function and a 6-line block copied between two tools it fails with both places named; with
# a 120-line function, a 5-line copy and the long function allowed it passes; the project's
# own tree passes.
# usage: check_tree.sh SOURCE_DIR WORKDIR
set -eu
src=$1 work=$2
check="$src/scripts/check-tree.sh"
rm -rf "$work" && mkdir -p "$work/tree/tools/a" "$work/tree/tools/b" "$work/tree/scripts"
fail() { echo "FAIL: $*"; cat "$work/out"; exit 1; }

# body N: a C function of N lines in all
body() {
  echo "int long_one(int x)"; echo "{"
  i=0; while [ $i -lt $(($1 - 4)) ]; do echo "    x += $i;"; i=$((i + 1)); done
  echo "    return x;"; echo "}"
}
block() {  # six distinct code lines
  for k in 1 2 3 4 5 6; do echo "    total_$1 += weight[$k] * sample_$k(x);"; done
}
{ body 121; echo "int a(int x) {"; block a; echo "return 0; }"; } >"$work/tree/tools/a/a.c"
{ echo "int b(int x) {"; block a; echo "return 1; }"; } >"$work/tree/tools/b/b.c"
rc=0; "$check" "$work/tree" >"$work/out" 2>&1 || rc=$?
[ $rc = 1 ] || fail "bad tree: exit $rc, want 1"
grep -q "^tools/a/a.c:1: function long_one is 121 lines" "$work/out" || fail "long function not named"
grep -q "^tools/b/b.c:2: 6 lines duplicated from tools/a/a.c:" "$work/out" || fail "duplicate not named"

{ body 120; echo "int a(int x) {"; block a | head -n 5; echo "return 0; }"; } >"$work/tree/tools/a/a.c"
rc=0; "$check" "$work/tree" >"$work/out" 2>&1 || rc=$?
[ $rc = 0 ] || fail "120 lines and a 5-line copy: exit $rc, want 0"

{ body 130; } >"$work/tree/tools/a/a.c"
echo "length tools/a/a.c:long_one a flat table of the test" >"$work/tree/scripts/check-tree.allow"
rc=0; "$check" "$work/tree" >"$work/out" 2>&1 || rc=$?
[ $rc = 0 ] || fail "allowed long function: exit $rc, want 0"

rc=0; "$check" "$src" >"$work/out" 2>&1 || rc=$?
[ $rc = 0 ] || fail "the project's tree: exit $rc"
echo "check-tree: 4 cases as expected"
