#!/usr/bin/python3
"""Where the time outside the annulus goes (docs/RESULTS.md, "Horizon and leader model").

usage: annulus_entry.py OUTDIR N [CONTROLLER]   (run_seeds.sh's OUTDIR, seeds 1..N, table)

Per follower: the start range, the first time in the annulus (a_m..b_m of the run, read from
metrics.json), the share of the run in the annulus overall, after that first entry, and over
t >= 60 s. The time before the first entry is what the start geometry costs.
"""
import csv
import json
import os
import statistics
import sys

if len(sys.argv) not in (3, 4):
    sys.exit("usage: annulus_entry.py OUTDIR N [CONTROLLER]")
d, n = sys.argv[1], int(sys.argv[2])
c = sys.argv[3] if len(sys.argv) > 3 else "table"
first, after, late, share, start = [], [], [], [], []
for s in range(1, n + 1):
    rd = os.path.join(d, "%s-%d" % (c, s))
    m = json.load(open(os.path.join(rd, "metrics.json")))
    rows = list(csv.DictReader(open(os.path.join(rd, "timeseries.csv"))))
    for f in m["followers"]:
        i = f["id"]
        pts = [(float(r["t_s"]), float(r["rho_m_%d" % i])) for r in rows if r["rho_m_%d" % i] not in ("", "null")]
        inn = [(t, m["a_m"] <= rho <= m["b_m"]) for t, rho in pts]
        start.append(pts[0][1])
        t0 = next((t for t, x in inn if x), None)
        share.append(sum(x for _, x in inn) / len(inn))
        if t0 is None: continue
        first.append(t0)
        a = [x for t, x in inn if t >= t0]; after.append(sum(a) / len(a))
        l = [x for t, x in inn if t >= 60]; late.append(sum(l) / len(l))
print("%s %s: start range median %.0f m; first in annulus: median %.0f s (mean share of the run before it %.0f%%); in annulus: whole run %.0f%%, after first entry %.0f%%, t>=60 s %.0f%%" % (
    d, c, statistics.median(start), statistics.median(first), 100 * statistics.fmean(first) / m["duration_s"], 100 * statistics.fmean(share),
    100 * statistics.fmean(after), 100 * statistics.fmean(late)))
