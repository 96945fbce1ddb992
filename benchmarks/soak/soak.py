#!/usr/bin/env python3
"""Soak of the followers with signed state and faults (docs/follower.md, "Faults in flight").

flock-bench in lock-step (faster than real time: the followers' clock is the bench's tick)
flies the leader and two followers for DURATION simulated seconds with --sign: every aircraft
state is signed, each follower is a flock-follower process with the command line a service
gives it (--trust, --own-trust, --replay-state on a small tmpfs, --lock-memory but in an
AddressSanitizer build), killed with SIGKILL and
restarted by the bench at known times (as systemd's Restart=on-failure would). A fault-free
reference run of the same seed comes first. Must run inside a private network and mount
namespace (soak.sh makes them); the state folder STATE is a tmpfs of its own, which this
script fills (ENOSPC) and remounts read-only at known times: the bench holds between two
steps (--hold-steps), when every follower has handled all of the step and none is writing
its replay state, and the faults, samples and flood are made there, at the same simulated
instant on an idle machine or a busy one.

Recorded: each follower process's RSS, CPU and open file descriptors every simulated minute (--sample-s; 10 s with --short)
(from /proc), every decision (the LCM log and each follower's verbose stderr), and the
replay state's transitions (stderr: FAILING and written again). Checked after the run (each
check prints PASS or FAIL with its figure): the expectations in EXPECT below, written before
the run, RSS growth after the first 5 min under 1 %, no fd growth, CPU per process, g after
each fault back within 10 % of the fault-free run within 60 s, every forged or replayed
message refused (none accepted across restarts), lost decisions counted by cause.

usage: soak.py BUILD TABLE STATE WORKDIR [--duration-s S] [--short] [--seed N]
"""
import argparse
import json
import os
import re
import subprocess
import sys
import threading
import time

from soaklib import check_auth, children_named, lock_memory_args, proc_sample, rss_by_mapping, sanitized, udp_sockets
from soaklib import check as check_line

STEP_S = 2.0


def schedule(short):
    """The rounds of faults (simulated seconds) and their lengths, written down before the run.
    The long run flies a second round without the kills: the followers' processes then live
    through every fault twice, so that what the first occurrence of a fault costs (first use
    of a code path, LCM's receive buffers) is told apart from a leak."""
    span = dict(silent=30, loss=30, full=16, ro=16) if short else dict(silent=60, loss=60, full=120, ro=120)
    if short:
        first = dict(kill1=0, kill2=20, silent=50, loss=90, full=130, ro=160, attack=190, flood=210)
        return [{k: 60 + v for k, v in first.items()}], span
    first = dict(kill1=0, kill2=60, silent=120, loss=300, full=450, ro=630, attack=810, flood=1020)
    again = {k: 1900 + v for k, v in first.items() if not k.startswith("kill")}
    return [{k: 360 + v for k, v in first.items()}, again], span


EXPECT = [
    ("kill", "follower SIGKILLed, restarted 2 s later (Restart=on-failure)",
     "no command for the step it is down; a command again at the first step after the restart; "
     "replays right after the restart refused as REJECT_REPLAY (the counters in the state file), "
     "at most 2 lease spans of genuine counters refused too; g below 40 m within 60 s"),
    ("silent", "leader silent",
     "the follower flies its stale-leader fallback (mode STALE) from the first decision more than "
     "6 s (--leader-timeout-s) after the last leader state (6 s + one 2 s step), tracks the leader "
     "again at the first decision after it talks again, and g is below 40 m within 60 s"),
    ("loss", "LCM loss 50 %", "decisions go on every step; g below 40 m within 60 s of the end"),
    ("full", "replay state disk full (ENOSPC)",
     "the follower says 'cannot write the replay state file' once, within one lease (5 s) plus one "
     "step, keeps deciding every step (no lost decision), and says 'written again' within 1 s plus "
     "one step after space returns"),
    ("ro", "replay state disk read-only", "as for the full disk"),
    ("attack", "spoof, tamper, unsigned, one forgery per step each for 10 s",
     "every one refused with its reason (UNKNOWN_KEY, BAD_SIGNATURE, UNSIGNED)"),
    ("flood", "a burst of forged leader states (trusted key id, bad signature) at RATE/s for 30 s "
     "wall time", "every one refused (BAD_SIGNATURE) or dropped by the socket; no command misses "
     "the bench's 2 s timeout"),
    ("all", "the whole flight",
     "RSS growth after the first 5 min under 1 % per process, and under 1 % while the faults repeat; "
     "open fds constant; every decision made except while a follower is down; over the flight "
     "outside the faults (each fault and 60 s after it left out) mean g within 10 % of the "
     "fault-free run (long run only)"),
]


