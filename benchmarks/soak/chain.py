#!/usr/bin/env python3
"""The on-aircraft chain in real time with link and process faults (docs/follower.md, "Faults
in flight"): for each of two followers flock-sim-autopilot (JSBSim, real time) -> MAVLink/UDP
-> flock-mavlink -> LCM -> flock-follower (spawned by flock-bench --realtime --external 1
--external 2, which flies the leader). Signed end to end, as flock-launch runs it (docs/security.md):
each aircraft's key pair is made first (flock-keygen, KEYS/aircraft<ID>), each bridge signs its
aircraft's state with its secret key (flock-mavlink --key; --lock-memory, as flock@.service runs
bridge and follower, but in a sanitizer build), the bench signs the leader's with a
key of the run's (--sign --key-dir KEYS), and each follower trusts the leader's key and its own
aircraft's and keeps its replay state in KEYS (--trust, --own-trust, --replay-state).
Between each simulated autopilot and its bridge sits a UDP relay of this script's own, which
drops every datagram both ways while a link fault lasts. Must run inside a private network
namespace (chain.sh makes it).

Faults (wall seconds from the start of each round; a round every --period-s, as many as fit
the flight) and what must happen, written down before the run:
  link 1 dropped 10 s at LINK1; link 2 dropped 120 s at LINK2: the bridge goes NO_LINK within
      3 s (its HEARTBEAT timeout) + 1 s, and COMMANDING again within 10 s of the link's return;
  bridge 1 SIGKILLed at KILLB, restarted 2 s later (Restart=on-failure): COMMANDING within 10 s
      of the restart; its new process signs with counters above its last (GPS time);
  follower 2 SIGKILLed by the bench at KILLF, restarted 2 s later: bridge 2 RELEASED within
      5 s (--cmd-timeout-s) + 2 s, COMMANDING again within 10 s + 2 lease spans (10 s: the
      genuine own states under the replay state's bound refused after a restart) of the restart;
  autopilot 1 rebooted at REBOOT1, silent 5 s (time_boot_ms from 0, its message rates
      forgotten): bridge 1 NO_LINK within 4 s, says the reboot within 7 s of the autopilot's
      return (it asks for the rates again within 5 s, RATE_REQ, and sees the reboot in the first
      telemetry), COMMANDING within 10 s of the return;
  autopilot 2 rebooted at REBOOT2, silent 1 s (under the link timeout): bridge 2 sends nothing
      that sets the roll once the stamped telemetry has been quiet 0.5 s (RELEASED, telemetry
      quiet), asks for the rates every second, says the reboot within 7 s of the return and
      sends no roll target at all (CHECKING) until the pre-flight check has passed again,
      COMMANDING within 10 s of the return;
  the leader's own signed messages replayed from KILLF + 2 s for 12 s (after follower 2's
      restart), then forged (spoof: an untrusted key; tamper: one byte flipped; unsigned) for
      10 s: every one refused with its reason, none accepted across the restarts;
  each aircraft's own signed states from just before its bridge's (1) or follower's (2) kill
      sent again 10 s after the bridge's restart and 4 s after the follower's: refused as
      replays by the follower and by the bench, which takes no genuine state for one.
Recorded: every bridge transition (timestamped here), each process's RSS, CPU and open fds
every minute, the bench's analysis (decisions, g, each follower's refusals by reason).

usage: chain.py BUILD TABLE SIM_AUTOPILOT WORKDIR [--duration-s S] [--period-s S] [--seed N]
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

from soaklib import check, check_auth, children_named, lock_memory_args, proc_sample

ORIGIN = "46.5197,6.6323,380"
URL = "udpm://239.255.76.67:7667?ttl=0"
LEASE_S = 5            # the followers' --replay-lease-s (the default)
LEADER_HZ, OWN_HZ = 1, 10  # signed messages per second on the leader's and the own channel (bound)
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


class LcmTap:
    """LCM's UDP multicast (URL), read and written here without the lcm module: a small message
    is one datagram, "LC02", a 32-bit sequence number, the channel, NUL, the data. Keeps the
    last KEEP signed states of each aircraft's own channel, to replay them later."""
    GROUP, PORT, KEEP = "239.255.76.67", 7667, 10

    def __init__(self):
        self.rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.rx.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.rx.bind(("", self.PORT))
        self.rx.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP,
                           socket.inet_aton(self.GROUP) + socket.inet_aton("127.0.0.1"))
        self.tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.tx.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
        self.tx.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
        self.tx.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, socket.inet_aton("127.0.0.1"))
        self.kept = {1: [], 2: []}
        self.seq = 0x40000000
        threading.Thread(target=self.read, daemon=True).start()

    def read(self):
        while True:
            data = self.rx.recv(65536)
            if not data.startswith(b"LC02"):
                continue
            ch, _, payload = data[8:].partition(b"\0")
            for i in (1, 2):
                if ch == b"FLOCK_STATE_%d" % i:
                    self.kept[i] = (self.kept[i] + [payload])[-self.KEEP:]

    def snapshot(self, i):
        return (i, list(self.kept[i]))

    def replay(self, snap):
        """Sends a snapshot's states again, each once; returns how many."""
        i, old = snap
        for payload in old:
            self.seq += 1
            self.tx.sendto(b"LC02" + self.seq.to_bytes(4, "big") + b"FLOCK_STATE_%d\0" % i + payload,
                           (self.GROUP, self.PORT))
        return len(old)


