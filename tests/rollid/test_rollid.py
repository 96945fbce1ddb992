"""flock-rollid (python/flock/rollid.py): families recovered from synthetic series with a
known roll loop, the same from a CSV and a real-format DataFlash log, the JSBSim Monte Carlo
source deterministic for a seed and readable by flockgen, and every bad input refused with one
line and the exit code of docs/architecture.md (2 a bad command line, 3 a bad input).

Run by ctest (tests/rollid/CMakeLists.txt) with the project's venv python; FLOCKGEN names the
flockgen binary for the check that flockgen solves with the output."""
import math
import os
import re
import random
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

import dflog  # noqa: E402  (next to this file)
from flock import rollid as fr  # noqa: E402

T_LOOP = 0.3            # the synthetic loop: first order, time constant 0.3 s


def first_order_series(windows=240, fs=0.04, seed=5, step_s=2.0, jitter=0.0):
    """Setpoint changes every step_s to a uniform member of U(r) within +-30 deg; roll follows
    phi' = (r - phi)/T exactly. Returns t, setpoint, roll (deg) and the changes made."""
    rng = random.Random(seed)
    c, phi, tt = 0, 0.0, 0.0
    t, sp, roll, changes = [], [], [], []
    per = int(round(step_s / fs))
    for _ in range(windows):
        lo, hi = (-1 if c > -3 else 0), (1 if c < 3 else 0)
        ch = lo + rng.randrange(hi - lo + 1)
        c += ch
        changes.append(ch)
        r = 10.0 * c
        for _ in range(per):
            t.append(tt + (rng.uniform(-jitter, jitter) if jitter else 0.0))
            sp.append(r)
            roll.append(phi)
            phi = r + (phi - r) * math.exp(-fs / T_LOOP)
            tt += fs
    return np.array(t), np.array(sp), np.array(roll), changes


def write_csv(path, t, sp, roll, header="time_s,roll_setpoint_deg,roll_deg"):
    with open(path, "w") as f:
        f.write(header + "\n")
        for a in zip(t, sp, roll):
            f.write("%.6f,%.6f,%.6f\n" % a)


def tool(*args):
    return subprocess.run([sys.executable, "-P", "-m", "flock.rollid"] + list(args), capture_output=True, text=True, timeout=300)


def read_h5(path):
    with h5py.File(path, "r") as f:
        return {k: f[k][...] for k in fr.FAMILIES}, dict(f.attrs)