def faults_args(rounds, span):
    out = []
    for t in rounds:
        out += round_faults(t, span)
    return out


def round_faults(t, span):
    f = [
        "silent@%g-%g" % (t["silent"], t["silent"] + span["silent"]),
        "loss:0.5@%g-%g" % (t["loss"], t["loss"] + span["loss"]),
        "spoof@%g-%g" % (t["attack"], t["attack"] + 10),
        "tamper@%g-%g" % (t["attack"], t["attack"] + 10),
        "unsigned@%g-%g" % (t["attack"], t["attack"] + 10),
    ]
    if "kill1" in t:
        f += [
            "kill:1@%g-%g" % (t["kill1"], t["kill1"] + 2),
            # follower 2 killed while the leader is silent, and only replays arrive after its restart
            "kill:2@%g-%g" % (t["kill2"], t["kill2"] + 2),
            "silent@%g-%g" % (t["kill2"], t["kill2"] + 14),
            "replay@%g-%g" % (t["kill2"] + 2, t["kill2"] + 14),
        ]
    out = []
    for x in f:
        out += ["--fault", x]
    return out


def bench_cmd(a, out, key_dir, faults, hold=False):
    """flock-bench's command line; hold: it holds between its steps for the Watch (--hold-steps)."""
    lock = ["--follower-arg=" + x for x in lock_memory_args(a.build)]
    return [os.path.join(a.build, "tools/bench/flock-bench"), "run", "--no-netns",
            "--lcm-url", "udpm://239.255.76.67:7667?ttl=0", "-t", a.table, "-s", str(a.seed),
            "-d", str(a.duration_s), "--sign", "--key-dir", key_dir, "-o", out + ".lcmlog",
            "--analyze", out, "--no-plot", "--follower-log-dir", out + ".followers",
            "--follower-arg=--verbose"] + lock + faults + (["--hold-steps"] if hold else [])


STEP_RE = re.compile(rb"flock-follower (\d+): step (\d+) mode (-?\d+)")
HELD_RE = re.compile(r"flock-bench: held after step (\d+)$")


