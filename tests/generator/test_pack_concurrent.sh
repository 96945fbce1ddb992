#!/bin/sh
# Concurrent writers of one output (flock/atomic_file.h): several `flockgen pack` of one policy
# to one path at once all succeed, the path holds a complete, valid table (equal to a table
# packed alone), no temporary file is left, and the table has the mode a plainly created file
# would get (0666 less the umask).
# Usage: test_pack_concurrent.sh FLOCKGEN WORK_DIR
set -u
gen=$1
dir=$2
rm -rf "$dir" && mkdir -p "$dir" || exit 1
fail() { echo "FAIL: $*"; exit 1; }

"$gen" --preset tiny -q --no-table -o "$dir/policy.h5" || fail "solve failed"
"$gen" pack -q "$dir/policy.h5" -o "$dir/alone.flkt" || fail "pack alone failed"
umask 027
writers=8
for round in 1 2 3 4 5; do
  pids=""
  i=0
  while [ $i -lt $writers ]; do
    "$gen" pack -q "$dir/policy.h5" -o "$dir/out.flkt" 2>"$dir/err.$i" &
    pids="$pids $!"
    i=$((i + 1))
  done
  i=0
  for p in $pids; do
    wait "$p" || fail "round $round: pack $i of $writers concurrent ones failed: $(cat "$dir/err.$i")"
    i=$((i + 1))
  done
  cmp -s "$dir/alone.flkt" "$dir/out.flkt" || fail "round $round: the table differs from one packed alone"
  left=$(ls -A "$dir" | grep '\.tmp' || true)
  [ -z "$left" ] || fail "round $round: temporary files left: $left"
done
mode=$(stat -c %a "$dir/out.flkt")
[ "$mode" = 640 ] || fail "table mode $mode, want 640 (0666 less umask 027)"
echo "test_pack_concurrent: ok ($writers writers x 5 rounds)"
