#!/usr/bin/python3
"""Checks the outputs of e2e_jsbsim.sh. usage: check_jsbsim.py FLOCK_BENCH WORKDIR

The message classes come from lcm-gen's Python output next to flock-bench (package flock;
ctest puts it on PYTHONPATH)."""
import csv
import math
import os
import struct
import subprocess
import sys

from bench_checks import Checks
from flock.lcmtypes import bench_info_t, bench_info_v1_t

bench, work = sys.argv[1], sys.argv[2]
checks = Checks("e2e_jsbsim", work)
need, load = checks.need, checks.metrics


def read_log(path):
    """LCM event log -> [(eventnum, utime, channel, data)]."""
    out = []
    with open(path, "rb") as f:
        b = f.read()
    pos = 0
    while pos + 28 <= len(b):
        sync, num, t, cl, dl = struct.unpack(">IqqII", b[pos:pos + 28])
        assert sync == 0xEDA1DA01, "log sync at %d" % pos
        ch = b[pos + 28:pos + 28 + cl].decode()
        data = b[pos + 28 + cl:pos + 28 + cl + dl]
        out.append((num, t, ch, data))
        pos += 28 + cl + dl
    return out


def write_log(path, events):
    with open(path, "wb") as f:
        for num, t, ch, data in events:
            c = ch.encode()
            f.write(struct.pack(">IqqII", 0xEDA1DA01, num, t, len(c), len(data)) + c + data)


a, b = load("a"), load("b")

# The flock forms: every follower recovered (g < 40 m held 30 s) within a minute, and
# stays close afterwards.
need(len(a["followers"]) == 2, "two followers")
for f in a["followers"]:
    need(f["recovery_s"] is not None and f["recovery_s"] <= 60.0,
         "follower %d recovered within 60 s (recovery %r)" % (f["id"], f["recovery_s"]))
    need(f["mean_g_after_recovery_m"] is not None and f["mean_g_after_recovery_m"] < 15.0,
         "follower %d: mean g after recovery < 15 m (%r)" % (f["id"], f["mean_g_after_recovery_m"]))
    need(f["max_cmd_step_deg"] <= 10.0 + 1e-3, "follower %d: command steps <= 10 deg" % f["id"])
need(a["events"]["command_missed"] == 0, "no missed commands")

# Deterministic for a seed: the same analysis, instant by instant.
need(a == b, "the same seed twice gives the same metrics")
for name in ("timeseries.csv",):
    with open(os.path.join(work, "a", name)) as fa, open(os.path.join(work, "b", name)) as fb:
        need(fa.read() == fb.read(), "the same seed twice gives the same %s" % name)

# The log records the plant and the wind; the aircraft are JSBSim's (the bench's kinematic
# plant keeps the airspeed at the table's N(18, sigma) draws; JSBSim's in turbulence varies
# every step and its roll is not a command-set value).
events = read_log(os.path.join(work, "a.lcmlog"))
infos = [bench_info_t.decode(d) for _, _, ch, d in events if ch == "FLOCK_BENCH_INFO"]
need(len(infos) == 2, "two FLOCK_BENCH_INFO messages (start and end)")
i0 = infos[0]
need(i0.plant == "jsbsim", "bench info plant jsbsim (%r)" % i0.plant)
need(abs(i0.wind_speed_mps - 5.0) < 1e-6 and abs(i0.wind_from_deg - 270.0) < 1e-6,
     "bench info wind 5@270 (%r@%r)" % (i0.wind_speed_mps, i0.wind_from_deg))
need(i0.turbulence == "light", "bench info turbulence light (%r)" % i0.turbulence)
need("JSBSim" in i0.roll_data, "bench info roll data names JSBSim (%r)" % i0.roll_data)

# The wind shows in the ground track: the leader orbits a target that moves on the ground,
# so over the run the leader's heading and its course over ground differ (the crab angle);
# with a 5 m/s wind at 18 m/s, |course - heading| reaches about 16 deg.
with open(os.path.join(work, "a", "timeseries.csv"), newline="") as f:
    rows = list(csv.DictReader(f))
crab = []
for r0, r1 in zip(rows, rows[1:]):
    dx = float(r1["x_m_0"]) - float(r0["x_m_0"])
    dy = float(r1["y_m_0"]) - float(r0["y_m_0"])
    course = math.atan2(dy, dx)
    h0, h1 = math.radians(float(r0["heading_deg_0"])), math.radians(float(r1["heading_deg_0"]))
    dh = math.atan2(math.sin(h1 - h0), math.cos(h1 - h0))
    h = h0 + 0.5 * dh
    d = math.atan2(math.sin(course - h), math.cos(course - h))
    if abs(dh) < math.radians(3.0):  # nearly straight: the chord is the course
        crab.append(abs(d))
need(crab and max(crab) > math.radians(8.0),
     "the leader's course differs from its heading in the wind (max %.1f deg over %d straight steps)"
     % (math.degrees(max(crab)) if crab else -1, len(crab)))

# An older log (bench_info_v1_t: no plant, no wind) is still read, with the same metrics.
old = []
for num, t, ch, d in events:
    if ch == "FLOCK_BENCH_INFO":
        m = bench_info_t.decode(d)
        v1 = bench_info_v1_t()
        for k in v1.__slots__:
            setattr(v1, k, getattr(m, k))
        d = v1.encode()
    old.append((num, t, ch, d))
need(bench_info_v1_t._get_packed_fingerprint() != bench_info_t._get_packed_fingerprint(),
     "bench_info_t changed its fingerprint (the old one is bench_info_v1_t's)")
write_log(os.path.join(work, "old.lcmlog"), old)
subprocess.run([bench, "analyze", os.path.join(work, "old.lcmlog"), "-o", os.path.join(work, "old"), "--no-plot"],
               check=True, stdout=subprocess.DEVNULL)
need(load("old") == a, "an older log's bench info (bench_info_v1_t) gives the same metrics")

checks.finish()
