"""flock-fit-leader (python/flock/fit_leader.py): a known command chain is recovered from
an LCM log written with LCM's own Python EventLog (plain and signed state messages, another
aircraft beside the leader, noisy setpoints sampled faster than the step), from a real-format
DataFlash log (tests/rollid/dflog.py) and from a CSV; the counts equal the chain's own tally and
every row is within the sampling error; flockgen reads the fragment; a flock-bench log fits; every
bad log is refused with one line and exit status 2.

The bound: with N_c transitions from command c and true probability p, the estimate differs from
p by at most 4 sqrt(p (1 - p) / N_c) + s / (N_c + s) (four standard errors of the frequency plus
the largest shift the prior of strength s can make), for a fixed seed.

Environment (tests/fit-leader/CMakeLists.txt): FIT_LEADER, the build tree's flock-fit-leader;
FLOCKGEN and FLOCK_BENCH where built."""
import math
import os
import struct
import subprocess
import tempfile
import tomllib
import unittest

import numpy as np

import dflog  # tests/rollid, on PYTHONPATH (tests/fit-leader/CMakeLists.txt)
import lcm
from flock.lcmtypes import aircraft_state_t, signed_state_t, target_state_t

TOOL = os.environ["FIT_LEADER"]

C = np.arange(-30.0, 31.0, 10.0)  # the paper's command set, deg
TRUE = np.array([[0.0, 0.6, 0.4], [0.2, 0.5, 0.3], [0.25, 0.6, 0.15], [0.2, 0.6, 0.2],
                 [0.15, 0.6, 0.25], [0.3, 0.5, 0.2], [0.4, 0.6, 0.0]])
LEADER = 3


def chain(n, seed, start=3):
    rng = np.random.default_rng(seed)
    idx = [start]
    for _ in range(n):
        c = idx[-1]
        idx.append(c + int(rng.choice([-1, 0, 1], p=TRUE[c])))
    return np.array(idx)


def tally(*chains):
    counts = np.zeros((7, 3), dtype=int)
    for ch in chains:
        for a, b in zip(ch[:-1], ch[1:]):
            d = int(np.clip(b - a, -1, 1))
            counts[a, d + 1] += 1
    return counts


def state(t_us, cmd_deg, aircraft=LEADER, valid=None):
    m = aircraft_state_t()
    m.utime, m.aircraft_id, m.seq = int(t_us), aircraft, 0
    m.roll_cmd_rad = math.radians(cmd_deg)
    m.valid = aircraft_state_t.VALID_ALL if valid is None else valid
    return m


def signed(m):
    s = signed_state_t()
    s.key_id, s.sender_id, s.counter, s.utime = 1, m.aircraft_id, 1, m.utime
    s.state = m.encode()
    s.state_len = len(s.state)
    s.signature = bytes(64)
    return s


def write_lcm(path, events):
    """events: (utime, channel, message or bytes)."""
    log = lcm.EventLog(path, "w", overwrite=True)
    for t, ch, m in events:
        log.write_event(int(t), ch, m if isinstance(m, bytes) else m.encode())
    log.close()


def leader_events(idx, seed, t0=100.0, per_step=4, sign=False, noise=3.0):
    """The leader's state every 2 s / per_step with the setpoint of its command plus noise, and
    another aircraft (id 1) and the target beside it."""
    rng = np.random.default_rng(seed)
    ev = []
    for k, c in enumerate(idx):
        for j in range(per_step):
            t_us = round((t0 + 2.0 * k + 2.0 * j / per_step) * 1e6)
            m = state(t_us, C[c] + rng.uniform(-noise, noise))
            ev.append((t_us, "FLOCK_STATE_%d" % LEADER, signed(m) if sign else m))
            ev.append((t_us, "FLOCK_STATE_1", state(t_us, 20.0, aircraft=1)))
            if j == 0:
                tg = target_state_t()
                tg.utime = t_us
                ev.append((t_us, "FLOCK_TARGET", tg))
    return ev


def run_tool(*args):
    return subprocess.run([TOOL] + [str(a) for a in args], capture_output=True, text=True, timeout=120)


def read_fragment(path):
    with open(path, "rb") as f:
        return np.array(tomllib.load(f)["leader"]["command_transitions"])


def printed_counts(stdout):
    rows = []
    for line in stdout.splitlines()[1:8]:
        f = line.split()
        rows.append([int(f[2]), int(f[3]), int(f[4])])
    return np.array(rows)


