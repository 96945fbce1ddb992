#!/usr/bin/env python3
"""End-to-end tests of flock-inspect on small generated tables.

Every expected value comes from the generator's policy.h5 (read here with
h5py and numpy) or from hand-worked numbers, never from flock-inspect itself.

Environment:
  FLOCK_INSPECT   path of the flock-inspect executable
  FLOCKGEN        path of flockgen (solve, pack)
  PNG_PROBE       path of png_probe (reads a PNG back with libpng)
  FLOCK_WORK      scratch folder (the fixture writes the tables here)

  python3 test_inspect.py --setup        generate the tables (ctest fixture)
  python3 test_inspect.py TestInfo ...   run test classes (unittest)
"""
import csv
import io
import json
import math
import os
import subprocess
import sys
import unittest

import h5py
import numpy as np

INSPECT = os.environ.get("FLOCK_INSPECT", "flock-inspect")
FLOCKGEN = os.environ.get("FLOCKGEN", "flockgen")
PNG_PROBE = os.environ.get("PNG_PROBE", "png_probe")
WORK = os.environ.get("FLOCK_WORK", "inspect-work")

DEG = 180.0 / math.pi
TIMEOUT_S = 120


# The slotted fixture "t" (docs/model.md, "The cost"): a slot behind-left of the leader.
SLOT_BEARING_DEG = 135.0
SLOT_WIDTH_DEG = 70.0


# The per-command leader rows of the generator's tests (docs/model.md, "Leader command model").
LEADER_ROWS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "generator", "leader_rows.toml")
LEADER_WEIGHTS = [1.0, 2.0, 3.0]


def fnv1a64(data):
    h = 14695981039346656037
    for b in data:
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def leader_hash(rows):
    """leader_model_hash as docs/table-format.md defines it: FNV-1a 64 of the renormalised
    probabilities, [n][3] row-major, little-endian float64."""
    n = len(rows)
    p = np.zeros((n, 3))
    for c, w in enumerate(rows):
        inside = [0 <= c + k - 1 < n for k in range(3)]
        total = sum(w[k] for k in range(3) if inside[k])
        for k in range(3):
            if inside[k]:
                p[c, k] = w[k] / total
    return fnv1a64(p.astype("<f8").tobytes())


def path(name):
    return os.path.join(WORK, name)


def run(*args, check_rc=None):
    """Runs flock-inspect; returns (rc, stdout, stderr). Fails on a crash."""
    p = subprocess.run([INSPECT] + [str(a) for a in args], capture_output=True, text=True,
                       timeout=TIMEOUT_S)
    if p.returncode < 0 or p.returncode >= 128:
        raise AssertionError("flock-inspect %s crashed (status %d): %s" % (args, p.returncode, p.stderr))
    if check_rc is not None and p.returncode != check_rc:
        raise AssertionError("flock-inspect %s: exit %d, expected %d\nstdout: %s\nstderr: %s"
                             % (args, p.returncode, check_rc, p.stdout[-2000:], p.stderr[-2000:]))
    return p.returncode, p.stdout, p.stderr


def run_json(*args, check_rc=0):
    rc, out, err = run(*args, check_rc=check_rc)
    return json.loads(out)


# The float64 right after 0.8: it prints as 0.8 with 16 significant digits or fewer (%.9g did).
SIGMA_NEXT = float(np.nextafter(0.8, 1.0))


def param_text(value):
    """A parameter as flock-inspect prints it in verify and diff: the shortest decimal that reads
    back as the same value (Python's repr for float64)."""
    return repr(float(value))


def setup_tables():
    """Generates the fixture: tiny policies (seed 1, seed 2, a smaller grid, an airspeed sigma one
    float64 step above 0.8) and their tables."""
    os.makedirs(WORK, exist_ok=True)
    jobs = [("a", ["--seed", "1"]), ("b", ["--seed", "2"]), ("g", ["--seed", "1", "--set", "grid.z1.count=11"]),
            ("s", ["--seed", "1", "--set", "dynamics.airspeed_sigma_mps=%r" % SIGMA_NEXT]),
            ("t", ["--seed", "1", "--set", "cost.slot_bearing_deg=%g" % SLOT_BEARING_DEG,
                   "--set", "cost.slot_width_deg=%g" % SLOT_WIDTH_DEG]),
            ("l", ["--seed", "1", "-c", LEADER_ROWS]), ("l2", ["--seed", "2", "-c", LEADER_ROWS]),
            ("w", ["--seed", "1", "--set", "leader.command_weights=%s" % LEADER_WEIGHTS])]
    for name, extra in jobs:
        h5, flkt = path(name + ".h5"), path(name + ".flkt")
        subprocess.run([FLOCKGEN, "solve", "--preset", "tiny", "-q", "-o", h5] + extra, check=True,
                       timeout=600)
        subprocess.run([FLOCKGEN, "pack", h5, "-o", flkt, "-q"], check=True, timeout=600)
    # The same policy in table codec 2 (edge model + range coder).
    subprocess.run([FLOCKGEN, "pack", "--codec", "2", path("a.h5"), "-o", path("a2.flkt"), "-q"], check=True,
                   timeout=600)


class Policy:
    """What policy.h5 holds, via h5py."""

    def __init__(self, name):
        with h5py.File(path(name + ".h5"), "r") as f:
            g, p = f["grid"], f["params"]
            self.first = np.array(g.attrs["first"], dtype=np.float32)
            self.step = np.array(g.attrs["step"], dtype=np.float32)
            self.count = np.array(g.attrs["count"], dtype=np.int64)
            self.wraps = np.array(g.attrs["wraps"], dtype=np.int64)
            self.params = {k: p.attrs[k] for k in p.attrs.keys()}
            self.f0 = np.array(f["F0"], dtype=np.int8)  # [n6, n5, n4, n3, n2, n1]
        self.n1, self.n2 = int(self.count[0]), int(self.count[1])
        self.slices = self.f0.reshape(-1, self.n2, self.n1)  # slice s = i3 + n3 (i4 + n4 (i5 + n5 i6))

    def value(self, axis, i):
        """Grid value of index i on axis, SI (as the runtime: first + i * step, in float)."""
        return float(np.float32(self.first[axis]) + np.float32(i) * np.float32(self.step[axis]))

    def human(self, axis, i):
        v = float(self.first[axis]) + i * float(self.step[axis])
        return v if axis < 2 else v * DEG

    def slice_index(self, i3, i4, i5, i6):
        n3, n4, n5 = (int(c) for c in self.count[2:5])
        return i3 + n3 * (i4 + n4 * (i5 + n5 * i6))

    def entry(self, idx):
        return int(self.f0[idx[5], idx[4], idx[3], idx[2], idx[1], idx[0]])


