#!/usr/bin/python3
"""Checks the outputs of e2e_bench.sh. usage: check_e2e.py WORKDIR

Modes and reject reasons are the LCM constants, from the Python message classes that
lcm-gen generates at build time (package flock; ctest puts it on PYTHONPATH)."""
import os
import sys

from bench_checks import Checks
from flock.lcmtypes import roll_command_t

MODE_FLOCK = str(roll_command_t.MODE_FLOCK)
MODE_LEADER_STALE = str(roll_command_t.MODE_LEADER_STALE)
REJECT_NAMES = sorted((v, k[len("REJECT_"):].lower()) for k, v in vars(roll_command_t).items()
                      if k.startswith("REJECT_"))

work = sys.argv[1]
checks = Checks("e2e", work)
need, load = checks.need, checks.metrics


a, b, a2, p, rp = load("a"), load("b"), load("a2"), load("p"), load("replay")

# Every fault happened, and the bench saw it.
ev = a["events"]
need(ev["restarts"] == 1, "one follower restart (kill:1), got %r" % ev["restarts"])
need(ev["command_missed"] >= 4, "commands missed while follower 1 was dead, got %r" % ev["command_missed"])
need(ev["leader_dropped"] >= 3, "leader messages dropped by loss:0.4 over 15 steps, got %r" % ev["leader_dropped"])
need(ev["leader_delayed"] == 5, "5 delayed leader messages, got %r" % ev["leader_delayed"])
need(ev["silent_intervals"] == 1, "one silent interval")
need(ev["garbage"] >= 11, "garbage and implausible injections logged, got %r" % ev["garbage"])
need(a["undecodable"] > 0, "garbage bytes are in the log and counted as undecodable")

for f in a["followers"]:
    fid = f["id"]
    need(f["max_cmd_step_deg"] <= 10.0 + 1e-3, "follower %d: no command step over 10 deg (%.2f)" % (fid, f["max_cmd_step_deg"]))
    modes = f["modes"]
    need(modes.get(MODE_LEADER_STALE, 0) >= 2,
         "follower %d: stale-leader fallback during the silent leader (modes %r)" % (fid, modes))
    need(modes.get(MODE_FLOCK, 0) >= f["decisions"] // 2, "follower %d: flocking most of the time (modes %r)" % (fid, modes))
    r = f["rejected_by_reason"]
    # Every reject reason (decode, nonfinite, range, jump, time, id) seen, counted, never used.
    need(len(r) == len(roll_command_t().rejected) == len(REJECT_NAMES),
         "follower %d: one counter per reject reason (%r)" % (fid, r))
    for i, name in REJECT_NAMES:
        need(r[i] >= 1, "follower %d: rejected %s messages counted (%r)" % (fid, name, r))
    # Recovered by the end: flocking again after the last fault.
    need(f["final_g_m"] < 65.0, "follower %d: back near the leader at the end (g %.1f)" % (fid, f["final_g_m"]))
    need(f["recovery_s"] is not None, "follower %d: recovered (g < 40 for 30 s)" % fid)
    need(0.0 <= f["annulus_share"] <= 1.0, "annulus share is a fraction")
need(a["instants"] == 76, "76 decision instants in 150 s, got %r" % a["instants"])
# Sensing: fusing three aircraft never does worse than the leader alone.
need(a["fused_trace_mean_m2"] <= a["leader_trace_mean_m2"], "fused covariance trace <= the leader's")
need(50.0 < a["leader_trace_mean_m2"] < 5000.0, "leader's trace in a sane range (%r)" % a["leader_trace_mean_m2"])
need(a["leader_max_cmd_step_deg"] <= 10.0 + 1e-3, "the leader's command changes by at most 10 deg per step")
need(a["leader_coverage"] > 0.8, "the leader keeps the target in its field of regard (%r)" % a["leader_coverage"])

# Lock-step: same seed, same faults -> identical metrics, from logs analyzed independently.
# (log_events leaves out LCM's udpm self-test, whose count follows the load: tools/bench/analysis.cpp.)
need(a == b,
     "two runs of the same seed give the same metrics%s" % (
    "" if a["events"]["command_missed"] == b["events"]["command_missed"] else
    " (timing miss under load: %r vs %r commands missed, a follower later than --cmd-timeout-s)"
    % (a["events"]["command_missed"], b["events"]["command_missed"])))
need(a == a2, "analyze on the log alone gives the same metrics as run --analyze")
# The replay travels over UDP multicast, its events 3 ms apart (e2e_bench.sh); a loaded 2-core machine can
# still delay the logger enough to drop a few datagrams, so check that nearly all of the replay
# was recorded and that it reads back as the same run (the metrics' exactness is checked above on
# the bench's own log, which lock-step makes lossless).
need(rp["log_events"] >= 0.9 * a["log_events"],
     "lcm-logger recorded the lcm-logplayer replay (%r of %r events; the rest dropped by the kernel: a "
     "timing miss of the logger under load)" % (rp["log_events"], a["log_events"]))
need((rp["seed"], rp["controller"], rp["faults"], rp["duration_s"]) ==
     (a["seed"], a["controller"], a["faults"], a["duration_s"]), "the replayed log describes the same run")

# Baseline controller runs too.
need(p["controller"] == "pursuit", "baseline run recorded its controller")
for f in p["followers"]:
    need(f["max_cmd_step_deg"] <= 10.0 + 1e-3, "baseline follower %d: no step over 10 deg" % f["id"])
    need(f["decisions"] == 46, "baseline follower %d: one decision per tick (%r)" % (f["id"], f["decisions"]))

for png in ("trajectories.png", "flocking.png", "sensing.png"):
    path = os.path.join(work, "a", png)
    need(os.path.isfile(path) and os.path.getsize(path) > 10000, "figure %s written" % png)

checks.finish()
