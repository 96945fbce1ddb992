#!/usr/bin/env python3
"""The on-aircraft chain in real time with link and process faults (docs/follower.md, "Faults
in flight"): for each of two followers flock-sim-autopilot (JSBSim, real time) -> MAVLink/UDP
-> flock-mavlink -> LCM -> flock-follower (spawned by flock-bench --realtime --external 1
--external 2, which flies the leader). Unsigned: flock-bench refuses --sign with --external
(a real aircraft signs its own state; the lock-step soak, soak.py, covers signed state).
Between each simulated autopilot and its bridge sits a UDP relay of this script's own, which
drops every datagram both ways while a link fault lasts. Must run inside a private network
namespace (chain.sh makes it).

Faults (wall seconds from the start) and what must happen, written down before the run:
  link 1 dropped 10 s at LINK1; link 2 dropped 120 s at LINK2: the bridge goes NO_LINK within
      3 s (its HEARTBEAT timeout) + 1 s, and COMMANDING again within 10 s of the link's return;
  bridge 1 SIGKILLed at KILLB, restarted 2 s later (Restart=on-failure): COMMANDING within 10 s
      of the restart;
  follower 2 SIGKILLed by the bench at KILLF, restarted 2 s later: bridge 2 RELEASED within
      5 s (--cmd-timeout-s) + 2 s, COMMANDING again within 10 s of the restart.
Recorded: every bridge transition (timestamped here), each process's RSS, CPU and open fds
every minute, the bench's analysis (decisions, g).

usage: chain.py BUILD TABLE SIM_AUTOPILOT WORKDIR [--duration-s S] [--seed N]
"""
import argparse
import csv
import json
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time

ORIGIN = "46.5197,6.6323,380"
URL = "udpm://239.255.76.67:7667?ttl=0"
TRANS = re.compile(r"flock-mavlink\[(\d+)\]: (\w+) -> (\w+): (.*)")


class Relay:
    """UDP between a simulated autopilot (which sends to port) and its bridge (at bridge_port)."""

    def __init__(self, port, bridge_port):
        self.a = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.a.bind(("127.0.0.1", port))
        self.b = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.b.bind(("127.0.0.1", 0))
        self.bridge = ("127.0.0.1", bridge_port)
        self.sim = None
        self.drop = False
        self.dropped = 0
        for f in (self.up, self.down):
            threading.Thread(target=f, daemon=True).start()

    def up(self):
        while True:
            try:  # a dead bridge's port answers with ICMP: the next call raises, and goes on
                data, self.sim = self.a.recvfrom(65536)
                if self.drop:
                    self.dropped += 1
                else:
                    self.b.sendto(data, self.bridge)
            except OSError:
                continue

    def down(self):
        while True:
            try:
                data, _ = self.b.recvfrom(65536)
                if self.drop or self.sim is None:
                    self.dropped += 1
                else:
                    self.a.sendto(data, self.sim)
            except OSError:
                continue


