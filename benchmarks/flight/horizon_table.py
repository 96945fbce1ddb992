#!/usr/bin/python3
"""Prints the horizon study's table and draws its trade-off (benchmarks/flight/horizon_study.sh).

usage: horizon_table.py OUTDIR FIGURE

OUTDIR/rows.txt: "MODEL K=<k>|avg TABLE SOLVE_S" per policy; OUTDIR/flight-MODEL-K.json:
aggregate.py --json of its 20-seed flight. The pursuit baseline does not use the policy,
so its figures are the same on every row (printed once, from the first).
"""
import json
import math
import os
import sys

if len(sys.argv) != 3:
    sys.exit("usage: horizon_table.py OUTDIR FIGURE")
out, fig = sys.argv[1], sys.argv[2]
rows = []
with open(os.path.join(out, "rows.txt")) as f:
    for line in f:
        m, k, table, t = line.split()
        with open(os.path.join(out, "flight-%s-%s.json" % (m, k))) as j:
            r = json.load(j)
        rows.append((m, k, float(t), r["table"], r["pursuit"]))
if not rows:
    sys.exit("horizon_table.py: no rows in %s/rows.txt" % out)


def sec(v):
    return "never" if v is None or not math.isfinite(v) else "%.0f" % v


hdr = ("policy", "solve s", "med rec s", "p90 rec s", "g after m", "g t>=60 m", "annulus", "fused m2", "vs pursuit")
print("%-18s %8s %10s %10s %10s %10s %8s %9s %10s" % hdr)


def line(name, t, r, p):
    gain = "%.0f %%" % (100 * (1 - r["mean_after"] / p["mean_after"])) if p else ""
    print("%-18s %8s %10s %10s %10.2f %10.2f %7.0f%% %9.1f %10s"
          % (name, t, sec(r["median_recovery"]), sec(r["rec_p90"]), r["mean_after"], r["mean_late"],
             100 * r["annulus"], r["fused"], gain))


for m, k, t, r, p in rows:
    line("%s %s" % (m, k.replace("K=", "K = ") if k != "avg" else "average-cost"), "%.0f" % t, r, p)
line("pursuit", "-", rows[0][4], None)

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

fig_, ax = plt.subplots(1, 3, figsize=(14, 4))
styles = {"uniform": ("tab:blue", "o"), "pooled": ("tab:orange", "s"), "rows": ("tab:green", "^")}
for model, (colour, marker) in styles.items():
    fin = [(int(k[2:]), r) for m, k, t, r, p in rows if m == model and k != "avg"]
    if not fin:
        continue
    ks = [k for k, _ in fin]
    ax[0].plot(ks, [r["median_recovery"] if r["median_recovery"] is not None else float("nan") for _, r in fin],
               marker=marker, color=colour, label="%s leader" % model)
    ax[1].plot(ks, [r["mean_after"] for _, r in fin], marker=marker, color=colour, label="%s: after recovery" % model)
    ax[1].plot(ks, [r["mean_late"] for _, r in fin], marker=marker, color=colour, ls="--", mfc="none",
               label="%s: t >= 60 s" % model)
    ax[2].plot(ks, [100 * r["annulus"] for _, r in fin], marker=marker, color=colour, label="%s leader" % model)
    for m, k, t, r, p in rows:
        if m == model and k == "avg":
            ax[0].axhline(r["median_recovery"] or float("nan"), color=colour, ls=":", label="%s: average-cost" % model)
            ax[1].axhline(r["mean_after"], color=colour, ls=":", label="%s: average-cost" % model)
            ax[2].axhline(100 * r["annulus"], color=colour, ls=":", label="%s: average-cost" % model)
p = rows[0][4]
ax[0].axhline(p["median_recovery"] or float("nan"), color="grey", ls="-.", label="pursuit")
ax[1].axhline(p["mean_after"], color="grey", ls="-.", label="pursuit: after recovery")
ax[2].axhline(100 * p["annulus"], color="grey", ls="-.", label="pursuit")
ax[2].axhline(60, color="red", lw=0.8, label="target 60 %")
ax[2].set_xlabel("horizon K (stages of 2 s)")
ax[2].set_ylabel("time in the annulus, %")
ax[0].axhline(30, color="red", lw=0.8, label="target 30 s")
ax[1].axhline(3.3, color="red", lw=0.8, label="target 3.3 m")
ax[0].set_xlabel("horizon K (stages of 2 s)")
ax[0].set_ylabel("median recovery, s")
ax[1].set_xlabel("horizon K (stages of 2 s)")
ax[1].set_ylabel("mean g, m")
for a in ax:
    a.grid(alpha=0.3)
    a.legend(fontsize=7)
fig_.suptitle("Horizon and leader model: paper grid, Np = 200, 20 seeds x 2 followers")
fig_.tight_layout()
fig_.savefig(fig, dpi=100)
print("figure: %s" % fig)
