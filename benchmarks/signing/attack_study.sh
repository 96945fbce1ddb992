#!/bin/sh
# The attack study of docs/RESULTS.md ("Signed state"): seeds 1..N of the paper's 3-minute
# scenario, each flown four times in lock-step: signed (--sign) without attacks, signed under
# spoof@40-70, replay@70-100, tamper@100-130 and unsigned@130-160, and the same two without
# --sign (the unsigned flock gets the unsigned forgeries of 40-160 s). Prints per seed the
# followers' mean g(z) over the attack window 40-160 s, the seed-to-seed spread, and whether
# the followers' refusal counters equal the attack messages sent.
# usage: benchmarks/signing/attack_study.sh FLOCK_BENCH TABLE N OUTDIR
set -eu
bench=$1
table=$2
n=$3
out=$4
mkdir -p "$out"
attacks="--fault spoof@40-70 --fault replay@70-100 --fault tamper@100-130 --fault unsigned@130-160"
s=1
while [ "$s" -le "$n" ]; do
  for case in signed attacked open open_attacked; do
    case $case in
      signed) args="--sign" ;;
      attacked) args="--sign $attacks" ;;
      open) args="" ;;
      open_attacked) args="--fault unsigned@40-160" ;;
    esac
    # shellcheck disable=SC2086
    "$bench" run -t "$table" -s "$s" $args -o "$out/$case-$s.lcmlog" --analyze "$out/$case-$s" --no-plot \
      --follower-log-dir "$out" >/dev/null 2>&1
  done
  s=$((s + 1))
done
python3 - "$out" "$n" <<'PY'
import csv, json, os, statistics, sys
out, n = sys.argv[1], int(sys.argv[2])
REASON = {"spoof": 1, "replay": 3, "tamper": 2, "unsigned": 5}
def window_g(name):
    with open(os.path.join(out, name, "timeseries.csv")) as f:
        rows = [r for r in csv.DictReader(f) if 40 <= float(r["t_s"]) < 160]
    gs = [float(r[k]) for r in rows for k in r if k.startswith("g_m_") and r[k] not in ("", "null")]
    return sum(gs) / len(gs)
def counters_match(name):
    m = json.load(open(os.path.join(out, name, "metrics.json")))
    want = [0] * 6
    for k, c in m.get("attacks", {}).items():
        want[REASON[k]] += c
    return all(f["auth"]["rejected_by_reason"] == want for f in m["followers"]), sum(want)
print("seed  signed  +attacks  diff   | unsigned  +forgeries  diff   | refused = sent")
rows = []
for s in range(1, n + 1):
    a, b = window_g("signed-%d" % s), window_g("attacked-%d" % s)
    c, d = window_g("open-%d" % s), window_g("open_attacked-%d" % s)
    ok, sent = counters_match("attacked-%d" % s)
    rows.append((a, b, c, d))
    print("%4d  %6.2f  %8.2f  %+5.2f  | %8.2f  %10.2f  %+6.2f | %s (%d messages)" % (s, a, b, b - a, c, d, d - c, "yes" if ok else "NO", sent))
sig = [r[0] for r in rows]
print("mean g over 40-160 s, seeds 1..%d: signed %.2f m (seed-to-seed sd %.2f m); largest |diff| under attack, signed: %.2f m; unsigned flock under forgeries: %.2f m"
      % (n, statistics.mean(sig), statistics.stdev(sig) if n > 1 else 0.0,
         max(abs(r[1] - r[0]) for r in rows), max(abs(r[3] - r[2]) for r in rows)))
PY
