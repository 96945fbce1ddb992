#!/bin/sh
# End-to-end: flock-bench in lock-step with two flock-follower processes over
# udpm:// inside a private network namespace (flock-bench makes it; ?ttl=0 too),
# every fault the bench can inject, the LCM log read back by `flock-bench analyze`
# and the metrics checked; then the same seed again (the logs' metrics must be
# identical: lock-step is deterministic) and a baseline run.
# usage: e2e_bench.sh FLOCK_BENCH TABLE WORKDIR
set -eu
bench=$1
table=$2
work=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
mkdir -p "$work"
faults="--fault loss:0.4@10-40 --fault delay:4@40-50 --fault silent@50-64 --fault kill:1@66-76
        --fault garbage:3@78-88 --fault implausible@88-100"
# shellcheck disable=SC2086
"$bench" run -t "$table" -s 3 -d 150 $faults -o "$work/a.lcmlog" --follower-log-dir "$work" \
  --analyze "$work/a" >"$work/a.txt"
cat "$work/a.txt"
# shellcheck disable=SC2086
"$bench" run -t "$table" -s 3 -d 150 $faults -o "$work/b.lcmlog" --analyze "$work/b" --no-plot >"$work/b.txt"
"$bench" run -t "$table" -s 4 -d 90 -c pursuit -o "$work/p.lcmlog" --analyze "$work/p" --no-plot >"$work/p.txt"
cat "$work/p.txt"
# The analysis needs nothing but the log: analyze it again separately.
"$bench" analyze "$work/a.lcmlog" -o "$work/a2" --no-plot >/dev/null
/usr/bin/python3 "$here/check_e2e.py" "$work"