POLICIES = {}


def policy(name):
    if name not in POLICIES:
        POLICIES[name] = Policy(name)
    return POLICIES[name]


class TestUsage(unittest.TestCase):
    SUBCOMMANDS = ["info", "verify", "query", "slice", "stats", "diff", "export"]

    def test_help_of_every_subcommand(self):
        for sub in self.SUBCOMMANDS:
            rc, out, err = run(sub, "--help", check_rc=0)
            self.assertTrue(out.startswith("usage: flock-inspect " + sub), sub)
            self.assertIn("Exit status", out, sub)
            rc, out2, err = run("help", sub, check_rc=0)
            self.assertEqual(out, out2)
        rc, out, err = run("--help", check_rc=0)
        for sub in self.SUBCOMMANDS:
            self.assertIn(sub, out)

    def test_usage_errors_exit_2(self):
        flkt = path("a.flkt")
        cases = [[], ["nosuch"], ["info"], ["info", flkt, flkt], ["info", "--bogus", flkt],
                 ["verify", "--against"], ["query", "--z1", "abc", flkt], ["query", "--z4", "nan", flkt],
                 ["query", "--leader", "1,2,3", "--follower", "0,0,0,0,18,0", flkt],
                 ["query", "--leader", "0,0,0,0,18,0", flkt],
                 ["query", "--z1", "5", "--leader", "0,0,0,0,18,0", "--follower", "0,0,0,0,18,0", flkt],
                 ["query", "--z4", "100", flkt], ["slice", flkt], ["slice", "--size", "3", "-o", "x.png", flkt],
                 ["slice", "--ascii", "--json", flkt], ["stats", "--top", "-1", flkt], ["diff", flkt],
                 ["export", flkt], ["export", "--format", "xml", "-o", path("x.xml"), flkt],
                 ["export", "--format", "hdf5", "-o", "-", flkt]]
        for args in cases:
            rc, out, err = run(*args)
            self.assertEqual(rc, 2, "%s: exit %d, stderr %s" % (args, rc, err))
            self.assertIn("flock-inspect", err, args)

    def test_version(self):
        rc, out, err = run("--version", check_rc=0)
        self.assertRegex(out, r"^flock-inspect \d+\.\d+\.\d+")