class Bridge:
    def __init__(self, a, i, port, t0, log, key):
        self.argv = [os.path.join(a.build, "tools/mavlink/flock-mavlink"), "--id", str(i), "--origin", ORIGIN,
                     "--udp-listen", "127.0.0.1:%d" % port, "--lcm-url", URL, "--max-runtime-s", str(a.duration_s + 60),
                     "--key", key] + lock_memory_args(a.build)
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
    subprocess.run([os.path.join(a.build, "tools/bench/flock-bench"), "run", "-t", a.table, "-s", str(a.seed),
                    "-d", "10", "-o", ref + ".lcmlog", "--analyze", ref, "--no-plot"], check=True,
                   stdout=subprocess.DEVNULL)
    with open(os.path.join(ref, "timeseries.csv")) as fp:
        r = next(csv.DictReader(fp))
    return {i: (r["x_m_%d" % i], r["y_m_%d" % i], r["heading_deg_%d" % i]) for i in (1, 2)}


def first(log, i, after, to_state=None, from_state=None, before=None):
    for t, b, line in log:
        m = TRANS.search(line)
        if b != i or not m or t < after or (before is not None and t > before):
            continue
        if (to_state is None or m.group(3) == to_state) and (from_state is None or m.group(2) == from_state):
            return t
    return None


def round_s(a):
    """How long a round of faults lasts, with the time to check what follows its last fault."""
    return max(a.link1 + 30, a.link2 + 130, a.kill_bridge + 12, a.kill_follower + 24 + 30, a.reboot1 + 20,
               a.reboot2 + 20)


def rounds(a):
    """Start of each round of faults (wall s): one every period_s while a whole round fits."""
    out, t = [], 0.0
    while t + round_s(a) <= a.duration_s:
        out.append(t)
        t += a.period_s
    return out


REBOOT_SILENT_S = {1: 5, 2: 1}


def at(r0, a):
    return dict(link1=r0 + a.link1, link2=r0 + a.link2, kb=r0 + a.kill_bridge, kf=r0 + a.kill_follower,
                reboot1=r0 + a.reboot1, reboot2=r0 + a.reboot2)


def sim_events(a, starts, i):
    """The simulated autopilot's reboots, each as a wait after the one before (its clock)."""
    out, last = [], 0.0
    for r0 in starts:
        t = at(r0, a)["reboot%d" % i]
        out.append("wait=%g/reboot=%g" % (t - last, REBOOT_SILENT_S[i]))
        last = t
    return ";".join(out)


def said_reboot(log, i, after):
    return next((t for t, b, line in log if b == i and t >= after and "the autopilot rebooted" in line), None)


def bench_faults(a, starts):
    out = []
    for r0 in starts:
        kf = at(r0, a)["kf"]
        for f in ("kill:2@%g-%g" % (kf, kf + 2), "replay@%g-%g" % (kf + 2, kf + 14),
                  "spoof@%g-%g" % (kf + 14, kf + 24), "tamper@%g-%g" % (kf + 14, kf + 24),
                  "unsigned@%g-%g" % (kf + 14, kf + 24)):
            out += ["--fault", f]
    return out


