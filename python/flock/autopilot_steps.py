#!/usr/bin/env python3
"""Step responses of the Zagi's autopilot (docs/jsbsim.md, "Step responses"): roll steps
0 -> 10 deg and 10 -> 20 deg (rise time 10-90 %, overshoot, settling time into +-5 % of the step),
and the altitude and airspeed deviation when the aircraft rolls into a 30 deg bank and holds it.
Still air, no turbulence, 18 m/s at 200 m.

    .venv/bin/python -m flock.autopilot_steps [--json out.json] [--png docs/jsbsim-steps.png]
"""
import argparse
import json
import math
import sys

from flock import cli
from flock import jsbsim as fj

SAMPLE_S = 0.05
SETTLE_S = 10.0      # hold the first setpoint this long before the step
GAINS = {}           # --gain NAME=VALUE overrides of ap/gain/NAME (tuning)


def _fly(ac, setpoint_deg, seconds, series):
    ac.set_roll_setpoint(math.radians(setpoint_deg))
    per = int(round(SAMPLE_S / fj.DT_S))
    for _ in range(int(round(seconds / SAMPLE_S))):
        ac.step(per)
        s = ac.state()
        series.append((s["t_s"], math.degrees(s["roll_rad"]), s["altitude_m"], s["airspeed_mps"], setpoint_deg))


def roll_step(r0_deg, r1_deg, after_s=6.0):
    """Metrics of one roll step (time from the step)."""
    ac = fj.Aircraft(altitude_m=200.0, airspeed_mps=18.0, roll_rad=math.radians(r0_deg), gains=GAINS)
    pre = []
    _fly(ac, r0_deg, SETTLE_S, pre)
    t0 = ac.t_s
    series = []
    _fly(ac, r1_deg, after_s, series)
    step = r1_deg - r0_deg
    t = [p[0] - t0 for p in series]
    y = [(p[1] - r0_deg) / step for p in series]   # normalized response
    rise10 = next(ti for ti, yi in zip(t, y) if yi >= 0.1)
    rise90 = next(ti for ti, yi in zip(t, y) if yi >= 0.9)
    settle = 0.0
    for ti, yi in zip(t, y):
        if abs(yi - 1.0) > 0.05:
            settle = ti
    return {
        "from_deg": r0_deg, "to_deg": r1_deg,
        "roll_before_step_deg": pre[-1][1],
        "rise_time_s": rise90 - rise10,
        "overshoot_pct": max(0.0, (max(y) - 1.0) * 100.0),
        "settling_time_s": settle,
        "roll_at_2s_deg": series[int(round(2.0 / SAMPLE_S)) - 1][1],
        "final_deg": series[-1][1],
        "roll_at_4s_deg": series[int(round(4.0 / SAMPLE_S)) - 1][1],
        "series": [(ti, p[1]) for ti, p in zip(t, series)],
    }


def bank_hold(bank_deg=30.0, hold_s=40.0):
    """Altitude and airspeed deviation while rolling into and holding a bank."""
    ac = fj.Aircraft(altitude_m=200.0, airspeed_mps=18.0, gains=GAINS)
    pre = []
    _fly(ac, 0.0, 5.0, pre)
    t0 = ac.t_s
    series = []
    _fly(ac, bank_deg, hold_s, series)
    dh = [p[2] - 200.0 for p in series]
    dv = [p[3] - 18.0 for p in series]
    last = [d for p, d in zip(series, dh) if p[0] - t0 >= hold_s - 10.0]
    return {
        "bank_deg": bank_deg,
        "max_altitude_deviation_m": max(abs(d) for d in dh),
        "steady_altitude_deviation_m": max(abs(d) for d in last),
        "max_airspeed_deviation_mps": max(abs(d) for d in dv),
        "series": [(p[0] - t0, p[2] - 200.0, p[3] - 18.0, p[1]) for p in series],
    }


def run():
    return {"steps": [roll_step(0.0, 10.0), roll_step(10.0, 20.0)], "bank": bank_hold(30.0)}


def plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for s in res["steps"]:
        t, r = zip(*s["series"])
        ax[0].plot(t, r, label="%g -> %g deg: rise %.2f s, overshoot %.1f %%, settling %.2f s"
                   % (s["from_deg"], s["to_deg"], s["rise_time_s"], s["overshoot_pct"], s["settling_time_s"]))
        ax[0].axhline(s["to_deg"], color="grey", lw=0.5, ls="--")
    ax[0].axvline(2.0, color="k", lw=0.5, ls=":")
    ax[0].set_xlabel("time after the setpoint step, s")
    ax[0].set_ylabel("roll, deg")
    ax[0].set_xlim(-0.2, 4.0)
    ax[0].legend(fontsize=7, loc="lower right")
    ax[0].set_title("roll-attitude hold (dotted: one 2 s decision step)")
    b = res["bank"]
    t, dh, dv, roll = zip(*b["series"])
    ax[1].plot(t, dh, label="altitude - setpoint, m (max |%.2f|)" % b["max_altitude_deviation_m"])
    ax[1].plot(t, dv, label="airspeed - setpoint, m/s (max |%.2f|)" % b["max_airspeed_deviation_mps"])
    ax2 = ax[1].twinx()
    ax2.plot(t, roll, color="grey", lw=0.7)
    ax2.set_ylabel("roll, deg (grey)")
    ax[1].set_xlabel("time after the 0 -> 30 deg roll setpoint, s")
    ax[1].legend(fontsize=7)
    ax[1].set_title("altitude and airspeed hold in a 30 deg bank")
    fig.suptitle("Zagi (aircraft/zagi, JSBSim %s) under its autopilot, 18 m/s, 200 m, still air" % fj.jsbsim.__version__,
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def parse_gain(text):
    name, _, value = text.partition("=")
    if not name:
        raise argparse.ArgumentTypeError("'%s' is not NAME=VALUE" % text)
    return name, cli.number()(value)


def main(argv=None):
    ap = cli.Parser(prog="autopilot_steps", description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", help="write the figures (without the series) here")
    ap.add_argument("--png", help="plot the responses here")
    ap.add_argument("--gain", action="append", default=[], metavar="NAME=VALUE", type=parse_gain,
                    help="override ap/gain/NAME of aircraft/zagi/systems/zagi-autopilot.xml (tuning)")
    args = ap.parse_args(argv)
    GAINS.update(args.gain)
    res = run()
    summary = {"steps": [{k: v for k, v in s.items() if k != "series"} for s in res["steps"]],
               "bank": {k: v for k, v in res["bank"].items() if k != "series"}}
    for s in summary["steps"]:
        print("roll %4.0f -> %4.0f deg: rise %.2f s, overshoot %.1f %%, settling (5 %%) %.2f s, at 2 s %.2f deg"
              % (s["from_deg"], s["to_deg"], s["rise_time_s"], s["overshoot_pct"], s["settling_time_s"],
                 s["roll_at_2s_deg"]))
    b = summary["bank"]
    print("30 deg bank: altitude deviation max %.2f m (last 10 s %.2f m), airspeed deviation max %.2f m/s"
          % (b["max_altitude_deviation_m"], b["steady_altitude_deviation_m"], b["max_airspeed_deviation_mps"]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(summary, f, indent=1)
    if args.png:
        plot(res, args.png)
    return 0


if __name__ == "__main__":
    sys.exit(main())