class FitLeader(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.d = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def p(self, name):
        return os.path.join(self.d, name)

    def check_recovered(self, r, want_counts, out):
        self.assertEqual(r.returncode, 0, r.stderr)
        np.testing.assert_array_equal(printed_counts(r.stdout), want_counts)
        rows = read_fragment(out)
        n = want_counts.sum(axis=1)
        bound = 4 * np.sqrt(TRUE * (1 - TRUE) / n[:, None]) + 2.0 / (n[:, None] + 2.0)
        err = np.abs(rows - TRUE)
        self.assertTrue((err <= bound).all(), "rows %s\nerrors %s\nbound %s" % (rows, err, bound))
        self.assertEqual(rows[0, 0], 0.0)
        self.assertEqual(rows[6, 2], 0.0)
        np.testing.assert_allclose(rows.sum(axis=1), 1.0, rtol=0, atol=1e-12)
        return rows

    def test_lcm_plain_and_signed(self):
        a, b = chain(2500, 11), chain(1500, 12, start=5)
        write_lcm(self.p("a.lcmlog"), leader_events(a, 1))
        write_lcm(self.p("b.lcmlog"), leader_events(b, 2, t0=7.0, sign=True))
        out = self.p("fit.toml")
        r = run_tool("lcm", self.p("a.lcmlog"), self.p("b.lcmlog"), "--id", LEADER, "-o", out)
        self.check_recovered(r, tally(a, b), out)
        self.assertIn("pooled: 4000 transitions", r.stdout)
        self.assertIn("0 jumps", r.stdout)
        flockgen = os.environ.get("FLOCKGEN")
        if flockgen:  # flockgen takes the fragment as it is
            cfg = subprocess.run([flockgen, "--preset", "tiny", "-c", out, "--print-config"], capture_output=True,
                                 text=True, timeout=60)
            self.assertEqual(cfg.returncode, 0, cfg.stderr)
            got = np.array(tomllib.loads(cfg.stdout)["leader"]["command_transitions"])
            np.testing.assert_array_equal(got, read_fragment(out))

    def test_dataflash(self):
        idx = chain(3000, 21)
        rng = np.random.default_rng(5)
        t = 5.0 + np.arange(len(idx) * 20) * 0.1  # ATT at 10 Hz
        sp = C[np.repeat(idx, 20)] + rng.uniform(-2, 2, t.size)
        dflog.write_log(self.p("a.bin"), t, sp, sp)
        out = self.p("fit.toml")
        self.check_recovered(run_tool("dataflash", self.p("a.bin"), "-o", out), tally(idx), out)

    def test_csv_and_jumps(self):
        idx = chain(3000, 31)
        out = self.p("fit.toml")
        with open(self.p("a.csv"), "w") as f:
            f.write("# commands every 2 s, sampled at 1 Hz\ntime_s,roll_setpoint_rad\n")
            for k, c in enumerate(idx):
                for j in range(2):
                    f.write("%.3f,%.9f\n" % (2.0 * k + j, math.radians(C[c])))
        self.check_recovered(run_tool("csv", self.p("a.csv"), "-o", out), tally(idx), out)
        # Jumps of two steps are reported and filed as one step in their direction.
        seq = [3, 3, 5, 5, 3, 3, 4, 6, 6, 4] * 5
        with open(self.p("j.csv"), "w") as f:
            f.write("time_s,roll_setpoint_deg,roll_deg\n")
            for k, c in enumerate(seq):
                f.write("%d,%g,0\n" % (2 * k, C[c]))
        r = run_tool("csv", self.p("j.csv"), "-o", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("; 20 jumps of 2+ steps filed as one step", r.stdout)
        np.testing.assert_array_equal(printed_counts(r.stdout), tally(np.array(seq)))

    def test_prior(self):
        # A command never seen gets the pooled frequencies; strength 0 gives the plain frequencies.
        seq = [3, 3, 4, 4, 3] * 10
        with open(self.p("p.csv"), "w") as f:
            f.write("time_s,roll_setpoint_deg\n")
            for k, c in enumerate(seq):
                f.write("%d,%g\n" % (2 * k, C[c]))
        out = self.p("fit.toml")
        r = run_tool("csv", self.p("p.csv"), "-o", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        counts = tally(np.array(seq))
        pooled = counts.sum(axis=0) / counts.sum()
        rows = read_fragment(out)
        np.testing.assert_allclose(rows[1], pooled, rtol=0, atol=1e-12)
        want3 = (counts[3] + 2.0 * pooled) / (counts[3].sum() + 2.0)
        np.testing.assert_allclose(rows[3], want3, rtol=0, atol=1e-12)
        np.testing.assert_allclose(rows[0], [0, pooled[1], pooled[2]] / pooled[1:].sum(), rtol=0, atol=1e-12)
        r = run_tool("csv", self.p("p.csv"), "-o", out, "--prior-strength", 0)
        np.testing.assert_allclose(read_fragment(out)[4], counts[4] / counts[4].sum(), rtol=0, atol=1e-12)

    def test_bench_log(self):
        flockgen, bench = os.environ.get("FLOCKGEN"), os.environ.get("FLOCK_BENCH")
        if not (flockgen and bench):
            self.skipTest("FLOCKGEN and FLOCK_BENCH not given")
        h5 = self.p("p.h5")
        subprocess.run([flockgen, "--preset", "tiny", "-q", "-o", h5], check=True, timeout=120)
        log = self.p("bench.lcmlog")
        subprocess.run([bench, "run", "-t", self.p("p.flkt"), "-s", "101", "-d", "60", "-c", "pursuit", "-o", log,
                        "--no-plot"], check=True, capture_output=True, timeout=120)
        r = run_tool("lcm", log, "--id", 0, "-o", self.p("fit.toml"), "--min-transitions", 10)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("pooled: 30 transitions", r.stdout)
        self.assertEqual(read_fragment(self.p("fit.toml")).shape, (7, 3))
        # The command set of the table: its integers times its step, wings level exactly 0
        # (rebuilt as float32 first + i steps it read -1.70755e-06) in the report and the TOML.
        table = self.p("p.flkt")
        r = run_tool("lcm", log, "--id", 0, "-o", self.p("t.toml"), "--min-transitions", 10, "--table", table)
        self.assertEqual(r.returncode, 0, r.stderr)
        labels = [line.split()[0] for line in r.stdout.splitlines()[1:8]]
        self.assertEqual(labels, ["-30", "-20", "-10", "+0", "+10", "+20", "+30"], r.stdout)
        with open(self.p("t.toml")) as f:
            toml = f.read()
        self.assertIn("commands -30 + 10 * i deg", toml)
        self.assertIn("# 0 deg", toml)
        self.assertNotIn("e-0", toml)
        # A damaged or cut table is refused (its CRC and size are checked), not read.
        with open(table, "rb") as f:
            data = bytearray(f.read())
        data[len(data) // 2] ^= 0x40
        with open(self.p("bad.flkt"), "wb") as f:
            f.write(data)
        self.refused("CRC-32 mismatch", "lcm", log, "--table", self.p("bad.flkt"))
        with open(self.p("cut.flkt"), "wb") as f:
            f.write(data[:-100])
        self.refused("but the header says", "lcm", log, "--table", self.p("cut.flkt"))

    def refused(self, needle, *args, code=3, prefix="flock-fit-leader: error: "):
        """One line on stderr, the exit code of docs/architecture.md (3: bad input, 2: usage)."""
        out = self.p("refused.toml")
        r = run_tool(*args, "-o", out)
        self.assertEqual(r.returncode, code, "%s: exit %d, stdout %s" % (needle, r.returncode, r.stdout))
        lines = r.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, r.stderr)
        self.assertIn(needle, lines[0])
        self.assertTrue(lines[0].startswith(prefix), lines[0])
        self.assertFalse(os.path.exists(out), "%s: wrote a fragment" % needle)

    def test_bad_logs(self):
        idx = chain(60, 41)
        good = leader_events(idx, 3)
        p = self.p
        write_lcm(p("good.lcmlog"), good)
        self.refused("no FLOCK_STATE_4 messages (wrong --id? FLOCK_STATE ids in the log: 1, 3)",
                     "lcm", p("good.lcmlog"), "--id", 4)
        write_lcm(p("none.lcmlog"), [e for e in good if e[1] == "FLOCK_TARGET"])
        self.refused("no FLOCK_STATE_3 messages (wrong --id? FLOCK_STATE ids in the log: none)",
                     "lcm", p("none.lcmlog"), "--id", 3)
        write_lcm(p("other.lcmlog"), [(t, ch, state(t, 0.0, aircraft=5)) for t, ch, _ in good if ch.endswith("_3")])
        self.refused("aircraft_id 5, expected 3", "lcm", p("other.lcmlog"), "--id", 3)
        lead = [e for e in good if e[1] == "FLOCK_STATE_3"]
        write_lcm(p("gap.lcmlog"), [e for e in lead if not 150e6 < e[0] < 155e6])
        self.refused("lcm log '%s': gap of 5.000 s at t = 150.000 s, longer" % p("gap.lcmlog") + " than the decision step 2 s",
                     "lcm", p("gap.lcmlog"), "--id", 3)
        back = list(lead)
        back[20], back[21] = back[21], back[20]
        write_lcm(p("back.lcmlog"), back)
        self.refused("time does not increase at sample 21", "lcm", p("back.lcmlog"), "--id", 3)
        nan = list(lead)
        nan[30] = (nan[30][0], nan[30][1], state(nan[30][0], float("nan")))
        write_lcm(p("nan.lcmlog"), nan)
        self.refused("non-finite roll setpoint at sample 30", "lcm", p("nan.lcmlog"), "--id", 3)
        write_lcm(p("few.lcmlog"), lead[:40])
        self.refused("9 transitions at 2 s steps", "lcm", p("few.lcmlog"), "--id", 3)
        write_lcm(p("nocmd.lcmlog"), [(t, ch, state(t, 0.0, valid=aircraft_state_t.VALID_POSITION))
                                      for t, ch, _ in lead])
        self.refused("none of the 244 FLOCK_STATE_3 messages carries a roll setpoint", "lcm", p("nocmd.lcmlog"),
                     "--id", 3)
        write_lcm(p("type.lcmlog"), [(t, ch, target_state_t()) for t, ch, _ in lead])
        self.refused("neither aircraft_state_t nor signed_state_t", "lcm", p("type.lcmlog"), "--id", 3)
        with open(p("good.lcmlog"), "rb") as f:
            data = f.read()
        with open(p("cut.lcmlog"), "wb") as f:
            f.write(data[:-7])
        self.refused("truncated: ends inside the event", "lcm", p("cut.lcmlog"), "--id", 3)
        with open(p("text.lcmlog"), "w") as f:
            f.write("time_s,roll_setpoint_deg\n" * 3)
        self.refused("not an LCM log or damaged: no event header at byte 0", "lcm", p("text.lcmlog"), "--id", 3)
        self.refused("No such file or directory", "lcm", p("missing.lcmlog"))
        with open(p("nan.csv"), "w") as f:
            f.write("time_s,roll_setpoint_deg\n0,0\n2,nan\n")
        self.refused("row 3: non-finite value", "csv", p("nan.csv"))
        with open(p("hdr.csv"), "w") as f:
            f.write("t,cmd\n0,0\n")
        self.refused("header must be time_s,roll_setpoint_deg[,roll_deg]", "csv", p("hdr.csv"))
        with open(p("back.csv"), "w") as f:
            f.write("time_s,roll_setpoint_deg\n0,0\n2,0\n1,0\n")
        self.refused("time does not increase at sample 2", "csv", p("back.csv"))
        dflog.write_log(p("empty.bin"), [], [], [])
        self.refused("no ATT messages", "dataflash", p("empty.bin"))
        usage = {"code": 2, "prefix": "flock-fit-leader: "}
        self.refused("flock-fit-leader: --step-s: '0' is out of range (0.1 .. 60)", "csv", p("nan.csv"),
                     "--step-s", 0, **usage)
        self.refused("flock-fit-leader: --step-s: 'two' is not a number", "csv", p("nan.csv"), "--step-s", "two",
                     **usage)
        self.refused("flock-fit-leader: --id: '1.5' is not a number", "csv", p("nan.csv"), "--id", "1.5", **usage)
        self.refused("flock-fit-leader: --prior-strength: 'nan' is out of range (0 .. 1e+06)", "csv", p("nan.csv"),
                     "--prior-strength", "nan", **usage)
        self.refused("flock-fit-leader: --min-transitions: '0' is out of range (1 .. 1000000000)", "csv",
                     p("nan.csv"), "--min-transitions", 0, **usage)
        with open(p("bad.toml"), "w") as f:
            f.write("[grid]\ncommands = { first_deg = -30.0, step_deg = 10.0, count = 0 }\n")
        self.refused("grid.commands: count must be an integer in [1, 255]", "lcm", p("good.lcmlog"), "--id", 3,
                     "--config", p("bad.toml"))
        self.refused("not a flock policy table", "lcm", p("good.lcmlog"), "--id", 3, "--table", p("bad.toml"))

    def test_command_set_from_config(self):
        # A 5-command set of 15 deg: the rows follow it.
        seq = [2, 2, 3, 3, 4, 3, 2, 1, 0, 1] * 6
        with open(self.p("c.csv"), "w") as f:
            f.write("time_s,roll_setpoint_deg\n")
            for k, c in enumerate(seq):
                f.write("%d,%g\n" % (2 * k, -30 + 15 * c))
        with open(self.p("five.toml"), "w") as f:
            f.write("[grid]\ncommands = { first_deg = -30.0, step_deg = 15.0, count = 5 }\n")
        out = self.p("fit.toml")
        r = run_tool("csv", self.p("c.csv"), "-o", out, "--config", self.p("five.toml"))
        self.assertEqual(r.returncode, 0, r.stderr)
        rows = read_fragment(out)
        self.assertEqual(rows.shape, (5, 3))
        self.assertEqual(rows[0, 0], 0.0)
        self.assertEqual(rows[4, 2], 0.0)


if __name__ == "__main__":
    unittest.main(verbosity=2)
