#!/usr/bin/python3
"""Measurements behind the JSBSim study's rows (benchmarks/flight/jsbsim_study.sh, docs/RESULTS.md):
what differs between the kinematic plant and the JSBSim aircraft, from the runs' own logs.

usage: jsbsim_diag.py OUTDIR N SYNTH_ROLL_H5 JSBSIM_ROLL_H5 [ROW ...]   (rows: OUTDIR/rowROW; default 1 2 3 4)

Per row (the table runs of seeds 1..N, every aircraft, every 2 s step, from FLOCK_TRUTH):
  airspeed    standard deviation of the airspeed between steps (the kinematic plant draws it
              from N(18, 0.8^2) every step; the JSBSim autopilot holds it);
  roll error  a follower's roll at the end of a step minus the setpoint it flew (rms);
  crab        |course over ground - heading| on nearly straight steps (heading change < 3 deg),
              course from the 2 s chord of the ground track (rms and 95th percentile);
  rel. drift  how far the air moves a follower relative to the leader in a step: the ground
              displacement minus the air-relative one (airspeed x 2 s along the mean heading),
              follower minus leader, on steps where both fly nearly straight (rms, m per step;
              a steady wind cancels in it, turbulence does not), and its correlation with the
              next step's (lag-1 corr: 0 for independent draws);
and the roll families (mean e(tau) at tau = 0.5, 1, 2 s, deg) of the synthetic roll model and of
the JSBSim-identified data. Message classes: flock.lcmtypes (PYTHONPATH: python and the build's python)."""
import math
import os
import statistics
import struct
import sys

import h5py

from flock.angles import wrap_pi as wrap
from flock.host import CH_TRUTH
from flock.lcmtypes import aircraft_state_t

out, n, synth_h5, jsb_h5 = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]


def truth(path):
    """{aircraft id: [aircraft_state_t, ...]} in time order."""
    with open(path, "rb") as f:
        b = f.read()
    pos, res = 0, {}
    while pos + 28 <= len(b):
        _, _, _, cl, dl = struct.unpack(">IqqII", b[pos:pos + 28])
        ch = b[pos + 28:pos + 28 + cl].decode()
        if ch.startswith(CH_TRUTH):
            m = aircraft_state_t.decode(b[pos + 28 + cl:pos + 28 + cl + dl])
            res.setdefault(m.aircraft_id, []).append(m)
        pos += 28 + cl + dl
    return res


def rms(v):
    return math.sqrt(statistics.fmean([x * x for x in v])) if v else math.nan


print("measured over the table runs, every aircraft, every 2 s step:")
print("%-5s %12s %15s %12s %12s %12s %10s" % ("row", "airspeed sd", "roll err rms", "crab rms", "crab p95", "rel. drift", "lag-1 corr"))
for k in sys.argv[5:] or ("1", "2", "3", "4"):
    speeds, roll_err, crab, rel, pairs = [], [], [], [], []
    for s in range(1, n + 1):
        p = os.path.join(out, "row%s" % k, "table-%d.lcmlog" % s)
        if not os.path.exists(p):
            continue
        tr = truth(p)
        drift = {}
        for aid, states in tr.items():
            for j, (m0, m1) in enumerate(zip(states, states[1:])):
                dh = wrap(m1.heading_rad - m0.heading_rad)
                if abs(dh) < math.radians(3.0):
                    h = m0.heading_rad + 0.5 * dh
                    a = m1.airspeed_mps * 2.0  # kinematic: the airspeed flown in the step
                    drift[(aid, j)] = (m1.x_m - m0.x_m - a * math.cos(h), m1.y_m - m0.y_m - a * math.sin(h))
        for (aid, j), (dx, dy) in drift.items():
            if aid != 0 and (0, j) in drift:
                lx, ly = drift[(0, j)]
                rel.append(math.hypot(dx - lx, dy - ly))
                if (aid, j + 1) in drift and (0, j + 1) in drift:
                    nx = drift[(aid, j + 1)][0] - drift[(0, j + 1)][0]
                    ny = drift[(aid, j + 1)][1] - drift[(0, j + 1)][1]
                    pairs.append(((dx - lx, dy - ly), (nx, ny)))
        for aid, states in tr.items():
            speeds += [m.airspeed_mps for m in states[1:]]
            for m0, m1 in zip(states, states[1:]):
                if aid != 0:  # the leader's logged setpoint is already the next step's
                    roll_err.append(math.degrees(m1.roll_rad - m1.roll_cmd_rad))
                dh = wrap(m1.heading_rad - m0.heading_rad)
                if abs(dh) < math.radians(3.0):
                    course = math.atan2(m1.y_m - m0.y_m, m1.x_m - m0.x_m)
                    crab.append(abs(math.degrees(wrap(course - (m0.heading_rad + 0.5 * dh)))))
    if not speeds:
        continue
    crab.sort()
    p95 = crab[int(0.95 * (len(crab) - 1))] if crab else math.nan
    num = sum(a[0] * b[0] + a[1] * b[1] for a, b in pairs)
    den = math.sqrt(sum(a[0] ** 2 + a[1] ** 2 for a, _ in pairs) * sum(b[0] ** 2 + b[1] ** 2 for _, b in pairs))
    print("%-5s %8.2f m/s %11.2f deg %8.2f deg %8.2f deg %10.2f m %9.2f" % (k, statistics.pstdev(speeds), rms(roll_err),
                                                                        rms(crab), p95, rms(rel), num / den if den else math.nan))

print("roll families, mean e(tau) in deg at tau = 0.5 / 1 / 2 s (n trajectories):")
for name, path in (("synthetic", synth_h5), ("JSBSim", jsb_h5)):
    with h5py.File(path, "r") as f:
        dt = float(f.attrs["dt_s"])
        parts = []
        for fam in ("decrease", "hold", "increase"):
            d = f[fam][()]
            means = [math.degrees(statistics.fmean(d[:, int(round(t / dt))])) for t in (0.5, 1.0, 2.0)]
            sd = math.degrees(statistics.pstdev(d[:, int(round(1.0 / dt))]))
            parts.append("%s %+.2f/%+.2f/%+.2f (sd@1s %.2f, n %d)" % (fam, *means, sd, d.shape[0]))
        print("  %-9s %s" % (name, "; ".join(parts)))