class Bridge:
    def __init__(self, a, i, port, t0, log):
        self.argv = [os.path.join(a.build, "tools/mavlink/flock-mavlink"), "--id", str(i), "--origin", ORIGIN,
                     "--udp-listen", "127.0.0.1:%d" % port, "--lcm-url", URL, "--max-runtime-s", str(a.duration_s + 60)]
        self.i, self.t0, self.log = i, t0, log
        self.proc = None
        self.start()

    def start(self):
        self.proc = subprocess.Popen(self.argv, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
        threading.Thread(target=self.read, args=(self.proc,), daemon=True).start()

    def read(self, proc):
        for line in proc.stderr:
            t = time.time() - self.t0
            self.log.append((t, self.i, line.rstrip()))


def start_positions(a):
    ref = os.path.join(a.work, "ref")
    subprocess.run([os.path.join(a.build, "tools/hil/flock-bench"), "run", "-t", a.table, "-s", str(a.seed),
                    "-d", "10", "-o", ref + ".lcmlog", "--analyze", ref, "--no-plot"], check=True,
                   stdout=subprocess.DEVNULL)
    with open(os.path.join(ref, "timeseries.csv")) as fp:
        r = next(csv.DictReader(fp))
    return {i: (r["x_m_%d" % i], r["y_m_%d" % i], r["heading_deg_%d" % i]) for i in (1, 2)}


def proc_sample(pid):
    try:
        with open("/proc/%d/stat" % pid) as fp:
            f = fp.read().rsplit(")", 1)[1].split()
        with open("/proc/%d/status" % pid) as fp:
            rss = int(re.search(r"VmRSS:\s+(\d+)", fp.read()).group(1))
        return dict(pid=pid, cpu_s=(int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK"), rss_kb=rss,
                    fds=len(os.listdir("/proc/%d/fd" % pid)))
    except (OSError, AttributeError, IndexError, ValueError):
        return None


def children_named(parent, name):
    out = {}
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open("/proc/%s/stat" % pid) as fp:
                if int(fp.read().rsplit(")", 1)[1].split()[1]) != parent:
                    continue
            with open("/proc/%s/cmdline" % pid, "rb") as fp:
                argv = fp.read().split(b"\0")
            if argv[0].endswith(name.encode()):
                out[int(argv[argv.index(b"--id") + 1])] = int(pid)
        except (OSError, ValueError, IndexError):
            continue
    return out


def check(name, ok, figure):
    print("%s  %-66s %s" % ("PASS" if ok else "FAIL", name, figure))
    return ok


def first(log, i, after, to_state=None, from_state=None, before=None):
    for t, b, line in log:
        m = TRANS.search(line)
        if b != i or not m or t < after or (before is not None and t > before):
            continue
        if (to_state is None or m.group(3) == to_state) and (from_state is None or m.group(2) == from_state):
            return t
    return None


def analyse(a, log, samples, relays):
    ok = True
    L1, L2, KB, KF = a.link1, a.link2, a.kill_bridge, a.kill_follower
    print("\nbridge transitions:")
    for t, i, line in log:
        if TRANS.search(line) or "exit" in line:
            print("  %7.1f s  %s" % (t, line))
    print("\nresults:")
    for i, t0, span in ((1, L1, 10), (2, L2, 120)):
        t = first(log, i, t0, "NO_LINK")
        ok &= check("bridge %d: NO_LINK within 4 s of the link dropped at %g s" % (i, t0),
                    t is not None and t - t0 <= 4, "at %s s" % (None if t is None else round(t, 1)))
        t = first(log, i, t0 + span, "COMMANDING")
        ok &= check("bridge %d: COMMANDING within 10 s of the link back at %g s" % (i, t0 + span),
                    t is not None and t - (t0 + span) <= 10, "at %s s" % (None if t is None else round(t, 1)))
    t = first(log, 1, KB + 2, "COMMANDING")
    ok &= check("bridge 1 restarted at %g s: COMMANDING within 10 s" % (KB + 2),
                t is not None and t - (KB + 2) <= 10, "at %s s" % (None if t is None else round(t, 1)))
    t = first(log, 2, KF, "RELEASED")
    ok &= check("follower 2 killed at %g s: bridge 2 RELEASED within 7 s" % KF,
                t is not None and t - KF <= 7, "at %s s" % (None if t is None else round(t, 1)))
    t = first(log, 2, KF + 2, "COMMANDING")
    ok &= check("follower 2 restarted at %g s: bridge 2 COMMANDING within 10 s" % (KF + 2),
                t is not None and t - (KF + 2) <= 10, "at %s s" % (None if t is None else round(t, 1)))
    by = {}
    for s in samples:
        for name, p in s["procs"].items():
            if p:
                by.setdefault((name, p["pid"]), []).append((s["t"], p))
    for (name, pid), rows in sorted(by.items()):
        fds = sorted({p["fds"] for _, p in rows[1:]})
        rss = [p["rss_kb"] for _, p in rows]
        cpu = rows[-1][1]["cpu_s"] - rows[0][1]["cpu_s"]
        wall = rows[-1][0] - rows[0][0]
        print("      %-10s pid %6d: %2d samples, RSS %d -> %d kB (max %d), fds %s, CPU %.1f s over %.0f s (%.1f %% of a core)"
              % (name, pid, len(rows), rss[0], rss[-1], max(rss), fds, cpu, wall, 100 * cpu / wall if wall else 0))
        ok &= check("%s pid %d: open fds constant after its first minute" % (name, pid), len(fds) <= 1, "%s" % fds)
        late = [p["rss_kb"] for t, p in rows if t >= rows[0][0] + 300]
        if len(late) >= 2:
            gr = (max(late) - late[0]) / late[0]
            ok &= check("%s pid %d: RSS growth after its first 5 min < 1 %%" % (name, pid), gr < 0.01,
                        "%+.2f %% (%d -> max %d kB over %d samples)" % (100 * gr, late[0], max(late), len(late)))
    print("      relays dropped %s datagrams" % [r.dropped for r in relays])
    return ok


def main():
    p = argparse.ArgumentParser()
    p.add_argument("build")
    p.add_argument("table")
    p.add_argument("sim")
    p.add_argument("work")
    p.add_argument("--duration-s", type=float, default=420)
    p.add_argument("--seed", type=int, default=35)
    p.add_argument("--link1", type=float, default=60)
    p.add_argument("--link2", type=float, default=120)
    p.add_argument("--kill-bridge", type=float, default=300)
    p.add_argument("--kill-follower", type=float, default=360)
    a = p.parse_args()
    os.makedirs(a.work, exist_ok=True)
    pos = start_positions(a)
    t0 = time.time()
    log, samples = [], []
    relays = {i: Relay(14650 + 10 * i, 14550 + 10 * i) for i in (1, 2)}
    bridges = {i: Bridge(a, i, 14550 + 10 * i, t0, log) for i in (1, 2)}
    sims = {i: subprocess.Popen([a.sim, "--out", "127.0.0.1:%d" % (14650 + 10 * i), "--origin", ORIGIN,
                                 "--x", pos[i][0], "--y", pos[i][1], "--heading-deg", pos[i][2],
                                 "--altitude", str(200 + 30 * (i - 1)), "--mode", "FBWA", "--pilot", "1:GUIDED",
                                 "--duration-s", str(a.duration_s + 20)],
                                stdout=subprocess.DEVNULL, stderr=open(os.path.join(a.work, "sim%d.txt" % i), "w"))
            for i in (1, 2)}
    run = os.path.join(a.work, "run")
    os.makedirs(run + ".followers", exist_ok=True)
    bench = subprocess.Popen([os.path.join(a.build, "tools/hil/flock-bench"), "run", "--realtime", "--no-netns",
                              "--lcm-url", URL, "--external", "1", "--external", "2", "-t", a.table,
                              "-s", str(a.seed), "-d", str(a.duration_s), "-o", run + ".lcmlog", "--analyze", run,
                              "--no-plot", "--follower-log-dir", run + ".followers",
                              "--fault", "kill:2@%g-%g" % (a.kill_follower, a.kill_follower + 2)],
                             stdout=open(os.path.join(a.work, "bench.txt"), "w"), stderr=subprocess.STDOUT)
    todo = [(a.link1, lambda: setattr(relays[1], "drop", True)), (a.link1 + 10, lambda: setattr(relays[1], "drop", False)),
            (a.link2, lambda: setattr(relays[2], "drop", True)), (a.link2 + 120, lambda: setattr(relays[2], "drop", False)),
            (a.kill_bridge, lambda: bridges[1].proc.send_signal(signal.SIGKILL)),
            (a.kill_bridge + 2, lambda: bridges[1].start())]
    next_sample = 0.0
    while bench.poll() is None:
        t = time.time() - t0
        while todo and t >= todo[0][0]:
            todo.pop(0)[1]()
        if t >= next_sample:
            procs = {"bridge%d" % i: proc_sample(b.proc.pid) for i, b in bridges.items()}
            procs.update({"sim%d" % i: proc_sample(s.pid) for i, s in sims.items()})
            procs.update({"follower%d" % i: proc_sample(pid) for i, pid in children_named(bench.pid, "flock-follower").items()})
            samples.append(dict(t=t, procs=procs))
            next_sample += 60.0
        time.sleep(0.05)
    for s in sims.values():
        s.terminate()
    for b in bridges.values():
        b.proc.terminate()
    for s in sims.values():
        s.wait()
    for b in bridges.values():
        b.proc.wait()
    time.sleep(0.5)
    print("chain: bench exit %d after %.0f s" % (bench.returncode, time.time() - t0))
    json.dump(dict(samples=samples, log=log), open(os.path.join(a.work, "chain.json"), "w"), indent=1)
    ok = bench.returncode == 0 and analyse(a, log, samples, relays.values())
    try:
        m = json.load(open(os.path.join(run, "metrics.json")))
        for f in m["followers"]:
            print("      follower %d: %d decisions, recovery %s s, mean g after recovery %s m, stale decisions %d" % (
                f["id"], f["decisions"], f["recovery_s"], f["mean_g_after_recovery_m"], f["stale_decisions"]))
        print("      bench events: %s" % json.dumps(m["events"]))
    except (OSError, ValueError, KeyError):
        ok = check("bench analysis", False, "no metrics.json")
    print("chain: %s" % ("all checks passed" if ok else "SOME CHECKS FAILED"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
