#!/bin/sh
# End-to-end: flock-bench in lock-step with two flock-follower processes over
# udpm:// inside a private network namespace (flock-bench makes it; ?ttl=0 too),
# every fault the bench can inject, the LCM log read back by `flock-bench analyze`
# and the metrics checked; replayed with lcm-logplayer and re-recorded with lcm-logger;
# then the same seed again (the logs' metrics must be
# identical: lock-step is deterministic) and a baseline run.
# usage: e2e_bench.sh FLOCK_BENCH TABLE WORKDIR
set -eu
bench=$1
table=$2
work=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
mkdir -p "$work"
ns="$(cd "$(dirname "$0")/../../scripts" && pwd)/netns.sh"  # a private network namespace, LCM multicast on its loopback
# A roll file that cannot be read is a bad input (exit 3, one line), before anything flies.
rc=0
"$bench" run -t "$table" -r "$work/missing-roll.h5" -d 4 -o "$work/none.lcmlog" 2>"$work/roll.err" || rc=$?
[ "$rc" = 3 ] && [ "$(wc -l <"$work/roll.err")" = 1 ] && grep -q "missing-roll.h5" "$work/roll.err" ||
  { echo "FAILED: a missing roll file: exit $rc: $(cat "$work/roll.err")" >&2; exit 1; }
# --hold-steps: a 'held after step K' line for every step but the last, each held until a line
# comes on stdin; at the end of input the run goes on unheld; --realtime has none (exit 2, one line).
held=$(yes '' | "$bench" run -t "$table" -d 10 --hold-steps -o "$work/held.lcmlog" | grep -c '^flock-bench: held after step') || true
[ "$held" = 5 ] || { echo "FAILED: --hold-steps over 5 steps held $held times" >&2; exit 1; }
held=$("$bench" run -t "$table" -d 10 --hold-steps -o "$work/held.lcmlog" </dev/null | grep -c '^flock-bench: held after step') || true
[ "$held" = 1 ] || { echo "FAILED: --hold-steps without input held $held times (once, then no more)" >&2; exit 1; }
rc=0
"$bench" run -t "$table" -d 10 --hold-steps --realtime -o "$work/held.lcmlog" 2>"$work/held.err" </dev/null || rc=$?
[ "$rc" = 2 ] && [ "$(wc -l <"$work/held.err")" = 1 ] ||
  { echo "FAILED: --hold-steps --realtime: exit $rc: $(cat "$work/held.err")" >&2; exit 1; }
# Lock-step margin: a follower may be descheduled for 10 s of wall clock on one tick before its
# command counts as missed (the bench's 2 s default is for hardware), so that a busy machine does not change the flight.
wait="--cmd-timeout-s 10"
faults="--fault loss:0.4@10-40 --fault delay:4@40-50 --fault silent@50-64 --fault kill:1@66-76
        --fault garbage:3@78-88 --fault implausible@88-100"
# shellcheck disable=SC2086
"$bench" run $wait -t "$table" -s 3 -d 150 $faults -o "$work/a.lcmlog" --follower-log-dir "$work" \
  --analyze "$work/a" >"$work/a.txt"
cat "$work/a.txt"
# shellcheck disable=SC2086
"$bench" run $wait -t "$table" -s 3 -d 150 $faults -o "$work/b.lcmlog" --analyze "$work/b" --no-plot >"$work/b.txt"
# shellcheck disable=SC2086
"$bench" run $wait -t "$table" -s 4 -d 90 -c pursuit -o "$work/p.lcmlog" --analyze "$work/p" --no-plot >"$work/p.txt"
cat "$work/p.txt"
# The analysis needs nothing but the log: analyze it again separately.
"$bench" analyze "$work/a.lcmlog" -o "$work/a2" --no-plot >/dev/null
# The log is a standard LCM log: lcm-logplayer replays it (in a private namespace of its
# own), lcm-logger records the replay, and `flock-bench analyze` reads the re-recorded log.
# The replay starts only once the logger is seen to record (a one-event probe log on
# channel PROBE, played until the logger's file grows). A lock-step run logs its ~1000 events
# in a few tens of milliseconds of wall time on an idle machine and in seconds, in bursts, on a
# busy one: the log is replayed from a copy whose events are 3 ms apart (about 3 s, at the rate
# the 1/100-speed replay of an idle run had), so that the datagrams are never a burst the
# logger's socket buffer must absorb, whatever the load was (at 1/100 speed a run of 2-11 s
# under load took 210-1100 s to replay; scaled to 3 s, its bursts lost 11 % of the events). The logger
# is stopped only once it has recorded an end probe (channel PROBE_END, played after the
# replay): what was sent before it has been received by then, however late the logger runs.
/usr/bin/python3 -c '
import struct, sys
log, pos, out, i = open(sys.argv[1], "rb").read(), 0, [], 0
while pos + 28 <= len(log):
    sync, num, _, clen, dlen = struct.unpack(">IqqII", log[pos:pos + 28])
    out.append(struct.pack(">IqqII", sync, num, i * 3000, clen, dlen) + log[pos + 28:pos + 28 + clen + dlen])
    pos, i = pos + 28 + clen + dlen, i + 1
open(sys.argv[2], "wb").write(b"".join(out))' "$work/a.lcmlog" "$work/a_even.lcmlog"
for ch in PROBE PROBE_END; do
  /usr/bin/python3 -c '
import struct, sys
ch, data = sys.argv[1].encode(), b"probe"
sys.stdout.buffer.write(struct.pack(">IqqII", 0xEDA1DA01, 0, 0, len(ch), len(data)) + ch + data)' "$ch" >"$work/$ch.lcmlog"
done
"$ns" sh -c '
  url="udpm://239.255.76.67:7667?ttl=0" &&
  lcm-logger -q --flush-interval=20 --lcm-url="$url&recv_buf_size=4194304" "$1/replay.lcmlog" & pid=$!
  i=0
  while [ ! -s "$1/replay.lcmlog" ] && [ $i -lt 100 ]; do
    lcm-logplayer --lcm-url="$url" "$1/PROBE.lcmlog" >/dev/null 2>&1; sleep 0.1; i=$((i + 1))
  done
  lcm-logplayer --lcm-url="$url" "$1/a_even.lcmlog" >/dev/null
  i=0
  while ! grep -qa PROBE_END "$1/replay.lcmlog" && [ $i -lt 300 ]; do
    lcm-logplayer --lcm-url="$url" "$1/PROBE_END.lcmlog" >/dev/null 2>&1; sleep 0.1; i=$((i + 1))
  done
  kill -INT $pid; wait $pid' sh "$work"
"$bench" analyze "$work/replay.lcmlog" -o "$work/replay" --no-plot >/dev/null
/usr/bin/python3 "$here/check_e2e.py" "$work"