def since(t):
    return "at %s s" % (None if t is None else round(t, 1))


def sim_offsets(a, log):
    """Each simulated autopilot's clock against this script's: its clock starts once JSBSim is
    loaded, seconds after its process. The median, over the bridge's transitions, of the time
    the bridge logged one minus the time the autopilot received its STATUSTEXT (milliseconds of
    link delay apart)."""
    off = {}
    for i in (1, 2):
        try:
            texts = json.load(open(os.path.join(a.work, "sim%d.json" % i)))["statustext"]
        except (OSError, ValueError, KeyError):
            off[i] = 0.0
            continue
        said = [(t, m.group(4).split(" (mode ")[0]) for t, b, line in log if b == i for m in [TRANS.search(line)] if m]
        d, k = [], 0
        for t, text in said:
            while k < len(texts) and texts[k]["text"] != text:
                k += 1
            if k < len(texts):
                d.append(t - texts[k]["t"])
                k += 1
        off[i] = sorted(d)[len(d) // 2] if d else 0.0
    return off


def check_round(log, r0, a, off):
    ok = True
    t = at(r0, a)
    for i, t0, span in ((1, t["link1"], 10), (2, t["link2"], 120)):
        x = first(log, i, t0, "NO_LINK")
        ok &= check("bridge %d: NO_LINK within 4 s of the link dropped at %g s" % (i, t0),
                    x is not None and x - t0 <= 4, since(x))
        x = first(log, i, t0 + span, "COMMANDING")
        ok &= check("bridge %d: COMMANDING within 10 s of the link back at %g s" % (i, t0 + span),
                    x is not None and x - (t0 + span) <= 10, since(x))
    for i in (1, 2):
        r = t["reboot%d" % i] + off[i]  # on this script's clock
        back = r + REBOOT_SILENT_S[i]
        if i == 1:
            x = first(log, 1, r, "NO_LINK")
            ok &= check("autopilot 1 rebooted at %.1f s (5 s): bridge 1 NO_LINK within 4 s" % r,
                        x is not None and x - r <= 4, since(x))
        if i == 2:
            x = next((tt for tt, b, line in log if b == 2 and tt >= r and "RELEASED (telemetry quiet)" in line), None)
            ok &= check("autopilot 2 rebooted at %.1f s (1 s): bridge 2 RELEASED (telemetry quiet) within 1.5 s "
                        "(0.5 s without stamped telemetry + 1 s for two processes on a loaded machine)" % r,
                        x is not None and x - r <= 1.5, since(x))
        x = said_reboot(log, i, r)
        ok &= check("autopilot %d back at %.1f s: bridge %d says the reboot within 7 s" % (i, back, i),
                    x is not None and x - back <= 7, since(x))
        y = first(log, i, x if x is not None else back, "COMMANDING")
        ok &= check("autopilot %d back at %.1f s: bridge %d COMMANDING within 10 s" % (i, back, i),
                    y is not None and y - back <= 10, since(y))
    x = first(log, 1, t["kb"] + 2, "COMMANDING")
    ok &= check("bridge 1 restarted at %g s: COMMANDING within 10 s" % (t["kb"] + 2),
                x is not None and x - (t["kb"] + 2) <= 10, since(x))
    x = first(log, 2, t["kf"], "RELEASED")
    ok &= check("follower 2 killed at %g s: bridge 2 RELEASED within 7 s" % t["kf"],
                x is not None and x - t["kf"] <= 7, since(x))
    x = first(log, 2, t["kf"] + 2, "COMMANDING")
    ok &= check("follower 2 restarted at %g s: bridge 2 COMMANDING within 20 s" % (t["kf"] + 2),
                x is not None and x - (t["kf"] + 2) <= 20, since(x))
    return ok


def check_reboots(a):
    """From each simulated autopilot's own record: after every reboot, no roll target at all
    (not even a release's wings level) until the bridge said the pre-flight check passed."""
    ok = True
    for i in (1, 2):
        try:
            sim = json.load(open(os.path.join(a.work, "sim%d.json" % i)))
        except (OSError, ValueError):
            ok &= check("autopilot %d: its record" % i, False, "no sim%d.json" % i)
            continue
        for r in sim["reboots"]:
            up = r.get("up_t")
            passed = next((s["t"] for s in sim["statustext"] if up is not None and s["t"] >= up and
                           "pre-flight check passed" in s["text"]), None)
            got = [x for x in sim["attitude_targets"] if up is not None and up <= x["t"] < (passed or 1e9)]
            ok &= check("autopilot %d back at %.1f s (its clock): no roll target until the check passed" % (
                i, up or -1), up is not None and passed is not None and not got,
                "check passed %.1f s after the return, %d targets before (%.1f s of them)" % (
                    (passed or -1) - (up or 0), len(got), got[-1]["t"] - got[0]["t"] if got else 0.0))
    return ok


def check_resources(samples):
    ok = True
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
        if len(late) >= 2 and name.startswith("sim"):
            # the test double keeps its whole track and every command in memory for its log
            print("      %s pid %d: RSS %+.2f %% after its first 5 min (its record; not flock's)" % (
                name, pid, 100.0 * (max(late) - late[0]) / late[0]))
        elif len(late) >= 2:
            gr = (max(late) - late[0]) / late[0]
            ok &= check("%s pid %d: RSS growth after its first 5 min < 1 %%" % (name, pid), gr < 0.01,
                        "%+.2f %% (%d -> max %d kB over %d samples)" % (100 * gr, late[0], max(late), len(late)))
    return ok


def analyse(a, log, samples, relays, starts):
    print("\nbridge transitions:")
    for t, i, line in log:
        if TRANS.search(line) or "exit" in line:
            print("  %7.1f s  %s" % (t, line))
    print("\nresults:")
    ok = True
    off = sim_offsets(a, log)
    print("      the autopilots' clocks: %s s behind this script's" % {i: round(x, 2) for i, x in off.items()})
    for r0 in starts:
        ok &= check_round(log, r0, a, off)
    ok &= check_reboots(a)
    ok &= check_resources(samples)
    print("      relays dropped %s datagrams" % [r.dropped for r in relays])
    return ok


def check_bench(a, run, starts, bench_out, replayed):
    try:
        m = json.load(open(os.path.join(run, "metrics.json")))
    except (OSError, ValueError):
        return check("bench analysis", False, "no metrics.json")
    for f in m["followers"]:
        print("      follower %d: %d decisions, recovery %s s, mean g after recovery %s m, stale decisions %d, auth %s" % (
            f["id"], f["decisions"], f["recovery_s"], f["mean_g_after_recovery_m"], f["stale_decisions"],
            json.dumps(f["auth"])))
    print("      bench events: %s, attacks sent: %s" % (json.dumps(m["events"]), json.dumps(m.get("attacks", {}))))
    # 2 lease spans of genuine messages per restart: the leader's at the bench's rate and the
    # own aircraft's at its bridge's (ATTITUDE / GLOBAL_POSITION_INT, a few per step)
    ok = check_auth(m, len(starts) * 2 * LEASE_S * (LEADER_HZ + OWN_HZ), "after the restarts", replayed)
    refused = re.search(r"(\d+) real aircraft states refused", bench_out)
    n = int(refused.group(1)) if refused else None
    ok &= check("bench: the aircraft's replayed own states refused, no genuine one",
                n == sum(replayed.values()), "%s refused, %d replayed" % (n, sum(replayed.values())))
    return ok


def make_keys(a, keys):
    os.makedirs(keys, mode=0o700, exist_ok=True)
    for i in (1, 2):
        subprocess.run([os.path.join(a.build, "tools/keygen/flock-keygen"), os.path.join(keys, "aircraft%d" % i)],
                       check=True, stdout=subprocess.DEVNULL)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("build")
    p.add_argument("table")
    p.add_argument("sim")
    p.add_argument("work")
    p.add_argument("--duration-s", type=float, default=420)
    p.add_argument("--period-s", type=float, default=900, help="a round of faults this often")
    p.add_argument("--seed", type=int, default=35)
    p.add_argument("--link1", type=float, default=60)
    p.add_argument("--link2", type=float, default=120)
    p.add_argument("--kill-bridge", type=float, default=300)
    p.add_argument("--kill-follower", type=float, default=360)
    p.add_argument("--reboot1", type=float, default=200)
    p.add_argument("--reboot2", type=float, default=270)
    a = p.parse_args()
    os.makedirs(a.work, exist_ok=True)
    keys = os.path.join(a.work, "keys")
    make_keys(a, keys)
    starts = rounds(a)
    print("chain: %g s real time, rounds of faults at %s s" % (a.duration_s, starts))
    pos = start_positions(a)
    t0 = time.time()
    log, samples = [], []
    relays = {i: Relay(14650 + 10 * i, 14550 + 10 * i) for i in (1, 2)}
    tap = LcmTap()
    bridges = {i: Bridge(a, i, 14550 + 10 * i, t0, log, os.path.join(keys, "aircraft%d.key" % i)) for i in (1, 2)}
    sims = {i: subprocess.Popen([a.sim, "--out", "127.0.0.1:%d" % (14650 + 10 * i), "--origin", ORIGIN,
                                 "--x", pos[i][0], "--y", pos[i][1], "--heading-deg", pos[i][2],
                                 "--altitude", str(200 + 30 * (i - 1)), "--mode", "FBWA", "--pilot", "1:GUIDED",
                                 "--duration-s", str(a.duration_s + 20), "--events", sim_events(a, starts, i),
                                 "--log", os.path.join(a.work, "sim%d.json" % i)],
                                stdout=subprocess.DEVNULL, stderr=open(os.path.join(a.work, "sim%d.txt" % i), "w"))
            for i in (1, 2)}
    run = os.path.join(a.work, "run")
    os.makedirs(run + ".followers", exist_ok=True)
    bench_txt = os.path.join(a.work, "bench.txt")
    bench = subprocess.Popen([os.path.join(a.build, "tools/bench/flock-bench"), "run", "--realtime", "--no-netns",
                              "--lcm-url", URL, "--external", "1", "--external", "2", "-t", a.table,
                              "-s", str(a.seed), "-d", str(a.duration_s), "-o", run + ".lcmlog", "--analyze", run,
                              "--no-plot", "--follower-log-dir", run + ".followers", "--sign", "--key-dir", keys]
                             + ["--follower-arg=" + x for x in lock_memory_args(a.build)] + bench_faults(a, starts),
                             stdout=open(bench_txt, "w"), stderr=subprocess.STDOUT)
    todo, snaps, replayed = [], {}, {1: 0, 2: 0}

    def snap(i, key):
        snaps[key] = tap.snapshot(i)

    def resend(i, key):
        replayed[i] += tap.replay(snaps.pop(key))

    for r0 in starts:
        t = at(r0, a)
        # each aircraft's own signed states from just before its bridge's or follower's kill,
        # sent again after the restart (and after the bridge's new process has sent its own)
        todo += [(t["kb"] - 0.5, lambda r0=r0: snap(1, r0)), (t["kb"] + 12, lambda r0=r0: resend(1, r0)),
                 (t["kf"] - 0.5, lambda r0=r0: snap(2, r0)), (t["kf"] + 6, lambda r0=r0: resend(2, r0))]
        todo += [(t["link1"], lambda: setattr(relays[1], "drop", True)),
                 (t["link1"] + 10, lambda: setattr(relays[1], "drop", False)),
                 (t["link2"], lambda: setattr(relays[2], "drop", True)),
                 (t["link2"] + 120, lambda: setattr(relays[2], "drop", False)),
                 (t["kb"], lambda: bridges[1].proc.send_signal(signal.SIGKILL)),
                 (t["kb"] + 2, lambda: bridges[1].start())]
    todo.sort(key=lambda x: x[0])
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
    ok = analyse(a, log, samples, relays.values(), starts)
    ok &= check("bench: exit 0", bench.returncode == 0, "exit %d" % bench.returncode)
    print("      own states replayed after the restarts: %s" % json.dumps(replayed))
    ok &= check_bench(a, run, starts, open(bench_txt).read(), replayed)
    print("chain: %s" % ("all checks passed" if ok else "SOME CHECKS FAILED"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
