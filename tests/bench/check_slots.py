#!/usr/bin/python3
"""Checks the outputs of e2e_slots.sh. usage: check_slots.py WORKDIR

The bench info types are the Python message classes lcm-gen generates at build time (package
flock; ctest puts it on PYTHONPATH)."""
import csv
import math
import os
import struct
import sys

from bench_checks import Checks
from flock.lcmtypes import bench_flock_t

work = sys.argv[1]
checks = Checks("check_slots", work)
need, load = checks.need, checks.metrics


def rows(name):
    with open(os.path.join(work, name, "timeseries.csv"), newline="") as f:
        return list(csv.DictReader(f))


def channel(log, name):
    b = open(log, "rb").read()
    pos, out = 0, []
    while pos + 28 <= len(b):
        _, _, _, cl, dl = struct.unpack(">IqqII", b[pos:pos + 28])
        if b[pos + 28:pos + 28 + cl].decode() == name:
            out.append(b[pos + 28 + cl:pos + 28 + cl + dl])
        pos += 28 + cl + dl
    return out


a, b, c = load("a"), load("b"), load("c")
# The log records each follower's table and slot, first and last.
msgs = [bench_flock_t.decode(d) for d in channel(os.path.join(work, "a.lcmlog"), "FLOCK_BENCH_FLOCK")]
need(len(msgs) == 2, "FLOCK_BENCH_FLOCK published twice (got %d)" % len(msgs))
m = msgs[0]
need(list(m.follower_id) == [1, 2], "the flock message names followers 1 and 2")
need(m.tables.endswith("behind.flkt") and "left.flkt\n" in m.tables, "each follower's table recorded: %r" % m.tables)
need(abs(m.slot_bearing_rad[0] - math.pi / 2) < 1e-6 and abs(abs(m.slot_bearing_rad[1]) - math.pi) < 1e-6,
     "the slots' bearings recorded")
need(all(abs(w - math.pi / 2) < 1e-6 for w in m.slot_width_rad) and list(m.slot_in_cost) == [1, 1],
     "the slots' widths recorded, in the cost")
need(channel(os.path.join(work, "c.lcmlog"), "FLOCK_BENCH_FLOCK") != [], "the control records its slots too")
for f, want in zip(a["followers"], (90.0, 180.0)):
    need(f["slot"]["in_cost"] and abs(abs(f["slot"]["bearing_deg"]) - want) < 1e-3, "follower %d's slot in metrics" % f["id"])
    need(f["recovery_s"] is not None, "follower %d recovers" % f["id"])
# The same slots named with --slots: the same flight, the same metrics.
need(a == b, "--slots that agree with the tables change nothing")

# The followers end in different slots: over the last 30 s, follower 1 on the leader's left
# (bearing from the leader's heading in (0, 180) deg), follower 2 behind it (|bearing| > 90),
# and apart; each in its own slot more than a follower of the shared table is (below).
r = rows("a")
last = [x for x in r if float(x["t_s"]) >= float(r[-1]["t_s"]) - 30.0]


def bearing(x, fid):
    psi = math.radians(float(x["heading_deg_0"]))
    dx, dy = float(x["x_m_%d" % fid]) - float(x["x_m_0"]), float(x["y_m_%d" % fid]) - float(x["y_m_0"])
    z1, z2 = math.cos(psi) * dx + math.sin(psi) * dy, -math.sin(psi) * dx + math.cos(psi) * dy
    return math.degrees(math.atan2(z2, z1))


b1 = [bearing(x, 1) for x in last]
b2 = [bearing(x, 2) for x in last]
need(all(v > 0 for v in b1), "follower 1 ends on the leader's left: %s" % ["%.0f" % v for v in b1])
need(all(abs(v) > 90 for v in b2), "follower 2 ends behind the leader: %s" % ["%.0f" % v for v in b2])
sep = [float(x["sep_m_1_2"]) for x in last]
need(min(sep) >= 30.0, "the followers stay >= 30 m apart over the last 30 s (min %.1f m)" % min(sep))
p = a["pairs"][0]
need(p["a"] == 1 and p["b"] == 2 and p["share_30m_after_recovery"] is not None and p["share_30m_after_recovery"] >= 0.95,
     "separation >= 30 m for >= 95%% of the time after recovery: %s" % p["share_30m_after_recovery"])
need(p["min_separation_m"] > c["pairs"][0]["min_separation_m"],
     "slots keep the followers further apart than the shared annulus (min %.1f vs %.1f m)"
     % (p["min_separation_m"], c["pairs"][0]["min_separation_m"]))
# The control (one shared table, the same slots for the analysis only) does not target them.
for fa, fc in zip(a["followers"], c["followers"]):
    need(not fc["slot"]["in_cost"], "the control's slots are for the analysis only")
    need(fa["slot_share_after_recovery"] > fc["slot_share_after_recovery"],
         "follower %d is in its slot more with its slot table (%.2f) than with the shared one (%.2f)"
         % (fa["id"], fa["slot_share_after_recovery"], fc["slot_share_after_recovery"]))

checks.finish('slotted followers end in their own slots, apart; the bench records the slots')
