#!/usr/bin/python3
"""The turbulence study's table, targets and figure (benchmarks/flight/turbulence_study.sh).

usage: turbulence_table.py [--plot PNG] NAME=DIR [NAME=DIR...]
Each DIR holds a variant's ROW.json files (aggregate.py --json); the first variant is the one the
targets are checked on unless --targets NAME names another. Prints per row and variant: median
recovery, mean g after recovery, time in the annulus, fused covariance trace, never-recovered
count, table against pursuit on the same seeds; then the issue's targets, met or missed."""
import json
import math
import os
import sys

ROWS = ["calm", "wind", "light", "light+w", "moderate", "moderate+w", "severe", "severe+w", "indep+w"]
CALM_BEFORE = (1.76, 0.74, 28.0)   # today's default policy in calm air: g, annulus share, recovery


def load(d, row):
    p = os.path.join(d, row + ".json")
    if not os.path.exists(p):
        return None
    with open(p) as f:
        return json.load(f)


def fmt_rec(v):
    return "never" if v is None else "%.0f s" % v


def print_rows(variants):
    print("%-10s %-9s %5s %7s %7s %8s %8s %6s %5s %5s %7s %6s" % ("row", "variant", "seeds", "rec tab", "rec pur",
          "g tab", "g pur", "g red", "ann t", "ann p", "fused", "never"))
    for row in ROWS:
        for name, d in variants:
            r = load(d, row)
            if r is None:
                continue
            t, p = r["table"], r["pursuit"]
            print("%-10s %-9s %5d %7s %7s %6.2f m %6.2f m %5.0f%% %4.0f%% %4.0f%% %5.1f %3d/%d" % (
                row, name, t["followers"] // 2, fmt_rec(t["median_recovery"]), fmt_rec(p["median_recovery"]), t["mean_after"],
                p["mean_after"], 100 * (1 - t["mean_after"] / p["mean_after"]), 100 * t["annulus"],
                100 * p["annulus"], t["fused"], t["never"], t["followers"]))


def targets(name, d):
    """The issue's targets on variant d: [(text, met)]."""
    out = []
    mw, ind, light, calm = (load(d, r) for r in ("moderate+w", "indep+w", "light", "calm"))
    if mw:
        t, p = mw["table"], mw["pursuit"]
        red = 1 - t["mean_after"] / p["mean_after"]
        rec = t["median_recovery"]
        out += [("wind + moderate, field: mean g after recovery %.2f m <= 5 m" % t["mean_after"], t["mean_after"] <= 5.0),
                ("wind + moderate, field: %.0f %% below pursuit's >= 45 %%" % (100 * red), red >= 0.45),
                ("wind + moderate, field: %.0f %% in the annulus >= 55 %%" % (100 * t["annulus"]), t["annulus"] >= 0.55),
                ("wind + moderate, field: median recovery %s <= 35 s" % fmt_rec(rec), rec is not None and rec <= 35.0),
                ("wind + moderate, field: never recovered %d = 0" % t["never"], t["never"] == 0)]
    if ind:
        t, p = ind["table"], ind["pursuit"]
        red = 1 - t["mean_after"] / p["mean_after"]
        out += [("wind + moderate, independent: %.0f %% below pursuit's >= 35 %%" % (100 * red), red >= 0.35),
                ("wind + moderate, independent: %.0f %% in the annulus >= 45 %%" % (100 * t["annulus"]),
                 t["annulus"] >= 0.45)]
    if light and calm:
        a, b = light["table"]["mean_after"], calm["table"]["mean_after"]
        out.append(("light: mean g after recovery %.2f m within 25 %% of calm's %.2f m (%+.0f %%)" % (a, b, 100 * (a / b - 1)),
                    a <= 1.25 * b))
    if calm:
        t = calm["table"]
        g, ann, rec = CALM_BEFORE
        out += [("calm: g %.2f m no worse than %.2f m by > 3 %%" % (t["mean_after"], g), t["mean_after"] <= 1.03 * g),
                ("calm: annulus %.0f %% no worse than %.0f %% by > 3 %%" % (100 * t["annulus"], 100 * ann),
                 t["annulus"] >= 0.97 * ann),
                ("calm: recovery %s no worse than %.0f s by > 3 %%" % (fmt_rec(t["median_recovery"]), rec),
                 t["median_recovery"] is not None and t["median_recovery"] <= 1.03 * rec)]
    print("targets on variant %s:" % name)
    for text, ok in out:
        print("  %-72s %s" % (text, "met" if ok else "MISSED"))
    return out


def plot(path, variants):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    levels = ["calm", "light", "moderate", "severe"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, suffix, title in ((axes[0], "", "no wind"), (axes[1], "+w", "5 m/s wind from 270 deg")):
        rows = [("calm" if lv == "calm" and not suffix else "wind" if lv == "calm" else lv + suffix) for lv in levels]
        for k, (name, d) in enumerate(variants):
            vals = [load(d, r) for r in rows]
            xs = [i for i, v in enumerate(vals) if v]
            ax.plot(xs, [vals[i]["table"]["mean_after"] for i in xs], "o-", label="table, %s" % name)
            ax.plot(xs, [vals[i]["pursuit"]["mean_after"] for i in xs], "s--", label="pursuit, %s" % name)
        if suffix:
            for name, d in variants:
                r = load(d, "indep+w")
                if r:
                    ax.plot([2.15], [r["table"]["mean_after"]], "v", label="table, %s, independent streams" % name)
                    ax.plot([2.15], [r["pursuit"]["mean_after"]], "^", label="pursuit, %s, independent streams" % name)
        ax.set_xticks(range(len(levels)))
        ax.set_xticklabels(levels)
        ax.set_title("JSBSim, gust field, %s" % title)
        ax.set_xlabel("turbulence (MIL-F-8785C)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("mean g after recovery, m")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print("wrote %s" % path)


def main(argv):
    png, target_name = None, None
    while argv and argv[0].startswith("--"):
        if argv[0] == "--plot":
            png, argv = argv[1], argv[2:]
        elif argv[0] == "--targets":
            target_name, argv = argv[1], argv[2:]
        else:
            sys.exit("turbulence_table.py: unknown option %s" % argv[0])
    variants = [tuple(a.split("=", 1)) for a in argv]
    if not variants or any(len(v) != 2 for v in variants):
        sys.exit("usage: turbulence_table.py [--plot PNG] [--targets NAME] NAME=DIR [NAME=DIR...]")
    print_rows(variants)
    name, d = next(((n, d) for n, d in variants if n == target_name), variants[0])
    res = targets(name, d)
    if png:
        plot(png, variants)
    return 0 if all(ok for _, ok in res) else 3


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