class Watch:
    """Holds the bench between its steps (--hold-steps), follows the followers' stderr, samples
    /proc every simulated minute, and drives the disk faults and the flood at their simulated
    times."""

    def __init__(self, a, bench, logdir, rounds, span):
        self.a, self.bench, self.bench_pid, self.logdir, self.rounds, self.span = a, bench, bench.pid, logdir, rounds, span
        self.step = -1
        self.offsets = {}
        self.samples = []
        self.actions = []
        self.floods = []  # [process, start_s, end_s or None] per round
        self.stop = False
        self.bench_out = []   # the bench's other stdout lines
        self.next_sample = 0.0
        self.decisions = {}   # decision lines read per follower id (all its processes)
        self.born = {}        # pid -> that follower's decision count when the pid was first seen

    def read_logs(self):
        """The decisions the followers' logs hold so far."""
        for name in ("follower1.txt", "follower2.txt"):
            p = os.path.join(self.logdir, name)
            try:
                with open(p, "rb") as fp:
                    fp.seek(self.offsets.get(p, 0))
                    data = fp.read()
                    cut = data.rfind(b"\n") + 1
                    self.offsets[p] = self.offsets.get(p, 0) + cut
                    for m in STEP_RE.finditer(data[:cut]):
                        self.decisions[int(m.group(1))] = self.decisions.get(int(m.group(1)), 0) + 1
            except FileNotFoundError:
                pass

    def followers(self, maps=True):
        """Each follower's RSS, CPU, fds, RSS by mapping and its UDP sockets' queues."""
        out = {}
        for fid, pid in children_named(self.bench_pid, "flock-follower").items():
            p = proc_sample(pid)
            if p:
                # a process counts as started once a decision of its follower id has been read
                # after the process was first seen (its start-up opens files until its first)
                born = self.born.setdefault(pid, self.decisions.get(fid, 0))
                p["decided"] = self.decisions.get(fid, 0) > born
                if maps:
                    p["maps"] = rss_by_mapping(pid)
                p["udp"] = udp_sockets(pid)
                out[fid] = p
        return out

    def watch_flood(self, now):
        """While a flood lasts: the largest receive queue and the drops of each follower's socket."""
        fl = self.floods[-1]
        procs = self.followers(maps=False)
        procs["bench"] = dict(udp=udp_sockets(self.bench_pid))
        for fid, p in procs.items():
            q = max([u[0] for u in p["udp"]] or [0])
            d = sum(u[1] for u in p["udp"])
            top = fl[3].setdefault(fid, dict(max_queue_b=0, drops0=d, drops=d, t_max=now))
            if q > top["max_queue_b"]:
                top.update(max_queue_b=q, t_max=now)
            top["drops"] = d

    def act(self, what, cmd):
        r = subprocess.run(cmd, shell=True, capture_output=True, text=True)
        self.actions.append(dict(t_s=self.step * STEP_S, wall=time.time(), what=what, rc=r.returncode))

    def run(self):
        span, state = self.span, self.a.state
        todo = []
        for t in self.rounds:
            todo += [
                (t["full"], "disk full", "dd if=/dev/zero of=%s/filler bs=4k 2>/dev/null; test -s %s/filler" % (state, state)),
                (t["full"] + span["full"], "disk space back", "rm -f %s/filler" % state),
                (t["ro"], "disk read-only", "mount -o remount,ro %s" % state),
                (t["ro"] + span["ro"], "disk read-write", "mount -o remount,rw %s" % state),
            ]
        floods = [t["flood"] for t in self.rounds]
        for line in self.bench.stdout:
            held = HELD_RE.match(line.rstrip("\n"))
            if not held:
                self.bench_out.append(line)
                continue
            # held after step k: every live follower has answered it (so handled all that the
            # step sent it) and the bench sends nothing until it reads a line
            self.step = int(held.group(1))
            self.read_logs()
            if not self.stop:
                self.between_steps(todo, floods)
            try:
                self.bench.stdin.write("\n")
                self.bench.stdin.flush()
            except BrokenPipeError:
                break

    def between_steps(self, todo, floods):
        now = self.step * STEP_S
        # not at the flight's end: the followers exit after its last tick, closing their fds
        if now >= self.next_sample and now < self.a.duration_s:
            self.samples.append(dict(t_s=now, wall=time.time(), procs=self.followers()))
            self.next_sample = (int(now // self.a.sample_s) + 1) * self.a.sample_s
        while todo and now >= todo[0][0]:
            _, what, cmd = todo.pop(0)
            self.act(what, cmd)
        if floods and now >= floods[0] and not (self.floods and self.floods[-1][2] is None):
            floods.pop(0)
            proc = subprocess.Popen(
                [os.path.join(self.a.build, "benchmarks/soak/forge_flood"), "0",
                 os.path.join(self.a.keys, "aircraft0.pub"), str(self.a.flood_rate), str(self.a.flood_s)],
                stdout=subprocess.PIPE, text=True,
                env=dict(os.environ, LCM_DEFAULT_URL="udpm://239.255.76.67:7667?ttl=0"))
            self.floods.append([proc, now, None, {}])
            self.actions.append(dict(t_s=now, wall=time.time(), what="flood start", rc=0))
        for fl in self.floods:
            if fl[2] is None and fl[0].poll() is not None:
                fl[2] = now
        if self.floods and self.floods[-1][2] is None:
            self.watch_flood(now)


def fault_windows(rounds, span, floods):
    """[t0, t1 + 60 s) of every fault that can change the flight."""
    w = []
    for t in rounds:
        w += [(t["silent"], t["silent"] + span["silent"]), (t["loss"], t["loss"] + span["loss"])]
        if "kill1" in t:
            w += [(t["kill1"], t["kill1"] + 2), (t["kill2"], t["kill2"] + 14)]
    w += [(f0, f1 if f1 is not None else f0) for _, f0, f1, _ in floods]
    return [(a, b + 60) for a, b in w]


def check(name, ok, figure):
    return check_line(name, ok, figure, 58)


def step_lines(path):
    """[(step, mode)] and the replay-state transitions [(step, 'failing'|'again')] of a follower log."""
    steps, trans, last = [], [], -1
    with open(path, "rb") as fp:
        for line in fp:
            m = STEP_RE.search(line)
            if m:
                last = int(m.group(2))
                steps.append((last, int(m.group(3))))
            elif b"cannot write the replay state file" in line:
                trans.append((last, "failing"))
            elif b"is written again" in line:
                trans.append((last, "again"))
    return steps, trans


def g_series(run_dir):
    import csv
    out = {1: {}, 2: {}}
    with open(os.path.join(run_dir, "timeseries.csv")) as fp:
        for r in csv.DictReader(fp):
            for i in (1, 2):
                v = r.get("g_m_%d" % i)
                if v not in (None, "", "null"):
                    out[i][float(r["t_s"])] = float(v)
    return out


def mean_window(series, t0, t1):
    v = [g for t, g in series.items() if t0 <= t < t1]
    return sum(v) / len(v) if v else float("nan")


def growth(rows):
    """RSS growth of sample rows [(t, wall, proc)]: (first kB, max kB, fraction)."""
    base = rows[0][2]["rss_kb"]
    top = max(r[2]["rss_kb"] for r in rows)
    return base, top, (top - base) / base


def where_it_grew(rows):
    """Each step up of RSS between two samples, with the mappings that grew by 4 kB or more."""
    out = []
    for (t0, _, p0), (t1, _, p1) in zip(rows, rows[1:]):
        if p1["rss_kb"] <= p0["rss_kb"]:
            continue
        m0, m1 = p0.get("maps", {}), p1.get("maps", {})
        grew = sorted(((m1.get(k, 0) - m0.get(k, 0), os.path.basename(k) or k) for k in set(m0) | set(m1)
                       if m1.get(k, 0) - m0.get(k, 0) >= 4), reverse=True)
        out.append("%g-%g s +%d kB (%s)" % (t0, t1, p1["rss_kb"] - p0["rss_kb"],
                                              ", ".join("%s +%d" % (k, d) for d, k in grew[:4]) or "no mapping >= 4 kB"))
    return out


def check_resources(w):
    """RSS, fds and CPU per follower process (each incarnation: a pid)."""
    ok = True
    second = None
    if len(w.floods) > 1 and w.floods[0][2] is not None:
        second = w.floods[0][2] + 60  # after the first round: every fault kind has happened once
    for fid in (1, 2):
        by_pid = {}
        for s in w.samples:
            p = s["procs"].get(fid)
            if p:
                by_pid.setdefault(p["pid"], []).append((s["t_s"], s["wall"], p))
        for pid, rows in sorted(by_pid.items(), key=lambda kv: kv[1][0][0]):
            late = [r for r in rows if r[0] >= rows[0][0] + 300]
            if len(late) >= 2:
                base, top, gr = growth(late)
                ok &= check("follower %d (pid %d): RSS growth after 5 min < 1 %%" % (fid, pid), gr < 0.01,
                            "%+.2f %% (%d kB at %g s, max %d kB to %g s, %d samples)" % (
                                100 * gr, base, late[0][0], top, late[-1][0], len(late)))
                for step in where_it_grew(late):
                    print("      follower %d (pid %d): RSS %s" % (fid, pid, step))
            rep = [r for r in rows if second is not None and r[0] >= second]
            if len(rep) >= 2:
                base, top, gr = growth(rep)
                ok &= check("follower %d (pid %d): RSS growth over the repeated faults < 1 %%" % (fid, pid), gr < 0.01,
                            "%+.2f %% (%d kB at %g s, max %d kB to %g s)" % (100 * gr, base, rep[0][0], top, rep[-1][0]))
            decided = [r for r in rows if r[2].get("decided")]
            fds = sorted({r[2]["fds"] for r in decided})
            if len(decided) >= 2:
                ok &= check("follower %d (pid %d): open fds constant" % (fid, pid), len(fds) == 1,
                            "fds %s from its first decision on (%d samples)" % (fds, len(decided)))
            else:
                print("      follower %d (pid %d): %d samples after its first decision, too few to tell" % (
                    fid, pid, len(decided)))
            if len(rows) >= 2:
                cpu = rows[-1][2]["cpu_s"] - rows[0][2]["cpu_s"]
                sim = rows[-1][0] - rows[0][0]
                print("      follower %d (pid %d): CPU %.2f s over %.0f simulated s (lock-step, as fast as the "
                      "bench goes): %.2f CPU s per simulated hour" % (fid, pid, cpu, sim, cpu * 3600 / sim if sim else 0))
    return ok


def acted(actions, what, after):
    """Simulated time at which the watcher did what (the first time at or after after)."""
    return next((x["t_s"] for x in actions if x["what"] == what and x["t_s"] >= after), None)


def check_round(a, t, span, m, fid, steps, trans, g, actions):
    """The expectations of one round of faults for follower fid. The disk faults are timed
    from the step after which they were made (the bench held there, --hold-steps)."""
    ok = True
    for key, what, on, off in (("full", "disk full", "disk full", "disk space back"),
                               ("ro", "read-only", "disk read-only", "disk read-write")):
        t0 = acted(actions, on, t[key])
        t1 = acted(actions, off, t[key] + span[key])
        if t0 is None or t1 is None:
            ok &= check("follower %d %s at %g s: made" % (fid, what, t[key]), False, "the watcher never acted")
            continue
        # made at the step they are due (the bench holds at every step), and made at all
        failed = ["%s at %g s: exit %d" % (x["what"], x["t_s"], x["rc"]) for x in actions
                  if x["what"] in (on, off) and x["rc"] != 0 and t0 <= x["t_s"] <= t1]
        if (t0, t1) != (t[key], t[key] + span[key]):
            failed.append("made at %g-%g s instead of %g-%g s" % (t0, t1, t[key], t[key] + span[key]))
        if failed:
            ok &= check("follower %d %s at %g s: made" % (fid, what, t[key]), False, ", ".join(failed))
            continue
        fail = [s for s, k in trans if k == "failing" and t0 / STEP_S - 1 <= s <= t1 / STEP_S + 1]
        back = [s for s, k in trans if k == "again" and t1 / STEP_S - 1 <= s <= t1 / STEP_S + 5]
        have = dict(steps)
        lost = [s for s in range(int(t0 / STEP_S) + 1, int(t1 / STEP_S)) if s not in have]
        ok &= check("follower %d %s at %g s: FAILING within 5 s + 1 step" % (fid, what, t0),
                    bool(fail) and fail[0] * STEP_S - t0 <= 5 + 2 * STEP_S,
                    "said at step %s" % (fail[0] if fail else "never"))
        ok &= check("follower %d %s at %g s: written again within 1 s + 1 step" % (fid, what, t0),
                    bool(back) and back[0] * STEP_S - t1 <= 1 + 2 * STEP_S,
                    "said at step %s (fault ends at %g s)" % (back[0] if back else "never", t1))
        ok &= check("follower %d %s at %g s: no decision lost" % (fid, what, t0), not lost, "%d lost" % len(lost))
    t0, t1 = t["silent"], t["silent"] + span["silent"]
    modes = dict(steps)
    first_stale = next((s for s in range(int(t0 / STEP_S), int(t1 / STEP_S) + 1) if modes.get(s) == 2), None)
    resumed = next((s for s in range(int(t1 / STEP_S), int(t1 / STEP_S) + 10) if modes.get(s) not in (2, None)), None)
    ok &= check("follower %d leader silent at %g s: fallback within 6 s + 1 step" % (fid, t0),
                first_stale is not None and first_stale * STEP_S - t0 <= 6 + 2 * STEP_S,
                "stale from step %s" % first_stale)
    ok &= check("follower %d leader silent at %g s: tracking again within 1 step" % (fid, t0),
                resumed is not None and resumed * STEP_S - t1 <= STEP_S,
                "resumed at step %s (leader back at %g s)" % (resumed, t1))
    ends = [("silent", t["silent"] + span["silent"]), ("loss", t["loss"] + span["loss"])]
    if "kill1" in t:
        ends += [("kill1", t["kill1"] + 2), ("kill2", t["kill2"] + 14)]
    for key, end in ends:
        if end + 60 > a.duration_s:
            continue
        back = next((tt for tt in sorted(g) if tt >= end and g[tt] < m["recover_g_m"]), None)
        ok &= check("follower %d after %s ending %g s: g < %g m within 60 s" % (fid, key, end, m["recover_g_m"]),
                    back is not None and back - end <= 60,
                    "at %s s (g %.1f m then)" % (back, g.get(back, float("nan"))))
    return ok


def check_flocking(a, rounds, span, w, f, fr, g, gref):
    """Mean g after both runs recovered, leaving out every fault and the 60 s after it,
    against the fault-free run over the same instants."""
    fid = f["id"]
    start = max(f["recovery_s"] or 0, fr["recovery_s"] or 0)
    skip = fault_windows(rounds, span, w.floods)
    keep = [tt for tt in g if tt >= start and tt in gref and not any(a0 <= tt < a1 for a0, a1 in skip)]
    gm = sum(g[tt] for tt in keep) / len(keep) if keep else float("nan")
    gr = sum(gref[tt] for tt in keep) / len(keep) if keep else float("nan")
    if a.short:  # a few minutes of flight: one excursion dominates the mean; shown, not checked
        print("      follower %d: mean g outside the faults %.2f m vs %.2f m fault-free" % (fid, gm, gr))
        return True
    return check("follower %d: mean g outside faults within 10 %% of fault-free" % fid, abs(gm - gr) <= 0.1 * gr,
                 "%.2f m vs %.2f m fault-free (%+.1f %%) over %d instants from %g s" % (
                     gm, gr, 100 * (gm - gr) / gr, len(keep), start))


def lost_decisions(run_dir, rounds, w, decided):
    """The bench's command_missed events by cause; during a flood, split by whether the
    follower's own log has that step's decision (decided: {id: steps}), i.e. whether the tick
    or the command was lost on the way."""
    causes = {}
    with open(os.path.join(run_dir, "events.csv")) as fp:
        for line in fp.read().splitlines()[1:]:
            tt, _, fid, text = line.split(",", 3)
            if "no command from follower" not in text:
                continue
            tt, fid = float(tt), int(fid)
            cause = "other"
            for t in rounds:
                kill = t.get("kill1" if fid == 1 else "kill2", -10)
                if kill <= tt < kill + 2:
                    cause = "follower down (SIGKILL, restart)"
            for _, f0, f1, _ in w.floods:
                if f0 <= tt <= (f1 if f1 is not None else float("inf")) + STEP_S:
                    cause = "forged flood: %s" % (
                        "decided, the command did not reach the bench" if round(tt / STEP_S) in decided[fid]
                        else "no decision (the tick did not reach the follower)")
            causes[cause] = causes.get(cause, 0) + 1
    return causes


def analyse(a, rounds, span, w, ref_dir, run_dir):
    m = json.load(open(os.path.join(run_dir, "metrics.json")))
    ref = json.load(open(os.path.join(ref_dir, "metrics.json")))
    g, gref = g_series(run_dir), g_series(ref_dir)
    print("\nexpectations (written before the run):")
    for k, what, must in EXPECT:
        print("  %-7s %s: %s" % (k, what, must))
    print("\nresults:")
    ok = check_resources(w)
    for f, fr in zip(m["followers"], ref["followers"]):
        fid = f["id"]
        steps, trans = step_lines(os.path.join(run_dir + ".followers", "follower%d.txt" % fid))
        print("      follower %d: %d decisions (fault-free %d), stale-leader decisions %d (fault-free %d)" % (
            fid, f["decisions"], fr["decisions"], f["stale_decisions"], fr["stale_decisions"]))
        for t in rounds:
            ok &= check_round(a, t, span, m, fid, steps, trans, g[fid], w.actions)
        ok &= check_flocking(a, rounds, span, w, f, fr, g[fid], gref[fid])
    lease_msgs = 2 * (2 * 5 / STEP_S + 1)  # genuine counters under the lease after a restart, 2 channels
    ok &= check_auth(m, sum(1 for t in rounds if "kill1" in t) * lease_msgs, "after follower 2's restart")
    # the tamper attack flips one signed byte, which may be in the inner state's own encoding
    tampered = m.get("attacks", {}).get("tamper", 0)
    ok &= check("log: every message decodes but tampered ones", m["undecodable"] <= tampered,
                "undecodable %d (tampered %d)" % (m["undecodable"], tampered))
    decided = {fid: {k for k, _ in step_lines(os.path.join(run_dir + ".followers", "follower%d.txt" % fid))[0]}
               for fid in (1, 2)}
    causes = lost_decisions(run_dir, rounds, w, decided)
    ok &= check("bench: no decision lost except while a follower was down",
                set(causes) <= {"follower down (SIGKILL, restart)"},
                "command_missed %d: %s" % (m["events"]["command_missed"], json.dumps(causes)))
    for proc, f0, f1, q in w.floods:
        print("      flood: %s, from %g to %s simulated s" % (proc.communicate()[0].strip(), f0, f1))
        for who, x in sorted(q.items(), key=str):
            print("      flood: %s's sockets: receive queue up to %d bytes (at %g s), %d datagrams dropped" % (
                who if who == "bench" else "follower %d" % who, x["max_queue_b"], x["t_max"], x["drops"] - x["drops0"]))
    print("      actions: %s" % ", ".join("%s at %g s (rc %d)" % (x["what"], x["t_s"], x["rc"]) for x in w.actions))
    return ok


def main():
    p = argparse.ArgumentParser()
    p.add_argument("build")
    p.add_argument("table")
    p.add_argument("state")
    p.add_argument("work")
    p.add_argument("--duration-s", type=float, default=3600)
    p.add_argument("--short", action="store_true")
    p.add_argument("--seed", type=int, default=3)
    p.add_argument("--flood-rate", type=int, default=10000)
    p.add_argument("--flood-s", type=float, default=30)
    p.add_argument("--sample-s", type=float, help="resources sampled this often (simulated s; 60, --short 10)")
    a = p.parse_args()
    a.keys = a.state
    if a.sample_s is None:
        a.sample_s = 10.0 if a.short else 60.0
    os.makedirs(a.work, exist_ok=True)
    rounds, span = schedule(a.short)
    locked = "unlocked (sanitizer build)" if sanitized(a.build) else "--lock-memory"
    print("soak: %g simulated s, seed %d, fault rounds at %s; followers %s" % (
        a.duration_s, a.seed, json.dumps(rounds), locked))
    ref = os.path.join(a.work, "ref")
    os.makedirs(ref + ".followers", exist_ok=True)
    subprocess.run(bench_cmd(a, ref, os.path.join(a.work, "ref.keys"), []), check=True, stdout=subprocess.DEVNULL)
    run = os.path.join(a.work, "soak")
    os.makedirs(run + ".followers", exist_ok=True)
    t_wall = time.time()
    b = subprocess.Popen(bench_cmd(a, run, a.state, faults_args(rounds, span), hold=True), stdin=subprocess.PIPE,
                         stdout=subprocess.PIPE, text=True)
    w = Watch(a, b, run + ".followers", rounds, span)
    th = threading.Thread(target=w.run, daemon=True)
    th.start()
    while b.poll() is None and th.is_alive():
        time.sleep(0.05)
    w.stop = True
    th.join()
    try:
        b.stdin.close()  # the bench holds no more (if the watcher stopped early)
    except BrokenPipeError:
        pass
    w.bench_out += b.stdout.readlines()
    rc = b.wait()
    print("".join(x for x in w.bench_out if x.startswith("flock-bench: ")), end="")
    for fl in w.floods:
        fl[0].wait()
    subprocess.run("rm -f %s/filler; mount -o remount,rw %s" % (a.state, a.state), shell=True)
    print("soak: bench exit %d after %.1f s wall" % (rc, time.time() - t_wall))
    json.dump(dict(samples=w.samples, actions=w.actions), open(os.path.join(a.work, "samples.json"), "w"), indent=1)
    ok = rc == 0 and analyse(a, rounds, span, w, ref, run)
    print("soak: %s" % ("all checks passed" if ok else "SOME CHECKS FAILED"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
