#!/usr/bin/python3
"""Aggregates run_seeds.sh results. usage: aggregate.py [--summary] [--json FILE] OUTDIR N TABLE

Figures (over all followers of all seeds; a follower that never recovers counts as
not recovered, with recovery time = +inf in the median):
  median recovery time           target <= 45 s (table controller)
  mean fused covariance trace    target >= 60% below the leader's alone (table runs)
  mean g(z) after recovery       target: table >= 25% below the baseline's
Also, as a check that does not depend on each follower's own recovery time:
  mean g(z) over t >= 60 s (the last two minutes) for both controllers.
Exit status 3 when a target is missed.

--summary: only a small side-by-side table of the same figures for the two controllers
(median recovery, mean g after recovery, time in the annulus, fused covariance trace),
no targets; exit status 0 (scripts/demo.sh shows it).
--json FILE: also write the figures of both controllers to FILE (benchmarks/flight/jsbsim_study.sh).
"""
import csv
import json
import math
import os
import statistics
import sys

args = sys.argv[1:]
summary = bool(args) and args[0] == "--summary"
if summary:
    args = args[1:]
json_out = None
if len(args) >= 2 and args[0] == "--json":
    json_out, args = args[1], args[2:]
if len(args) != 3:
    sys.exit("usage: aggregate.py [--summary] [--json FILE] OUTDIR N TABLE")
out, n, table = args[0], int(args[1]), args[2]


def load(c, s):
    d = os.path.join(out, "%s-%d" % (c, s))
    with open(os.path.join(d, "metrics.json")) as f:
        m = json.load(f)
    late = {}
    with open(os.path.join(d, "timeseries.csv"), newline="") as f:
        for row in csv.DictReader(f):
            if float(row["t_s"]) < 60.0:
                continue
            for fl in m["followers"]:
                v = row["g_m_%d" % fl["id"]]
                if v not in ("", "null"):
                    late.setdefault(fl["id"], []).append(float(v))
    return m, late


res = {}
for c in ("table", "pursuit"):
    rec, after, late, fused, leader, annulus, never = [], [], [], [], [], [], 0
    for s in range(1, n + 1):
        m, lt = load(c, s)
        meta = m
        fused.append(m["fused_trace_mean_m2"])
        leader.append(m["leader_trace_mean_m2"])
        for f in m["followers"]:
            annulus.append(f["annulus_share"])
            if f["recovery_s"] is None:
                never += 1
                rec.append(math.inf)
            else:
                rec.append(f["recovery_s"])
                after.append(f["mean_g_after_recovery_m"])
            late.append(statistics.fmean(lt[f["id"]]))
    res[c] = dict(
        median_recovery=statistics.median(rec),
        never=never,
        followers=len(rec),
        mean_after=statistics.fmean(after) if after else math.nan,
        mean_late=statistics.fmean(late),
        fused=statistics.fmean(fused),
        leader=statistics.fmean(leader),
        annulus=statistics.fmean(annulus),
        rec_p90=sorted(rec)[int(0.9 * (len(rec) - 1))],
        meta=meta,
    )

t, p = res["table"], res["pursuit"]
if json_out:
    with open(json_out, "w") as f:
        json.dump({c: {k: (v if not (isinstance(v, float) and math.isinf(v)) else None)
                       for k, v in r.items() if k != "meta"} for c, r in res.items()}, f, indent=1)


def print_summary():
    def recovery(r):
        txt = "%.0f s" % r["median_recovery"] if math.isfinite(r["median_recovery"]) else "never"
        return txt + (" (%d never)" % r["never"] if r["never"] else "")

    m = t["meta"]
    rows = [
        ("median recovery time (g < %g m for %g s)" % (m["recover_g_m"], m["recover_hold_s"]),
         recovery(t), recovery(p)),
        ("mean g(z) after recovery", "%.2f m" % t["mean_after"], "%.2f m" % p["mean_after"]),
        ("time in the annulus (%g..%g m)" % (m["a_m"], m["b_m"]),
         "%.0f %%" % (100 * t["annulus"]), "%.0f %%" % (100 * p["annulus"])),
        ("mean fused covariance trace", "%.1f m^2" % t["fused"], "%.1f m^2" % p["fused"]),
    ]
    print("%d seeds x %d followers, %g s each, the same seeds for both controllers"
          % (n, t["followers"] // n, m["duration_s"]))
    print("%-42s %14s %14s" % ("", "policy table", "baseline"))
    for name, a, b in rows:
        print("%-42s %14s %14s" % (name, a, b))
    print("%-42s %14s" % ("  (the leader alone)", "%.1f m^2" % t["leader"]))


if summary:
    print_summary()
    sys.exit(0)

print("== flock benchmark: %d seeds x 2 followers, 180 s, table %s ==" % (n, table))
for c, r in (("table", t), ("pursuit", p)):
    print("%-8s median recovery %.0f s (90th pct %s s, %d of %d never), mean g after recovery %.2f m, "
          "mean g t>=60s %.2f m, in annulus %.0f%%, fused trace %.1f vs leader %.1f m^2 (%.0f%% lower)"
          % (c, r["median_recovery"], "%.0f" % r["rec_p90"] if math.isfinite(r["rec_p90"]) else "inf",
             r["never"], r["followers"], r["mean_after"], r["mean_late"], 100 * r["annulus"], r["fused"],
             r["leader"], 100 * (1 - r["fused"] / r["leader"])))
red = 1 - t["fused"] / t["leader"]
gain = 1 - t["mean_after"] / p["mean_after"]
gain_late = 1 - t["mean_late"] / p["mean_late"]
ok1 = t["median_recovery"] <= 45.0
ok2 = red >= 0.60
ok3 = gain >= 0.25
print("target 1: median recovery (table) %.0f s <= 45 s: %s" % (t["median_recovery"], "PASS" if ok1 else "FAIL"))
print("target 2: fused trace %.0f%% below the leader's >= 60%%: %s" % (100 * red, "PASS" if ok2 else "FAIL"))
print("target 3: table mean g after recovery %.0f%% below the baseline's >= 25%%: %s" % (100 * gain, "PASS" if ok3 else "FAIL"))
print("check:    table mean g over t >= 60 s %.0f%% below the baseline's" % (100 * gain_late))
sys.exit(0 if (ok1 and ok2 and ok3) else 3)