class Families(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def p(self, name):
        return os.path.join(self.dir, name)

    def check_known(self, fams, changes):
        """Counts per family as the setpoint sequence says, shapes as the analytic loop says."""
        # The first window has no change to anchor it; the last may run past the end.
        expect = {f: sum(1 for c in changes[1:] if fr.FAMILIES[c + 1] == f) for f in fr.FAMILIES}
        for f in fr.FAMILIES:
            self.assertLessEqual(abs(len(fams[f]) - expect[f]), 1, f)
        tau = 0.05 * np.arange(41)
        for f, sign in (("decrease", 1.0), ("increase", -1.0)):
            mean = np.degrees(np.mean(fams[f], axis=0))
            want = sign * 10.0 * np.exp(-tau / T_LOOP)
            self.assertLess(np.max(np.abs(mean - want)), 0.15, f)
        self.assertLess(np.max(np.abs(np.degrees(fams["hold"]))), 0.2)

    def test_cut_windows_first_order(self):
        t, sp, roll, changes = first_order_series()
        fams, skipped = fr.cut_windows(t, sp, roll, 2.0, 0.05)
        self.check_known({f: np.array(v) for f, v in fams.items()}, changes)
        self.assertEqual(sum(skipped.values()), 0)

    def test_csv_and_dataflash_agree(self):
        t, sp, roll, changes = first_order_series()
        write_csv(self.p("a.csv"), t, sp, roll)
        dflog.write_log(self.p("a.bin"), t, sp, roll)
        r = tool("csv", self.p("a.csv"), "-o", self.p("a.h5"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertRegex(r.stdout, r"trajectories: decrease \d+, hold \d+, increase \d+")
        r = tool("dataflash", self.p("a.bin"), "-o", self.p("b.h5"))
        self.assertEqual(r.returncode, 0, r.stderr)
        a, attrs = read_h5(self.p("a.h5"))
        b, _ = read_h5(self.p("b.h5"))
        self.check_known(a, changes)
        self.check_known(b, changes)
        for f in fr.FAMILIES:   # the log stores centi-degrees and microseconds
            self.assertEqual(a[f].shape, b[f].shape)
            self.assertLess(np.max(np.abs(a[f] - b[f])), math.radians(0.01))
        self.assertEqual(attrs["format"], b"flock-roll")
        self.assertEqual(attrs["dt_s"], 0.05)

    @unittest.skipUnless(os.environ.get("FLOCKGEN"), "FLOCKGEN (flockgen) not given")
    def test_written_by_flockgen(self):
        """roll.h5 has one writer, flockgen roll-data: the file of flock-rollid is the one flockgen
        writes from the same trajectories in the text form, byte for byte; without a flockgen to
        run, flock-rollid refuses (exit 4, one line) and writes nothing."""
        t, sp, roll, _ = first_order_series(windows=80)
        write_csv(self.p("a.csv"), t, sp, roll)
        r = tool("csv", self.p("a.csv"), "-o", self.p("a.h5"))
        self.assertEqual(r.returncode, 0, r.stderr)
        fams, attrs = read_h5(self.p("a.h5"))
        with open(self.p("a.txt"), "w") as f:
            f.write(fr.roll_text({k: list(v) for k, v in fams.items()}))
        with open(self.p("a.txt"), "rb") as f:
            g = subprocess.run([os.environ["FLOCKGEN"], "roll-data", "--dt", "0.05", "--source",
                                attrs["source"].decode(), "-o", self.p("b.h5")], stdin=f, capture_output=True)
        self.assertEqual(g.returncode, 0, g.stderr)
        with open(self.p("a.h5"), "rb") as a, open(self.p("b.h5"), "rb") as b:
            self.assertEqual(a.read(), b.read())
        env = dict(os.environ, FLOCKGEN=self.p("no-flockgen"), PATH="/nonexistent")
        r = subprocess.run([sys.executable, "-P", "-m", "flock.rollid", "csv", self.p("a.csv"), "-o", self.p("c.h5")],
                           capture_output=True, text=True, timeout=300, env=env)
        self.assertEqual(r.returncode, 4, r.stderr)
        self.assertEqual(len(r.stderr.splitlines()), 1, r.stderr)
        self.assertIn("flockgen not found", r.stderr)
        self.assertFalse(os.path.exists(self.p("c.h5")))

    @unittest.skipUnless(os.environ.get("FLOCKGEN"), "FLOCKGEN (flockgen) not given")
    def test_string_attributes_as_before(self):
        """The string attributes of flock-rollid's roll.h5 keep the types its files had when h5py
        wrote them (fixed length, the value's length, NUL-padded, ASCII; docs/roll-data.md): for
        each, the type h5py gives the same value; flockgen roll-model's files keep their
        NUL-terminated strings."""
        t, sp, roll, _ = first_order_series(windows=80)
        write_csv(self.p("a.csv"), t, sp, roll)
        r = tool("csv", self.p("a.csv"), "-o", self.p("a.h5"))
        self.assertEqual(r.returncode, 0, r.stderr)
        with h5py.File(self.p("a.h5"), "r") as f, h5py.File(self.p("ref.h5"), "w") as ref:
            for name in ("format", "units", "source"):
                value = bytes(f.attrs[name])
                ref.attrs[name] = np.bytes_(value)
                got = f.attrs.get_id(name).get_type()
                want = ref.attrs.get_id(name).get_type()
                self.assertIsInstance(got, h5py.h5t.TypeStringID, name)
                self.assertFalse(got.is_variable_str(), name)
                self.assertEqual((got.get_strpad(), got.get_cset(), got.get_size()),
                                 (h5py.h5t.STR_NULLPAD, h5py.h5t.CSET_ASCII, len(value)), name)
                self.assertEqual((got.get_strpad(), got.get_cset(), got.get_size()),
                                 (want.get_strpad(), want.get_cset(), want.get_size()), name)
        g = subprocess.run([os.environ["FLOCKGEN"], "roll-model", "-o", self.p("m.h5")], capture_output=True)
        self.assertEqual(g.returncode, 0, g.stderr)
        with h5py.File(self.p("m.h5"), "r") as f:
            for name in ("format", "units", "source"):
                self.assertEqual(f.attrs.get_id(name).get_type().get_strpad(), h5py.h5t.STR_NULLTERM, name)

    def test_csv_radians_and_jitter(self):
        t, sp, roll, changes = first_order_series(jitter=0.004)
        write_csv(self.p("r.csv"), t, np.radians(sp), np.radians(roll), "time_s,roll_setpoint_rad,roll_rad")
        r = tool("csv", self.p("r.csv"), "-o", self.p("r.h5"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.check_known(read_h5(self.p("r.h5"))[0], changes)

    def refused(self, args, pattern, code=3, prefix="flock-rollid: error: "):
        """One line on stderr, the exit code of docs/architecture.md (3: bad input, 2: usage)."""
        r = tool(*args)
        self.assertEqual(r.returncode, code, r.stdout + r.stderr)
        lines = r.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, r.stderr)
        self.assertTrue(lines[0].startswith(prefix), lines[0])
        self.assertRegex(lines[0], pattern)
        self.assertFalse(os.path.exists(args[args.index("-o") + 1]))

    def test_bad_numbers(self):
        # The line and the code of every program's bad number (docs/architecture.md).
        usage = {"code": 2, "prefix": "flock-rollid: --"}
        for args, line in [
                (["--dt", "abc"], "flock-rollid: --dt: 'abc' is not a number"),
                (["--dt", "0"], "flock-rollid: --dt: '0' is out of range (0.001 .. 30)"),
                (["--step", "inf"], "flock-rollid: --step: 'inf' is out of range (0.1 .. 60)"),
                (["--command-step-deg", "nan"], "flock-rollid: --command-step-deg: 'nan' is out of range (0.001 .. 90)"),
                (["--min-per-family", "2.5"], "flock-rollid: --min-per-family: '2.5' is not a number"),
                (["--windows", "1e3"], "flock-rollid: --windows: '1e3' is not a number"),
                (["--runs", "0"], "flock-rollid: --runs: '0' is out of range (1 .. 1000)"),
                (["--max-deg", "-5"], "flock-rollid: --max-deg: '-5' is out of range (0.001 .. 90)")]:
            self.refused(["jsbsim"] + args + ["-o", self.p("o.h5")], "^%s$" % re.escape(line), **usage)
        self.refused(["csv", self.p("x.csv"), "--dt", "1", "--step", "1", "-o", self.p("o.h5")],
                     r"--dt must be at most half of --step", code=2)

    def test_bad_csv(self):
        t, sp, roll, _ = first_order_series()
        roll_nan = roll.copy()
        roll_nan[100] = float("nan")
        write_csv(self.p("nan.csv"), t, sp, roll_nan)
        self.refused(["csv", self.p("nan.csv"), "-o", self.p("o.h5")], r"row 102: non-finite")
        keep = np.ones(t.size, bool)
        keep[500:520] = False
        write_csv(self.p("gap.csv"), t[keep], sp[keep], roll[keep])
        self.refused(["csv", self.p("gap.csv"), "-o", self.p("o.h5")], r"gap of 0\.840 s at t = 19\.960 s")
        write_csv(self.p("slow.csv"), t[::3], sp[::3], roll[::3])
        self.refused(["csv", self.p("slow.csv"), "-o", self.p("o.h5")], r"wrong rate: samples every 0\.1200 s")
        t2, sp2, roll2, _ = first_order_series(windows=12)
        write_csv(self.p("few.csv"), t2, sp2, roll2)
        self.refused(["csv", self.p("few.csv"), "-o", self.p("o.h5")], r"too few trajectories")
        tb = t.copy()
        tb[50] = tb[48]
        write_csv(self.p("back.csv"), tb, sp, roll)
        self.refused(["csv", self.p("back.csv"), "-o", self.p("o.h5")], r"time does not increase")
        # setpoint changes every second: windows cut by a change are skipped and counted
        t3, sp3, roll3, _ = first_order_series(step_s=1.0)
        write_csv(self.p("fast.csv"), t3, sp3, roll3)
        r = tool("csv", self.p("fast.csv"), "-o", self.p("fast.h5"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertRegex(r.stdout, r"skipped windows: setpoint changed inside [1-9]")
        self.refused(["csv", self.p("fast.csv"), "--min-per-family", "60", "-o", self.p("o.h5")],
                     r"too few trajectories")
        for name, text in (("hdr.csv", "t,sp,roll\n0,0,0\n"), ("empty.csv", ""), ("fields.csv", "time_s,roll_setpoint_deg,roll_deg\n0,1\n"),
                           ("word.csv", "time_s,roll_setpoint_deg,roll_deg\n0,x,1\n")):
            with open(self.p(name), "w") as f:
                f.write(text)
            self.refused(["csv", self.p(name), "-o", self.p("o.h5")], r"header|empty|fields|not a number")
        with open(self.p("bin.csv"), "wb") as f:
            f.write(b"\xff\xfe\x00garbage")
        self.refused(["csv", self.p("bin.csv"), "-o", self.p("o.h5")], r"not UTF-8")
        self.refused(["csv", self.p("missing.csv"), "-o", self.p("o.h5")], r"No such file")

    def test_bad_dataflash(self):
        t, sp, roll, _ = first_order_series()
        data = dflog.write_log(self.p("ok.bin"), t, sp, roll)
        with open(self.p("trunc.bin"), "wb") as f:
            f.write(data[: len(data) // 2 + 11])
        self.refused(["dataflash", self.p("trunc.bin"), "-o", self.p("o.h5")], r"truncated")
        with open(self.p("junk.bin"), "wb") as f:
            f.write(data[:5000] + b"\x00\x01junkjunk" * 40 + data[5000:])
        self.refused(["dataflash", self.p("junk.bin"), "-o", self.p("o.h5")], r"damaged|cannot parse")
        for name, blob in (("empty.bin", b""), ("text.bin", b"hello world\n" * 10)):
            with open(self.p(name), "wb") as f:
                f.write(blob)
            self.refused(["dataflash", self.p(name), "-o", self.p("o.h5")], r"too short|no ATT|cannot parse|damaged")
        dflog.write_log(self.p("slow.bin"), t[::3], sp[::3], roll[::3])
        self.refused(["dataflash", self.p("slow.bin"), "-o", self.p("o.h5")], r"wrong rate")
        keep = np.ones(t.size, bool)
        keep[500:520] = False
        dflog.write_log(self.p("gap.bin"), t[keep], sp[keep], roll[keep])
        self.refused(["dataflash", self.p("gap.bin"), "-o", self.p("o.h5")], r"gap of")
        t2, sp2, roll2, _ = first_order_series(windows=12)
        dflog.write_log(self.p("few.bin"), t2, sp2, roll2)
        self.refused(["dataflash", self.p("few.bin"), "-o", self.p("o.h5")], r"too few trajectories")

    def test_bad_options(self):
        self.refused(["jsbsim", "--turbulence", "hurricane", "--windows", "30", "--runs", "1", "-o", self.p("o.h5")],
                     r"turbulence must be one of", code=2)
        self.refused(["jsbsim", "--wind", "5", "--windows", "30", "-o", self.p("o.h5")], r"SPEED@FROM_DEG", code=2)
        self.refused(["jsbsim", "--dt", "0.03", "--windows", "30", "--runs", "1", "-o", self.p("o.h5")],
                     r"whole number", code=2)
        self.refused(["jsbsim", "--windows", "3", "--runs", "5", "-o", self.p("o.h5")], r"at least --runs", code=2)
        self.refused(["jsbsim", "--windows", "30", "--runs", "1", "--min-per-family", "100", "-o", self.p("o.h5")],
                     r"too few trajectories")


class JSBSimSource(unittest.TestCase):
    def test_montecarlo_deterministic_and_solvable(self):
        with tempfile.TemporaryDirectory() as d:
            a, b, c = (os.path.join(d, n) for n in ("a.h5", "b.h5", "c.h5"))
            for out, seed in ((a, "3"), (b, "3"), (c, "4")):
                r = tool("jsbsim", "--windows", "150", "--runs", "2", "--seed", seed, "--turbulence", "light", "-o", out)
                self.assertEqual(r.returncode, 0, r.stderr)
            self.assertRegex(r.stdout, r"jsbsim: 150 trajectories: decrease \d+, hold \d+, increase \d+")
            fa, attrs = read_h5(a)
            fb, _ = read_h5(b)
            fc, _ = read_h5(c)
            for f in fr.FAMILIES:
                self.assertTrue(np.array_equal(fa[f], fb[f]), f)      # same seed: bit for bit
            self.assertFalse(all(fa[f].shape == fc[f].shape and np.array_equal(fa[f], fc[f]) for f in fr.FAMILIES))
            self.assertEqual(sum(fa[f].shape[0] for f in fr.FAMILIES), 150)
            self.assertEqual(fa["hold"].shape[1], 41)
            self.assertIn(b"JSBSim", attrs["source"])
            # A decrease starts one step above the new setpoint and settles within the step.
            dec = np.degrees(fa["decrease"])
            self.assertLess(abs(np.mean(dec[:, 0]) - 10.0), 1.5)
            self.assertLess(abs(np.mean(dec[:, -1])), 1.0)
            self.assertLess(np.max(np.abs(np.degrees(fa["hold"]))), 8.0)
            flockgen = os.environ.get("FLOCKGEN")
            if flockgen:
                r = subprocess.run([flockgen, "solve", "--preset", "tiny", "-q", "-j", "1", "--roll-data", a,
                                    "-o", os.path.join(d, "policy.h5")], capture_output=True, text=True, timeout=300)
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertTrue(os.path.getsize(os.path.join(d, "policy.h5")) > 0)


class Drift(unittest.TestCase):
    """flock-rollid drift: the estimator on series of known spread and persistence, the JSBSim
    flight's fragment that flockgen reads, and the refusals."""

    def test_estimate_recovers_known_drift(self):
        from flock import drift_id
        rng = np.random.default_rng(4)
        n, rho, sigma = 3000, 0.8, 3.0
        d = np.zeros((n, 2))
        for k in range(1, n):
            d[k] = rho * d[k - 1] + sigma * math.sqrt(1 - rho**2) * rng.standard_normal(2)
        speeds = [18.0 + 0.5 * rng.standard_normal(n), 18.0 + 0.5 * rng.standard_normal(n)]
        res = drift_id.estimate(speeds, d)
        lo, hi = res["drift_sigma_ci"]
        self.assertTrue(lo < sigma < hi, (lo, res["drift_sigma_m"], hi))
        lo, hi = res["drift_lag1_ci"]
        self.assertTrue(lo < rho < hi, (lo, res["drift_lag1"], hi))
        lo, hi = res["airspeed_sigma_ci"]
        self.assertTrue(lo < 0.5 < hi, (lo, res["airspeed_sigma_mps"], hi))
        self.assertGreater(hi - lo, 0.0)
        with self.assertRaisesRegex(drift_id.DriftError, "too short: 29 steps"):
            drift_id.estimate(speeds, d[:29])

    def test_jsbsim_fragment_and_refusals(self):
        with tempfile.TemporaryDirectory() as d:
            frag = os.path.join(d, "drift.toml")
            r = tool("drift", "--minutes", "1.5", "--turbulence", "light", "-o", frag)
            self.assertEqual(r.returncode, 0, r.stderr)
            text = open(frag).read()
            self.assertRegex(text, r"\[dynamics\]\nairspeed_sigma_mps = [0-9.]+ +# \[[0-9.]+, [0-9.]+\]\n"
                                   r"drift_sigma_m = [0-9.]+ ")
            sigma = float(text.split("drift_sigma_m = ")[1].split()[0])
            self.assertGreater(sigma, 0.05)        # light turbulence moves them apart...
            self.assertLess(sigma, 5.0)            # ...by metres, not tens of metres
            flockgen = os.environ.get("FLOCKGEN")
            if flockgen:
                r = subprocess.run([flockgen, "solve", "--preset", "tiny", "-c", frag, "--print-config"], capture_output=True,
                                   text=True, timeout=60)
                self.assertEqual(r.returncode, 0, r.stderr)
                read = float(r.stdout.split("drift_sigma_m = ")[1].split()[0])
                self.assertAlmostEqual(read, sigma, places=9)
            for args, msg in ((["--minutes", "0.5"], "--minutes must be in"), (["--wind", "5"], "wind must be"),
                              (["--turbulence-field", "x"], "turbulence_field must be one of")):
                r = tool("drift", "-o", frag, *args)
                self.assertEqual(r.returncode, 2)
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
                self.assertIn(msg, r.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=2)
