#!/usr/bin/python3
"""Figures of one flock-bench run, from the CSV/JSON that `flock-bench analyze` writes.

usage: flock-bench-plot.py DIR      (DIR holds timeseries.csv, events.csv, metrics.json)
writes DIR/trajectories.png, DIR/flocking.png, DIR/sensing.png
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load_columns(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    cols = {}
    for key in rows[0].keys() if rows else []:
        vals = []
        for r in rows:
            v = r[key]
            try:
                vals.append(float(v) if v not in ("", "null") else math.nan)
            except ValueError:
                vals.append(math.nan)
        cols[key] = vals
    return cols


def main():
    if len(sys.argv) != 2:
        sys.stderr.write(__doc__)
        return 1
    d = sys.argv[1]
    c = load_columns(os.path.join(d, "timeseries.csv"))
    with open(os.path.join(d, "metrics.json")) as f:
        m = json.load(f)
    events = []
    with open(os.path.join(d, "events.csv"), newline="") as f:
        for r in csv.DictReader(f):
            events.append(r)
    t = c["t_s"]
    ids = sorted({int(k.split("_")[-1]) for k in c if k.startswith("x_m_")})
    fids = [f["id"] for f in m["followers"]]
    leader = [i for i in ids if i not in fids][0]
    name = {i: ("leader" if i == leader else "follower %d" % i) for i in ids}
    title = "seed %s, %s controller" % (m["seed"], m["controller"])
    if m["faults"]:
        title += ", faults: " + m["faults"].replace(";", ", ")

    # Trajectories.
    fig, ax = plt.subplots(figsize=(8, 8))
    ax.plot(c["target_x_m"], c["target_y_m"], color="k", lw=2, label="target")
    ax.plot(c["target_x_m"][0], c["target_y_m"][0], "ko", ms=8)
    ax.plot(c["target_x_m"][-1], c["target_y_m"][-1], "ks", ms=8)
    for i in ids:
        x, y = c["x_m_%d" % i], c["y_m_%d" % i]
        (line,) = ax.plot(x, y, lw=1.2, label=name[i])
        ax.plot(x[0], y[0], "o", color=line.get_color(), ms=7)
        ax.plot(x[-1], y[-1], "s", color=line.get_color(), ms=7)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_title("Trajectories (o start, square end)\n" + title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "trajectories.png"), dpi=110)
    plt.close(fig)

    # Flocking: d, z3, g per follower.
    fig, axs = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    for f in m["followers"]:
        i = f["id"]
        rec = f["recovery_s"]
        lab = name[i] + (" (recovered at %.0f s)" % rec if rec is not None else " (not recovered)")
        axs[0].plot(t, c["d_m_%d" % i], label=lab)
        axs[1].plot(t, c["z3_deg_%d" % i], label=name[i])
        axs[2].plot(t, c["g_m_%d" % i], label=name[i])
        if rec is not None:
            for a in axs:
                a.axvline(rec, ls=":", lw=0.8, color=a.lines[-1].get_color())
    axs[2].axhline(m["recover_g_m"], ls="--", color="gray", lw=0.8, label="recovery threshold")
    axs[0].set_ylabel("d [m]")
    axs[1].set_ylabel("z3 heading diff [deg]")
    axs[2].set_ylabel("g(z) [m]")
    axs[2].set_xlabel("time [s]")
    for e in events:
        k = int(e["kind"])
        if k in (5, 7):  # silent start, process killed
            for a in axs:
                a.axvline(float(e["t_s"]), color="red", lw=0.6, alpha=0.5)
        if k in (6, 8):  # silent end, restarted
            for a in axs:
                a.axvline(float(e["t_s"]), color="green", lw=0.6, alpha=0.5)
    for a in axs:
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right", fontsize=8)
    axs[0].set_title("Flocking (dotted: recovery; red/green: fault starts/ends)\n" + title, fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "flocking.png"), dpi=110)
    plt.close(fig)

    # Sensing: azimuth, range, covariance trace.
    fig, axs = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    for i in ids:
        axs[0].plot(t, c["az_deg_%d" % i], label=name[i])
        axs[1].plot(t, c["range_m_%d" % i], label=name[i])
    for lim in (-152, 32):
        axs[0].axhline(lim, ls="--", color="gray", lw=0.8)
    axs[0].set_ylabel("azimuth [deg]")
    axs[1].set_ylabel("range to target [m]")
    fused = [v if math.isfinite(v) else math.nan for v in c["fused_trace_m2"]]
    lead = [v if math.isfinite(v) else math.nan for v in c["leader_trace_m2"]]
    axs[2].plot(t, lead, label="leader alone (mean %.0f m^2)" % (m["leader_trace_mean_m2"] or math.nan))
    axs[2].plot(t, fused, label="fused (mean %.0f m^2)" % (m["fused_trace_mean_m2"] or math.nan))
    axs[2].set_ylabel("trace of GEC [m^2]")
    axs[2].set_xlabel("time [s]")
    for a in axs:
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right", fontsize=8)
    axs[0].set_title("Sensing (dashed: field of regard)\n" + title, fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "sensing.png"), dpi=110)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
