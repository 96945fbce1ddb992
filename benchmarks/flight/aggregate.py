#!/usr/bin/python3
"""Aggregates run_seeds.sh results. usage: aggregate.py [--summary] [--json FILE] OUTDIR N TABLE
       or: aggregate.py --flock [--json FILE] OUTDIR N NAME[=BASE]...   (slot_study.sh)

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
Both print the flock's pairwise horizontal separation too (every pair of followers, docs/bench.md).

--flock: one column per NAME, the runs OUTDIR/NAME-1 .. NAME-N (metrics.json of flock-bench
analyze): recovery, mean g after recovery, time in the own slot after recovery, the pairwise
separation figures, the fused covariance trace. NAME=BASE also checks NAME's targets against
BASE (docs/RESULTS.md, slots): separation >= 30 m for >= 95% of the time after recovery, and a
fused trace no worse than BASE's; exit status 3 when one is missed. The separation share counts
the pair-runs in which both followers recovered; fewer than half of them recovered fails the
first target (the share would describe too few runs).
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
flock_mode = bool(args) and args[0] == "--flock"
if flock_mode:
    args = args[1:]
json_out = None
if len(args) >= 2 and args[0] == "--json":
    json_out, args = args[1], args[2:]
if flock_mode and len(args) < 3:
    sys.exit("usage: aggregate.py --flock [--json FILE] OUTDIR N NAME[=BASE]...")
if not flock_mode and len(args) != 3:
    sys.exit("usage: aggregate.py [--summary] [--json FILE] OUTDIR N TABLE")
out, n, table = args[0], int(args[1]), args[2]


def separation(runs):
    """The pairwise figures over runs (lists of metrics.json dicts)."""
    pairs = [p for m in runs for p in m.get("pairs", [])]
    share = [p["share_30m_after_recovery"] for p in pairs if p["share_30m_after_recovery"] is not None]
    mins = [p["min_separation_m"] for p in pairs if p["min_separation_m"] is not None]
    return dict(
        pairs=len(pairs),
        sep_min=min(mins) if mins else math.nan,
        sep_min_median=statistics.median(mins) if mins else math.nan,
        below20=statistics.fmean(p["below_20m_s"] for p in pairs) if pairs else math.nan,
        below40=statistics.fmean(p["below_40m_s"] for p in pairs) if pairs else math.nan,
        share30=statistics.fmean(share) if share else math.nan,
        share30_worst=min(share) if share else math.nan,
        share30_pairs=len(share),
    )


def flock_study():
    cols, res = [], {}
    for spec in args[2:]:
        name, _, base = spec.partition("=")
        cols.append((name, base))
        runs = []
        for s in range(1, n + 1):
            with open(os.path.join(out, "%s-%d" % (name, s), "metrics.json")) as f:
                runs.append(json.load(f))
        fl = [f for m in runs for f in m["followers"]]
        rec = [f["recovery_s"] if f["recovery_s"] is not None else math.inf for f in fl]
        after = [f["mean_g_after_recovery_m"] for f in fl if f["mean_g_after_recovery_m"] is not None]
        slot = [f["slot_share_after_recovery"] for f in fl
                if "slot" in f and f["slot_share_after_recovery"] is not None]
        r = dict(followers=len(fl), median_recovery=statistics.median(rec),
                 never=sum(1 for v in rec if math.isinf(v)),
                 mean_after=statistics.fmean(after) if after else math.nan,
                 slot=statistics.fmean(slot) if slot else math.nan,
                 fused=statistics.fmean(m["fused_trace_mean_m2"] for m in runs),
                 leader=statistics.fmean(m["leader_trace_mean_m2"] for m in runs))
        r.update(separation(runs))
        res[name] = r

    def pct(v):
        return "-" if math.isnan(v) else "%.1f %%" % (100 * v)

    def fmt(v, f):
        return "-" if isinstance(v, float) and math.isnan(v) else f % v

    def recovery(r):
        t = "%.0f s" % r["median_recovery"] if math.isfinite(r["median_recovery"]) else "never"
        return t + (" (%d never)" % r["never"] if r["never"] else "")

    rows = [
        ("followers (all seeds)", lambda r: "%d" % r["followers"]),
        ("median recovery", recovery),
        ("mean g(z) after recovery", lambda r: fmt(r["mean_after"], "%.2f m")),
        ("time in own slot after recovery", lambda r: pct(r["slot"])),
        ("min pairwise separation (all runs)", lambda r: fmt(r["sep_min"], "%.1f m")),
        ("  median of the runs' minima", lambda r: fmt(r["sep_min_median"], "%.1f m")),
        ("time below 20 m (per pair, run)", lambda r: fmt(r["below20"], "%.1f s")),
        ("time below 40 m (per pair, run)", lambda r: fmt(r["below40"], "%.1f s")),
        ("separation >= 30 m after recovery", lambda r: pct(r["share30"])),
        ("  worst pair-run", lambda r: pct(r["share30_worst"])),
        ("  pair-runs with both recovered", lambda r: "%d of %d" % (r["share30_pairs"], r["pairs"])),
        ("mean fused covariance trace", lambda r: "%.1f m^2" % r["fused"]),
        ("  (the leader alone)", lambda r: "%.1f m^2" % r["leader"]),
    ]
    print("%d seeds, the same seeds for every column" % n)
    print("%-36s" % "" + "".join("%18s" % c for c, _ in cols))
    for label, f in rows:
        print("%-36s" % label + "".join("%18s" % f(res[c]) for c, _ in cols))
    ok = True
    for name, base in cols:
        if not base:
            continue
        r, b = res[name], res[base]
        t1 = r["share30"] >= 0.95 and 2 * r["share30_pairs"] >= r["pairs"]
        t2 = r["fused"] <= b["fused"]
        ok = ok and t1 and t2
        print("target %s: separation >= 30 m %.1f %% of the time after recovery (>= 95 %%, %d of %d pair-runs "
              "recovered): %s" % (name, 100 * r["share30"], r["share30_pairs"], r["pairs"], "PASS" if t1 else "FAIL"))
        print("target %s: fused trace %.1f m^2 vs %.1f m^2 with %s (no worse): %s"
              % (name, r["fused"], b["fused"], base, "PASS" if t2 else "FAIL"))
    if json_out:
        with open(json_out, "w") as f:
            json.dump({c: {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                           for k, v in r.items()} for c, r in res.items()}, f, indent=1)
    sys.exit(0 if ok else 3)


if flock_mode:
    flock_study()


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
    rec, after, late, fused, leader, annulus, never, runs = [], [], [], [], [], [], 0, []
    for s in range(1, n + 1):
        m, lt = load(c, s)
        meta = m
        runs.append(m)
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
    res[c].update(separation(runs))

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
    if t["pairs"]:
        print("%-42s %14s %14s" % ("min pairwise horizontal separation", "%.1f m" % t["sep_min"], "%.1f m" % p["sep_min"]))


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
for c, r in (("table", t), ("pursuit", p)):
    if r["pairs"]:
        print("%-8s pairwise separation: min %.1f m (median of runs %.1f m), below 20 m %.1f s and below 40 m %.1f s "
              "per pair and run, >= 30 m %.1f%% of the time after recovery"
              % (c, r["sep_min"], r["sep_min_median"], r["below20"], r["below40"], 100 * r["share30"]))
print("target 1: median recovery (table) %.0f s <= 45 s: %s" % (t["median_recovery"], "PASS" if ok1 else "FAIL"))
print("target 2: fused trace %.0f%% below the leader's >= 60%%: %s" % (100 * red, "PASS" if ok2 else "FAIL"))
print("target 3: table mean g after recovery %.0f%% below the baseline's >= 25%%: %s" % (100 * gain, "PASS" if ok3 else "FAIL"))
print("check:    table mean g over t >= 60 s %.0f%% below the baseline's" % (100 * gain_late))
sys.exit(0 if (ok1 and ok2 and ok3) else 3)