class TestInfo(unittest.TestCase):
    def test_json_matches_policy_file(self):
        p = policy("a")
        j = run_json("info", "--json", path("a.flkt"))
        self.assertEqual(j["format_version"], 1)
        self.assertTrue(j["checksum"]["ok"])
        size = os.path.getsize(path("a.flkt"))
        self.assertEqual(j["file_size_bytes"], size)
        self.assertEqual(j["size"]["table_bytes"], size)
        self.assertEqual(j["size"]["entries"], p.f0.size)
        self.assertEqual(j["size"]["slice_states"], p.n1 * p.n2)
        self.assertEqual(j["size"]["slices"], p.f0.size // (p.n1 * p.n2))
        self.assertAlmostEqual(j["size"]["bits_per_entry"], 8.0 * size / p.f0.size, places=5)
        self.assertAlmostEqual(j["size"]["ratio_to_2bit"], size / (p.f0.size / 4.0), places=5)
        for i, ax in enumerate(j["axes"]):
            self.assertEqual(ax["name"], "z%d" % (i + 1))
            self.assertEqual(ax["count"], p.count[i])
            self.assertEqual(ax["wraps"], bool(p.wraps[i]))
            # 9 significant digits give a float32 back exactly
            self.assertEqual(np.float32(ax["first_si"]), p.first[i])
            self.assertEqual(np.float32(ax["step_si"]), p.step[i])
            scale = 1.0 if i < 2 else DEG
            self.assertEqual(ax["unit"], "m" if i < 2 else "deg")
            self.assertAlmostEqual(ax["first"], float(p.first[i]) * scale, places=3)
            self.assertAlmostEqual(ax["step"], float(p.step[i]) * scale, places=3)
            self.assertAlmostEqual(ax["last"], (float(p.first[i]) + (p.count[i] - 1) * float(p.step[i])) * scale,
                                   places=3)
        prm = j["params"]
        for k in ("a_m", "b_m", "beta_per_m"):
            self.assertAlmostEqual(prm[k], float(p.params[k]), places=6)
        for k in ("airspeed_mean_mps", "airspeed_sigma_mps", "step_s", "gravity_mps2"):
            self.assertAlmostEqual(prm[k], float(p.params[k]), places=7)
        for k in ("horizon_k", "samples_np", "seed"):
            self.assertEqual(prm[k], int(p.params[k]))
        self.assertEqual(prm["config_hash"], "0x%016x" % int(p.params["config_hash"]))
        layout = j["layout_bytes"]
        self.assertEqual(sum(layout.values()), size)

    def test_text(self):
        p = policy("a")
        rc, out, err = run("info", path("a.flkt"), check_rc=0)
        self.assertIn("format version 1", out)
        self.assertIn("ok", out.split("checksum", 1)[1].splitlines()[0])
        self.assertIn("%d states" % p.f0.size, out)
        self.assertIn("seed %d" % int(p.params["seed"]), out)
        self.assertIn("0x%016x" % int(p.params["config_hash"]), out)
        # z3 in degrees: 0 .. 330 deg on the tiny grid
        last3 = (float(p.first[2]) + (p.count[2] - 1) * float(p.step[2])) * DEG
        self.assertIn("%g .. %g deg" % (round(float(p.first[2]) * DEG), round(last3)), out)


class TestInfoSlot(unittest.TestCase):
    def test_text_names_the_slot_in_degrees(self):
        rc, out, err = run("info", path("t.flkt"), check_rc=0)
        self.assertIn("slot          bearing 135 deg (+ is the leader's left), width 70 deg: 100 .. 170 deg, "
                      "radii 40 .. 65 m", out)
        rc, out, err = run("info", path("a.flkt"), check_rc=0)
        self.assertNotIn("\nslot ", out)

    def test_json_carries_the_slot(self):
        p = policy("t")
        prm = run_json("info", "--json", path("t.flkt"))["params"]
        self.assertEqual(np.float32(prm["slot_bearing_rad"]), np.float32(p.params["slot_bearing_rad"]))
        self.assertEqual(np.float32(prm["slot_width_rad"]), np.float32(p.params["slot_width_rad"]))
        self.assertAlmostEqual(prm["slot_bearing_rad"] * DEG, SLOT_BEARING_DEG, places=4)
        # without a slot: zero in the table, absent from policy.h5
        prm = run_json("info", "--json", path("a.flkt"))["params"]
        self.assertEqual((prm["slot_bearing_rad"], prm["slot_width_rad"]), (0, 0))
        self.assertNotIn("slot_width_rad", policy("a").params)

    def test_query_measures_the_slot(self):
        # 50 m right of the leader: the slot's nearer corner is 40 m at 170 deg, 100 deg away
        want = math.sqrt(50.0 ** 2 + 40.0 ** 2 - 2 * 50.0 * 40.0 * math.cos(100.0 / DEG))
        j = run_json("query", "--json", "--z2", "-50", path("t.flkt"))
        self.assertAlmostEqual(j["d_m"], want, places=3)
        rc, out, err = run("query", "--z2", "-50", path("t.flkt"), check_rc=0)
        self.assertIn("outside the slot by", out)
        j = run_json("query", "--json", "--z2", "-50", path("a.flkt"))
        self.assertEqual(j["d_m"], 0.0)

    def test_verify_and_diff_compare_the_slot(self):
        rc, out, err = run("verify", "--against", path("t.h5"), path("t.flkt"), check_rc=0)
        rc, out, err = run("verify", "--against", path("a.h5"), path("t.flkt"), check_rc=1)
        self.assertIn("parameter slot_width_rad differs", out)
        rc, out, err = run("diff", path("t.flkt"), path("a.flkt"))
        self.assertIn("slot_bearing_rad", out)


class TestInfoLeader(unittest.TestCase):
    """The leader command model in the header (docs/table-format.md, offsets 212 and 240)."""

    def test_json_kind_and_hash(self):
        with h5py.File(path("l.h5"), "r") as f:
            rows_hash = fnv1a64(np.asarray(f["leader/transitions"][:], dtype="<f8").tobytes())
        got = {n: run_json("info", "--json", path(n + ".flkt"))["params"] for n in ("a", "l", "l2", "w")}
        self.assertEqual(got["l"]["leader_model"], 2)
        self.assertEqual(got["l"]["leader_model_hash"], "0x%016x" % rows_hash)
        self.assertNotEqual(rows_hash, 0)
        # the same rows, another seed: the same hash (and another config hash)
        self.assertEqual(got["l2"]["leader_model_hash"], got["l"]["leader_model_hash"])
        self.assertNotEqual(got["l2"]["config_hash"], got["l"]["config_hash"])
        # one row of command_weights for every command: kind 1, the hash of its probabilities
        self.assertEqual(got["w"]["leader_model"], 1)
        self.assertEqual(got["w"]["leader_model_hash"], "0x%016x" % leader_hash([LEADER_WEIGHTS] * 7))
        self.assertNotEqual(got["w"]["leader_model_hash"], got["l"]["leader_model_hash"])
        # the uniform leader: 0 and 0 in the table, nothing in policy.h5
        self.assertEqual((got["a"]["leader_model"], got["a"]["leader_model_hash"]), (0, "0x%016x" % 0))
        self.assertNotIn("leader_model", policy("a").params)
        self.assertNotIn("leader_model_hash", policy("a").params)
        # policy.h5 carries them in /params, as the table
        self.assertEqual(int(policy("l").params["leader_model"]), 2)
        self.assertEqual(int(policy("l").params["leader_model_hash"]), rows_hash)

    def test_text_names_the_kind(self):
        want = {"a": "uniform (or a table from before the leader model was recorded), leader model hash 0x0000000000000000",
                "l": "per-command rows, leader model hash 0x%016x" % int(policy("l").params["leader_model_hash"]),
                "w": "one row for every command, leader model hash 0x%016x" % leader_hash([LEADER_WEIGHTS] * 7)}
        for name, line in want.items():
            rc, out, err = run("info", path(name + ".flkt"), check_rc=0)
            self.assertIn("\nleader        %s\n" % line, out)

    def test_verify_and_diff_compare_the_leader_model(self):
        run("verify", "--against", path("l.h5"), path("l.flkt"), check_rc=0)
        rc, out, err = run("verify", "--against", path("a.h5"), path("l.flkt"), check_rc=1)
        self.assertIn("parameter leader_model differs", out)
        self.assertIn("parameter leader_model_hash differs", out)
        rc, out, err = run("diff", path("l.flkt"), path("w.flkt"))
        self.assertIn("leader_model", out)


class TestVerify(unittest.TestCase):
    def test_ok_against_own_policy(self):
        p = policy("a")
        rc, out, err = run("verify", "--against", path("a.h5"), path("a.flkt"), check_rc=0)
        self.assertIn("all %d entries equal F0" % p.f0.size, out)
        counts = [int(np.count_nonzero(p.f0 == v)) for v in (-1, 0, 1)]
        self.assertIn("%d x -1, %d x 0, %d x +1" % tuple(counts), out)
        self.assertTrue(out.rstrip().endswith("OK"))

    def test_ok_without_policy(self):
        run("verify", path("a.flkt"), check_rc=0)

    def test_one_changed_entry_is_found_and_located(self):
        p = policy("a")
        src, dst = path("a.h5"), path("a_changed.h5")
        with open(src, "rb") as f, open(dst, "wb") as g:
            g.write(f.read())
        # change the entry at grid index (i1..i6) = (3, 5, 2, 4, 1, 6) to another valid action
        idx = (3, 5, 2, 4, 1, 6)
        old = p.entry(idx)
        new = 0 if old != 0 else 1
        with h5py.File(dst, "r+") as f:
            f["F0"][idx[5], idx[4], idx[3], idx[2], idx[1], idx[0]] = new
        rc, out, err = run("verify", "--against", dst, path("a.flkt"), check_rc=1)
        flat = idx[0] + p.n1 * (idx[1] + p.n2 * (idx[2] + int(p.count[2]) * (idx[3] + int(p.count[3]) * (
            idx[4] + int(p.count[4]) * idx[5]))))
        line = [l for l in out.splitlines() if ("flat %d " % flat) in l]
        self.assertEqual(len(line), 1, out)
        for axis in range(6):
            unit = "m" if axis < 2 else "deg"
            self.assertIn("z%d = %s %s" % (axis + 1, "%g" % round(p.human(axis, idx[axis]), 3), unit), line[0])
        fmt = {-1: "-1", 0: "0", 1: "+1"}
        self.assertIn("table %s, F0 %s" % (fmt[old], fmt[new]), line[0])
        self.assertIn("1 of %d entries differ" % p.f0.size, out)
        self.assertTrue(out.rstrip().endswith("FAILED"))

    def test_other_policy_differs(self):
        a, b = policy("a"), policy("b")
        n = int(np.count_nonzero(a.f0 != b.f0))
        self.assertGreater(n, 0)
        rc, out, err = run("verify", "--against", path("b.h5"), "--max-report", "3", path("a.flkt"), check_rc=1)
        self.assertIn("parameter seed differs", out)
        self.assertIn("%d of %d entries differ" % (n, a.f0.size), out)
        self.assertEqual(len([l for l in out.splitlines() if ", F0 " in l]), 3)

    def test_other_grid(self):
        rc, out, err = run("verify", "--against", path("g.h5"), path("a.flkt"), check_rc=1)
        self.assertIn("grid axis z1 differs", out)

    def test_parameters_printed_exactly(self):
        # one float64 step apart: both values printed so that they read back exactly, as in diff
        a, s = policy("a"), policy("s")
        x, y = float(a.params["airspeed_sigma_mps"]), float(s.params["airspeed_sigma_mps"])
        self.assertEqual(y, SIGMA_NEXT)
        rc, out, err = run("verify", "--against", path("s.h5"), path("a.flkt"), check_rc=1)
        self.assertIn("parameter airspeed_sigma_mps differs: table %s, policy %s" % (param_text(x), param_text(y)),
                      out)
        self.assertIn("table 0.8, policy 0.8000000000000002", out)

    def test_bad_policy_file_exits_3(self):
        bad = path("not_h5.h5")
        with open(bad, "w") as f:
            f.write("this is not HDF5\n")
        rc, out, err = run("verify", "--against", bad, path("a.flkt"), check_rc=3)
        self.assertIn("not a readable HDF5 file", err)
        rc, out, err = run("verify", "--against", path("missing.h5"), path("a.flkt"), check_rc=3)


class TestQuery(unittest.TestCase):
    def test_grid_points_and_nearby_states(self):
        p = policy("a")
        rng = np.random.default_rng(7)
        for trial in range(40):
            idx = [int(rng.integers(0, c)) for c in p.count]
            # a state inside the cell of idx: grid value plus up to 0.4 step
            jitter = rng.uniform(-0.4, 0.4, size=6)
            if trial < 5:
                jitter[:] = 0.0
            hum = [p.human(a, idx[a]) + jitter[a] * float(p.step[a]) * (1.0 if a < 2 else DEG) for a in range(6)]
            args = []
            for a in range(6):
                args += ["--z%d" % (a + 1), "%.6f" % hum[a]]
            j = run_json("query", "--json", *args, path("a.flkt"))
            # the z4 jitter may cross the command axis edge; idx on clamping axes is unchanged by +-0.4 step
            self.assertEqual(j["index"], idx, "state %s" % hum)
            self.assertEqual(j["action"], p.entry(idx))
            self.assertFalse(j["clamped"])
            z4_deg = p.human(3, idx[3])
            step4_deg = float(p.step[3]) * DEG
            self.assertAlmostEqual(j["roll_cmd_deg"], z4_deg + step4_deg * p.entry(idx), places=3)
            self.assertFalse(j["rate_limited"])
            for a in range(6):
                key = "z%d_%s" % (a + 1, "m" if a < 2 else "deg")
                g = p.human(a, idx[a])
                if a == 2:
                    got = j["grid_point"][key] % 360.0
                    self.assertTrue(abs(got - g % 360.0) < 1e-3 or abs(abs(got - g % 360.0) - 360.0) < 1e-3)
                else:
                    self.assertAlmostEqual(j["grid_point"][key], g, places=3)

    def test_cost_hand_worked(self):
        # z = (100 m ahead, 0, same heading): rho = 100, d = rho - b = 35, heading term 0 -> g = 35
        j = run_json("query", "--json", "--z1", "100", path("a.flkt"))
        self.assertAlmostEqual(j["cost_g_m"], 35.0, places=3)
        self.assertAlmostEqual(j["rho_m"], 100.0, places=3)
        # z = (50, 0, 90 deg): d = 0 (inside the annulus), g = a * (pi/2) / pi = 20
        j = run_json("query", "--json", "--z1", "50", "--z3", "90", path("a.flkt"))
        self.assertAlmostEqual(j["cost_g_m"], 20.0, places=3)

    def test_clamped(self):
        p = policy("a")
        j = run_json("query", "--json", "--z1", "1000", "--z2", "-1000", path("a.flkt"))
        self.assertTrue(j["clamped"])
        self.assertEqual(sorted(j["clamped_axes"]), ["z1", "z2"])
        self.assertEqual(j["index"][0], p.n1 - 1)
        self.assertEqual(j["index"][1], 0)
        rc, out, err = run("query", "--z1", "1000", path("a.flkt"), check_rc=0)
        self.assertIn("clamped       yes: z1", out)

    def test_leader_and_follower(self):
        # model.h's example: leader at the origin heading north, follower 50 m east heading east
        # -> z1 = 0, z2 = -50, z3 = -90 deg (= 270 deg on the grid)
        p = policy("a")
        j = run_json("query", "--json", "--leader", "0,0,90,0,18,0", "--follower", "50,0,0,0,18,0",
                     path("a.flkt"))
        self.assertAlmostEqual(j["state"]["z1_m"], 0.0, places=3)
        self.assertAlmostEqual(j["state"]["z2_m"], -50.0, places=3)
        self.assertAlmostEqual(j["state"]["z3_deg"], -90.0, places=3)
        i1 = int(round((0.0 - float(p.first[0])) / float(p.step[0])))
        i2 = int(math.floor((-50.0 - float(p.first[1])) / float(p.step[1]) + 0.5))  # half-way rounds up
        i3 = int(round((270.0 / DEG - float(p.first[2])) / float(p.step[2]))) % int(p.count[2])
        i4 = int(round((0.0 - float(p.first[3])) / float(p.step[3])))
        idx = [i1, i2, i3, i4, i4, i4]
        self.assertEqual(j["index"], idx)
        self.assertEqual(j["action"], p.entry(idx))

    def test_rate_limit(self):
        # find a state at z4 = 0 whose action is +1; with a previous command of -20 deg the command
        # is limited to -10 deg
        p = policy("a")
        i4 = int(round((0.0 - float(p.first[3])) / float(p.step[3])))
        hits = np.argwhere(p.f0[:, :, i4, :, :, :] == 1)
        self.assertGreater(len(hits), 0)
        i6, i5, i3, i2, i1 = (int(v) for v in hits[len(hits) // 2])
        args = ["--z1", p.human(0, i1), "--z2", p.human(1, i2), "--z3", p.human(2, i3), "--z4", "0",
                "--z5", p.human(4, i5), "--z6", p.human(5, i6)]
        j = run_json("query", "--json", *args, path("a.flkt"))
        self.assertEqual(j["action"], 1)
        self.assertAlmostEqual(j["roll_cmd_deg"], 10.0, places=3)
        j = run_json("query", "--json", "--prev-cmd", "-20", *args, path("a.flkt"))
        self.assertEqual(j["action"], 1)
        self.assertTrue(j["rate_limited"])
        self.assertAlmostEqual(j["roll_cmd_deg"], -10.0, places=3)


def probe_png(png):
    raw = png + ".rgb"
    out = subprocess.run([PNG_PROBE, png, raw], capture_output=True, text=True, timeout=60)
    if out.returncode != 0:
        raise AssertionError("png_probe: %s" % out.stderr)
    w, h = (int(v) for v in out.stdout.split())
    with open(raw, "rb") as f:
        data = np.frombuffer(f.read(), dtype=np.uint8)
    return w, h, data.reshape(h, w, 3)


class TestSlice(unittest.TestCase):
    def check_png(self, z3, z4, z5, z6, size=None):
        p = policy("a")
        png = path("slice_%g_%g_%g_%g.png" % (z3, z4, z5, z6))
        args = ["slice", "--json", "--z3", z3, "--z4", z4, "--z5", z5, "--z6", z6, "-o", png]
        if size is not None:
            args += ["--size", size]
        j = run_json(*(args + [path("a.flkt")]))
        w, h, img = probe_png(png)
        self.assertEqual((w, h), (j["image"]["width_px"], j["image"]["height_px"]))
        idx = [int(round((v / DEG - float(p.first[a])) / float(p.step[a]))) % int(p.count[a])
               for a, v in ((2, z3), (3, z4), (4, z5), (5, z6))]
        s = p.slice_index(*idx)
        self.assertEqual(j["slice"]["index"], s)
        sl = p.slices[s]
        self.assertEqual(j["counts"], {"-1": int(np.count_nonzero(sl == -1)), "0": int(np.count_nonzero(sl == 0)),
                                       "+1": int(np.count_nonzero(sl == 1))})
        colours = {}
        for k, v in j["colors"].items():
            colours[int(k)] = tuple(int(v[i:i + 2], 16) for i in (1, 3, 5))
        self.assertEqual(len(set(colours.values())), 3)
        plot = j["plot"]
        ppm = plot["px_per_m"]
        a_m, b_m = float(p.params["a_m"]), float(p.params["b_m"])
        checked = 0
        for i2 in range(p.n2):
            for i1 in range(p.n1):
                z1, z2 = p.human(0, i1), p.human(1, i2)
                px = plot["left_px"] + (z1 - plot["z1_min_m"]) * ppm
                py = plot["top_px"] + (plot["z2_max_m"] - z2) * ppm
                rho_px = math.hypot(z1, z2) * ppm
                # skip pixels on the annulus circles and on the leader's triangle
                if abs(rho_px - a_m * ppm) < 4 or abs(rho_px - b_m * ppm) < 4 or rho_px < 18:
                    continue
                pix = tuple(int(c) for c in img[int(py), int(px)])
                self.assertEqual(pix, colours[int(sl[i2, i1])], "cell (%d, %d) at pixel (%d, %d)" % (i1, i2, px, py))
                checked += 1
        self.assertGreater(checked, 0.8 * p.n1 * p.n2)
        # the annulus is drawn: black pixels on the circle of radius b at the positive z1 axis
        ox = plot["left_px"] + (0.0 - plot["z1_min_m"]) * ppm
        oy = plot["top_px"] + (plot["z2_max_m"] - 0.0) * ppm
        ring = img[int(oy) - 3:int(oy) + 4, int(ox + a_m * ppm) - 3:int(ox + a_m * ppm) + 4]
        self.assertTrue((ring.sum(axis=2) == 0).any(), "no black annulus pixel at z1 = a")
        # the leader: black at the origin
        self.assertEqual(tuple(int(c) for c in img[int(oy), int(ox)]), (0, 0, 0))
        return j

    def test_png_matches_f0(self):
        self.check_png(30, 0, 0, 10)
        self.check_png(180, -30, 20, 30, size=300)

    def test_ascii_matches_f0(self):
        p = policy("a")
        rc, out, err = run("slice", "--ascii", "--z3", "60", "--z4", "10", "--z5", "-10", "--z6", "0",
                           path("a.flkt"), check_rc=0)
        s = p.slice_index(2, 4, 2, 3)
        sl = p.slices[s]
        rows = [l for l in out.splitlines() if " |" in l]
        self.assertEqual(len(rows), p.n2)
        code = {"-": -1, ".": 0, "+": 1, "=": -1, ":": 0, "#": 1}
        leaders = 0
        for r, line in enumerate(rows):
            label, cells = line.split(" |", 1)
            i2 = p.n2 - 1 - r
            self.assertAlmostEqual(float(label), p.human(1, i2), places=3)
            self.assertEqual(len(cells), p.n1)
            for i1, ch in enumerate(cells):
                if ch == "L":
                    leaders += 1
                    self.assertAlmostEqual(p.human(0, i1), 0.0, places=3)
                    continue
                self.assertEqual(code[ch], int(sl[i2, i1]), "cell (%d, %d)" % (i1, i2))
                rho = math.hypot(p.human(0, i1), p.human(1, i2))
                in_ring = float(p.params["a_m"]) <= rho <= float(p.params["b_m"])
                self.assertEqual(ch in "=:#", in_ring, "cell (%d, %d)" % (i1, i2))
        self.assertEqual(leaders, 1)

    def test_png_draws_the_slot(self):
        png = path("slot_t.png")
        j = run_json("slice", "--json", "-o", png, path("t.flkt"))
        self.assertEqual(j["slot"]["bearing_deg"], SLOT_BEARING_DEG)
        self.assertEqual(j["slot"]["width_deg"], SLOT_WIDTH_DEG)
        green = tuple(int(j["slot"]["color"][i:i + 2], 16) for i in (1, 3, 5))
        w, h, img = probe_png(png)
        plot, ppm = j["plot"], j["plot"]["px_per_m"]
        a_m, b_m = 40.0, 65.0

        def has_green(r, deg):
            z1, z2 = r * math.cos(deg / DEG), r * math.sin(deg / DEG)
            px = int(plot["left_px"] + (z1 - plot["z1_min_m"]) * ppm)
            py = int(plot["top_px"] + (plot["z2_max_m"] - z2) * ppm)
            patch = img[py - 1:py + 2, px - 1:px + 2].reshape(-1, 3)
            return any(tuple(int(c) for c in q) == green for q in patch)

        lo, hi = SLOT_BEARING_DEG - SLOT_WIDTH_DEG / 2, SLOT_BEARING_DEG + SLOT_WIDTH_DEG / 2
        mid = (a_m + b_m) / 2
        # both radial edges, both arcs; not where the slot is not (its mirror image, the centre)
        for r, deg in ((mid, lo), (mid, hi), (a_m, SLOT_BEARING_DEG), (b_m, SLOT_BEARING_DEG), (b_m, lo + 5)):
            self.assertTrue(has_green(r, deg), "no slot pixel at %g m, %g deg" % (r, deg))
        for r, deg in ((mid, -lo), (mid, -hi), (mid, SLOT_BEARING_DEG), (b_m, -SLOT_BEARING_DEG)):
            self.assertFalse(has_green(r, deg), "slot pixel at %g m, %g deg" % (r, deg))
        # a table without a slot: no slot in the JSON, no green in the picture
        png = path("slot_a.png")
        j = run_json("slice", "--json", "-o", png, path("a.flkt"))
        self.assertNotIn("slot", j)
        w, h, img = probe_png(png)
        self.assertFalse((img.reshape(-1, 3) == np.array(green, dtype=img.dtype)).all(axis=1).any())

    def test_ascii_marks_the_slot(self):
        p = policy("t")
        rc, out, err = run("slice", "--ascii", path("t.flkt"), check_rc=0)
        self.assertIn("inside the slot, bearing 135 deg", out)
        rows = [l for l in out.splitlines() if " |" in l]
        marked = 0
        for r, line in enumerate(rows):
            i2 = p.n2 - 1 - r
            for i1, ch in enumerate(line.split(" |", 1)[1]):
                if ch == "L":
                    continue
                z1, z2 = p.human(0, i1), p.human(1, i2)
                rho = math.hypot(z1, z2)
                off = abs((math.atan2(z2, z1) * DEG - SLOT_BEARING_DEG + 180.0) % 360.0 - 180.0)
                in_slot = 40.0 - 1e-3 <= rho <= 65.0 + 1e-3 and off <= SLOT_WIDTH_DEG / 2 + 1e-3
                self.assertEqual(ch in "=:#", in_slot, "cell (%d, %d)" % (i1, i2))
                marked += in_slot
        self.assertGreater(marked, 0)

    def test_unwritable_output_exits_4(self):
        rc, out, err = run("slice", "-o", path("no/such/dir/x.png"), path("a.flkt"), check_rc=4)
        self.assertIn("cannot create", err)


class TestStats(unittest.TestCase):
    def test_json_matches_f0(self):
        p = policy("a")
        j = run_json("stats", "--json", path("a.flkt"))
        self.assertEqual(j["entries"], p.f0.size)
        self.assertEqual(j["actions"], {"-1": int(np.count_nonzero(p.f0 == -1)), "0": int(np.count_nonzero(p.f0 == 0)),
                                        "+1": int(np.count_nonzero(p.f0 == 1))})
        for i4, row in enumerate(j["by_z4"]):
            part = p.f0[:, :, i4]
            self.assertAlmostEqual(row["z4_deg"], p.human(3, i4), places=3)
            self.assertEqual([row["-1"], row["0"], row["+1"]],
                             [int(np.count_nonzero(part == v)) for v in (-1, 0, 1)])
        size = os.path.getsize(path("a.flkt"))
        b = j["bytes"]
        self.assertEqual(b["total"], size)
        self.assertEqual(b["header"] + b["slice_index"] + b["record_index"] + b["payload"] + b["crc"], size)
        blocks = j["blocks"]
        self.assertEqual(blocks["slices"], p.slices.shape[0])
        distinct = len({sl.tobytes() for sl in p.slices})
        self.assertEqual(blocks["records"], distinct)  # identical slices share one record
        self.assertLessEqual(blocks["record_bytes_min"], blocks["record_bytes_median"])
        self.assertLessEqual(blocks["record_bytes_median"], blocks["record_bytes_max"])
        self.assertEqual(sum(h["records"] for h in blocks["histogram"]), distinct)
        self.assertLessEqual(blocks["record_bytes_max"] * 1, b["payload"])
        largest = blocks["largest"]
        self.assertEqual(len(largest), 5)
        self.assertEqual(largest[0]["bytes"], blocks["record_bytes_max"])
        # the uses of the largest record: slices equal to its example slice
        ex = p.slices[largest[0]["example_slice"]]
        self.assertEqual(largest[0]["uses"], sum(1 for sl in p.slices if np.array_equal(sl, ex)))

    def test_text(self):
        p = policy("a")
        rc, out, err = run("stats", path("a.flkt"), check_rc=0)
        share = 100.0 * np.count_nonzero(p.f0 == 0) / p.f0.size
        self.assertIn("0: %d (%.2f%%)" % (np.count_nonzero(p.f0 == 0), share), out)


class TestDiff(unittest.TestCase):
    def test_identical(self):
        j = run_json("diff", "--json", path("a.flkt"), path("a.flkt"), check_rc=0)
        self.assertTrue(j["identical"])
        self.assertEqual(j["differ"], 0)
        self.assertEqual(j["header_differences"], [])
        rc, out, err = run("diff", path("a.flkt"), path("a.flkt"), check_rc=0)
        self.assertIn("decide identically", out)

    def test_two_seeds(self):
        a, b = policy("a"), policy("b")
        j = run_json("diff", "--json", "--top", "3", path("a.flkt"), path("b.flkt"), check_rc=1)
        d = a.f0 != b.f0
        self.assertEqual(j["differ"], int(np.count_nonzero(d)))
        self.assertAlmostEqual(j["share"], np.count_nonzero(d) / a.f0.size, places=9)
        per_slice = d.reshape(a.slices.shape[0], -1).sum(axis=1)
        self.assertEqual(j["slices_differ"], int(np.count_nonzero(per_slice)))
        order = sorted(range(len(per_slice)), key=lambda s: (-per_slice[s], s))[:3]
        self.assertEqual([t["slice"] for t in j["top_slices"]], order)
        self.assertEqual([t["differ"] for t in j["top_slices"]], [int(per_slice[s]) for s in order])
        self.assertIn("seed", j["header_differences"])
        changes = {(c["a"], c["b"]): c["count"] for c in j["changes"]}
        for x in (-1, 0, 1):
            for y in (-1, 0, 1):
                if x != y:
                    self.assertEqual(changes.get((x, y), 0), int(np.count_nonzero((a.f0 == x) & (b.f0 == y))))
        # differences by z3 value
        by3 = d.sum(axis=(0, 1, 2, 4, 5))
        self.assertEqual([v["differ"] for v in j["by_axis"]["z3"]], [int(v) for v in by3])
        rc, out, err = run("diff", path("a.flkt"), path("b.flkt"), check_rc=1)
        self.assertIn("%d of %d differ" % (np.count_nonzero(d), a.f0.size), out)

    def test_other_grid(self):
        rc, out, err = run("diff", path("a.flkt"), path("g.flkt"), check_rc=1)
        self.assertIn("grids differ on axis z1", out)

    def test_parameters_printed_exactly(self):
        # the same format as verify: values that differ never print alike
        a, s = policy("a"), policy("s")
        x, y = float(a.params["airspeed_sigma_mps"]), float(s.params["airspeed_sigma_mps"])
        rc, out, err = run("diff", path("a.flkt"), path("s.flkt"))
        self.assertIn(rc, (0, 1))
        self.assertIn("  header  %-18s %s vs %s\n" % ("airspeed_sigma_mps", param_text(x), param_text(y)), out)
        self.assertIn("0.8 vs 0.8000000000000002", out)
        self.assertIn("header  config_hash", out)  # the configuration text differs too
        for name in ("a_m", "seed", "airspeed_mean_mps"):
            self.assertNotIn("header  " + name + " ", out)
        j = run_json("diff", "--json", path("a.flkt"), path("s.flkt"), check_rc=rc)
        self.assertIn("airspeed_sigma_mps", j["header_differences"])


class TestExport(unittest.TestCase):
    def test_whole_table_csv(self):
        p = policy("a")
        out_csv = path("all.csv")
        run("export", "-o", out_csv, path("a.flkt"), check_rc=0)
        data = np.loadtxt(out_csv, delimiter=",", skiprows=1)
        with open(out_csv) as f:
            self.assertEqual(f.readline().strip(),
                             "flat,z1_m,z2_m,z3_deg,z4_deg,z5_deg,z6_deg,action,roll_cmd_deg")
        self.assertEqual(data.shape, (p.f0.size, 9))
        np.testing.assert_array_equal(data[:, 0], np.arange(p.f0.size))
        np.testing.assert_array_equal(data[:, 7].astype(np.int8), p.f0.ravel())
        i1 = np.arange(p.f0.size) % p.n1
        np.testing.assert_allclose(data[:, 1], float(p.first[0]) + i1 * float(p.step[0]), atol=1e-3)
        i4 = (np.arange(p.f0.size) // (p.n1 * p.n2 * int(p.count[2]))) % int(p.count[3])
        z4 = (float(p.first[3]) + i4 * float(p.step[3])) * DEG
        np.testing.assert_allclose(data[:, 4], z4, atol=1e-3)
        np.testing.assert_allclose(data[:, 8], z4 + p.f0.ravel() * float(p.step[3]) * DEG, atol=1e-3)

    def test_slice_csv_to_stdout(self):
        p = policy("a")
        rc, out, err = run("export", "-o", "-", "--z3", "90", "--z4", "-20", path("a.flkt"), check_rc=0)
        rows = list(csv.DictReader(io.StringIO(out)))
        sl = p.slices[p.slice_index(3, 1, 3, 3)]
        self.assertEqual(len(rows), p.n1 * p.n2)
        for k, r in enumerate(rows):
            self.assertEqual(int(r["action"]), int(sl.ravel()[k]))
            self.assertAlmostEqual(float(r["z3_deg"]), 90.0, places=3)

    def test_whole_table_hdf5_round_trip(self):
        p = policy("a")
        out_h5 = path("export.h5")
        run("export", "-o", out_h5, path("a.flkt"), check_rc=0)
        with h5py.File(out_h5, "r") as f:
            self.assertEqual(f.attrs["format"].decode() if isinstance(f.attrs["format"], bytes) else f.attrs["format"],
                             "flock-table-export")
            np.testing.assert_array_equal(np.array(f["F0"]), p.f0)
            np.testing.assert_array_equal(np.array(f["grid"].attrs["count"]), p.count)
            np.testing.assert_array_equal(np.array(f["grid"].attrs["first"]), p.first)
            self.assertEqual(int(f["params"].attrs["seed"]), int(p.params["seed"]))
        run("verify", "--against", out_h5, path("a.flkt"), check_rc=0)

    def test_slice_hdf5(self):
        p = policy("a")
        out_h5 = path("slice.h5")
        run("export", "--format", "hdf5", "-o", out_h5, "--z3", "300", "--z6", "30", path("a.flkt"), check_rc=0)
        with h5py.File(out_h5, "r") as f:
            np.testing.assert_array_equal(np.array(f["slice"]), p.slices[p.slice_index(10, 3, 3, 6)])
            np.testing.assert_allclose(np.array(f["z1_m"]), float(p.first[0]) + np.arange(p.n1) * float(p.step[0]))
            self.assertAlmostEqual(float(f.attrs["z6_rad"]) * DEG, 30.0, places=3)


class TestBadFiles(unittest.TestCase):
    """Corrupt, truncated, empty and non-table files: exit 3 with a clear message, never a crash."""

    @classmethod
    def setUpClass(cls):
        with open(path("a.flkt"), "rb") as f:
            cls.good = f.read()

    def write(self, name, data):
        p = path(name)
        with open(p, "wb") as f:
            f.write(data)
        return p

    def all_subcommands(self, bad, expect_in_message):
        good = path("a.flkt")
        calls = [["info", bad], ["info", "--json", bad], ["verify", bad], ["verify", "--against", path("a.h5"), bad],
                 ["query", "--z1", "10", bad], ["slice", "--ascii", bad], ["slice", "-o", path("bad.png"), bad],
                 ["stats", bad], ["diff", good, bad], ["diff", bad, good], ["export", "-o", path("bad.csv"), bad]]
        for args in calls:
            rc, out, err = run(*args)
            self.assertEqual(rc, 3, "%s: exit %d\n%s" % (args, rc, err))
            self.assertIn(bad, err, args)
            if expect_in_message is not None:
                self.assertIn(expect_in_message, err, args)
        self.assertFalse(os.path.exists(path("bad.png")))

    def test_empty(self):
        self.all_subcommands(self.write("empty.flkt", b""), "empty file")

    def test_missing_and_directory(self):
        self.all_subcommands(path("does-not-exist.flkt"), "cannot read")
        self.all_subcommands(WORK, "not a regular file")

    def test_not_a_table(self):
        self.all_subcommands(self.write("text.flkt", b"hello, I am not a table\n" * 20), "not a flock policy table")
        self.all_subcommands(path("a.h5"), "HDF5 file")

    def test_truncated(self):
        n = len(self.good)
        for cut in (1, 7, 8, 100, 255, 256, 300, n // 2, n - 5, n - 1):
            msg = "truncated"
            self.all_subcommands(self.write("cut_%d.flkt" % cut, self.good[:cut]), msg)

    def test_flipped_bytes(self):
        n = len(self.good)
        for pos in (9, 17, 70, 170, 230, 300, n // 2, n - 3):
            data = bytearray(self.good)
            data[pos] ^= 0x40
            bad = self.write("flip_%d.flkt" % pos, bytes(data))
            # anything past the magic is covered by the CRC (or by the size check first)
            self.all_subcommands(bad, None)
            rc, out, err = run("info", bad)
            self.assertTrue("checksum mismatch" in err or "truncated" in err or "version" in err, err)

    def test_flipped_byte_in_crc_says_checksum(self):
        data = bytearray(self.good)
        data[-2] ^= 0x01
        bad = self.write("crc.flkt", bytes(data))
        self.all_subcommands(bad, "checksum mismatch")

    def test_trailing_bytes_are_reported_not_fatal(self):
        # a table followed by padding (e.g. a flash image) still opens; the inspector says so
        padded = self.write("padded.flkt", self.good + bytes(10))
        j = run_json("info", "--json", padded)
        self.assertEqual(j["trailing_bytes"], 10)
        self.assertEqual(j["size"]["table_bytes"], len(self.good))
        rc, out, err = run("verify", padded, check_rc=0)
        self.assertIn("10 bytes after the end of the table", out)

    def test_unwritable_outputs_exit_4(self):
        for fmt in ("csv", "hdf5"):
            target = path("no/such/dir/out." + fmt)
            rc, out, err = run("export", "--format", fmt, "-o", target, path("a.flkt"), check_rc=4)
            self.assertIn("cannot create", err)
            self.assertFalse(os.path.exists(target))

    def test_random_bytes(self):
        rng = np.random.default_rng(3)
        for k in range(5):
            data = bytes(rng.integers(0, 256, size=int(rng.integers(1, 5000)), dtype=np.uint8))
            self.all_subcommands(self.write("random_%d.flkt" % k, data), None)
        # the right magic number followed by garbage
        data = self.good[:8] + bytes(rng.integers(0, 256, size=4000, dtype=np.uint8))
        self.all_subcommands(self.write("magic_garbage.flkt", data), None)


class TestCodec2(unittest.TestCase):
    """Every subcommand reads a codec-2 table as it reads the codec-1 table of the same policy."""

    def test_info_names_the_codec_and_its_bound(self):
        j = run_json("info", "--json", path("a2.flkt"))
        self.assertEqual(j["codec"], 2)
        self.assertGreaterEqual(j["checkpoint_rows"], 1)
        self.assertEqual(j["file_size_bytes"], os.path.getsize(path("a2.flkt")))
        j1 = run_json("info", "--json", path("a.flkt"))
        for key in ("grid", "cost", "model", "solver"):
            if key in j1:
                self.assertEqual(j[key], j1[key], key)
        rc, out, err = run("info", path("a2.flkt"), check_rc=0)
        self.assertIn("codec 2 (edge model + range coder), at most %d decisions per lookup" % j["checkpoint_rows"], out)
        self.assertLess(os.path.getsize(path("a2.flkt")), os.path.getsize(path("a.flkt")))

    def test_verify_and_diff(self):
        run("verify", "--against", path("a.h5"), path("a2.flkt"), check_rc=0)
        run("verify", path("a2.flkt"), check_rc=0)
        rc, out, err = run("diff", path("a.flkt"), path("a2.flkt"), check_rc=0)
        self.assertIn("0 of", out)
        run("diff", path("b.flkt"), path("a2.flkt"), check_rc=1)

    def test_query_slice_export_equal_codec1(self):
        args = ["--z1", "30", "--z2", "-20", "--z3", "90", "--z4", "0", "--z5", "10", "--z6", "0"]
        q1 = run_json("query", "--json", *args, path("a.flkt"))
        q2 = run_json("query", "--json", *args, path("a2.flkt"))
        q1.pop("file", None)
        q2.pop("file", None)
        self.assertEqual(q1, q2)
        sl = ["--z3", "90", "--z4", "0", "--z5", "10", "--z6", "0"]
        o1 = run("slice", "--ascii", *sl, path("a.flkt"), check_rc=0)[1].splitlines()[1:]
        o2 = run("slice", "--ascii", *sl, path("a2.flkt"), check_rc=0)[1].splitlines()[1:]
        self.assertEqual(o1, o2)
        for name, table in (("e1.csv", "a.flkt"), ("e2.csv", "a2.flkt")):
            run("export", "--format", "csv", "-o", path(name), path(table), check_rc=0)
        with open(path("e1.csv")) as f1, open(path("e2.csv")) as f2:
            self.assertEqual(f1.read(), f2.read())

    def test_stats_blocks_and_costliest_lookup(self):
        j1 = run_json("stats", "--json", path("a.flkt"))
        j2 = run_json("stats", "--json", path("a2.flkt"))
        self.assertEqual(j1["actions"], j2["actions"])
        self.assertEqual(j1["by_z4"], j2["by_z4"])
        self.assertEqual(j1["blocks"]["records"], j2["blocks"]["records"])
        self.assertEqual(sum(j2["bytes"][k] for k in ("header", "slice_index", "record_index", "payload", "crc")),
                         j2["bytes"]["total"])
        info = run_json("info", "--json", path("a2.flkt"))
        lk = j2["lookup"]
        self.assertEqual(lk["codec"], 2)
        self.assertEqual(lk["symbols"], "binary decisions")
        self.assertEqual(lk["bound"], info["checkpoint_rows"])
        self.assertGreaterEqual(lk["costliest_symbols"], 1)
        self.assertLessEqual(lk["costliest_symbols"], lk["bound"])
        self.assertLess(lk["costliest_state"], j2["entries"])
        self.assertEqual(j1["lookup"]["symbols"], "tokens")
        rc, out, err = run("stats", path("a2.flkt"), check_rc=0)
        self.assertIn("costliest: state %d decodes %d binary decisions" % (lk["costliest_state"],
                                                                            lk["costliest_symbols"]), out)


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--setup":
        setup_tables()
        sys.exit(0)
    unittest.main(verbosity=2)
